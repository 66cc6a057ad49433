"""The per-fragment operations of OpenGL 2.1 chapter 4 per object: alpha test,
depth state, blending and the color mask. The scene model and the scene file
(defaults, the glBlendFunc / glBlendEquation shorthands, every error message);
drawing them against the float64 reference in every shading mode (the feature
matrix against Mesa is in test_against_legacy.py), nothing carried over between
objects or frames, the 8-bit alpha test, the float image, MSAA and the post
filter with blending."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.errors import SceneError, UnknownKeyError
from glsl_fixedfunc.export.sources import standalone
from glsl_fixedfunc.model.loader import load_scene, parse_scene
from glsl_fixedfunc.model.scene import (
    BLEND_EQUATIONS,
    BLEND_FACTORS,
    COMPARE_FUNCS,
    Camera,
    Object,
    Output,
    Primitive,
    Scene,
)
from glsl_fixedfunc.render.fragment_ops import DEFAULT
from glsl_fixedfunc.render.plan import plan_scene
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.shading import std140
from glsl_fixedfunc.verify.departures import find_departures
from glsl_fixedfunc.verify.feature_matrix import (
    COMBINED,
    FRAGMENT_OPS,
    base_scene,
    configurations,
)
from glsl_fixedfunc.verify.reference import ReferenceRenderer, blend

BOX = Primitive("box")

# --------------------------------------------------------------- the model


def test_defaults_are_gls():
    """Section 4.1 and table 6.20-6.21: alpha test off with GL_ALWAYS and reference 0,
    depth test on with GL_LESS writing depth, blending off with GL_ONE, GL_ZERO and
    GL_FUNC_ADD, blend color 0, every channel written."""
    o = Object(primitive=BOX)
    assert (o.alpha_test, o.alpha_func, o.alpha_ref) == (False, "always", 0.0)
    assert (o.depth_test, o.depth_func, o.depth_mask) == (True, "less", True)
    assert o.blend is False
    assert (o.blend_src_rgb, o.blend_dst_rgb, o.blend_src_alpha, o.blend_dst_alpha) == (
        "one",
        "zero",
        "one",
        "zero",
    )
    assert (o.blend_equation_rgb, o.blend_equation_alpha) == ("add", "add")
    assert o.blend_color == (0.0, 0.0, 0.0, 0.0)
    assert o.color_mask == (True, True, True, True)
    assert o.fragment_ops_default


def test_the_choices_are_gls_names():
    assert COMPARE_FUNCS == (
        "never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always",
    )  # fmt: skip
    assert len(BLEND_FACTORS) == 15 and BLEND_FACTORS[-1] == "src_alpha_saturate"
    assert BLEND_EQUATIONS == ("add", "subtract", "reverse_subtract", "min", "max")


def test_the_shorthands_set_both_halves():
    o = Object(primitive=BOX, blend_src="src_alpha", blend_dst="one_minus_src_alpha")
    assert (o.blend_src_rgb, o.blend_src_alpha) == ("src_alpha", "src_alpha")
    assert (o.blend_dst_rgb, o.blend_dst_alpha) == ("one_minus_src_alpha",) * 2
    o = Object(primitive=BOX, blend_equation="max")
    assert (o.blend_equation_rgb, o.blend_equation_alpha) == ("max", "max")
    # a half given with the same value is no conflict
    o = Object(primitive=BOX, blend_src="dst_color", blend_src_alpha="dst_color")
    assert o.blend_src_rgb == "dst_color"
    # replace keeps the halves (the shorthands are no fields)
    assert replace(o, alpha_ref=0.5).blend_src_alpha == "dst_color"


def test_values_are_normalized():
    o = Object(primitive=BOX, alpha_ref=1, blend_color=[2, -1, 0.5], color_mask=[True] * 4)
    assert o.alpha_ref == 1.0 and isinstance(o.alpha_ref, float)
    assert o.blend_color == (2.0, -1.0, 0.5, 1.0)  # kept as given, alpha 1 for 3 numbers
    assert o.color_mask == (True, True, True, True) and isinstance(o.color_mask, tuple)
    assert not Object(primitive=BOX, blend=True).fragment_ops_default
    assert not Object(primitive=BOX, color_mask=(True, True, True, False)).fragment_ops_default
    # with the test and blending off their parameters change nothing
    assert Object(primitive=BOX, alpha_func="never", blend_src="zero").fragment_ops_default


COMPARE = '"never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always"'
DST = (
    '"zero", "one", "src_color", "one_minus_src_color", "dst_color", "one_minus_dst_color", '
    '"src_alpha", "one_minus_src_alpha", "dst_alpha", "one_minus_dst_alpha", "constant_color", '
    '"one_minus_constant_color", "constant_alpha", "one_minus_constant_alpha"'
)
SRC = DST + ', "src_alpha_saturate"'
EQUATIONS = '"add", "subtract", "reverse_subtract", "min", "max"'
SATURATE = " (src_alpha_saturate is a source factor only (OpenGL 2.1 table 4.2))"

BAD = [
    ({"alpha_test": 1}, "alpha_test: expected true or false, got 1"),
    ({"alpha_func": "lessequal"}, f"alpha_func: expected one of {COMPARE}, got 'lessequal'"),
    ({"alpha_ref": "half"}, "alpha_ref: expected a number, got 'half'"),
    ({"alpha_ref": float("nan")}, "alpha_ref: expected a finite number, got nan"),
    ({"depth_test": "yes"}, "depth_test: expected true or false, got 'yes'"),
    ({"depth_func": "GL_LESS"}, f"depth_func: expected one of {COMPARE}, got 'GL_LESS'"),
    ({"depth_mask": 0}, "depth_mask: expected true or false, got 0"),
    ({"blend": "on"}, "blend: expected true or false, got 'on'"),
    ({"blend_src_rgb": "source_alpha"},
     f"blend_src_rgb: expected one of {SRC}, got 'source_alpha'"),
    ({"blend_dst_alpha": "src_alpha_saturate"},
     f"blend_dst_alpha: expected one of {DST}, got 'src_alpha_saturate'{SATURATE}"),
    ({"blend_dst": "src_alpha_saturate"},
     f"blend_dst: expected one of {DST}, got 'src_alpha_saturate'{SATURATE}"),
    ({"blend_equation_rgb": "sub"},
     f"blend_equation_rgb: expected one of {EQUATIONS}, got 'sub'"),
    ({"blend_equation": "multiply"},
     f"blend_equation: expected one of {EQUATIONS}, got 'multiply'"),
    ({"blend_color": [1, 1]},
     "blend_color: expected a color: a list of 3 or 4 numbers, got [1, 1]"),
    ({"color_mask": [True, True, True]},
     "color_mask: expected a list of 4 booleans (red, green, blue, alpha), got [true, true, true]"),
    ({"color_mask": [True, 1, True, True]}, "color_mask[1]: expected true or false, got 1"),
    ({"blend_src": "one", "blend_src_alpha": "zero"},
     "blend_src: expected blend_src or blend_src_rgb and blend_src_alpha, not both "
     "(blend_src = 'one', blend_src_alpha = 'zero')"),
    ({"blend_equation": "min", "blend_equation_rgb": "max"},
     "blend_equation: expected blend_equation or blend_equation_rgb and blend_equation_alpha, "
     "not both (blend_equation = 'min', blend_equation_rgb = 'max')"),
]  # fmt: skip


@pytest.mark.parametrize(("kwargs", "message"), BAD, ids=[m.split(":")[0] for _, m in BAD])
def test_errors_name_the_key(kwargs, message):
    with pytest.raises(SceneError) as info:
        Object(primitive=BOX, **kwargs)
    assert str(info.value) == message


def test_an_unknown_keyword_suggests_a_shorthand_too():
    with pytest.raises(UnknownKeyError) as info:
        Object(primitive=BOX, blend_srcc="one")
    assert str(info.value) == "blend_srcc: unknown key; did you mean 'blend_src'?"


# ---------------------------------------------------------- the scene file


def _scene(**keys):
    return parse_scene(
        {"objects": [{"primitive": {"kind": "box"}, **keys}]}, source="fragment.toml"
    )


def test_every_key_from_a_file():
    keys = {
        "alpha_test": True,
        "alpha_func": "gequal",
        "alpha_ref": 0.25,
        "blend": True,
        "blend_src_rgb": "src_alpha",
        "blend_dst_rgb": "one_minus_src_alpha",
        "blend_src_alpha": "one",
        "blend_dst_alpha": "one_minus_src_alpha",
        "blend_equation_rgb": "reverse_subtract",
        "blend_equation_alpha": "max",
        "blend_color": [0.1, 0.2, 0.3, 0.4],
        "depth_test": True,
        "depth_func": "lequal",
        "depth_mask": False,
        "color_mask": [True, False, True, False],
    }
    o = _scene(**keys).objects[0]
    for key, value in keys.items():
        got = getattr(o, key)
        assert (list(got) if isinstance(got, tuple) else got) == value, key


def test_the_shorthands_from_a_file():
    o = _scene(blend=True, blend_src="one", blend_dst="one", blend_equation="subtract").objects[0]
    assert (o.blend_src_rgb, o.blend_dst_alpha) == ("one", "one")
    assert o.blend_equation_alpha == "subtract"


@pytest.mark.parametrize(
    ("keys", "message"),
    [
        ({"alpha_func": "bigger"},
         f"objects[0].alpha_func: expected one of {COMPARE}, got 'bigger'"),
        ({"blend_dst": "src_alpha_saturate"},
         f"objects[0].blend_dst: expected one of {DST}, got 'src_alpha_saturate'{SATURATE}"),
        ({"blend_src": "one", "blend_src_rgb": "zero"},
         "objects[0].blend_src: expected blend_src or blend_src_rgb and blend_src_alpha, not both "
         "(blend_src = 'one', blend_src_rgb = 'zero')"),
        ({"color_mask": "rgba"},
         "objects[0].color_mask: expected a list of 4 booleans (red, green, blue, alpha), "
         "got 'rgba'"),
    ],
)  # fmt: skip
def test_file_errors_name_the_key_path(keys, message):
    with pytest.raises(SceneError) as info:
        _scene(**keys)
    assert str(info.value) == "fragment.toml: " + message


def test_a_misspelt_file_key_gets_a_suggestion():
    with pytest.raises(UnknownKeyError) as info:
        _scene(blend_equaton="add")
    assert str(info.value) == (
        "fragment.toml: objects[0].blend_equaton: unknown key; did you mean 'blend_equation'?"
    )
    with pytest.raises(UnknownKeyError) as info:
        _scene(depthmask=False)
    assert str(info.value) == (
        "fragment.toml: objects[0].depthmask: unknown key; did you mean 'depth_mask'?"
    )


# --------------------------------------------------------- drawing them


CONFIGS = dict(configurations(64))
FRAGMENT_NAMES = set(FRAGMENT_OPS) | {
    name for name, parts in COMBINED.items() if any(p in FRAGMENT_OPS for p in parts)
}
"""The feature matrix's per-fragment configurations, alone and with the lighting."""

