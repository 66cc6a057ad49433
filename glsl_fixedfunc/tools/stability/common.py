"""What the stability measurements share: materials, modes, image helpers."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...model.scene import (
    Material,
)

MODES = ("flat", "gouraud", "phong")
FIXED_MODES = ("flat", "gouraud")
"""The modes the fixed-function pipeline has (it draws Phong as Gouraud)."""

SPECULAR_ONLY = Material(
    ambient=(0.0, 0.0, 0.0, 1.0),
    diffuse=(0.0, 0.0, 0.0, 1.0),
    specular=(0.8, 0.8, 0.8, 1.0),
    shininess=50.0,
)
"""The lost-highlight material: the image is the specular term alone (peak 0.8,
below the clamp), so the peak and the sum over pixels measure the highlight."""

SHINY = Material(
    ambient=(0.2, 0.2, 0.2, 1.0),
    diffuse=(0.3, 0.3, 0.3, 1.0),
    specular=(0.6, 0.6, 0.6, 1.0),
    shininess=60.0,
)
"""The temporal material: a strong highlight on a dim diffuse base; the brightest
possible pixel is 0.04 + 0.3 + 0.6 = 0.94, below the clamp."""

DIFFUSE_ONLY = Material(
    ambient=(0.0, 0.0, 0.0, 1.0),
    diffuse=(0.3, 0.3, 0.3, 1.0),
    specular=(0.0, 0.0, 0.0, 1.0),
    shininess=0.0,
)
"""The normal-scaling material: color = 0.3 * n.L, so a normal of length k gives
k times the brightness until 1 / 0.3 (no clamping for k <= 3)."""

CONTINUITY_MATERIAL = Material(
    ambient=(0.2, 0.2, 0.2, 1.0),
    diffuse=(0.4, 0.4, 0.4, 1.0),
    specular=(0.5, 0.5, 0.5, 1.0),
    shininess=40.0,
)

MESA_SHARE = 0.001
"""Agreement with Mesa: at most this share of pixels more than 1 LSB apart (and
identical coverage), the acceptance bound of flat and Gouraud shading."""

SPEC_SHARE = 0.001
"""Agreement with the specification's image (float64 reference or analytic)."""

SCALINGS: dict[str, tuple[float, float, float]] = {
    "identity": (1.0, 1.0, 1.0),
    "uniform 0.5": (0.5, 0.5, 0.5),
    "uniform 2": (2.0, 2.0, 2.0),
    "non-uniform (1, 0.5, 1)": (1.0, 0.5, 1.0),
    "non-uniform (1, 1, 0.5)": (1.0, 1.0, 0.5),
}
"""Model scalings of the normals measurement. A uniform scale s is applied to a
sphere of radius 1 / s, so that every case shows a unit sphere (or ellipsoid)."""

NORMALIZE_MODES = ("none", "normalize", "rescale")


def _rgb(img: Any) -> np.ndarray:
    """The float RGB of an image (the float target where there is one)."""
    if img.float_color is not None:
        return np.asarray(img.float_color[..., :3], np.float64)
    return img.color[..., :3].astype(np.float64) / 255.0


def _covered(img: Any) -> np.ndarray:
    return np.asarray(img.depth) < 1.0


def _peak(img: Any) -> float:
    return float(_rgb(img).max())


def _finite(img: Any) -> bool:
    ok = bool(np.isfinite(img.depth).all())
    if img.float_color is not None:
        ok = ok and bool(np.isfinite(img.float_color).all())
    return ok


def _within(ours: Any, theirs: Any, tolerance: int = 1) -> dict[str, Any]:
    """Pixel agreement of two 8-bit images: the share of the pixels covered in
    either image that are more than ``tolerance`` LSB apart on some channel (1.0
    where neither covers a pixel: nothing agrees), the largest difference and
    the pixels covered in one and not the other."""
    d = np.abs(ours.color.astype(np.int16) - theirs.color.astype(np.int16)).max(axis=2)
    covered = _covered(ours) | _covered(theirs)
    coverage = int((_covered(ours) != _covered(theirs)).sum())
    over = d > tolerance
    return {
        "max_lsb": int(d.max()),
        "covered": int(covered.sum()),
        "share_over_1": float(over[covered].mean()) if covered.any() else 1.0,
        "pixels_over_1": int(over.sum()),
        "coverage_diff": coverage,
    }


def _agrees(w: dict[str, Any], share: float = MESA_SHARE) -> bool:
    return w["covered"] > 0 and w["coverage_diff"] == 0 and w["share_over_1"] <= share
