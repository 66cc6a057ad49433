"""``glsl-fixedfunc bench --claims``: the lecture's claims about the cost of
fixed-function state, measured.

The lecture this project implements says that the infinite viewer
(GL_LIGHT_MODEL_LOCAL_VIEWER false, the default) is faster because the half
vector is constant for directional lights, that two-sided lighting
(GL_LIGHT_MODEL_TWO_SIDE) can cost up to 20 % performance, and that
GL_NORMALIZE always gives unit normals but costs while GL_RESCALE_NORMAL is
cheaper. Each is timed here against a baseline (infinite viewer, one-sided,
neither normalization), on Mesa's fixed-function pipeline (the minimal C
program of :mod:`glsl_fixedfunc.tools.bench.outside`, flat and smooth shading,
the state toggled) and on this renderer in flat, Gouraud and Phong shading (in
a process of its own), at two sizes:

- vertex-bound: an icosphere of 327,680 triangles at 128 x 128 pixels;
- fragment-bound: 320 triangles at 1024 x 1024.

Every configuration draws the frame benchmark's scene (a directional and a
point light, the camera orbiting 1 degree a frame, color and depth read back)
with the object scaled by 0.5 in its modelview (a sphere of radius 2), so that
GL_NORMALIZE and GL_RESCALE_NORMAL have a non-unit normal to correct (the
baseline's normals come out twice too long, as the lecture warns). All the
configurations of one size are drawn frame by frame in turn (the order reversed
every other frame), so that they see the same load; medians of the frames.
"""

from __future__ import annotations

import os
import statistics
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .outside import (
    Config,
    build_mesa_program,
    lockstep,
    mesa_process,
    renderer_process,
)

SCALE = 0.5
"""The object's uniform scale in every configuration (its radius is 1 / SCALE)."""

STATES: tuple[tuple[str, dict[str, Any]], ...] = (
    ("baseline", {}),
    ("local viewer", {"local_viewer": True}),
    ("two-sided", {"two_side": True}),
    ("GL_NORMALIZE", {"normalize": "normalize"}),
    ("GL_RESCALE_NORMAL", {"normalize": "rescale"}),
)
"""The state toggled, each against the baseline (infinite viewer, one-sided
lighting, no normalization)."""

SIZES: tuple[tuple[str, int, int], ...] = (
    ("vertex-bound", 7, 128),
    ("fragment-bound", 2, 1024),
)
"""(name, icosphere subdivisions, image size)."""

QUICK_SIZES: tuple[tuple[str, int, int], ...] = (
    ("vertex-bound", 4, 64),
    ("fragment-bound", 1, 128),
)

PIPELINES: tuple[tuple[str, str], ...] = (
    ("Mesa", "flat"),
    ("Mesa", "gouraud"),
    ("renderer", "flat"),
    ("renderer", "gouraud"),
    ("renderer", "phong"),
)
"""(pipeline, shading): Mesa's fixed-function pipeline has no Phong shading."""

COLUMNS = (
    "size",
    "triangles",
    "pixels",
    "pipeline",
    "shading",
    "baseline ms",
    "local viewer",
    "two-sided",
    "GL_NORMALIZE",
    "GL_RESCALE_NORMAL",
    "rescale / normalize",
)
"""The table's columns: the baseline's median ms, then each state's median over
the baseline's (and GL_RESCALE_NORMAL's over GL_NORMALIZE's)."""


def _config(shading: str, state: dict[str, Any]) -> Config:
    return Config(shading=shading, scale=SCALE, **state)


def measure_size(
    name: str,
    subdivisions: int,
    size: int,
    frames: int,
    warmup: int,
    folder: str | os.PathLike | None = None,
) -> list[dict[str, Any]]:
    """The table's rows of one size: every (pipeline, shading, state) drawn frame by
    frame in turn, each pipeline in its own process."""
    from ...geometry.triangles import build_mesh
    from .outside import scene_for

    exe = build_mesa_program(folder)
    ours_configs = [
        _config(sh, st) for pipe, sh in PIPELINES if pipe == "renderer" for _, st in STATES
    ]
    triangles = build_mesh(
        scene_for(ours_configs[0], subdivisions, size).objects[0], "gouraud"
    ).triangle_count
    procs = []
    try:
        with tempfile.TemporaryDirectory(prefix="claims-") as tmp:
            ours = renderer_process(ours_configs, subdivisions, size)
            procs.append(ours)
            series: dict[tuple[str, str, str], tuple[Any, int]] = {}
            for k, c in enumerate(ours_configs):
                series["renderer", c.shading, STATES[k % len(STATES)][0]] = (ours, k)
            for shading in ("flat", "gouraud"):
                configs = [_config(shading, st) for _, st in STATES]
                mesa = mesa_process(configs, subdivisions, size, Path(tmp), exe)
                procs.append(mesa)
                for k, (state, _) in enumerate(STATES):
                    series["Mesa", shading, state] = (mesa, k)
            keys = list(series)
            times = lockstep([series[k] for k in keys], frames, warmup)
    finally:
        for p in procs:
            p.close()
    ms = {k: statistics.median(t) for k, t in zip(keys, times)}
    rows = []
    for pipe, shading in PIPELINES:
        base = ms[pipe, shading, "baseline"]
        row: dict[str, Any] = {
            "size": name,
            "triangles": triangles,
            "pixels": size,
            "pipeline": pipe,
            "shading": shading,
            "baseline ms": base,
        }
        for state, _ in STATES[1:]:
            row[state] = ms[pipe, shading, state] / base
        row["rescale / normalize"] = (
            ms[pipe, shading, "GL_RESCALE_NORMAL"] / ms[pipe, shading, "GL_NORMALIZE"]
        )
        row["ms"] = {state: ms[pipe, shading, state] for state, _ in STATES}
        rows.append(row)
    return rows


