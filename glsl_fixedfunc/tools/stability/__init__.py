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
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import FixedFuncError
from .charts import COLORS, _figure_class, write_charts
from .common import (
    CONTINUITY_MATERIAL,
    DIFFUSE_ONLY,
    FIXED_MODES,
    MESA_SHARE,
    MODES,
    NORMALIZE_MODES,
    SCALINGS,
    SHINY,
    SPEC_SHARE,
    SPECULAR_ONLY,
)
from .continuity import (
    CONTINUITY_POINT,
    FLOAT_NOISE,
    continuity,
    continuity_scene,
    lipschitz_bounds,
)
from .edges import EdgeCase, edge_cases, mesh_normals_honoured, numerical_edges
from .highlights import QUAD_SPOT, highlight_quad_scene, highlight_sphere_scene, lost_highlights
from .normals import expected_factor, normals, normals_scene
from .temporal import TEMPORAL_LIGHT, temporal, temporal_scene

__all__ = [
    "COLORS",
    "CONTINUITY_MATERIAL",
    "CONTINUITY_POINT",
    "DIFFUSE_ONLY",
    "EdgeCase",
    "FIXED_MODES",
    "FLOAT_NOISE",
    "FULL",
    "MESA_SHARE",
    "MODES",
    "NORMALIZE_MODES",
    "Plan",
    "QUAD_SPOT",
    "QUICK",
    "SCALINGS",
    "SHINY",
    "SPECULAR_ONLY",
    "SPEC_SHARE",
    "TEMPORAL_LIGHT",
    "add_cli",
    "checks",
    "continuity",
    "continuity_scene",
    "edge_cases",
    "expected_factor",
    "highlight_quad_scene",
    "highlight_sphere_scene",
    "lipschitz_bounds",
    "lost_highlights",
    "mesh_normals_honoured",
    "normals",
    "normals_scene",
    "numerical_edges",
    "run",
    "summary_text",
    "temporal",
    "temporal_scene",
    "write_charts",
]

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
    charts into ``out_dir`` (made if missing). Returns the report.

    Longer than most functions on purpose: it is the run's script, one short
    step per measurement in the order the report lists them."""
    from ...output.files import make_folder, save_text
    from ...render.renderer import Renderer
    from ...verify.analytic import AnalyticRenderer
    from ...verify.reference import ReferenceRenderer

    if plan is None:
        plan = QUICK if quick else FULL
    if charts:
        _figure_class()  # fail before the measurements, not after them
    out = make_folder(out_dir)
    report: dict[str, Any] = {}
    notes: list[str] = []
    timings: dict[str, float] = {}
    start = time.perf_counter()

    names = ("lost_highlights", "temporal", "normals", "numerical_edges", "continuity")

    def step(name: str, fn: Callable[[], dict[str, Any]]) -> None:
        t0 = time.perf_counter()
        if progress:
            done = names.index(name)
            print(
                f"[{done}/{len(names)}] {t0 - start:6.1f} s  {name} ...",
                file=sys.stderr,
                flush=True,
            )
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
    if progress:
        elapsed = time.perf_counter() - start
        print(f"[{len(names)}/{len(names)}] {elapsed:6.1f} s  done", file=sys.stderr, flush=True)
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
        from ...verify.legacy import LegacyRenderer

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


def add_cli(sub, name: str, help: str) -> None:  # noqa: ANN001 - argparse's subparsers
    """Add the ``stability`` command (``name``, one line of ``help``) to the command line."""
    p = sub.add_parser(name, help=help)
    p.add_argument(
        "--out",
        metavar="DIR",
        default="stability-out",
        help="output folder (default stability-out)",
    )
    p.add_argument("--quick", action="store_true", help="a small sweep (well under 20 seconds)")
    p.add_argument(
        "--no-progress",
        dest="progress",
        action="store_false",
        help="do not print each measurement as it starts, with the time taken so far",
    )
    p.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )
    p.set_defaults(handler=_cmd_stability)


def _cmd_stability(args: argparse.Namespace) -> int:
    report = run(args.out, args.quick, progress=args.progress)
    print(summary_text(report))
    print(f"Wrote report.json, lost_highlights.png, temporal.png, normals.png in {args.out}")
    edges = report.get("numerical_edges", {})
    return 0 if edges.get("ok", True) else 1
