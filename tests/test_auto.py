"""shading = "auto": the cheapest shading within an error budget, from measured curves."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.loader import parse_scene
from glsl_fixedfunc.model.materials import GOLD
from glsl_fixedfunc.model.scene import Light, Object, Output, Primitive, Scene
from glsl_fixedfunc.render.auto import (
    CurvePoint,
    choose_mode,
    choose_tessellated,
    parse_curves,
    resolve,
    shipped_curves,
)
from glsl_fixedfunc.verify.analytic import AnalyticRenderer

# curves made up for the rule tests: error falls with subdivision, Phong lowest
CURVES = parse_curves(
    {
        "curves": {
            "flat": [[1, 80, 10, 60, 1.0], [2, 320, 5, 30, 1.5], [3, 1280, 2, 12, 2.0]],
            "gouraud": [[1, 80, 9, 50, 1.1], [2, 320, 3, 20, 1.6], [3, 1280, 1, 4, 2.1]],
            "phong": [[1, 80, 4, 25, 3.0], [2, 320, 1, 6, 3.5], [3, 1280, 0.3, 1.5, 4.0]],
        }
    }
)


def test_fastest_within_budget():
    assert choose_tessellated(100, CURVES) == CurvePoint("flat", 1, 80, 10, 60, 1.0)
    assert choose_tessellated(20, CURVES).mode == "gouraud"
    assert choose_tessellated(20, CURVES).subdivisions == 2
    assert choose_tessellated(5, CURVES) == CurvePoint("gouraud", 3, 1280, 1, 4, 2.1)
    assert choose_tessellated(2, CURVES).mode == "phong"
    # nothing meets 0.1 LSB: the most accurate point
    assert choose_tessellated(0.1, CURVES) == CurvePoint("phong", 3, 1280, 0.3, 1.5, 4.0)


def test_fixed_mesh_cheapest_mode_at_its_density():
    # 300 triangles is nearest to subdivision 2 (320)
    assert choose_mode(40, 300, CURVES).mode == "flat"
    assert choose_mode(25, 300, CURVES).mode == "gouraud"
    assert choose_mode(10, 300, CURVES).mode == "phong"
    assert choose_mode(1, 300, CURVES).mode == "phong"  # best available


def test_resolve_retessellates_spheres_and_keeps_other_meshes():
    sphere = Object(primitive=Primitive.make("icosphere", subdivisions=1), shading="auto")
    uv = Object(primitive=Primitive.make("uv_sphere", rings=8, segments=8), shading="auto")
    box = Object(primitive=Primitive.make("box"), shading="auto")
    fixed = Object(primitive=Primitive.make("icosphere", subdivisions=1), shading="flat")
    scene = Scene(objects=(sphere, uv, box, fixed), error_budget=5)
    out = resolve(scene, CURVES)
    assert out.objects[0].shading == "gouraud"
    assert out.objects[0].primitive == Primitive.make("icosphere", subdivisions=3)
    assert out.objects[1].primitive.kind == "uv_sphere"
    assert out.objects[1].primitive.get("rings") == 25  # about 1280 triangles
    assert out.objects[2].primitive == box.primitive  # a box keeps its 12 triangles
    assert out.objects[2].shading == "phong"  # ... and needs the best mode there
    assert out.objects[3] == fixed
    # an object's own budget wins over the scene's
    own = replace(sphere, error_budget=100)
    assert resolve(replace(scene, objects=(own,)), CURVES).objects[0].shading == "flat"


def test_scene_without_auto_is_unchanged():
    s = Scene(objects=(Object(primitive=Primitive.make("box")),))
    assert resolve(s) is s


def test_shipped_curves_fall_with_tessellation():
    curves = shipped_curves()
    for mode in ("flat", "gouraud", "phong"):
        errs = [p.err_p99 for p in sorted(curves, key=lambda p: p.subdivisions) if p.mode == mode]
        assert len(errs) >= 4
        assert errs[-1] < errs[0] / 10


@pytest.mark.parametrize("budget", [2.0, 8.0])
def test_auto_choice_meets_its_budget_against_the_truth(renderer, budget):
    """The chosen shading and tessellation, rendered, stay within the budget
    (99th percentile of the per-pixel error against the exact sphere)."""
    scene = Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=1), material=GOLD, shading="auto"
            ),
        ),
        lights=(Light(position=(0.4, 0.5, 1.0, 0.0)),),
        output=Output(size=(256, 256)),
        error_budget=budget,
    )
    ours = renderer.render(scene, float_color=True)
    truth = AnalyticRenderer().render(scene)
    both = (ours.depth < 1) & (truth.depth < 1)
    err = np.abs(ours.float_color - truth.float_color)[both][:, :3].max(axis=1) * 255
    assert np.percentile(err, 99) <= budget


def test_scene_file_keys_and_errors():
    s = parse_scene(
        {"shading": "auto", "error_budget": 3, "objects": [{"primitive": {"kind": "box"}}]},
        source="s.toml",
    )
    assert s.shading == "auto" and s.error_budget == 3.0
    o = parse_scene(
        {"objects": [{"primitive": {"kind": "box"}, "shading": "auto", "error_budget": 0.5}]}
    ).objects[0]
    assert o.shading == "auto" and o.error_budget == 0.5
    with pytest.raises(SceneError) as info:
        parse_scene({"error_budget": -1}, source="s.toml")
    assert str(info.value) == "s.toml: error_budget: expected a number of LSB > 0, got -1"


def test_cli_auto(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('[[objects]]\nprimitive = { kind = "icosphere", subdivisions = 1 }\n')
    out = tmp_path / "o.png"
    args = ["render", str(scene), "-o", str(out), "--size", "32x32"]
    assert main([*args, "--shading", "auto", "--error-budget", "1"]) == 0
    assert out.is_file()
