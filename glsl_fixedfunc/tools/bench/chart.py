"""The chart: ``speed_vs_accuracy.png``, warm frame time against error (needs
matplotlib, the ``[charts]`` extra)."""

from __future__ import annotations

import math
import os
from typing import Any

from .report import chart_setup, error_curves, pareto_front
from .sweep import BenchError

ERROR_FLOOR = 1e-2
"""Errors below this (LSB) are drawn at it on the chart's log axis."""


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
    from ...output.files import write_atomic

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
