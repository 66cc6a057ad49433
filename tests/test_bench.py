"""The bench: a tiny sweep writes every output with the expected shape and the
error falls as the tessellation grows. Nothing here asserts a speed."""

from __future__ import annotations

import csv
import json
import math
import sys

import pytest
from PIL import Image

from glsl_fixedfunc.tools import bench

RATIO_NAMES = (
    "Gouraud / legacy frame time",
    "Phong / Gouraud frame time, 1 directional",
    "Phong / Gouraud frame time, 8 mixed",
    "Specialized / uber-shader frame time",
    "1M-triangle frame time, ours / legacy",
    "CLI first image",
)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    rows = bench.run_bench(False, out, plan=bench.tiny_plan(), progress=False)
    return out, rows


def _by(rows, mode, lights):
    return {r["subdivisions"]: r for r in rows if r["mode"] == mode and r["lights"] == lights}


def test_csv_has_a_row_per_point_holding_what_was_measured(tiny):
    out, rows = tiny
    points = bench.tiny_plan().points
    assert len(rows) == len(points)
    with open(out / "bench.csv", newline="") as f:
        header = next(csv.reader(f))
        f.seek(0)
        table = list(csv.DictReader(f))
    assert len(set(header)) == len(header)
    assert len(table) == len(points)
    assert all(None not in t and len(t) == len(header) for t in table)  # no ragged rows
    assert {t["mode"] for t in table} == {"flat", "gouraud", "phong"}
    for p, r, t in zip(points, rows, table):
        assert (t["mode"], int(t["subdivisions"]), t["lights"]) == (
            p.mode,
            p.subdivisions,
            p.lights,
        )
        assert int(t["width"]) == int(t["height"]) == p.size
        assert int(t["triangles"]) == 20 * 4**p.subdivisions  # the icosphere
        for key in ("warm_ms", "err_mean_lsb", "err_p99_lsb"):
            assert float(t[key]) == pytest.approx(r[key], rel=0.01, abs=0.01), key


def test_chart_is_a_png(tiny):
    out, _ = tiny
    path = out / "speed_vs_accuracy.png"
    assert path.stat().st_size > 0
    with Image.open(path) as img:
        assert img.format == "PNG"
        assert img.size[0] > 0 and img.size[1] > 0
        img.verify()


def test_markdown_has_the_ratios_the_machine_and_the_table(tiny):
    out, rows = tiny
    text = (out / "bench.md").read_text()
    for name in RATIO_NAMES:
        assert name in text
    assert "GL_RENDERER" in text and "cores" in text
    assert text.count("\n| ") >= len(rows)  # a table line per row (and the header)
    # the ratios measured in this run are numbers, not "n/a"
    for name, value in bench.ratios(rows):
        if name.startswith(("Gouraud / legacy", "Phong / Gouraud")):
            assert value[0].isdigit(), (name, value)


def test_error_falls_with_tessellation(tiny):
    _, rows = tiny
    for lights in bench.LIGHT_SETUPS:
        for mode in ("gouraud", "phong"):
            by = _by(rows, mode, lights)
            means = [by[s]["err_mean_lsb"] for s in (1, 2, 3)]
            assert means[0] > means[1] > means[2], (mode, lights, means)
            assert by[3]["err_p99_lsb"] < by[1]["err_p99_lsb"]
            assert by[3]["coverage_diff"] < by[1]["coverage_diff"]
    # per-pixel Phong beats Gouraud on the same mesh
    phong, gouraud = _by(rows, "phong", "1 directional"), _by(rows, "gouraud", "1 directional")
    assert all(phong[s]["err_mean_lsb"] < gouraud[s]["err_mean_lsb"] for s in (1, 2, 3))


def test_times_are_finite_and_positive(tiny):
    _, rows = tiny
    for r in rows:
        assert math.isfinite(r["warm_ms"]) and r["warm_ms"] > 0
        assert math.isfinite(r["first_ms"]) and r["first_ms"] > 0
        for key in ("legacy_ms", "uber_ms"):
            assert r[key] is None or (math.isfinite(r[key]) and r[key] > 0)
        assert r["triangles"] == 20 * 4 ** r["subdivisions"]


def test_phong_rows_carry_the_legacy_time_of_gouraud(tiny):
    _, rows = tiny
    for lights in bench.LIGHT_SETUPS:
        phong, gouraud = _by(rows, "phong", lights), _by(rows, "gouraud", lights)
        for s in phong:
            assert phong[s]["legacy_ms"] == gouraud[s]["legacy_ms"]


