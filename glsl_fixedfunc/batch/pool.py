"""Worker processes for a batch (``--jobs N``): one Renderer in each, for its life.

Workers are started with multiprocessing's ``spawn`` method, never ``fork``:
a forked child inherits a process whose llvmpipe threads and OpenGL state did
not come along. Each worker makes its own context (on its EGL device where
``devices`` are given, worker ``i`` on ``devices[i % len(devices)]``) and, where
there are several workers and ``LP_NUM_THREADS`` is not set, limits llvmpipe
to its share of the cores (:func:`llvmpipe_threads`) so that N workers do not
oversubscribe them.

The parent hands each worker one job at a time over its own pipe, so it knows
which scene a worker holds: a worker that dies (a crash in the driver, a kill)
fails that scene alone and is replaced. Outcomes are yielded in the order of
the jobs; at most ``WINDOW_PER_WORKER`` jobs per worker run ahead of the
oldest unfinished one.

With ``keep`` (``render_many``'s default, ``keep_workers=True``) the workers
outlive the batch: the next batch of this process with as many workers, the
same devices and backend takes them as they are, their programs compiled, and
pays no start (measured in docs/SPEED.md: 0.4-0.6 s for two spawned workers
here). The kept workers are stopped by :func:`close_workers`, at the exit of
the process (:mod:`atexit`) and after :data:`IDLE_TIMEOUT_S` without a batch;
a batch that ends by an exception stops its workers as before, and so does a
batch whose caller stopped asking while scenes were in progress (given 5 s to
finish them). A batch that starts while another holds the kept workers gets
workers of its own, stopped when it ends. The batch command keeps none.

The number of workers asked for is a wish: :func:`plan_workers` caps it at the
number of scenes, at the cores this process may run on and at what the
available memory holds at :data:`WORKER_MEMORY` a worker.
"""

from __future__ import annotations

import atexit
import multiprocessing
import os
import pickle
import signal
import sys
import threading
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass, replace
from multiprocessing.connection import Connection, wait

from ..errors import ContextError, FixedFuncError, RenderError
from .jobs import (
    BatchItemError,
    BatchOptions,
    Job,
    Outcome,
    failed_outcome,
    run_job,
    scene_name,
)
from .signals import WorkerStopped, blocked, detach_worker

START_METHOD = "spawn"
WINDOW_PER_WORKER = 4
IDLE_TIMEOUT_S = 60.0
"""How long kept workers wait for the next batch before they are stopped."""
READY_TIMEOUT_S = 120.0
"""How long a new worker may take to import and make its context."""
RESTARTED_EXIT = 86
"""The exit status of a spawned worker whose import of the main module started
a batch again (a script without ``if __name__ == "__main__":``)."""
WORKER_MEMORY = 256 * 2**20
"""The memory budgeted for each worker. Measured here (llvmpipe, the 18 scene
files of scenes/ rendered twice by 2 workers): 159-169 MiB resident (88-97 MiB
proportional set size) at 256x256, 186-199 MiB (115-129 MiB) at 1024x1024;
the rest is room for larger meshes and textures."""


class WorkerStartError(FixedFuncError):
    """The worker processes cannot start: the main module, which every spawned
    worker imports, starts the batch again when imported."""


def exit_text(code: int | None) -> str:
    """A worker's exit status in words: ``exit code -9: killed by SIGKILL``."""
    if code is not None and code < 0:
        try:
            return f"exit code {code}: killed by {signal.Signals(-code).name}"
        except ValueError:
            pass
    return f"exit code {code}"


def _restarted_by_import() -> bool:
    """Whether this process is a spawned child still importing its parent's main
    module (multiprocessing's own test before it refuses to start a process)."""
    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))


def _main_module() -> str:
    main = sys.modules.get("__main__")
    return getattr(main, "__file__", None) or "the main module"


def cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def available_memory() -> int | None:
    """Bytes this process could still take: the system's MemAvailable, or less
    where a cgroup (v2) limit leaves less; None where neither can be read."""
    found: list[int] = []
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
                    break
    except (OSError, ValueError, IndexError):
        pass
    try:
        with open("/sys/fs/cgroup/memory.max", encoding="ascii") as f:
            limit = f.read().strip()
        with open("/sys/fs/cgroup/memory.current", encoding="ascii") as f:
            current = int(f.read().strip())
        if limit != "max":
            found.append(max(int(limit) - current, 0))
    except (OSError, ValueError):
        pass
    return min(found) if found else None


