"""Stability where the shading methods fail: ``glsl-fixedfunc stability``.

The seed names the failures of per-vertex lighting: Gouraud shading misses a
highlight that falls inside a polygon, unnormalized normals make objects too
bright or too dark, and interpolated normals must be renormalized. Each is
measured here against the analytic ray-cast truth (:mod:`.analytic`) and, where
the fixed-function pipeline defines the result, against Mesa's own pipeline
(:mod:`.legacy`); a sweep of numerical edge cases checks that the renderer itself
never fails numerically. Five measurements, each a function returning a dict
of plain numbers (the test suite calls them with small parameters and asserts
bounds on the figures):

- :func:`lost_highlights`: a highlight centred inside a large triangle (a face of
  an icosphere, directional light) or inside a quad (a plane under a positional
  light); the peak and the integrated highlight of flat, Gouraud and Phong
  shading against the truth over tessellation levels, and what Phong would give
  without renormalizing the interpolated normal.
- :func:`temporal`: a light, and separately the object, moving in small steps
  over a coarse sphere; per-frame peak brightness and its frame-to-frame change.
- :func:`normals`: GL_NORMALIZE, GL_RESCALE_NORMAL or neither under uniform and
  non-uniform scaling; brightness against the truth with unit normals, and
  agreement with Mesa in every case.
- :func:`numerical_edges`: shininess 0 and 128, n.L exactly 0, zero-area and sliver
  triangles, zero-length normals, a light at a vertex, the spot cutoff boundary,
  fog start = end, coordinates at 1e-4 and 1e4, a near/far ratio of 1e6; no NaN
  or Inf in any target, the specification's result, Mesa's where it defines it.
- :func:`continuity`: small perturbations of the light direction and the material
  against the bound the lighting equation's derivatives give.

:func:`run` does all five and writes ``report.json`` and the charts
``lost_highlights.png``, ``temporal.png`` and ``normals.png``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from .errors import FixedFuncError
from .geometry import build_mesh, primitive_triangles
from .scene import (
    Camera,
    Fog,
    Light,
    LightModel,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
)
from .transforms import rotate, scale, translate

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


def _m(a: np.ndarray) -> tuple:
    return tuple(tuple(float(x) for x in row) for row in np.asarray(a))


def _unit(v: Sequence[float]) -> np.ndarray:
    a = np.asarray(v, np.float64)
    return a / np.linalg.norm(a)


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
    """Pixel agreement of two 8-bit images: the share of pixels more than
    ``tolerance`` LSB apart on some channel, the largest difference and the
    pixels covered in one and not the other."""
    d = np.abs(ours.color.astype(np.int16) - theirs.color.astype(np.int16)).max(axis=2)
    coverage = int((_covered(ours) != _covered(theirs)).sum())
    return {
        "max_lsb": int(d.max()),
        "share_over_1": float((d > tolerance).mean()),
        "pixels_over_1": int((d > tolerance).sum()),
        "coverage_diff": coverage,
    }


def _agrees(w: dict[str, Any], share: float = MESA_SHARE) -> bool:
    return w["coverage_diff"] == 0 and w["share_over_1"] <= share


# ------------------------------------------------------------ lost highlights


def _face_center_direction() -> np.ndarray:
    """The unit direction of the centre of the level-0 icosphere face that faces
    the camera most (x > 0 of the two that tie). Every subdivision level keeps a
    triangle centred on it (the middle triangle of the face, by its three-fold
    symmetry), so the highlight aimed there falls inside a triangle at every
    level."""
    tri = primitive_triangles(Primitive.make("icosphere", subdivisions=0))
    c = tri.vertices[tri.faces].mean(axis=1)
    d = c / np.linalg.norm(c, axis=1, keepdims=True)
    best = int(np.argmax(d[:, 2] + 1e-6 * d[:, 0]))
    return d[best]


def highlight_sphere_scene(level: int, size: int, material: Material = SPECULAR_ONLY) -> Scene:
    """A unit icosphere of ``level`` subdivisions seen from (0, 0, 3), lit by a
    directional light whose half vector (infinite viewer) is the centre direction
    of a level-0 face: the highlight's peak lies inside a triangle."""
    c = _face_center_direction()
    z = np.array([0.0, 0.0, 1.0])
    light = 2.0 * float(c @ z) * c - z  # the mirror of the view direction about c
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=level),
                material=material,
            ),
        ),
        lights=(Light(position=(*map(float, light), 0.0)),),
        output=Output(size=(size, size)),
    )


QUAD_SPOT = (1.0 / 3.0, -1.0 / 3.0)
"""Where the quad's highlight peaks: the centroid of one of the two triangles of
the untessellated plane, which is never a vertex of a plane of 2^k cells."""


def highlight_quad_scene(cells: int, size: int, material: Material = SPECULAR_ONLY) -> Scene:
    """A 2 x 2 plane of ``cells`` x ``cells`` quads facing the camera, a positional
    light 0.5 above :data:`QUAD_SPOT`: with n = (0, 0, 1) and the infinite viewer,
    n.h = 1 exactly below the light."""
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("plane", size=2.0, subdivisions=cells),
                material=material,
            ),
        ),
        lights=(Light(position=(QUAD_SPOT[0], QUAD_SPOT[1], 0.5, 1.0)),),
        output=Output(size=(size, size)),
    )


def _unrenormalized_peak_ratio(scene: Scene) -> float:
    """Phong without renormalization, computed: at the centre of the triangle that
    holds the highlight the interpolated normal is the mean of the three unit
    vertex normals, of length l < 1, and the peak (n.h)^s drops to l^s."""
    obj = scene.objects[0]
    mesh = build_mesh(obj, "phong")
    c = _face_center_direction()
    tri_pos = mesh.positions[mesh.indices].astype(np.float64)
    centers = tri_pos.mean(axis=1)
    centers /= np.linalg.norm(centers, axis=1, keepdims=True)
    face = int(np.argmax(centers @ c))
    n = mesh.normals[mesh.indices[face]].astype(np.float64).mean(axis=0)
    length = float(np.linalg.norm(n))
    return length**obj.material.shininess


