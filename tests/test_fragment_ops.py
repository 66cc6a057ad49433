"""The per-fragment operations of OpenGL 2.1 chapter 4 per object: alpha test,
depth state, blending and the color mask. The scene model and the scene file
(defaults, the glBlendFunc / glBlendEquation shorthands, every error message)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from glsl_fixedfunc.errors import SceneError, UnknownKeyError
from glsl_fixedfunc.model.loader import parse_scene
from glsl_fixedfunc.model.scene import (
    BLEND_EQUATIONS,
    BLEND_FACTORS,
    COMPARE_FUNCS,
    Object,
    Primitive,
)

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
