"""The per-fragment operations (alpha test, depth state, blending, color mask)
wherever a scene goes besides the renderer: the exported GLSL 3.30 and ES 3.00
files drawn from their files alone, uniforms.json's per-object state, the WebGL 2
page (its data, its refusal, and in headless Chromium), FixedFunction in an
application's context, and the legacy listing replayed on Mesa."""

from __future__ import annotations

import json
import os
from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc import FixedFunction
from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.export import export_files, export_scene, legacy_calls, scene_variants
from glsl_fixedfunc.export.page import page_data
from glsl_fixedfunc.render.plan import plan_scene
from glsl_fixedfunc.verify.compare import figures
from glsl_fixedfunc.verify.exported import (
    agreement,
    browser_images,
    draw_export,
    find_browser,
    marked_background,
)
from glsl_fixedfunc.verify.feature_matrix import COMBINED, FRAGMENT_OPS, base_scene, configurations

CONFIGS = dict(configurations(48))
NAMES = sorted(
    set(FRAGMENT_OPS)
    | {n for n, parts in COMBINED.items() if any(p in FRAGMENT_OPS for p in parts)}
)
"""Every per-fragment configuration of the feature matrix, alone and combined."""


@pytest.mark.parametrize("target", ["glsl330", "es300"])
def test_the_exported_files_draw_the_renderers_pixels(renderer, target, tmp_path):
    """Each configuration exported and drawn from its files through raw GL calls
    in a context of the target's API, the state set from uniforms.json: the
    renderer's pixels exactly (measured: 0 LSB on all of them)."""
    for name in NAMES:
        scene = CONFIGS[name]
        folder = tmp_path / name.replace(" ", "_").replace(",", "")
        export_scene(scene, target, folder)
        ours = renderer.render(scene).color
        theirs = draw_export(folder)
        d = np.abs(ours.astype(int) - theirs.astype(int)).max()
        assert d == 0, (name, int(d))


def test_uniforms_json_holds_each_objects_state():
    scene = CONFIGS["blend separate factors and equations"]
    doc = json.loads(export_files(scene, "glsl330")["uniforms.json"])
    floor, sphere = (o["per_fragment"] for o in doc["objects"])
    assert floor["blend"] is False and floor["depth_mask"] is True
    assert floor["alpha_test"]["enabled"] is False
    assert sphere["blend"] is True and sphere["depth_mask"] is False
    assert sphere["blend_func"] == {
        "src_rgb": "SRC_ALPHA",
        "dst_rgb": "ONE_MINUS_SRC_ALPHA",
        "src_alpha": "ONE_MINUS_DST_ALPHA",
        "dst_alpha": "CONSTANT_ALPHA",
    }
    assert sphere["blend_equation"] == {"rgb": "FUNC_ADD", "alpha": "FUNC_REVERSE_SUBTRACT"}
    assert sphere["blend_color"] == [0.3, 0.9, 0.5, 0.25]
    assert sphere["gl_enums"]["CONSTANT_ALPHA"] == 0x8003
    assert sphere["gl_enums"]["FUNC_REVERSE_SUBTRACT"] == 0x800B
    tested = json.loads(
        export_files(CONFIGS["alpha test, reference clamped"], "es300")["uniforms.json"]
    )
    alpha = tested["objects"][1]["per_fragment"]["alpha_test"]
    assert alpha == {
        "enabled": True,
        "func": "GEQUAL",
        "ref": 1.0,  # 1.5 clamped, as glAlphaFunc clamps it
        "in": "the variant's fragment shader; the reference: Transform.u_alpha_ref",
        "gl_enums": {"GEQUAL": 0x0206},
    }
    assert "alphafunc-gequal" in tested["objects"][1]["variant"]
    blocks = {b["name"]: b for b in tested["objects"][1]["blocks"]}
    assert blocks["Transform"]["members"]["u_alpha_ref"] == 1.0


def test_a_scene_of_defaults_lists_no_fragment_calls():
    text = legacy_calls(plan_scene(base_scene(32)))
    for call in (
        "glAlphaFunc",
        "GL_ALPHA_TEST",
        "glBlend",
        "GL_BLEND",
        "glDepthMask",
        "glColorMask",
    ):
        assert call not in text, call
    doc = json.loads(export_files(base_scene(32), "glsl330")["uniforms.json"])
    assert all(not o["per_fragment"]["blend"] for o in doc["objects"])


def test_the_listing_sets_what_changes_between_objects():
    text = legacy_calls(plan_scene(CONFIGS["depth mask off"]))
    # the sphere first without depth writes, then the floor with them again
    masks = [line.split(";")[0] for line in text.splitlines() if line.startswith("glDepthMask")]
    assert masks == ["glDepthMask(GL_FALSE)", "glDepthMask(GL_TRUE)"]
    text = legacy_calls(plan_scene(CONFIGS["alpha test greater, linear filter"]))
    assert "glEnable(GL_ALPHA_TEST);" in text and "glAlphaFunc(GL_GREATER, 0.8f);" in text


