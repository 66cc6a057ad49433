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

from .files import png16_writer, save_image, save_npy, write_atomic

DEPTH_KINDS = ("window", "eye", "distance")
"""What a depth output holds: window depth in [0, 1], eye depth (along the view
axis) or the distance from the eye along each pixel's ray, both in scene units."""

DEPTH_PNG_MAX = 65535
"""The largest value a 16-bit depth PNG holds; deeper pixels are clipped to it."""


def depth_png_values(depth: np.ndarray, scale: float = 1.0) -> tuple[np.ndarray, int]:
    """Metric depth (scene units taken as metres, 0 where nothing was drawn) as a
    dataset's 16-bit depth PNG stores it: ``round(depth * 1000 / scale)`` as
    uint16, so that a stored value times ``scale`` is millimetres (BOP's
    ``depth_scale``; ``scale=0.1`` stores tenths of a millimetre). Values above
    :data:`DEPTH_PNG_MAX` are clipped to it; the second result counts them.
    """
    if not (isinstance(scale, (int, float)) and np.isfinite(scale) and scale > 0):
        raise ValueError(f"depth scale: expected a number of millimetres > 0, got {scale!r}")
    values = np.rint(np.asarray(depth, np.float64) * (1000.0 / float(scale)))
    clipped = int(np.count_nonzero(values > DEPTH_PNG_MAX))
    return np.clip(values, 0, DEPTH_PNG_MAX).astype(np.uint16), clipped


def normal_map_values(normal: np.ndarray) -> np.ndarray:
    """Unit normals (H, W, 3) as a normal map's 8-bit RGBA: each component's
    [-1, 1] mapped to [0, 255] (``round((n + 1) * 127.5)``), alpha 255 where a
    normal was drawn and 0 where none was (a zero vector)."""
    n = np.asarray(normal, np.float64)
    rgba = np.empty((*n.shape[:2], 4), np.uint8)
    rgba[..., :3] = np.rint(np.clip((n + 1.0) * 127.5, 0.0, 255.0))
    rgba[..., 3] = np.where((n != 0.0).any(axis=2), 255, 0)
    return rgba


def instance_stats(ids: np.ndarray, count: int) -> list[dict[str, Any]]:
    """Per object 1..``count`` of an index image (``Image.instance``): its
    ``index``, visible ``pixels`` and ``bbox``, the [x_min, y_min, x_max, y_max]
    of its pixels (inclusive, row 0 at the top; null where it has none)."""
    ids = np.asarray(ids)
    pixels = np.bincount(ids.ravel(), minlength=count + 1)
    lo = np.full((count + 1, 2), np.iinfo(np.int64).max, np.int64)
    hi = np.full((count + 1, 2), -1, np.int64)
    ys, xs = np.nonzero(ids)
    k = ids[ys, xs].astype(np.int64)
    inside = k <= count  # markers of show_lights come after the scene's objects
    k, yx = k[inside], np.stack([xs[inside], ys[inside]], axis=1)
    np.minimum.at(lo, k, yx)
    np.maximum.at(hi, k, yx)
    return [
        {
            "index": i,
            "pixels": int(pixels[i]),
            "bbox": [int(lo[i, 0]), int(lo[i, 1]), int(hi[i, 0]), int(hi[i, 1])]
            if pixels[i]
            else None,
        }
        for i in range(1, count + 1)
    ]


def depth_clip_message(path: object, clipped: int, scale: float) -> str:
    """The one warning for a depth PNG some of whose pixels were clipped."""
    deepest = DEPTH_PNG_MAX * float(scale) / 1000.0
    return (
        f"{path}: {clipped} pixels deeper than {deepest:g} scene units (65535 x "
        f"{float(scale):g} mm) clipped to 65535; a larger --depth-scale keeps them"
    )


def shadings_of(scene: Any) -> str:
    """The shading modes a scene's objects are drawn in, each once in the order
    of the objects (an object's own ``shading``, else the scene's): ``"phong"``,
    or ``"flat,gouraud,phong"``."""
    modes = [getattr(o, "shading", None) or scene.shading for o in scene.objects]
    return ",".join(dict.fromkeys(modes)) or scene.shading


def default_depth_kind(path: str | os.PathLike | None) -> str:
    """The depth kind a file gets where none is asked for: eye depth for a 16-bit
    PNG, window depth for ``.npy``."""
    return "eye" if path is not None and str(path).lower().endswith(".png") else "window"