LINEAR_ALPHA = {"alpha test greater, linear filter", "alpha test + fog exp + spot"}
"""An alpha test on a linearly filtered texture: the reference filters in float64,
llvmpipe with 8-bit weights, so texels that filter to near the reference value
fall to either side: measured 11 pixels of 9216 at 96x96 (0.12%), none elsewhere."""


@pytest.fixture(scope="module")
def reference():
    with ReferenceRenderer() as ref:
        yield ref


def _frame(ours, theirs):
    """(largest difference, share of pixels more than 1 LSB off, pixels whose depth
    coverage differs), over the whole frame."""
    d = np.abs(ours.color.astype(int) - theirs.color.astype(int)).max(axis=2)
    covered = (ours.depth < 1.0) != (theirs.depth < 1.0)
    return int(d.max()), float((d > 1).mean()), int(covered.sum())


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("name", sorted(FRAGMENT_NAMES))
def test_against_the_float64_reference(renderer, reference, name, shading):
    """Every per-fragment configuration of the feature matrix (alone and with the
    lighting), in every shading mode, against the reference's fragment-by-fragment
    drawing (its blending modelled on a fixed-point unit): measured at most 1 LSB
    but on flat shading's knife edges and the linearly filtered alpha tests."""
    scene = CONFIGS[name].with_shading(shading)
    if scene.output.samples:
        pytest.skip("the reference samples once per pixel")
    worst, over_1, coverage = _frame(renderer.render(scene), reference.render(scene))
    pixels = scene.output.size[0] * scene.output.size[1]
    if name in LINEAR_ALPHA:
        assert coverage <= 0.002 * pixels and over_1 <= 0.002, (worst, over_1, coverage)
    else:
        assert coverage == 0 and over_1 <= 0.001, (worst, over_1, coverage)


