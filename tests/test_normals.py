"""output.normal: the unit normal the lighting used at each pixel, against closed
forms: a sphere's normal is the normalized (hit point - center) of the pixel's
ray, within the tessellation's error; a plane's is constant, in eye and world
space; back faces lit two-sided, blending and MSAA edges never mix normals."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image as PILImage

from glsl_fixedfunc import Camera, LightModel, Object, Output, Primitive, Scene
from glsl_fixedfunc.cli import main
from glsl_fixedfunc.model.loader import load_scene

SIZE = (64, 48)
FOVY = 40.0
DIST = 3.0
RADIUS = 0.8


def sphere_scene(shading: str, **output) -> Scene:
    sphere = Object(
        primitive=Primitive.make("icosphere", subdivisions=5, radius=RADIUS), shading=shading
    )
    camera = Camera(eye=(0.0, 0.0, DIST), fovy=FOVY, near=0.5, far=10.0)
    return Scene(objects=(sphere,), camera=camera, output=Output(size=SIZE, normal=True, **output))


def exact_sphere_normals() -> tuple[np.ndarray, np.ndarray]:
    """Closed form, eye space: the ray through each pixel center from the eye at
    the origin along (x tan(fovy/2) aspect, y tan(fovy/2), -1) meets the sphere of
    center (0, 0, -DIST); the normal there is (hit - center) / RADIUS. Also the
    margin of each ray: how far inside the silhouette it passes (< 0: a miss)."""
    w, h = SIZE
    t = math.tan(math.radians(FOVY) / 2)
    x = (2 * (np.arange(w) + 0.5) / w - 1)[None, :] * t * w / h
    y = (1 - 2 * (np.arange(h) + 0.5) / h)[:, None] * t
    d = np.stack(np.broadcast_arrays(x, y, -np.ones_like(x * y)), axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    c = np.array([0.0, 0.0, -DIST])
    b = d @ c  # |o + s d - c|^2 = R^2 with o = 0
    disc = b * b - (c @ c - RADIUS**2)
    s = b - np.sqrt(np.maximum(disc, 0.0))
    n = (s[..., None] * d - c) / RADIUS
    # distance of the ray from the center, against the radius
    margin = RADIUS - np.sqrt(np.maximum(c @ c - b * b, 0.0))
    return n, margin


def angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cos = np.clip((a * b).sum(axis=-1), -1.0, 1.0)
    return np.degrees(np.arccos(cos))


# the tessellation's error at 5 subdivisions, measured at 64x48: at most 0.12
# degrees for the interpolated normals (Phong, Gouraud), 1.25 for flat shading's
# face normal; the bounds leave room for rounding, not for a wrong normal
TOLERANCE_DEG = {"phong": 0.25, "gouraud": 0.25, "flat": 1.5}


@pytest.mark.parametrize("shading", ["phong", "gouraud", "flat"])
def test_sphere_against_the_exact_normal(renderer, shading):
    image = renderer.render(sphere_scene(shading))
    n = image.normal
    assert n.dtype == np.float32 and n.shape == (SIZE[1], SIZE[0], 3)
    exact, margin = exact_sphere_normals()
    drawn = (n != 0).any(axis=2)
    np.testing.assert_array_equal(drawn, (image.depth < 1.0))
    assert (margin[drawn] > -0.01).all()  # drawn: inside the exact silhouette
    np.testing.assert_allclose(np.linalg.norm(n[drawn], axis=1), 1.0, atol=1e-6)
    inner = drawn & (margin > 0.05)
    assert inner.sum() > 0.5 * drawn.sum()
    err = angle_deg(n[inner], exact[inner])
    assert err.max() < TOLERANCE_DEG[shading], err.max()
    assert (n[~drawn] == 0).all()


def test_phong_and_gouraud_give_the_same_interpolated_normal(renderer):
    phong = renderer.render(sphere_scene("phong")).normal
    gouraud = renderer.render(sphere_scene("gouraud")).normal
    np.testing.assert_allclose(phong, gouraud, atol=2e-7)


def look_at_rotation(eye, target, up) -> np.ndarray:
    """gluLookAt's rotation, in the test: rows s, u, -f."""
    f = np.subtract(target, eye) / np.linalg.norm(np.subtract(target, eye))
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    return np.array([s, u, -f])


EYE = (1.5, 1.0, 2.5)


def tilted_plane_scene(space: str, **kw) -> tuple[Scene, np.ndarray]:
    """A plane rotated 30 degrees about x and 20 about y: its world normal is
    R (0, 0, 1), which the test computes."""
    ax, ay = math.radians(30.0), math.radians(20.0)
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    r = ry @ rx
    m = np.eye(4)
    m[:3, :3] = r
    plane = Object(primitive=Primitive.make("plane", size=1.5), matrix=tuple(map(tuple, m)), **kw)
    camera = Camera(eye=EYE, target=(0, 0, 0), up=(0, 1, 0), fovy=45.0)
    output = Output(size=SIZE, normal=True, normal_space=space)
    return Scene(objects=(plane,), camera=camera, output=output), r @ [0.0, 0.0, 1.0]


@pytest.mark.parametrize("shading", ["phong", "gouraud", "flat"])
@pytest.mark.parametrize("space", ["eye", "world"])
def test_a_plane_is_constant_in_both_spaces(renderer, space, shading):
    scene, world = tilted_plane_scene(space, shading=shading)
    n = renderer.render(scene).normal
    drawn = (n != 0).any(axis=2)
    assert drawn.mean() > 0.1
    want = world if space == "world" else look_at_rotation(EYE, (0, 0, 0), (0, 1, 0)) @ world
    np.testing.assert_allclose(n[drawn], np.broadcast_to(want, n[drawn].shape), atol=2e-6)


