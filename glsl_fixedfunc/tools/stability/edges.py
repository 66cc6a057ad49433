"""Numerical edges: degenerate geometry, boundary values and extreme scales; no NaN
or Inf, the specification's result, Mesa's where it defines one."""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import FixedFuncError
from ...geometry.triangles import build_mesh
from ...model.scene import (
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
from ...model.transforms import matrix_tuple, scale, translate
from .common import (
    FIXED_MODES,
    MODES,
    NORMALIZE_MODES,
    SPEC_SHARE,
    _agrees,
    _covered,
    _finite,
    _rgb,
    _within,
)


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
    the renderer must refuse the scene with a clear error (a FixedFuncError).
    ``min_covered``: the share of the image the object must cover, so that the
    pixels the case is about exist."""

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
    min_covered: float = 0.01


TILTED_PLANE = (
    (-0.8, 0.0, 0.6, 0.0),
    (0.0, 1.0, 0.0, 0.0),
    (-0.6, 0.0, -0.8, 0.0),
    (0.0, 0.0, 0.0, 1.0),
)
"""A rotation about y taking the plane's normal (0, 0, 1) to (0.6, 0, -0.8)."""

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
    return _covered_within(lo, hi)


def _covered_within(lo: float, hi: float) -> Callable[[Any], tuple[bool, str]]:
    """A check that every covered pixel lies in [lo, hi] (float, each channel),
    within half an 8-bit step."""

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
    """The numerical edge cases (mesh files written into ``folder``).

    A long function on purpose: it is a table, one entry per edge case with the
    scene it draws, what the specification gives there and what Mesa does; the
    entries share the few objects and lights defined at the top."""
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
    # The plane turned about y so that its eye-space normal is (0.6, 0, -0.8), an
    # eye-space light along +x: n.L = 0.6 > 0 and n.h = -0.2 / sqrt 2 < 0 at every
    # point, where the factor is 0^0 = 1: 0.04 ambient + 0.3 * 0.6 diffuse + 0.5.
    tilted = Object(
        primitive=Primitive.make("plane", size=2.0, subdivisions=2),
        material=Material(
            ambient=(0.2, 0.2, 0.2, 1.0),
            diffuse=(0.3, 0.3, 0.3, 1.0),
            specular=(0.5, 0.5, 0.5, 1.0),
            shininess=0.0,
        ),
        matrix=TILTED_PLANE,
    )
    cases.append(
        EdgeCase(
            "shininess 0, n.h <= 0 < n.L",
            scene([tilted], [Light(space="eye", position=(1.0, 0.0, 0.0, 0.0))]),
            "a plane with eye-space normal (0.6, 0, -0.8) under an eye-space light along "
            "+x: n.L > 0 >= n.h on every pixel, where the factor is 0^0 = 1",
            expect=_covered_within(0.72, 0.72),
            min_covered=0.3,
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
        matrix=matrix_tuple(scale(1.0, 1.0, 0.0)),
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
                    matrix=matrix_tuple(translate(0.0, 0.0, -1.2 * s)),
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
        rec["enough_covered"] = rec["covered"] >= case.min_covered * _covered(img).size
        ok = ok and rec["finite"] and rec["enough_covered"]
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