def test_every_state_is_in_the_matrix():
    """Each function, factor and equation is in the feature matrix."""
    drawn = [o for s in CONFIGS.values() for o in s.objects]
    assert {o.alpha_func for o in drawn if o.alpha_test} == set(COMPARE_FUNCS)
    assert {o.depth_func for o in drawn} == set(COMPARE_FUNCS)
    blended = [o for o in drawn if o.blend]
    assert {o.blend_src_rgb for o in blended} == set(BLEND_FACTORS)
    assert {o.blend_dst_rgb for o in blended} == set(BLEND_FACTORS) - {"src_alpha_saturate"}
    assert {o.blend_equation_rgb for o in blended} == set(BLEND_EQUATIONS)
    assert any(not o.depth_test for o in drawn) and any(not o.depth_mask for o in drawn)
    assert {o.color_mask for o in drawn} >= {(True, False, True, False), (False,) * 4}
    assert any(s.output.samples for n, s in CONFIGS.items() if n in FRAGMENT_NAMES)


def test_nothing_carries_over_to_the_next_frame(renderer):
    """A frame whose last object writes no color and no depth, blends and tests
    depth GL_NEVER, then a frame of GL's defaults: the second is the image a fresh
    renderer draws (the clear needs the write masks back, the draws the rest)."""
    base = base_scene(48)
    odd = replace(
        base.objects[0],
        color_mask=(False, False, False, False),
        depth_mask=False,
        depth_func="never",
        blend=True,
        blend_src="zero",
        blend_dst="one",
    )
    renderer.render(replace(base, objects=(base.objects[1], odd)))
    after = renderer.render(base)
    with Renderer() as fresh:
        assert np.array_equal(after.color, fresh.render(base).color)
        assert np.array_equal(after.depth, fresh.render(base).depth)


