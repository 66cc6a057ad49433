"""The frame benchmark: each kind of change changes what it says and nothing
else, the rows carry both pipelines' times, and the command writes its files."""

from __future__ import annotations

import math

import pytest

from glsl_fixedfunc.tools.bench import frames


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


def test_rows_time_both_pipelines_on_the_same_frames(renderer, oracle, tmp_path):
    rows = [
        frames.measure_point(renderer, oracle, frames.Point(change, "gouraud", 1, 32), 2, 1)
        for change in frames.CHANGES
    ]
    for r in rows:
        assert r["triangles"] == 80
        assert 0 < r["python_ms"] < r["ours_ms"] and r["draw_ms"] > 0
        assert r["ours_ms"] == pytest.approx(r["python_ms"] + r["draw_ms"], rel=0.5)
        assert r["legacy_ms"] > 0 and r["ratio"] == pytest.approx(r["ours_ms"] / r["legacy_ms"])
    alone = frames.loop_python(renderer, frames=3, warmup=1, size=32)
    assert 0 < alone < max(r["ours_ms"] for r in rows)  # Python is a part of a frame
    scale = frames.object_scaling(renderer, counts=(1, 3), frames=5)
    assert [n for n, _ in scale] == [1, 3] and all(ms > 0 for _, ms in scale)
    side = frames.side_by_side(renderer, 1, 32, frames=2, warmup=1)
    assert side["triangles"] == 80 and set(side["ms"]) == set(frames.SIDE_BY_SIDE)
    assert all(ms > 0 for ms in side["ms"].values())
    md = frames.write_results(tmp_path / "out", rows, scale, {"load": "test"}, [side])
    text = md.read_text(encoding="utf-8")
    assert "## Side by side: shading and anti-aliasing (moving camera)" in text
    assert "| 80 | 32 | " in text and "| Phong / Gouraud |" in text
    assert "| camera | gouraud | 80 | 32 | 0 |" in text
    assert "Gouraud / Mesa's pipeline, material, 80 triangles, 32px" in text
    csv = (tmp_path / "out" / "frames.csv").read_text(encoding="utf-8").splitlines()
    assert csv[0].split(",") == list(frames.COLUMNS) and len(csv) == 4
