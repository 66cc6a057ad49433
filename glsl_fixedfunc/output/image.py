"""The result type of every renderer: :class:`Image` (also exported as ``RenderResult``,
a name that does not clash with ``PIL.Image``).

Kept apart from the renderer so that the software references (the float64
rasterizer, the analytic truth, the spec equations) return the same type
without importing moderngl.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .files import save_image, save_npy

DEPTH_KINDS = ("window", "eye")


@dataclass(frozen=True, eq=False)
class Image:
    """A rendered image: ``color`` (H, W, 4) uint8 RGBA and ``depth`` (H, W) float32
    window depth in [0, 1], row 0 at the top; ``float_color`` (H, W, 4) float32
    where a float render target was asked for; ``camera`` the camera it was drawn
    with, whose :attr:`projection` gives :attr:`eye_depth`.

    ``np.asarray(image)`` is the color array; a notebook shows the image
    (``_repr_png_``); :meth:`to_pil` gives a PIL image.
    """

    color: np.ndarray
    depth: np.ndarray
    float_color: np.ndarray | None = None
    camera: Any = field(default=None, kw_only=True, repr=False)

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in pixels."""
        return (int(self.color.shape[1]), int(self.color.shape[0]))

    @cached_property
    def projection(self) -> np.ndarray | None:
        """The 4x4 projection matrix (row-major, eye -> clip) the image was drawn with."""
        if self.camera is None:
            return None
        from ..model.transforms import projection_matrix

        return projection_matrix(self.camera, *self.size)

    @cached_property
    def eye_depth(self) -> np.ndarray:
        """(H, W) float32: each pixel's distance along the view axis in scene units
        (-z in eye coordinates), 0 where nothing was drawn.

        Exact for any projection: the pixel center's window coordinates
        (x_w, y_w, depth) are taken back to normalized device coordinates
        (OpenGL 2.1 section 2.11.1, depth range [0, 1]) and through the inverse
        projection, in float64. Its precision is the depth buffer's.
        """
        if self.projection is None:
            raise ValueError("this image carries no camera: its eye depth is unknown")
        h, w = self.depth.shape
        inv = np.linalg.inv(np.asarray(self.projection, np.float64))
        x = (2.0 * (np.arange(w) + 0.5) / w - 1.0)[None, :]
        y = (1.0 - 2.0 * (np.arange(h) + 0.5) / h)[:, None]  # row 0 is the top
        z = 2.0 * self.depth.astype(np.float64) - 1.0
        ze = inv[2, 0] * x + inv[2, 1] * y + inv[2, 2] * z + inv[2, 3]
        we = inv[3, 0] * x + inv[3, 1] * y + inv[3, 2] * z + inv[3, 3]
        with np.errstate(divide="ignore", invalid="ignore"):
            distance = -ze / we
        drawn = self.depth < 1.0
        return np.where(drawn, distance, 0.0).astype(np.float32)

    def depth_of(self, kind: str) -> np.ndarray:
        """``depth`` ("window") or ``eye_depth`` ("eye")."""
        if kind not in DEPTH_KINDS:
            raise ValueError(f"depth kind: expected one of {', '.join(DEPTH_KINDS)}, got {kind!r}")
        return self.depth if kind == "window" else self.eye_depth

    def to_pil(self) -> Any:
        """The color as a PIL image (RGBA)."""
        from PIL import Image as PILImage

        return PILImage.fromarray(np.ascontiguousarray(self.color), "RGBA")

    def _repr_png_(self) -> bytes:
        """PNG bytes, for notebooks (IPython's rich display)."""
        buf = io.BytesIO()
        self.to_pil().save(buf, format="PNG")
        return buf.getvalue()

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        a = self.color if dtype is None else self.color.astype(dtype)
        return np.array(a, copy=True) if copy else a

    def save(self, path: str | os.PathLike) -> None:
        """Write the color atomically in the format the file name's suffix names
        (PNG, JPEG, ...: see :func:`glsl_fixedfunc.output.files.image_format`)."""
        save_image(path, self.color)

    def save_depth(self, path: str | os.PathLike, kind: str = "window") -> None:
        """Write the window depth (or with ``kind="eye"`` the eye depth) as .npy."""
        save_npy(path, self.depth_of(kind))

    def save_float(self, path: str | os.PathLike) -> None:
        """Write :attr:`float_color` (RGBA float32, before quantization) to ``path``
        as ``.npy``, atomically; a ValueError where the image has none."""
        if self.float_color is None:
            raise ValueError("this image was rendered without a float target")
        save_npy(path, self.float_color)


RenderResult = Image
"""The same class under a name that does not clash with ``PIL.Image``."""
