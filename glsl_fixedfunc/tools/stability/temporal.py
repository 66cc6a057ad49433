"""Temporal stability: a light, and separately the object, moving in small steps
over a coarse sphere; per-frame peak brightness and its frame-to-frame change."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...model.scene import (
    Light,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
)
from ...model.transforms import matrix_tuple, rotate, unit
from .common import MODES, SHINY, _rgb

TEMPORAL_LIGHT = (0.3, 0.5, 1.0)


def temporal_scene(
    angle_deg: float, what: str, subdivisions: int, size: int, material: Material = SHINY
) -> Scene:
    """The coarse sphere with the light direction (``what="light"``) or the object
    (``what="object"``) turned ``angle_deg`` about the y axis."""
    base = np.append(unit(TEMPORAL_LIGHT), 0.0)
    matrix = np.eye(4)
    if what == "light":
        direction = rotate(angle_deg, 0.0, 1.0, 0.0) @ base
    elif what == "object":
        direction = base
        matrix = rotate(angle_deg, 0.0, 1.0, 0.0)
    else:
        raise ValueError(f"what must be 'light' or 'object', got {what!r}")
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=subdivisions),
                material=material,
                matrix=matrix_tuple(matrix),
            ),
        ),
        lights=(Light(position=tuple(float(x) for x in direction)),),
        output=Output(size=(size, size)),
    )


def temporal(
    renderer: Any,
    analytic: Any,
    *,
    frames: int = 121,
    step_deg: float = 0.5,
    subdivisions: int = 2,
    size: int = 96,
) -> dict[str, Any]:
    """Per-frame peak brightness of each mode and of the truth while the light
    (and, separately, the object) turns ``step_deg`` degrees a frame about the y
    axis, centred on the start direction; the frame-to-frame change of the peak
    (``|peak[k+1] - peak[k]|``) and of the whole image (mean over pixels, LSB)."""
    angles = [(k - (frames - 1) / 2.0) * step_deg for k in range(frames)]
    out: dict[str, Any] = {
        "setup": {
            "frames": frames,
            "step_deg": step_deg,
            "subdivisions": subdivisions,
            "size": size,
            "material": "ambient 0.2, diffuse 0.3, specular 0.6 grey, shininess 60",
        },
        "angles_deg": angles,
    }
    for what in ("light", "object"):
        series: dict[str, list[float]] = {m: [] for m in (*MODES, "truth")}
        image_change: dict[str, list[float]] = {m: [] for m in (*MODES, "truth")}
        previous: dict[str, np.ndarray] = {}
        for a in angles:
            scene = temporal_scene(a, what, subdivisions, size)
            imgs = {m: renderer.render(scene.with_shading(m), float_color=True) for m in MODES}
            imgs["truth"] = analytic.render(scene)
            for m, img in imgs.items():
                rgb = _rgb(img)
                series[m].append(float(rgb.max()))
                if m in previous:
                    image_change[m].append(float(np.abs(rgb - previous[m]).mean() * 255.0))
                previous[m] = rgb
        entry: dict[str, Any] = {"peak": series, "image_change_lsb": image_change, "summary": {}}
        truth = np.asarray(series["truth"])
        for m, values in series.items():
            v = np.asarray(values)
            delta = np.abs(np.diff(v))
            entry["summary"][m] = {
                "peak_min": float(v.min()),
                "peak_max": float(v.max()),
                "peak_range": float(v.max() - v.min()),
                "max_step_change": float(delta.max()) if delta.size else 0.0,
                "mean_step_change": float(delta.mean()) if delta.size else 0.0,
                "max_peak_error": float(np.abs(v - truth).max()),
                "mean_image_change_lsb": float(np.mean(image_change[m]))
                if image_change[m]
                else 0.0,
            }
        out[what] = entry
    return out