@pytest.mark.parametrize("two_side", [False, True])
def test_back_faces_lit_two_sided_use_the_negated_normal(renderer, two_side):
    """The plane turned 180 degrees about y: its back face is seen, its normal faces
    away from the eye; two-sided lighting lights the back face with -n."""
    scene, world = tilted_plane_scene("world")
    turn = np.diag([-1.0, 1.0, -1.0, 1.0])  # 180 degrees about y
    turned = replace(
        scene.objects[0], matrix=tuple(map(tuple, turn @ np.array(scene.objects[0].matrix)))
    )
    scene = replace(scene, objects=(turned,), light_model=LightModel(two_side=two_side))
    n = renderer.render(scene).normal
    drawn = (n != 0).any(axis=2)
    assert drawn.mean() > 0.1
    away = turn[:3, :3] @ world
    assert np.dot(away, EYE) < 0
    want = -away if two_side else away
    np.testing.assert_allclose(n[drawn], np.broadcast_to(want, n[drawn].shape), atol=2e-6)


def two_planes(**output) -> tuple[Scene, np.ndarray]:
    """A plane facing the camera and one in front of it, tilted, overlapping:
    their eye normals are (0, 0, 1) and R (0, 0, 1)."""
    a = math.radians(40.0)
    m = (
        (math.cos(a), 0.0, math.sin(a), 0.2),
        (0.0, 1.0, 0.0, 0.1),
        (-math.sin(a), 0.0, math.cos(a), 0.6),
        (0.0, 0.0, 0.0, 1.0),
    )
    back = Object(primitive=Primitive.make("plane", size=1.2))
    front = Object(primitive=Primitive.make("plane", size=0.7), matrix=m)
    camera = Camera(eye=(0.0, 0.0, 3.0), fovy=45.0)
    scene = Scene(
        objects=(back, front), camera=camera, output=Output(size=SIZE, normal=True, **output)
    )
    return scene, np.array([[0.0, 0.0, 1.0], [math.sin(a), 0.0, math.cos(a)]])


@pytest.mark.parametrize("samples", [0, 4])
def test_msaa_and_the_index_name_the_same_surface(renderer, samples):
    scene, normals = two_planes(instance=True, samples=samples)
    image = renderer.render(scene)
    ids = image.instance
    assert set(np.unique(ids)) == {0, 1, 2}
    want = np.zeros((*ids.shape, 3))
    for k in (1, 2):
        want[ids == k] = normals[k - 1]
    np.testing.assert_allclose(image.normal, want, atol=2e-6)
    if samples:  # edges were resolved (the color is a mean there), the normal was not
        plain = renderer.render(replace(scene, output=replace(scene.output, samples=0)))
        assert not np.array_equal(image.color, plain.color)


def test_blending_never_blends_the_normal(renderer):
    scene, normals = two_planes(instance=True)
    front = replace(
        scene.objects[1],
        material=replace(scene.objects[1].material, diffuse=(0.8, 0.8, 0.8, 0.4)),
        # additive: a blended normal would be the sum of the two (with
        # "src_alpha" factors the normal's own alpha of 1 would hide a blend)
        blend=True,
        blend_src_rgb="one",
        blend_dst_rgb="one",
        blend_src_alpha="one",
        blend_dst_alpha="one",
    )
    image = renderer.render(replace(scene, objects=(scene.objects[0], front)))
    want = np.zeros((*image.instance.shape, 3))
    for k in (1, 2):
        want[image.instance == k] = normals[k - 1]
    assert (image.instance == 2).sum() > 50
    np.testing.assert_allclose(image.normal, want, atol=2e-6)


def test_post_filter_and_the_other_outputs_change_nothing_else(renderer):
    scene, _ = two_planes()
    bare = replace(scene, output=replace(scene.output, normal=False))
    plain, asked = renderer.render(bare), renderer.render(scene)
    assert plain.normal is None
    np.testing.assert_array_equal(plain.color, asked.color)
    np.testing.assert_array_equal(plain.depth, asked.depth)
    post = renderer.render(replace(scene, output=replace(scene.output, antialias="post")))
    np.testing.assert_array_equal(post.normal, asked.normal)


def test_scene_file_and_command_line(tmp_path, renderer):
    path = tmp_path / "s.toml"
    path.write_text(
        f"""format = 1
[output]
size = [{SIZE[0]}, {SIZE[1]}]
normal = true
normal_space = "world"
[camera]
eye = [0.0, 0.0, {DIST}]
fovy = {FOVY}
[[objects]]
primitive = {{ kind = "icosphere", subdivisions = 5, radius = {RADIUS} }}
"""
    )
    scene = load_scene(path)
    assert scene.output.normal and scene.output.normal_space == "world"
    n = renderer.render(scene).normal
    npy, png = tmp_path / "n.npy", tmp_path / "n.png"
    args = ["render", str(path), "-o", str(tmp_path / "c.png")]
    assert main([*args, "--normals", str(npy)]) == 0
    np.testing.assert_array_equal(np.load(npy), n)
    assert main([*args, "--normals", str(png)]) == 0
    with PILImage.open(png) as im:
        assert im.mode == "RGBA"
        rgba = np.asarray(im)
    drawn = (n != 0).any(axis=2)
    np.testing.assert_array_equal(rgba[..., 3], np.where(drawn, 255, 0))
    np.testing.assert_array_equal(rgba[..., :3], np.rint((n.astype(np.float64) + 1) * 127.5))
    # the pixel nearest the sphere's center faces the camera: about (128, 128, 255)
    h, w = n.shape[:2]
    assert rgba[h // 2, w // 2, 2] == 255
    assert (abs(rgba[h // 2, w // 2, :2].astype(int) - 128) <= 4).all()
    assert main([*args, "--normals", str(tmp_path / "n.txt")]) != 0
