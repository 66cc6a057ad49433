"""File stamps for resuming a batch: (path, size, mtime_ns) of each file a scene
is made of and of each output it wrote, as the manifest records them
(``inputs`` and ``output_stamps``), so that a rerun with ``--skip-existing``
can tell from the stamps alone, without parsing the scene again, that nothing
changed since (:mod:`glsl_fixedfunc.batch.resume`)."""

from __future__ import annotations

import os
from collections.abc import Iterable

Stamp = tuple[str, int, int]
"""(path, size, mtime_ns); (path, -1, -1) for a file that is missing."""


def stamp(path: str) -> Stamp:
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return (path, -1, -1)
    return (path, st.st_size, st.st_mtime_ns)


def stamps(paths: Iterable[str]) -> tuple[Stamp, ...]:
    """The stamp of each path, in order."""
    return tuple(stamp(p) for p in paths)
