"""Animations that keep every frame: animated GIF and MP4 from a list of frames.

**GIF.** Pillow's GIF writer drops a frame identical to the one before it (it
adds its duration to the previous one, whatever ``save_all`` is told), so a
turntable of a symmetric object, or a held frame, would lose frames. Here the
file is put together block by block (GIF89a: the logical screen, the
NETSCAPE2.0 loop, then per frame a graphic control extension with its delay
and disposal 1, "leave in place", and the image with its own local color
table), each frame's pixels and palette quantized and LZW-encoded by Pillow:
every frame given is one frame of the file. Each frame gets its own 256-color
palette by Pillow's maximum-coverage quantizer, which spends its colors on a
highlight's gradient where the median cut Pillow uses by default leaves it a
handful of bands (see :data:`GIF_QUANTIZER` and docs/GUIDE.md for what was
measured).

**MP4.** Written by an ffmpeg: the one of ``imageio-ffmpeg`` (``pip install
'glsl-fixedfunc[video]'``, whose wheel carries the binary) or an ``ffmpeg`` on
``PATH``; H.264 in yuv420p at CRF 18 (a frame of odd width or height padded by
a column or row of black), one output frame for each frame given.

Both are written atomically (:func:`~glsl_fixedfunc.output.files.write_atomic`).
"""

from __future__ import annotations

import io
import os
import shutil
import struct
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import OutputError
from .files import write_atomic

ANIMATION_SUFFIXES = (".gif", ".mp4")
"""The animated outputs: a GIF, or an MP4 where an ffmpeg is installed."""

GIF_QUANTIZER = "maxcoverage"
"""How each GIF frame gets its 256 colors: Pillow's ``Quantize.MAXCOVERAGE``."""

MP4_CRF = 18
"""The H.264 constant rate factor of an MP4 (18: visually lossless for renders)."""

VIDEO_INSTALL = (
    "pip install 'glsl-fixedfunc[video]' (imageio-ffmpeg, which carries an ffmpeg) or "
    "install an ffmpeg on PATH"
)


def frame_arrays(frames: Sequence[Any]) -> list[np.ndarray]:
    """(H, W, 3) uint8 arrays of ``frames`` (Images or (H, W, 4)/(H, W, 3) uint8
    arrays, all of one size), alpha dropped."""
    out: list[np.ndarray] = []
    for i, frame in enumerate(frames):
        a = np.asarray(getattr(frame, "color", frame))
        if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in (3, 4):
            raise OutputError(
                f"frames[{i}]: expected an Image or an (H, W, 4) or (H, W, 3) uint8 array, "
                f"got shape {a.shape} and {a.dtype}"
            )
        if out and a.shape[:2] != out[0].shape[:2]:
            raise OutputError(
                f"frames[{i}]: expected frames of one size, {out[0].shape[1]}x"
                f"{out[0].shape[0]} as frames[0], got {a.shape[1]}x{a.shape[0]}"
            )
        out.append(np.ascontiguousarray(a[..., :3]))
    if not out:
        raise OutputError("frames: expected at least one frame, got none")
    return out


def quantized(frame: np.ndarray) -> Any:
    """One frame as a Pillow "P" image of at most 256 colors (:data:`GIF_QUANTIZER`)."""
    from PIL import Image as PILImage

    return PILImage.fromarray(frame, "RGB").quantize(256, method=PILImage.Quantize.MAXCOVERAGE)


def _gif_image_block(frame: Any) -> tuple[bytes, bytes]:
    """The local color table and the image data (LZW minimum code size and its
    sub-blocks) of one "P" frame, taken from the single-image GIF Pillow writes."""
    buf = io.BytesIO()
    frame.save(buf, format="GIF", interlace=False)
    data = buf.getvalue()
    packed = data[10]
    pos = 13
    table = b""
    if packed & 0x80:  # the global color table of the single image
        size = 3 * 2 ** ((packed & 7) + 1)
        table, pos = data[pos : pos + size], pos + size
    while data[pos] == 0x21:  # extensions: skipped
        pos += 2
        while data[pos]:
            pos += data[pos] + 1
        pos += 1
    if data[pos] != 0x2C or data[pos + 9] & 0x40:  # no image, or an interlaced one
        raise OutputError("GIF: Pillow wrote no plain image block")  # pragma: no cover
    descriptor = data[pos : pos + 10]
    pos += 10
    if descriptor[9] & 0x80:  # a local table of its own
        size = 3 * 2 ** ((descriptor[9] & 7) + 1)
        table, pos = data[pos : pos + size], pos + size
    start = pos
    pos += 1  # LZW minimum code size
    while data[pos]:
        pos += data[pos] + 1
    return table, data[start : pos + 1]


