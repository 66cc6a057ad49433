"""``glsl-fixedfunc bench --frames``: what a user's animation loop costs.

Every frame is a new :class:`~glsl_fixedfunc.model.scene.Scene` made with
``dataclasses.replace`` from the one before, drawn and read back (RGBA8 color
and float32 depth), as an application that moves a camera does. The scene is
an icosphere of radius 1 (subdivisions 3, 5, 7: 1,280, 20,480 and 327,680
triangles) in a red material under a directional and a point light, the eye at
distance 3 and elevation 0.35 rad. Three kinds of change:

- ``camera``: the eye orbits the y axis by 1 degree a frame;
- ``light``: the point light orbits the y axis by 1 degree a frame;
- ``material``: the material's diffuse color changes a little every frame.

For each point: 3 warm-up frames, then 50 timed ones; per frame, in turn
(the order alternating), the GLSL renderer and Mesa's fixed-function pipeline
(:class:`~glsl_fixedfunc.verify.legacy.LegacyRenderer`) draw the same scene, so
both see the same load. Times are medians over the frames:

- ``scene_ms``: building the frame's Scene (``dataclasses.replace``, with the
  dataclasses' validation), the application's share;
- ``python_ms``: :meth:`Renderer.prepare`, the renderer's CPU work in Python
  (the plan: variant keys, meshes, uniform bytes), which a changed scene
  redoes in part;
- ``draw_ms``: :meth:`Renderer.render` of the prepared scene: uploads, draw
  calls, llvmpipe's vertex and fragment work, the readback;
- ``ours_ms`` = python + draw; ``legacy_ms``: the legacy pipeline's
  ``render`` (its own Python calls included; it has no Phong shading and draws
  Phong rows Gouraud, so Phong rows carry the legacy time of Gouraud shading).
- measured from outside (:mod:`glsl_fixedfunc.tools.bench.outside`), for the
  single-sampled rows of a moving camera: ``out_ours_ms``, the renderer in a
  Python process of its own (the frame's Scene, render, color and depth read
  back), and ``out_mesa_ms``, a minimal C program drawing the same frames with
  Mesa's fixed-function pipeline (client arrays, ``glReadPixels`` of color and
  depth), the two processes frame by frame in turn; ``out_ratio`` = ours / Mesa.

:func:`object_scaling` measures ``python_ms`` of a moving camera against the
number of objects, :func:`loop_python` the same in a loop of this renderer
alone, and :func:`side_by_side` the renderer's own ratios (Phong against
Gouraud, 4x MSAA and the post filter against single-sampled), its six
configurations drawn in turn every frame. The results are written as
``frames.csv`` and ``frames.md``.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import os
import statistics
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ...model.scene import Scene
from .frame_scenes import CHANGES, frame_scene, next_scene

FRAMES = 50
WARMUP = 3

COLUMNS = (
    "change",
    "shading",
    "subdivisions",
    "triangles",
    "size",
    "samples",
    "antialias",
    "scene_ms",
    "python_ms",
    "draw_ms",
    "ours_ms",
    "legacy_ms",
    "ratio",
    "out_ours_ms",
    "out_mesa_ms",
    "out_ratio",
)


# --------------------------------------------------------------------- scenes


# ------------------------------------------------------------------- measuring


@dataclass(frozen=True)
class Point:
    change: str
    shading: str
    subdivisions: int
    size: int
    samples: int = 0
    antialias: str = "none"


def full_points() -> list[Point]:
    points = [
        Point("camera", shading, sub, size, samples, antialias)
        for size in (512, 1024)
        for samples, antialias in ((0, "none"), (4, "none"))
        for sub in (3, 5, 7)
        for shading in ("gouraud", "phong")
    ]
    points += [Point(c, "gouraud", sub, 512) for c in ("light", "material") for sub in (3, 5, 7)]
    return points


def quick_points() -> list[Point]:
    return [Point(c, "gouraud", 3, 256) for c in CHANGES] + [Point("camera", "phong", 3, 256)]


def _median_ms(values: Iterable[float]) -> float:
    return statistics.median(values) * 1e3


def _time_ours(renderer: Any, scene: Scene) -> tuple[float, float]:
    """Seconds in ``prepare`` (Python) and in ``render`` of the prepared scene."""
    a = time.perf_counter()
    renderer.prepare(scene)
    b = time.perf_counter()
    renderer.render(scene)
    return b - a, time.perf_counter() - b


def _time_legacy(legacy: Any, scene: Scene) -> float:
    a = time.perf_counter()
    legacy.render(scene)
    return time.perf_counter() - a


def measure_point(
    renderer: Any, legacy: Any, point: Point, frames: int = FRAMES, warmup: int = WARMUP
) -> dict[str, Any]:
    """One row: ``renderer`` and ``legacy`` (None: not measured) frame by frame."""
    from ...geometry.triangles import build_mesh

    scene = frame_scene(
        point.subdivisions, point.size, point.shading, point.samples, point.antialias
    )
    # Mesa's pipeline has no post filter: it draws the same frames without one
    legacy_scene = frame_scene(point.subdivisions, point.size, "gouraud", point.samples)
    times: dict[str, list[float]] = {"scene": [], "python": [], "draw": [], "legacy": []}
    for i in range(warmup + frames):
        t0 = time.perf_counter()
        scene = next_scene(scene, point.change, i)
        t1 = time.perf_counter()
        legacy_scene = next_scene(legacy_scene, point.change, i)

        if legacy is not None and i % 2:
            lt = _time_legacy(legacy, legacy_scene)
            py, dr = _time_ours(renderer, scene)
        else:
            py, dr = _time_ours(renderer, scene)
            lt = _time_legacy(legacy, legacy_scene) if legacy is not None else math.nan
        if i >= warmup:
            times["scene"].append(t1 - t0)
            times["python"].append(py)
            times["draw"].append(dr)
            times["legacy"].append(lt)
    ours_ms = _median_ms(p + d for p, d in zip(times["python"], times["draw"]))
    legacy_ms = _median_ms(times["legacy"]) if legacy is not None else None
    return {
        **dataclasses.asdict(point),
        "triangles": build_mesh(scene.objects[0], point.shading).triangle_count,
        "scene_ms": _median_ms(times["scene"]),
        "python_ms": _median_ms(times["python"]),
        "draw_ms": _median_ms(times["draw"]),
        "ours_ms": ours_ms,
        "legacy_ms": legacy_ms,
        "ratio": ours_ms / legacy_ms if legacy_ms else None,
    }


def object_scaling(
    renderer: Any, counts: Iterable[int] = (1, 2, 4, 8, 16), frames: int = 200
) -> list[tuple[int, float]]:
    """(objects, median ``prepare`` ms) of a moving camera over ``counts`` objects
    (spheres of 80 triangles side by side, 64 x 64 pixels: Python's share only)."""
    out = []
    for n in counts:
        base = frame_scene(1, 64)
        sphere = base.objects[0]
        objects = tuple(
            replace(sphere, matrix=((1, 0, 0, k - n / 2), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)))
            for k in range(n)
        )
        scene = replace(base, objects=objects)
        times = []
        for i in range(frames):
            scene = next_scene(scene, "camera", i)
            t = time.perf_counter()
            renderer.prepare(scene)
            times.append(time.perf_counter() - t)
        out.append((n, _median_ms(times[WARMUP:])))
    return out


