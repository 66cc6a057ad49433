"""``glsl-fixedfunc bench``: speed against accuracy, swept over shading mode,
tessellation, resolution and light setup.

Every point of the sweep is a gold icosphere of radius 1 seen from distance 3
(filling most of the frame) under one of two light setups: ``"1 directional"``
or ``"8 mixed"`` (directional, point, attenuated and spot lights, all enabled).
For each point the bench measures

- ``warm_ms``: the median wall time of ``Renderer.render`` (draw and read back)
  over repeated frames, after two warm-up frames;
- ``first_ms``: the first ``render`` of the scene in a fresh Renderer, so with
  the shader compile (and the vertex upload). A fresh Renderer, not an emptied
  program cache, because the Renderer keeps vertex arrays per variant that hold
  on to their program (an emptied cache would compile the new program and then
  draw with the old one, so Mesa's draw-time shader compile would be missed).
  Mesa keeps compiled shaders on disk: the ``bench`` command sets
  ``MESA_SHADER_CACHE_DISABLE=true`` (unless it is set) so that the compile is
  a cold one;
- ``legacy_ms``: the same scene through Mesa's fixed-function pipeline
  (:class:`~glsl_fixedfunc.verify.legacy.LegacyRenderer`), warm median likewise. It has
  no Phong shading: Phong rows carry the legacy time of Gouraud shading;
- ``uber_ms``: the same scene through ``Renderer(uber=True)``, one program per
  shading mode with every lighting feature as a runtime branch, warm median;
- ``err_mean_lsb`` / ``err_p99_lsb``: the error of the float render against the
  analytic truth (:class:`~glsl_fixedfunc.verify.analytic.AnalyticRenderer`, exact
  ray-cast sphere) over the pixels both cover: the mean absolute difference of
  the RGB channels and the 99th percentile of each pixel's largest channel
  difference, in 8-bit steps (LSB, 1/255);
- ``coverage_diff``: pixels covered in one image and background in the other.

:func:`run_bench` writes ``bench.csv``, ``speed_vs_accuracy.png``,
``bench.md`` and ``error_curves.json`` into the output folder.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FixedFuncError
from ..materials import GOLD
from ..scene import Camera, Light, Object, Output, Primitive, Scene

MODES = ("flat", "gouraud", "phong")
LIGHT_SETUPS = ("1 directional", "8 mixed")
COLUMNS = (
    "mode",
    "subdivisions",
    "triangles",
    "width",
    "height",
    "lights",
    "warm_ms",
    "first_ms",
    "legacy_ms",
    "uber_ms",
    "err_mean_lsb",
    "err_p99_lsb",
    "coverage_diff",
    "series",
)
"""The columns of ``bench.csv``. ``series`` is ``"sweep"`` for the grid and
``"1M triangles"`` for the one-million-triangle row of the full bench."""

CURVE_FIELDS = ("subdivisions", "triangles", "err_mean_lsb", "err_p99_lsb", "warm_ms")
"""The fields of each entry of :func:`error_curves`, in order."""

SWEEP = "sweep"
MILLION = "1M triangles"
DEMO_SCENE = Path(__file__).resolve().parent.parent / "scenes" / "gold_sphere.toml"
ERROR_FLOOR = 1e-2
"""Errors below this (LSB) are drawn at it on the chart's log axis."""


class BenchError(FixedFuncError):
    """The bench cannot run (a missing optional dependency or module)."""


# --------------------------------------------------------------------- scenes


