"""Continuity: small perturbations of light and material against the bounds the
lighting equation's derivatives give."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import replace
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
from ...model.transforms import rotate, unit
from .common import CONTINUITY_MATERIAL, MODES, _covered, _finite, _rgb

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
        base = np.append(unit((0.4, 0.5, 1.0)), 0.0)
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
    :data:`FLOAT_NOISE` and coverage unchanged.

    Longer than most functions on purpose: the table of perturbations (what
    moves, by how much, and its derived bound) is written out where it is used."""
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
        for name, (base_scene, make, step, bound) in perturbations.items():
            if id(base_scene) not in bases:
                bases[id(base_scene)] = renderer.render(
                    base_scene.with_shading(mode), float_color=True
                )
            base = bases[id(base_scene)]
            base_rgb = _rgb(base)
            rows = []
            for delta in deltas:
                amount = step * delta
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