def _as_gouraud(scene):
    return replace(
        scene,
        objects=tuple(
            replace(o, shading="gouraud") if o.shading_mode(scene.shading) == "phong" else o
            for o in scene.objects
        ),
    )


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
def test_the_listing_replayed_on_mesa(renderer, oracle, shading):
    """export --legacy-calls of every configuration, parsed and replayed on Mesa's
    fixed-function pipeline: within 1 LSB of the renderer over the whole frame
    (measured: 0 LSB but one pixel of one configuration), the same coverage."""
    for name in NAMES:
        scene = CONFIGS[name].with_shading(shading)
        replayed = oracle.replay(legacy_calls(plan_scene(scene)), scene)
        ours = renderer.render(scene)
        f = figures(ours, replayed)
        d = np.abs(ours.color.astype(int) - replayed.color.astype(int)).max()
        assert f.coverage_diff == 0 and d <= 1, (name, int(d), f)


def test_the_page_carries_each_objects_state():
    scene = CONFIGS["blend with color mask"]
    plan = plan_scene(scene)
    data = page_data(plan, scene_variants(plan, "webgl2"))
    floor, sphere = (o["fragment"] for o in data["objects"])
    assert floor["blend"] is False and floor["color_mask"] == [True] * 4
    assert sphere["blend"] is True and sphere["color_mask"] == [False, True, True, True]
    assert sphere["blend_func"]["dst_rgb"] == "ONE" and "gl_enums" not in sphere


def test_the_page_refuses_what_webgl_refuses():
    """WebGL: a constant color factor with a constant alpha factor as the RGB
    source and destination is INVALID_OPERATION; the other targets take it."""
    base = base_scene(24)
    sphere = replace(
        base.objects[0],
        blend=True,
        blend_src="constant_color",
        blend_dst="one_minus_constant_alpha",
    )
    scene = replace(base, objects=(base.objects[1], sphere))
    with pytest.raises(SceneError) as info:
        export_files(scene, "webgl2")
    assert str(info.value) == (
        "objects[1].blend_src_rgb: expected RGB blend factors WebGL accepts (not a constant "
        "color factor with a constant alpha factor; export for glsl330 or es300), got "
        "'constant_color with one_minus_constant_alpha'"
    )
    assert "uniforms.json" in export_files(scene, "es300")
    # in the alpha half, and with blending off, WebGL takes them
    ok = replace(sphere, blend_src_rgb="src_alpha", blend_dst_alpha="constant_color")
    assert "index.html" in export_files(replace(scene, objects=(base.objects[1], ok)), "webgl2")
    off = replace(sphere, blend=False)
    assert "index.html" in export_files(replace(scene, objects=(base.objects[1], off)), "webgl2")


BROWSER = [
    "alpha test equal",
    "alpha test notequal",
    "alpha test greater, linear filter",
    "blend src_alpha, one_minus_src_alpha",
    "blend source src_alpha_saturate",
    "blend destination one_minus_constant_color",
    "blend equation min",
    "blend separate factors and equations",
    "blend + msaa",
    "depth func greater",
    "depth test off",
    "depth mask off",
    "color mask none (depth only)",
    "blend with color mask",
    "texture filter nearest",  # the same texels without the alpha test, for comparison
]


def test_the_webgl2_page_in_chromium(renderer, tmp_path):
    """A page per configuration at 96x96 in one headless Chromium launch
    (SwiftShader's WebGL 2). Measured: at most 0.37% of the pixels more than 2 LSB
    off (blend + msaa, at its edges), at most 3 of them away from an edge. The
    alpha-tested floor's texels are sampled as without the test: SwiftShader
    picks the neighbouring GL_NEAREST texel on 11 pixels of texel boundaries
    ("texture filter nearest"), and where that texel's alpha differs the fragment
    is kept or discarded the other way: 10 pixels (equal, notequal) and 18 with
    GL_LINEAR's 8-bit weights near the reference (greater, linear filter)."""
    if find_browser() is None:
        if os.environ.get("GLSL_FIXEDFUNC_REQUIRE_BROWSER"):
            pytest.fail("no headless Chromium, and GLSL_FIXEDFUNC_REQUIRE_BROWSER is set (CI)")
        pytest.skip("no headless Chromium (scripts/system-deps.sh installs it)")
    configs = dict(configurations(96))
    scenes = [marked_background(configs[n]) for n in BROWSER]
    pages = []
    for i, scene in enumerate(scenes):
        export_scene(scene, "webgl2", tmp_path / f"page{i}")
        pages.append(tmp_path / f"page{i}" / "index.html")
    for name, scene, image in zip(BROWSER, scenes, browser_images(pages)):
        ours = renderer.render(scene).color
        f = agreement(ours, image, configs[name].output.background)
        assert f["over_2"] <= 0.004 and f["over_2_elsewhere"] <= 4, (name, f)
        assert f["coverage_differs"] <= 0.003 * f["pixels"], (name, f)
        if "alpha" not in name and "msaa" not in name:
            assert f["coverage_differs"] <= 1, (name, f)


def test_fixed_function_sets_and_reports_the_state(renderer, own_context, app_draw):
    with own_context:
        ff = FixedFunction(own_context)
        try:
            for name in NAMES:
                scene = CONFIGS[name]
                if scene.output.samples:
                    continue  # the application's framebuffer here is single-sampled
                theirs = app_draw(own_context, ff, scene)
                ours = renderer.render(scene).color
                assert np.array_equal(ours, theirs), name
            scene = CONFIGS["blend with color mask"]
            ops = ff.fragment_ops(scene, 1)
            assert ops.blend and ops.color_mask == (False, True, True, True)
            assert ff.fragment_ops(scene, 0) == type(ops)()  # GL's initial state
        finally:
            ff.release()
