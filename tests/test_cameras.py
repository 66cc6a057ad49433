"""Cameras from other tools: view and projection matrices, intrinsics, fit, orbit."""

from __future__ import annotations

import numpy as np
import pytest

from glsl_fixedfunc import Camera, Light, Mesh, Object, Output, Primitive, Scene, fit, orbit
from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.model.transforms import look_at, perspective, rotate, translate, view_matrix

EYE, TARGET, UP = (1.0, 2.0, 3.5), (0.1, -0.2, 0.0), (0.0, 1.0, 0.2)


def lit_scene(camera: Camera, size: tuple[int, int] = (48, 40)) -> Scene:
    return Scene(
        objects=(Object(primitive=Primitive.make("torus"), shading="phong"),),
        lights=(Light(position=(1, 2, 3, 1)),),
        camera=camera,
        output=Output(size=size),
    )


def test_view_and_projection_matrices_draw_as_look_at_and_perspective(renderer) -> None:
    base = renderer.render(lit_scene(Camera(eye=EYE, target=TARGET, up=UP, fovy=40, near=0.5)))
    assert base.color[..., :3].max() > 100
    view = look_at(EYE, TARGET, UP)
    proj = perspective(40, 48 / 40, 0.5, 100)
    for cam in (
        Camera(view=view, fovy=40, near=0.5),
        Camera(eye=EYE, target=TARGET, up=UP, projection_matrix=proj),
        Camera(view=view.tolist(), projection_matrix=proj),
    ):
        image = renderer.render(lit_scene(cam))
        np.testing.assert_array_equal(image.color, base.color)
        np.testing.assert_array_equal(image.depth, base.depth)


def test_camera_matrices_in_a_scene_file(renderer, tmp_path) -> None:
    view = look_at(EYE, TARGET, UP)
    proj = perspective(40, 48 / 40, 0.5, 100)

    def rows(m: np.ndarray) -> str:
        return "[" + ", ".join("[" + ", ".join(repr(float(x)) for x in r) + "]" for r in m) + "]"

    f = tmp_path / "s.toml"
    f.write_text(
        f"[output]\nsize = [48, 40]\n[camera]\nview = {rows(view)}\n"
        f"projection_matrix = {rows(proj)}\n[[lights]]\nposition = [1, 2, 3, 1]\n"
        '[[objects]]\nprimitive = { kind = "torus" }\nshading = "phong"\n'
    )
    scene = load_scene(f)
    expected = renderer.render(lit_scene(Camera(eye=EYE, target=TARGET, up=UP, fovy=40, near=0.5)))
    np.testing.assert_array_equal(renderer.render(scene).color, expected.color)


@pytest.mark.parametrize(
    ("camera", "message"),
    [
        (
            "[camera]\nview = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\neye = [0, 0, 5]",
            "camera.view: expected a view matrix or eye/target/up, not both (both given)",
        ),
        (
            "[camera]\nprojection_matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,-1,0]]\nfovy = 30",
            "camera.projection_matrix: expected a projection matrix or "
            "projection/fovy/ortho/near/far, not both (both given)",
        ),
        (
            "[camera]\nview = [[1,0,0,0],[0,1,0,0],[0,0,0,0],[0,0,0,1]]",
            "camera.view: expected an invertible 4x4 matrix (it is singular)",
        ),
        (
            "[camera]\nview = [[1,0,0],[0,1,0],[0,0,1]]",
            "camera.view: expected a row-major 4x4 matrix: a list of 4 lists of 4 numbers, "
            "got [[1, 0, 0], [0, 1, 0], [0, 0, 1]]",
        ),
    ],
)
def test_camera_matrix_errors(tmp_path, camera, message) -> None:
    f = tmp_path / "s.toml"
    f.write_text(camera + "\n")
    with pytest.raises(SceneError) as info:
        load_scene(f)
    assert str(info.value) == f"{f}: {message}"


def test_camera_matrix_errors_in_python() -> None:
    with pytest.raises(SceneError, match=r"^view: expected a view matrix or eye/target/up"):
        Camera(view=np.eye(4), eye=(0, 0, 5))
    with pytest.raises(SceneError, match=r"^projection_matrix: expected an invertible"):
        Camera(projection_matrix=np.zeros((4, 4)))


def test_look_at() -> None:
    assert Camera.look_at(EYE, TARGET, UP, fovy=30) == Camera(
        eye=EYE, target=TARGET, up=UP, fovy=30
    )


# -------------------------------------------------------------------- intrinsics

W, H, FX, FY, CX, CY = 64, 48, 90.0, 110.0, 30.0, 21.0


def pose_cv() -> np.ndarray:
    """A camera-to-world pose in OpenCV's axes: somewhere, turned."""
    return translate(0.5, -1.0, 4.0) @ rotate(25.0, 0.3, 1.0, 0.2)


def marker_at(u: float, v: float, z: float, pose: np.ndarray) -> Object:
    """A white triangle about pixel (u, v) at depth z (OpenCV camera axes), 0.3 px in size:
    it covers that pixel's center and no other."""
    corners = [(u - 0.3, v - 0.3), (u + 0.3, v - 0.3), (u, v + 0.3)]
    cam = np.array([[(pu - CX) * z / FX, (pv - CY) * z / FY, z, 1.0] for pu, pv in corners])
    world = (pose @ cam.T).T[:, :3]
    return Object(mesh=Mesh(world, [[0, 1, 2]]), lighting=False, cull="none")


