"""Lights you can see: markers at positional lights, arrows for directional ones,
unlit, depth-tested, and every pixel they do not cover as without them; and
orbit_light, which turns a light as orbit turns the camera."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc import Camera, Light, Material, Object, Output, Primitive, Scene, orbit_light
from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.geometry.markers import (
    ARROW_DISTANCE,
    ARROW_LENGTH,
    MARKER_SIZE,
    scene_extent,
    with_light_markers,
)
from glsl_fixedfunc.model.transforms import projection_matrix, view_matrix

W, H = 160, 120
MARKER_RGB = (255, 217, 51)  # (1.0, 0.85, 0.2) in 8 bits
SHINY = Material(diffuse=(0.7, 0.4, 0.2, 1), specular=(1, 1, 1, 1), shininess=30)


def scene_with(*lights: Light) -> Scene:
    sphere = Object(primitive=Primitive.make("icosphere", subdivisions=3), material=SHINY)
    return Scene(
        objects=(sphere,),
        lights=lights,
        camera=Camera(eye=(0, 0.5, 5), fovy=50),
        output=Output(size=(W, H)),
    )


def project(scene: Scene, point) -> tuple[float, float, float]:
    """Window x (columns from the left), y (rows from the top) and eye depth of a
    world point, through the camera's own matrices."""
    p = np.append(np.asarray(point, float), 1.0)
    eye = view_matrix(scene.camera) @ p
    clip = projection_matrix(scene.camera, W, H) @ eye
    ndc = clip[:3] / clip[3]
    return (ndc[0] + 1) / 2 * W, (1 - ndc[1]) / 2 * H, -eye[2]


def screen_box(scene: Scene, center, half: float, pad: float = 1.5):
    """The pixel box (x0, x1, y0, y1) that the projected cube of half-side ``half``
    about ``center`` covers, widened by ``pad`` pixels."""
    corners = [
        project(scene, np.asarray(center) + half * np.array([a, b, c]))
        for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)
    ]  # fmt: skip
    xs, ys = [c[0] for c in corners], [c[1] for c in corners]
    return min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad


def inside(box, shape) -> np.ndarray:
    x0, x1, y0, y1 = box
    cols = np.arange(shape[1]) + 0.5
    rows = np.arange(shape[0]) + 0.5
    return ((cols >= x0) & (cols <= x1))[None, :] & ((rows >= y0) & (rows <= y1))[:, None]


def test_positional_marker_at_the_projected_light(renderer) -> None:
    light = Light(position=(1.6, 1.0, 1.8, 1.0), diffuse=(1, 1, 1, 1), specular=(1, 1, 1, 1))
    scene = scene_with(light)
    plain = renderer.render(scene)
    shown = renderer.render(replace(scene, output=Output(size=(W, H), show_lights=True)))
    x, y, _ = project(scene, (1.6, 1.0, 1.8))
    assert tuple(shown.color[int(y), int(x), :3]) == MARKER_RGB
    assert tuple(plain.color[int(y), int(x), :3]) != MARKER_RGB
    _, radius = scene_extent(scene)
    box = screen_box(scene, (1.6, 1.0, 1.8), MARKER_SIZE * radius)
    changed = (shown.color != plain.color).any(axis=-1)
    assert changed.sum() > 4
    assert not changed[~inside(box, changed.shape)].any()  # elsewhere bit-identical
    np.testing.assert_array_equal(shown.depth[~inside(box, changed.shape)],
                                  plain.depth[~inside(box, changed.shape)])  # fmt: skip
    marker = changed & (shown.color[..., :3] == MARKER_RGB).all(axis=-1)
    assert (marker == changed).all()  # unlit: one color, never shaded


def test_eye_space_light_marker(renderer) -> None:
    light = Light(space="eye", position=(-1.0, 0.6, -3.0, 1.0))
    scene = scene_with(light)
    shown = renderer.render(with_light_markers(scene))
    world = np.linalg.inv(view_matrix(scene.camera)) @ np.array([-1.0, 0.6, -3.0, 1.0])
    x, y, depth = project(scene, world[:3])
    assert depth == pytest.approx(3.0)
    assert tuple(shown.color[int(y), int(x), :3]) == MARKER_RGB


def test_a_marker_behind_the_sphere_is_hidden(renderer) -> None:
    light = Light(position=(0.0, 0.4, -2.5, 1.0))  # behind the sphere, seen from the eye
    scene = scene_with(light)
    x, y, _ = project(scene, (0.0, 0.4, -2.5))
    assert 0 < x < W and 0 < y < H
    plain = renderer.render(scene)
    shown = renderer.render(with_light_markers(scene))
    assert plain.depth[int(y), int(x)] < 1.0  # the sphere covers where it projects
    np.testing.assert_array_equal(shown.color, plain.color)  # depth-tested: hidden


