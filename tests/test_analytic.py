"""The analytic ground truth: exact surfaces, ray-cast.

Every shading mode of the GLSL renderer must approach it as the tessellation
grows; where the mesh is exact (a plane) Phong shading must equal it; point
values and depths are checked against closed forms and fine meshes.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.materials import BLUE_BACK, GOLD
from glsl_fixedfunc.model.scene import (
    Camera,
    Fog,
    Light,
    LightModel,
    Object,
    Output,
    Primitive,
    Scene,
)
from glsl_fixedfunc.model.transforms import rotate, scale, translate
from glsl_fixedfunc.verify.analytic import AnalyticRenderer, torus_hits

LIGHTS = (
    Light(position=(1.0, 1.0, 1.0, 0.0)),
    Light(
        position=(-2.0, 1.0, 2.0, 1.0),
        diffuse=(0.5, 0.5, 0.8, 1.0),
        specular=(1.0, 1.0, 1.0, 1.0),
    ),
)
PERSPECTIVE = Camera(eye=(0.3, 0.4, 3.2), fovy=45.0, near=0.5, far=20.0)


def _m(m: np.ndarray) -> tuple:
    return tuple(map(tuple, m))


@pytest.fixture(scope="module")
def analytic():
    with AnalyticRenderer() as a:
        yield a


def mean_error_lsb(ours, truth) -> float:
    """Mean absolute RGB error in LSB over pixels both images cover, from the float
    colors."""
    both = (ours.depth < 1.0) & (truth.depth < 1.0)
    diff = np.abs(ours.float_color[..., :3] - truth.float_color[..., :3])[both]
    return float(diff.mean() * 255.0)


# ------------------------------------------------------------- convergence


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_error_falls_as_tessellation_rises(renderer, analytic, mode):
    """Icosphere subdivisions 1 to 5: each level's error against the exact sphere is
    well below the previous one's (flat shading halves it, the smooth modes
    quarter it, as the facets' size halves)."""

    def scene(subdivisions: int) -> Scene:
        return Scene(
            objects=(
                Object(
                    primitive=Primitive.make("icosphere", subdivisions=subdivisions),
                    material=GOLD,
                    shading=mode,
                    matrix=_m(rotate(50.0, 1.0, 0.5, 0.0)),
                ),
            ),
            lights=LIGHTS,
            camera=PERSPECTIVE,
            output=Output(size=(96, 96)),
        )

    truth = analytic.render(scene(1))  # the exact sphere does not depend on the level
    errors = [
        mean_error_lsb(renderer.render(scene(k), float_color=True), truth) for k in range(1, 6)
    ]
    for coarse, fine in zip(errors, errors[1:]):
        assert fine < 0.7 * coarse, f"{mode}: errors {errors}"
    final = {"flat": 2.0, "gouraud": 0.3, "phong": 0.15}[mode]
    assert errors[-1] < final, f"{mode}: errors {errors}"


# ------------------------------------------------------------- point checks


def test_sphere_center_pixel_is_the_closed_form(analytic):
    """The ray through the middle pixel of an odd-sized image hits the unit sphere
    at (0, 0, 1) with normal (0, 0, 1), 2 units in front of the eye."""
    near, far = 0.5, 10.0
    scene = Scene(
        objects=(Object(primitive=Primitive.make("icosphere"), material=GOLD),),
        lights=(
            Light(position=(0.3, 0.4, 1.0, 0.0)),
            Light(
                position=(0.0, 0.0, 5.0, 1.0),
                diffuse=(0.5, 0.5, 0.5, 1.0),
                specular=(1.0, 1.0, 1.0, 1.0),
                linear_attenuation=0.1,
            ),
        ),
        camera=Camera(eye=(0.0, 0.0, 3.0), near=near, far=far),
        output=Output(size=(65, 65)),
    )
    img = analytic.render(scene)
    # light 0: directional, white; half vector with the infinite viewer
    L = np.array([0.3, 0.4, 1.0]) / math.sqrt(1.25)
    h = (L + [0.0, 0.0, 1.0]) / np.linalg.norm(L + [0.0, 0.0, 1.0])
    amb, dif, spc = (np.array(c[:3]) for c in (GOLD.ambient, GOLD.diffuse, GOLD.specular))
    expected = amb * 0.2 + dif * L[2] + spc * h[2] ** GOLD.shininess
    # light 1: 4 units straight above the point, attenuation 1 / (1 + 0.1 * 4)
    expected = expected + (dif * 0.5 + spc * 1.0) / 1.4
    expected = np.clip(expected, 0.0, 1.0)
    np.testing.assert_allclose(img.float_color[32, 32, :3], expected, atol=1e-6)
    assert img.float_color[32, 32, 3] == 1.0
    # window depth of z_eye = -2 under gluPerspective
    z = -2.0
    z_ndc = ((far + near) / (near - far) * z + 2.0 * far * near / (near - far)) / -z
    assert img.depth[32, 32] == pytest.approx((z_ndc + 1.0) / 2.0, abs=1e-7)


