"""The batch manifest (``--manifest FILE.jsonl``): one JSON object per scene.

Each line has ``scene`` (the file, or the output stem of a Scene without one),
``outputs`` (the files written or found up to date), ``status`` ("rendered",
"skipped" or "failed"), ``error`` (the one-line message, or null),
``ms`` (wall time spent on it, loading and writing included) and ``worker``
(``main``, ``local-N``, or the Dask worker's address). A scene file rendered or
found up to date also has ``inputs``, the ``[path, size, mtime_ns]`` of its
scene file, mesh files and texture images as they were when it was drawn, and
``output_stamps``, the ``[path, size, mtime_ns]`` of each output as written:
what a ``--skip-existing`` rerun with the same manifest checks instead of
parsing the scene again (:mod:`glsl_fixedfunc.batch.resume`). A scene rendered
with ``[output] instance = true`` also has ``objects``: per object its 1-based
``index``, its visible ``pixels`` and its ``bbox`` ``[x_min, y_min, x_max,
y_max]`` in pixels (inclusive, row 0 at the top; null where none is visible),
from the index image.

Lines go to a temporary file beside the manifest as the scenes finish, and the
file is renamed into place when the batch ends, interrupted or not: an existing
manifest is replaced only by a whole new one.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path
from typing import IO

from ..errors import OutputError
from ..model.scene import Scene
from ..output.files import check_writable
from .jobs import Job, Outcome

FLUSH_S = 0.25
"""The temporary file is flushed at most this often while lines are written (and
at the end), so that it can be followed as the batch goes."""


def record(job: Job, outcome: Outcome) -> dict[str, object]:
    """The manifest line of one scene, as a dict."""
    scene = job.scene
    name = (scene.source or job.stem) if isinstance(scene, Scene) else scene
    line: dict[str, object] = {
        "scene": name,
        "outputs": list(outcome.outputs),
        "status": outcome.status,
        "error": outcome.error,
        "ms": round(outcome.ms, 3),
        "worker": outcome.worker,
    }
    if outcome.stamps is not None:
        line["inputs"] = [list(s) for s in outcome.stamps[0]]
        line["output_stamps"] = [list(s) for s in outcome.stamps[1]]
    if outcome.objects is not None:
        line["objects"] = list(outcome.objects)
    return line


class ManifestWriter:
    """Writes :func:`record` lines; use as a context manager."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = check_writable(path)
        folder = self.path.parent if str(self.path.parent) else Path(".")
        try:
            fd, self._tmp = tempfile.mkstemp(
                prefix=f".{self.path.name}.", suffix=".tmp", dir=folder
            )
        except OSError as e:
            raise OutputError(f"{self.path}: cannot write: {e.strerror or e}") from None
        self._file: IO[str] | None = os.fdopen(fd, "w", encoding="utf-8")
        self._flushed = time.monotonic()

    def write(self, job: Job, outcome: Outcome) -> None:
        assert self._file is not None
        self._file.write(json.dumps(record(job, outcome)) + "\n")
        now = time.monotonic()
        if now - self._flushed >= FLUSH_S:  # not a write per line: 100,000 skipped scenes
            self._file.flush()
            self._flushed = now

    def close(self) -> None:
        if self._file is None:
            return
        f, self._file = self._file, None
        try:
            f.flush()  # the lines written since the last flush, before they are synced
            os.fsync(f.fileno())
            f.close()
            os.chmod(self._tmp, 0o666 & ~_umask())
            os.replace(self._tmp, self.path)
        except OSError as e:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            raise OutputError(f"{self.path}: cannot write: {e.strerror or e}") from None

    def __enter__(self) -> ManifestWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