def lost_highlights(
    renderer: Any,
    analytic: Any,
    levels: Iterable[int] = (0, 1, 2, 3, 4, 5),
    *,
    quad_cells: Iterable[int] = (1, 2, 4, 8, 16, 32, 64),
    size: int = 128,
) -> dict[str, Any]:
    """The peak and the integrated highlight (sum over pixels) of each mode over
    tessellation, as a fraction of the analytic truth's, for a highlight centred
    inside a triangle of a sphere (``levels``: icosphere subdivisions) and inside
    a quad (``quad_cells``: plane subdivisions)."""
    out: dict[str, Any] = {}
    cases: list[tuple[str, list[int], Callable[[int, int], Scene]]] = [
        ("sphere", list(levels), highlight_sphere_scene),
        ("quad", list(quad_cells), highlight_quad_scene),
    ]
    for name, steps, make in cases:
        if not steps:
            continue
        truth = analytic.render(make(steps[0], size))
        true_peak = _peak(truth)
        true_sum = float(_rgb(truth).sum())
        entry: dict[str, Any] = {
            "levels": steps,
            "level_kind": "icosphere subdivisions" if name == "sphere" else "plane cells per side",
            "true_peak": true_peak,
            "modes": {m: {"peak": [], "peak_ratio": [], "energy_ratio": []} for m in MODES},
            "triangles": [],
        }
        unrenorm = []
        for level in steps:
            scene = make(level, size)
            entry["triangles"].append(build_mesh(scene.objects[0], "gouraud").triangle_count)
            for mode in MODES:
                img = renderer.render(scene.with_shading(mode), float_color=True)
                p = _peak(img)
                rec = entry["modes"][mode]
                rec["peak"].append(p)
                rec["peak_ratio"].append(p / true_peak)
                rec["energy_ratio"].append(float(_rgb(img).sum()) / true_sum)
            if name == "sphere":
                unrenorm.append(_unrenormalized_peak_ratio(scene))
        if name == "sphere":
            entry["phong_unrenormalized_peak_ratio"] = unrenorm
        out[name] = entry
    out["setup"] = {
        "size": size,
        "material": "specular only: 0.8 grey, shininess 50 (the image is the specular term)",
        "sphere": "unit icosphere, directional light, half vector on a level-0 face centre",
        "quad": "2 x 2 plane facing the camera, positional light 0.5 above a triangle centroid",
    }
    return out


# ------------------------------------------------------------------- temporal


TEMPORAL_LIGHT = (0.3, 0.5, 1.0)


def temporal_scene(
    angle_deg: float, what: str, subdivisions: int, size: int, material: Material = SHINY
) -> Scene:
    """The coarse sphere with the light direction (``what="light"``) or the object
    (``what="object"``) turned ``angle_deg`` about the y axis."""
    base = np.append(_unit(TEMPORAL_LIGHT), 0.0)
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
                matrix=_m(matrix),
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


# -------------------------------------------------------------------- normals


def normals_scene(scaling: str, normalize: str, subdivisions: int, size: int) -> Scene:
    s = SCALINGS[scaling]
    radius = 1.0 / s[0] if s[0] == s[1] == s[2] else 1.0
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=subdivisions, radius=radius),
                material=DIFFUSE_ONLY,
                matrix=_m(scale(*s)),
                normalize=normalize,
            ),
        ),
        lights=(Light(position=(*_unit((0.3, 0.4, 1.0)), 0.0)),),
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


# ------------------------------------------------------------ numerical edges


@dataclass
class EdgeCase:
    """One numerical edge case: a scene and what it is held to.

    ``mesa``: "defined" (Mesa must agree), "known departure" (a documented
    difference, recorded) or "undefined" (Mesa may compute garbage there,
    recorded). The specification's image is the float64 reference rasterizer's
    of the same mesh; ``phong_spec="analytic"`` takes the exact surface instead
    for Phong (a plane, where the tessellation is exact and a light in the plane
    makes the rasterizer's interpolated positions round across it).
    ``expect``: an extra closed-form check of our image. ``baseline``: a scene
    whose image ours must equal (the same scene at unit scale). ``expect_error``:
    the renderer must refuse the scene with a clear error (a FixedFuncError)."""

    name: str
    scene: Scene
    what: str
    mesa: str = "defined"
    mesa_note: str = ""
    phong_spec: str = "reference"
    expect: Callable[[Any], tuple[bool, str]] | None = None
    baseline: Scene | None = None
    modes: tuple[str, ...] = MODES
    expect_error: bool = False


_EDGE_MATERIAL = Material(
    ambient=(0.2, 0.2, 0.2, 1.0),
    diffuse=(0.6, 0.6, 0.6, 1.0),
    specular=(0.7, 0.7, 0.7, 1.0),
    shininess=10.0,
)


def _write_obj(
    path: Path,
    vertices: Sequence[Sequence[float]],
    faces: Sequence[Sequence[int]],
    normals: Sequence[Sequence[float]] | None = None,
) -> str:
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices]
    if normals is not None:
        lines += [f"vn {x!r} {y!r} {z!r}" for x, y, z in normals]
        lines += ["f " + " ".join(f"{i + 1}//{i + 1}" for i in f) for f in faces]
    else:
        lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)


def _zero_area_mesh(folder: Path) -> str:
    """A quad (two triangles) with zero-area triangles over it and beside it: three
    collinear vertices, a repeated index, three coincident vertices, and a
    collinear triangle on the quad's diagonal (its normal is zero, so it adds
    nothing to the smooth normals of the quad's corners)."""
    v = [
        (-1.0, -1.0, 0.0),
        (1.0, -1.0, 0.0),
        (1.0, 1.0, 0.0),
        (-1.0, 1.0, 0.0),
        (-0.5, -0.5, 0.25),  # 4-6 collinear, in front of the quad
        (0.0, 0.0, 0.25),
        (0.5, 0.5, 0.25),
        (0.3, -0.2, 0.1),  # 7-9 one point
        (0.3, -0.2, 0.1),
        (0.3, -0.2, 0.1),
        (0.0, 0.0, 0.0),  # 10: the middle of the diagonal 0-2
    ]
    f = [(0, 1, 2), (0, 2, 3), (4, 5, 6), (1, 1, 2), (7, 8, 9), (0, 2, 10), (0, 10, 2)]
    return _write_obj(folder / "zero_area.obj", v, f)


def _sliver_mesh(folder: Path, count: int = 400) -> str:
    """A fan of ``count`` slivers from (-1, 0) to the edge x = 1 of a curved sheet
    (z = 0.3 y^2), each a fraction of a pixel tall at the far end, and three
    needles of height 1e-3, 1e-5 and 1e-7."""
    v: list[tuple[float, float, float]] = [(-1.0, 0.0, 0.0)]
    ys = np.linspace(-1.0, 1.0, count + 1)
    v += [(1.0, float(y), 0.3 * float(y) ** 2) for y in ys]
    f = [(0, i + 1, i + 2) for i in range(count)]
    for k, h in enumerate((1e-3, 1e-5, 1e-7)):
        y0 = -0.9 + 0.3 * k
        base = len(v)
        v += [(-1.0, y0, 0.4), (1.0, y0, 0.4), (1.0, y0 + h, 0.4)]
        f.append((base, base + 1, base + 2))
    return _write_obj(folder / "slivers.obj", v, f)