@pytest.mark.parametrize("camera", ["perspective", "ortho"])
@pytest.mark.parametrize("two_side", [False, True])
def test_plane_equals_phong(renderer, analytic, camera, two_side):
    """A plane is exact at any tessellation: Phong shading of its two triangles is
    the analytic image to 1 LSB (spot, attenuation, local viewer, separate
    specular, rescaled normals, fog; seen from the back when two-sided)."""
    cam = (
        Camera(eye=(0.5, -1.5, 2.5))
        if camera == "perspective"
        else Camera(
            eye=(0.5, -1.5, 2.5), projection="ortho", ortho=(-1.4, 1.4, -1.4, 1.4), near=0.5, far=8
        )
    )
    angle = 200.0 if two_side else 70.0
    scene = Scene(
        objects=(
            Object(
                primitive=Primitive.make("plane", size=2.0, subdivisions=1),
                material=GOLD,
                back_material=BLUE_BACK,
                shading="phong",
                normalize="rescale",
                matrix=_m(rotate(angle, 1.0, 0.3, 0.0) @ scale(1.3, 1.3, 1.3)),
            ),
        ),
        lights=(
            Light(
                position=(0.5, 0.2, 1.5, 1.0),
                spot_direction=(0.0, 0.0, -1.0),
                spot_cutoff=60.0,
                spot_exponent=4.0,
                linear_attenuation=0.3,
            ),
            Light(position=(1.0, 1.0, 1.0, 0.0), diffuse=(0.3, 0.3, 0.3, 1.0)),
        ),
        light_model=LightModel(
            two_side=two_side, local_viewer=True, color_control="separate_specular_color"
        ),
        fog=Fog(mode="linear", start=1.0, end=6.0),
        camera=cam,
        output=Output(size=(96, 80)),
    )
    ours = renderer.render(scene)
    truth = analytic.render(scene)
    both = (ours.depth < 1.0) & (truth.depth < 1.0)
    assert both.sum() > 1500
    assert ((ours.depth < 1.0) != (truth.depth < 1.0)).mean() < 0.002
    diff = np.abs(ours.color.astype(int) - truth.color.astype(int))[both]
    assert diff.max() <= 1
    assert np.abs(ours.depth - truth.depth)[both].max() < 1e-6


@pytest.mark.parametrize(
    "primitive, sagitta",
    [
        (
            Primitive.make(
                "torus", major_radius=0.8, minor_radius=0.3, major_segments=256, minor_segments=128
            ),
            0.3 * (1.0 - math.cos(math.pi / 128)) + 1.1 * (1.0 - math.cos(math.pi / 256)),
        ),
        (
            Primitive.make("cylinder", radius=0.6, height=1.0, segments=512),
            0.6 * (1.0 - math.cos(math.pi / 512)),
        ),
    ],
    ids=["torus", "cylinder"],
)
def test_hit_depth_matches_fine_mesh(renderer, analytic, primitive, sagitta):
    """Orthographic, so window depth is linear in z_eye: the fine mesh lies within
    its chords' sagitta of the exact surface, more along grazing rays."""
    near, far = 1.0, 7.0
    scene = Scene(
        objects=(Object(primitive=primitive, matrix=_m(rotate(50.0, 1.0, 0.5, 0.0))),),
        camera=Camera(
            eye=(0.0, 0.0, 4.0),
            projection="ortho",
            ortho=(-1.3, 1.3, -1.3, 1.3),
            near=near,
            far=far,
        ),
        output=Output(size=(128, 128)),
    )
    mesh = renderer.render(scene)
    truth = analytic.render(scene)
    both = (mesh.depth < 1.0) & (truth.depth < 1.0)
    assert ((mesh.depth < 1.0) != (truth.depth < 1.0)).mean() < 0.002
    dz = np.abs(mesh.depth - truth.depth)[both].astype(np.float64) * (far - near)
    assert np.median(dz) < 2.0 * sagitta
    assert np.quantile(dz, 0.95) < 10.0 * sagitta


