"""The sweep and its timing: the benchmark scenes, the plans (which points a run
measures) and the measurement of each point (warm, first, legacy and uber-shader
frame times, error against the analytic truth)."""

from __future__ import annotations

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

from ...errors import FixedFuncError
from ...model.materials import GOLD
from ...model.scene import Camera, Light, Object, Output, Primitive, Scene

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

SWEEP = "sweep"
MILLION = "1M triangles"
DEMO_SCENE = Path(__file__).resolve().parents[3] / "scenes" / "gold_sphere.toml"
"""The demo scene of a source checkout, for the CLI timing."""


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


class _Renderers:
    """What one run draws with: the renderer under test, the uber-shader baseline,
    Mesa's fixed-function pipeline (each None where it cannot be had, with a note)
    and the analytic truth."""

    def __init__(self, notes: list[str]) -> None:
        from ...render.renderer import Renderer

        try:
            from ...verify.analytic import AnalyticRenderer
        except ImportError as e:
            raise BenchError(
                f"the bench needs the analytic ground truth (glsl_fixedfunc.verify.analytic): {e}"
            ) from None
        self.notes = notes
        self.renderer = Renderer()
        self.uber: Any = None
        self.legacy: Any = None
        try:
            try:
                self.uber = Renderer(uber=True)  # type: ignore[call-arg]
            except TypeError:
                notes.append("uber_ms is empty: this Renderer has no `uber` keyword yet.")
            try:
                from ...verify.legacy import LegacyRenderer

                self.legacy = LegacyRenderer()
            except FixedFuncError as e:
                notes.append(f"legacy_ms is empty: no legacy pipeline ({e}).")
            self.analytic = AnalyticRenderer()
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        for r in (self.renderer, self.uber, self.legacy):
            if r is not None:
                r.close()


class _Point:
    """Measures one point of a plan; the truths and the legacy times are shared
    by the points that have the same scene for them."""

    def __init__(self, r: _Renderers, plan: Plan) -> None:
        self.r = r
        self.plan = plan
        self.truths: dict[tuple[int, str], _Truth] = {}
        self.legacy_times: dict[tuple[int, int, str, str], float | None] = {}

    def truth(self, point: Point, scene: Scene) -> _Truth:
        truth = self.truths.get((point.size, point.lights))
        if truth is None:
            image = self.r.analytic.render(scene)
            truth = _Truth(image.float_color[..., :3].astype(np.float64) * 255.0, image.depth < 1.0)
            self.truths[(point.size, point.lights)] = truth
        return truth

    def first_ms(self, scene: Scene) -> float:
        from ...render.renderer import Renderer

        fresh = Renderer()
        try:
            t0 = time.perf_counter()
            fresh.render(scene)
            return (time.perf_counter() - t0) * 1e3
        finally:
            fresh.close()

    def uber_ms(self, scene: Scene) -> float | None:
        r = self.r
        if r.uber is None:
            return None
        try:
            return _median_ms(r.uber.render, scene, self.plan.warmup, self.plan.frames)
        except FixedFuncError as e:
            r.notes.append(f"uber_ms is empty where the uber-shader failed: {e}")
            r.uber.close()
            r.uber = None
            return None

    def legacy_ms(self, point: Point) -> float | None:
        if self.r.legacy is None:
            return None
        mode = "flat" if point.mode == "flat" else "gouraud"
        key = (point.subdivisions, point.size, point.lights, mode)
        if key not in self.legacy_times:
            scene = bench_scene(mode, point.subdivisions, point.size, point.lights)
            self.legacy_times[key] = _median_ms(
                self.r.legacy.render, scene, self.plan.warmup, self.plan.frames
            )
        return self.legacy_times[key]

    def row(self, point: Point) -> dict[str, Any]:
        from ...geometry.triangles import build_mesh

        scene = bench_scene(point.mode, point.subdivisions, point.size, point.lights)
        # the mesh is built (and cached) before any timing
        triangles = build_mesh(scene.objects[0], point.mode).triangle_count
        truth = self.truth(point, scene)
        first_ms = self.first_ms(scene)
        renderer = self.r.renderer
        warm_ms = _median_ms(renderer.render, scene, self.plan.warmup, self.plan.frames)
        image = renderer.render(scene, float_color=True)
        errors = _errors(image.float_color, image.depth, truth)
        uber_ms = self.uber_ms(scene)
        legacy_ms = self.legacy_ms(point)
        return {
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


def _measure(plan: Plan, progress: bool) -> _Run:
    started = time.perf_counter()
    notes: list[str] = []
    rows: list[dict[str, Any]] = []
    bar = _Progress(len(plan.points) + (1 if plan.cli_runs else 0), progress)
    renderers = _Renderers(notes)
    try:
        machine = _machine(renderers.renderer, renderers.legacy)
        measure = _Point(renderers, plan)
        for point in plan.points:
            bar.show(f"{point.mode} s{point.subdivisions} {point.size}px {point.lights}")
            rows.append(measure.row(point))
            bar.step()
        cli_ms: list[float] = []
        if plan.cli_runs:
            bar.show("CLI render of the demo scene")
            cli_ms = _cli_times(plan.cli_runs)
            bar.step()
    finally:
        bar.close()
        renderers.close()
    if any(r["mode"] == "phong" for r in rows) and renderers.legacy is not None:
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