def _light_setups() -> dict[str, tuple[Light, ...]]:
    def rgba(r: float, g: float, b: float) -> tuple[float, float, float, float]:
        return (r, g, b, 1.0)

    one = (Light(position=(0.4, 0.6, 1.0, 0.0), specular=rgba(1, 1, 1)),)
    eight = (
        # two directional lights
        Light(position=(0.5, 0.8, 1.0, 0.0), diffuse=rgba(0.35, 0.3, 0.25), specular=rgba(1, 1, 1)),
        Light(
            position=(-0.8, -0.3, 0.6, 0.0),
            diffuse=rgba(0.1, 0.15, 0.3),
            specular=rgba(0.3, 0.3, 0.5),
        ),
        # two point lights
        Light(
            position=(2.0, 2.0, 2.5, 1.0),
            diffuse=rgba(0.25, 0.2, 0.15),
            specular=rgba(0.6, 0.5, 0.4),
        ),
        Light(
            position=(-2.0, 1.5, 2.0, 1.0),
            diffuse=rgba(0.15, 0.25, 0.15),
            specular=rgba(0.4, 0.6, 0.4),
        ),
        # two attenuated point lights
        Light(
            position=(1.5, -1.5, 2.0, 1.0),
            diffuse=rgba(0.5, 0.3, 0.3),
            specular=rgba(0.8, 0.6, 0.6),
            constant_attenuation=0.5,
            linear_attenuation=0.3,
            quadratic_attenuation=0.1,
        ),
        Light(
            position=(-1.2, -1.8, 1.8, 1.0),
            diffuse=rgba(0.3, 0.3, 0.6),
            quadratic_attenuation=0.3,
        ),
        # two spots, the first narrower than the sphere so that its edge shows
        Light(
            position=(0.0, 2.5, 2.5, 1.0),
            spot_direction=(0.0, -1.0, -1.0),
            spot_cutoff=14.0,
            spot_exponent=8.0,
            diffuse=rgba(0.4, 0.4, 0.3),
            specular=rgba(0.8, 0.8, 0.6),
        ),
        Light(
            position=(-2.5, -1.0, 2.5, 1.0),
            spot_direction=(2.5, 1.0, -2.5),
            spot_cutoff=25.0,
            spot_exponent=20.0,
            linear_attenuation=0.1,
            diffuse=rgba(0.3, 0.4, 0.4),
            specular=rgba(0.6, 0.8, 0.8),
        ),
    )
    return {"1 directional": one, "8 mixed": eight}


LIGHTS: dict[str, tuple[Light, ...]] = _light_setups()


def bench_scene(mode: str, subdivisions: int, size: int, lights: str) -> Scene:
    """The benchmark scene: a gold icosphere of radius 1 at the origin, the eye at
    distance 3, ``size`` x ``size`` pixels, lit by the light setup ``lights``."""
    sphere = Object(
        primitive=Primitive.make("icosphere", subdivisions=subdivisions, radius=1.0),
        material=GOLD,
        shading=mode,
    )
    return Scene(
        objects=(sphere,),
        lights=LIGHTS[lights],
        camera=Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), fovy=45.0, near=1.0, far=6.0),
        output=Output(size=(size, size), background=(0.1, 0.1, 0.15, 1.0)),
        shading=mode,
    )


# ----------------------------------------------------------------------- plans


@dataclass(frozen=True)
class Point:
    mode: str
    subdivisions: int
    size: int
    lights: str
    series: str = SWEEP


@dataclass(frozen=True)
class Plan:
    """What one run measures: the points, frames per warm median, warm-up frames,
    CLI runs of the demo scene (0: none)."""

    name: str
    points: tuple[Point, ...]
    frames: int
    warmup: int = 2
    cli_runs: int = 0


def _grid(
    sizes: Iterable[int],
    subdivisions: Callable[[int], Iterable[int]],
    modes: Callable[[int], Iterable[str]] = lambda size: MODES,
    lights: Callable[[int], Iterable[str]] = lambda size: LIGHT_SETUPS,
) -> list[Point]:
    return [
        Point(mode, sub, size, light)
        for size in sizes
        for light in lights(size)
        for sub in subdivisions(size)
        for mode in modes(size)
    ]


def full_plan() -> Plan:
    points = _grid((256, 512, 1024), lambda size: (1, 3, 5, 7) if size == 1024 else range(1, 8))
    points.append(Point("gouraud", 8, 1024, "1 directional", MILLION))
    return Plan("full", tuple(points), frames=15, cli_runs=3)


