"""The textures-and-vertex-colors benchmark point: its scenes draw what they say,
and the measurement runs (timings are the benchmark's business, not asserted)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from glsl_fixedfunc.geometry.triangles import build_mesh
from glsl_fixedfunc.tools.bench.assets import asset_scenes, assets_markdown, measure_assets
from glsl_fixedfunc.verify.compare import figures


def test_scenes(tmp_path, renderer, oracle):
    scenes = asset_scenes(tmp_path, size=64, subdivisions=2)
    plain, assets = scenes["plain"], scenes["assets"]
    assert [o.texture is not None for o in assets.objects] == [True, False]
    assert build_mesh(assets.objects[0], "gouraud").uv is not None
    assert build_mesh(assets.objects[1], "gouraud").colors is not None
    assert build_mesh(plain.objects[1], "gouraud").colors is None  # vertex_colors = "none"
    # the same pixels through both pipelines, and the assets really change them
    f = figures(renderer.render(assets), oracle.render(assets))
    assert f.covered >= 0.42 * f.pixels, f  # measured 0.440
    assert f.coverage_diff == 0 and f.share_over_1 <= 0.001, f
    a, b = renderer.render(plain).color, renderer.render(assets).color
    assert np.abs(a.astype(int) - b.astype(int)).max() > 50


def test_measurement_and_table(tmp_path):
    m = measure_assets(size=32, subdivisions=1, warmup=0, frames=1)
    cases = ("ours plain", "ours assets", "legacy plain", "legacy assets")
    assert all(math.isfinite(m[c]) and m[c] > 0 for c in cases), m
    scenes = asset_scenes(tmp_path, size=32, subdivisions=1)
    triangles = sum(build_mesh(o, "gouraud").triangle_count for o in scenes["assets"].objects)
    assert m["triangles"] == triangles and m["size"] == 32
    # the table holds what was measured, a row per scene
    rows = {}
    for line in assets_markdown(m).splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if line.startswith("| plain") or line.startswith("| assets"):
            rows[cells[0].split(" ")[0]] = (float(cells[1]), float(cells[2]))
    for name in ("plain", "assets"):
        ours, mesa = rows[name]
        assert ours == pytest.approx(m[f"ours {name}"], abs=0.006)
        assert mesa == pytest.approx(m[f"legacy {name}"], abs=0.006)
