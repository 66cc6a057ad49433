"""The frame benchmark: each kind of change changes what it says and nothing
else, both pipelines draw the same frames, the rows carry both pipelines'
times, and the files hold them. No timing is asserted."""

from __future__ import annotations

import csv
import math

import pytest

from glsl_fixedfunc.tools.bench import frames
from glsl_fixedfunc.verify.compare import figures


def _same(a, b) -> bool:
    return len(a) == len(b) and all(x is y for x, y in zip(a, b))


def test_each_change_changes_only_its_part():
    base = frames.frame_scene(3, 64)
    cam = frames.next_scene(base, "camera", 90)
    assert _same(cam.lights, base.lights) and _same(cam.objects, base.objects)
    assert cam.camera.eye == pytest.approx(
        (3 * math.cos(0.35), 3 * math.sin(0.35), 0.0), abs=1e-12
    )  # a quarter turn about +y, distance 3 kept
    light = frames.next_scene(base, "light", 90)
    assert light.camera is base.camera and light.lights[0] is base.lights[0]
    assert light.lights[1].position == pytest.approx((2.0, 2.0, -2.0, 1.0))
    mat = frames.next_scene(base, "material", 5)
    assert mat.camera is base.camera and _same(mat.lights, base.lights)
    assert mat.objects[0].material.diffuse == pytest.approx((0.8, 0.31, 0.2, 1.0))
    assert mat.objects[0].primitive is base.objects[0].primitive
    with pytest.raises(ValueError, match="unknown change 'zoom'"):
        frames.next_scene(base, "zoom", 1)


def _positive(x) -> bool:
    return isinstance(x, float) and math.isfinite(x) and x > 0


@pytest.mark.parametrize("change", frames.CHANGES)
def test_both_pipelines_draw_the_same_frames(renderer, oracle, change):
    """The frames a row times on both pipelines, made as the measurement makes
    them (Gouraud, every frame from the last), are the same picture on each:
    Mesa's within 1 LSB of ours on the covered pixels, coverage identical, the
    sphere covering a good part of the frame (measured 0.53 at 32 px)."""
    scene = frames.frame_scene(1, 32)
    for i in range(4):
        scene = frames.next_scene(scene, change, i)
        f = figures(renderer.render(scene), oracle.render(scene))
        assert f.covered >= 0.5 * f.pixels and f.coverage_diff == 0, (change, i, f)
        assert f.share_over_1 <= 0.001, (change, i, f)


def test_rows_carry_both_pipelines_times_and_the_files_hold_them(renderer, oracle, tmp_path):
    """What is measured is a finite positive time; the table and the CSV hold
    what was measured. (How the times compare is the benchmark's finding, not
    a test's.)"""
    rows = [
        frames.measure_point(renderer, oracle, frames.Point(change, "gouraud", 1, 32), 2, 1)
        for change in frames.CHANGES
    ]
    for r in rows:
        assert r["triangles"] == 20 * 4**1  # the icosphere of subdivision 1
        for key in ("python_ms", "draw_ms", "ours_ms", "legacy_ms", "ratio"):
            assert _positive(r[key]), (key, r)
    alone = frames.loop_python(renderer, frames=3, warmup=1, size=32)
    assert _positive(alone)
    scale = frames.object_scaling(renderer, counts=(1, 3), frames=5)
    assert [n for n, _ in scale] == [1, 3] and all(_positive(ms) for _, ms in scale)
    side = frames.side_by_side(renderer, 1, 32, frames=2, warmup=1)
    assert side["triangles"] == 80 and len(side["ms"]) == 6  # the six the docs name
    assert {(sh, n, aa) for sh, n, aa in side["ms"]} == {
        (sh, n, aa)
        for sh in ("gouraud", "phong")
        for n, aa in ((0, "none"), (4, "none"), (0, "post"))
    }
    assert all(_positive(ms) for ms in side["ms"].values())
    md = frames.write_results(tmp_path / "out", rows, scale, {"load": "test"}, [side])
    text = md.read_text(encoding="utf-8")
    assert "## Side by side: shading and anti-aliasing (moving camera)" in text
    # the side-by-side row: triangles, size, six times and five ratios, as measured
    line = next(x for x in text.splitlines() if x.startswith("| 80 | 32 | "))
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert len(cells) == 2 + 6 + 5
    assert sorted(float(c) for c in cells[2:8]) == sorted(
        float(f"{ms:.2f}") for ms in side["ms"].values()
    )
    assert all(c.endswith("x") and float(c[:-1]) > 0 for c in cells[8:])
    assert "| camera | gouraud | 80 | 32 | 0 |" in text
    assert "Gouraud / Mesa's pipeline, material, 80 triangles, 32px" in text
    with open(tmp_path / "out" / "frames.csv", newline="", encoding="utf-8") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == len(rows)
    for r, written in zip(rows, table):
        assert (written["change"], written["shading"]) == (r["change"], "gouraud")
        assert int(written["triangles"]) == 80 and int(written["size"]) == 32
        for key in ("python_ms", "draw_ms", "ours_ms", "legacy_ms", "ratio"):
            assert float(written[key]) == pytest.approx(r[key], rel=0.01, abs=0.001), key