def _zero_normal_mesh(folder: Path, with_vn: bool) -> str:
    """A disk in z = 0 folded along the x axis: the upper half's triangles face +z,
    the lower half's (wound the other way) face -z. At the centre and at the two
    rim vertices on the fold the unit face normals cancel exactly, so the smooth
    vertex normals there are zero; with ``with_vn`` the file says so itself
    (``vn 0 0 0``)."""
    n = 8
    rim = 2 * n  # vertices 1 .. 2n at angles 0, pi / n, ..., the ring closed
    v: list[tuple[float, float, float]] = [(0.0, 0.0, 0.0)]
    for k in range(rim):
        a = math.pi * k / n
        v.append((math.cos(a), math.sin(a), 0.0))
    f = []
    for k in range(rim):
        i, j = 1 + k, 1 + (k + 1) % rim
        if k < n:
            f.append((0, i, j))  # upper half: counter-clockwise, +z
        else:
            f.append((0, j, i))  # lower half: clockwise, -z
    normals = [(0.0, 0.0, 0.0)]
    for k in range(rim):
        on_fold = k in (0, n)
        normals.append((0.0, 0.0, 0.0) if on_fold else (0.0, 0.0, 1.0 if k < n else -1.0))
    name = "zero_normals_vn.obj" if with_vn else "zero_normals.obj"
    return _write_obj(folder / name, v, f, normals if with_vn else None)


def mesh_normals_honoured(folder: Path) -> bool:
    """Whether an OBJ file's ``vn`` normals reach the vertex arrays of an object
    with ``normals = "mesh"`` (a probe: a normal of (0, 1, 1) in a flat quad)."""
    path = _write_obj(
        folder / "probe_vn.obj",
        [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0)],
        [(0, 1, 2)],
        [(0.0, 0.0, 1.0), (0.0, 1.0, 1.0), (0.0, 0.0, 1.0)],
    )
    mesh = build_mesh(Object(mesh=path, normals="mesh"), "gouraud")
    return bool(abs(float(mesh.normals[1, 1])) > 0.1)


def _ambient_only(lo: float, hi: float) -> Callable[[Any], tuple[bool, str]]:
    """A check that every covered pixel lies in [lo, hi] (float, each channel): no
    diffuse or specular light leaks in where n.L is 0 or VP is 0."""

    def check(img: Any) -> tuple[bool, str]:
        rgb = _rgb(img)[_covered(img)]
        if rgb.size == 0:
            return False, "nothing drawn"
        lo_v, hi_v = float(rgb.min()), float(rgb.max())
        ok = lo_v >= lo - 0.5 / 255 and hi_v <= hi + 0.5 / 255
        return ok, f"covered pixels in [{lo_v:.5f}, {hi_v:.5f}], expected [{lo:.5f}, {hi:.5f}]"

    return check


def _background_only(img: Any) -> tuple[bool, str]:
    n = int(_covered(img).sum())
    return n == 0, f"{n} pixels drawn, expected none"


