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
import os
from pathlib import Path
from typing import Any

from .chart import ERROR_FLOOR, _figure_module, write_chart
from .report import (
    CURVE_FIELDS,
    _csv_text,
    _curves_json,
    _markdown,
    chart_setup,
    error_curves,
    markdown_table,
    pareto_front,
    ratios,
    ratios_markdown,
)
from .sweep import (
    COLUMNS,
    DEMO_SCENE,
    LIGHT_SETUPS,
    LIGHTS,
    MILLION,
    MODES,
    SWEEP,
    BenchError,
    Plan,
    Point,
    _measure,
    bench_scene,
    full_plan,
    quick_plan,
    tiny_plan,
)

__all__ = [
    "COLUMNS",
    "CURVE_FIELDS",
    "DEMO_SCENE",
    "ERROR_FLOOR",
    "LIGHTS",
    "LIGHT_SETUPS",
    "MILLION",
    "MODES",
    "SWEEP",
    "BenchError",
    "Plan",
    "Point",
    "add_cli",
    "bench_scene",
    "chart_setup",
    "error_curves",
    "full_plan",
    "markdown_table",
    "pareto_front",
    "quick_plan",
    "ratios",
    "ratios_markdown",
    "run_bench",
    "tiny_plan",
    "write_chart",
]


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
    (:mod:`glsl_fixedfunc.tools.bench.assets`). Returns the rows of ``bench.csv``."""
    from ...output.files import make_folder, save_text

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
        from .assets import assets_markdown, measure_assets

        frames = 5 if plan.name == "quick" else plan.frames
        save_text(out / "assets.md", assets_markdown(measure_assets(frames=frames)) + "\n")
    return run.rows


# ------------------------------------------------------------------------ cli


def add_cli(sub, name: str, help: str) -> None:  # noqa: ANN001 - argparse's subparsers
    """Add the ``bench`` command (``name``, one line of ``help``) to the command line."""
    p = sub.add_parser(name, help=help)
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
        "--llvmpipe",
        action="store_true",
        help="micro-benchmarks of the rasterizer behind the unmet frame targets (a pass "
        "with color writes off, a depth pre-pass, full-screen texture fetches, the MSAA "
        "resolve, the image cost of culling back faces); writes llvmpipe.md",
    )
    p.add_argument(
        "--startup",
        action="store_true",
        help="instead: the render command's first image from outside (process start to "
        "exit) against a minimal Mesa program, with python -X importtime (writes startup.md)",
    )
    p.add_argument("--runs", type=int, default=10, help="with --startup: runs of each program")
    p.add_argument(
        "--claims",
        action="store_true",
        help="instead: the lecture's claims (local viewer, two-sided lighting, GL_NORMALIZE "
        "against GL_RESCALE_NORMAL) timed on Mesa's pipeline and this renderer, vertex- and "
        "fragment-bound (writes claims.md and claims.png)",
    )
    p.add_argument(
        "--no-chart", action="store_true", help="with --claims: no claims.png (no matplotlib)"
    )
    p.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )
    p.set_defaults(handler=_cmd_bench)


def _cmd_bench(args: argparse.Namespace) -> int:
    if args.batch:
        from .batch import cmd_batch_bench

        return cmd_batch_bench(args)
    if getattr(args, "claims", False):
        from . import claims

        path = claims.run(args.out, quick=args.quick, chart=not args.no_chart)
        print(path.read_text(encoding="utf-8"))
        return 0
    if getattr(args, "startup", False):
        from . import startup

        print(startup.run(args.out, runs=args.runs).read_text(encoding="utf-8"))
        return 0
    # a cold shader compile for first_ms: Mesa reads this when a context is made
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    if getattr(args, "llvmpipe", False):
        from . import llvmpipe

        if args.quick:
            path = llvmpipe.run(
                args.out, size=128, frames=5, cull_size=64, cull_step=60, antialias_step=180
            )
        else:
            path = llvmpipe.run(args.out)
        print(path.read_text(encoding="utf-8"))
        return 0
    if getattr(args, "frames", False):
        from . import frames
        from .sweep import _Progress

        points = frames.quick_points() if args.quick else frames.full_points()
        sides = [(3, 128)] if args.quick else [(s, n) for n in (512, 1024) for s in (3, 5, 7)]
        bar = _Progress(len(points) + len(sides), True)

        def step(label: str) -> None:
            bar.show(label)
            bar.step()

        try:
            rows, scale, notes, side_rows = frames.run_frames(points, progress=step, sides=sides)
        finally:
            bar.close()
        md = frames.write_results(args.out, rows, scale, notes, side_rows)
        print(md.read_text(encoding="utf-8"))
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