def test_a_scene_of_defaults_compiles_no_alpha_test_and_sets_no_state():
    scene = base_scene(32)
    plan = plan_scene(scene)
    assert all(op.fragment is DEFAULT for op in plan.objects)
    assert all(op.key.alpha_func == "always" for op in plan.objects)
    _, fragment = standalone(plan.objects[0].key, "glsl330")
    main = fragment.split("void main()")[1]
    assert "discard" not in main and "u_alpha_ref" not in main and "roundEven" not in main
    tested = replace(scene.objects[0], alpha_test=True, alpha_func="gequal", alpha_ref=0.5)
    op = plan_scene(replace(scene, objects=(tested,))).objects[0]
    assert op.key.alpha_func == "gequal" and op.fragment is DEFAULT
    _, fragment = standalone(op.key, "glsl330")
    main = fragment.split("void main()")[1]
    assert "discard;" in main and "a >= r" in main and "a < r" not in main


def test_the_reference_is_clamped_when_drawn():
    """glAlphaFunc clamps the reference to [0, 1] (section 4.1.4): the scene keeps
    the value, the Transform block holds it clamped."""
    obj = Object(primitive=BOX, alpha_test=True, alpha_func="less", alpha_ref=1.7)
    plan = plan_scene(Scene(objects=(obj,), output=Output(size=(8, 8))))
    members = std140.TRANSFORM.unpack(plan.objects[0].blocks["Transform"])
    assert obj.alpha_ref == 1.7 and members["u_alpha_ref"] == 1.0


