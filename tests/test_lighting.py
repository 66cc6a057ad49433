"""Rendered pixels against values computed in the test, in float64, from OpenGL 2.1's
equations (section 2.14.1 lighting, 3.10 fog).

Each scene is a square (the format's "plane", two triangles) seen straight on
through an orthographic camera, so every pixel's eye position and normal are
known in closed form:
- flat shading colors each triangle with its last vertex's lit color;
- Gouraud shading interpolates the vertex colors linearly (orthographic view);
- Phong shading lights each pixel center itself.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc.model.materials import GOLD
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
from glsl_fixedfunc.model.transforms import rotate, scale, translate, view_matrix
from glsl_fixedfunc.verify import spec

W = H = 48
EXTENT = 1.25  # the ortho box half-size; the square spans [-1, 1]
EYE_Z = 5.0  # the square lies at z_eye = -5


def square_scene(shading: str = "flat", obj_kw=None, **scene_kw) -> Scene:
    kw_obj = dict(primitive=Primitive.make("plane", size=2.0, subdivisions=1), material=GOLD)
    kw_obj.update(obj_kw or {})
    obj = Object(shading=shading, **kw_obj)
    kw = dict(
        objects=(obj,),
        lights=(Light(position=(0.3, 0.4, 1.0, 0.0)),),
        camera=Camera(
            eye=(0.0, 0.0, EYE_Z),
            projection="ortho",
            ortho=(-EXTENT, EXTENT, -EXTENT, EXTENT),
            near=1.0,
            far=10.0,
        ),
        output=Output(size=(W, H), background=(0.0, 0.0, 0.0, 1.0)),
    )
    kw.update(scene_kw)
    return Scene(**kw)


def pixel_centers():
    """Object-space (x, y) of every pixel center, rows top to bottom."""
    c = (np.arange(W) + 0.5) / W * 2.0 - 1.0
    r = 1.0 - (np.arange(H) + 0.5) / H * 2.0
    x, y = np.meshgrid(c * EXTENT, r * EXTENT)
    return x, y


def inside_mask(margin: float = 0.06):
    """Pixels well inside the square and away from its diagonal (the shared edge)."""
    x, y = pixel_centers()
    inside = (np.abs(x) < 1.0 - margin) & (np.abs(y) < 1.0 - margin)
    off_diag = np.abs(x - y) > margin * 1.5
    return inside & off_diag


def lit(scene: Scene, points: np.ndarray, normals: np.ndarray, back: bool = False):
    """Clamped (primary, secondary) at object-space points of scene.objects[0]."""
    obj = scene.objects[0]
    view = view_matrix(scene.camera)
    mv = view @ np.asarray(obj.matrix)
    V = (np.hstack([points, np.ones((len(points), 1))]) @ mv.T)[:, :3]
    n = spec.eye_normals(obj, mv, normals)
    material = obj.back if back else obj.material
    if back:
        n = -n
    p, s = spec.light_equation(scene, obj, spec.eye_lights(scene, view), material, V, n)
    return np.clip(p, 0, 1), np.clip(s, 0, 1), V


def final(primary, secondary, V, scene):
    c = primary.copy()
    c[:, :3] += secondary[:, :3]
    c = np.clip(c, 0.0, 1.0)
    c = spec.apply_fog(scene.fog, c, np.abs(V[:, 2]))
    return spec.to_unorm8(c)


def expected_flat(scene: Scene) -> np.ndarray:
    """Each triangle in its provoking (last) vertex's color: (1, 1) below the diagonal,
    (-1, 1) above it."""
    pts = np.array([[1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]])
    nrm = np.tile([0.0, 0.0, 1.0], (2, 1))
    p, s, V = lit(scene, pts, nrm)
    colors = final(p, s, V, scene)
    x, y = pixel_centers()
    return np.where((y < x)[..., None], colors[0], colors[1])


def expected_gouraud(scene: Scene) -> np.ndarray:
    corners = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]])
    p, s, V = lit(scene, corners, np.tile([0.0, 0.0, 1.0], (4, 1)))
    x, y = pixel_centers()
    u, v = (x + 1.0) / 2.0, (y + 1.0) / 2.0  # in [0, 1] over the square
    lower = (y < x)[..., None]
    # lower triangle (c0, c1, c2): weights (1-u, u-v, v); upper (c0, c2, c3): (1-v, u, v-u)
    w_lo = np.stack([1 - u, u - v, v, np.zeros_like(u)], -1)
    w_up = np.stack([1 - v, np.zeros_like(u), u, v - u], -1)
    w = np.where(lower, w_lo, w_up)
    prim = np.einsum("hwk,kc->hwc", w, p)
    sec = np.einsum("hwk,kc->hwc", w, s)
    Vz = np.einsum("hwk,k->hw", w, V[:, 2])
    out = final(
        prim.reshape(-1, 4), sec.reshape(-1, 4), np.c_[np.zeros((W * H, 2)), Vz.ravel()], scene
    )
    return out.reshape(H, W, 4)


def expected_phong(scene: Scene) -> np.ndarray:
    x, y = pixel_centers()
    pts = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    # Phong renormalizes the interpolated normal and keeps the length the vertex
    # normals had (all equal here), so every pixel is lit with the vertex normal.
    p, s, V = lit(scene, pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)))
    return final(p, s, V, scene).reshape(H, W, 4)


EXPECTED = {"flat": expected_flat, "gouraud": expected_gouraud, "phong": expected_phong}


def assert_matches(image, expected, mask=None, tol=1):
    mask = inside_mask() if mask is None else mask
    diff = np.abs(image.color.astype(int) - expected.astype(int))[mask]
    worst = int(diff.max())
    assert worst <= tol, f"max difference {worst} LSB over {mask.sum()} pixels"


FEATURES = {
    "directional": {},
    "point": dict(lights=(Light(position=(0.5, 0.8, 1.5, 1.0)),)),
    "point_w2": dict(lights=(Light(position=(1.0, 1.6, 3.0, 2.0)),)),
    "attenuation": dict(
        lights=(
            Light(
                position=(0.2, -0.3, 1.0, 1.0),
                constant_attenuation=0.5,
                linear_attenuation=0.4,
                quadratic_attenuation=0.3,
            ),
        )
    ),
    "spot": dict(
        lights=(
            Light(
                position=(0.0, 0.0, 1.5, 1.0),
                spot_direction=(0.1, 0.0, -1.0),
                spot_cutoff=80.0,
                spot_exponent=3.0,
            ),
        )
    ),
    "local_viewer": dict(light_model=LightModel(local_viewer=True)),
    "separate_specular": dict(
        light_model=LightModel(color_control="separate_specular_color"),
        lights=(Light(position=(0.3, 0.2, 1.0, 0.0), diffuse=(3.0, 3.0, 3.0, 1.0)),),
    ),
    "global_ambient": dict(light_model=LightModel(ambient=(0.6, 0.3, 0.1, 1.0))),
    "light_ambient": dict(lights=(Light(ambient=(0.3, 0.5, 0.2, 1.0), position=(0, 0, 1, 0)),)),
    "two_lights": dict(
        lights=(
            Light(position=(1.0, 0.0, 1.0, 0.0), diffuse=(0.5, 0.1, 0.1, 1)),
            Light(
                position=(-0.5, 0.5, 1.0, 1.0), diffuse=(0.1, 0.6, 0.2, 1), specular=(1, 1, 1, 1)
            ),
        )
    ),
    "eye_light": dict(
        lights=(Light(space="eye", position=(0.5, 0.5, 1.0, 0.0)),),
        camera=Camera(
            eye=(0.0, 0.0, EYE_Z),
            projection="ortho",
            ortho=(-EXTENT, EXTENT, -EXTENT, EXTENT),
            near=1.0,
            far=10.0,
        ),
    ),
}


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("feature", sorted(FEATURES))
def test_feature_against_equations(renderer, shading, feature):
    scene = square_scene(shading, **FEATURES[feature])
    image = renderer.render(scene)
    assert_matches(image, EXPECTED[shading](scene))


OBJECT_FEATURES = {
    "emission": dict(material=replace(GOLD, emission=(0.2, 0.0, 0.3, 1.0))),
    "shininess_0": dict(material=replace(GOLD, shininess=0.0)),
    "shininess_128": dict(material=replace(GOLD, shininess=128.0)),
    "diffuse_alpha": dict(material=replace(GOLD, diffuse=(0.75, 0.61, 0.23, 0.4))),
    "cm_ambient_and_diffuse": dict(
        color=(0.2, 0.7, 0.4, 1.0), color_material="ambient_and_diffuse"
    ),
    "cm_ambient": dict(color=(0.9, 0.1, 0.4, 1.0), color_material="ambient"),
    "cm_diffuse": dict(color=(0.2, 0.3, 0.9, 0.5), color_material="diffuse"),
    "cm_specular": dict(color=(0.1, 0.9, 0.9, 1.0), color_material="specular"),
    "cm_emission": dict(color=(0.3, 0.1, 0.0, 1.0), color_material="emission"),
    "scale_none": dict(matrix=tuple(map(tuple, scale(0.5, 0.5, 0.5)))),
    "scale_normalize": dict(matrix=tuple(map(tuple, scale(0.5, 0.5, 0.5))), normalize="normalize"),
    "scale_rescale": dict(matrix=tuple(map(tuple, scale(0.5, 0.5, 0.5))), normalize="rescale"),
    "nonuniform_none": dict(matrix=tuple(map(tuple, scale(1.0, 1.0, 0.25)))),
    "nonuniform_normalize": dict(
        matrix=tuple(map(tuple, scale(1.0, 1.0, 0.25))), normalize="normalize"
    ),
    "nonuniform_rescale": dict(
        matrix=tuple(map(tuple, scale(1.0, 1.0, 0.25))), normalize="rescale"
    ),
}


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("feature", sorted(OBJECT_FEATURES))
def test_object_feature_against_equations(renderer, shading, feature):
    kw = OBJECT_FEATURES[feature]
    scene = square_scene(shading, obj_kw=kw)
    image = renderer.render(scene)
    expected = EXPECTED[shading](scene)
    mask = inside_mask()
    if "matrix" in kw:  # a scaled square covers less of the image
        s = kw["matrix"][0][0]
        x, y = pixel_centers()
        mask &= (np.abs(x) < s - 0.06) & (np.abs(y) < s - 0.06)
    assert_matches(image, expected, mask)


@pytest.mark.parametrize(
    "mode,kw",
    [
        ("linear", dict(start=2.0, end=8.0)),
        ("exp", dict(density=0.15)),
        ("exp2", dict(density=0.15)),
    ],
)
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_fog(renderer, mode, kw, shading):
    scene = square_scene(shading, fog=Fog(mode=mode, color=(0.2, 0.5, 0.9, 1.0), **kw))
    image = renderer.render(scene)
    assert_matches(image, EXPECTED[shading](scene))
    # the fog visibly changes the picture: z_eye = 5 is well inside the fog
    plain = renderer.render(replace(scene, fog=None))
    assert np.abs(plain.color.astype(int) - image.color.astype(int))[inside_mask()].max() > 20


def test_gold_square_closed_form(renderer):
    """The seed's gold material under a light straight on, by hand: n.L = 1,
    n.h = 1, so C = Acm*Acs + Dcm*1 + Scm*1 (light ambient black, diffuse and specular
    white)."""
    scene = square_scene("flat", lights=(Light(position=(0.0, 0.0, 1.0, 0.0)),))
    image = renderer.render(scene)
    want = [0.25 * 0.2 + 0.75 + 0.63, 0.20 * 0.2 + 0.61 + 0.56, 0.07 * 0.2 + 0.23 + 0.37, 1.0]
    want = [min(1.0, v) for v in want]
    want8 = np.floor(np.array(want) * 255 + 0.5)
    got = image.color[inside_mask()]
    assert np.abs(got.astype(int) - want8).max() <= 1
    assert tuple(image.color[0, 0]) == (0, 0, 0, 255)  # background outside the square


def test_two_sided_back_face(renderer):
    """Rotated 180 degrees about y, the square shows its back. Without two-sided
    lighting it is lit with its front material and front normal (facing away: only
    ambient); with it, with the back material and the negated normal."""
    flip = tuple(map(tuple, rotate(180.0, 0.0, 1.0, 0.0)))
    back = Material(diffuse=(0.1, 0.8, 0.2, 1.0), specular=(0.5, 0.5, 0.5, 1.0), shininess=10.0)
    for two_side in (False, True):
        for shading in ("flat", "gouraud", "phong"):
            scene = square_scene(
                shading,
                obj_kw=dict(matrix=flip, back_material=back),
                light_model=LightModel(two_side=two_side),
                lights=(Light(position=(0.2, 0.3, 1.0, 0.0)),),
            )
            image = renderer.render(scene)
            # the flipped square's visible points are (-x, y) in object space; the
            # eye-space normal is (0, 0, -1) for front lighting
            x, y = pixel_centers()
            pts = np.stack([-x.ravel(), y.ravel(), np.zeros(x.size)], 1)
            p, s, V = lit(scene, pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)), back=two_side)
            # constant normal and directional light, infinite viewer: uniform color
            expected = final(p, s, V, scene).reshape(H, W, 4)
            assert_matches(image, expected, inside_mask())


def test_unlit_object_is_its_color(renderer):
    scene = square_scene("gouraud", obj_kw=dict(lighting=False, color=(0.1, 0.6, 0.3, 0.8)))
    image = renderer.render(scene)
    want = np.floor(np.array([0.1, 0.6, 0.3, 0.8]) * 255 + 0.5)
    assert np.abs(image.color[inside_mask()].astype(int) - want).max() <= 1


def test_object_light_subsets(renderer):
    """Two squares, each lit by one of two lights: each shows only its own light."""
    red = Light(position=(0, 0, 1, 0), diffuse=(1, 0, 0, 1), specular=(0, 0, 0, 1))
    blue = Light(position=(0, 0, 1, 0), diffuse=(0, 0, 1, 1), specular=(0, 0, 0, 1))
    plain = Material(ambient=(0, 0, 0, 1), diffuse=(1, 1, 1, 1))
    quad = Primitive.make("plane", size=1.0, subdivisions=1)
    left = Object(primitive=quad, material=plain, lights=(0,), matrix=_m(translate(-0.6, 0, 0)))
    right = Object(primitive=quad, material=plain, lights=(1,), matrix=_m(translate(0.6, 0, 0)))
    scene = square_scene(lights=(red, blue), objects=(left, right))
    img = renderer.render(scene).color
    assert tuple(img[H // 2, W // 4]) == (255, 0, 0, 255)
    assert tuple(img[H // 2, 3 * W // 4]) == (0, 0, 255, 255)
    # disabling a light takes it away even where an object asks for it
    off = replace(scene, lights=(replace(red, enabled=False), blue))
    img = renderer.render(off).color
    assert tuple(img[H // 2, W // 4]) == (0, 0, 0, 255)


def test_cull_and_front_face(renderer):
    scene = square_scene("flat", obj_kw=dict(cull="back"))
    assert renderer.render(scene).color[H // 2, W // 3, 0] > 0  # front face kept
    culled = square_scene("flat", obj_kw=dict(cull="front"))
    assert tuple(renderer.render(culled).color[H // 2, W // 3]) == (0, 0, 0, 255)
    cw = square_scene("flat", obj_kw=dict(cull="back", front_face="cw"))
    assert tuple(renderer.render(cw).color[H // 2, W // 3]) == (0, 0, 0, 255)


def test_depth_is_window_depth(renderer):
    """An orthographic square at z_eye = -5 with near 1, far 10: window depth
    0.5 * (z_ndc + 1), z_ndc = (-2 z_eye - (f + n)) / (f - n)... = (10 - 11) / 9."""
    image = renderer.render(square_scene("flat"))
    z_ndc = (2 * EYE_Z - 11.0) / 9.0
    want = 0.5 * (z_ndc + 1.0)
    assert abs(float(image.depth[H // 2, W // 3]) - want) < 1e-6
    assert float(image.depth[0, 0]) == 1.0  # cleared depth
    assert image.depth.dtype == np.float32 and image.depth.shape == (H, W)


def test_depth_test_keeps_the_nearest(renderer):
    near = Material(ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1), emission=(1, 0, 0, 1))
    far = Material(ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1), emission=(0, 1, 0, 1))
    quad = Primitive.make("plane", size=2.0, subdivisions=1)
    objs = (
        Object(primitive=quad, material=near, matrix=_m(translate(0, 0, 0.5))),
        Object(primitive=quad, material=far, matrix=_m(translate(0, 0, -0.5))),
    )
    for order in (objs, objs[::-1]):
        img = renderer.render(square_scene(objects=order)).color
        assert tuple(img[H // 2, W // 3]) == (255, 0, 0, 255)


def test_msaa_interior_exact_edges_blended(renderer):
    scene = square_scene("flat", output=Output(size=(W, H), samples=4))
    img = renderer.render(scene)
    assert_matches(img, expected_flat(scene))
    # the square's left edge at x = -1 lies at pixel column (1 - 1/1.25) / 2 * W = 4.8:
    # column 4 is partly covered, so it is a blend strictly between background and square
    col = int((1 - 1 / EXTENT) / 2 * W)
    edge = img.color[H // 4, col, :3].astype(int)
    inner = img.color[H // 4, col + 2, :3].astype(int)
    assert 0 < edge.sum() < inner.sum()


def test_float_target_matches_8bit(renderer):
    scene = square_scene("phong")
    img = renderer.render(scene, float_color=True)
    assert img.float_color is not None and img.float_color.dtype == np.float32
    assert np.isfinite(img.float_color).all()
    requant = np.floor(img.float_color * 255 + 0.5)
    assert np.abs(requant - img.color).max() <= 1


def test_perspective_sphere_center_pixel(renderer):
    """A sphere seen through a perspective camera: at the center pixel the
    surface point and normal are known (0, 0, r) and (0, 0, 1)."""
    scene = Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=5),
                material=GOLD,
                shading="phong",
            ),
        ),
        lights=(Light(position=(0.0, 0.0, 1.0, 0.0)),),
        output=Output(size=(65, 65)),
    )
    img = renderer.render(scene)
    want = [0.25 * 0.2 + 0.75 + 0.63, 0.20 * 0.2 + 0.61 + 0.56, 0.07 * 0.2 + 0.23 + 0.37]
    want8 = np.floor(np.clip(want, 0, 1) * 255 + 0.5)
    assert np.abs(img.color[32, 32, :3].astype(int) - want8).max() <= 1
    assert math.isclose(float(img.depth[32, 32]), _window_depth(scene, -2.0), abs_tol=2e-4)


def _window_depth(scene: Scene, z_eye: float) -> float:
    n, f = scene.camera.near, scene.camera.far
    z_clip = (f + n) / (n - f) * z_eye + 2 * f * n / (n - f)
    return 0.5 * (z_clip / -z_eye + 1.0)


def _m(a):
    return tuple(map(tuple, a))


@pytest.mark.parametrize("space", ["world", "eye"])
def test_light_space_world_vs_eye(renderer, space):
    """With the camera rolled 180 degrees about its axis (up = -y) the picture turns
    upside down. A world light turns with the world, an eye light stays with the
    camera: the expected image follows the light's modelview in each case."""
    light = Light(space=space, position=(0.6, 0.5, 1.2, 1.0), specular=(1, 1, 1, 1))
    camera = Camera(
        eye=(0.0, 0.0, EYE_Z),
        up=(0.0, -1.0, 0.0),
        projection="ortho",
        ortho=(-EXTENT, EXTENT, -EXTENT, EXTENT),
        near=1.0,
        far=10.0,
    )
    scene = square_scene("phong", lights=(light,), camera=camera)
    image = renderer.render(scene)
    x, y = pixel_centers()
    # pixel (r, c) shows the object point (-x, -y)
    pts = np.stack([-x.ravel(), -y.ravel(), np.zeros(x.size)], 1)
    p, s, V = lit(scene, pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)))
    expected = final(p, s, V, scene).reshape(H, W, 4)
    assert_matches(image, expected, inside_mask())
    other = replace(light, space="eye" if space == "world" else "world")
    moved = renderer.render(replace(scene, lights=(other,)))
    assert np.abs(moved.color.astype(int) - image.color.astype(int)).max() > 30


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("feature", ["attenuation", "spot"])
def test_shininess_zero_with_attenuation_and_spot(renderer, shading, feature):
    """Shininess 0: the specular factor is 1 wherever n.L > 0, for attenuated and
    spot lights too (where Mesa departs, see test_against_legacy.py)."""
    scene = square_scene(
        shading, obj_kw=dict(material=replace(GOLD, shininess=0.0)), **FEATURES[feature]
    )
    assert_matches(renderer.render(scene), EXPECTED[shading](scene))


