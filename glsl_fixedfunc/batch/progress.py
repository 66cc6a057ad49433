"""A one-line progress bar for batches, drawn only on a terminal.

``[#########...........]  38/80  12.4 scenes/s  2 failed  ETA 3 s`` on stderr,
redrawn at most ten times a second; nothing at all where stderr is not a
terminal (a log file, a pipe, CI). Lines printed through :meth:`Progress.line`
(a scene's error) appear above the bar.
"""

from __future__ import annotations

import shutil
import sys
import time
from typing import Any, TextIO

BAR_WIDTH = 24
REDRAW_S = 0.1


class Progress:
    """Counts outcomes (``update``) against ``total`` (None where unknown)."""

    def __init__(
        self, total: int | None, stream: TextIO | None = None, enabled: bool | None = None
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = _is_terminal(self.stream) if enabled is None else enabled
        self.total = total
        self.done = 0
        self.failed = 0
        self.skipped = 0
        self.start = time.perf_counter()
        self._drawn = 0.0
        self._visible = False

    def update(self, outcome: Any) -> None:
        self.done += 1
        status = getattr(outcome, "status", "rendered")
        self.failed += status == "failed"
        self.skipped += status == "skipped"
        now = time.perf_counter()
        if self.enabled and (now - self._drawn >= REDRAW_S or self.done == self.total):
            self._draw(now)

    def line(self, text: str) -> None:
        """Print ``text`` on a line of its own (above the bar, on a terminal)."""
        if self._visible:
            self._erase()
        print(text, file=self.stream, flush=True)
        if self.enabled and self.done:
            self._draw(time.perf_counter())

    def close(self) -> None:
        if self._visible:
            self._draw(time.perf_counter())
            self.stream.write("\n")
            self.stream.flush()
            self._visible = False

    def text(self, now: float) -> str:
        elapsed = max(now - self.start, 1e-9)
        rate = self.done / elapsed
        parts = []
        if self.total:
            filled = round(BAR_WIDTH * self.done / self.total)
            parts.append("[" + "#" * filled + "." * (BAR_WIDTH - filled) + "]")
            parts.append(f"{self.done}/{self.total}")
        else:
            parts.append(f"{self.done}")
        parts.append(f"{rate:.1f} scenes/s")
        if self.failed:
            parts.append(f"{self.failed} failed")
        if self.skipped:
            parts.append(f"{self.skipped} skipped")
        if self.total and rate > 0 and self.done < self.total:
            parts.append(f"ETA {(self.total - self.done) / rate:.0f} s")
        return "  ".join(parts)

    def _draw(self, now: float) -> None:
        width = shutil.get_terminal_size((80, 20)).columns
        self.stream.write("\r" + self.text(now)[: width - 1].ljust(width - 1))
        self.stream.flush()
        self._drawn = now
        self._visible = True

    def _erase(self) -> None:
        width = shutil.get_terminal_size((80, 20)).columns
        self.stream.write("\r" + " " * (width - 1) + "\r")
        self._visible = False


def _is_terminal(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