def test_directional_arrow(renderer) -> None:
    d = np.array([0.6, 0.5, 0.62])
    scene = scene_with(Light(position=(*d, 0.0)))
    plain = renderer.render(scene)
    shown = renderer.render(with_light_markers(scene))
    center, radius = scene_extent(scene)
    u = d / np.linalg.norm(d)
    tip = center + ARROW_DISTANCE * radius * u
    tail = tip + ARROW_LENGTH * radius * u
    mid = (tip + tail) / 2
    changed = (shown.color != plain.color).any(axis=-1)
    box = screen_box(scene, mid, ARROW_LENGTH * radius / 2 + 0.1 * ARROW_LENGTH * radius)
    assert changed.sum() > 10
    assert not changed[~inside(box, changed.shape)].any()
    assert (shown.color[changed][:, :3] == MARKER_RGB).all()
    x, y, _ = project(scene, mid)
    near = changed[int(y) - 2 : int(y) + 3, int(x) - 2 : int(x) + 3]
    assert near.any()  # the shaft passes its projected middle


def test_disabled_lights_have_no_marker_and_the_flag_is_off_inside() -> None:
    scene = scene_with(Light(position=(1, 1, 1, 1), enabled=False), Light(position=(0, 1, 2, 1)))
    marked = with_light_markers(scene)
    assert len(marked.objects) == 2 and not marked.output.show_lights
    assert marked.objects[1].lighting is False and marked.objects[1].clip_planes == ()


def test_command_line_show_lights(renderer, tmp_path) -> None:
    from PIL import Image as PILImage

    path = tmp_path / "s.toml"
    path.write_text(
        "format = 1\n[output]\nsize = [160, 120]\n[camera]\neye = [0.0, 0.5, 5.0]\nfovy = 50.0\n"
        "[[lights]]\nposition = [1.6, 1.0, 1.8, 1.0]\n"
        '[[objects]]\nprimitive = { kind = "icosphere", subdivisions = 3 }\n'
    )
    out = tmp_path / "a.png"
    assert main(["render", str(path), "--show-lights", "-o", str(out)]) == 0
    from glsl_fixedfunc.model.loader import load_scene

    scene = load_scene(path)
    with PILImage.open(out) as f:
        got = np.asarray(f)
    np.testing.assert_array_equal(got, renderer.render(with_light_markers(scene)).color)
    path.write_text(
        path.read_text().replace("size = [160, 120]", "size = [160, 120]\nshow_lights = true")
    )
    np.testing.assert_array_equal(renderer.render(load_scene(path)).color, got)


def test_orbit_light_positional_and_directional() -> None:
    spot = Light(position=(2.0, 1.0, 0.0, 1.0), spot_cutoff=30, spot_direction=(-1, 0, 0))
    sun = Light(position=(0.0, 0.0, 1.0, 0.0))
    scene = scene_with(spot, sun)
    views = list(orbit_light(scene, 4, light=0))
    assert len(views) == 4 and all(v.lights[1].position == sun.position for v in views)
    expected = [
        (2, 1, 0),
        (0, 1, -2),
        (-2, 1, 0),
        (0, 1, 2),
    ]  # glRotate about +y, 90 degrees a step
    for v, (x, y, z) in zip(views, expected, strict=True):
        np.testing.assert_allclose(v.lights[0].position, (x, y, z, 1.0), atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(v.lights[0].spot_direction), 1.0)
    np.testing.assert_allclose(views[1].lights[0].spot_direction, (0, 0, 1), atol=1e-12)
    turned = list(orbit_light(scene, 8, light=1, axis=(1, 0, 0), degrees=90))
    a = math.radians(90 * 3 / 8)
    np.testing.assert_allclose(
        turned[3].lights[1].position, (0, -math.sin(a), math.cos(a), 0.0), atol=1e-12
    )
    centered = list(orbit_light(scene, 2, center=(1.0, 0.0, 0.0)))
    np.testing.assert_allclose(centered[1].lights[0].position, (0.0, 1.0, 0.0, 1.0), atol=1e-12)
    homogeneous = scene_with(Light(position=(4.0, 2.0, 0.0, 2.0)))
    np.testing.assert_allclose(next(iter(list(orbit_light(homogeneous, 2))[1:])).lights[0].position,
                               (-4.0, 2.0, 0.0, 2.0), atol=1e-12)  # fmt: skip


def test_orbit_light_refuses_bad_values() -> None:
    scene = scene_with(Light())
    with pytest.raises(SceneError) as e:
        list(orbit_light(scene, 4, light=1))
    assert str(e.value) == "light: expected an index of the scene's 1 lights, got 1"
    with pytest.raises(SceneError) as e:
        list(orbit_light(scene, 4, axis=(0, 0, 0)))
    assert str(e.value) == "axis: expected a non-zero vector of 3 numbers, got [0.0, 0.0, 0.0]"