@pytest.mark.parametrize(
    "variant",
    [
        {"cull": "front"},
        {"cull": "back"},
        {"matrix": _m(scale(-1.0, 1.0, 1.0))},
        {"matrix": _m(scale(-1.0, 1.0, 1.0)), "cull": "back"},
        {"front_face": "cw"},
        {"matrix": _m(scale(1.5, 0.7, 1.0)), "normalize": "none"},
    ],
    ids=["cull_front", "cull_back", "mirrored", "mirrored_cull_back", "cw", "scaled_none"],
)
def test_facing_and_normals_match_fine_mesh(renderer, analytic, variant):
    """Facing, culling and two-sided lighting of the exact surface as GL decides
    them for a mesh: a fine icosphere agrees with the exact sphere (the inside
    back faces once the front is culled, mirrors swapping facing, unnormalized
    normals under a scale)."""
    base = Object(
        primitive=Primitive.make("icosphere", subdivisions=5),
        material=GOLD,
        back_material=BLUE_BACK,
        shading="phong",
    )
    for camera in (
        PERSPECTIVE,
        Camera(
            eye=(0.3, 0.4, 3.2), projection="ortho", ortho=(1.3, -1.3, -1.3, 1.3), near=1, far=8
        ),
    ):
        scene = Scene(
            objects=(replace(base, **variant),),
            lights=(Light(position=(1.0, 1.0, 2.0, 0.0), specular=(1.0, 1.0, 1.0, 1.0)),),
            light_model=LightModel(two_side=True),
            camera=camera,
            output=Output(size=(64, 64)),
        )
        ours = renderer.render(scene, float_color=True)
        truth = analytic.render(scene)
        assert ((ours.depth < 1.0) != (truth.depth < 1.0)).mean() < 0.003
        assert mean_error_lsb(ours, truth) < 0.5


# ----------------------------------------------------------------- surfaces


def test_torus_roots_are_exact():
    """Along the x axis the torus (R = 1, r = 0.25) is crossed at |x| = 0.75 and
    1.25; random rays' hits lie on the surface to rounding."""
    o = np.array([[-5.0, 0.0, 0.0], [1.0, 0.0, -3.0]])
    d = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    t = np.sort(torus_hits(o, d, 1.0, 0.25).t, axis=1)
    np.testing.assert_allclose(t[0], [3.75, 4.25, 5.75, 6.25], atol=1e-12)
    np.testing.assert_allclose(t[1, :2], [2.75, 3.25], atol=1e-12)
    assert np.isnan(t[1, 2:]).all()

    rng = np.random.default_rng(0)
    o = rng.uniform(-3.0, 3.0, (5000, 3))
    d = rng.normal(size=(5000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t = torus_hits(o, d, 1.0, 0.3).t
    assert np.isfinite(t).sum() > 500
    p = o[:, None] + t[..., None] * d[:, None]
    rho = np.hypot(p[..., 0], p[..., 1])
    dist = np.abs(np.hypot(rho - 1.0, p[..., 2]) - 0.3)
    assert np.nanmax(dist) < 1e-12


@pytest.mark.parametrize("kind", ["icosphere", "uv_sphere", "plane", "torus", "cylinder"])
def test_every_exact_kind_renders(analytic, kind):
    scene = Scene(
        objects=(Object(primitive=Primitive.make(kind), material=GOLD),),
        lights=LIGHTS,
        camera=Camera(eye=(0.5, 1.5, 3.0)),
        output=Output(size=(32, 32)),
    )
    img = analytic.render(scene)
    assert (img.depth < 1.0).sum() > 50
    assert img.float_color is not None and img.float_color.dtype == np.float32


def test_objects_depth_tested_in_order(analytic):
    """A sphere in front of a plane hides it; the plane around it shows."""
    scene = Scene(
        objects=(
            Object(primitive=Primitive.make("plane", size=4.0), lighting=False, color=(1, 0, 0, 1)),
            Object(
                primitive=Primitive.make("icosphere", radius=0.5),
                lighting=False,
                color=(0, 1, 0, 1),
                matrix=_m(translate(0.0, 0.0, 0.5)),
            ),
        ),
        camera=Camera(eye=(0.0, 0.0, 3.0)),
        output=Output(size=(33, 33)),
    )
    img = analytic.render(scene)
    assert tuple(img.color[16, 16]) == (0, 255, 0, 255)
    assert tuple(img.color[2, 2]) == (255, 0, 0, 255)


def test_surfaces_without_an_exact_form_are_refused(analytic):
    sphere = Object(primitive=Primitive.make("icosphere"))
    box = Object(primitive=Primitive.make("box"))
    with pytest.raises(SceneError) as e:
        analytic.render(Scene(objects=(sphere, box)))
    assert "objects[1].primitive" in str(e.value)
    assert "an exact surface (icosphere, uv_sphere, plane, torus, cylinder)" in str(e.value)
    with pytest.raises(SceneError) as e:
        analytic.render(Scene(objects=(Object(mesh="scenes/meshes/open_tube.obj"),)))
    assert "objects[0].primitive" in str(e.value)