def test_the_alpha_test_compares_8_bit_values(renderer, oracle):
    """Section 4.1.4: the fragment's alpha and the reference are compared as the
    color buffer's 8-bit values: 0.5 (127.5, 128 after rounding) equals 0.501
    (127.8) and 0.502 (128.0), and is greater than 0.499 (127.2). Mesa does the
    same; an unlit object's alpha is its color's."""
    results = {}
    for func, ref in (("equal", 0.501), ("equal", 0.502), ("greater", 0.499), ("less", 0.501)):
        obj = Object(primitive=Primitive.make("plane", size=4.0), lighting=False,
                     color=(1.0, 1.0, 1.0, 0.5), alpha_test=True, alpha_func=func,
                     alpha_ref=ref)  # fmt: skip
        scene = Scene(objects=(obj,), camera=Camera(eye=(0, 0, 3)), output=Output(size=(8, 8)))
        ours, mesa = renderer.render(scene), oracle.render(scene)
        assert np.array_equal(ours.color, mesa.color)
        results[func, ref] = bool((ours.depth < 1.0).all())
    assert results == {
        ("equal", 0.501): True,
        ("equal", 0.502): True,
        ("greater", 0.499): True,
        ("less", 0.501): False,
    }


def _additive(alpha: float = 1.0) -> Scene:
    """Two unlit full-frame planes of color 0.8, the second added (one, one)."""
    planes = tuple(
        Object(
            primitive=Primitive.make("plane", size=6.0),
            lighting=False,
            color=(0.8, 0.6, 0.1, alpha),
            depth_func="lequal",
            **extra,
        )
        for extra in ({}, {"blend": True, "blend_src": "one", "blend_dst": "one"})
    )
    return Scene(objects=planes, camera=Camera(eye=(0, 0, 3)), output=Output(size=(8, 8)))


def test_float_color_blends_without_clamping(renderer):
    """The float image is drawn into a float color buffer, where GL neither
    quantizes the destination nor clamps the blended sum (section 4.1.8)."""
    img = renderer.render(_additive(), float_color=True)
    # 8-bit: 0.8 + 0.8 and 0.6 + 0.6 saturate; 0.1 is 26 (25.5 to even), 26 + 26 = 52
    assert (img.color[..., :3] == (255, 255, 52)).all()
    np.testing.assert_allclose(img.float_color[4, 4], (1.6, 1.2, 0.2, 2.0), rtol=1e-6)


def _translucent_over_floor(depth_mask: bool, antialias: str) -> Scene:
    s = base_scene(64)
    sphere, floor = s.objects
    m = replace(sphere.material, diffuse=(0.2, 0.4, 0.9, 0.5))
    sphere = replace(sphere, material=m, blend=True, depth_mask=depth_mask,
                     blend_src="src_alpha", blend_dst="one_minus_src_alpha")  # fmt: skip
    return replace(s, objects=(floor, sphere), output=replace(s.output, antialias=antialias))


def _near_an_edge(covered: np.ndarray, reach: int = 1) -> np.ndarray:
    """Pixels within ``reach`` pixels of a change of ``covered``."""
    padded = np.pad(covered, reach, mode="edge")
    h, w = covered.shape
    windows = [
        padded[dy : dy + h, dx : dx + w]
        for dy in range(2 * reach + 1)
        for dx in range(2 * reach + 1)
    ]
    return np.any(windows, axis=0) & ~np.all(windows, axis=0)


def test_the_post_filter_smooths_blended_edges_it_finds_in_depth(renderer):
    """The post filter works on the blended image and finds its edges in the
    depth buffer: the silhouette of a translucent sphere that writes no depth is
    left as drawn, that of one that writes depth is smoothed (away from the
    floor's own edges, which are smoothed either way)."""

    def changed(scene: Scene) -> np.ndarray:
        filtered = renderer.render(scene).color
        plain = renderer.render(replace(scene, output=replace(scene.output, antialias="none")))
        return (filtered != plain.color).any(axis=2)

    no_depth = _translucent_over_floor(False, "post")
    floor, sphere = no_depth.objects
    floor_covers = renderer.render(replace(no_depth, objects=(floor,))).depth < 1.0
    opaque = replace(sphere, blend=False, depth_mask=True)
    sphere_covers = renderer.render(replace(no_depth, objects=(opaque,))).depth < 1.0
    silhouette = _near_an_edge(sphere_covers) & ~_near_an_edge(floor_covers, 2)
    assert silhouette.sum() > 40
    assert changed(no_depth).any()  # the floor's edges
    assert not (changed(no_depth) & silhouette).any()
    assert (changed(_translucent_over_floor(True, "post")) & silhouette).sum() > 20