def run_claims(
    quick: bool = False,
    frames: int | None = None,
    warmup: int = 3,
    progress: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """Every size of :data:`SIZES` (:data:`QUICK_SIZES` with ``quick``); the rows."""
    if frames is None:
        frames = 3 if quick else 30
    rows = []
    for name, sub, size in QUICK_SIZES if quick else SIZES:
        if progress is not None:
            progress(f"{name}: s{sub} {size}px")
        rows += measure_size(name, sub, size, frames, warmup)
    return rows


def _cell(row: dict[str, Any], column: str) -> str:
    v = row[column]
    if column == "baseline ms":
        return f"{v:.2f}"
    if isinstance(v, float):
        return f"{v:.2f}x"
    if column == "triangles":
        return f"{v:,}"
    if column == "pixels":
        return f"{v} x {v}"
    return "Mesa (fixed function)" if v == "Mesa" else str(v)


def table_lines(rows: list[dict[str, Any]]) -> list[str]:
    """The markdown table of :data:`COLUMNS`."""
    lines = [
        "| " + " | ".join(COLUMNS) + " |",
        "| --- | ---: | ---: | --- | --- |" + " ---: |" * (len(COLUMNS) - 5),
    ]
    for r in rows:
        lines.append("| " + " | ".join(_cell(r, c) for c in COLUMNS) + " |")
    return lines


def markdown(rows: list[dict[str, Any]], notes: dict[str, str] | None = None) -> str:
    lines = [
        "# glsl-fixedfunc bench --claims",
        "",
        "Each state's frame time over the baseline's (infinite viewer, one-sided, no "
        "normalization), the object scaled by 0.5 in its modelview; all configurations of "
        "a size drawn frame by frame in turn, Mesa's pipeline (a minimal C program) and "
        "the renderer each in a process of its own.",
        "",
        *(f"- {k}: {v}" for k, v in (notes or {}).items()),
        "",
        *table_lines(rows),
    ]
    return "\n".join(lines) + "\n"


def write_chart(rows: list[dict[str, Any]], path: str | os.PathLike) -> None:
    """``claims.png``: each state's ratio to the baseline, a bar per pipeline and
    shading, one panel per size (needs matplotlib, the ``[charts]`` extra)."""
    from ...output.files import write_atomic
    from .chart import _figure_module

    Figure = _figure_module()
    sizes = list(dict.fromkeys(r["size"] for r in rows))
    states = [s for s, _ in STATES[1:]]
    fig = Figure(figsize=(12, 4.5), dpi=100)
    axes = fig.subplots(1, len(sizes), sharey=True, squeeze=False)[0]
    for ax, size in zip(axes, sizes):
        mine = [r for r in rows if r["size"] == size]
        width = 0.8 / len(mine)
        for k, r in enumerate(mine):
            xs = [i + (k - (len(mine) - 1) / 2) * width for i in range(len(states))]
            ax.bar(xs, [r[s] for s in states], width, label=f"{r['pipeline']} {r['shading']}")
        ax.axhline(1.0, color="black", linewidth=0.8)
        ax.axhline(1.2, color="gray", linewidth=0.8, linestyle="--")
        ax.set_xticks(range(len(states)), states, fontsize=8)
        first = mine[0]
        ax.set_title(f"{size}: {first['triangles']:,} triangles, {first['pixels']}^2 px")
        ax.set_ylabel("frame time / baseline")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    write_atomic(path, lambda f: fig.savefig(f, format="png"))


def run(out_dir: str | os.PathLike, quick: bool = False, chart: bool = True) -> Path:
    """Measure, write ``claims.md`` (and ``claims.png`` with ``chart``) into
    ``out_dir``; returns the markdown's path."""
    from ...output.files import make_folder, save_text
    from .frames import _load

    if chart:
        from .chart import _figure_module

        _figure_module()  # fail before measuring, not after
    out = make_folder(out_dir)
    load_before = _load()
    rows = run_claims(quick)
    notes = {"load": f"{load_before} before, {_load()} after"}
    path = out / "claims.md"
    save_text(path, markdown(rows, notes))
    if chart:
        write_chart(rows, out / "claims.png")
    return path
