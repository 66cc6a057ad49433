"""Scenes built in Python: numpy values, type checks in the constructors, key typos."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import pytest

from glsl_fixedfunc.errors import SceneError, UnknownKeyError
from glsl_fixedfunc.model.scene import (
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

SCALARS = [np.float16, np.float32, np.float64, np.int8, np.int32, np.int64, np.uint8]


@pytest.mark.parametrize("dtype", SCALARS)
def test_numpy_scalars_become_python_numbers(dtype: type) -> None:
    m = Material(shininess=dtype(51))
    assert m.shininess == 51.0 and type(m.shininess) is float
    light = Light(spot_cutoff=dtype(45), spot_exponent=dtype(2))
    assert (light.spot_cutoff, light.spot_exponent) == (45.0, 2.0)
    assert type(light.spot_cutoff) is float
    out = Output(size=(dtype(64), dtype(32)), samples=dtype(4))
    assert out.size == (64, 32) and out.samples == 4
    assert all(type(v) is int for v in (*out.size, out.samples))
    p = Primitive.make("icosphere", subdivisions=dtype(2), radius=dtype(2))
    assert p.params == (("radius", 2.0), ("subdivisions", 2))
    assert type(p.get("subdivisions")) is int and type(p.get("radius")) is float


def test_numpy_arrays_become_tuples() -> None:
    gold = np.array([0.75, 0.61, 0.23], np.float32)
    m = Material(diffuse=gold, ambient=np.array([0.25, 0.2, 0.07, 1.0]))
    assert m.diffuse == (float(gold[0]), float(gold[1]), float(gold[2]), 1.0)
    assert all(type(c) is float for c in m.diffuse)
    light = Light(position=np.array([1, 1, 1, 0]), spot_direction=np.array([0.0, 0.0, -1.0]))
    assert light.position == (1.0, 1.0, 1.0, 0.0) and type(light.position) is tuple
    m4 = np.eye(4)
    m4[:3, 3] = (1, 2, 3)
    obj = Object(primitive=BOX, matrix=m4, lights=np.array([0]), color=np.ones(4, np.float32))
    assert obj.matrix[0] == (1.0, 0.0, 0.0, 1.0) and obj.matrix[2][3] == 3.0
    assert type(obj.matrix) is tuple and type(obj.matrix[0]) is tuple
    assert obj.lights == (0,)
    cam = Camera(eye=np.array([0, 0, 5.0]), target=np.zeros(3), up=np.array([0, 1, 0]))
    assert cam.eye == (0.0, 0.0, 5.0)
    assert Output(size=np.array([64, 48])).size == (64, 48)
    assert Primitive.make("box", extents=np.array([1, 2, 3])).get("extents") == (1.0, 2.0, 3.0)
    scene = Scene(objects=[obj], lights=[light], camera=cam)
    assert hash(scene) == hash(Scene(objects=(obj,), lights=(light,), camera=cam))
    # a list of numpy scalars works like a list of numbers
    assert Fog(color=[np.float32(0.5)] * 4).color == (0.5, 0.5, 0.5, 0.5)


BAD: list[tuple[Callable[[], object], str]] = [
    (
        lambda: Material(diffuse=np.zeros(5)),
        "diffuse: expected a color: a list of 3 or 4 numbers, got an array of shape (5,) (float64)",
    ),
    (
        lambda: Object(primitive=BOX, matrix=np.eye(3)),
        "matrix: expected a row-major 4x4 matrix: a list of 4 lists of 4 numbers, "
        "got an array of shape (3, 3) (float64)",
    ),
    (lambda: Material(shininess=np.float32("nan")), "shininess: expected a finite number, got nan"),
    (
        lambda: Material(diffuse=np.array([0.5, np.nan, 0.5])),
        "diffuse[1]: expected a finite number, got nan",
    ),
    (
        lambda: Material(shininess=np.float32(200)),
        "shininess: expected a number in [0, 128], got 200.0",
    ),
    (lambda: Material(shininess=np.bool_(True)), "shininess: expected a number, got true"),
    (lambda: Output(size=(np.int64(0), 4)), "size[0]: expected an integer >= 1, got 0"),
    (lambda: Output(samples=np.float32(2.5)), "samples: expected an integer in [0, 64], got 2.5"),
    (
        lambda: Light(position=np.zeros((2, 2))),
        "position: expected a list of 4 numbers, got an array of shape (2, 2) (float64)",
    ),
    # parts of the scene are checked when the scene is made, not when it is drawn
    (lambda: Scene(camera="x"), "camera: expected a Camera, got 'x'"),
    (lambda: Scene(output=None), "output: expected an Output, got None"),
    (lambda: Scene(light_model=1), "light_model: expected a LightModel, got 1"),
    (
        lambda: Scene(fog=Material()),
        "fog: expected a Fog or None (fog off), got " + repr(Material()),
    ),
    (lambda: Scene(objects="box"), "objects: expected a list of objects, got 'box'"),
    (lambda: Scene(objects=[BOX]), "objects[0]: expected an Object, got " + repr(BOX)),
    (lambda: Light(spot_cutoff=95), "spot_cutoff: expected a number in [0, 90] or 180, got 95"),
]


@pytest.mark.parametrize(("make", "message"), BAD)
def test_bad_values_raise_scene_errors_at_once(make: Callable[[], object], message: str) -> None:
    with pytest.raises(SceneError) as info:
        make()
    assert str(info.value) == message


TYPOS: list[tuple[Callable[[], object], str]] = [
    (lambda: Light(difuse=(1, 1, 1)), "difuse: unknown key; did you mean 'diffuse'?"),
    (lambda: Material(shinyness=3), "shinyness: unknown key; did you mean 'shininess'?"),
    (lambda: Camera(fov=30), "fov: unknown key; did you mean 'fovy'?"),
    (lambda: Scene(light=()), "light: unknown key; did you mean 'lights'?"),
    (
        lambda: dataclasses.replace(LightModel(), two_sided=True),
        "two_sided: unknown key; did you mean 'two_side'?",
    ),
    (
        lambda: Output(width=3),
        "width: expected a key of Output: size, background, samples, antialias, show_lights, "
        "instance, normal, normal_space, phong, got 'width'",
    ),
]


@pytest.mark.parametrize(("make", "message"), TYPOS)
def test_keyword_typos_get_a_suggestion(make: Callable[[], object], message: str) -> None:
    with pytest.raises(UnknownKeyError) as info:
        make()
    assert str(info.value) == message
    assert isinstance(info.value, TypeError)  # as Python's own unexpected-keyword error


def test_other_type_errors_are_left_alone() -> None:
    with pytest.raises(TypeError, match="positional"):
        Material(1, 2, 3, 4, 5, 6, 7)
