"""Fuzzing, bounded in time: random scene files into the loader give a valid
scene or a SceneError (never another exception); random valid scenes render
without exceptions and without NaN or Inf in the float target. Hostile input
(integers beyond int64 and float64, nesting 700 deep, strings of thousands of
characters, keys in any script) gives a scene or a one-line SceneError."""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.loader import load_scene, parse_scene
from glsl_fixedfunc.model.scene import Scene

# derandomize: CI sees the same examples every run (a clean clone has no
# example database); run with --hypothesis-seed=random to explore further
FAST = settings(
    max_examples=150,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

# ---------------------------------------------------------------- anything at all

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-10, 300),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=12,
)
KEYS = ["format", "output", "camera", "light_model", "fog", "lights", "materials", "objects"]
OBJECT_KEYS = [
    "primitive", "mesh", "material", "shading", "normals", "normalize", "lights", "lighting",
    "color", "color_material", "front_face", "cull", "transform", "matrix", "back_material",
]  # fmt: skip
near_scenes = st.fixed_dictionaries(
    {},
    optional={
        **{k: values for k in KEYS},
        "objects": st.lists(
            st.dictionaries(st.sampled_from(OBJECT_KEYS), values, max_size=5), max_size=3
        ),
    },
)


@FAST
@given(data=near_scenes)
def test_loader_gives_a_scene_or_a_scene_error(data, tmp_path_factory):
    try:
        scene = parse_scene(data, source="fuzz.toml")
    except SceneError as e:
        text = str(e)
        assert text.startswith("fuzz.toml: ") and "expected" in text
        return
    assert isinstance(scene, Scene)


