"""The scene file loader: every key of docs/SCENE_FORMAT.md and every error message."""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path
from types import EllipsisType

import numpy as np
import pytest

from glsl_fixedfunc.errors import MeshError, SceneError, SceneFileError, UnknownKeyError
from glsl_fixedfunc.model.loader import load_scene, parse_scene
from glsl_fixedfunc.model.scene import (
    BLACK,
    IDENTITY,
    WHITE,
    Camera,
    Fog,
    Light,
    LightModel,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
)
from glsl_fixedfunc.model.transforms import rotate, scale, translate

OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
BOX = '[[objects]]\nprimitive = { kind = "box" }\n'


def write(directory: Path, text: str | bytes, name: str = "scene.toml") -> str:
    """Write a scene file (and its meshes/tri.obj) and return its path as a string."""
    (directory / "meshes").mkdir(exist_ok=True)
    (directory / "meshes" / "tri.obj").write_text(OBJ)
    path = directory / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return str(path)


def load_text(directory: Path, text: str, name: str = "scene.toml") -> Scene:
    return load_scene(write(directory, text, name))


# --------------------------------------------------------------------------
# Every key, parsed to the model value
# --------------------------------------------------------------------------

FULL = """
format = 1
shading = "flat"

[output]
size = [320, 240]
background = [0.1, 0.2, 0.3]
samples = 4

[camera]
eye = [1.0, 2.0, 5.0]
target = [0.0, 0.5, 0.0]
up = [0.0, 0.0, 1.0]
projection = "ortho"
fovy = 30.0
ortho = [-2.0, 2.0, -1.5, 1.5]
near = -1.0
far = 10.0

[light_model]
ambient = [0.1, 0.1, 0.1, 1.0]
local_viewer = true
two_side = true
color_control = "separate_specular_color"

[fog]
mode = "linear"
color = [0.5, 0.5, 0.5, 1.0]
density = 0.5
start = 1.0
end = 20.0

[[lights]]
enabled = false
space = "eye"
position = [1.0, 2.0, 3.0, 1.0]
ambient = [0.1, 0.0, 0.0]
diffuse = [0.9, 0.8, 0.7, 1.0]
specular = [0.5, 0.5, 0.5, 0.5]
spot_direction = [0.0, -1.0, 0.0]
spot_exponent = 10
spot_cutoff = 45.0
constant_attenuation = 0.5
linear_attenuation = 0.25
quadratic_attenuation = 0.125

[[lights]]
position = [0, 0, 1, 0]

[materials.gold]
emission = [0.0, 0.0, 0.1, 1.0]
ambient = [0.25, 0.20, 0.07, 1.0]
diffuse = [0.75, 0.61, 0.23, 1.0]
specular = [0.63, 0.56, 0.37, 1.0]
shininess = 51.2

[materials.red]
diffuse = [1, 0, 0]

[[objects]]
mesh = "meshes/tri.obj"
material = "gold"
back_material = "red"
shading = "phong"
normals = "mesh"
normalize = "rescale"
lights = [1, 0]
lighting = false
color = [0.2, 0.4, 0.6, 0.8]
color_material = "ambient_and_diffuse"
front_face = "cw"
cull = "back"
matrix = [[1, 0, 0, 5], [0, 2, 0, 6], [0, 0, 3, 7], [0, 0, 0, 1]]

[[objects]]
primitive = { kind = "torus", major_radius = 2.0, minor_radius = 0.5, major_segments = 16 }
material = { diffuse = [0, 1, 0], shininess = 5 }
transform = [{ translate = [1, 2, 3] }, { scale = [2, 2, 2] }]
"""


