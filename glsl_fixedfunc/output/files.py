"""Writing results to disk atomically: a file is either the whole new result or
left exactly as it was.

Each writer goes to a temporary file in the destination's folder and renames
it over the destination (``os.replace``), so a failed or interrupted run never
leaves a half-written file and never harms an existing one. Several outputs of
one run (:func:`write_all`) are all written to their temporary files first and
renamed only when every write succeeded; should a rename fail, the files
already renamed are put back from hard-linked copies.

Only regular files are replaced: an existing device node, FIFO or socket is
refused, and a symbolic link is followed (the file it points to is replaced,
the link stays). Temporary files are named ``.NAME.XXXXXXXX.tmp`` beside the
output (NAME cut so the whole stays within the file system's 255 bytes); they
are removed on errors, Ctrl-C, SIGTERM and SIGHUP, and only ``kill -9`` (or a
power cut) can leave one behind.
"""

from __future__ import annotations

import errno
import io
import os
import stat
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..errors import OutputError

Writer = Callable[[io.BufferedWriter], None]

NAME_MAX = 255
"""The longest file name (in bytes) of the file systems Linux uses."""
_TEMP_EXTRA = len(".") + len(".") + 8 + len(".tmp")  # around NAME in .NAME.XXXXXXXX.tmp


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return NAME_MAX


def resolve_output(path: str | os.PathLike) -> Path:
    """The file a write to ``path`` replaces: ``path`` itself, or where a symbolic
    link at ``path`` points."""
    p = Path(path)
    try:
        if os.path.islink(p):
            return Path(os.path.realpath(p))
    except (OSError, ValueError):  # a name too long, say: reported by check_writable
        pass
    return p


def check_writable(path: str | os.PathLike) -> Path:
    """Fail early, before any work, when ``path`` cannot be written; the file a
    write replaces (see :func:`resolve_output`)."""
    given = Path(path)
    p = resolve_output(given)
    shown = given if p == given else f"{given} (a link to {p})"
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"{shown}: the folder {folder} does not exist")
    name_max = _name_max(folder)
    if len(os.fsencode(p.name)) > name_max:
        raise OutputError(
            f"{shown}: the file name is {len(os.fsencode(p.name))} bytes long; "
            f"the file system allows at most {name_max}"
        )
    try:
        st = os.stat(p)
    except FileNotFoundError:
        st = None
    except OSError as e:
        raise OutputError(f"{shown}: cannot write: {e.strerror or e}") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{shown}: expected a file path, got a directory")
        if not stat.S_ISREG(st.st_mode):
            raise OutputError(
                f"{shown}: not a regular file ({_kind(st.st_mode)}): only regular files "
                "are replaced"
            )
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{shown}: the folder {folder} is not writable")
    if st is not None and not os.access(p, os.W_OK):
        raise OutputError(f"{shown}: the file is not writable")
    return p


def check_outputs(paths: Sequence[str | os.PathLike]) -> list[Path]:
    """:func:`check_writable` for each of one run's outputs, that no two of them
    are the same file, and that a temporary file can be made beside each."""
    seen: dict[str, str] = {}
    out = []
    for path in paths:
        p = check_writable(path)
        key = os.path.normcase(os.path.abspath(p))
        if key in seen:
            raise OutputError(
                f"{path}: the same file as the output {seen[key]}: give each output its own path"
            )
        seen[key] = os.fspath(path)
        fd, tmp = _temporary(p, path)
        os.close(fd)
        _remove(tmp)
        out.append(p)
    return out


def _kind(mode: int) -> str:
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _mkstemp(folder: Path, prefix: str, suffix: str) -> tuple[int, str]:
    """``tempfile.mkstemp(suffix, prefix, folder)``: a new file, mode 0600, opened
    exclusively, named PREFIX + 8 random letters + SUFFIX (without importing
    tempfile and random: they cost a hundredth of a second of every start)."""
    flags = os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    flags |= getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        path = os.path.join(folder, f"{prefix}{os.urandom(5).hex()[:8]}{suffix}")
        try:
            return os.open(path, flags, 0o600), os.path.abspath(path)
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no unused temporary file name", str(folder))