def edge_cases(folder: Path, size: int = 64) -> list[EdgeCase]:
    """The numerical edge cases (mesh files written into ``folder``)."""
    out = Output(size=(size, size))
    sphere = Object(primitive=Primitive.make("icosphere", subdivisions=2), material=_EDGE_MATERIAL)
    plane = Object(
        primitive=Primitive.make("plane", size=2.0, subdivisions=2), material=_EDGE_MATERIAL
    )
    key = Light(position=(0.4, 0.6, 1.0, 0.0))
    point = Light(position=(0.8, 0.8, 1.5, 1.0), specular=(1.0, 1.0, 1.0, 1.0))
    attenuated = replace(point, constant_attenuation=0.5, linear_attenuation=0.3)
    front = Light(position=(0.0, 0.0, 1.0, 0.0))
    far_point = Light(position=(0.3, 0.4, 6.0, 1.0), diffuse=(0.5, 0.5, 0.5, 1.0))
    cases: list[EdgeCase] = []

    def scene(objects: Iterable[Object], lights: Iterable[Light], **kw: Any) -> Scene:
        return Scene(objects=tuple(objects), lights=tuple(lights), output=out, **kw)

    def mat(**kw: Any) -> Material:
        return replace(_EDGE_MATERIAL, **kw)

    cases.append(
        EdgeCase(
            "shininess 0",
            scene([replace(sphere, material=mat(shininess=0.0))], [front, far_point]),
            "(n.h)^0 = 1 wherever n.L > 0: a directional light along the view and an "
            "unattenuated point light in front (n.h > 0 wherever n.L > 0)",
        )
    )
    cases.append(
        EdgeCase(
            "shininess 0, n.h <= 0 < n.L",
            scene([replace(sphere, material=mat(shininess=0.0))], [key]),
            "a directional light from the upper right: silhouette faces have n.L > 0 but "
            "n.h <= 0, where the factor is 0^0 = 1",
            mesa="undefined",
            mesa_note="Mesa drops the light on those faces (its pow(0, 0))",
        )
    )
    cases.append(
        EdgeCase(
            "shininess 0, attenuated light",
            scene([replace(sphere, material=mat(shininess=0.0))], [attenuated]),
            "(n.h)^0 = 1 with an attenuated point light",
            mesa="known departure",
            mesa_note="Mesa evaluates (n.L)^(n.L) instead of 1 for attenuated and spot lights",
        )
    )
    cases.append(
        EdgeCase(
            "shininess 128",
            scene([replace(sphere, material=mat(shininess=128.0))], [key, point]),
            "the largest exponent OpenGL allows",
        )
    )
    # n.L = 0 exactly: the plane's normal is (0, 0, 1) in eye space, the lights lie in
    # its plane (a direction along x; a point in z = 0): ambient 0.2 * 0.2 only.
    cases.append(
        EdgeCase(
            "grazing light n.L = 0",
            scene([plane], [Light(position=(1.0, 0.0, 0.0, 0.0))]),
            "directional light along the plane: n.L = 0 exactly",
            phong_spec="analytic",
            expect=_ambient_only(0.04, 0.04),
        )
    )
    cases.append(
        EdgeCase(
            "grazing point light n.L = 0",
            scene([plane], [Light(position=(3.0, 0.5, 0.0, 1.0))]),
            "point light in the plane: n.L = 0 exactly at every point",
            phong_spec="analytic",
            expect=_ambient_only(0.04, 0.04),
        )
    )
    zero_area = _zero_area_mesh(folder)
    cases.append(
        EdgeCase(
            "zero-area triangles",
            scene([Object(mesh=zero_area, material=_EDGE_MATERIAL)], [key, point]),
            "collinear, repeated-index and coincident-vertex triangles over a quad",
        )
    )
    slivers = _sliver_mesh(folder)
    cases.append(
        EdgeCase(
            "sliver triangles",
            scene([Object(mesh=slivers, material=_EDGE_MATERIAL)], [key, point]),
            "400 slivers under a pixel tall and needles of height 1e-3 to 1e-7",
        )
    )
    folded = _zero_normal_mesh(folder, with_vn=False)
    folded_vn = _zero_normal_mesh(folder, with_vn=True)
    for normalize in NORMALIZE_MODES:
        cases.append(
            EdgeCase(
                f"zero-length normals ({normalize})",
                scene(
                    [Object(mesh=folded, material=_EDGE_MATERIAL, normalize=normalize)],
                    [key, point],
                ),
                "a folded sheet: smooth normals of zero length along the fold",
                mesa="defined" if normalize != "normalize" else "undefined",
                mesa_note="Mesa normalizes a zero normal (0 * rsq(0))",
            )
        )
    cases.append(
        EdgeCase(
            "zero-length normals (vn 0 0 0)",
            scene(
                [Object(mesh=folded_vn, material=_EDGE_MATERIAL, normals="mesh")],
                [key, point],
            ),
            'the same sheet with normals = "mesh" and vn 0 0 0 in the file',
        )
    )
    # The plane's centre vertex is (0, 0, 0): (0, 0, -3) in eye space, exactly, on
    # the GPU and the CPU alike, and so is the light there. n.VP = 0 at every other
    # point (the light lies in the plane) and VP = 0 at the vertex: ambient only.
    at_vertex = Light(
        position=(0.0, 0.0, 0.0, 1.0),
        ambient=(0.1, 0.1, 0.1, 1.0),
        specular=(1.0, 1.0, 1.0, 1.0),
    )
    cases.append(
        EdgeCase(
            "light at a vertex",
            scene([plane], [at_vertex]),
            "a point light exactly at the plane's centre vertex (distance 0, VP = 0)",
            phong_spec="analytic",
            expect=_ambient_only(0.06, 0.06),
        )
    )
    # with attenuation 1 / (1 + d): 0.04 + 0.1 * 0.2 / (1 + d), d in [0, sqrt 2]
    cases.append(
        EdgeCase(
            "light at a vertex, attenuated",
            scene([plane], [replace(at_vertex, linear_attenuation=1.0)]),
            "the same with linear attenuation: d = 0 at the vertex",
            mesa="undefined",
            mesa_note="Mesa's distance at the vertex is 0 * rsq(0) (NaN)",
            phong_spec="analytic",
            expect=_ambient_only(0.04 + 0.02 / (1.0 + math.sqrt(2.0)), 0.06),
        )
    )
    cases.append(
        EdgeCase(
            "light at a vertex, local viewer",
            scene([plane], [at_vertex], light_model=LightModel(local_viewer=True)),
            "the same with a local viewer (h from VP = 0 and the eye direction)",
            phong_spec="analytic",
            expect=_ambient_only(0.06, 0.06),
        )
    )
    # Spot boundary: the light at (0, 0, 1) looks along +x with a 90 degree cutoff,
    # so every point of the plane with x = 0 (a column of vertices) lies exactly on
    # the cone (c = 0): outside by the strict rule c > cos(cutoff).
    spot = Light(
        position=(0.0, 0.0, 1.0, 1.0),
        spot_direction=(1.0, 0.0, 0.0),
        spot_cutoff=90.0,
        spot_exponent=2.0,
    )
    cases.append(
        EdgeCase(
            "spot cutoff boundary (90)",
            scene([plane], [spot]),
            "the x = 0 column of vertices lies exactly on the cone",
        )
    )
    cases.append(
        EdgeCase(
            "spot cutoff 0",
            scene([plane], [replace(spot, spot_direction=(0.0, 0.0, -1.0), spot_cutoff=0.0)]),
            "a cone of zero angle: c > cos 0 = 1 never holds, the light adds nothing",
            expect=_ambient_only(0.04, 0.04),
        )
    )
    cases.append(
        EdgeCase(
            "spot cutoff boundary, exponent 128",
            scene([plane], [replace(spot, spot_exponent=128.0)]),
            "the boundary with the largest spot exponent",
        )
    )
    fog_sphere = Object(
        primitive=Primitive.make("icosphere", subdivisions=3), material=_EDGE_MATERIAL
    )
    for mode_name, fog in (
        (
            "linear fog start = end",
            Fog(mode="linear", color=(0.2, 0.4, 0.8, 1.0), start=2.5, end=2.5),
        ),
        (
            "linear fog start = end = 0",
            Fog(mode="linear", color=(0.2, 0.4, 0.8, 1.0), start=0.0, end=0.0),
        ),
    ):
        cases.append(
            EdgeCase(
                mode_name,
                scene([fog_sphere], [key], fog=fog),
                "f = clamp(z - end, 0, 1) where (end - z) / (end - start) is undefined",
            )
        )

    flattened = Object(
        primitive=Primitive.make("icosphere", subdivisions=2),
        material=_EDGE_MATERIAL,
        matrix=_m(scale(1.0, 1.0, 0.0)),
    )
    cases.append(
        EdgeCase(
            "singular model matrix",
            scene([flattened], [key]),
            "a sphere scaled by 0 along z: the normal matrix does not exist, normals are 0",
            mesa="undefined",
            mesa_note="Mesa inverts the singular modelview for its normal matrix",
            expect=_ambient_only(0.04, 0.04),
        )
    )
    nan_mesh = folder / "nan_vertex.obj"
    nan_mesh.write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", encoding="utf-8")
    cases.append(
        EdgeCase(
            "NaN vertex coordinate",
            scene([Object(mesh=str(nan_mesh))], [key]),
            "a mesh file with a NaN coordinate: refused with a clear error",
            expect_error=True,
        )
    )

    def scaled(s: float) -> Scene:
        return Scene(
            objects=(
                Object(
                    primitive=Primitive.make("icosphere", subdivisions=3, radius=s),
                    material=_EDGE_MATERIAL,
                ),
                Object(
                    primitive=Primitive.make("plane", size=4.0 * s, subdivisions=4),
                    material=_EDGE_MATERIAL,
                    matrix=_m(translate(0.0, 0.0, -1.2 * s)),
                ),
            ),
            lights=(key, Light(position=(0.8 * s, 0.8 * s, 1.5 * s, 1.0), specular=(1, 1, 1, 1))),
            camera=Camera(eye=(0.0, -1.0 * s, 3.0 * s), near=0.1 * s, far=100.0 * s),
            output=out,
        )

    for s in (1e-4, 1e4):
        cases.append(
            EdgeCase(
                f"coordinates at {s:g}",
                scaled(s),
                f"the unit scene scaled by {s:g} (objects, lights, camera, near and far)",
                baseline=scaled(1.0),
            )
        )
    cases.append(
        EdgeCase(
            "near/far ratio 1e6",
            replace(scaled(1.0), camera=Camera(eye=(0.0, -1.0, 3.0), near=1e-3, far=1e3)),
            "near 1e-3, far 1e3: a sphere 0.2 above a plane, depth at 24 bits",
        )
    )
    return cases