def test_every_key_is_parsed(tmp_path: Path) -> None:
    path = write(tmp_path, FULL)
    scene = load_scene(path)
    assert scene.source == path
    assert scene.shading == "flat"
    assert scene.output == Output(size=(320, 240), background=(0.1, 0.2, 0.3, 1.0), samples=4)
    assert scene.camera == Camera(
        eye=(1.0, 2.0, 5.0),
        target=(0.0, 0.5, 0.0),
        up=(0.0, 0.0, 1.0),
        projection="ortho",
        fovy=30.0,
        ortho=(-2.0, 2.0, -1.5, 1.5),
        near=-1.0,
        far=10.0,
    )
    assert scene.light_model == LightModel(
        ambient=(0.1, 0.1, 0.1, 1.0),
        local_viewer=True,
        two_side=True,
        color_control="separate_specular_color",
    )
    assert scene.fog == Fog(
        mode="linear", color=(0.5, 0.5, 0.5, 1.0), density=0.5, start=1.0, end=20.0
    )

    assert len(scene.lights) == 2
    l0, l1 = scene.lights
    assert l0 == Light(
        enabled=False,
        space="eye",
        position=(1.0, 2.0, 3.0, 1.0),
        ambient=(0.1, 0.0, 0.0, 1.0),
        diffuse=(0.9, 0.8, 0.7, 1.0),
        specular=(0.5, 0.5, 0.5, 0.5),
        spot_direction=(0.0, -1.0, 0.0),
        spot_exponent=10.0,
        spot_cutoff=45.0,
        constant_attenuation=0.5,
        linear_attenuation=0.25,
        quadratic_attenuation=0.125,
    )
    # Light 1 gives only a position: OpenGL's defaults for GL_LIGHT1, black diffuse/specular.
    assert l1 == Light(diffuse=BLACK, specular=BLACK)

    gold = Material(
        emission=(0.0, 0.0, 0.1, 1.0),
        ambient=(0.25, 0.20, 0.07, 1.0),
        diffuse=(0.75, 0.61, 0.23, 1.0),
        specular=(0.63, 0.56, 0.37, 1.0),
        shininess=51.2,
    )
    red = Material(diffuse=(1.0, 0.0, 0.0, 1.0))
    mesh_obj, prim_obj = scene.objects
    assert mesh_obj == Object(
        mesh=str(tmp_path / "meshes" / "tri.obj"),
        material=gold,
        back_material=red,
        shading="phong",
        normals="mesh",
        normalize="rescale",
        lights=(1, 0),
        lighting=False,
        color=(0.2, 0.4, 0.6, 0.8),
        color_material="ambient_and_diffuse",
        front_face="cw",
        cull="back",
        matrix=((1.0, 0.0, 0.0, 5.0), (0.0, 2.0, 0.0, 6.0), (0.0, 0.0, 3.0, 7.0), IDENTITY[3]),
    )
    assert prim_obj.primitive == Primitive(
        "torus",
        (("major_radius", 2.0), ("minor_radius", 0.5), ("major_segments", 16)),
    )
    assert prim_obj.primitive.get("minor_segments") == 32  # the default, filled in
    assert prim_obj.mesh is None
    assert prim_obj.material == Material(diffuse=(0.0, 1.0, 0.0, 1.0), shininess=5.0)
    assert prim_obj.back_material is None and prim_obj.back == prim_obj.material
    assert prim_obj.shading is None and prim_obj.normals is None and prim_obj.lights is None
    assert prim_obj.matrix == (
        (2.0, 0.0, 0.0, 1.0),
        (0.0, 2.0, 0.0, 2.0),
        (0.0, 0.0, 2.0, 3.0),
        (0.0, 0.0, 0.0, 1.0),
    )


def test_model_values_are_plain_floats_and_tuples(tmp_path: Path) -> None:
    scene = load_text(tmp_path, FULL)
    obj = scene.objects[1]
    assert type(obj.matrix) is tuple and all(type(r) is tuple for r in obj.matrix)
    assert all(type(x) is float for r in obj.matrix for x in r)
    assert type(scene.lights[0].spot_exponent) is float
    assert type(scene.lights[0].position) is tuple


def test_toml_and_json_give_equal_scenes(tmp_path: Path) -> None:
    toml_path = write(tmp_path, FULL)
    json_path = write(tmp_path, json.dumps(tomllib.loads(FULL), indent=2), "scene.json")
    from_toml, from_json = load_scene(toml_path), load_scene(json_path)
    assert from_toml == from_json
    assert from_json.source == json_path  # not part of equality


def test_handwritten_json(tmp_path: Path) -> None:
    text = """{
      "format": 1,
      "lights": [{"position": [0, 1, 0, 0]}, {"diffuse": [1, 0, 0]}],
      "materials": {"m": {"shininess": 10}},
      "objects": [{"primitive": {"kind": "icosphere", "radius": 2}, "material": "m"}]
    }"""
    scene = load_text(tmp_path, text, "scene.json")
    assert scene.lights[0] == Light(position=(0.0, 1.0, 0.0, 0.0), diffuse=WHITE, specular=WHITE)
    assert scene.lights[1].diffuse == (1.0, 0.0, 0.0, 1.0) and scene.lights[1].specular == BLACK
    assert scene.objects[0].material == Material(shininess=10.0)
    assert scene.objects[0].primitive == Primitive.make("icosphere", radius=2.0, subdivisions=3)


def test_json_extension_is_case_insensitive_and_toml_is_the_rest(tmp_path: Path) -> None:
    assert load_text(tmp_path, '{"shading": "phong"}', "SCENE.JSON").shading == "phong"
    assert load_text(tmp_path, 'shading = "phong"', "scene.txt").shading == "phong"


def test_path_objects_are_accepted(tmp_path: Path) -> None:
    path = Path(write(tmp_path, 'shading = "flat"'))
    scene = load_scene(path)
    assert scene.shading == "flat" and scene.source == str(path)


# --------------------------------------------------------------------------
# Defaults: OpenGL 2.1 tables 2.10 and 2.11
# --------------------------------------------------------------------------


