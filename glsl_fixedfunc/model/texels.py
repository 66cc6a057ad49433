"""Texel data as the texture unit stores it: an image's pixels as RGBA8, the way
glTexImage2D stores them in a GL_RGBA8 texture (OpenGL 2.1 section 3.8.1).

glTexImage2D takes each component in the type it is given and converts it to
[0, 1] as table 2.9 says (an unsigned byte c to c / 255, an unsigned short c
to c / 65535, a float as it is), clamps it to [0, 1] and stores it with the
internal format's 8 bits per component (section 2.14.9: f x (2^8 - 1), rounded
to the nearest integer). A one-channel image is luminance: R = G = B = L
(section 3.6.4, "Conversion to RGB"), and an image without alpha gets A = 1
("Final Expansion to RGBA").

For PIL images this means:

- 8 bits per channel ("1", "L", "P", "PA", "LA", "La", "RGB", "RGBA", "RGBa",
  "RGBX", "CMYK", "YCbCr", "HSV"): Pillow's own conversion to RGBA, whose
  8-bit values are the texels;
- 16-bit unsigned luminance ("I;16", "I;16L", "I;16B", "I;16N"): c / 65535 in
  8 bits, that is round(c x 255 / 65535) (so 150 x 257 is 150, not the
  saturated 255 Pillow's own conversion to 8 bits makes of it);
- 32-bit float luminance ("F"): clamped to [0, 1], x 255 in float32 and rounded
  to nearest even, as Mesa stores floats (NaN, which has no value in [0, 1],
  is refused);
- "I" (32-bit signed integers) and "LAB" are refused by name: GL has no one
  reading of Pillow's "I" (a 16-bit file read by an older Pillow, or any 32-bit
  integers) and LAB needs a color profile to become RGB.

The one conversion for image files, images given with a mesh in memory and the
images trimesh loads with a mesh file.
"""

from __future__ import annotations

from typing import Any

from .lazynp import np

EIGHT_BIT_MODES = (
    "1", "L", "P", "PA", "LA", "La", "RGB", "RGBA", "RGBa", "RGBX", "CMYK", "YCbCr", "HSV",
)  # fmt: skip
"""PIL modes of 8 bits per channel, converted by Pillow to RGBA8."""
UNSIGNED_SHORT_MODES = ("I;16", "I;16L", "I;16B", "I;16N")
"""PIL modes of one 16-bit unsigned channel (GL_UNSIGNED_SHORT luminance)."""
FLOAT_MODES = ("F",)
"""PIL modes of one 32-bit float channel (GL_FLOAT luminance)."""

MODES_EXPECTED = (
    "an image of 8-bit channels (" + ", ".join(EIGHT_BIT_MODES) + "), 16-bit unsigned "
    "integers (" + ", ".join(UNSIGNED_SHORT_MODES) + ") or floats (F)"
)
"""What a texture image may be, as error messages say it."""

REFUSED_MODES = {
    "I": "32-bit signed integers have no one reading as texels: convert the image to "
    "I;16 (c / 65535), F (clamped to [0, 1]) or an 8-bit mode",
    "LAB": "CIELAB needs a color profile to become RGB: convert the image to RGB first",
}


class TexelError(ValueError):
    """An image that cannot be texels: ``expected`` what a texture image may be,
    ``detail`` what this one is. Callers name the key and the file."""

    def __init__(self, expected: str, detail: str) -> None:
        self.expected = expected
        self.detail = detail
        super().__init__(f"expected {expected} ({detail})")