def numerical_edges(
    renderer: Any,
    reference: Any,
    analytic: Any,
    oracle: Any = None,
    *,
    size: int = 64,
    names: Iterable[str] | None = None,
) -> dict[str, Any]:
    """Render every edge case in every mode (float target on) and check: no NaN or
    Inf in our float color or depth; our image equals the specification's (at most
    1 LSB on 99.9 % of pixels, identical coverage; plus the case's closed form);
    it equals the unit-scale scene's where it is one scaled; and Mesa's flat and
    Gouraud images agree where Mesa defines the result (known departures and
    undefined cases are recorded, not counted). ``ok`` is whether every check
    passed."""
    wanted = None if names is None else set(names)
    results: dict[str, Any] = {}
    all_ok = True
    with tempfile.TemporaryDirectory(prefix="glsl-fixedfunc-stability-") as tmp:
        folder = Path(tmp)
        honoured = mesh_normals_honoured(folder)
        for case in edge_cases(folder, size):
            if wanted is not None and case.name not in wanted:
                continue
            results[case.name] = r = _run_edge_case(renderer, reference, analytic, oracle, case)
            all_ok = all_ok and r["ok"]
    return {
        "ok": all_ok,
        "size": size,
        "mesh_vn_normals_honoured": honoured,
        "cases": results,
    }


def _run_edge_case(
    renderer: Any, reference: Any, analytic: Any, oracle: Any, case: EdgeCase
) -> dict[str, Any]:
    r: dict[str, Any] = {"what": case.what, "mesa_expectation": case.mesa, "modes": {}}
    ok = True
    baseline: dict[str, Any] = {}
    for mode in case.modes:
        scene = case.scene.with_shading(mode)
        rec: dict[str, Any] = {}
        try:
            img = renderer.render(scene, float_color=True)
        except FixedFuncError as e:
            rec["error"] = f"{type(e).__name__}: {e}"
            ok = ok and case.expect_error
            r["modes"][mode] = rec
            continue
        if case.expect_error:
            rec["error"] = None  # drawn where a clear error was expected
            ok = False
        rec["finite"] = _finite(img)
        rec["covered"] = int(_covered(img).sum())
        ok = ok and rec["finite"]
        spec_kind = case.phong_spec if mode == "phong" else "reference"
        spec_img = (analytic if spec_kind == "analytic" else reference).render(scene)
        w = _within(img, spec_img)
        w["against"] = spec_kind
        w["agrees"] = _agrees(w, SPEC_SHARE)
        rec["spec"] = w
        ok = ok and w["agrees"]
        if spec_kind == "analytic" and mode == "phong":
            # how the float64 rasterizer fares where the exact surface is the plane
            rw = _within(reference.render(scene), spec_img)
            rec["reference_vs_analytic"] = rw
        if case.expect is not None:
            passed, detail = case.expect(img)
            rec["closed_form"] = {"passed": passed, "detail": detail}
            ok = ok and passed
        if case.baseline is not None:
            base = renderer.render(case.baseline.with_shading(mode), float_color=True)
            bw = _within(img, base)
            bw["agrees"] = _agrees(bw, SPEC_SHARE)
            rec["vs_unit_scale"] = bw
            baseline[mode] = bw
            ok = ok and bw["agrees"]
        if oracle is not None and mode in FIXED_MODES:
            mesa = oracle.render(scene)
            mw = _within(img, mesa)
            agrees = _agrees(mw)
            if agrees:
                status = "agrees"
            elif case.mesa == "defined":
                status = "differs"
                ok = False
            elif case.mesa == "known departure":
                status = f"known departure: {case.mesa_note}"
            else:
                status = f"undefined in Mesa: {case.mesa_note}"
            mw["status"] = status
            # Mesa against the specification's image: where Mesa differs, is it Mesa?
            mw["mesa_vs_spec"] = _within(mesa, spec_img)
            rec["mesa"] = mw
        r["modes"][mode] = rec
    r["ok"] = ok
    return r


# ----------------------------------------------------------------- continuity


CONTINUITY_POINT = (1.5, 2.0, 3.0)
"""The point light of the continuity scene: at least |p| - 1 = 2.9 from the sphere."""


def continuity_scene(
    light_angle_deg: float = 0.0,
    material: Material = CONTINUITY_MATERIAL,
    size: int = 96,
    *,
    point_offset: float | None = None,
) -> Scene:
    """A unit icosphere (3 subdivisions) under a directional light turned
    ``light_angle_deg`` about the y axis, or, with ``point_offset``, under the
    point light :data:`CONTINUITY_POINT` moved by ``point_offset`` along x."""
    if point_offset is None:
        base = np.append(_unit((0.4, 0.5, 1.0)), 0.0)
        position = tuple(float(x) for x in rotate(light_angle_deg, 0.0, 1.0, 0.0) @ base)
    else:
        x, y, z = CONTINUITY_POINT
        position = (x + point_offset, y, z, 1.0)
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=3),
                material=material,
            ),
        ),
        lights=(Light(position=position),),
        output=Output(size=(size, size)),
    )


def lipschitz_bounds(material: Material = CONTINUITY_MATERIAL) -> dict[str, float]:
    """Upper bounds on |d color / d parameter| from equation 2.2 (white light, unit
    normals), per unit of each perturbation:

    - light direction turned by an angle a (radians): n.L changes by at most a,
      h = normalize(L + z) turns by a / (2 cos(theta / 2)) <= a for L within
      120 degrees of the view direction z (half as fast for L near z), and
      |d/dphi cos^s(phi)| is at most sqrt(s) (1 - 1/s)^((s-1)/2) (at
      tan^2 phi = 1 / (s - 1)), so |dC| <= (Dcm + Scm * that) a;
    - diffuse, specular (each channel + d): |dC| <= d;
    - shininess + d: |d x^s / ds| = |x^s ln x| <= 1 / (e s), times Scm.

    Flat and Gouraud colors are these at vertices, interpolated with weights that
    sum to 1, so the bounds hold for every mode."""
    s = material.shininess
    dcm = max(material.diffuse[:3])
    scm = max(material.specular[:3])
    if s > 1.0:
        slope = math.sqrt(s) * (1.0 - 1.0 / s) ** ((s - 1.0) / 2.0)
    else:
        slope = s
    return {
        "light_angle_per_rad": dcm + scm * slope,
        "diffuse": 1.0,
        "specular": 1.0,
        "shininess": scm / (math.e * s) if s > 0 else math.inf,
    }