def gif_bytes(frames: Sequence[np.ndarray], duration_ms: float) -> bytes:
    """An animated GIF that loops, one frame for each of ``frames`` ((H, W, 3)
    uint8), each shown ``duration_ms`` (in GIF's hundredths of a second, at
    least 2: browsers slow shorter delays down to 10)."""
    h, w = frames[0].shape[:2]
    delay = max(int(round(duration_ms / 10.0)), 2)
    out = [b"GIF89a", struct.pack("<HHBBB", w, h, 0, 0, 0)]
    out.append(b"!\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")  # loop for ever
    for frame in frames:
        table, image = _gif_image_block(quantized(frame))
        bits = max(int(np.log2(len(table) // 3)) - 1, 0) if table else 0
        out.append(struct.pack("<BBBBHBB", 0x21, 0xF9, 4, 1 << 2, delay, 0, 0))
        flags = (0x80 | bits) if table else 0
        out.append(b"," + struct.pack("<HHHHB", 0, 0, w, h, flags) + table + image)
    out.append(b";")
    return b"".join(out)


def save_gif(path: str | os.PathLike, frames: Sequence[Any], duration_ms: float) -> None:
    """``frames`` (Images or uint8 arrays) as an animated GIF, every frame kept,
    written atomically (alpha dropped)."""
    data = gif_bytes(frame_arrays(frames), duration_ms)
    write_atomic(path, lambda f: f.write(data))


def ffmpeg_exe() -> str | None:
    """The ffmpeg to encode MP4 with: imageio-ffmpeg's, else one on PATH, else None."""
    try:
        import imageio_ffmpeg
    except ImportError:
        return shutil.which("ffmpeg")
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return shutil.which("ffmpeg")


def check_animation(path: str | os.PathLike) -> str:
    """The kind of animation ``path`` names ("gif" or "mp4"), checked before any
    work: an MP4 without an ffmpeg is an OutputError naming what to install."""
    suffix = Path(path).suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise OutputError(f"{path}: expected an animation file name (.gif or .mp4)")
    if suffix == ".mp4" and ffmpeg_exe() is None:
        raise OutputError(f"{path}: writing MP4 needs an ffmpeg: {VIDEO_INSTALL}")
    return suffix[1:]


def save_mp4(path: str | os.PathLike, frames: Sequence[Any], fps: float) -> None:
    """``frames`` as an H.264 MP4 at ``fps``, one video frame per frame, written
    atomically; an OutputError naming what to install where there is no ffmpeg,
    or with ffmpeg's message where it fails."""
    arrays = frame_arrays(frames)
    exe = ffmpeg_exe()
    if exe is None:
        raise OutputError(f"{path}: writing MP4 needs an ffmpeg: {VIDEO_INSTALL}")
    h, w = arrays[0].shape[:2]
    with tempfile.TemporaryDirectory(prefix="glsl-fixedfunc-") as tmp:
        video = os.path.join(tmp, "out.mp4")
        command = [
            exe, "-y", "-hide_banner", "-loglevel", "error", "-f", "rawvideo",
            "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", f"{fps:g}", "-i", "-",
            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-fps_mode", "passthrough",
            "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", str(MP4_CRF),
            "-movflags", "+faststart", video,
        ]  # fmt: skip
        run = subprocess.run(command, input=b"".join(a.tobytes() for a in arrays),
                             capture_output=True, check=False)  # fmt: skip
        if run.returncode != 0 or not os.path.exists(video):
            message = run.stderr.decode("utf-8", "replace").strip().splitlines()
            raise OutputError(
                f"{path}: ffmpeg failed: {message[-1] if message else run.returncode}"
            )
        with open(video, "rb") as src:
            write_atomic(path, lambda f: shutil.copyfileobj(src, f))


def save_animation(path: str | os.PathLike, frames: Sequence[Any], fps: float = 12.0) -> None:
    """``frames`` (Images, e.g. of :func:`~glsl_fixedfunc.geometry.framing.orbit`
    rendered, or uint8 arrays) as an animated ``.gif`` or ``.mp4``, by suffix,
    at ``fps`` frames per second, every frame kept."""
    if not (isinstance(fps, (int, float)) and 0 < fps < float("inf")):
        raise OutputError(f"fps: expected a number > 0, got {fps!r}")
    if check_animation(path) == "gif":
        save_gif(path, frames, 1000.0 / fps)
    else:
        save_mp4(path, frames, fps)
