"""The float64 reference rasterizer against the GLSL renderer (llvmpipe here).

Coverage is compared pixel for pixel (a pixel is covered where the depth buffer
is below its clear value 1), colors within 1 LSB where both cover; each scene
must cover at least the share of the frame it was measured to cover, less a
little, so that two empty images cannot agree. The fill convention is pinned
down on squares whose edges run exactly through pixel centers.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc.geometry.triangles import build_mesh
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
from glsl_fixedfunc.verify.reference import ReferenceRenderer, clip_triangles, edge_includes_ties

SIZE = 128
MODES = ("flat", "gouraud", "phong")


CAMERAS = {
    "perspective": Camera(eye=(0.3, 0.4, 3.2), fovy=45.0, near=0.5, far=20.0),
    "ortho": Camera(
        eye=(0.0, 0.0, 4.0), projection="ortho", ortho=(-1.3, 1.3, -1.3, 1.3), near=1.0, far=10.0
    ),
}


def _m(m: np.ndarray) -> tuple:
    return tuple(map(tuple, m))


def gold_sphere(camera: Camera) -> Scene:
    """Icosphere subdivision 3, gold, a directional and a positional light."""
    return Scene(
        objects=(Object(primitive=Primitive.make("icosphere", subdivisions=3), material=GOLD),),
        lights=(
            Light(position=(1.0, 1.0, 1.0, 0.0)),
            Light(
                position=(-2.0, 1.0, 2.0, 1.0),
                diffuse=(0.5, 0.5, 0.8, 1.0),
                specular=(1.0, 1.0, 1.0, 1.0),
            ),
        ),
        camera=camera,
        output=Output(size=(SIZE, SIZE)),
    )


def spot_torus(camera: Camera) -> Scene:
    """A tilted torus under a spotlight, with linear fog."""
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("torus", major_radius=0.8, minor_radius=0.3),
                material=GOLD,
                matrix=_m(rotate(60.0, 1.0, 0.3, 0.0)),
            ),
        ),
        lights=(
            Light(
                position=(0.0, 0.0, 2.0, 1.0),
                spot_direction=(0.0, 0.0, -1.0),
                spot_cutoff=30.0,
                spot_exponent=8.0,
                specular=(1.0, 1.0, 1.0, 1.0),
            ),
        ),
        fog=Fog(mode="linear", start=2.0, end=5.0, color=(0.2, 0.3, 0.4, 1.0)),
        camera=camera,
        output=Output(size=(SIZE, SIZE)),
    )


def back_plane(camera: Camera) -> Scene:
    """A tilted plane seen from the back: attenuated point light, two-sided lighting."""
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("plane", size=2.0, subdivisions=3),
                material=GOLD,
                back_material=BLUE_BACK,
                matrix=_m(rotate(130.0, 1.0, 0.2, 0.0) @ scale(1.0, 0.8, 1.0)),
            ),
        ),
        lights=(
            Light(
                position=(0.5, -1.5, -1.0, 1.0),
                linear_attenuation=0.2,
                quadratic_attenuation=0.3,
                specular=(1.0, 1.0, 1.0, 1.0),
            ),
        ),
        light_model=LightModel(two_side=True),
        camera=camera,
        output=Output(size=(SIZE, SIZE)),
    )


def mixed(camera: Camera) -> Scene:
    """Several objects (depth test between them), culling, an unlit box, separate
    specular color and a local viewer."""
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("uv_sphere", rings=16, segments=24, radius=0.6),
                material=GOLD,
                matrix=_m(translate(-0.4, 0.0, 0.0)),
            ),
            Object(
                primitive=Primitive.make("cylinder", radius=0.4, height=1.2, segments=20),
                matrix=_m(translate(0.5, 0.1, -0.2) @ rotate(70.0, 1.0, 0.0, 0.0)),
                cull="back",
            ),
            Object(
                primitive=Primitive.make("box", extents=(0.5, 0.5, 0.5)),
                matrix=_m(translate(0.2, -0.6, 0.4) @ rotate(30.0, 1.0, 1.0, 0.0)),
                lighting=False,
                color=(0.9, 0.2, 0.2, 1.0),
            ),
            Object(
                primitive=Primitive.make("plane", size=6.0, subdivisions=8),
                matrix=_m(translate(0.0, -1.0, 0.0) @ rotate(-90.0, 1.0, 0.0, 0.0)),
            ),
        ),
        lights=(Light(position=(1.0, 1.0, 1.0, 0.0)), Light(position=(-2.0, 1.0, 2.0, 1.0))),
        light_model=LightModel(color_control="separate_specular_color", local_viewer=True),
        camera=camera,
        output=Output(size=(SIZE, SIZE)),
    )


SCENES = {
    "gold_sphere": gold_sphere,
    "spot_torus": spot_torus,
    "back_plane": back_plane,
    "mixed": mixed,
}

COVERS = {
    ("gold_sphere", "perspective"): 0.47,
    ("gold_sphere", "ortho"): 0.45,
    ("spot_torus", "perspective"): 0.33,
    ("spot_torus", "ortho"): 0.33,
    ("back_plane", "perspective"): 0.33,
    ("back_plane", "ortho"): 0.29,
    ("mixed", "perspective"): 0.61,
    ("mixed", "ortho"): 0.34,
}
"""The least share of the frame each scene covers (covered in either image):
measured 0.480, 0.463, 0.341, 0.341, 0.337, 0.304, 0.626 and 0.352 at 128x128,
less about 0.01."""


@pytest.fixture(scope="module")
def reference():
    with ReferenceRenderer() as ref:
        yield ref


def covered_share(ours, theirs) -> float:
    """The share of the frame covered in either image."""
    return float(((ours.depth < 1.0) | (theirs.depth < 1.0)).mean())


def agreement(ours, theirs) -> tuple[float, float]:
    """(share of the pixels covered in either image that both cover, share of
    the pixels covered by both whose colors are within 1 LSB on every channel).
    Two images that cover nothing have nothing to agree on: an AssertionError."""
    a = ours.depth < 1.0
    b = theirs.depth < 1.0
    either, both = a | b, a & b
    if not either.any():
        raise AssertionError("neither image covers a pixel: nothing to compare")
    same_coverage = float(both.sum() / either.sum())
    diff = np.abs(ours.color.astype(int) - theirs.color.astype(int)).max(axis=2)
    within = float((diff[both] <= 1).mean()) if both.any() else 0.0
    return same_coverage, within


@pytest.mark.parametrize("camera", list(CAMERAS))
@pytest.mark.parametrize("name", list(SCENES))
@pytest.mark.parametrize("mode", MODES)
def test_agrees_with_glsl(renderer, reference, name, camera, mode):
    scene = SCENES[name](CAMERAS[camera]).with_shading(mode)
    ours = renderer.render(scene)
    theirs = reference.render(scene)
    assert covered_share(ours, theirs) >= COVERS[name, camera]
    same_coverage, within = agreement(ours, theirs)
    assert same_coverage >= 0.999, f"coverage identical on only {same_coverage:.4%}"
    assert within >= 0.999, f"only {within:.4%} of covered pixels within 1 LSB"


@pytest.mark.parametrize("camera", list(CAMERAS))
@pytest.mark.parametrize("name", list(SCENES))
@pytest.mark.parametrize("mode", ("flat", "gouraud"))
def test_agrees_with_mesa(oracle, reference, name, camera, mode):
    """The reference and Mesa's own fixed-function pipeline, independent of each
    other and of the GLSL path, agree on flat and Gouraud shading."""
    scene = SCENES[name](CAMERAS[camera]).with_shading(mode)
    ours, mesa = reference.render(scene), oracle.render(scene)
    assert covered_share(ours, mesa) >= COVERS[name, camera]
    same_coverage, within = agreement(ours, mesa)
    assert same_coverage >= 0.999, f"coverage identical on only {same_coverage:.4%}"
    assert within >= 0.999, f"only {within:.4%} of covered pixels within 1 LSB"


def test_near_plane_clipping(renderer, reference):
    """A floor crossing the near plane (clipped) under exp fog, seen from inside."""
    floor = Object(
        primitive=Primitive.make("plane", size=20.0, subdivisions=5),
        material=GOLD,
        matrix=_m(translate(0.0, -0.5, 0.0) @ rotate(-90.0, 1.0, 0.0, 0.0)),
    )
    scene = Scene(
        objects=(floor,),
        lights=(Light(position=(1.0, 1.0, 1.0, 0.0)),),
        camera=Camera(eye=(0.0, 0.0, 0.0), target=(0.0, -0.2, -1.0), near=0.5, far=8.0),
        fog=Fog(mode="exp", density=0.3),
        output=Output(size=(SIZE, SIZE)),
    )
    for mode in MODES:
        s = scene.with_shading(mode)
        ours, theirs = renderer.render(s), reference.render(s)
        assert covered_share(ours, theirs) >= 0.65  # measured 0.664: the floor below the horizon
        same_coverage, within = agreement(ours, theirs)
        assert same_coverage >= 0.999
        assert within >= 0.999


def _behind_the_camera(scene: Scene) -> Scene:
    """``scene`` with the camera turned round: every object behind it."""
    cam = scene.camera
    target = tuple(2.0 * e - t for e, t in zip(cam.eye, cam.target))
    return replace(scene, camera=replace(cam, target=target))


@pytest.mark.parametrize("name", list(SCENES))
def test_nothing_drawn_is_no_agreement(renderer, reference, oracle, name):
    """With the objects behind the camera no renderer draws a pixel, and the
    comparison fails instead of finding the two empty frames alike."""
    scene = _behind_the_camera(SCENES[name](CAMERAS["perspective"])).with_shading("gouraud")
    images = [r.render(scene) for r in (renderer, reference, oracle)]
    for img in images:
        assert not (img.depth < 1.0).any()
    for ours, theirs in ((images[0], images[1]), (images[1], images[2])):
        assert covered_share(ours, theirs) == 0.0
        with pytest.raises(AssertionError, match="neither image covers a pixel"):
            agreement(ours, theirs)


def test_clipping_keeps_barycentric_blends():
    """Every vertex clipping makes is the blend of the triangle's vertices its
    barycentric weights say, and lies inside every plane."""
    rng = np.random.default_rng(3)
    clip = rng.uniform(-3.0, 3.0, (200, 3, 4))
    clip[..., 3] = rng.uniform(0.2, 2.0, (200, 3))
    out, bary, src = clip_triangles(clip, 64, 64)
    assert np.all(np.diff(src) >= 0), "draw order is kept"
    np.testing.assert_allclose(bary.sum(axis=2), 1.0, atol=1e-12)
    blended = np.einsum("skj,sjc->skc", bary, clip[src])
    np.testing.assert_allclose(out, blended, atol=1e-9)
    x, y, z, w = np.moveaxis(out, -1, 0)
    assert np.all(z >= -w - 1e-9) and np.all(z <= w + 1e-9)


# ------------------------------------------------------------ fill convention

W = 32


def _pixel_scene(*objects: Object, size: tuple[int, int] = (W, W)) -> Scene:
    """An orthographic view in which one unit is one pixel and window (0, 0) is the
    bottom-left corner."""
    w, h = size
    return Scene(
        objects=objects,
        lights=(Light(),),
        camera=Camera(
            eye=(w / 2.0, h / 2.0, 5.0),
            target=(w / 2.0, h / 2.0, 0.0),
            projection="ortho",
            ortho=(-w / 2.0, w / 2.0, -h / 2.0, h / 2.0),
            near=1.0,
            far=10.0,
        ),
        output=Output(size=size),
    )


def _rect(x0: float, y0: float, x1: float, y1: float, subdivisions: int = 1, **kw) -> Object:
    """An unlit rectangle with corners at window (x0, y0) and (x1, y1)."""
    m = translate((x0 + x1) / 2.0, (y0 + y1) / 2.0, 0.0) @ scale(x1 - x0, y1 - y0, 1.0)
    return Object(
        primitive=Primitive.make("plane", size=1.0, subdivisions=subdivisions),
        lighting=False,
        matrix=_m(m),
        **kw,
    )


def _window_coverage(image) -> np.ndarray:
    """Coverage indexed [window x, window y] (y up)."""
    return (image.depth < 1.0)[::-1].T


def test_edges_through_pixel_centers_follow_left_bottom_rule(renderer, reference):
    """A square from window 8.5 to 24.5: its edges run through the centers of
    columns and rows 8 and 24. Left and bottom edges keep those pixels, right and
    top edges do not: columns and rows 8 to 23. Both renderers agree."""
    scene = _pixel_scene(_rect(8.5, 8.5, 24.5, 24.5, subdivisions=4))
    expected = np.zeros((W, W), bool)
    expected[8:24, 8:24] = True
    for r in (renderer, reference):
        cov = _window_coverage(r.render(scene))
        np.testing.assert_array_equal(cov, expected)


@pytest.mark.parametrize(
    "transform",
    [
        np.eye(4),
        rotate(90.0, 0.0, 0.0, 1.0),
        rotate(180.0, 0.0, 0.0, 1.0),
        scale(-1.0, 1.0, 1.0),
        rotate(45.0, 0.0, 0.0, 1.0),
    ],
    ids=["as_built", "rot90", "rot180", "mirrored", "rot45"],
)
def test_coverage_identical_on_adversarial_squares(renderer, reference, transform):
    """Squares and diamonds with vertices on pixel centers, subdivided so that
    shared edges (horizontal, vertical, diagonal) run through pixel centers."""
    m = translate(16.5, 16.5, 0.0) @ transform @ translate(-16.5, -16.5, 0.0)
    base = _rect(6.5, 6.5, 26.5, 26.5, subdivisions=5)
    obj = replace(base, matrix=_m(m @ np.asarray(base.matrix)))
    for face in ("ccw", "cw"):
        scene = _pixel_scene(replace(obj, front_face=face))
        a = _window_coverage(renderer.render(scene))
        b = _window_coverage(reference.render(scene))
        np.testing.assert_array_equal(a, b)


def test_shared_edge_pixels_drawn_once(reference, renderer):
    """Two rectangles sharing a vertical and a horizontal edge through pixel
    centers: their coverages do not overlap and together make the whole."""
    whole = _window_coverage(reference.render(_pixel_scene(_rect(4.5, 4.5, 20.5, 20.5))))
    for split in ("x", "y"):
        if split == "x":
            a_obj, b_obj = _rect(4.5, 4.5, 12.5, 20.5), _rect(12.5, 4.5, 20.5, 20.5)
        else:
            a_obj, b_obj = _rect(4.5, 4.5, 20.5, 10.5), _rect(4.5, 10.5, 20.5, 20.5)
        for r in (reference, renderer):
            a = _window_coverage(r.render(_pixel_scene(a_obj)))
            b = _window_coverage(r.render(_pixel_scene(b_obj)))
            assert not (a & b).any()
            np.testing.assert_array_equal(a | b, whole)


def test_edge_rule_function():
    """Counter-clockwise (y up): left edges run down, bottom edges run in +x."""
    dx = np.array([0, 0, 1, -1, 1, -1])
    dy = np.array([-1, 1, 0, 0, -1, 1])
    assert edge_includes_ties(dx, dy).tolist() == [True, False, True, False, True, False]


# -------------------------------------------------------------------- the API


def test_image_fields(reference):
    scene = gold_sphere(CAMERAS["perspective"])
    img = reference.render(scene)
    assert img.color.shape == (SIZE, SIZE, 4) and img.color.dtype == np.uint8
    assert img.depth.shape == (SIZE, SIZE) and img.depth.dtype == np.float32
    assert img.float_color is not None and img.float_color.dtype == np.float32
    q = np.floor(np.clip(img.float_color.astype(np.float64), 0, 1) * 255.0 + 0.5)
    assert np.abs(q - img.color).max() <= 1  # float32 rounding at a .5 boundary at most
    bg = img.depth == 1.0
    assert (img.color[bg] == (0, 0, 0, 255)).all()


def test_samples_ignored(reference):
    """Single-sampled whatever output.samples says."""
    scene = gold_sphere(CAMERAS["ortho"])
    msaa = replace(scene, output=replace(scene.output, samples=4))
    a, b = reference.render(scene), reference.render(msaa)
    np.testing.assert_array_equal(a.color, b.color)
    assert reference.last_notes


def test_context_manager_and_close():
    """The reference holds no resources: closing (twice) is harmless and it still
    renders afterwards."""
    scene = Scene(output=Output(size=(8, 6), background=(0.2, 0.4, 0.6, 1.0)))
    with ReferenceRenderer() as r:
        img = r.render(scene)
    assert img.color.shape == (6, 8, 4)
    assert (img.color == (51, 102, 153, 255)).all()  # the background, nothing drawn
    r.close()
    r.close()
    assert np.array_equal(r.render(scene).color, img.color)


def test_20k_triangles(reference):
    """256x256, an icosphere of 20480 triangles and a floor, Phong shading: every
    triangle rasterized (how long it takes is the benchmark's business)."""
    scene = Scene(
        objects=(
            Object(primitive=Primitive.make("icosphere", subdivisions=5), material=GOLD),
            Object(
                primitive=Primitive.make("plane", size=6.0, subdivisions=8),
                matrix=_m(translate(0.0, -1.0, 0.0) @ rotate(-90.0, 1.0, 0.0, 0.0)),
            ),
        ),
        camera=CAMERAS["perspective"],
        output=Output(size=(256, 256)),
        shading="phong",
    )
    assert sum(build_mesh(o, "phong").triangle_count for o in scene.objects) > 20000
    img = reference.render(scene)
    assert (img.depth < 1.0).sum() > 20000
    assert np.isfinite(img.float_color).all()