def quick_plan() -> Plan:
    points = _grid(
        (256, 512),
        lambda size: range(1, 5),
        modes=lambda size: MODES if size == 256 else ("phong",),
        lights=lambda size: LIGHT_SETUPS if size == 256 else ("1 directional",),
    )
    return Plan("quick", tuple(points), frames=5, cli_runs=3 if DEMO_SCENE.is_file() else 0)


def tiny_plan() -> Plan:
    """For the unit tests: subdivisions 1 to 3 at 64 x 64, 2 frames."""
    return Plan("tiny", tuple(_grid((64,), lambda size: range(1, 4))), frames=2, warmup=1)


# -------------------------------------------------------------------- measuring


def _median_ms(render: Callable[[Scene], Any], scene: Scene, warmup: int, frames: int) -> float:
    for _ in range(warmup):
        render(scene)
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        render(scene)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


@dataclass
class _Truth:
    rgb: np.ndarray  # (H, W, 3) float32 in LSB
    covered: np.ndarray  # (H, W) bool


def _errors(float_color: np.ndarray, depth: np.ndarray, truth: _Truth) -> dict[str, float]:
    covered = depth < 1.0
    both = covered & truth.covered
    coverage_diff = int(np.count_nonzero(covered != truth.covered))
    if not both.any():
        return {"err_mean_lsb": math.nan, "err_p99_lsb": math.nan, "coverage_diff": coverage_diff}
    diff = np.abs(float_color[both, :3].astype(np.float64) * 255.0 - truth.rgb[both])
    return {
        "err_mean_lsb": float(diff.mean()),
        "err_p99_lsb": float(np.percentile(diff.max(axis=1), 99)),
        "coverage_diff": coverage_diff,
    }


class _Progress:
    """A one-line progress bar on stderr, redrawn with a carriage return."""

    def __init__(self, total: int, enabled: bool, stream: Any = None) -> None:
        self.total = max(total, 1)
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self.done = 0
        self.start = time.perf_counter()

    def show(self, label: str) -> None:
        if not self.enabled:
            return
        width = 28
        filled = int(width * self.done / self.total)
        elapsed = time.perf_counter() - self.start
        eta = ""
        if self.done:
            eta = f" ETA {_duration(elapsed / self.done * (self.total - self.done))}"
        bar = "#" * filled + "." * (width - filled)
        line = f"\r[{bar}] {self.done}/{self.total} {_duration(elapsed)}{eta} {label}"
        self.stream.write(f"{line:<100.100}")
        self.stream.flush()

    def step(self) -> None:
        self.done += 1

    def close(self) -> None:
        if self.enabled:
            self.show("done")
            self.stream.write("\n")
            self.stream.flush()


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


@dataclass
class _Run:
    rows: list[dict[str, Any]]
    notes: list[str]
    machine: dict[str, str]
    cli_ms: list[float]
    plan: Plan
    seconds: float