def loop_python(
    renderer: Any, frames: int = FRAMES, warmup: int = WARMUP, size: int = 512
) -> float:
    """Median ms of ``Renderer.prepare`` per frame in an animation loop of this
    renderer alone (the camera orbiting the 1,280-triangle sphere, each frame
    drawn and read back): the rows' "python ms" has Mesa's frame in between."""
    scene = frame_scene(3, size)
    times = []
    for i in range(warmup + frames):
        scene = next_scene(scene, "camera", i)
        py, _ = _time_ours(renderer, scene)
        if i >= warmup:
            times.append(py)
    return _median_ms(times)


def _block_ms(renderer: Any, scene: Scene, frames: int) -> float:
    for _ in range(WARMUP):
        renderer.render(scene)
    times = []
    for _ in range(frames):
        t = time.perf_counter()
        renderer.render(scene)
        times.append(time.perf_counter() - t)
    return _median_ms(times)


def where_time_goes(renderer: Any, size: int = 512, frames: int = 20) -> list[tuple[str, float]]:
    """Micro-measurements behind the targets (median ms of a static frame):
    Phong with 0, 1 and 2 lights against Gouraud (the per-fragment cost of a
    light), an empty frame with and without 4x MSAA (clear, resolve, readback),
    and Phong with 4x MSAA with back faces culled or not (llvmpipe shades every
    rasterized fragment when multisampling: see docs/bench/limits.md), and Phong
    with the post filter (output.antialias = "post") instead."""
    base = frame_scene(3, size, "phong")
    out = [("gouraud, 2 lights", _block_ms(renderer, frame_scene(3, size, "gouraud"), frames))]
    for n in (0, 1, 2):
        out.append(
            (
                f"phong, {n} lights",
                _block_ms(renderer, replace(base, lights=base.lights[:n]), frames),
            )
        )
    for samples in (0, 4):
        empty = replace(base, objects=(), output=replace(base.output, samples=samples))
        out.append((f"empty frame, {samples} samples", _block_ms(renderer, empty, frames)))
    msaa = frame_scene(3, size, "phong", samples=4)
    out.append(("phong, 4 samples, cull none", _block_ms(renderer, msaa, frames)))
    culled = replace(msaa, objects=tuple(replace(o, cull="back") for o in msaa.objects))
    out.append(("phong, 4 samples, cull back", _block_ms(renderer, culled, frames)))
    out.append(("phong, 0 samples, cull none", _block_ms(renderer, base, frames)))
    post = frame_scene(3, size, "phong", antialias="post")
    out.append(("phong, 0 samples, post filter", _block_ms(renderer, post, frames)))
    return out