def test_msaa_blends_every_sample(renderer, oracle):
    """With 4 samples each sample blends with what it holds and the resolve takes
    the mean: the same image as Mesa's, and along the translucent silhouette
    values between the two single-sampled ones."""
    scene = _translucent_over_floor(False, "none")
    msaa = replace(scene, output=replace(scene.output, samples=4))
    ours = renderer.render(msaa)
    mesa = oracle.render(msaa)
    d = np.abs(ours.color.astype(int) - mesa.color.astype(int))
    assert d.max() <= 1
    single = renderer.render(scene).color.astype(int)
    assert (np.abs(ours.color.astype(int) - single).max(axis=2) > 8).sum() > 20


# ------------------------------------------------- compare's notes on them


def test_blending_is_noted_where_llvmpipe_rounds_in_fixed_point():
    scene = load_scene(
        Path(__file__).resolve().parent.parent / "scenes" / "translucent_sphere.toml"
    )
    (d,) = find_departures(scene)
    assert d.name == "blending in 8-bit fixed point" and d.mesa_departs
    assert d.keys == tuple(
        f'objects[2].{k} = "{v}"'
        for k, v in (
            ("blend_src_rgb", "src_alpha"),
            ("blend_dst_rgb", "one_minus_src_alpha"),
            ("blend_src_alpha", "src_alpha"),
            ("blend_dst_alpha", "one_minus_src_alpha"),
        )
    )
    assert "constant color" not in d.what
    constant = find_departures(CONFIGS["blend source constant_color"])[0]
    assert "converts the constant color to 8 bits" in constant.what
    # no product to round: GL_MIN and GL_MAX take no factors, zero and one are exact
    for name in ("blend equation min", "blend equation max"):
        assert find_departures(CONFIGS[name]) == ()
    ones = CONFIGS["blend equation add"]
    assert [k for d in find_departures(ones) for k in d.keys] == [
        'objects[1].blend_src_rgb = "src_alpha"',
        'objects[1].blend_src_alpha = "src_alpha"',
    ]  # its destination factor is "one"


def test_fixed_point_blending_within_the_noted_bounds():
    """reference.blend as llvmpipe computes it against the specification's
    floating point, on random 8-bit colors: at most 1 LSB apart, 2 where the
    constant color enters (the numbers the note gives)."""
    rng = np.random.default_rng(7)
    s = rng.random((4000, 4))
    d = np.rint(rng.random((4000, 4)) * 255.0) / 255.0
    worst = {}
    for factor in BLEND_FACTORS:
        dst = "dst_color" if factor == "src_alpha_saturate" else "one_minus_src_alpha"
        obj = Object(primitive=BOX, blend=True, blend_src=factor, blend_dst=dst,
                     blend_color=(0.3, 0.71, 0.5, 0.25))  # fmt: skip
        fixed = blend(obj, s, d) * 255.0
        exact = blend(obj, s, d, fixed_point=False) * 255.0
        worst[factor] = np.abs(np.rint(fixed) - np.rint(exact)).max()
    constant = {f for f in BLEND_FACTORS if "constant" in f}
    assert max(v for f, v in worst.items() if f not in constant) <= 1
    assert max(worst[f] for f in constant) <= 2 and max(worst.values()) >= 1


def test_an_alpha_halfway_between_two_8_bit_values_is_a_knife_edge():
    def scene(alpha: float, func: str = "gequal") -> Scene:
        obj = Object(primitive=BOX, lighting=False, color=(1, 1, 1, alpha), alpha_test=True,
                     alpha_func=func, alpha_ref=0.5)  # fmt: skip
        return Scene(objects=(obj,), output=Output(size=(8, 8)))

    (d,) = find_departures(scene(0.5))
    assert not d.mesa_departs
    assert d.keys == ('objects[0].alpha_func = "gequal" with alpha 0.5 (127.5 of 255)',)
    assert find_departures(scene(0.6)) == ()
    assert find_departures(scene(0.5, "always")) == ()