# The plane turned about y so that its eye-space normal is (0.6, 0, -0.8), lit by
# an eye-space directional light (1, 0, 0): n.L = 0.6 > 0 and, with the viewer at
# infinity, h = (1, 0, 1) / sqrt 2 and n.h = -0.2 / sqrt 2 < 0 at every point.
TILTED_PLANE = (
    (-0.8, 0.0, 0.6, 0.0),
    (0.0, 1.0, 0.0, 0.0),
    (-0.6, 0.0, -0.8, 0.0),
    (0.0, 0.0, 0.0, 1.0),
)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_shininess_zero_where_n_dot_h_is_not_positive(renderer, shading):
    """Shininess 0 with n.h <= 0 < n.L over the whole surface: the specular factor
    is 0^0 = 1 there (section 2.14.1), so with no ambient or diffuse reflection
    every covered pixel is exactly the specular product 0.6 (153 of 255, away
    from a rounding boundary, so Gouraud's interpolation cannot move it). (GLSL's pow(0, 0) is
    undefined; llvmpipe gives 0. Mesa's fixed-function pipeline gives 1 here too:
    tests/test_compare_departures.py.)"""
    material = Material(
        ambient=(0.0, 0.0, 0.0, 1.0),
        diffuse=(0.0, 0.0, 0.0, 1.0),
        specular=(0.6, 0.6, 0.6, 1.0),
        shininess=0.0,
    )
    light = Light(space="eye", position=(1.0, 0.0, 0.0, 0.0))
    scene = Scene(
        objects=(
            Object(
                primitive=Primitive.make("plane", size=2.0, subdivisions=4),
                material=material,
                matrix=TILTED_PLANE,
                shading=shading,
            ),
        ),
        lights=(light,),
        output=Output(size=(W, H)),
    )
    # the case's premise, in float64: n.L > 0 and n.h <= 0
    n = np.array([0.6, 0.0, -0.8])
    h = np.array([1.0, 0.0, 1.0]) / math.sqrt(2.0)
    assert n @ np.array([1.0, 0.0, 0.0]) > 0.0 >= n @ h
    image = renderer.render(scene, float_color=True)
    covered = image.depth < 1.0
    assert covered.mean() > 0.3, "the pixels this test is about must exist"
    rgb = image.float_color[covered][:, :3]
    np.testing.assert_allclose(rgb, 0.6, rtol=0, atol=1e-6)
    assert (image.color[covered][:, :3] == 153).all()
