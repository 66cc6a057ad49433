"""The feature matrix and every scene in scenes/ against Mesa's own
fixed-function pipeline: at most 1 LSB on at least 99.9% of the covered pixels,
identical coverage, and at least the share of the frame each scene was measured
to cover, less a little (two empty frames are not an agreement)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.verify.compare import compare, figures
from glsl_fixedfunc.verify.feature_matrix import ATTENUATED, SPOT, base_scene, configurations

SCENES = sorted((Path(__file__).resolve().parent.parent / "scenes").glob("*.toml"))
CONFIGS = dict(configurations())

MATRIX_COVERS = 0.72
"""The least share of the 96x96 frame a configuration of the matrix covers: the
base scene's sphere and floor cover 0.734 (0.738 with MSAA)."""

MATRIX_COVERS_EXCEPT = {
    "cull front": 0.25,  # 0.257: the floor's front faces gone
    "uniform scale, no normalize": 0.45,  # 0.457
    "uniform scale, normalize": 0.45,
    "uniform scale, rescale": 0.45,
    "color material + rescale + fog linear": 0.45,
    "ortho camera": 0.55,  # 0.556
    "ortho + cull back + msaa": 0.55,
    "non-uniform scale, no normalize": 0.65,  # 0.662
    "non-uniform scale, normalize": 0.65,
    "non-uniform scale, rescale": 0.65,
    "non-uniform normalize + spot + fog exp": 0.65,
    "rotated objects": 0.82,  # 0.829
}
# Points and lines (feature_matrix.RASTER): the sphere's points or lines leave
# the floor between them (measured at 96x96).
MATRIX_COVERS_EXCEPT.update(
    {
        "sphere as points, size 1.5": 0.66,  # 0.662
        "sphere polygon mode point": 0.70,  # 0.711
        "points + spot + fog exp": 0.70,
        "points + msaa": 0.68,  # 0.692
        "lit line strip": 0.67,  # 0.680: a spiral of lines instead of the sphere
        "line strip + eight lights + separate specular": 0.67,
    }
)
# The per-fragment operations (feature_matrix.FRAGMENT_OPS, alone and combined).
# Coverage is read from the depth buffer, so what writes no depth does not count:
# the blended sphere (only the floor, 0.638; 0.642 with MSAA), the floor drawn
# without the depth test or failing it (only the sphere, 0.257).
MATRIX_COVERS_EXCEPT.update(
    {n: 0.63 for n in CONFIGS if n.startswith("blend") and n != "blend, depth written"}
)
MATRIX_COVERS_EXCEPT.update(
    {
        "color mask + blend + separate specular": 0.63,
        "depth mask off": 0.63,  # 0.638: the sphere writes no depth
        **dict.fromkeys(
            (
                "alpha test never",  # 0.257: every texel of the floor fails
                "alpha test less",
                "depth func never",
                "depth func equal",
                "depth func greater",  # the floor only behind the sphere
                "depth func gequal",
                "depth func greater + spot + attenuation",
                "depth test off",  # the floor is drawn, its depth is not
                "depth test off + fog exp2",
            ),
            0.25,
        ),
        # 0.480: the floor's translucent texels pass; 0.510: its opaque ones
        **dict.fromkeys(("alpha test equal", "alpha test lequal", "alpha test, unlit"), 0.47),
        **dict.fromkeys(
            (
                "alpha test greater",
                "alpha test notequal",
                "alpha test, reference clamped",
                "alpha test + msaa",  # 0.513
            ),
            0.50,
        ),
        "alpha test greater, linear filter": 0.55,  # 0.565
        "alpha test + fog exp + spot": 0.55,
    }
)