FLOAT_NOISE = 2e-6
"""Allowance for float32 rounding in a change (a few ulps of a color near 1)."""


def continuity(
    renderer: Any,
    *,
    deltas: Iterable[float] = (1e-3, 1e-2),
    size: int = 96,
) -> dict[str, Any]:
    """The largest per-pixel change of the float image (and of the 8-bit image)
    when the light turns by ``delta`` radians or a material parameter moves by
    ``delta`` (diffuse, specular; shininess by 100 delta), per mode, against
    :func:`lipschitz_bounds`. ``ok``: every change within bound * delta +
    :data:`FLOAT_NOISE` and coverage unchanged."""
    bounds = lipschitz_bounds()
    m0 = CONTINUITY_MATERIAL
    nearest = float(np.linalg.norm(CONTINUITY_POINT)) - 1.0
    directional = continuity_scene(size=size)
    point = continuity_scene(size=size, point_offset=0.0)
    # name: (base scene, perturbed scene for delta, amount, bound per unit)
    perturbations: dict[str, tuple[Scene, Callable[[float], Scene], float, float]] = {
        "light direction": (
            directional,
            lambda d: continuity_scene(math.degrees(d), size=size),
            1.0,
            bounds["light_angle_per_rad"],
        ),
        # moving a point light by d turns VP by at most d / (its distance)
        "point light position": (
            point,
            lambda d: continuity_scene(size=size, point_offset=d),
            1.0,
            bounds["light_angle_per_rad"] / nearest,
        ),
        "diffuse": (
            directional,
            lambda d: continuity_scene(material=_bump(m0, "diffuse", d), size=size),
            1.0,
            bounds["diffuse"],
        ),
        "specular": (
            directional,
            lambda d: continuity_scene(material=_bump(m0, "specular", d), size=size),
            1.0,
            bounds["specular"],
        ),
        "shininess": (
            directional,
            lambda d: continuity_scene(
                material=replace(m0, shininess=m0.shininess + 100.0 * d), size=size
            ),
            100.0,
            bounds["shininess"],
        ),
    }
    results: dict[str, Any] = {}
    ok = True
    for mode in MODES:
        bases: dict[int, Any] = {}
        per: dict[str, Any] = {}
        for name, (base_scene, make, unit, bound) in perturbations.items():
            if id(base_scene) not in bases:
                bases[id(base_scene)] = renderer.render(
                    base_scene.with_shading(mode), float_color=True
                )
            base = bases[id(base_scene)]
            base_rgb = _rgb(base)
            rows = []
            for delta in deltas:
                amount = unit * delta
                img = renderer.render(make(delta).with_shading(mode), float_color=True)
                change = float(np.abs(_rgb(img) - base_rgb).max())
                lsb = int(np.abs(img.color.astype(np.int16) - base.color.astype(np.int16)).max())
                limit = bound * amount + FLOAT_NOISE
                coverage = int((_covered(img) != _covered(base)).sum())
                row_ok = change <= limit and coverage == 0 and _finite(img)
                ok = ok and row_ok
                rows.append(
                    {
                        "delta": amount,
                        "max_change": change,
                        "change_per_unit": change / amount,
                        "bound_per_unit": bound,
                        "max_change_lsb": lsb,
                        "coverage_diff": coverage,
                        "ok": row_ok,
                    }
                )
            per[name] = rows
        results[mode] = per
    return {
        "ok": ok,
        "size": size,
        "bounds": bounds,
        "float_noise": FLOAT_NOISE,
        "material": "ambient 0.2, diffuse 0.4, specular 0.5 grey, shininess 40",
        "modes": results,
    }


def _bump(material: Material, name: str, d: float) -> Material:
    """``material`` with the RGB of color ``name`` raised by ``d``."""
    c = getattr(material, name)
    return replace(material, **{name: (c[0] + d, c[1] + d, c[2] + d, c[3])})


# ------------------------------------------------------------------- the run


@dataclass(frozen=True)
class Plan:
    levels: tuple[int, ...]
    quad_cells: tuple[int, ...]
    highlight_size: int
    frames: int
    step_deg: float
    temporal_subdivisions: int
    temporal_size: int
    normals_size: int
    normals_subdivisions: int
    edge_size: int
    deltas: tuple[float, ...]
    continuity_size: int


FULL = Plan(
    levels=(0, 1, 2, 3, 4, 5),
    quad_cells=(1, 2, 4, 8, 16, 32, 64),
    highlight_size=160,
    frames=121,
    step_deg=0.5,
    temporal_subdivisions=2,
    temporal_size=128,
    normals_size=128,
    normals_subdivisions=4,
    edge_size=64,
    deltas=(1e-4, 1e-3, 1e-2),
    continuity_size=128,
)
QUICK = Plan(
    levels=(0, 1, 2, 3, 4),
    quad_cells=(1, 4, 16, 64),
    highlight_size=96,
    frames=31,
    step_deg=2.0,
    temporal_subdivisions=2,
    temporal_size=64,
    normals_size=64,
    normals_subdivisions=4,
    edge_size=48,
    deltas=(1e-2,),
    continuity_size=64,
)


def checks(report: dict[str, Any]) -> dict[str, bool]:
    """The pass / fail statements of a report (what the test suite asserts, in
    the run's own terms)."""
    out: dict[str, bool] = {}
    lh = report.get("lost_highlights", {})
    for name in ("sphere", "quad"):
        e = lh.get(name)
        if e:
            out[f"lost highlights ({name}): Phong >= 0.95 of the truth at every level"] = (
                min(e["modes"]["phong"]["peak_ratio"]) >= 0.95
            )
            g = e["modes"]["gouraud"]["peak_ratio"]
            out[f"lost highlights ({name}): Gouraud < 0.5 of the truth at the coarsest level"] = (
                g[0] < 0.5
            )
    t = report.get("temporal", {})
    for what in ("light", "object"):
        e = t.get(what)
        if e:
            s = e["summary"]
            out[f"temporal ({what}): Phong's largest peak step < Gouraud's"] = (
                s["phong"]["max_step_change"] < s["gouraud"]["max_step_change"]
            )
    n = report.get("normals", {}).get("cases", {})
    if n:
        out["normals: ours agrees with Mesa in every case (flat, Gouraud)"] = all(
            w["agrees"] for c in n.values() for w in c["agreement"].values()
        )
        out["normals: no NaN / Inf"] = all(
            o["finite"] for c in n.values() for o in c["ours"].values()
        )
    ne = report.get("numerical_edges")
    if ne:
        out["numerical edges: finite everywhere, the spec's result, Mesa's where defined"] = ne[
            "ok"
        ]
    c = report.get("continuity")
    if c:
        out["continuity: every change within its bound"] = c["ok"]
    return out


