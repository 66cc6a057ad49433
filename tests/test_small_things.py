"""Small things a new user trips over: short reprs of Image and Camera, lights in
OpenCV's camera axes, and Scene(source=...) as a batch's output name that
--skip-existing honours."""

from __future__ import annotations

import math
import os

import numpy as np

from glsl_fixedfunc import Camera, Light, Object, Output, Primitive, Scene, grid, render_many
from glsl_fixedfunc.geometry.markers import light_world_position
from glsl_fixedfunc.model.transforms import ortho

POSE = np.array([[1, 0, 0, 0.5], [0, -1, 0, 0], [0, 0, -1, 5], [0, 0, 0, 1.0]])  # OpenCV's


def small_scene(**kw) -> Scene:
    ball = Object(primitive=Primitive.make("icosphere", subdivisions=1), shading="phong")
    return Scene(objects=(ball,), lights=(Light(),), output=Output(size=(40, 30)), **kw)


def test_image_repr_is_short(renderer) -> None:
    image = renderer.render(small_scene())
    assert repr(image) == "Image(40x30, shading='phong')"
    assert repr(renderer.render(small_scene(), float_color=True)) == (
        "Image(40x30, shading='phong', float_color)"
    )
    two = Scene(objects=(*small_scene().objects, Object(primitive=Primitive.make("box"))))
    assert repr(renderer.render(two.with_size(8, 6))) == "Image(8x6, shading='phong,gouraud')"
    assert repr(grid([image, image])) == "Image(84x30, no camera)"


def test_camera_repr_gives_its_real_parameters() -> None:
    assert repr(Camera()) == (
        "Camera(eye=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0), fovy=45, near=0.1, far=100)"
    )
    assert repr(Camera(projection="ortho", ortho=(-2, 2, -1, 1), near=-1, far=5)) == (
        "Camera(eye=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0), ortho=(-2, 2, -1, 1), "
        "near=-1, far=5)"
    )
    fx, fy, w, h = 120.0, 100.0, 128, 96
    cam = Camera.from_intrinsics(fx, fy, 63.5, 47.5, w, h, pose=POSE, near=0.5, far=50)
    fovy = math.degrees(2 * math.atan(h / (2 * fy)))  # the pinhole's vertical field of view
    aspect = fy * w / (fx * h)
    assert repr(cam) == (
        "Camera(view: eye=(0.5, 0, 5), looking=(0, 0, -1), up=(0, 1, 0), projection matrix: "
        f"fovy={fovy:.4g}, aspect={aspect:.4g}, near=0.5, far=50)"
    )
    assert "eye=(0, 0, 3)" not in repr(cam)
    given = Camera(projection_matrix=ortho(-2, 2, -1, 1, 0.5, 7))
    assert repr(given).endswith("projection matrix: ortho=(-2, 2, -1, 1), near=0.5, far=7)")


def test_a_light_placed_in_opencv_camera_axes() -> None:
    """A point in OpenCV's camera axes (x right, y down, z forward) is (x, -y, -z)
    in GL's eye axes: a space="eye" light there sits at pose @ point in the world."""
    cam = Camera.from_intrinsics(100, 100, 63.5, 47.5, 128, 96, pose=POSE)
    scene = Scene(camera=cam)
    cv_point = np.array([0.3, -0.2, 2.0])
    light = Light(space="eye", position=(cv_point[0], -cv_point[1], -cv_point[2], 1.0))
    world = POSE @ np.append(cv_point, 1.0)
    np.testing.assert_allclose(light_world_position(light, scene), world, atol=1e-12)


def test_scene_source_names_the_outputs_and_skip_existing_honours_it(tmp_path) -> None:
    named = small_scene(source="view_0042")
    (_, first), = render_many([named], tmp_path, skip_existing=True)  # fmt: skip
    assert [p.name for p in first.outputs] == ["view_0042.png"] and not first.skipped
    (_, again), = render_many([named], tmp_path, skip_existing=True)  # fmt: skip
    assert again.skipped
    (tmp_path / "view_0042.png").unlink()
    (_, redone), = render_many([named], tmp_path, skip_existing=True)  # fmt: skip
    assert not redone.skipped and (tmp_path / "view_0042.png").is_file()
    (_, unnamed), = render_many([small_scene()], tmp_path, skip_existing=True)  # fmt: skip
    (_, unnamed2), = render_many([small_scene()], tmp_path, skip_existing=True)  # fmt: skip
    assert not unnamed.skipped and not unnamed2.skipped  # no name: always rendered


def test_a_named_scene_follows_its_mesh_file(tmp_path) -> None:
    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    scene = Scene(objects=(Object(mesh=str(mesh)),), output=Output(size=(8, 8)), source="tri_view")
    out = tmp_path / "out"
    (_, first), = render_many([scene], out, skip_existing=True)  # fmt: skip
    assert not first.skipped
    (_, second), = render_many([scene], out, skip_existing=True)  # fmt: skip
    assert second.skipped
    later = os.stat(out / "tri_view.png").st_mtime_ns + 10**9
    os.utime(mesh, ns=(later, later))  # the mesh changed after the output was written
    (_, third), = render_many([scene], out, skip_existing=True)  # fmt: skip
    assert not third.skipped