def _temporary(p: Path, shown: object) -> tuple[int, str]:
    """A new temporary file beside ``p``: (descriptor, path)."""
    folder = p.parent if str(p.parent) else Path(".")
    name = p.name
    room = _name_max(folder) - _TEMP_EXTRA
    while len(os.fsencode(name)) > room:
        name = name[:-1]
    try:
        return _mkstemp(folder, f".{name}.", ".tmp")
    except OSError as e:
        raise OutputError(
            f"{shown}: cannot create a temporary file in {folder}: {e.strerror or e}"
        ) from None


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


def write_atomic(path: str | os.PathLike, write: Writer) -> None:
    """Call ``write(f)`` on a temporary file beside ``path``, then move it into place."""
    write_all([(path, write)])


def write_all(outputs: Sequence[tuple[str | os.PathLike, Writer]]) -> None:
    """Write several outputs as one: each ``write(f)`` goes to a temporary file
    beside its path; only when all succeeded are they renamed into place. On any
    failure (an exception, a signal turned into one) every temporary file is
    removed and every existing file is as it was."""
    paths = check_outputs([path for path, _ in outputs])
    temps: list[str] = []
    try:
        for (given, write), p in zip(outputs, paths):
            fd, tmp = _temporary(p, given)
            temps.append(tmp)
            try:
                with os.fdopen(fd, "wb") as f:
                    write(f)
                    f.flush()
                    os.fsync(f.fileno())
                _copy_mode(p, tmp)
            except OSError as e:
                raise OutputError(f"{given}: cannot write: {e.strerror or e}") from None
        _rename_all(list(zip(temps, paths, [given for given, _ in outputs])))
    finally:
        for tmp in temps:
            _remove(tmp)


def _copy_mode(p: Path, tmp: str) -> None:
    """The permissions the file will have: the replaced file's, else 0666 - umask."""
    try:
        os.chmod(tmp, p.stat().st_mode & 0o777)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
    except OSError:
        pass


def _rename_all(moves: list[tuple[str, Path, object]]) -> None:
    """Rename every temporary file over its output; if one rename fails, put back
    the outputs already replaced (from hard links made first) and remove the
    ones that did not exist."""
    done: list[tuple[Path, bool, str | None]] = []  # output, existed, its hard link
    try:
        for tmp, p, given in moves:
            existed, backup = p.exists(), None
            if existed and len(moves) > 1:
                fd, backup = _temporary(p, given)
                os.close(fd)
                try:
                    os.unlink(backup)
                    os.link(p, backup)
                except OSError:
                    _remove(backup)
                    backup = None  # no hard links here: this file cannot be put back
            try:
                os.replace(tmp, p)
            except OSError as e:
                if backup is not None:
                    _remove(backup)
                raise OutputError(f"{given}: cannot write: {e.strerror or e}") from None
            done.append((p, existed, backup))
    except BaseException:
        for p, existed, backup in reversed(done):
            try:
                if backup is not None:
                    os.replace(backup, p)
                elif not existed:
                    os.unlink(p)
            except OSError:
                pass
        raise
    finally:
        for _, _, backup in done:
            if backup is not None:
                _remove(backup)