def _measure(plan: Plan, progress: bool) -> _Run:
    from ..geometry import build_mesh
    from ..renderer import Renderer

    try:
        from ..verify.analytic import AnalyticRenderer
    except ImportError as e:
        raise BenchError(
            f"the bench needs the analytic ground truth (glsl_fixedfunc.verify.analytic): {e}"
        ) from None

    started = time.perf_counter()
    notes: list[str] = []
    rows: list[dict[str, Any]] = []
    truths: dict[tuple[int, str], _Truth] = {}
    legacy_times: dict[tuple[int, int, str, str], float | None] = {}
    bar = _Progress(len(plan.points) + (1 if plan.cli_runs else 0), progress)

    renderer = Renderer()
    uber = None
    legacy = None
    try:
        try:
            uber = Renderer(uber=True)  # type: ignore[call-arg]
        except TypeError:
            notes.append("uber_ms is empty: this Renderer has no `uber` keyword yet.")
        try:
            from ..verify.legacy import LegacyRenderer

            legacy = LegacyRenderer()
        except FixedFuncError as e:
            notes.append(f"legacy_ms is empty: no legacy pipeline ({e}).")
        machine = _machine(renderer, legacy)
        analytic = AnalyticRenderer()

        for point in plan.points:
            label = f"{point.mode} s{point.subdivisions} {point.size}px {point.lights}"
            bar.show(label)
            scene = bench_scene(point.mode, point.subdivisions, point.size, point.lights)
            # the mesh is built (and cached) before any timing
            triangles = build_mesh(scene.objects[0], point.mode).triangle_count

            truth = truths.get((point.size, point.lights))
            if truth is None:
                image = analytic.render(scene)
                truth = _Truth(
                    image.float_color[..., :3].astype(np.float64) * 255.0, image.depth < 1.0
                )
                truths[(point.size, point.lights)] = truth

            fresh = Renderer()
            try:
                t0 = time.perf_counter()
                fresh.render(scene)
                first_ms = (time.perf_counter() - t0) * 1e3
            finally:
                fresh.close()

            warm_ms = _median_ms(renderer.render, scene, plan.warmup, plan.frames)
            image = renderer.render(scene, float_color=True)
            errors = _errors(image.float_color, image.depth, truth)

            uber_ms = None
            if uber is not None:
                try:
                    uber_ms = _median_ms(uber.render, scene, plan.warmup, plan.frames)
                except FixedFuncError as e:
                    notes.append(f"uber_ms is empty where the uber-shader failed: {e}")
                    uber.close()
                    uber = None

            legacy_ms = None
            if legacy is not None:
                legacy_mode = "flat" if point.mode == "flat" else "gouraud"
                key = (point.subdivisions, point.size, point.lights, legacy_mode)
                if key not in legacy_times:
                    legacy_scene = bench_scene(
                        legacy_mode, point.subdivisions, point.size, point.lights
                    )
                    legacy_times[key] = _median_ms(
                        legacy.render, legacy_scene, plan.warmup, plan.frames
                    )
                legacy_ms = legacy_times[key]

            rows.append(
                {
                    "mode": point.mode,
                    "subdivisions": point.subdivisions,
                    "triangles": triangles,
                    "width": point.size,
                    "height": point.size,
                    "lights": point.lights,
                    "warm_ms": warm_ms,
                    "first_ms": first_ms,
                    "legacy_ms": legacy_ms,
                    "uber_ms": uber_ms,
                    **errors,
                    "series": point.series,
                }
            )
            bar.step()

        cli_ms: list[float] = []
        if plan.cli_runs:
            bar.show("CLI render of the demo scene")
            cli_ms = _cli_times(plan.cli_runs)
            bar.step()
    finally:
        bar.close()
        renderer.close()
        if uber is not None:
            uber.close()
        if legacy is not None:
            legacy.close()
    if any(r["mode"] == "phong" for r in rows) and legacy is not None:
        notes.append(
            "The fixed-function pipeline has no Phong shading: Phong rows carry the legacy "
            "time of Gouraud shading (same mesh, resolution and lights)."
        )
    return _Run(rows, notes, machine, cli_ms, plan, time.perf_counter() - started)