def test_error_curves_match_the_rows_and_the_json(tiny):
    out, rows = tiny
    curves = bench.error_curves(rows)
    assert set(curves) == set(bench.MODES)
    assert bench.chart_setup(rows) == (64, 64, "1 directional")
    for mode, points in curves.items():
        assert [p[0] for p in points] == [1, 2, 3]
        row = _by(rows, mode, "1 directional")[2]
        assert points[1] == tuple(row[f] for f in bench.CURVE_FIELDS)
    data = json.loads((out / "error_curves.json").read_text())
    assert data["fields"] == list(bench.CURVE_FIELDS)
    assert data["setup"] == {"width": 64, "height": 64, "lights": "1 directional"}
    for mode, points in curves.items():
        assert [tuple(p) for p in data["curves"][mode]] == points


def test_chart_setup_prefers_512_with_one_light():
    def row(mode, size, lights):
        return {"mode": mode, "width": size, "height": size, "lights": lights, "series": "sweep"}

    rows = [
        row(m, s, li) for m in bench.MODES for s in (256, 512, 1024) for li in bench.LIGHT_SETUPS
    ]
    assert bench.chart_setup(rows) == (512, 512, "1 directional")
    # the quick sweep: 512 for one mode only, so 256
    rows = [row(m, 256, li) for m in bench.MODES for li in bench.LIGHT_SETUPS]
    rows.append(row("phong", 512, "1 directional"))
    assert bench.chart_setup(rows) == (256, 256, "1 directional")
    assert bench.chart_setup([]) is None


def test_pareto_front():
    points = [(1.0, 10.0), (2.0, 12.0), (3.0, 5.0), (4.0, 5.0), (5.0, 1.0), (0.5, 20.0)]
    assert bench.pareto_front(points) == [(0.5, 20.0), (1.0, 10.0), (3.0, 5.0), (5.0, 1.0)]
    assert bench.pareto_front([]) == []


def test_missing_matplotlib_is_a_clear_error(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(bench.BenchError, match=r"glsl-fixedfunc\[charts\]"):
        bench.run_bench(True, tmp_path / "out", plan=bench.tiny_plan(), progress=False)
    assert not (tmp_path / "out").exists()  # failed before any work


def test_plans():
    """The million-triangle point has a million triangles, and every sweep is a
    grid: at each size, subdivision and light setup it measures one mode, it
    measures every mode the size has (so that the modes compare point by point)."""
    quick, full = bench.quick_plan(), bench.full_plan()
    million = [p for p in full.points if p.series == bench.MILLION]
    assert len(million) == 1 and 20 * 4 ** million[0].subdivisions >= 1_000_000
    for plan in (quick, full, bench.tiny_plan()):
        assert plan.frames > 0
        sweep = [p for p in plan.points if p.series == bench.SWEEP]
        assert len(set(sweep)) == len(sweep)
        for size in {p.size for p in sweep}:
            modes = {p.mode for p in sweep if p.size == size}
            cells = {(p.subdivisions, p.lights) for p in sweep if p.size == size}
            for sub, lights in cells:
                here = {
                    p.mode
                    for p in sweep
                    if (p.size, p.subdivisions, p.lights) == (size, sub, lights)
                }
                assert here == modes, (plan.name, size, sub, lights)


def test_cli_registers_bench(monkeypatch, tmp_path, capsys):
    from glsl_fixedfunc.cli import build_parser, main

    args = build_parser().parse_args(["bench", "--quick", "--out", str(tmp_path)])
    assert args.quick and args.out == str(tmp_path) and args.handler is not None
    args = build_parser().parse_args(["bench"])
    assert not args.quick and args.out == "bench-out"

    monkeypatch.setenv("MESA_SHADER_CACHE_DISABLE", "false")  # restored after the test
    monkeypatch.setattr(bench, "quick_plan", bench.tiny_plan)
    monkeypatch.setattr(bench.sweep, "_Progress", _Quiet)
    assert main(["bench", "--quick", "--out", str(tmp_path / "cli")]) == 0
    printed = capsys.readouterr().out
    assert "| mode | subdiv |" in printed and "Gouraud / legacy frame time" in printed
    for name in ("bench.csv", "speed_vs_accuracy.png", "bench.md", "error_curves.json"):
        assert (tmp_path / "cli" / name).is_file()
    with open(tmp_path / "cli" / "bench.csv", newline="") as f:
        first = next(csv.DictReader(f))
    assert not math.isnan(float(first["err_mean_lsb"]))


class _Quiet(bench.sweep._Progress):
    def __init__(self, total, enabled, stream=None):
        super().__init__(total, False, stream)
