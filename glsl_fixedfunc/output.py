"""Writing results to disk atomically: a file is either the whole new result or
left exactly as it was.

Each writer goes to a temporary file in the destination's folder and renames
it over the destination (``os.replace``), so a failed or interrupted run never
leaves a half-written file and never harms an existing one.
"""

from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .errors import OutputError


def check_writable(path: str | os.PathLike) -> Path:
    """Fail early, before any work, when ``path`` cannot be written."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise OutputError(f"{p}: expected a file path, got a directory")
    if not folder.is_dir():
        raise OutputError(f"{p}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{p}: the folder {folder} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"{p}: the file is not writable")
    return p


def make_folder(path: str | os.PathLike) -> Path:
    """The folder ``path``, made (with its parents) where missing."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{p}: expected a folder, got a file")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{p}: cannot make the folder: {e.strerror or e}") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise OutputError(f"{p}: the folder is not writable")
    return p


def write_atomic(path: str | os.PathLike, write: Callable[[io.BufferedWriter], None]) -> None:
    """Call ``write(f)`` on a temporary file beside ``path``, then move it into place."""
    p = check_writable(path)
    folder = p.parent if str(p.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        if p.exists():
            try:
                os.chmod(tmp, p.stat().st_mode & 0o777)
            except OSError:
                pass
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except OSError as e:
        _remove(tmp)
        raise OutputError(f"{p}: cannot write: {e.strerror or e}") from None
    except BaseException:
        _remove(tmp)
        raise


def _remove(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def save_png(path: str | os.PathLike, rgba: np.ndarray) -> None:
    """An (H, W, 4) or (H, W, 3) uint8 array as a PNG, row 0 at the top."""
    from PIL import Image as PILImage

    arr = np.ascontiguousarray(rgba)
    mode = "RGBA" if arr.shape[2] == 4 else "RGB"
    img = PILImage.fromarray(arr, mode)
    write_atomic(path, lambda f: img.save(f, format="PNG"))


_WITH_ALPHA = ("PNG", "WEBP", "TIFF")
"""Formats written with the alpha channel; the others get RGB (alpha dropped)."""


def image_format(path: str | os.PathLike) -> str:
    """The Pillow format the suffix of ``path`` names (``out.jpg``: JPEG); PNG for a
    name without a suffix. A suffix Pillow cannot write is an OutputError, before
    any work is done: never PNG bytes under another format's name."""
    suffix = Path(path).suffix.lower()
    if not suffix:
        return "PNG"
    from PIL import Image as PILImage

    fmt = PILImage.registered_extensions().get(suffix)
    if fmt is None or fmt not in PILImage.SAVE:
        raise OutputError(
            f"{path}: expected an image file name Pillow can write (.png, .jpg, .webp, .tiff, "
            f".bmp, ...), got the suffix {suffix!r}"
        )
    return fmt


def save_image(path: str | os.PathLike, rgba: np.ndarray) -> None:
    """An (H, W, 4) uint8 array in the format the suffix names (:func:`image_format`),
    row 0 at the top: with alpha for PNG, WebP and TIFF, RGB for the others (JPEG at
    quality 95 without chroma subsampling, WebP lossless)."""
    from PIL import Image as PILImage

    fmt = image_format(path)
    if fmt == "PNG":
        save_png(path, rgba)
        return
    arr = np.ascontiguousarray(rgba)
    img = PILImage.fromarray(arr, "RGBA" if arr.shape[2] == 4 else "RGB")
    if fmt not in _WITH_ALPHA:
        img = img.convert("RGB")
    options = {"JPEG": {"quality": 95, "subsampling": 0}, "WEBP": {"lossless": True}}.get(fmt, {})
    write_atomic(path, lambda f: img.save(f, format=fmt, **options))


def save_npy(path: str | os.PathLike, array: np.ndarray) -> None:
    write_atomic(path, lambda f: np.save(f, array))


def save_text(path: str | os.PathLike, text: str) -> None:
    data = text.encode("utf-8")
    write_atomic(path, lambda f: f.write(data))