def run(
    out_dir: str | os.PathLike,
    quick: bool = False,
    *,
    plan: Plan | None = None,
    progress: bool = False,
    charts: bool = True,
) -> dict[str, Any]:
    """All five measurements; writes ``report.json`` and (with ``charts``) the three
    charts into ``out_dir`` (made if missing). Returns the report."""
    from .analytic import AnalyticRenderer
    from .errors import OutputError
    from .output import save_text
    from .reference import ReferenceRenderer
    from .renderer import Renderer

    if plan is None:
        plan = QUICK if quick else FULL
    if charts:
        _figure_class()  # fail before the measurements, not after them
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{out}: cannot make the folder: {e.strerror or e}") from None
    report: dict[str, Any] = {}
    notes: list[str] = []
    timings: dict[str, float] = {}
    start = time.perf_counter()

    def step(name: str, fn: Callable[[], dict[str, Any]]) -> None:
        t0 = time.perf_counter()
        if progress:
            print(f"  {name} ...", flush=True)
        report[name] = fn()
        timings[name] = round(time.perf_counter() - t0, 3)

    with Renderer() as renderer:
        analytic = AnalyticRenderer()
        reference = ReferenceRenderer()
        oracle = _oracle(notes)
        try:
            step(
                "lost_highlights",
                lambda: lost_highlights(
                    renderer,
                    analytic,
                    plan.levels,
                    quad_cells=plan.quad_cells,
                    size=plan.highlight_size,
                ),
            )
            step(
                "temporal",
                lambda: temporal(
                    renderer,
                    analytic,
                    frames=plan.frames,
                    step_deg=plan.step_deg,
                    subdivisions=plan.temporal_subdivisions,
                    size=plan.temporal_size,
                ),
            )
            step(
                "normals",
                lambda: normals(
                    renderer,
                    analytic,
                    oracle,
                    subdivisions=plan.normals_subdivisions,
                    size=plan.normals_size,
                ),
            )
            step(
                "numerical_edges",
                lambda: numerical_edges(renderer, reference, analytic, oracle, size=plan.edge_size),
            )
            step(
                "continuity",
                lambda: continuity(renderer, deltas=plan.deltas, size=plan.continuity_size),
            )
        finally:
            if oracle is not None:
                oracle.close()
        info = renderer.info
    report["checks"] = checks(report)
    report["meta"] = {
        "quick": quick,
        "renderer": info,
        "mesa_oracle": oracle is not None,
        "seconds": round(time.perf_counter() - start, 3),
        "timings": timings,
        "notes": notes,
    }
    save_text(out / "report.json", json.dumps(_jsonable(report), indent=1) + "\n")
    if charts:
        write_charts(report, out)
    return report


def _oracle(notes: list[str]) -> Any:
    try:
        from .legacy import LegacyRenderer

        return LegacyRenderer()
    except FixedFuncError as e:
        notes.append(f"no Mesa comparison: {e}")
        return None


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        f = float(x)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return f
    return x


# --------------------------------------------------------------------- charts