def _remove(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def png_writer(rgba: np.ndarray) -> Writer:
    """A writer of an (H, W, 4) or (H, W, 3) uint8 array as a PNG, row 0 at the top:
    8-bit RGBA or RGB, rows unfiltered, deflated by zlib at level 6 (PNG 1.2's
    IHDR, IDAT and IEND chunks alone). Written here rather than by Pillow: a
    rendered image is mostly flat, where unfiltered rows compress as small as
    Pillow's adaptive filters at a third of the time, and the command's start
    does not import Pillow."""
    import zlib

    arr = np.ascontiguousarray(rgba, dtype=np.uint8)
    if arr.ndim != 3 or arr.shape[2] not in (3, 4):
        raise ValueError(f"expected an (H, W, 4) or (H, W, 3) array, got shape {arr.shape}")
    h, w, c = arr.shape
    rows = np.zeros((h, w * c + 1), np.uint8)  # filter type 0 (None) before each row
    rows[:, 1:] = arr.reshape(h, w * c)

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return len(data).to_bytes(4, "big") + body + zlib.crc32(body).to_bytes(4, "big")

    header = w.to_bytes(4, "big") + h.to_bytes(4, "big") + bytes((8, 6 if c == 4 else 2, 0, 0, 0))
    data = (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
        + chunk(b"IEND", b"")
    )
    return lambda f: f.write(data)


def png16_writer(values: np.ndarray) -> Writer:
    """A writer of an (H, W) uint16 array as a 16-bit grayscale PNG (Pillow's mode
    ``I;16``), row 0 at the top: a depth map as datasets store it."""
    from PIL import Image as PILImage

    arr = np.ascontiguousarray(values, dtype="<u2")  # little-endian: Pillow's I;16
    img = PILImage.fromarray(arr)
    assert img.mode == "I;16"
    return lambda f: img.save(f, format="PNG")


def npy_writer(array: np.ndarray) -> Writer:
    return lambda f: np.save(f, array)


def save_png(path: str | os.PathLike, rgba: np.ndarray) -> None:
    """An (H, W, 4) or (H, W, 3) uint8 array as a PNG, row 0 at the top."""
    write_atomic(path, png_writer(rgba))


_WITH_ALPHA = ("PNG", "WEBP", "TIFF")
"""Formats written with the alpha channel; the others get RGB (alpha dropped)."""


def image_format(path: str | os.PathLike) -> str:
    """The Pillow format the suffix of ``path`` names (``out.jpg``: JPEG); PNG for a
    name without a suffix. A suffix Pillow cannot write is an OutputError, before
    any work is done: never PNG bytes under another format's name."""
    suffix = Path(path).suffix.lower()
    if not suffix or suffix == ".png":  # without registered_extensions(): it loads every plugin
        return "PNG"
    from PIL import Image as PILImage

    fmt = PILImage.registered_extensions().get(suffix)
    if fmt is None or fmt not in PILImage.SAVE:
        raise OutputError(
            f"{path}: expected an image file name Pillow can write (.png, .jpg, .webp, .tiff, "
            f".bmp, ...), got the suffix {suffix!r}"
        )
    return fmt


def image_writer(path: str | os.PathLike, rgba: np.ndarray) -> Writer:
    """A writer of an (H, W, 4) uint8 array in the format the suffix of ``path`` names
    (:func:`image_format`), row 0 at the top: with alpha for PNG, WebP and TIFF, RGB
    for the others (JPEG at quality 95 without chroma subsampling, WebP lossless)."""
    from PIL import Image as PILImage

    fmt = image_format(path)
    if fmt == "PNG":
        return png_writer(rgba)
    arr = np.ascontiguousarray(rgba)
    img = PILImage.fromarray(arr, "RGBA" if arr.shape[2] == 4 else "RGB")
    if fmt not in _WITH_ALPHA:
        img = img.convert("RGB")
    options = {"JPEG": {"quality": 95, "subsampling": 0}, "WEBP": {"lossless": True}}.get(fmt, {})
    return lambda f: img.save(f, format=fmt, **options)


def save_image(path: str | os.PathLike, rgba: np.ndarray) -> None:
    """:func:`image_writer`'s file, written atomically."""
    write_atomic(path, image_writer(path, rgba))


def save_npy(path: str | os.PathLike, array: np.ndarray) -> None:
    write_atomic(path, npy_writer(array))


def save_text(path: str | os.PathLike, text: str) -> None:
    data = text.encode("utf-8")
    write_atomic(path, lambda f: f.write(data))
