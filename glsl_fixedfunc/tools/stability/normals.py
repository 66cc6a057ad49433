"""Unnormalized normals: GL_NORMALIZE, GL_RESCALE_NORMAL or neither under uniform
and non-uniform scaling, against the truth and against Mesa's pipeline."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from ...model.scene import (
    Light,
    Object,
    Output,
    Primitive,
    Scene,
)
from ...model.transforms import matrix_tuple, scale, unit
from .common import (
    DIFFUSE_ONLY,
    FIXED_MODES,
    MODES,
    NORMALIZE_MODES,
    SCALINGS,
    _agrees,
    _covered,
    _finite,
    _within,
)


def normals_scene(scaling: str, normalize: str, subdivisions: int, size: int) -> Scene:
    s = SCALINGS[scaling]
    radius = 1.0 / s[0] if s[0] == s[1] == s[2] else 1.0
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=subdivisions, radius=radius),
                material=DIFFUSE_ONLY,
                matrix=matrix_tuple(scale(*s)),
                normalize=normalize,
            ),
        ),
        lights=(Light(position=(*unit((0.3, 0.4, 1.0)), 0.0)),),
        output=Output(size=(size, size)),
    )


def _brightness(img: Any, truth: Any) -> dict[str, float]:
    """Brightness of ``img`` against ``truth`` over the lit pixels both cover (truth
    above 2 LSB): the ratio of the sums, the median and 5th / 95th percentiles of
    the per-pixel ratio, and the mean absolute error in LSB."""
    a = img.color[..., :3].astype(np.float64).mean(axis=2)
    t = truth.color[..., :3].astype(np.float64).mean(axis=2)
    sel = _covered(img) & _covered(truth) & (t > 2.0)
    if not sel.any():
        nan = float("nan")
        return {"ratio": nan, "median": nan, "p5": nan, "p95": nan, "mean_error_lsb": nan}
    r = a[sel] / t[sel]
    return {
        "ratio": float(a[sel].sum() / t[sel].sum()),
        "median": float(np.median(r)),
        "p5": float(np.percentile(r, 5)),
        "p95": float(np.percentile(r, 95)),
        "mean_error_lsb": float(np.abs(a[sel] - t[sel]).mean()),
    }


def expected_factor(scaling: str, normalize: str) -> float | None:
    """The brightness factor a uniform scale predicts (1 / s without normalization,
    1 with either mode); None for a non-uniform scale (the factor varies)."""
    s = SCALINGS[scaling]
    if not s[0] == s[1] == s[2]:
        return None
    return 1.0 / s[0] if normalize == "none" else 1.0


def normals(
    renderer: Any,
    analytic: Any,
    oracle: Any = None,
    *,
    scalings: Iterable[str] = tuple(SCALINGS),
    subdivisions: int = 4,
    size: int = 96,
) -> dict[str, Any]:
    """Each normalize mode under each scaling: the brightness of each of our modes
    and of Mesa's flat and Gouraud images against the truth with unit normals
    (``truth``, the analytic sphere with GL_NORMALIZE), the error against the
    specification's image for that mode (the analytic sphere with the same
    normalize mode), and our agreement with Mesa."""
    cases: dict[str, Any] = {}
    for scaling in scalings:
        correct = analytic.render(normals_scene(scaling, "normalize", subdivisions, size))
        for normalize in NORMALIZE_MODES:
            scene = normals_scene(scaling, normalize, subdivisions, size)
            spec_img = analytic.render(scene)
            entry: dict[str, Any] = {
                "scaling": scaling,
                "normalize": normalize,
                "expected_factor": expected_factor(scaling, normalize),
                "spec": _brightness(spec_img, correct),
                "ours": {},
                "mesa": {},
                "agreement": {},
            }
            for mode in MODES:
                s = scene.with_shading(mode)
                img = renderer.render(s, float_color=True)
                b = _brightness(img, correct)
                b["vs_spec_mean_error_lsb"] = _brightness(img, spec_img)["mean_error_lsb"]
                b["finite"] = _finite(img)
                entry["ours"][mode] = b
                if oracle is not None and mode in FIXED_MODES:
                    mesa = oracle.render(s)
                    entry["mesa"][mode] = _brightness(mesa, correct)
                    w = _within(img, mesa)
                    w["agrees"] = _agrees(w)
                    entry["agreement"][mode] = w
            cases[f"{scaling} / {normalize}"] = entry
    return {
        "setup": {
            "size": size,
            "subdivisions": subdivisions,
            "material": "diffuse 0.3 grey only (color = 0.3 n.L)",
            "truth": "analytic sphere with GL_NORMALIZE (unit normals)",
            "mesa": oracle is not None,
        },
        "cases": cases,
    }