def _figure_class() -> Any:
    """matplotlib's Figure, imported on first use. Figures are drawn on an Agg
    canvas of their own (:func:`_save`), so no pyplot backend is chosen or
    changed for the rest of the process."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        from .errors import OutputError

        raise OutputError(
            "the stability charts need matplotlib: pip install 'glsl-fixedfunc[charts]'"
        ) from None
    return Figure


COLORS = {"flat": "tab:blue", "gouraud": "tab:orange", "phong": "tab:green", "truth": "black"}


def _save(fig: Any, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from .output import write_atomic

    FigureCanvasAgg(fig)
    fig.tight_layout()
    write_atomic(path, lambda f: fig.savefig(f, format="png"))


def write_charts(report: dict[str, Any], out_dir: str | os.PathLike) -> list[Path]:
    """``lost_highlights.png``, ``temporal.png`` and ``normals.png`` from a report."""
    out = Path(out_dir)
    written = []
    if "lost_highlights" in report:
        written.append(_chart_lost_highlights(report["lost_highlights"], out))
    if "temporal" in report:
        written.append(_chart_temporal(report["temporal"], out))
    if "normals" in report:
        written.append(_chart_normals(report["normals"], out))
    return written


def _chart_lost_highlights(lh: dict[str, Any], out: Path) -> Path:
    Figure = _figure_class()
    fig = Figure(figsize=(12, 8.5), dpi=100)
    axes = fig.subplots(2, 2, sharex="col")
    titles = {
        "sphere": "highlight inside a triangle (icosphere, directional light)",
        "quad": "highlight inside a quad (plane, point light)",
    }
    for col, name in enumerate(("sphere", "quad")):
        e = lh.get(name)
        top, bottom = axes[0][col], axes[1][col]
        if not e:
            top.set_visible(False)
            bottom.set_visible(False)
            continue
        tris = e["triangles"]
        for mode in MODES:
            rec = e["modes"][mode]
            # flat and Phong both capture the sphere's peak: draw flat on top, dashed
            style = "o--" if mode == "flat" else "o-"
            top.plot(tris, rec["peak_ratio"], style, color=COLORS[mode], label=mode, zorder=3)
            bottom.plot(tris, rec["energy_ratio"], style, color=COLORS[mode], label=mode)
        if "phong_unrenormalized_peak_ratio" in e:
            top.plot(
                tris,
                e["phong_unrenormalized_peak_ratio"],
                "x:",
                color="tab:red",
                markersize=10,
                zorder=4,
                label="Phong without renormalization (computed)",
            )
        for ax in (top, bottom):
            ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
            ax.set_xscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(loc="lower right", fontsize=8)
        top.set_ylim(-0.05, 1.15)
        top.set_ylabel("peak captured / true peak")
        top.set_title(titles[name])
        bottom.set_ylabel("integrated highlight / truth's")
        bottom.set_xlabel("triangles")
    fig.suptitle(
        "Lost highlights: specular peak and integrated highlight against the analytic truth"
    )
    path = out / "lost_highlights.png"
    _save(fig, path)
    return path


def _chart_temporal(t: dict[str, Any], out: Path) -> Path:
    Figure = _figure_class()
    fig = Figure(figsize=(12, 7), dpi=100)
    axes = fig.subplots(2, 2, sharex="col")
    angles = t["angles_deg"]
    for col, what in enumerate(("light", "object")):
        e = t.get(what)
        if not e:
            continue
        top, bottom = axes[0][col], axes[1][col]
        for m in (*MODES, "truth"):
            style = "-" if m != "truth" else "--"
            top.plot(angles, e["peak"][m], style, color=COLORS[m], label=m)
            delta = np.abs(np.diff(e["peak"][m]))
            bottom.plot(angles[1:], delta, style, color=COLORS[m], label=m)
        top.set_title(f"moving {what}: {t['setup']['step_deg']} degrees a frame")
        top.set_ylabel("peak brightness")
        bottom.set_ylabel("|peak change| per frame")
        bottom.set_xlabel(f"{what} angle (degrees)")
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
    fig.suptitle(
        f"Temporal stability on a coarse icosphere ({t['setup']['subdivisions']} subdivisions): "
        "Gouraud's highlight pops, Phong's holds"
    )
    path = out / "temporal.png"
    _save(fig, path)
    return path


def _chart_normals(n: dict[str, Any], out: Path) -> Path:
    Figure = _figure_class()
    cases = n["cases"]
    scalings = list(dict.fromkeys(c["scaling"] for c in cases.values()))
    fig = Figure(figsize=(13, 4.6), dpi=100)
    axes = fig.subplots(1, len(NORMALIZE_MODES), sharey=True)
    series = [
        ("ours flat", "ours", "flat", "tab:blue", None),
        ("Mesa flat", "mesa", "flat", "tab:blue", "//"),
        ("ours Gouraud", "ours", "gouraud", "tab:orange", None),
        ("Mesa Gouraud", "mesa", "gouraud", "tab:orange", "//"),
        ("ours Phong", "ours", "phong", "tab:green", None),
    ]
    width = 0.8 / len(series)
    x = np.arange(len(scalings))
    for ax, normalize in zip(axes, NORMALIZE_MODES):
        for k, (label, side, mode, color, hatch) in enumerate(series):
            ys = []
            for s in scalings:
                rec = cases[f"{s} / {normalize}"][side].get(mode)
                ys.append(rec["ratio"] if rec else np.nan)
            ax.bar(
                x + (k - (len(series) - 1) / 2) * width,
                ys,
                width,
                color=color,
                hatch=hatch,
                edgecolor="white" if hatch is None else "black",
                alpha=0.9 if hatch is None else 0.5,
                label=label,
            )
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
        ax.set_xticks(x)
        ax.set_xticklabels([s.replace("non-uniform ", "") for s in scalings], fontsize=8)
        ax.set_title(f"normalize = {normalize}")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("brightness / truth with unit normals")
    axes[-1].legend(fontsize=8)
    fig.suptitle(
        "Unnormalized normals: too bright or too dark exactly where Mesa's "
        "fixed-function pipeline is"
    )
    path = out / "normals.png"
    _save(fig, path)
    return path


# ------------------------------------------------------------------ summary


def summary_text(report: dict[str, Any]) -> str:
    lines = ["Stability where shading methods fail"]
    lh = report.get("lost_highlights", {})
    for name in ("sphere", "quad"):
        e = lh.get(name)
        if not e:
            continue
        lines.append(f"  lost highlight ({name}), peak captured / true peak, by triangles:")
        lines.append("    " + "triangles".ljust(10) + "".join(f"{t:>9d}" for t in e["triangles"]))
        for mode in MODES:
            lines.append(
                "    "
                + mode.ljust(10)
                + "".join(f"{v:9.3f}" for v in e["modes"][mode]["peak_ratio"])
            )
        if "phong_unrenormalized_peak_ratio" in e:
            lines.append(
                "    "
                + "phong-raw".ljust(10)
                + "".join(f"{v:9.3f}" for v in e["phong_unrenormalized_peak_ratio"])
            )
    t = report.get("temporal", {})
    for what in ("light", "object"):
        e = t.get(what)
        if not e:
            continue
        lines.append(f"  moving {what}: peak range / largest step / mean step per frame")
        for m in (*MODES, "truth"):
            s = e["summary"][m]
            lines.append(
                f"    {m:10s}{s['peak_range']:9.4f}{s['max_step_change']:9.4f}"
                f"{s['mean_step_change']:9.5f}"
            )
    n = report.get("normals", {}).get("cases", {})
    if n:
        lines.append("  normals: Gouraud brightness / truth (ours, Mesa), agreement with Mesa")
        for key, c in n.items():
            ours = c["ours"]["gouraud"]["ratio"]
            mesa = c["mesa"].get("gouraud", {}).get("ratio", float("nan"))
            agree = all(w["agrees"] for w in c["agreement"].values()) if c["agreement"] else None
            lines.append(
                f"    {key:36s} {ours:6.3f} {mesa:6.3f}  "
                + ("agrees" if agree else "n/a" if agree is None else "DIFFERS")
            )
    ne = report.get("numerical_edges")
    if ne:
        lines.append(f"  numerical edges: {'ok' if ne['ok'] else 'FAILED'}")
        for name, c in ne["cases"].items():
            statuses = sorted(
                {m["mesa"]["status"].split(":")[0] for m in c["modes"].values() if "mesa" in m}
            )
            if any(m.get("error") for m in c["modes"].values()):
                statuses.append("(refused with a clear error)")
            lines.append(
                f"    {name:36s} {'ok' if c['ok'] else 'FAIL':5s} Mesa: {', '.join(statuses)}"
            )
    c = report.get("continuity")
    if c:
        lines.append(f"  continuity: {'ok' if c['ok'] else 'FAILED'} (max change per unit / bound)")
        for mode, per in c["modes"].items():
            parts = []
            for name, rows in per.items():
                worst = max(r["change_per_unit"] for r in rows)
                parts.append(f"{name} {worst:.3g}/{rows[0]['bound_per_unit']:.3g}")
            lines.append(f"    {mode:10s}" + "; ".join(parts))
    ch = report.get("checks", {})
    if ch:
        lines.append("  checks:")
        lines += [f"    [{'x' if v else ' '}] {k}" for k, v in ch.items()]
    return "\n".join(lines)


# ------------------------------------------------------------------------ cli


def add_cli(sub) -> None:  # noqa: ANN001 - argparse's private subparsers type
    p = sub.add_parser(
        "stability",
        help="measure where shading methods fail and check the renderer's numerical edges",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        default="stability-out",
        help="output folder (default stability-out)",
    )
    p.add_argument("--quick", action="store_true", help="a small sweep (well under 20 seconds)")
    p.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )
    p.set_defaults(handler=_cmd_stability)


def _cmd_stability(args: argparse.Namespace) -> int:
    report = run(args.out, args.quick)
    print(summary_text(report))
    print(f"Wrote report.json, lost_highlights.png, temporal.png, normals.png in {args.out}")
    edges = report.get("numerical_edges", {})
    return 0 if edges.get("ok", True) else 1
