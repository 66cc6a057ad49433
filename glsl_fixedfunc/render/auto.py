"""``shading = "auto"``: the cheapest shading (and, for spheres, tessellation) whose
error stays within an error budget, chosen from measured curves.

The curves are what ``glsl-fixedfunc bench`` measures (``error_curves.json``):
for each shading mode and icosphere subdivision, the 99th percentile of the
per-pixel error against the analytic truth (in LSB) and the warm frame time.
The copy shipped in ``glsl_fixedfunc/data/error_curves.json`` was measured at
512 x 512 with one directional light.

How an "auto" object is decided, with budget B (LSB, the object's
``error_budget`` or else the scene's):

1. A sphere primitive (icosphere or uv_sphere) may be tessellated anew: every
   measured (mode, subdivision) whose p99 error is at most B is a candidate,
   and the fastest candidate wins (ties: the smaller error). The sphere is
   rebuilt as an icosphere of that subdivision, or a uv_sphere with about as
   many triangles.
2. Any other object keeps its triangles: its triangle count is matched to the
   nearest measured subdivision, and the cheapest mode (flat, then Gouraud,
   then Phong) whose error there is at most B wins.
3. Where nothing meets the budget, the most accurate candidate is taken.

The curves describe a sphere filling most of a 512-pixel frame; an object that
covers fewer pixels shows smaller errors, so the choice errs on the safe side
for small objects and is a model, not a guarantee, for very different shapes.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from functools import cache
from importlib import resources

from ..model.scene import Object, Primitive, Scene

MODE_ORDER = ("flat", "gouraud", "phong")


@dataclass(frozen=True)
class CurvePoint:
    mode: str
    subdivisions: int
    triangles: int
    err_mean: float
    err_p99: float
    warm_ms: float


@cache
def shipped_curves() -> tuple[CurvePoint, ...]:
    """The curves shipped with the package."""
    text = (resources.files("glsl_fixedfunc") / "data" / "error_curves.json").read_text()
    return parse_curves(json.loads(text))


def parse_curves(data: dict) -> tuple[CurvePoint, ...]:
    """``error_curves.json`` as written by the benchmark: per mode a list of
    [subdivisions, triangles, err_mean_lsb, err_p99_lsb, warm_ms]."""
    curves = data.get("curves", data)
    points = []
    for mode in MODE_ORDER:
        for row in curves.get(mode, []):
            sub, tris, mean, p99, ms = row[:5]
            points.append(CurvePoint(mode, int(sub), int(tris), float(mean), float(p99), float(ms)))
    if not points:
        raise ValueError("no error curves")
    return tuple(points)


def choose_tessellated(budget: float, curves: tuple[CurvePoint, ...]) -> CurvePoint:
    """Rule 1: the fastest (mode, subdivision) within the budget."""
    ok = [p for p in curves if p.err_p99 <= budget]
    if not ok:
        return min(curves, key=lambda p: (p.err_p99, p.warm_ms))
    return min(ok, key=lambda p: (p.warm_ms, p.err_p99))


def choose_mode(budget: float, triangles: int, curves: tuple[CurvePoint, ...]) -> CurvePoint:
    """Rule 2: at the subdivision nearest in triangle count, the cheapest mode
    within the budget."""
    subs = sorted({(p.subdivisions, p.triangles) for p in curves})
    sub = min(subs, key=lambda s: abs(math.log(max(s[1], 1)) - math.log(max(triangles, 1))))[0]
    at = {p.mode: p for p in curves if p.subdivisions == sub}
    for mode in MODE_ORDER:
        if mode in at and at[mode].err_p99 <= budget:
            return at[mode]
    return min(at.values(), key=lambda p: p.err_p99)


def _resphere(primitive: Primitive, point: CurvePoint) -> Primitive:
    radius = primitive.get("radius")
    if primitive.kind == "icosphere":
        return Primitive.make("icosphere", subdivisions=point.subdivisions, radius=radius)
    n = max(3, round(math.sqrt(point.triangles / 2.0)))
    return Primitive.make("uv_sphere", rings=n, segments=n, radius=radius)


def resolve_object(
    obj: Object, default_budget: float, curves: tuple[CurvePoint, ...] | None = None
) -> Object:
    """``obj`` with "auto" replaced by a concrete choice."""
    curves = curves if curves is not None else shipped_curves()
    budget = obj.error_budget if obj.error_budget is not None else default_budget
    p = obj.primitive
    if p is not None and p.kind in ("icosphere", "uv_sphere"):
        point = choose_tessellated(budget, curves)
        return replace(obj, shading=point.mode, primitive=_resphere(p, point))
    from ..geometry.triangles import object_triangles

    triangles = int(object_triangles(obj).faces.shape[0])
    return replace(obj, shading=choose_mode(budget, triangles, curves).mode)


def resolve(scene: Scene, curves: tuple[CurvePoint, ...] | None = None) -> Scene:
    """The scene with every "auto" object decided; unchanged where there is none."""
    if not any(o.shading_mode(scene.shading) == "auto" for o in scene.objects):
        return scene
    objects = tuple(
        resolve_object(replace(o, shading="auto"), scene.error_budget, curves)
        if o.shading_mode(scene.shading) == "auto"
        else o
        for o in scene.objects
    )
    shading = "gouraud" if scene.shading == "auto" else scene.shading
    return replace(scene, objects=objects, shading=shading)
