"""The stability charts (matplotlib, Agg backend)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from .common import MODES, NORMALIZE_MODES


def _figure_class() -> Any:
    """matplotlib's Figure, imported on first use. Figures are drawn on an Agg
    canvas of their own (:func:`_save`), so no pyplot backend is chosen or
    changed for the rest of the process."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        from ...errors import OutputError

        raise OutputError(
            "the stability charts need matplotlib: pip install 'glsl-fixedfunc[charts]'"
        ) from None
    return Figure


COLORS = {"flat": "tab:blue", "gouraud": "tab:orange", "phong": "tab:green", "truth": "black"}


def _save(fig: Any, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from ...output.files import write_atomic

    FigureCanvasAgg(fig)
    fig.tight_layout()
    write_atomic(path, lambda f: fig.savefig(f, format="png"))


def write_charts(report: dict[str, Any], out_dir: str | os.PathLike) -> list[Path]:
    """``lost_highlights.png``, ``temporal.png`` and ``normals.png`` from a report."""
    out = Path(out_dir)
    written = []
    if "lost_highlights" in report:
        written.append(_chart_lost_highlights(report["lost_highlights"], out))
    if "temporal" in report:
        written.append(_chart_temporal(report["temporal"], out))
    if "normals" in report:
        written.append(_chart_normals(report["normals"], out))
    return written


def _chart_lost_highlights(lh: dict[str, Any], out: Path) -> Path:
    Figure = _figure_class()
    fig = Figure(figsize=(12, 8.5), dpi=100)
    axes = fig.subplots(2, 2, sharex="col")
    titles = {
        "sphere": "highlight inside a triangle (icosphere, directional light)",
        "quad": "highlight inside a quad (plane, point light)",
    }
    for col, name in enumerate(("sphere", "quad")):
        e = lh.get(name)
        top, bottom = axes[0][col], axes[1][col]
        if not e:
            top.set_visible(False)
            bottom.set_visible(False)
            continue
        tris = e["triangles"]
        for mode in MODES:
            rec = e["modes"][mode]
            # flat and Phong both capture the sphere's peak: draw flat on top, dashed
            style = "o--" if mode == "flat" else "o-"
            top.plot(tris, rec["peak_ratio"], style, color=COLORS[mode], label=mode, zorder=3)
            bottom.plot(tris, rec["energy_ratio"], style, color=COLORS[mode], label=mode)
        if "phong_unrenormalized_peak_ratio" in e:
            top.plot(
                tris,
                e["phong_unrenormalized_peak_ratio"],
                "x:",
                color="tab:red",
                markersize=10,
                zorder=4,
                label="Phong without renormalization (computed)",
            )
        for ax in (top, bottom):
            ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
            ax.set_xscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(loc="lower right", fontsize=8)
        top.set_ylim(-0.05, 1.15)
        top.set_ylabel("peak captured / true peak")
        top.set_title(titles[name])
        bottom.set_ylabel("integrated highlight / truth's")
        bottom.set_xlabel("triangles")
    fig.suptitle(
        "Lost highlights: specular peak and integrated highlight against the analytic truth"
    )
    path = out / "lost_highlights.png"
    _save(fig, path)
    return path


def _chart_temporal(t: dict[str, Any], out: Path) -> Path:
    Figure = _figure_class()
    fig = Figure(figsize=(12, 7), dpi=100)
    axes = fig.subplots(2, 2, sharex="col")
    angles = t["angles_deg"]
    for col, what in enumerate(("light", "object")):
        e = t.get(what)
        if not e:
            continue
        top, bottom = axes[0][col], axes[1][col]
        for m in (*MODES, "truth"):
            style = "-" if m != "truth" else "--"
            top.plot(angles, e["peak"][m], style, color=COLORS[m], label=m)
            delta = np.abs(np.diff(e["peak"][m]))
            bottom.plot(angles[1:], delta, style, color=COLORS[m], label=m)
        top.set_title(f"moving {what}: {t['setup']['step_deg']} degrees a frame")
        top.set_ylabel("peak brightness")
        bottom.set_ylabel("|peak change| per frame")
        bottom.set_xlabel(f"{what} angle (degrees)")
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
    fig.suptitle(
        f"Temporal stability on a coarse icosphere ({t['setup']['subdivisions']} subdivisions): "
        "Gouraud's highlight pops, Phong's holds"
    )
    path = out / "temporal.png"
    _save(fig, path)
    return path


def _chart_normals(n: dict[str, Any], out: Path) -> Path:
    Figure = _figure_class()
    cases = n["cases"]
    scalings = list(dict.fromkeys(c["scaling"] for c in cases.values()))
    fig = Figure(figsize=(13, 4.6), dpi=100)
    axes = fig.subplots(1, len(NORMALIZE_MODES), sharey=True)
    series = [
        ("ours flat", "ours", "flat", "tab:blue", None),
        ("Mesa flat", "mesa", "flat", "tab:blue", "//"),
        ("ours Gouraud", "ours", "gouraud", "tab:orange", None),
        ("Mesa Gouraud", "mesa", "gouraud", "tab:orange", "//"),
        ("ours Phong", "ours", "phong", "tab:green", None),
    ]
    width = 0.8 / len(series)
    x = np.arange(len(scalings))
    for ax, normalize in zip(axes, NORMALIZE_MODES):
        for k, (label, side, mode, color, hatch) in enumerate(series):
            ys = []
            for s in scalings:
                rec = cases[f"{s} / {normalize}"][side].get(mode)
                ys.append(rec["ratio"] if rec else np.nan)
            ax.bar(
                x + (k - (len(series) - 1) / 2) * width,
                ys,
                width,
                color=color,
                hatch=hatch,
                edgecolor="white" if hatch is None else "black",
                alpha=0.9 if hatch is None else 0.5,
                label=label,
            )
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
        ax.set_xticks(x)
        ax.set_xticklabels([s.replace("non-uniform ", "") for s in scalings], fontsize=8)
        ax.set_title(f"normalize = {normalize}")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("brightness / truth with unit normals")
    axes[-1].legend(fontsize=8)
    fig.suptitle(
        "Unnormalized normals: too bright or too dark exactly where Mesa's "
        "fixed-function pipeline is"
    )
    path = out / "normals.png"
    _save(fig, path)
    return path