SIDE_BY_SIDE = (
    ("gouraud", 0, "none"),
    ("phong", 0, "none"),
    ("gouraud", 4, "none"),
    ("phong", 4, "none"),
    ("gouraud", 0, "post"),
    ("phong", 0, "post"),
)
"""The renderer's configurations whose ratios the targets name (shading, samples,
antialias), timed in turn frame by frame on the same orbit."""


def side_by_side(
    renderer: Any, subdivisions: int, size: int, frames: int = FRAMES, warmup: int = WARMUP
) -> dict[str, Any]:
    """Median ms per frame (moving camera, drawn and read back) of each of the
    :data:`SIDE_BY_SIDE` configurations, the six drawn in turn every frame, so
    that their ratios are measured side by side."""
    from ...geometry.triangles import build_mesh

    scenes = {c: frame_scene(subdivisions, size, *c) for c in SIDE_BY_SIDE}
    times: dict[tuple[str, int, str], list[float]] = {c: [] for c in SIDE_BY_SIDE}
    for i in range(warmup + frames):
        for c in SIDE_BY_SIDE:
            scenes[c] = next_scene(scenes[c], "camera", i)
            t = time.perf_counter()
            renderer.render(scenes[c])
            if i >= warmup:
                times[c].append(time.perf_counter() - t)
    first = scenes[SIDE_BY_SIDE[0]].objects[0]
    return {
        "subdivisions": subdivisions,
        "size": size,
        "triangles": build_mesh(first, "gouraud").triangle_count,
        "ms": {c: _median_ms(v) for c, v in times.items()},
    }


def side_by_side_lines(sides: list[dict[str, Any]]) -> list[str]:
    """The markdown table of :func:`side_by_side` results and their ratios."""
    names = [
        f"{sh} {'4x' if n else ''}{'post' if aa != 'none' else ''}".strip()
        for sh, n, aa in SIDE_BY_SIDE
    ]
    head = "| triangles | size | " + " | ".join(f"{n} ms" for n in names)
    head += " | Phong / Gouraud | Phong 4x / Phong | Phong post / Phong | Gouraud 4x / Gouraud"
    head += " | Gouraud post / Gouraud |"
    lines = [head, "| ---: | ---: |" + " ---: |" * (len(names) + 5)]
    for r in sides:
        ms = r["ms"]
        g, p = ms["gouraud", 0, "none"], ms["phong", 0, "none"]
        ratios = (
            p / g,
            ms["phong", 4, "none"] / p,
            ms["phong", 0, "post"] / p,
            ms["gouraud", 4, "none"] / g,
            ms["gouraud", 0, "post"] / g,
        )
        lines.append(
            f"| {r['triangles']:,} | {r['size']} | "
            + " | ".join(f"{ms[c]:.2f}" for c in SIDE_BY_SIDE)
            + " | "
            + " | ".join(f"{x:.2f}x" for x in ratios)
            + " |"
        )
    return lines


