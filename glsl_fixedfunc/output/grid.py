"""Pictures side by side: :func:`grid` lays images out in rows and columns, each
with its label, the way slides compare flat, Gouraud and Phong shading.

The cells are the images' own pixels, unchanged; a label goes in a band of its
own under (or above) its cell, or is drawn over the cell's top rows
(``label_position="over"``), in PIL's default font.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import UsageError
from .image import Image

LABEL_POSITIONS = ("below", "above", "over")
"""Where :func:`grid` puts a cell's label: in a band under it, above it, or on it."""

GAP = 4
"""Pixels of background between cells."""

BACKGROUND = (255, 255, 255, 255)
"""The grid's background and the label bands' color (opaque white)."""

INK = (0, 0, 0, 255)
"""The labels' color in a band (over a cell: white, outlined in black)."""


def _cell(item: Any, index: int) -> tuple[np.ndarray, np.ndarray | None]:
    """An item's (H, W, 4) uint8 color and its window depth (None for an array)."""
    if isinstance(item, Image):
        return np.asarray(item.color), np.asarray(item.depth)
    a = np.asarray(item)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in (3, 4):
        raise UsageError(
            f"images[{index}]: expected an Image or an (H, W, 4) or (H, W, 3) uint8 array, "
            f"got {type(item).__name__} of shape {getattr(a, 'shape', ())} and {a.dtype}"
        )
    if a.shape[2] == 3:
        a = np.concatenate([a, np.full(a.shape[:2] + (1,), 255, np.uint8)], axis=2)
    return a, None


def _font() -> Any:
    from PIL import ImageFont

    return ImageFont.load_default()


def label_height() -> int:
    """The height in pixels of a label band: the default font's line and 3 pixels
    above and below."""
    from PIL import Image as PILImage
    from PIL import ImageDraw

    draw = ImageDraw.Draw(PILImage.new("RGBA", (1, 1)))
    top, bottom = draw.textbbox((0, 0), "Ag|", font=_font())[1::2]
    return int(bottom - top) + 6


def grid(
    images: Sequence[Any],
    labels: Sequence[str] | None = None,
    columns: int | None = None,
    *,
    label_position: str = "below",
) -> Image:
    """``images`` (:class:`Image` objects or uint8 RGBA/RGB arrays, all of one size)
    side by side, ``columns`` to a row (default: all in one row), left to right
    and top to bottom, :data:`GAP` pixels apart on :data:`BACKGROUND`.

    ``labels``: one text per image, centered in a band under its cell
    (``label_position="below"``, the default), above it (``"above"``) or
    drawn over the cell's top rows (``"over"``, which changes those pixels).
    Returns an :class:`Image` (``_repr_png_`` for notebooks, ``save``,
    ``to_pil``) whose ``depth`` is each cell's window depth where the cells
    are Images and 1 (nothing drawn) elsewhere; it carries no camera.
    """
    items = list(images)
    if not items:
        raise UsageError("images: expected at least one image, got none")
    cells = [_cell(item, i) for i, item in enumerate(items)]
    h, w = cells[0][0].shape[:2]
    for i, (color, _) in enumerate(cells):
        if color.shape[:2] != (h, w):
            raise UsageError(
                f"images[{i}]: expected images of one size, {w}x{h} as images[0], "
                f"got {color.shape[1]}x{color.shape[0]}"
            )
    if labels is not None:
        labels = [str(t) for t in labels]
        if len(labels) != len(items):
            raise UsageError(
                f"labels: expected one label per image ({len(items)}), got {len(labels)}"
            )
    if label_position not in LABEL_POSITIONS:
        raise UsageError(
            f"label_position: expected one of {', '.join(LABEL_POSITIONS)}, got {label_position!r}"
        )
    n = len(items)
    cols = n if columns is None else columns
    if isinstance(cols, bool) or not isinstance(cols, (int, np.integer)) or cols < 1:
        raise UsageError(f"columns: expected a whole number >= 1, got {columns!r}")
    cols = min(int(cols), n)
    rows = -(-n // cols)
    band = label_height() if labels is not None and label_position != "over" else 0
    cell_h = h + band
    top = band if label_position == "above" else 0  # the image's offset inside its cell
    width = cols * w + (cols - 1) * GAP
    height = rows * cell_h + (rows - 1) * GAP
    color = np.empty((height, width, 4), np.uint8)
    color[:] = BACKGROUND
    depth = np.ones((height, width), np.float32)
    origins = []
    for k, (c, d) in enumerate(cells):
        x0 = (k % cols) * (w + GAP)
        y0 = (k // cols) * (cell_h + GAP)
        color[y0 + top : y0 + top + h, x0 : x0 + w] = c
        if d is not None:
            depth[y0 + top : y0 + top + h, x0 : x0 + w] = d
        origins.append((x0, y0))
    if labels is not None:
        color = _draw_labels(color, labels, origins, w, h, band, label_position)
    return Image(color, depth)


def _draw_labels(
    color: np.ndarray,
    labels: list[str],
    origins: list[tuple[int, int]],
    w: int,
    h: int,
    band: int,
    position: str,
) -> np.ndarray:
    """The labels drawn centered in their bands (or over the cells' top rows),
    each clipped to its own cell's width."""
    from PIL import Image as PILImage
    from PIL import ImageDraw

    font = _font()
    picture = PILImage.fromarray(color)
    for text, (x0, y0) in zip(labels, origins, strict=True):
        if position == "below":
            box = (x0, y0 + h, x0 + w, y0 + h + band)
        elif position == "above":
            box = (x0, y0, x0 + w, y0 + band)
        else:
            box = (x0, y0, x0 + w, y0 + min(label_height(), h))
        cell = picture.crop(box)
        draw = ImageDraw.Draw(cell)
        left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
        x = (cell.width - (right - left)) / 2 - left
        y = (cell.height - (bottom - top)) / 2 - top
        if position == "over":
            white = (255, 255, 255, 255)
            draw.text((x, y), text, font=font, fill=white, stroke_width=1, stroke_fill=INK)
        else:
            draw.text((x, y), text, font=font, fill=INK)
        picture.paste(cell, box[:2])
    return np.asarray(picture).copy()