def _size(n: int) -> str:
    return f"{n / 2**30:.1f} GiB" if n >= 2**30 else f"{n / 2**20:.0f} MiB"


def plan_workers(requested: int, scenes: int | None) -> tuple[int, str | None]:
    """How many of ``requested`` workers to start for ``scenes`` scenes (None: not
    known, a generator): at most one per scene, one per core and as many as the
    available memory holds at :data:`WORKER_MEMORY` each, and at least one.
    The second value says which limit applied, where one did (None otherwise)."""
    limits: list[tuple[int, str]] = []
    if scenes is not None:
        limits.append((max(scenes, 1), "one per scene"))
    cores = cpu_count()
    limits.append((cores, f"one per core ({cores} {'core' if cores == 1 else 'cores'})"))
    memory = available_memory()
    if memory is not None:
        fits = max(memory // WORKER_MEMORY, 1)
        why = f"what {_size(memory)} of available memory holds at {_size(WORKER_MEMORY)} a worker"
        limits.append((fits, why))
    count, why = min(limits, key=lambda limit: limit[0])
    if count >= requested:
        return requested, None
    return count, why


def llvmpipe_threads(workers: int) -> int | None:
    """``LP_NUM_THREADS`` for each of ``workers`` workers: the cores shared out,
    or None where one worker has the machine or the user chose. Where a worker's
    share is one core, 0: llvmpipe then rasterizes in the worker's own thread
    rather than hand each draw to one thread of its own (measured faster here:
    200 scenes at 256x256 with 2 workers, 2.1-2.7 s against 2.4-2.9 s)."""
    if workers <= 1 or "LP_NUM_THREADS" in os.environ:
        return None
    share = cpu_count() // workers
    return share if share > 1 else 0


def _worker_main(
    conn: Connection, name: str, options: BatchOptions, device: int | None, threads: int | None
) -> None:
    """A worker's life: out of the terminal's signals, make a Renderer, then run
    jobs until told to stop (or until SIGTERM, or until the parent is gone)."""
    detach_worker()
    try:
        _serve(conn, name, options, device, threads)
    except WorkerStopped:
        raise SystemExit(128 + signal.SIGTERM) from None
    except (BrokenPipeError, ConnectionResetError, EOFError):
        pass  # the parent is gone: nobody to tell


def _serve(
    conn: Connection, name: str, options: BatchOptions, device: int | None, threads: int | None
) -> None:
    if threads is not None:
        os.environ["LP_NUM_THREADS"] = str(threads)  # read by llvmpipe at context creation
    from ..render.renderer import Renderer

    try:
        renderer = Renderer(options.backend, device=device)
    except FixedFuncError as e:
        conn.send(("failed", e))
        return
    conn.send(("ready", renderer.info["GL_RENDERER"]))
    with renderer:
        while True:
            message = conn.recv()
            if message is None:
                break
            job, batch = message  # the options of the batch the job belongs to
            outcome = run_job(renderer, job, batch, name)
            try:
                conn.send(outcome)
            except (pickle.PicklingError, TypeError, AttributeError):  # an exception pickle refuses
                conn.send(replace(outcome, exception=None))


@dataclass
class _Worker:
    slot: int
    name: str
    process: multiprocessing.process.BaseProcess
    conn: Connection
    job: Job | None = None


class _Pool:
    def __init__(self, options: BatchOptions, size: int, devices: tuple[int, ...] | None) -> None:
        if _restarted_by_import():
            # A worker importing a script that starts a batch at import: leave quietly,
            # with the status that tells the parent why (instead of multiprocessing's
            # RuntimeError traceback from every worker).
            raise SystemExit(RESTARTED_EXIT)
        self.options = options
        self.devices = devices
        self.threads = llvmpipe_threads(size)
        self.key = _key(options, size, devices)
        self.pid = os.getpid()
        self.context = multiprocessing.get_context(START_METHOD)
        self.generations: dict[int, int] = {}
        self.workers: list[_Worker] = []
        try:
            for slot in range(size):
                self.workers.append(self._start(slot))
            for w in self.workers:
                self._await_ready(w)
        except BaseException:
            self.close()
            raise

    def _start(self, slot: int) -> _Worker:
        device = self.devices[slot % len(self.devices)] if self.devices else None
        generation = self.generations.get(slot, 0)
        self.generations[slot] = generation + 1
        name = f"local-{slot}" + (f".{generation}" if generation else "")
        if device is not None:
            name += f"@device{device}"
        parent, child = self.context.Pipe()
        process = self.context.Process(
            target=_worker_main,
            args=(child, name, self.options, device, self.threads),
            name=f"glsl-fixedfunc {name}",
            daemon=True,
        )
        with blocked():  # it leaves the terminal's process group before taking any signal
            process.start()
        child.close()
        return _Worker(slot, name, process, parent)

    def _await_ready(self, w: _Worker) -> None:
        if not w.conn.poll(READY_TIMEOUT_S):
            raise ContextError(f"worker {w.name} did not start in {READY_TIMEOUT_S:.0f} s")
        try:
            kind, detail = w.conn.recv()
        except (EOFError, OSError):
            w.process.join(timeout=5.0)
            if w.process.exitcode == RESTARTED_EXIT:
                raise WorkerStartError(
                    f"the worker processes cannot start: each one imports {_main_module()}, "
                    "which starts the batch again (worker processes are spawned, not forked): "
                    'put the code that starts it under if __name__ == "__main__":'
                ) from None
            raise RenderError(
                f"worker {w.name} died while starting ({exit_text(w.process.exitcode)})"
            ) from None
        if kind != "ready":
            raise detail

    def replace(self, w: _Worker) -> _Worker:
        """A new worker in ``w``'s slot (``w`` having died)."""
        w.conn.close()
        w.process.join(timeout=1.0)
        new = self._start(w.slot)
        self.workers[w.slot] = new
        self._await_ready(new)
        return new

    def close(self, now: bool = False) -> None:
        """Stop the workers: each finishes the scene it holds (given 5 s), or with
        ``now`` is sent SIGTERM at once, on which it unwinds, removing the
        temporary files of a write in progress; SIGKILL for one still there 5 s on."""
        for w in self.workers:
            if now:
                w.process.terminate()
                continue
            try:
                w.conn.send(None)
            except (OSError, ValueError):
                pass
        for w in self.workers:
            w.process.join(timeout=5.0)
            if w.process.is_alive() and not now:
                w.process.terminate()
                w.process.join(timeout=5.0)
            if w.process.is_alive():
                w.process.kill()
                w.process.join(timeout=5.0)
            w.conn.close()


def _key(options: BatchOptions, size: int, devices: tuple[int, ...] | None) -> tuple[object, ...]:
    """What kept workers must match to serve another batch."""
    env = os.environ.get("LP_NUM_THREADS")
    return (size, devices, options.backend, llvmpipe_threads(size), env)


_lock = threading.Lock()
_kept: _Pool | None = None  # the kept workers, where there are
_kept_busy = False  # whether a batch holds them now
_timer: threading.Timer | None = None


def _acquire(options: BatchOptions, size: int, devices: tuple[int, ...] | None) -> _Pool:
    """The kept workers where they match (started now where none are kept, or
    where those kept do not match: these are stopped); workers of the batch's
    own where another batch holds the kept ones."""
    global _kept, _kept_busy, _timer
    key = _key(options, size, devices)
    with _lock:
        if _timer is not None:
            _timer.cancel()
            _timer = None
        if _kept_busy:
            return _Pool(options, size, devices)
        old = _kept
        if old is not None and (old.key != key or old.pid != os.getpid()):
            _kept = None
            if old.pid == os.getpid():
                old.close()
        if _kept is None:
            _kept = _Pool(options, size, devices)
        else:
            for w in list(_kept.workers):
                if not w.process.is_alive():  # it died while idle
                    _kept.replace(w)
        _kept.options = options
        _kept_busy = True
        return _kept


def _release(pool: _Pool) -> None:
    """Keep ``pool`` for the next batch (where it is the kept one) until
    :data:`IDLE_TIMEOUT_S` passes without one; stop it otherwise."""
    global _kept_busy, _timer
    with _lock:
        if pool is _kept:
            _kept_busy = False
            _timer = threading.Timer(IDLE_TIMEOUT_S, _idle, args=(pool,))
            _timer.daemon = True
            _timer.start()
            return
    pool.close()


def _discard(pool: _Pool) -> None:
    """``pool`` is no longer to be kept (its batch ended by an exception)."""
    global _kept, _kept_busy
    with _lock:
        if pool is _kept:
            _kept, _kept_busy = None, False


def _idle(pool: _Pool) -> None:
    global _kept, _timer
    with _lock:
        if pool is not _kept or _kept_busy:
            return
        _kept, _timer = None, None
    pool.close()


def close_workers() -> None:
    """Stop the workers kept for later batches (``render_many(...,
    keep_workers=True)``, the default), each given 5 s to finish; nothing where
    none are kept. Where a batch holds them now, they stop when it ends."""
    global _kept, _kept_busy, _timer
    with _lock:
        if _timer is not None:
            _timer.cancel()
            _timer = None
        pool, busy = _kept, _kept_busy
        _kept = None
        _kept_busy = False
    if pool is not None and pool.pid == os.getpid() and not busy:
        pool.close()


def worker_pids() -> list[int]:
    """The process ids of the kept workers (none kept: an empty list)."""
    with _lock:
        pool = _kept
        return [] if pool is None else [w.process.pid or 0 for w in pool.workers]


def _forget_after_fork() -> None:
    """In a forked child the parent's workers are not its own: forget them."""
    global _kept, _kept_busy, _timer, _lock
    _kept, _kept_busy, _timer, _lock = None, False, None, threading.Lock()


atexit.register(close_workers)
os.register_at_fork(after_in_child=_forget_after_fork)


def run_pool(
    jobs: Iterator[Job],
    options: BatchOptions,
    size: int,
    *,
    devices: tuple[int, ...] | None,
    keep: bool = False,
) -> Iterator[Outcome]:
    """The jobs' outcomes in order, run on ``size`` spawned worker processes;
    with ``keep``, on the kept workers, which stay for the next batch."""
    pool = _acquire(options, size, devices) if keep else _Pool(options, size, devices)
    now = True  # an exception (Ctrl-C from Python, a second signal): stop them at once
    clean = False
    try:
        yield from _schedule(pool, jobs, len(pool.workers))
        now = False
        clean = True
    except GeneratorExit:  # the caller stopped asking: the scenes in progress may finish
        now = False
        clean = not any(w.job is not None for w in pool.workers)
        raise
    finally:
        if keep and clean:
            _release(pool)
        else:
            if keep:
                _discard(pool)
            pool.close(now)


def _schedule(pool: _Pool, jobs: Iterator[Job], size: int) -> Iterator[Outcome]:
    idle: deque[_Worker] = deque(pool.workers)
    done: dict[int, Outcome] = {}
    next_out = pulled = 0
    exhausted = False
    window = WINDOW_PER_WORKER * size
    while True:
        while idle and not exhausted and pulled - next_out < window:
            job = next(jobs, None)
            if job is None:
                exhausted = True
                break
            pulled += 1
            w = idle.popleft()
            try:
                w.conn.send((job, pool.options))
            except OSError:  # it died while idle: a new one takes the job
                w = pool.replace(w)
                w.conn.send((job, pool.options))
            w.job = job
        busy = [w for w in pool.workers if w.job is not None]
        if not busy:
            break  # every job pulled is done and yielded, and there are no more
        ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
        for w in busy:
            outcome, broken = None, False
            if w.conn in ready or w.conn.poll():
                try:
                    outcome = w.conn.recv()
                except (EOFError, OSError):  # it died, perhaps in the middle of a message
                    broken = True
            if outcome is not None:
                done[outcome.index] = outcome
                w.job = None
                idle.append(w)
            elif broken or w.process.sentinel in ready or not w.process.is_alive():
                w.process.join(timeout=5.0)
                assert w.job is not None
                error = BatchItemError(
                    f"{scene_name(w.job)}: the worker process died while rendering it "
                    f"({exit_text(w.process.exitcode)})"
                )
                done[w.job.index] = failed_outcome(w.job, error, worker=w.name)
                idle.append(pool.replace(w))
        while next_out in done:
            yield done.pop(next_out)
            next_out += 1
