"""The rasterizer micro-benchmarks (``bench --llvmpipe``): every group's cases are
measured, the culling comparison counts what culling changes, and the command
writes its table."""

from __future__ import annotations

import math

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.tools.bench import llvmpipe

GROUPS = {
    "masked": 3,
    "prepass": 3,
    "fetch": 3,
    "msaa": 5,
}


def test_every_group_is_measured():
    rows = llvmpipe.measure_raw(size=32, frames=2)
    for group, n in GROUPS.items():
        cases = [(c, ms) for g, c, ms in rows if g == group]
        assert len(cases) == n, group
        assert all(math.isfinite(ms) and ms > 0 for _, ms in cases), (group, cases)


def test_culling_back_faces_of_the_closed_sphere_changes_almost_nothing_single_sampled():
    rows = llvmpipe.measure_cull(size=48, step=90)
    assert [(s, n, f) for s, n, f, _, _ in rows] == [
        ("gouraud", 0, 4),
        ("gouraud", 4, 4),
        ("phong", 0, 4),
        ("phong", 4, 4),
    ]
    for shading, samples, frames, differing, largest in rows:
        assert 0 <= largest <= 255
        if samples == 0:
            # the sphere is closed and the eye outside it: a back face shows only
            # where it ties with the front face at the silhouette
            assert differing <= 0.01 * frames * 48 * 48, (shading, differing)


def test_the_post_filter_comes_closer_to_multisampling_than_no_filter():
    rows = llvmpipe.measure_antialias(size=96, step=180)
    assert [(s, a, f) for s, a, f, *_ in rows] == [
        ("gouraud", "none", 2),
        ("gouraud", "post", 2),
        ("phong", "none", 2),
        ("phong", "post", 2),
    ]
    by = {(s, a): (edges, edge_mean) for s, a, _, edges, edge_mean, _, _ in rows}
    for shading in ("gouraud", "phong"):
        edges, none = by[shading, "none"]
        assert edges > 0 and none > 0
        assert by[shading, "post"][1] < 0.75 * none


def test_command_writes_the_table(tmp_path, capsys):
    assert main(["bench", "--llvmpipe", "--quick", "--out", str(tmp_path)]) == 0
    text = (tmp_path / "llvmpipe.md").read_text(encoding="utf-8")
    assert text == capsys.readouterr().out.rstrip("\n") + "\n"
    assert "| masked | lit program, color writes off |" in text
    assert "| prepass | constant pre-pass, then lit with GL_EQUAL |" in text
    assert "| phong | 4 |" in text
    assert "| phong | post | 2 |" in text
