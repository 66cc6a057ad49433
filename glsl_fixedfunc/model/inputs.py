"""Input files named by a scene: whether a path can be read before anything opens it."""

from __future__ import annotations

import os
import stat
from typing import BinaryIO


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


class NotRegularFile(OSError):
    """What :func:`open_input_file` raises for a path that is no regular file once
    open; its text is :func:`input_file_problem`'s "not a regular file"."""


def open_input_file(path: str) -> BinaryIO:
    """``path`` opened for reading, without blocking (O_NONBLOCK: opening a FIFO
    does not wait for a writer) and refused unless the open file is a regular one
    (fstat), so that a path checked with :func:`input_file_problem` and then swapped
    for a FIFO cannot block the read either. Raises NotRegularFile or the OSError
    of the open."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise NotRegularFile("not a regular file")
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise
