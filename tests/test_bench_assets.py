"""The textures-and-vertex-colors benchmark point: its scenes draw what they say,
and the measurement runs (timings are the benchmark's business, not asserted)."""

from __future__ import annotations

import numpy as np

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
    assert f.coverage_diff == 0 and f.share_over_1 <= 0.001
    a, b = renderer.render(plain).color, renderer.render(assets).color
    assert np.abs(a.astype(int) - b.astype(int)).max() > 50


def test_measurement_and_table():
    m = measure_assets(size=32, subdivisions=1, warmup=0, frames=1)
    assert {"ours plain", "ours assets", "legacy plain", "legacy assets"} <= set(m)
    text = assets_markdown(m)
    assert "| assets (textured + vertex-colored) |" in text and "target <= 1.2x" in text
