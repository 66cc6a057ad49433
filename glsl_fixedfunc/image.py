"""The result type of every renderer: :class:`Image`.

Kept apart from the renderer so that the software references (the float64
rasterizer, the analytic truth, the spec equations) return the same type
without importing moderngl.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .output import save_npy, save_png


@dataclass(frozen=True, eq=False)
class Image:
    """A rendered image: ``color`` (H, W, 4) uint8 RGBA and ``depth`` (H, W) float32
    window depth in [0, 1], row 0 at the top; ``float_color`` (H, W, 4) float32
    where a float render target was asked for."""

    color: np.ndarray
    depth: np.ndarray
    float_color: np.ndarray | None = None

    @property
    def size(self) -> tuple[int, int]:
        return (int(self.color.shape[1]), int(self.color.shape[0]))

    def save(self, path: str | os.PathLike) -> None:
        """Write the color as a PNG, atomically."""
        save_png(path, self.color)

    def save_depth(self, path: str | os.PathLike) -> None:
        save_npy(path, self.depth)

    def save_float(self, path: str | os.PathLike) -> None:
        if self.float_color is None:
            raise ValueError("this image was rendered without a float target")
        save_npy(path, self.float_color)
