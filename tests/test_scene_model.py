"""The scene model built directly from Python: OpenGL 2.1's defaults and ranges."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.scene import (
    BLACK,
    IDENTITY,
    MAX_LIGHTS,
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

BOX = Primitive("box")


# --------------------------------------------------------------------------
# Defaults: OpenGL 2.1 tables 2.10 and 2.11
# --------------------------------------------------------------------------


def test_light_defaults() -> None:
    light = Light()
    assert light.enabled is True
    assert light.space == "world"
    assert light.position == (0.0, 0.0, 1.0, 0.0)
    assert light.ambient == (0.0, 0.0, 0.0, 1.0)
    assert light.diffuse is None and light.specular is None
    assert light.spot_direction == (0.0, 0.0, -1.0)
    assert light.spot_exponent == 0.0
    assert light.spot_cutoff == 180.0
    assert (
        light.constant_attenuation,
        light.linear_attenuation,
        light.quadratic_attenuation,
    ) == (1.0, 0.0, 0.0)
    assert light.directional and not light.spot and not light.attenuated


def test_material_defaults() -> None:
    m = Material()
    assert m.emission == (0.0, 0.0, 0.0, 1.0)
    assert m.ambient == (0.2, 0.2, 0.2, 1.0)
    assert m.diffuse == (0.8, 0.8, 0.8, 1.0)
    assert m.specular == (0.0, 0.0, 0.0, 1.0)
    assert m.shininess == 0.0


def test_light_model_defaults() -> None:
    lm = LightModel()
    assert lm.ambient == (0.2, 0.2, 0.2, 1.0)
    assert lm.local_viewer is False
    assert lm.two_side is False
    assert lm.color_control == "single_color"
    assert not lm.separate_specular
    assert LightModel(color_control="separate_specular_color").separate_specular


def test_fog_defaults() -> None:
    fog = Fog()
    assert (fog.mode, fog.color, fog.density, fog.start, fog.end) == (
        "exp",
        (0.0, 0.0, 0.0, 0.0),
        1.0,
        0.0,
        1.0,
    )


def test_camera_and_output_defaults() -> None:
    cam = Camera()
    assert cam.eye == (0.0, 0.0, 3.0)
    assert cam.target == (0.0, 0.0, 0.0)
    assert cam.up == (0.0, 1.0, 0.0)
    assert cam.projection == "perspective"
    assert cam.fovy == 45.0
    assert cam.ortho == (-1.0, 1.0, -1.0, 1.0)
    assert (cam.near, cam.far) == (0.1, 100.0)
    out = Output()
    assert out.size == (512, 512)
    assert out.background == (0.0, 0.0, 0.0, 1.0)
    assert out.samples == 0


def test_object_defaults() -> None:
    obj = Object(primitive=BOX)
    assert obj.mesh is None
    assert obj.material == Material()
    assert obj.back_material is None and obj.back == Material()
    assert obj.shading is None and obj.shading_mode() == "gouraud"
    assert obj.shading_mode("phong") == "phong"
    assert obj.normals is None
    assert obj.normal_source("flat") == "faceted"
    assert obj.normal_source("gouraud") == "smooth"
    assert obj.normalize == "none"
    assert obj.lights is None
    assert obj.lighting is True
    assert obj.color == WHITE
    assert (obj.color_material, obj.front_face, obj.cull) == ("none", "ccw", "none")
    assert obj.matrix == IDENTITY


def test_scene_defaults_have_no_light_on() -> None:
    scene = Scene()
    assert scene.objects == ()
    assert scene.lights == ()  # OpenGL: every GL_LIGHTi starts disabled
    first = Scene(lights=(Light(),)).lights[0]
    assert first.diffuse == WHITE and first.specular == WHITE
    assert scene.light_model == LightModel()
    assert scene.fog is None
    assert scene.camera == Camera()
    assert scene.output == Output()
    assert scene.shading == "gouraud"
    assert scene.source is None


# --------------------------------------------------------------------------
# Normalization
# --------------------------------------------------------------------------


def test_values_are_normalized_to_float_tuples() -> None:
    light = Light(position=[1, 2, 3, 1], ambient=[1, 0, 0], spot_cutoff=45)
    assert light.position == (1.0, 2.0, 3.0, 1.0)
    assert all(type(x) is float for x in light.position)
    assert light.ambient == (1.0, 0.0, 0.0, 1.0)
    assert light.spot_cutoff == 45.0 and type(light.spot_cutoff) is float
    assert Output(size=[640.0, 480]).size == (640, 480)
    assert Object(primitive=BOX, lights=[1, 0]).lights == (1, 0)


def test_colors_outside_unit_range_are_allowed() -> None:
    assert Material(diffuse=(2.0, -1.0, 0.5)).diffuse == (2.0, -1.0, 0.5, 1.0)


# --------------------------------------------------------------------------
# Range and type checks, with their exact messages
# --------------------------------------------------------------------------

BAD = [
    (lambda: Light(spot_cutoff=95), "spot_cutoff: expected a number in [0, 90] or 180, got 95"),
    (lambda: Light(spot_cutoff=-1), "spot_cutoff: expected a number in [0, 90] or 180, got -1"),
    (lambda: Light(spot_exponent=129), "spot_exponent: expected a number in [0, 128], got 129"),
    (
        lambda: Light(linear_attenuation=-0.5),
        "linear_attenuation: expected a number >= 0, got -0.5",
    ),
    (lambda: Light(enabled=1), "enabled: expected true or false, got 1"),
    (lambda: Light(space="object"), 'space: expected one of "world", "eye", got \'object\''),
    (lambda: Light(position=(0, 0, 1)), "position: expected a list of 4 numbers, got [0, 0, 1]"),
    (
        lambda: Light(diffuse=(1, 1)),
        "diffuse: expected a color: a list of 3 or 4 numbers, got [1, 1]",
    ),
    (lambda: Light(ambient=(1, True, 0)), "ambient[1]: expected a number, got true"),
    (
        lambda: Light(spot_exponent=math.nan),
        "spot_exponent: expected a finite number, got nan",
    ),
    (lambda: Material(shininess=129), "shininess: expected a number in [0, 128], got 129"),
    (lambda: Material(shininess=-1), "shininess: expected a number in [0, 128], got -1"),
    (
        lambda: Material(emission="red"),
        "emission: expected a color: a list of 3 or 4 numbers, got 'red'",
    ),
    (lambda: Fog(density=-1), "density: expected a number >= 0, got -1"),
    (lambda: Fog(mode="exp3"), 'mode: expected one of "linear", "exp", "exp2", got \'exp3\''),
    (lambda: Camera(fovy=180), "fovy: expected a number in (0, 180), got 180"),
    (lambda: Camera(near=0), "near: expected a number > 0 for a perspective projection, got 0"),
    (lambda: Camera(far=0.05), "far: expected a number > near (0.1), got 0.05"),
    (
        lambda: Camera(target=(0, 0, 3)),
        "target: expected a point other than eye, got [0.0, 0.0, 3.0]",
    ),
    (
        lambda: Camera(up=(0, 0, 1)),
        "up: expected a vector not parallel to target - eye, got [0.0, 0.0, 1.0]",
    ),
    (
        lambda: Camera(ortho=(1, 1, -1, 1)),
        "ortho: expected left != right and bottom != top, got [1, 1, -1, 1]",
    ),
    (lambda: Output(samples=3), "samples: expected 0 or a power of two up to 64, got 3"),
    (lambda: Output(samples=128), "samples: expected an integer in [0, 64], got 128"),
    (lambda: Output(size=(0, 10)), "size[0]: expected an integer >= 1, got 0"),
    (
        lambda: Output(size=(10,)),
        "size: expected [width, height]: a list of 2 integers >= 1, got [10]",
    ),
    (
        lambda: Primitive("cone"),
        'kind: expected one of "icosphere", "uv_sphere", "box", "torus", "cylinder", "plane", '
        "got 'cone'",
    ),
    (
        lambda: Primitive.make("icosphere", size=1),
        "size: expected a parameter of \"icosphere\": subdivisions, radius, got 'size'",
    ),
    (
        lambda: Primitive.make("icosphere", subdivision=1),
        "subdivision: unknown key; did you mean 'subdivisions'?",
    ),
    (
        lambda: Primitive.make("icosphere", subdivisions=11),
        "subdivisions: expected an integer in [0, 10], got 11",
    ),
    (lambda: Primitive.make("uv_sphere", radius=0), "radius: expected a number > 0, got 0.0"),
    (
        lambda: Primitive.make("box", extents=(1, 0, 1)),
        "extents: expected 3 numbers > 0, got [1.0, 0.0, 1.0]",
    ),
    (
        lambda: Object(),
        "mesh: expected exactly one of `mesh` and `primitive` (both or neither given)",
    ),
    (
        lambda: Object(primitive=BOX, shading="toon"),
        'shading: expected one of "flat", "gouraud", "phong", "auto", got \'toon\'',
    ),
    (lambda: Object(primitive=BOX, lights=(8,)), "lights[0]: expected an integer in [0, 7], got 8"),
    (
        lambda: Scene(lights=(Light(),) * 9),
        "lights: expected at most 8 lights (GL_MAX_LIGHTS), got 9",
    ),
    (
        lambda: Scene(lights=(Light(),), objects=(Object(primitive=BOX, lights=(0, 1)),)),
        "objects[0].lights[1]: expected the index of a light in [lights] (0 to 0), got 1",
    ),
    (
        lambda: Scene(lights=(), objects=(Object(primitive=BOX, lights=(0,)),)),
        "objects[0].lights[0]: expected no light index: the scene has no lights, got 0",
    ),
    (
        lambda: Scene(shading="toon"),
        'shading: expected one of "flat", "gouraud", "phong", "auto", got \'toon\'',
    ),
]


@pytest.mark.parametrize(("make", "message"), BAD, ids=[m.split(":")[0] for _, m in BAD])
def test_range_and_type_errors(make: Callable[[], object], message: str) -> None:
    with pytest.raises(SceneError) as info:
        make()
    assert str(info.value) == message
    assert info.value.file is None


def test_error_fields_and_located() -> None:
    with pytest.raises(SceneError) as info:
        Light(spot_cutoff=95)
    err = info.value
    assert (err.key, err.expected, err.got) == ("spot_cutoff", "a number in [0, 90] or 180", 95)
    moved = err.located("scene.toml", "lights[2]")
    assert type(moved) is SceneError
    assert moved.key == "lights[2].spot_cutoff" and moved.file == "scene.toml"
    assert (
        str(moved)
        == "scene.toml: lights[2].spot_cutoff: expected a number in [0, 90] or 180, got 95"
    )
    # A key that starts with an index joins without a dot.
    assert SceneError("[1]", "x").located(None, "lights").key == "lights[1]"


@pytest.mark.parametrize("cutoff", [0, 45, 90, 180])
def test_spot_cutoff_accepts_its_range(cutoff: float) -> None:
    assert Light(spot_cutoff=cutoff).spot_cutoff == float(cutoff)


@pytest.mark.parametrize("samples", [0, 1, 2, 4, 8, 16, 32, 64])
def test_samples_powers_of_two(samples: int) -> None:
    assert Output(samples=samples).samples == samples


# --------------------------------------------------------------------------
# Scene-level behaviour
# --------------------------------------------------------------------------


def test_scene_fills_per_index_light_colors() -> None:
    red = (1.0, 0.0, 0.0, 1.0)
    scene = Scene(lights=(Light(), Light(), Light(diffuse=red)))
    assert scene.lights[0].diffuse == WHITE and scene.lights[0].specular == WHITE
    assert scene.lights[1].diffuse == BLACK and scene.lights[1].specular == BLACK
    assert scene.lights[2].diffuse == red and scene.lights[2].specular == BLACK
    # An explicit color on light 0 is kept.
    assert Scene(lights=(Light(specular=BLACK),)).lights[0].specular == BLACK


def test_scene_accepts_eight_lights_and_rejects_nine() -> None:
    assert len(Scene(lights=(Light(),) * MAX_LIGHTS).lights) == 8
    with pytest.raises(SceneError) as info:
        Scene(lights=(Light(),) * (MAX_LIGHTS + 1))
    assert info.value.key == "lights"


def test_scene_with_no_lights() -> None:
    assert Scene(lights=()).lights == ()


def test_object_lights_selects_enabled() -> None:
    lights = (Light(), Light(enabled=False), Light())
    scene = Scene(
        lights=lights,
        objects=(Object(primitive=BOX), Object(primitive=BOX, lights=(2, 1, 2))),
    )
    assert scene.object_lights(scene.objects[0]) == (0, 2)
    assert scene.object_lights(scene.objects[1]) == (2,)


def test_with_shading_overrides_every_object() -> None:
    scene = Scene(
        objects=(Object(primitive=BOX), Object(primitive=BOX, shading="flat")),
        shading="gouraud",
    )
    flat = scene.with_shading("phong")
    assert flat.shading == "phong"
    assert [o.shading for o in flat.objects] == ["phong", "phong"]
    assert scene.objects[1].shading == "flat"  # the original is unchanged
    with pytest.raises(SceneError) as info:
        scene.with_shading("toon")
    assert (
        str(info.value)
        == 'shading: expected one of "flat", "gouraud", "phong", "auto", got \'toon\''
    )


def test_with_size() -> None:
    assert Scene().with_size(64, 32).output.size == (64, 32)


def test_primitive_defaults_are_filled_and_sorted() -> None:
    assert Primitive("icosphere").params == (("radius", 1.0), ("subdivisions", 3))
    assert Primitive("uv_sphere").params == (("radius", 1.0), ("rings", 32), ("segments", 32))
    assert Primitive("box").params == (("extents", (1.0, 1.0, 1.0)),)
    assert Primitive("torus").params == (
        ("major_radius", 1.0),
        ("major_segments", 32),
        ("minor_radius", 0.25),
        ("minor_segments", 32),
    )
    assert Primitive("cylinder").params == (("height", 1.0), ("radius", 1.0), ("segments", 32))
    assert Primitive("plane").params == (("size", 2.0), ("subdivisions", 1))
    p = Primitive.make("icosphere", radius=2)
    assert p.get("radius") == 2.0 and p.get("subdivisions") == 3
    # Given and defaulted parameters compare equal, whatever their order or type.
    assert Primitive.make("torus", minor_radius=0.25, major_radius=1) == Primitive("torus")
    assert hash(Primitive.make("box", extents=[1, 1, 1])) == hash(Primitive("box"))


def test_model_is_frozen() -> None:
    with pytest.raises(AttributeError):
        Light().spot_cutoff = 90.0  # type: ignore[misc]


def test_all_zero_attenuation_of_a_positional_light_is_an_error() -> None:
    with pytest.raises(SceneError) as info:
        Light(
            position=(0, 0, 1, 1),
            constant_attenuation=0.0,
            linear_attenuation=0.0,
            quadratic_attenuation=0.0,
        )
    assert str(info.value) == (
        "constant_attenuation: expected attenuation factors that are not all 0 for a "
        "positional light (the light would be infinitely bright), got 0.0"
    )
    # a directional light ignores attenuation: no error
    Light(position=(0, 0, 1, 0), constant_attenuation=0.0)