# User clip planes (feature_matrix.CLIP_PLANES, alone and combined): what the
# planes leave of the frame, measured at 96x96.
MATRIX_COVERS_EXCEPT.update(
    {
        "clip plane, world space": 0.66,  # 0.671: the sphere's top cut off
        "clip plane + two-sided": 0.66,
        "clip plane + texture + vertex colors": 0.66,
        "clip plane, eye space": 0.41,  # 0.421: the frame's left part gone
        "clip plane + spot + fog exp": 0.41,
        "clip planes, six": 0.26,  # 0.272 (0.271 with MSAA): a box of the scene
        "clip planes + point light + local viewer": 0.26,
        "clip planes + msaa": 0.26,
        "clip planes per object": 0.44,  # 0.447
        "clip planes + eight lights + separate specular": 0.44,
    }
)

SCENE_COVERS = {
    "attenuation": 0.73,  # measured at 160x120: 0.742
    "chrome_sphere": 0.36,  # 0.371
    "clip_planes": 0.53,  # 0.538
    "color_material": 0.25,  # 0.258
    "cube_reflection": 0.31,  # 0.326
    "eight_lights": 0.22,  # 0.228
    "fog_exp": 0.20,  # 0.208
    "fog_exp2": 0.20,
    "fog_linear": 0.20,
    "gold_sphere": 0.42,  # 0.428
    "grille_cutout": 0.24,  # 0.250: the torus and the grille's bars
    "light_eye": 0.34,  # 0.347
    "lightmap": 0.33,  # 0.343
    "light_world": 0.34,
    "lit_points": 0.34,  # 0.348: points
    "local_viewer": 0.79,  # 0.798
    "normalize_rescale": 0.31,  # 0.323
    "separate_specular": 0.42,  # 0.428
    "separate_specular_texture": 0.63,  # 0.642
    "shading_modes": 0.40,  # 0.406
    "spot": 0.70,  # 0.709
    "textured_crate": 0.71,  # 0.724
    "translucent_sphere": 0.57,  # 0.582: the blended sphere writes no depth
    "two_sided": 0.22,  # 0.229
    "vertex_colors": 0.47,  # 0.481
    "wireframe": 0.52,  # 0.525
}
"""The least share of the frame each scene in scenes/ covers at 160x120."""


def _covered_share(f) -> float:
    return f.covered / f.pixels


def test_the_matrix_is_large_enough():
    assert len(CONFIGS) >= 40
    assert set(MATRIX_COVERS_EXCEPT) <= set(CONFIGS)


def test_every_scene_has_a_coverage_floor():
    assert sorted(SCENE_COVERS) == [p.stem for p in SCENES]


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
@pytest.mark.parametrize("name", list(CONFIGS))
def test_feature_matrix_against_mesa(renderer, oracle, name, shading):
    scene = CONFIGS[name].with_shading(shading)
    ours, mesa = renderer.render(scene), oracle.render(scene)
    f = figures(ours, mesa)
    assert _covered_share(f) >= MATRIX_COVERS_EXCEPT.get(name, MATRIX_COVERS), f
    assert f.coverage_diff == 0
    assert f.share_over_1 <= 0.001, f
    assert f.max_lsb <= 2, f
    # the whole frame too: a blended object that writes no depth is not "covered"
    d = np.abs(ours.color.astype(int) - mesa.color.astype(int)).max(axis=2)
    assert d.max() <= 2 and (d > 1).mean() <= 0.001, (int(d.max()), float((d > 1).mean()))


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_every_scene_against_mesa(renderer, oracle, path):
    scene = load_scene(path).with_size(160, 120)
    cmp = compare(scene, "legacy", renderer=renderer, reference=oracle)
    assert _covered_share(cmp.figures) >= SCENE_COVERS[path.stem], cmp.figures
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
    specification (docs/ACCURACY.md, "Where Mesa departs")."""
    scene = _shininess_zero(base_scene(64), light).with_shading("flat")
    ours = renderer.render(scene)
    mesa = oracle.render(scene)
    assert figures(ours, mesa).max_lsb > 8  # Mesa really differs here ...
    # ours is checked against the specification's equations in
    # tests/test_lighting.py::test_shininess_zero_with_attenuation_and_spot
