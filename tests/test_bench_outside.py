"""The benchmark's out-of-process frames and ``bench --claims``: the minimal Mesa
program (mesa_frames.c) builds, draws the renderer's image, and the tables have
their rows and columns. No timing is asserted: only that times were measured."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from glsl_fixedfunc.tools.bench import claims, frames, outside

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


@pytest.fixture(scope="module")
def exe(tmp_path_factory):
    return outside.build_mesa_program(tmp_path_factory.mktemp("mesa-cache"))


def _positive(x) -> bool:
    return isinstance(x, float) and math.isfinite(x) and x > 0


@pytest.mark.parametrize(
    "config",
    [
        outside.Config(),
        outside.Config("flat", two_side=True),
        outside.Config(local_viewer=True, normalize="rescale", scale=0.5),
    ],
)
def test_the_mesa_program_draws_the_renderers_frame(renderer, exe, tmp_path, monkeypatch, config):
    """The same frame from both: within 1 LSB of color, depth equal to 1e-5."""
    size = 48
    monkeypatch.setenv("MESA_FRAMES_DUMP", str(tmp_path / "dump"))
    mesa = outside.mesa_process([config], 2, size, tmp_path, exe)
    try:
        assert _positive(mesa.frame(25, 0))
    finally:
        mesa.close()
    raw = np.fromfile(tmp_path / "dump", np.uint8)
    n = size * size * 4
    color = raw[:n].reshape(size, size, 4)[::-1]
    depth = raw[n:].view(np.float32).reshape(size, size)[::-1]
    scene = frames.next_scene(outside.scene_for(config, 2, size), "camera", 25)
    image = renderer.render(scene)
    assert (image.depth < 1).sum() > size * size // 8  # the sphere is in the frame
    assert np.abs(color.astype(int) - image.color).max() <= 1
    np.testing.assert_allclose(depth, image.depth, atol=1e-5)


def test_out_of_process_columns(exe):
    notes: dict[str, str] = {}
    point = frames.Point("camera", "gouraud", 1, 32)
    row = frames._measure_outside(point, 2, 1, notes)
    assert set(row) == {"out_ours_ms", "out_mesa_ms", "out_ratio"}
    assert all(_positive(v) for v in row.values())
    assert "mesa_frames.c" in notes["outside"]
    assert frames.COLUMNS[-3:] == ("out_ours_ms", "out_mesa_ms", "out_ratio")


def test_claims_table(exe, tmp_path):
    rows = claims.measure_size("tiny", 1, 32, frames=1, warmup=0)
    assert [(r["pipeline"], r["shading"]) for r in rows] == list(claims.PIPELINES)
    for r in rows:
        assert r["triangles"] == 80 and r["pixels"] == 32
        assert set(r["ms"]) == {s for s, _ in claims.STATES}
        assert all(_positive(r[c]) for c in claims.COLUMNS[5:])
    lines = claims.table_lines(rows)
    assert lines[0] == "| " + " | ".join(claims.COLUMNS) + " |"
    assert len(lines) == 2 + len(rows)
    assert all(line.count("|") == len(claims.COLUMNS) + 1 for line in lines)
    text = claims.markdown(rows, {"load": "test"})
    assert "| tiny | 80 | 32 x 32 | Mesa (fixed function) | flat |" in text
    claims.write_chart(rows, tmp_path / "claims.png")
    assert (tmp_path / "claims.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