@FAST
@given(text=st.text(max_size=200))
def test_loader_survives_any_text(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "scene.toml"
    path.write_text(text, encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        assert str(e).startswith(str(path))


@FAST
@given(data=near_scenes)
def test_json_loader_gives_a_scene_or_a_scene_error(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "scene.json"
    path.write_text(json.dumps(data, allow_nan=True), encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        assert str(e).startswith(str(path))


# ---------------------------------------------------------------- valid scenes

unit = st.floats(0.0, 1.0)
color = st.tuples(unit, unit, unit, unit).map(list)
coord = st.floats(-4.0, 4.0)


@st.composite
def lights(draw):
    kind = draw(st.sampled_from(["directional", "point", "spot"]))
    w = 0.0 if kind == "directional" else draw(st.sampled_from([1.0, 0.5, 2.0]))
    light = {
        "position": [draw(coord), draw(coord), draw(coord), w],
        "diffuse": draw(color),
        "specular": draw(color),
        "ambient": draw(color),
        "space": draw(st.sampled_from(["world", "eye"])),
    }
    if kind == "spot":
        light["spot_direction"] = [draw(coord), draw(coord), draw(coord)]
        light["spot_cutoff"] = draw(st.one_of(st.floats(0.0, 90.0), st.just(180.0)))
        light["spot_exponent"] = draw(st.floats(0.0, 128.0))
    if kind != "directional" and draw(st.booleans()):
        light["constant_attenuation"] = draw(st.floats(0.01, 2.0))
        light["linear_attenuation"] = draw(st.floats(0.0, 2.0))
        light["quadratic_attenuation"] = draw(st.floats(0.0, 2.0))
    return light


primitives = st.one_of(
    st.builds(lambda s: {"kind": "icosphere", "subdivisions": s}, st.integers(0, 2)),
    st.builds(lambda s: {"kind": "plane", "subdivisions": s, "size": 2.0}, st.integers(1, 4)),
    st.just({"kind": "box"}),
    st.just({"kind": "torus", "major_segments": 12, "minor_segments": 8}),
    st.just({"kind": "cylinder", "segments": 10}),
)


@st.composite
def valid_scenes(draw):
    objects = []
    for _ in range(draw(st.integers(1, 3))):
        obj = {
            "primitive": draw(primitives),
            "material": {
                "emission": draw(color),
                "ambient": draw(color),
                "diffuse": draw(color),
                "specular": draw(color),
                "shininess": draw(st.floats(0.0, 128.0)),
            },
            "shading": draw(st.sampled_from(["flat", "gouraud", "phong"])),
            "normalize": draw(st.sampled_from(["none", "normalize", "rescale"])),
            "color_material": draw(
                st.sampled_from(
                    ["none", "ambient_and_diffuse", "ambient", "diffuse", "specular", "emission"]
                )
            ),
            "lighting": draw(st.booleans()),
            "cull": draw(st.sampled_from(["none", "back", "front"])),
            "transform": [
                {"translate": [draw(coord), draw(coord), draw(coord)]},
                {"rotate": [draw(st.floats(-180, 180)), 0.3, 1.0, 0.2]},
                {"scale": [draw(st.floats(0.05, 3.0)) for _ in range(3)]},
            ],
        }
        objects.append(obj)
    scene = {
        "output": {"size": [24, 20]},
        "light_model": {
            "ambient": draw(color),
            "local_viewer": draw(st.booleans()),
            "two_side": draw(st.booleans()),
            "color_control": draw(st.sampled_from(["single_color", "separate_specular_color"])),
        },
        "lights": draw(st.lists(lights(), max_size=8)),
        "objects": objects,
        "camera": {"eye": [0.0, 0.5, 6.0]},
    }
    if draw(st.booleans()):
        mode = draw(st.sampled_from(["linear", "exp", "exp2"]))
        start = draw(st.floats(0.0, 10.0))
        scene["fog"] = {
            "mode": mode,
            "density": draw(st.floats(0.0, 2.0)),
            "start": start,
            "end": start + draw(st.floats(0.0, 10.0)),
            "color": draw(color),
        }
    return scene


@settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=valid_scenes())
def test_valid_scenes_render_without_nan(data, renderer):
    scene = parse_scene(data, source="fuzz.toml")
    image = renderer.render(scene, float_color=True)
    assert image.color.shape == (20, 24, 4)
    assert np.isfinite(image.float_color).all()
    assert np.isfinite(image.depth).all()
    assert ((0.0 <= image.float_color) & (image.float_color <= 1.0)).all()
    assert not math.isnan(float(image.depth.min()))


# ---------------------------------------------------------------- hostile input

HOSTILE = settings(
    max_examples=80,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

# beyond int64 and float64, strings far longer than any value, keys in any script
huge_ints = st.integers(min_value=-(10**450), max_value=10**450)
long_strings = st.text(min_size=100, max_size=5_000)
unicode_keys = st.text(st.characters(codec="utf-8"), max_size=30)
hostile_scalars = st.one_of(
    scalars,
    huge_ints,
    long_strings,
    st.sampled_from([1e308, -1e308, 3.5e38, -3.5e38, 2**64, -(2**63) - 1, 5e-324]),
)
hostile_values = st.recursive(
    hostile_scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5),
        st.dictionaries(
            st.one_of(st.sampled_from(KEYS + OBJECT_KEYS), unicode_keys), inner, max_size=4
        ),
    ),
    max_leaves=16,
)
hostile_scenes = st.fixed_dictionaries(
    {},
    optional={
        **{k: hostile_values for k in KEYS},
        "objects": st.lists(
            st.dictionaries(
                st.one_of(st.sampled_from(OBJECT_KEYS), unicode_keys), hostile_values, max_size=5
            ),
            max_size=3,
        ),
    },
)


def _one_line(e: SceneError, source: str) -> None:
    text = str(e)
    assert text.startswith(f"{source}: ")
    assert "\n" not in text and len(text) < 2_000, text[:300]


@HOSTILE
@given(data=hostile_scenes)
def test_hostile_values_give_a_scene_or_a_one_line_scene_error(data):
    try:
        scene = parse_scene(data, source="fuzz.toml")
    except SceneError as e:
        _one_line(e, "fuzz.toml")
        return
    assert isinstance(scene, Scene)


@HOSTILE
@given(data=hostile_scenes)
def test_hostile_json_files(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "scene.json"
    path.write_text(json.dumps(data, allow_nan=True), encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        _one_line(e, str(path))


@st.composite
def deep_nesting(draw):
    """A list or table nested up to 700 deep, at a key where any value may go."""
    depth = draw(st.integers(1, 700))
    where = draw(st.sampled_from(["x", "objects", "lights", "camera", "materials"]))
    opener, closer = draw(st.sampled_from([("[", "]"), ("{", "}")]))
    return where, depth, opener, closer


@HOSTILE
@given(spec=deep_nesting(), fmt=st.sampled_from(["json", "toml"]))
def test_deep_nesting_in_files(spec, fmt, tmp_path_factory):
    where, depth, opener, closer = spec
    path = tmp_path_factory.mktemp("fuzz") / f"scene.{fmt}"
    if fmt == "json":
        inner = '{"a": ' * depth + "1" + "}" * depth if opener == "{" else "[" * depth + "]" * depth
        path.write_text(f'{{"{where}": {inner}}}', encoding="utf-8")
    else:
        inner = (
            "{ a = " * depth + "1" + " }" * depth if opener == "{" else "[" * depth + "]" * depth
        )
        path.write_text(f"{where} = {inner}\n", encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        _one_line(e, str(path))


NUMBER_KEYS = [
    ("camera", "far"), ("camera", "near"), ("camera", "fovy"), ("output", "samples"),
    ("fog", "density"), ("fog", "start"), ("light_model", "ambient"),
]  # fmt: skip


@HOSTILE
@given(key=st.sampled_from(NUMBER_KEYS), n=huge_ints, as_list=st.booleans())
def test_huge_integers_in_toml(key, n, as_list, tmp_path_factory):
    section, name = key
    value = f"[{n}, 0, 0, 1]" if as_list or name == "ambient" else str(n)
    path = tmp_path_factory.mktemp("fuzz") / "scene.toml"
    path.write_text(f"[{section}]\n{name} = {value}\n", encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        _one_line(e, str(path))