def run_frames(
    points: list[Point],
    frames: int = FRAMES,
    warmup: int = WARMUP,
    progress: Callable[[str], None] | None = None,
    scaling: bool = True,
    sides: Iterable[tuple[int, int]] = (),
    outside: bool = True,
) -> tuple[list[dict[str, Any]], list[tuple[int, float]], dict[str, str], list[dict[str, Any]]]:
    """Measure ``points``, the object scaling and the :func:`side_by_side` runs of
    ``sides`` ((subdivisions, size) pairs); rows, scaling, notes, side-by-side.
    With ``outside``, the single-sampled moving-camera rows are measured from
    outside too (:func:`_measure_outside`)."""
    from ...errors import FixedFuncError
    from ...render.renderer import Renderer

    renderer = Renderer()
    legacy = None
    notes: dict[str, str] = {}
    try:
        try:
            from ...verify.legacy import LegacyRenderer

            legacy = LegacyRenderer()
            notes["legacy"] = "{GL_RENDERER} ({GL_VERSION})".format(**legacy.info())
        except FixedFuncError as e:
            notes["legacy"] = f"not measured: {e}"
        notes["renderer"] = "{GL_RENDERER} ({GL_VERSION})".format(**renderer.info)
        rows = []
        for point in points:
            if progress is not None:
                progress(f"{point.change} {point.shading} s{point.subdivisions} {point.size}px")
            rows.append(measure_point(renderer, legacy, point, frames, warmup))
            if outside and _outside_point(point):
                rows[-1].update(_measure_outside(point, frames, warmup, notes))
        side_rows = []
        for sub, size in sides:
            if progress is not None:
                progress(f"side by side s{sub} {size}px")
            side_rows.append(side_by_side(renderer, sub, size, frames, warmup))
        scale = object_scaling(renderer) if scaling else []
        if scaling:
            notes["python per frame in a loop of this renderer alone (1,280 triangles, 512px)"] = (
                f"{loop_python(renderer, frames, warmup):.3f} ms"
            )
            notes.update(
                (f"static 512x512 frame, {k}", f"{v:.2f} ms") for k, v in where_time_goes(renderer)
            )
    finally:
        renderer.close()
        if legacy is not None:
            legacy.close()
    notes["load"] = _load()
    return rows, scale, notes, side_rows


def _outside_point(point: Point) -> bool:
    return point.change == "camera" and point.samples == 0 and point.antialias == "none"


def _measure_outside(
    point: Point, frames: int, warmup: int, notes: dict[str, str]
) -> dict[str, Any]:
    """The out_* columns of ``point``: the renderer and the minimal Mesa program,
    each in its own process (:mod:`glsl_fixedfunc.tools.bench.outside`); empty,
    with a note, where the Mesa program cannot be built or run."""
    from . import outside

    if "outside" in notes and notes["outside"].startswith("not measured"):
        return {}
    try:
        r = outside.measure_gouraud_against_mesa(
            point.subdivisions, point.size, point.shading, frames, warmup
        )
    except (outside.OutsideError, OSError) as e:
        notes["outside"] = f"not measured: {e}"
        return {}
    notes["outside"] = (
        "out_*: each in a process of its own, frame by frame in turn; the minimal Mesa "
        f"program (mesa_frames.c, gcc -O2 -lEGL -lGL) on {r['mesa_renderer']}"
    )
    return {"out_ours_ms": r["ours_ms"], "out_mesa_ms": r["mesa_ms"], "out_ratio": r["ratio"]}


