"""The report: the error curves, the ratios measured side by side, the Pareto
front, ``bench.csv``, ``bench.md`` and ``error_curves.json``."""

from __future__ import annotations

import csv
import io
import json
import math
import statistics
from collections.abc import Iterable
from typing import Any

from .sweep import COLUMNS, LIGHT_SETUPS, MILLION, MODES, SWEEP, _duration, _Run

CURVE_FIELDS = ("subdivisions", "triangles", "err_mean_lsb", "err_p99_lsb", "warm_ms")
"""The fields of each entry of :func:`error_curves`, in order."""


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
