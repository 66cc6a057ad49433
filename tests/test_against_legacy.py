"""The feature matrix and every scene in scenes/ against Mesa's own
fixed-function pipeline: at most 1 LSB on at least 99.9% of pixels, identical
coverage."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.verify.compare import compare, figures
from glsl_fixedfunc.verify.feature_matrix import ATTENUATED, SPOT, base_scene, configurations

SCENES = sorted((Path(__file__).resolve().parent.parent / "scenes").glob("*.toml"))
CONFIGS = dict(configurations())


def test_the_matrix_is_large_enough():
    assert len(CONFIGS) >= 40


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
@pytest.mark.parametrize("name", list(CONFIGS))
def test_feature_matrix_against_mesa(renderer, oracle, name, shading):
    scene = CONFIGS[name].with_shading(shading)
    f = figures(renderer.render(scene), oracle.render(scene))
    assert f.coverage_diff == 0
    assert f.share_over_1 <= 0.001, f
    assert f.max_lsb <= 2, f


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_every_scene_against_mesa(renderer, oracle, path):
    scene = load_scene(path).with_size(160, 120)
    cmp = compare(scene, "legacy", renderer=renderer, reference=oracle)
    phong = any(o.shading_mode(scene.shading) == "phong" for o in scene.objects)
    if phong:
        # Phong has no fixed-function equivalent: the oracle draws it Gouraud and says so
        assert any("Gouraud" in n for n in cmp.notes)
        assert cmp.figures.coverage_diff == 0
    else:
        assert cmp.passed, cmp.figures
        assert cmp.figures.coverage_diff == 0
        assert cmp.figures.share_over_1 <= 0.001


def _shininess_zero(scene, light):
    objs = tuple(replace(o, material=replace(o.material, shininess=0.0)) for o in scene.objects)
    return replace(scene, objects=objs, lights=(light,))


@pytest.mark.parametrize("light", [ATTENUATED, SPOT], ids=["attenuated", "spot"])
def test_shininess_zero_follows_the_spec_where_mesa_departs(renderer, oracle, light):
    """With shininess 0 the specification's factor (n.h)^0 is 1 wherever n.L > 0.
    Mesa's fixed-function program gives 1 only for lights without attenuation or
    spot; for those it evaluates (n.L)^(n.L). The renderer follows the
    specification (README, "Where Mesa departs")."""
    scene = _shininess_zero(base_scene(64), light).with_shading("flat")
    ours = renderer.render(scene)
    mesa = oracle.render(scene)
    assert figures(ours, mesa).max_lsb > 8  # Mesa really differs here ...
    # ours is checked against the specification's equations in
    # tests/test_lighting.py::test_shininess_zero_with_attenuation_and_spot
