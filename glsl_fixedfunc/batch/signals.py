"""Signals during a batch: Ctrl-C, SIGTERM and SIGHUP stop it cleanly.

The batch command (:mod:`~glsl_fixedfunc.batch.command`) holds a
:class:`StopRequest` while it runs: the first SIGINT, SIGTERM or SIGHUP only
asks the batch to stop; no new scene starts, the scenes being rendered finish
and are written with their manifest rows, and then the signal takes its usual
course (the command line's one line and exit status: 130, 143, 129). A second
one acts at once: the scenes in progress are abandoned, their temporary files
removed.

Worker processes (:mod:`~glsl_fixedfunc.batch.pool`) are started with these
signals blocked (:func:`blocked`) and leave the terminal's process group
before anything else (:func:`detach_worker`), so Ctrl-C, a closed terminal or
``kill -TERM -PGID`` reach the parent alone, which stops its workers itself;
a worker sent SIGTERM by it unwinds (temporary files removed) and exits.
"""

from __future__ import annotations

import os
import signal
import threading
from types import FrameType, TracebackType
from typing import Any

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""The signals that stop a batch."""


class StopRequest:
    """A context manager: while it is held (in the main thread), the first of
    :data:`STOP_SIGNALS` sets :attr:`signum` instead of acting; a second one is
    handed to the handler that was there before, at once. After the block,
    :meth:`deliver` hands that first signal on. Elsewhere than in the main thread
    it does nothing (Python takes signals in the main thread only)."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}

    def requested(self) -> bool:
        """Whether a stop was asked for."""
        return self.signum is not None

    def __enter__(self) -> StopRequest:
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._restore()

    def _restore(self) -> None:
        previous, self._previous = self._previous, {}
        for sig, handler in previous.items():
            signal.signal(sig, handler)

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is None:
            self.signum = signum
            return
        handlers = dict(self._previous)
        self._restore()
        _act(signum, handlers.get(signum, signal.SIG_DFL), frame)

    def deliver(self) -> None:
        """Hand the signal that asked for the stop, if one did, to the handler
        that was there before (for SIGINT, Python's: KeyboardInterrupt)."""
        if self.signum is not None:
            signum, self.signum = self.signum, None
            handler = signal.getsignal(signum)
            _act(signum, handler, None)


def _act(signum: int, handler: Any, frame: FrameType | None) -> None:
    """What ``handler`` would have done with ``signum``."""
    if callable(handler):
        handler(signum, frame)
    elif handler == signal.SIG_DFL:
        signal.signal(signum, signal.SIG_DFL)
        signal.raise_signal(signum)
    # SIG_IGN: nothing


class blocked:
    """A context manager blocking :data:`STOP_SIGNALS` in this thread, for starting
    a worker: the new process inherits the blocked set, and a signal sent in the
    meantime waits for this thread until the end of the block."""

    def __enter__(self) -> blocked:
        self._old = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        return self

    def __exit__(self, *exc: object) -> None:
        signal.pthread_sigmask(signal.SIG_SETMASK, self._old)


class WorkerStopped(BaseException):
    """Raised in a worker by SIGTERM: unwinds it (temporary files removed)."""


def _stop_worker(signum: int, frame: FrameType | None) -> None:
    raise WorkerStopped(signum)


def detach_worker() -> None:
    """A worker's first act: its own process group (the terminal's Ctrl-C and
    hangup, and signals to the batch's group, go to the parent alone), SIGINT,
    SIGHUP and SIGTTOU ignored (what was sent to the group while it started is
    discarded), and SIGTERM, from the parent, raising :class:`WorkerStopped`."""
    try:
        os.setpgid(0, 0)
    except OSError:  # pragma: no cover - a session leader, or not permitted
        pass
    for sig in (*STOP_SIGNALS, signal.SIGTTOU):
        signal.signal(sig, signal.SIG_IGN)  # also drops any pending one
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    signal.signal(signal.SIGTERM, _stop_worker)