@dataclass(frozen=True, eq=False)
class Image:
    """A rendered image: ``color`` (H, W, 4) uint8 RGBA and ``depth`` (H, W) float32
    window depth in [0, 1], row 0 at the top; ``float_color`` (H, W, 4) float32
    where a float render target was asked for; ``camera`` the camera it was drawn
    with, whose :attr:`projection` gives :attr:`eye_depth`; ``shading`` the
    shading modes its objects were drawn in (:func:`shadings_of`).
    ``instance`` (H, W) uint16 where ``output.instance`` asked for it: the 1-based
    index of the object drawn at each pixel (its place in ``scene.objects``), 0
    where none is; never blended, with MSAA sample 0's (the sample the depth is
    resolved from), with the post filter the unfiltered frame's. ``normal``
    (H, W, 3) float32 where ``output.normal`` asked for it: the unit normal the
    lighting used at each pixel, in eye space or ``output.normal_space``, (0, 0, 0)
    where nothing is drawn; with MSAA sample 0's, with the post filter unfiltered.

    ``np.asarray(image)`` is the color array; a notebook shows the image
    (``_repr_png_``); :meth:`to_pil` gives a PIL image.
    """

    color: np.ndarray
    depth: np.ndarray
    float_color: np.ndarray | None = None
    camera: Any = field(default=None, kw_only=True, repr=False)
    shading: str | None = field(default=None, kw_only=True, repr=False)
    instance: np.ndarray | None = field(default=None, kw_only=True, repr=False)
    normal: np.ndarray | None = field(default=None, kw_only=True, repr=False)

    def __repr__(self) -> str:
        """Short: ``Image(512x512, shading='phong')``, with ``float_color`` where it
        has one; never the arrays."""
        w, h = self.size
        parts = [f"{w}x{h}"]
        if self.shading is not None:
            parts.append(f"shading={self.shading!r}")
        if self.float_color is not None:
            parts.append("float_color")
        if self.camera is None:
            parts.append("no camera")
        return f"{type(self).__name__}({', '.join(parts)})"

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

    @cached_property
    def ray_distance(self) -> np.ndarray:
        """(H, W) float32: each pixel's distance from the eye along its ray through
        the pixel center in scene units, 0 where nothing was drawn.

        The ray's direction is taken through the inverse projection (the pixel
        center at the near and the far plane, in float64), and the distance is
        :attr:`eye_depth` divided by the cosine between the ray and the view axis:
        the distance from the eye for a perspective camera, from the plane z = 0
        of eye coordinates for an orthographic one.
        """
        if self.projection is None:
            raise ValueError("this image carries no camera: its ray distance is unknown")
        h, w = self.depth.shape
        inv = np.linalg.inv(np.asarray(self.projection, np.float64))
        x = np.broadcast_to((2.0 * (np.arange(w) + 0.5) / w - 1.0)[None, :], (h, w))
        y = np.broadcast_to((1.0 - 2.0 * (np.arange(h) + 0.5) / h)[:, None], (h, w))
        ends = []
        for z in (-1.0, 1.0):
            ndc = np.stack([x, y, np.full((h, w), z), np.ones((h, w))], axis=-1)
            e = ndc @ inv.T
            ends.append(e[..., :3] / e[..., 3:4])
        d = ends[1] - ends[0]
        secant = np.linalg.norm(d, axis=-1) / np.abs(d[..., 2])
        drawn = self.depth < 1.0
        return np.where(drawn, self.eye_depth.astype(np.float64) * secant, 0.0).astype(np.float32)

    def depth_of(self, kind: str) -> np.ndarray:
        """``depth`` ("window"), ``eye_depth`` ("eye") or ``ray_distance`` ("distance")."""
        if kind not in DEPTH_KINDS:
            raise ValueError(f"depth kind: expected one of {', '.join(DEPTH_KINDS)}, got {kind!r}")
        if kind == "window":
            return self.depth
        return self.eye_depth if kind == "eye" else self.ray_distance

    def depth_png(self, kind: str = "eye", scale: float = 1.0) -> tuple[np.ndarray, int]:
        """The (H, W) uint16 values of a 16-bit depth PNG of ``kind`` ("eye" or
        "distance"), in units of ``scale`` millimetres, and how many were clipped
        (:func:`depth_png_values`)."""
        if kind not in ("eye", "distance"):
            raise ValueError(
                f"depth kind: a 16-bit depth PNG holds eye or distance, got {kind!r} "
                "(window depth goes to .npy)"
            )
        return depth_png_values(self.depth_of(kind), scale)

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

    def save_depth(
        self, path: str | os.PathLike, kind: str | None = None, scale: float = 1.0
    ) -> None:
        """Write the depth atomically: a ``.png`` name gets a 16-bit grayscale PNG
        of eye depth (or ``kind="distance"``) in units of ``scale`` millimetres
        (:meth:`depth_png`; a UserWarning says how many pixels were clipped), any
        other name float32 ``.npy`` of window depth (or ``kind="eye"`` or
        ``"distance"``, in scene units)."""
        kind = default_depth_kind(path) if kind is None else kind
        if str(path).lower().endswith(".png"):
            values, clipped = self.depth_png(kind, scale)
            write_atomic(path, png16_writer(values))
            if clipped:
                import warnings

                warnings.warn(depth_clip_message(path, clipped, scale), UserWarning, stacklevel=2)
        else:
            save_npy(path, self.depth_of(kind))

    def save_float(self, path: str | os.PathLike) -> None:
        """Write :attr:`float_color` (RGBA float32, before quantization) to ``path``
        as ``.npy``, atomically; a ValueError where the image has none."""
        if self.float_color is None:
            raise ValueError("this image was rendered without a float target")
        save_npy(path, self.float_color)


RenderResult = Image
"""The same class under a name that does not clash with ``PIL.Image``."""
