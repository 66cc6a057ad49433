"""Lost highlights: a highlight inside a large triangle or quad, flat, Gouraud and
Phong against the analytic truth over tessellation levels."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from ...geometry.triangles import build_mesh, primitive_triangles
from ...model.scene import (
    Light,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
)
from .common import MODES, SPECULAR_ONLY, _peak, _rgb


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