@pytest.mark.parametrize("convention", ["opencv", "opengl"])
def test_from_intrinsics_lands_a_point_on_its_pixel(renderer, convention) -> None:
    pose = pose_cv()
    given = pose if convention == "opencv" else pose @ np.diag([1.0, -1.0, -1.0, 1.0])
    cam = Camera.from_intrinsics(FX, FY, CX, CY, W, H, 0.1, 50.0, pose=given, convention=convention)
    # the point (X, Y, Z) = (0.4, -0.3, 2.5) in the camera's OpenCV axes
    x, y, z = 0.4, -0.3, 2.5
    u, v = FX * x / z + CX, FY * y / z + CY
    assert (u, v) == pytest.approx((44.4, 7.8))  # pixel (44, 8)
    for pu, pv in ((44, 8), (3, 40), (0, 0), (63, 47)):
        scene = Scene(objects=(marker_at(pu, pv, z, pose),), camera=cam, output=Output(size=(W, H)))
        image = renderer.render(scene)
        lit = np.argwhere(image.color[..., 0] > 0)
        assert lit.tolist() == [[pv, pu]]  # row v, column u: exactly the expected pixel
        assert image.eye_depth[pv, pu] == pytest.approx(z, rel=1e-5)


def test_from_intrinsics_errors() -> None:
    with pytest.raises(SceneError, match=r"^convention: expected one of \"opencv\", \"opengl\""):
        Camera.from_intrinsics(FX, FY, CX, CY, W, H, convention="cv")
    with pytest.raises(SceneError, match=r"^fx: expected a number > 0"):
        Camera.from_intrinsics(0, FY, CX, CY, W, H)


# -------------------------------------------------------------------- fit, orbit


@pytest.mark.parametrize(
    ("direction", "size", "projection"),
    [
        ((0, 0, 1), (64, 64), "perspective"),
        ((1, 1, 0.5), (80, 40), "perspective"),
        ((0, 1, 0), (40, 80), "ortho"),
    ],
)
def test_fit_frames_the_object(renderer, direction, size, projection) -> None:
    obj = Object(
        primitive=Primitive.make("torus"),
        matrix=translate(5, -2, 1) @ np.diag([3.0, 1.0, 2.0, 1.0]),
        lighting=False,
    )
    cam = fit(obj, direction=direction, aspect=size[0] / size[1], projection=projection)
    image = renderer.render(Scene(objects=(obj,), camera=cam, output=Output(size=size)))
    covered = np.argwhere(image.color[..., 0] > 0)
    rows, cols = covered[:, 0], covered[:, 1]
    # all of it in view, none touching the border, and it fills the frame
    assert (
        rows.min() > 0 and cols.min() > 0 and rows.max() < size[1] - 1 and cols.max() < size[0] - 1
    )
    fill = max((rows.max() - rows.min() + 1) / size[1], (cols.max() - cols.min() + 1) / size[0])
    assert fill > 0.5


def test_fit_bounds_keeps_the_box_inside_the_frustum() -> None:
    lo, hi = np.array([-1.0, 0.0, 2.0]), np.array([3.0, 1.0, 2.5])
    cam = fit([lo, hi], margin=1.0, fovy=30, aspect=2.0)
    view = view_matrix(cam)
    proj = perspective(30, 2.0, cam.near, cam.far)
    corners = np.array(
        [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    clip = (proj @ view @ corners.T).T
    ndc = clip[:, :3] / clip[:, 3:]
    assert (np.abs(ndc) <= 1.0).all()
    # the bounding sphere fills the height; the box, 0.96 of the sphere's width, spans
    # about half the frame's width at aspect 2
    assert 0.45 < np.abs(ndc[:, 0]).max() < 0.5


def test_orbit_turns_the_camera_about_the_axis() -> None:
    scene = lit_scene(Camera(eye=(0, 0, 3)))
    frames = list(orbit(scene, frames=4, axis=(0, 1, 0)))
    assert len(frames) == 4 and frames[0] == scene
    np.testing.assert_allclose(
        [f.camera.eye for f in frames], [(0, 0, 3), (3, 0, 0), (0, 0, -3), (-3, 0, 0)], atol=1e-12
    )
    assert all(f.objects == scene.objects and f.lights == scene.lights for f in frames)


def test_orbit_of_a_view_matrix_matches_orbit_of_look_at() -> None:
    looking = lit_scene(Camera(eye=EYE, target=(0, 0, 0), up=UP))
    matrix = lit_scene(Camera(view=look_at(EYE, (0, 0, 0), UP)))
    for a, b in zip(orbit(looking, 7, (0.2, 1, 0.1)), orbit(matrix, 7, (0.2, 1, 0.1)), strict=True):
        np.testing.assert_allclose(view_matrix(b.camera), view_matrix(a.camera), atol=1e-12)


def test_orbit_errors() -> None:
    with pytest.raises(SceneError, match=r"^axis: expected a non-zero vector"):
        next(orbit(lit_scene(Camera()), 3, (0, 0, 0)))
    with pytest.raises(SceneError, match=r"^frames: expected an integer >= 1"):
        next(orbit(lit_scene(Camera()), 0))


def test_a_projection_matrix_is_not_taken_for_the_default_projection(renderer) -> None:
    # the default camera first, then a matrix camera whose other fields are the defaults
    renderer.render(lit_scene(Camera(eye=EYE)))
    narrow = renderer.render(lit_scene(Camera(eye=EYE, fovy=30)))
    given = Camera(eye=EYE, projection_matrix=perspective(30, 48 / 40, 0.1, 100))
    np.testing.assert_array_equal(renderer.render(lit_scene(given)).color, narrow.color)