def unsigned_short_to_8(c: np.ndarray) -> np.ndarray:
    """Unsigned shorts c stored in 8 bits: c / 65535 (table 2.9) x 255, rounded.

    Computed exactly in integers, (c x 255 + 32767) // 65535, as Mesa's
    ``_mesa_unorm_to_unorm`` does; no c lies halfway between two results, so
    this is round(c x 255 / 65535) for every c."""
    wide = np.asarray(c, np.uint32)
    return ((wide * 255 + 32767) // 65535).astype(np.uint8)


def float_to_8(f: np.ndarray) -> np.ndarray:
    """Floats stored in 8 bits: clamped to [0, 1], x 255 in float32 and rounded to
    nearest even (Mesa's ``_mesa_float_to_unorm``). NaN is refused (TexelError)."""
    x = np.asarray(f, np.float32)
    if np.isnan(x).any():
        row, col = (int(i) for i in np.argwhere(np.isnan(x))[0][:2])
        raise TexelError("texel values that are numbers", f"pixel ({col}, {row}) is NaN")
    x = np.clip(x, np.float32(0.0), np.float32(1.0)) * np.float32(255.0)
    return np.rint(x).astype(np.uint8)


def luminance_rgba8(values8: np.ndarray, alpha8: np.ndarray | None = None) -> np.ndarray:
    """(H, W) 8-bit luminance (and alpha) as (H, W, 4) RGBA8: R = G = B = L, A = 1
    where no alpha is given (section 3.6.4)."""
    h, w = values8.shape[:2]
    out = np.empty((h, w, 4), np.uint8)
    out[..., 0] = out[..., 1] = out[..., 2] = values8
    out[..., 3] = 255 if alpha8 is None else alpha8
    return out


def image_rgba8(im: Any) -> np.ndarray:
    """A PIL image's texels as (H, W, 4) RGBA8, row 0 the image's top row.

    Raises TexelError for an image without pixels and for a mode that has no
    reading as texels (see the module's docstring)."""
    w, h = im.size
    if w == 0 or h == 0:
        raise TexelError("an image of at least 1 x 1 pixels", f"{w} x {h} pixels")
    mode = im.mode
    if mode in UNSIGNED_SHORT_MODES:
        c = np.asarray(im).astype(np.uint16)
        return luminance_rgba8(unsigned_short_to_8(c), _transparent(im, c))
    if mode in FLOAT_MODES:
        return luminance_rgba8(float_to_8(np.asarray(im)))
    if mode in EIGHT_BIT_MODES:
        if mode == "La":  # premultiplied: Pillow goes to RGBA by way of LA
            im = im.convert("LA")
        return np.asarray(im.convert("RGBA"), np.uint8)
    reason = REFUSED_MODES.get(mode, "a mode GL has no reading of")
    raise TexelError(MODES_EXPECTED, f"mode {mode}: {reason}")


def _transparent(im: Any, c: np.ndarray) -> np.ndarray | None:
    """Alpha 0 where a 16-bit image's pixel is its ``transparency`` value (a PNG's
    tRNS chunk), 255 elsewhere; None where it has none."""
    t = im.info.get("transparency")
    if not isinstance(t, int) or isinstance(t, bool):
        return None
    return np.where(c == t, 0, 255).astype(np.uint8)


GRAY_MODES = frozenset({"1", "L", "LA", "La", "I", "F"} | set(UNSIGNED_SHORT_MODES))
"""Pillow modes of gray images: their base internal format is luminance."""
ALPHA_MODES = frozenset({"LA", "La", "RGBA", "RGBa", "PA"})
"""Pillow modes with an alpha channel."""


def natural_format(mode: str, info: dict[str, Any]) -> str:
    """The base internal format of an image of Pillow mode ``mode`` (section 3.8.1,
    table 3.15): luminance for gray images, rgb for color, each with alpha where
    the image has an alpha channel or a transparent color (a PNG's tRNS chunk)."""
    gray = mode in GRAY_MODES
    alpha = mode in ALPHA_MODES or "transparency" in info
    if mode == "P" and "transparency" not in info:
        alpha = False
    base = "luminance" if gray else "rgb"
    return f"{base}_alpha" if gray and alpha else ("rgba" if alpha else base)


def as_base_format(rgba: np.ndarray, fmt: str) -> np.ndarray:
    """RGBA8 texels as a texture of base internal format ``fmt`` holds them, read
    back as RGBA (table 3.15 for the conversion of the image's components, table
    3.21's expansion for sampling): luminance and intensity take red, alpha takes
    alpha; luminance is (L, L, L, 1), luminance_alpha (L, L, L, A), intensity
    (I, I, I, I), alpha (0, 0, 0, A), rgb (R, G, B, 1)."""
    out = np.empty_like(rgba)
    r, a = rgba[..., 0], rgba[..., 3]
    if fmt == "rgba":
        return rgba
    if fmt == "rgb":
        out[..., :3] = rgba[..., :3]
        out[..., 3] = 255
    elif fmt == "luminance":
        out[..., :3] = r[..., None]
        out[..., 3] = 255
    elif fmt == "luminance_alpha":
        out[..., :3] = r[..., None]
        out[..., 3] = a
    elif fmt == "intensity":
        out[...] = r[..., None]
    elif fmt == "alpha":
        out[..., :3] = 0
        out[..., 3] = a
    else:
        raise ValueError(fmt)
    return out