def test_empty_file_is_the_default_scene(tmp_path: Path) -> None:
    scene = load_text(tmp_path, "")
    assert scene == Scene()
    assert scene.objects == ()
    assert scene.fog is None
    assert scene.shading == "gouraud"
    # As in OpenGL, no light is on unless the scene gives one (table 2.10: GL_LIGHTi
    # disabled). A light given with no keys is GL_LIGHT0's default state, enabled:
    # white diffuse and specular, directional along +z.
    assert scene.lights == ()
    light = load_text(tmp_path, "[[lights]]\n").lights[0]
    assert light.enabled and light.diffuse == WHITE and light.specular == WHITE
    assert light.ambient == (0.0, 0.0, 0.0, 1.0)
    assert light.position == (0.0, 0.0, 1.0, 0.0)
    assert light.spot_direction == (0.0, 0.0, -1.0)
    assert light.spot_exponent == 0.0 and light.spot_cutoff == 180.0
    assert (
        light.constant_attenuation,
        light.linear_attenuation,
        light.quadratic_attenuation,
    ) == (1.0, 0.0, 0.0)
    assert scene.light_model.ambient == (0.2, 0.2, 0.2, 1.0)
    assert not scene.light_model.local_viewer and not scene.light_model.two_side
    assert scene.light_model.color_control == "single_color"
    cam = scene.camera
    assert (cam.eye, cam.target, cam.up) == ((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    assert (cam.projection, cam.fovy, cam.near, cam.far) == ("perspective", 45.0, 0.1, 100.0)
    assert cam.ortho == (-1.0, 1.0, -1.0, 1.0)
    assert scene.output == Output(size=(512, 512), background=(0.0, 0.0, 0.0, 1.0), samples=0)


def test_light_defaults_per_index(tmp_path: Path) -> None:
    scene = load_text(tmp_path, "[[lights]]\n[[lights]]\n[[lights]]\nspecular = [0, 1, 0]\n")
    l0, l1, l2 = scene.lights
    assert (l0.diffuse, l0.specular) == (WHITE, WHITE)
    assert (l1.diffuse, l1.specular) == (BLACK, BLACK)
    assert (l2.diffuse, l2.specular) == (BLACK, (0.0, 1.0, 0.0, 1.0))
    assert l0.ambient == l1.ambient == (0.0, 0.0, 0.0, 1.0)


def test_empty_lights_list_means_no_lights(tmp_path: Path) -> None:
    assert load_text(tmp_path, "lights = []").lights == ()
    assert load_text(tmp_path, '{"lights": []}', "scene.json").lights == ()


def test_eight_lights_are_allowed(tmp_path: Path) -> None:
    assert len(load_text(tmp_path, "[[lights]]\n" * 8).lights) == 8


def test_material_and_fog_defaults(tmp_path: Path) -> None:
    scene = load_text(tmp_path, '[fog]\n[materials.plain]\n[[objects]]\nprimitive = {kind = "box"}')
    assert scene.fog == Fog()
    assert (scene.fog.mode, scene.fog.density, scene.fog.start, scene.fog.end) == (
        "exp",
        1.0,
        0.0,
        1.0,
    )
    assert scene.fog.color == (0.0, 0.0, 0.0, 0.0)
    obj = scene.objects[0]
    assert obj.material == Material()
    m = obj.material
    assert m.ambient == (0.2, 0.2, 0.2, 1.0) and m.diffuse == (0.8, 0.8, 0.8, 1.0)
    assert m.specular == (0.0, 0.0, 0.0, 1.0) and m.emission == (0.0, 0.0, 0.0, 1.0)
    assert m.shininess == 0.0
    assert obj.back_material is None
    assert obj.matrix == IDENTITY
    assert obj == Object(primitive=Primitive("box"))


def test_named_material_is_shared_and_unused_ones_are_still_checked(tmp_path: Path) -> None:
    text = """
    [materials.shiny]
    specular = [1, 1, 1]
    shininess = 128
    [materials.unused]
    shininess = 0
    [[objects]]
    primitive = { kind = "box" }
    material = "shiny"
    back_material = { emission = [0.5, 0, 0] }
    [[objects]]
    primitive = { kind = "box" }
    back_material = "shiny"
    """
    a, b = load_text(tmp_path, text).objects
    shiny = Material(specular=WHITE, shininess=128.0)
    assert a.material == shiny and a.back_material == Material(emission=(0.5, 0.0, 0.0, 1.0))
    assert b.material == Material() and b.back_material == shiny


def test_object_shading_and_normals_stay_unset(tmp_path: Path) -> None:
    scene = load_text(tmp_path, 'shading = "phong"\n[[objects]]\nprimitive = { kind = "box" }\n')
    obj = scene.objects[0]
    assert scene.shading == "phong"
    assert obj.shading is None and obj.normals is None
    assert obj.shading_mode(scene.shading) == "phong"


@pytest.mark.parametrize(
    ("table", "params"),
    [
        (
            '{ kind = "icosphere", subdivisions = 2, radius = 0.5 }',
            {"subdivisions": 2, "radius": 0.5},
        ),
        (
            '{ kind = "uv_sphere", rings = 8, segments = 12, radius = 2 }',
            {"rings": 8, "segments": 12, "radius": 2.0},
        ),
        ('{ kind = "box", extents = [1, 2, 3] }', {"extents": (1.0, 2.0, 3.0)}),
        (
            '{ kind = "torus", major_radius = 3, minor_radius = 1, major_segments = 5, '
            "minor_segments = 6 }",
            {"major_radius": 3.0, "minor_radius": 1.0, "major_segments": 5, "minor_segments": 6},
        ),
        (
            '{ kind = "cylinder", radius = 0.5, height = 2, segments = 7 }',
            {"radius": 0.5, "height": 2.0, "segments": 7},
        ),
        ('{ kind = "plane", size = 4, subdivisions = 3 }', {"size": 4.0, "subdivisions": 3}),
        ('{ kind = "plane" }', {"size": 2.0, "subdivisions": 1}),
    ],
)
def test_primitive_kinds(tmp_path: Path, table: str, params: dict) -> None:
    obj = load_text(tmp_path, f"[[objects]]\nprimitive = {table}\n").objects[0]
    assert dict(obj.primitive.params) == params


# --------------------------------------------------------------------------
# Transforms
# --------------------------------------------------------------------------


def transform_of(directory: Path, steps: str) -> np.ndarray:
    text = f'[[objects]]\nprimitive = {{ kind = "box" }}\ntransform = [{steps}]\n'
    return np.array(load_text(directory, text).objects[0].matrix)


def test_translate_then_scale(tmp_path: Path) -> None:
    m = transform_of(tmp_path, "{ translate = [1, 0, 0] }, { scale = [2, 3, 4] }")
    # glTranslate then glScale: points are scaled first, then translated.
    expected = np.array([[2.0, 0, 0, 1], [0, 3, 0, 0], [0, 0, 4, 0], [0, 0, 0, 1]])
    assert np.array_equal(m, expected)
    assert np.array_equal(m @ [1.0, 1.0, 1.0, 1.0], [3.0, 3.0, 4.0, 1.0])


def test_scale_then_translate(tmp_path: Path) -> None:
    m = transform_of(tmp_path, "{ scale = [2, 3, 4] }, { translate = [1, 0, 0] }")
    assert np.array_equal(m @ [1.0, 1.0, 1.0, 1.0], [4.0, 3.0, 4.0, 1.0])


def test_translate_rotate_scale(tmp_path: Path) -> None:
    m = transform_of(
        tmp_path, "{ translate = [1, 2, 3] }, { rotate = [90, 0, 0, 5] }, { scale = [2, 2, 2] }"
    )
    # M = T * R * S, with R a quarter turn counter-clockwise about +z (axis normalized).
    expected = np.array([[0.0, -2, 0, 1], [2, 0, 0, 2], [0, 0, 2, 3], [0, 0, 0, 1]])
    assert np.allclose(m, expected, atol=1e-15)
    assert np.allclose(m @ [1.0, 0.0, 0.0, 1.0], [1.0, 4.0, 3.0, 1.0], atol=1e-15)
    assert np.array_equal(m, translate(1, 2, 3) @ rotate(90, 0, 0, 5) @ scale(2, 2, 2))


def test_empty_transform_and_matrix(tmp_path: Path) -> None:
    assert np.array_equal(transform_of(tmp_path, ""), np.eye(4))
    text = BOX + "matrix = [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"
    assert load_text(tmp_path, text).objects[0].matrix[0] == (0.0, 1.0, 0.0, 0.0)


# --------------------------------------------------------------------------
# Mesh paths
# --------------------------------------------------------------------------


def test_mesh_path_is_relative_to_the_scene_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    sub = tmp_path / "scenes"
    (sub / "meshes").mkdir(parents=True)
    (sub / "meshes" / "a.obj").write_text(OBJ)
    (tmp_path / "b.obj").write_text(OBJ)
    (sub / "s.toml").write_text(
        '[[objects]]\nmesh = "meshes/a.obj"\n'
        '[[objects]]\nmesh = "../b.obj"\n'
        f"[[objects]]\nmesh = {json.dumps(str(tmp_path / 'b.obj'))}\n"
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    scene = load_scene(os.path.join("..", "scenes", "s.toml"))
    assert scene.source == os.path.join("..", "scenes", "s.toml")
    assert [o.mesh for o in scene.objects] == [
        str(sub / "meshes" / "a.obj"),
        str(tmp_path / "b.obj"),
        str(tmp_path / "b.obj"),
    ]
    assert all(os.path.isabs(o.mesh) for o in scene.objects)


def test_parse_scene_uses_base_dir_or_the_current_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "m.obj").write_text(OBJ)
    data = {"objects": [{"mesh": "m.obj"}]}
    assert parse_scene(data, base_dir=str(tmp_path)).objects[0].mesh == str(tmp_path / "m.obj")
    monkeypatch.chdir(tmp_path)
    scene = parse_scene(data)
    assert scene.objects[0].mesh == str(tmp_path / "m.obj")
    assert scene.source is None


def test_parse_scene_messages(tmp_path: Path) -> None:
    with pytest.raises(SceneError) as info:
        parse_scene({"camera": {"fovy": 0}})
    assert str(info.value) == "camera.fovy: expected a number in (0, 180), got 0"
    with pytest.raises(SceneError) as info:
        parse_scene({"camera": {"fovy": 0}}, source="given.toml")
    assert str(info.value) == "given.toml: camera.fovy: expected a number in (0, 180), got 0"
    assert info.value.file == "given.toml" and info.value.key == "camera.fovy"
    data = {"lights": [{"spot_cutoff": 90}]}
    parse_scene(data)
    assert data == {"lights": [{"spot_cutoff": 90}]}  # the input is not modified


# --------------------------------------------------------------------------
# Errors: exact messages
# --------------------------------------------------------------------------

TOP = (
    "format, output, camera, light_model, fog, lights, clip_planes, materials, objects, "
    "shading, error_budget"
)
LIGHT = (
    "enabled, space, position, ambient, diffuse, specular, spot_direction, spot_exponent, "
    "spot_cutoff, constant_attenuation, linear_attenuation, quadratic_attenuation"
)
MATERIAL = "emission, ambient, diffuse, specular, shininess"
OBJECT = (
    "mesh, primitive, material, back_material, shading, normals, normalize, lights, lighting, "
    "color, color_material, vertex_colors, textures, front_face, cull, error_budget, "
    "draw, normal, line_width, line_smooth, line_stipple, point_size, point_smooth, "
    "polygon_mode_front, polygon_mode_back, polygon_offset_factor, polygon_offset_units, "
    "polygon_offset_fill, polygon_offset_line, polygon_offset_point, "
    "alpha_test, alpha_func, alpha_ref, blend, blend_src_rgb, blend_dst_rgb, blend_src_alpha, "
    "blend_dst_alpha, blend_equation_rgb, blend_equation_alpha, blend_color, depth_test, "
    "depth_func, depth_mask, color_mask, clip_planes, texture, blend_src, blend_dst, "
    "blend_equation, "
    "transform, matrix"
)
KINDS = '"icosphere", "uv_sphere", "box", "torus", "cylinder", "plane"'
SHADINGS = '"flat", "gouraud", "phong", "auto"'
MISSING_FILE = None
DIRECTORY = ...


def case(
    id_: str,
    text: str | bytes | EllipsisType | None,
    message: str,
    *,
    name: str = "scene.toml",
    error: type[SceneError] = SceneError,
) -> object:
    """One bad scene file: its name, content (None: missing; ...: a directory) and message."""
    return pytest.param(name, text, message, error, id=id_)


ERRORS = [
    # unknown keys, at every level
    case(
        "unknown-top",
        "colour = 1",
        f"colour: expected a key of the top level: {TOP}, got 'colour'",
        error=UnknownKeyError,
    ),
    case(
        "unknown-light",
        "[[lights]]\n[[lights]]\ncolour = [1, 1, 1]",
        f"lights[1].colour: expected a key of lights[1]: {LIGHT}, got 'colour'",
        error=UnknownKeyError,
    ),
    case(
        "typo-light",
        "[[lights]]\ndifuse = [1, 1, 1]",
        "lights[0].difuse: unknown key; did you mean 'diffuse'?",
        error=UnknownKeyError,
    ),
    case(
        "unknown-camera",
        "[camera]\nfov = 30",
        "camera.fov: unknown key; did you mean 'fovy'?",
        error=UnknownKeyError,
    ),
    case(
        "unknown-output",
        "[output]\nwidth = 30",
        "output.width: expected a key of output: size, background, samples, antialias, "
        "show_lights, instance, normal, normal_space, phong, got 'width'",
        error=UnknownKeyError,
    ),
    case(
        "unknown-light-model",
        "[light_model]\ntwo_sided = true",
        "light_model.two_sided: unknown key; did you mean 'two_side'?",
        error=UnknownKeyError,
    ),
    case(
        "unknown-fog",
        "[fog]\nfar = 3",
        "fog.far: expected a key of fog: mode, color, density, start, end, got 'far'",
        error=UnknownKeyError,
    ),
    case(
        "unknown-material",
        "[materials.gold]\nshine = 3",
        "materials.gold.shine: unknown key; did you mean 'shininess'?",
        error=UnknownKeyError,
    ),
    case(
        "unknown-quoted-material",
        '[materials."my gold"]\nshine = 3',
        "materials.\"my gold\".shine: unknown key; did you mean 'shininess'?",
        error=UnknownKeyError,
    ),
    case(
        "unknown-inline-material",
        BOX + "material = { shine = 3 }",
        "objects[0].material.shine: unknown key; did you mean 'shininess'?",
        error=UnknownKeyError,
    ),
    case(
        "unknown-object",
        BOX + "position = [0, 0, 0]",
        f"objects[0].position: expected a key of objects[0]: {OBJECT}, got 'position'",
        error=UnknownKeyError,
    ),
    case(
        "unknown-transform-step",
        BOX + "transform = [{ translate = [0, 0, 0] }, { spin = [1, 0, 0, 1] }]",
        "objects[0].transform[1].spin: expected a key of objects[0].transform[1]: "
        "translate, rotate, scale, got 'spin'",
        error=UnknownKeyError,
    ),
    case(
        "unknown-primitive-param",
        '[[objects]]\nprimitive = { kind = "icosphere", size = 1 }',
        "objects[0].primitive.size: expected a key of objects[0].primitive: kind, subdivisions, "
        "radius, got 'size'",
        error=UnknownKeyError,
    ),
    case(
        "unknown-primitive-kind",
        '[[objects]]\nprimitive = { kind = "cone" }',
        f"objects[0].primitive.kind: expected one of {KINDS}, got 'cone'",
    ),
    case(
        "missing-primitive-kind",
        "[[objects]]\nprimitive = { radius = 1 }",
        f"objects[0].primitive.kind: expected one of {KINDS}, got nothing",
    ),
    # wrong types
    case(
        "string-for-number", '[camera]\nfovy = "wide"', "camera.fovy: expected a number, got 'wide'"
    ),
    case(
        "bool-for-number",
        "[[lights]]\nspot_exponent = true",
        "lights[0].spot_exponent: expected a number, got true",
    ),
    case(
        "table-for-lights-list",
        "[lights]\nenabled = true",
        "lights: expected a list of tables ([[lights]]), got a table",
    ),
    case(
        "table-for-objects-list",
        '[objects]\nmesh = "a.obj"',
        "objects: expected a list of tables ([[objects]]), got a table",
    ),
    case("number-for-light", "lights = [1]", "lights[0]: expected a table, got 1"),
    case("number-for-camera", "camera = 3", "camera: expected a table, got 3"),
    case("number-for-materials", "materials = 3", "materials: expected a table, got 3"),
    case("number-for-material", "[materials]\ngold = 3", "materials.gold: expected a table, got 3"),
    case(
        "string-for-bool",
        BOX + 'lighting = "yes"',
        "objects[0].lighting: expected true or false, got 'yes'",
    ),
    case(
        "number-for-object-lights",
        BOX + "lights = 0",
        "objects[0].lights: expected a list of light indices, got 0",
    ),
    case(
        "number-for-mesh",
        "[[objects]]\nmesh = 3",
        "objects[0].mesh: expected a path (string), got 3",
    ),
    case(
        "table-for-transform",
        BOX + "transform = { translate = [0, 0, 0] }",
        "objects[0].transform: expected a list of single-key tables such as "
        "{ translate = [x, y, z] }, got a table",
    ),
    case(
        "number-for-transform-step",
        BOX + "transform = [1]",
        "objects[0].transform[0]: expected a table, got 1",
    ),
    case(
        "bad-matrix",
        BOX + "matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]",
        "objects[0].matrix: expected a row-major 4x4 matrix: a list of 4 lists of 4 numbers, "
        "got [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]",
    ),
    case(
        "string-in-matrix",
        BOX + 'matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, "x"], [0, 0, 0, 1]]',
        "objects[0].matrix[2][3]: expected a number, got 'x'",
    ),
    # NaN, Infinity and null
    case(
        "nan-json",
        '{"lights": [{"spot_exponent": NaN}]}',
        "lights[0].spot_exponent: expected a finite number, got nan",
        name="scene.json",
    ),
    case(
        "infinity-json",
        '{"camera": {"eye": [0, 0, Infinity]}}',
        "camera.eye[2]: expected a finite number, got inf",
        name="scene.json",
    ),
    case(
        "nan-json-transform",
        '{"objects": [{"primitive": {"kind": "box"}, "transform": [{"scale": [1, NaN, 1]}]}]}',
        "objects[0].transform[0].scale[1]: expected a finite number, got nan",
        name="scene.json",
    ),
    case("nan-toml", "[fog]\nstart = nan", "fog.start: expected a finite number, got nan"),
    case(
        "null-json",
        '{"fog": {"color": [1, null, 0]}}',
        "fog.color[1]: expected a number, got null",
        name="scene.json",
    ),
    case(
        "null-json-light-color",
        '{"lights": [{"diffuse": null}]}',
        "lights[0].diffuse: expected a color: a list of 3 or 4 numbers, got null",
        name="scene.json",
    ),
    # OpenGL's ranges
    case(
        "shininess-129",
        "[materials.gold]\nshininess = 129",
        "materials.gold.shininess: expected a number in [0, 128], got 129",
    ),
    case(
        "spot-cutoff-95",
        "[[lights]]\n[[lights]]\n[[lights]]\nspot_cutoff = 95",
        "lights[2].spot_cutoff: expected a number in [0, 90] or 180, got 95",
    ),
    case(
        "spot-exponent-129",
        "[[lights]]\nspot_exponent = 129",
        "lights[0].spot_exponent: expected a number in [0, 128], got 129",
    ),
    case(
        "negative-attenuation",
        "[[lights]]\nquadratic_attenuation = -0.1",
        "lights[0].quadratic_attenuation: expected a number >= 0, got -0.1",
    ),
    case(
        "nine-lights",
        "[[lights]]\n" * 9,
        "lights: expected at most 8 lights (GL_MAX_LIGHTS), got 9",
    ),
    case(
        "negative-fog-density", "[fog]\ndensity = -1", "fog.density: expected a number >= 0, got -1"
    ),
    case(
        "bad-fog-mode",
        '[fog]\nmode = "exp3"',
        'fog.mode: expected one of "linear", "exp", "exp2", got \'exp3\'',
    ),
    case("fovy-0", "[camera]\nfovy = 0", "camera.fovy: expected a number in (0, 180), got 0"),
    case(
        "primitive-range",
        '[[objects]]\nprimitive = { kind = "icosphere", subdivisions = 11 }',
        "objects[0].primitive.subdivisions: expected an integer in [0, 10], got 11",
    ),
    # materials
    case(
        "unknown-material-name",
        "[materials.gold]\n[materials.silver]\n" + BOX + 'material = "bronze"',
        'objects[0].material: expected a name from [materials] ("gold", "silver") or an inline '
        "table, got 'bronze'",
    ),
    case(
        "material-name-without-materials",
        BOX + 'back_material = "gold"',
        "objects[0].back_material: expected a name from [materials] (none defined) or an inline "
        "table, got 'gold'",
    ),
    case(
        "number-for-material-ref",
        BOX + "material = 3",
        "objects[0].material: expected a name from [materials] (none defined) or an inline "
        "table, got 3",
    ),
    # geometry
    case(
        "mesh-and-primitive",
        '[[objects]]\nmesh = "meshes/tri.obj"\nprimitive = { kind = "box" }',
        "objects[0]: expected exactly one of `mesh` and `primitive` (both given)",
    ),
    case(
        "neither-mesh-nor-primitive",
        BOX + "[[objects]]\ncolor = [1, 0, 0]",
        "objects[1]: expected exactly one of `mesh` and `primitive` (neither given)",
    ),
    case(
        "missing-mesh-file",
        '[[objects]]\nmesh = "meshes/missing.obj"',
        "objects[0].mesh: expected a readable mesh file, got 'meshes/missing.obj' "
        "({dir}/meshes/missing.obj: no such file)",
        error=MeshError,
    ),
    case(
        "mesh-is-a-directory",
        '[[objects]]\nmesh = "meshes"',
        "objects[0].mesh: expected a readable mesh file, got 'meshes' "
        "({dir}/meshes: not a regular file)",
        error=MeshError,
    ),
    case(
        "matrix-and-transform",
        BOX + "transform = []\nmatrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]",
        "objects[0]: expected at most one of `transform` and `matrix` (both given)",
    ),
    case(
        "zero-rotation-axis",
        BOX + "transform = [{ rotate = [30, 0, 0, 0] }]",
        "objects[0].transform[0].rotate: expected [angle, x, y, z] with a non-zero axis, "
        "got [30, 0, 0, 0]",
    ),
    case(
        "rotate-length",
        BOX + "transform = [{ scale = [1, 1, 1] }, { rotate = [30, 0, 1] }]",
        "objects[0].transform[1].rotate: expected a list of 4 numbers, got [30, 0, 1]",
    ),
    case(
        "two-keys-in-step",
        BOX + "transform = [{ translate = [0, 0, 0], scale = [1, 1, 1] }]",
        "objects[0].transform[0]: expected exactly one of translate, rotate, scale (2 given)",
    ),
    case(
        "empty-step",
        BOX + "transform = [{}]",
        "objects[0].transform[0]: expected exactly one of translate, rotate, scale (0 given)",
    ),
    # colors, light indices, output, shading
    case(
        "bad-color-length",
        "[light_model]\nambient = [0.1, 0.2]",
        "light_model.ambient: expected a color: a list of 3 or 4 numbers, got [0.1, 0.2]",
    ),
    case(
        "bad-object-color-length",
        BOX + "color = [1, 0, 0, 1, 0]",
        "objects[0].color: expected a color: a list of 3 or 4 numbers, got [1, 0, 0, 1, 0]",
    ),
    case(
        "light-index-out-of-range",
        "[[lights]]\n" + BOX + "lights = [0, 3]",
        "objects[0].lights[1]: expected the index of a light in [lights] (0 to 0), got 3",
    ),
    case(
        "light-index-beyond-gl-max",
        BOX + "lights = [8]",
        "objects[0].lights[0]: expected an integer in [0, 7], got 8",
    ),
    case(
        "light-index-without-lights",
        "lights = []\n" + BOX + "lights = [0]",
        "objects[0].lights[0]: expected no light index: the scene has no lights, got 0",
    ),
    case("format-2", "format = 2", "format: expected 1 (the only format version), got 2"),
    case("format-string", 'format = "1"', "format: expected 1 (the only format version), got '1'"),
    case("format-bool", "format = true", "format: expected 1 (the only format version), got true"),
    case(
        "bad-size",
        "[output]\nsize = [512]",
        "output.size: expected [width, height]: a list of 2 integers >= 1, got [512]",
    ),
    case(
        "zero-height",
        "[output]\nsize = [512, 0]",
        "output.size[1]: expected an integer >= 1, got 0",
    ),
    case(
        "samples-3",
        "[output]\nsamples = 3",
        "output.samples: expected 0 or a power of two up to 64, got 3",
    ),
    case(
        "bad-antialias",
        '[output]\nantialias = "fxaa"',
        'output.antialias: expected one of "none", "post", got \'fxaa\'',
    ),
    case(
        "antialias-with-samples",
        '[output]\nsamples = 4\nantialias = "post"',
        'output.antialias: expected "none" where samples > 0 (the "post" filter works on a '
        "single-sampled image: choose samples or the filter), got 'post'",
    ),
    case("bad-shading", 'shading = "toon"', f"shading: expected one of {SHADINGS}, got 'toon'"),
    case(
        "bad-object-shading",
        BOX + 'shading = "smooth"',
        f"objects[0].shading: expected one of {SHADINGS}, got 'smooth'",
    ),
    case(
        "bad-normals",
        BOX + 'normals = "flat"',
        'objects[0].normals: expected one of "smooth", "faceted", "mesh", got \'flat\'',
    ),
    case(
        "camera-up-parallel",
        "[camera]\nup = [0, 0, 1]",
        "camera.up: expected a vector not parallel to target - eye, got [0.0, 0.0, 1.0]",
    ),
    # the file itself
    case(
        "malformed-toml",
        "[camera\nfovy = 30",
        "invalid TOML: Expected ']' at the end of a table declaration (at line 1, column 8)",
        error=SceneFileError,
    ),
    case(
        "malformed-toml-value",
        "[camera]\nfovy = \n",
        "invalid TOML: Invalid value (at line 2, column 8)",
        error=SceneFileError,
    ),
    case(
        "duplicate-toml-key",
        "format = 1\nformat = 1\n",
        "invalid TOML: Cannot overwrite a value (at line 2, column 11)",
        error=SceneFileError,
    ),
    case(
        "not-utf8",
        b'shading = "\xff"',
        "invalid TOML: not UTF-8 text (invalid start byte at byte 11)",
        error=SceneFileError,
    ),
    case(
        "malformed-json",
        '{"camera": }',
        "invalid JSON: Expecting value (at line 1, column 12)",
        name="scene.json",
        error=SceneFileError,
    ),
    case(
        "duplicate-json-key",
        '{"camera": {}, "camera": {}}',
        'invalid JSON: duplicate key "camera"',
        name="scene.json",
        error=SceneFileError,
    ),
    case(
        "top-level-array-json",
        "[1, 2]",
        "not a scene: the top level must be an object (a table), got an array",
        name="scene.json",
        error=SceneFileError,
    ),
    case(
        "top-level-string-json",
        '"scene"',
        "not a scene: the top level must be an object (a table), got a string",
        name="scene.json",
        error=SceneFileError,
    ),
    case(
        "missing-scene-file",
        MISSING_FILE,
        "cannot read the scene file: No such file or directory",
        error=SceneFileError,
    ),
    case(
        "scene-file-is-a-directory",
        DIRECTORY,
        "cannot read the scene file: Is a directory",
        name="scene.d",
        error=SceneFileError,
    ),
]


@pytest.mark.parametrize(("name", "text", "message", "error"), ERRORS)
def test_error_messages(
    tmp_path: Path,
    name: str,
    text: str | bytes | EllipsisType | None,
    message: str,
    error: type[SceneError],
) -> None:
    if text is MISSING_FILE:
        path = str(tmp_path / name)
    elif text is DIRECTORY:
        (tmp_path / name).mkdir()
        path = str(tmp_path / name)
    else:
        assert isinstance(text, (str, bytes))
        path = write(tmp_path, text, name)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    err = info.value
    assert type(err) is error
    assert str(err) == f"{path}: " + message.replace("{dir}", str(tmp_path))
    assert err.file == path


def test_there_are_enough_error_cases() -> None:
    assert len(ERRORS) >= 30


def test_error_key_is_the_full_path(tmp_path: Path) -> None:
    path = write(tmp_path, "[[lights]]\n[[lights]]\n[[lights]]\nspot_cutoff = 95")
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert info.value.key == "lights[2].spot_cutoff"
    assert info.value.expected == "a number in [0, 90] or 180"
    assert info.value.got == 95


def test_errors_are_not_chained_noise(tmp_path: Path) -> None:
    path = write(tmp_path, "[materials.gold]\nshininess = 129")
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert info.value.__cause__ is None and info.value.__suppress_context__


def test_nan_is_rejected_in_every_float_field(tmp_path: Path) -> None:
    # Spot-check the values the model checks with check_float (not only ranges).
    for section, key in [("camera", "near"), ("fog", "end"), ("materials.m", "shininess")]:
        path = write(tmp_path, f"[{section}]\n{key} = nan")
        with pytest.raises(SceneError, match="expected a finite number, got nan"):
            load_scene(path)