def _cli_times(runs: int) -> list[float]:
    """Wall times (ms) of ``glsl-fixedfunc render`` of the demo scene as a
    subprocess: the CLI's first image, interpreter start and imports included."""
    if not DEMO_SCENE.is_file():
        return []
    package_root = str(Path(__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
    times = []
    with tempfile.TemporaryDirectory(prefix="glsl-fixedfunc-bench-") as tmp:
        out = os.path.join(tmp, "gold_sphere.png")
        command = [sys.executable, "-m", "glsl_fixedfunc", "render", str(DEMO_SCENE), "-o", out]
        for _ in range(runs):
            t0 = time.perf_counter()
            done = subprocess.run(command, capture_output=True, text=True, env=env)
            elapsed = (time.perf_counter() - t0) * 1e3
            if done.returncode != 0:
                raise BenchError(
                    "the CLI failed to render the demo scene: "
                    + (done.stderr.strip().splitlines() or ["(no message)"])[-1]
                )
            times.append(elapsed)
    return times


def _machine(renderer: Any, legacy: Any) -> dict[str, str]:
    model = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count() or 0
    info = {
        "CPU": model or platform.processor() or "unknown",
        "platform.processor()": platform.processor() or "(empty)",
        "cores": f"{os.cpu_count()} ({usable} usable by this process)",
        "GL_RENDERER": renderer.info["GL_RENDERER"],
        "GL_VERSION": renderer.info["GL_VERSION"],
        "Python": f"{platform.python_version()} on {platform.platform()}",
        "Mesa shader cache": (
            "disabled (MESA_SHADER_CACHE_DISABLE="
            + os.environ["MESA_SHADER_CACHE_DISABLE"]
            + "): first_ms is a cold compile"
            if os.environ.get("MESA_SHADER_CACHE_DISABLE", "").lower() in ("1", "true", "yes")
            else "enabled: first_ms may reuse shaders Mesa compiled in earlier runs"
        ),
    }
    if legacy is not None:
        li = legacy.info()
        info["legacy GL_RENDERER"] = f"{li['GL_RENDERER']} ({li['GL_VERSION']})"
    return info


# ------------------------------------------------------------------ analysis


def _sweep(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in rows if r.get("series", SWEEP) == SWEEP]


def chart_setup(rows: Iterable[dict[str, Any]]) -> tuple[int, int, str] | None:
    """The (width, height, lights) the chart and :func:`error_curves` use: 512 x 512
    with 1 directional light where every mode was measured there; otherwise the
    setup with the most modes, then 1 directional light, then the most rows, then
    the smallest size."""
    groups: dict[tuple[int, int, str], list[dict[str, Any]]] = {}
    for r in _sweep(rows):
        groups.setdefault((r["width"], r["height"], r["lights"]), []).append(r)
    if not groups:
        return None

    def rank(item: tuple[tuple[int, int, str], list[dict[str, Any]]]) -> tuple:
        (w, h, lights), group = item
        modes = len({r["mode"] for r in group})
        return (
            -modes,
            (w, h, lights) != (512, 512, "1 directional"),
            lights != LIGHT_SETUPS[0],
            -len(group),
            w * h,
        )

    return min(groups.items(), key=rank)[0]


def error_curves(rows: Iterable[dict[str, Any]]) -> dict[str, list[tuple]]:
    """Per shading mode, ``(subdivisions, triangles, err_mean_lsb, err_p99_lsb,
    warm_ms)`` for each tessellation at the chart's resolution and light setup
    (:func:`chart_setup`), by increasing subdivisions: what picking the cheapest
    shading for an error budget needs."""
    rows = list(rows)
    setup = chart_setup(rows)
    curves: dict[str, list[tuple]] = {}
    if setup is None:
        return curves
    for mode in MODES:
        points = sorted(
            tuple(r[f] for f in CURVE_FIELDS)
            for r in _sweep(rows)
            if (r["width"], r["height"], r["lights"]) == setup and r["mode"] == mode
        )
        if points:
            curves[mode] = points
    return curves


def _geomean(values: list[float]) -> float:
    return math.exp(sum(math.log(v) for v in values) / len(values))


def _ratio_text(values: list[float], what: str) -> str:
    values = [v for v in values if v is not None and v > 0 and math.isfinite(v)]
    if not values:
        return "n/a"
    if len(values) == 1:
        return f"{values[0]:.2f}x ({what})"
    return (
        f"{_geomean(values):.2f}x (geometric mean of {len(values)} {what}; "
        f"{min(values):.2f}x to {max(values):.2f}x)"
    )


def ratios(rows: list[dict[str, Any]], cli_ms: list[float] | None = None) -> list[tuple[str, str]]:
    """The headline ratios of one run, as (name, text) pairs."""
    sweep = _sweep(rows)
    out: list[tuple[str, str]] = []

    gouraud = [r for r in sweep if r["mode"] == "gouraud" and r["legacy_ms"]]
    out.append(
        (
            "Gouraud / legacy frame time (same mesh & resolution)",
            _ratio_text([r["warm_ms"] / r["legacy_ms"] for r in gouraud], "points"),
        )
    )

    def by(mode: str, lights: str) -> dict[tuple[int, int], dict[str, Any]]:
        return {
            (r["subdivisions"], r["width"]): r
            for r in sweep
            if r["mode"] == mode and r["lights"] == lights
        }

    for lights in LIGHT_SETUPS:
        phong, gour = by("phong", lights), by("gouraud", lights)
        common = {k[1] for k in phong} & {k[1] for k in gour}
        name = f"Phong / Gouraud frame time, {lights}"
        if not common:
            out.append((name + ", at 512x512", "n/a (not measured at a common resolution)"))
            continue
        size = 512 if 512 in common else max(common)
        values = [
            phong[k]["warm_ms"] / gour[k]["warm_ms"] for k in phong if k in gour and k[1] == size
        ]
        out.append((f"{name}, at {size}x{size}", _ratio_text(values, "tessellations")))

    with_uber = [r for r in sweep if r["uber_ms"]]
    if not with_uber:
        out.append(("Specialized / uber-shader frame time", "n/a (no uber-shader timings)"))
    else:
        out.append(
            (
                "Specialized / uber-shader frame time",
                _ratio_text([r["warm_ms"] / r["uber_ms"] for r in with_uber], "points"),
            )
        )
        for lights in LIGHT_SETUPS:
            values = [r["warm_ms"] / r["uber_ms"] for r in with_uber if r["lights"] == lights]
            if values:
                out.append(
                    (
                        f"Specialized / uber-shader frame time, {lights}",
                        _ratio_text(values, "points"),
                    )
                )

    million = [r for r in rows if r.get("series") == MILLION]
    if million and million[0]["legacy_ms"]:
        r = million[0]
        text = _ratio_text(
            [r["warm_ms"] / r["legacy_ms"]],
            f"{r['triangles']:,} triangles at {r['width']}x{r['height']}, {r['mode']}: "
            f"{r['warm_ms']:.1f} ms vs {r['legacy_ms']:.1f} ms",
        )
    elif million:
        text = "n/a (no legacy timing)"
    else:
        text = "n/a (full bench only)"
    out.append(("1M-triangle frame time, ours / legacy", text))

    if cli_ms:
        out.append(
            (
                "CLI first image of scenes/gold_sphere.toml (wall time, new process)",
                f"{statistics.median(cli_ms):.0f} ms (median of {len(cli_ms)})",
            )
        )
    else:
        out.append(
            ("CLI first image of scenes/gold_sphere.toml (wall time, new process)", "not measured")
        )
    return out


def pareto_front(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The (time, error) points that no other point beats on both, by time."""
    front: list[tuple[float, float]] = []
    best = math.inf
    for t, e in sorted(points):
        if e < best:
            front.append((t, e))
            best = e
    return front


# --------------------------------------------------------------------- output


def _fmt(v: Any, digits: int = 2) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return f"{v:.{digits}f}"
    return str(v)


def _csv_text(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow([_fmt(r.get(c), 4) for c in COLUMNS])
    return buf.getvalue()


def markdown_table(rows: list[dict[str, Any]]) -> str:
    head = (
        "| mode | subdiv | triangles | size | lights | warm ms | first ms | legacy ms | uber ms "
        "| err mean LSB | err p99 LSB | coverage diff |"
    )
    lines = [
        head,
        "| --- | ---: | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        mode = r["mode"] + (" (1M)" if r.get("series") == MILLION else "")
        lines.append(
            f"| {mode} | {r['subdivisions']} | {r['triangles']:,} | {r['width']}x{r['height']} "
            f"| {r['lights']} | {_fmt(r['warm_ms'])} | {_fmt(r['first_ms'])} "
            f"| {_fmt(r['legacy_ms']) or 'n/a'} | {_fmt(r['uber_ms']) or 'n/a'} "
            f"| {_fmt(r['err_mean_lsb'], 3)} | {_fmt(r['err_p99_lsb'], 3)} | {r['coverage_diff']} |"
        )
    return "\n".join(lines)


def ratios_markdown(pairs: list[tuple[str, str]]) -> str:
    return "\n".join(f"- {name}: {text}" for name, text in pairs)


def _markdown(run: _Run) -> str:
    plan = run.plan
    setup = chart_setup(run.rows)
    parts = [
        f"# glsl-fixedfunc bench ({plan.name})",
        "",
        "## Ratios (same run)",
        "",
        ratios_markdown(ratios(run.rows, run.cli_ms)),
        "",
        "## Machine",
        "",
        *(f"- {k}: {v}" for k, v in run.machine.items()),
        "",
        "## Points",
        "",
        markdown_table(run.rows),
        "",
        f"warm: median of {plan.frames} `render()` calls (draw and read back) after "
        f"{plan.warmup} warm-up frames. first: the first `render()` in a fresh Renderer "
        "(shader compile and vertex upload included). err: float render against the "
        "analytic ray-cast sphere over the pixels both cover, in LSB (1/255): mean of "
        "|diff| over RGB, 99th percentile of each pixel's largest channel difference. "
        "coverage diff: pixels covered in one and not the other.",
    ]
    if setup is not None:
        parts.append(f"Chart and error_curves.json: {setup[0]}x{setup[1]}, {setup[2]}.")
    if run.notes:
        parts += ["", "## Notes", "", *(f"- {n}" for n in dict.fromkeys(run.notes))]
    parts += ["", f"Bench time: {_duration(run.seconds)}.", ""]
    return "\n".join(parts)


def _figure_module() -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise BenchError(
            "the bench's chart needs matplotlib: pip install 'glsl-fixedfunc[charts]'"
        ) from None
    return Figure


def write_chart(rows: list[dict[str, Any]], path: str | os.PathLike) -> None:
    """``speed_vs_accuracy.png``: warm frame time against error (p99 and mean, log
    axes), a curve per shading mode over tessellation at :func:`chart_setup`'s
    resolution and lights, the Pareto front marked."""
    from ..output import write_atomic

    Figure = _figure_module()
    from matplotlib.ticker import FuncFormatter

    curves = error_curves(rows)
    setup = chart_setup(rows)
    fig = Figure(figsize=(12, 5), dpi=100)
    axes = fig.subplots(1, 2)
    colors = {"flat": "tab:blue", "gouraud": "tab:orange", "phong": "tab:green"}
    for ax, (index, what) in zip(axes, ((3, "p99"), (2, "mean"))):
        everything = []
        for mode, points in curves.items():
            xs = [p[4] for p in points]
            ys = [max(p[index], ERROR_FLOOR) for p in points]
            everything += list(zip(xs, ys))
            ax.plot(xs, ys, "o-", color=colors.get(mode), label=mode)
            for p, x, y in zip(points, xs, ys):
                ax.annotate(
                    f"s{p[0]}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7
                )
        front = pareto_front(everything)
        if front:
            ax.step(
                [p[0] for p in front],
                [p[1] for p in front],
                where="post",
                color="black",
                linestyle="--",
                linewidth=1,
                label="Pareto front",
            )
            ax.scatter(
                [p[0] for p in front],
                [p[1] for p in front],
                s=120,
                facecolors="none",
                edgecolors="black",
                zorder=3,
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(FuncFormatter(_tick))
            axis.set_minor_formatter(FuncFormatter(_minor_tick))
        ax.set_xlabel("warm frame time (ms, render + read back)")
        ax.set_ylabel(f"{what} error against the analytic sphere (LSB)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    if setup is not None:
        fig.suptitle(
            f"Speed vs accuracy: gold icosphere, {setup[0]}x{setup[1]}, {setup[2]} "
            "(sN = subdivisions)"
        )
    fig.tight_layout()
    write_atomic(path, lambda f: fig.savefig(f, format="png"))


def _tick(value: float, _pos: int) -> str:
    return f"{value:g}"


def _minor_tick(value: float, _pos: int) -> str:
    """Label the minor ticks 2 and 5 of each decade only."""
    if value <= 0:
        return ""
    lead = value / 10 ** math.floor(math.log10(value) + 1e-9)
    return f"{value:g}" if round(lead) in (2, 5) and abs(lead - round(lead)) < 1e-6 else ""


def _curves_json(rows: list[dict[str, Any]]) -> str:
    setup = chart_setup(rows)
    data = {
        "setup": None
        if setup is None
        else {"width": setup[0], "height": setup[1], "lights": setup[2]},
        "fields": list(CURVE_FIELDS),
        "curves": {mode: [list(p) for p in pts] for mode, pts in error_curves(rows).items()},
    }
    return json.dumps(data, indent=2) + "\n"


def run_bench(
    quick: bool,
    out_dir: str | os.PathLike,
    *,
    plan: Plan | None = None,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run the sweep (``quick``, or the full one; ``plan`` overrides both) and write
    ``bench.csv``, ``speed_vs_accuracy.png``, ``bench.md`` and ``error_curves.json``
    into ``out_dir`` (made if missing), and, except for the tests' tiny plan, the
    textures-and-vertex-colors point in ``assets.md``
    (:mod:`glsl_fixedfunc.tools.bench_assets`). Returns the rows of ``bench.csv``."""
    from ..output import make_folder, save_text

    if plan is None:
        plan = quick_plan() if quick else full_plan()
    _figure_module()  # fail before the sweep, not after it
    out = make_folder(out_dir)
    run = _measure(plan, progress)
    save_text(out / "bench.csv", _csv_text(run.rows))
    write_chart(run.rows, out / "speed_vs_accuracy.png")
    save_text(out / "error_curves.json", _curves_json(run.rows))
    save_text(out / "bench.md", _markdown(run))
    if plan.name != "tiny":
        from .bench_assets import assets_markdown, measure_assets

        frames = 5 if plan.name == "quick" else plan.frames
        save_text(out / "assets.md", assets_markdown(measure_assets(frames=frames)) + "\n")
    return run.rows


# ------------------------------------------------------------------------ cli


def add_cli(sub) -> None:  # noqa: ANN001 - argparse's private subparsers type
    p = sub.add_parser(
        "bench", help="frame time against error over shading, tessellation, size and lights"
    )
    p.add_argument("--quick", action="store_true", help="a small sweep (well under a minute)")
    p.add_argument(
        "--out", metavar="DIR", default="bench-out", help="output folder (default bench-out)"
    )
    p.add_argument(
        "--batch",
        action="store_true",
        help="instead: images per second for many scenes, per-process against one batch "
        "command, --jobs 2 and a 2-worker Dask LocalCluster (writes batch.md)",
    )
    p.add_argument("--scenes", type=int, default=200, help="with --batch: scenes per size")
    p.add_argument(
        "--per-process",
        type=int,
        default=50,
        help="with --batch: scenes timed one CLI process each (default 50)",
    )
    p.add_argument(
        "--frames",
        action="store_true",
        help="a new Scene per frame (moving camera, moving light, changed material) "
        "against Mesa's pipeline on the same frames; writes frames.md and frames.csv",
    )
    p.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )
    p.set_defaults(handler=_cmd_bench)


def _cmd_bench(args: argparse.Namespace) -> int:
    if args.batch:
        from .batch_bench import cmd_batch_bench

        return cmd_batch_bench(args)
    # a cold shader compile for first_ms: Mesa reads this when a context is made
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    if getattr(args, "frames", False):
        from . import frames

        points = frames.quick_points() if args.quick else frames.full_points()
        bar = _Progress(len(points), True)

        def step(label: str) -> None:
            bar.show(label)
            bar.step()

        try:
            rows, scale, notes = frames.run_frames(points, progress=step)
        finally:
            bar.close()
        print(frames.write_results(args.out, rows, scale, notes).read_text(encoding="utf-8"))
        return 0
    run_bench(args.quick, args.out)
    print((Path(args.out) / "bench.md").read_text(encoding="utf-8"))
    assets = Path(args.out) / "assets.md"
    if assets.is_file():
        print(assets.read_text(encoding="utf-8"))
    print(
        "Wrote bench.csv, speed_vs_accuracy.png, bench.md, assets.md, error_curves.json "
        f"in {args.out}"
    )
    return 0
