"""output.antialias = "post": the screen-space filter over geometric edges.

The reference is independent of the renderer: the exact coverage of each pixel
by a rotated square, integrated numerically in float64 (256 samples a pixel).
The filter must bring edge pixels closer to it than the single-sampled image
is, and leave every other pixel, and the depth, exactly as drawn."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc.model.scene import Camera, Object, Output, Primitive, Scene
from glsl_fixedfunc.verify.compare import compare

SIZE = 64
HALF = 0.6  # the square's half side, in NDC (ortho camera over [-1, 1])
ANGLE = math.radians(10.0)


def _square_scene(antialias: str = "none") -> Scene:
    c, s = math.cos(ANGLE), math.sin(ANGLE)
    k = HALF / 1.0  # the plane primitive has side 2
    matrix = ((k * c, -k * s, 0, 0), (k * s, k * c, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("plane", size=2.0),
                lighting=False,
                color=(1.0, 1.0, 1.0, 1.0),
                matrix=matrix,
            ),
        ),
        lights=(),
        camera=Camera(eye=(0, 0, 3), projection="ortho", ortho=(-1, 1, -1, 1), near=1, far=5),
        output=Output(size=(SIZE, SIZE), background=(0, 0, 0, 1), antialias=antialias),
    )


def _coverage() -> np.ndarray:
    """Each pixel's covered fraction (row 0 at the top), 16 x 16 samples a pixel."""
    n = 16
    offsets = (np.arange(n) + 0.5) / n
    px = (np.arange(SIZE)[:, None] + offsets[None, :]).ravel()  # window x of samples
    x = px / SIZE * 2.0 - 1.0
    X, Y = np.meshgrid(x, x, indexing="xy")  # Y: window y upwards
    c, s = math.cos(ANGLE), math.sin(ANGLE)
    u, v = c * X + s * Y, -s * X + c * Y  # rotate back into the square's frame
    inside = (np.abs(u) <= HALF) & (np.abs(v) <= HALF)
    cov = inside.reshape(SIZE, n, SIZE, n).mean(axis=(1, 3))
    return cov[::-1]


@pytest.fixture(scope="module")
def images(renderer):
    return renderer.render(_square_scene()), renderer.render(_square_scene("post"))


def test_edges_come_closer_to_the_exact_coverage(images):
    plain, post = images
    truth = _coverage() * 255.0
    edge = (truth > 0) & (truth < 255)
    err_plain = np.abs(plain.color[..., 0] - truth)[edge].mean()
    err_post = np.abs(post.color[..., 0] - truth)[edge].mean()
    assert err_plain > 40  # a staircase: about half the pixel's range off on the edge
    assert err_post < 0.6 * err_plain, (err_post, err_plain)


def test_everything_off_the_edges_and_the_depth_are_kept(images):
    plain, post = images
    truth = _coverage()
    partial = (truth > 0) & (truth < 1)
    # the filter looks one pixel either way: two pixels from any partial pixel
    # the image is as drawn
    near = np.zeros_like(partial)
    for dy in range(-2, 3):
        for dx in range(-2, 3):
            near |= np.roll(np.roll(partial, dy, axis=0), dx, axis=1)
    assert np.array_equal(post.color[~near], plain.color[~near])
    assert (post.color[near] != plain.color[near]).any()
    assert np.array_equal(post.depth, plain.depth)


def test_float_color_is_filtered_the_same(renderer):
    image = renderer.render(_square_scene("post"), float_color=True)
    eight = renderer.render(_square_scene("post")).color.astype(np.float64)
    assert np.abs(image.float_color * 255.0 - eight).max() <= 0.5 + 1e-3


def test_compare_draws_the_oracle_and_ours_before_the_filter(renderer, oracle):
    scene = _square_scene("post")
    cmp = compare(scene, "legacy", renderer=renderer, reference=oracle)
    assert cmp.scene is scene
    assert 'compared before the post filter (output.antialias = "post"), which GL has not' in (
        cmp.notes
    )
    assert cmp.passed and cmp.figures.max_lsb <= 1


def test_the_filter_needs_a_single_sampled_image():
    with pytest.raises(Exception, match=r'antialias: expected "none" where samples > 0'):
        replace(_square_scene(), output=Output(samples=4, antialias="post"))


def test_the_gather_and_the_fetch_paths_agree(renderer, monkeypatch):
    """Where the compiler lacks textureGather the filter reads the depth with
    texelFetch: the same values, so the same image."""
    from glsl_fixedfunc.passes import postfilter
    from glsl_fixedfunc.render.renderer import Renderer

    assemble = postfilter.assemble

    def without_gather(name):
        vs, fs = assemble(name)
        assert "#define POST_GATHER 1" in fs
        return vs, fs.replace("#define POST_GATHER 1", "")

    scene = _square_scene("post")
    gathered = renderer.render(scene)
    monkeypatch.setattr(postfilter, "assemble", without_gather)
    with Renderer() as fresh:
        fetched = fresh.render(scene)
    assert np.array_equal(gathered.color, fetched.color)