def _load() -> str:
    try:
        one, five, fifteen = os.getloadavg()
    except OSError:
        return "unknown"
    return f"{one:.2f} {five:.2f} {fifteen:.2f} (1, 5, 15 min) on {os.cpu_count()} cores"


# ---------------------------------------------------------------------- output


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.3f}" if abs(v) < 1 else f"{v:.2f}"
    return str(v)


def csv_text(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow([_fmt(r.get(c)) for c in COLUMNS])
    return buf.getvalue()


def ratio_lines(rows: list[dict[str, Any]]) -> list[str]:
    """Gouraud against Mesa's pipeline, from the rows (each drew both pipelines in
    turn on the same frames); the renderer's own ratios are :func:`side_by_side`'s."""
    out = []
    for r in rows:
        if (
            r["shading"] == "gouraud"
            and r["samples"] == 0
            and r.get("antialias", "none") == "none"
            and r["ratio"]
        ):
            out.append(
                f"Gouraud / Mesa's pipeline, {r['change']}, {r['triangles']:,} triangles, "
                f"{r['size']}px: {r['ratio']:.2f}x ({r['ours_ms']:.2f} / {r['legacy_ms']:.2f} ms)"
            )
            if r.get("out_ratio"):
                out[-1] += (
                    f"; from outside against the minimal Mesa program {r['out_ratio']:.2f}x "
                    f"({r['out_ours_ms']:.2f} / {r['out_mesa_ms']:.2f} ms)"
                )
    return out


def markdown(
    rows: list[dict[str, Any]],
    scale: list[tuple[int, float]],
    notes: dict[str, str],
    sides: list[dict[str, Any]] | None = None,
) -> str:
    head = (
        "| change | shading | triangles | size | samples | antialias | scene ms | python ms "
        "| draw ms | ours ms | legacy ms | ours / legacy | outside: ours ms | outside: Mesa "
        "program ms | outside: ours / Mesa |"
    )
    lines = [
        "# glsl-fixedfunc bench --frames",
        "",
        f"A new Scene per frame; medians of {FRAMES} frames after {WARMUP} warm-up frames, "
        "the two pipelines in turn on the same frames.",
        "",
        *(f"- {k}: {v}" for k, v in notes.items()),
        "",
        head,
        "| --- | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: "
        "| ---: | ---: | ---: |",
    ]
    for r in rows:
        lines.append(
            f"| {r['change']} | {r['shading']} | {r['triangles']:,} | {r['size']} | {r['samples']} "
            f"| {r.get('antialias', 'none')} | {_fmt(r['scene_ms'])} | {_fmt(r['python_ms'])} "
            f"| {_fmt(r['draw_ms'])} "
            f"| {_fmt(r['ours_ms'])} | {_fmt(r['legacy_ms']) or 'n/a'} "
            f"| {_fmt(r['ratio']) or 'n/a'} | {_fmt(r.get('out_ours_ms'))} "
            f"| {_fmt(r.get('out_mesa_ms'))} | {_fmt(r.get('out_ratio'))} |"
        )
    lines += ["", "## Ratios", "", *(f"- {line}" for line in ratio_lines(rows))]
    if sides:
        lines += [
            "",
            "## Side by side: shading and anti-aliasing (moving camera)",
            "",
            "The six configurations drawn in turn every frame on the same orbit "
            f"(medians of {FRAMES} frames); the ratios the targets name.",
            "",
            *side_by_side_lines(sides),
        ]
    if scale:
        lines += [
            "",
            "## Python per frame against the number of objects (moving camera)",
            "",
            "| objects | prepare ms | per object ms |",
            "| ---: | ---: | ---: |",
            *(f"| {n} | {ms:.3f} | {ms / n:.3f} |" for n, ms in scale),
        ]
    return "\n".join(lines) + "\n"


def write_results(
    out_dir: str | os.PathLike,
    rows: list[dict[str, Any]],
    scale: list[tuple[int, float]],
    notes: dict[str, str],
    sides: list[dict[str, Any]] | None = None,
) -> Path:
    from ...output.files import make_folder, save_text

    out = make_folder(out_dir)
    save_text(out / "frames.csv", csv_text(rows))
    save_text(out / "frames.md", markdown(rows, scale, notes, sides))
    return out / "frames.md"
