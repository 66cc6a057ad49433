"""Input files named by a scene: whether a path can be read before anything opens it."""

from __future__ import annotations

import os


def input_file_problem(path: str) -> str | None:
    """Why ``path`` cannot be read as an input file ("no such file", "not a regular
    file" for a folder, a FIFO or a device, "permission denied", the OS's reason),
    or None where it can. The one check of a mesh file's path, for the scene file
    loader and for drawing; it never opens the file, so a FIFO cannot block it."""
    try:
        os.stat(path)
    except FileNotFoundError:
        return "no such file"
    except OSError as e:
        return e.strerror or type(e).__name__
    if not os.path.isfile(path):
        return "not a regular file"
    if not os.access(path, os.R_OK):
        return "permission denied"
    return None
