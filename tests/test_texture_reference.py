"""The float64 reference's texture units (verify/texture_units.py) against the GLSL
renderer (llvmpipe here): several units, GL_COMBINE, base formats with the classic
modes, wrap modes with borders, the minification filters and mip levels, the
level-of-detail limits, texgen, cube maps and a projective texture matrix.

The criterion is the reference's for textures (tests/test_textures.py): identical
coverage and colors within 1 LSB but for a few pixels at 2 (the reference filters
in float64, llvmpipe with 8-bit weights); here at most 2 LSB with at most 0.5 % of
the covered pixels over 1 LSB (measured: 5 of 2304 pixels at 2 LSB, GL_ADD on RGB
and RGBA; every other case at most 1). Two things are not held to it, and are
measured instead: the blend between two mip levels where lambda's fraction
depends on log2 of a scale factor that is not a power of two (llvmpipe
approximates log2; its lambda differs by up to 0.2 from the exact one on a
perspective floor, where it also takes its derivatives from 2 x 2 quads), and the
switch between magnification and minification for a GL_LINEAR magnification
filter with GL_NEAREST_MIPMAP_* minification (OpenGL 2.1's c = 0.5; llvmpipe
switches at 0).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.model.mesh import Mesh
from glsl_fixedfunc.model.scene import (
    Camera,
    Light,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
    Texture,
)
from glsl_fixedfunc.model.texturing import COMBINE_ALPHA_FUNCS, COMBINE_RGB_FUNCS
from glsl_fixedfunc.verify.compare import figures
from glsl_fixedfunc.verify.reference import ReferenceRenderer
from glsl_fixedfunc.verify.texture_units import box_level, cube_faces, switch_point

SIZE = 48
MAX_LSB = 2
SHARE_OVER_1 = 0.005


@pytest.fixture(scope="module")
def reference():
    return ReferenceRenderer()


@pytest.fixture(scope="module")
def img(tmp_path_factory):
    """PNG files by name: smooth RGBA gradients (32 and 64 texels), an 8 x 8
    random image, explicit mip levels of 64 x 64 (each level its own colors) and
    of gray 40 k (level k), six cube faces."""
    d = tmp_path_factory.mktemp("texref")
    files = {}

    def png(name: str, a: np.ndarray) -> None:
        p = d / f"{name}.png"
        Image.fromarray(np.asarray(a, np.uint8)).save(p)
        files[name] = str(p)

    for n in (32, 64):
        y, x = np.mgrid[0:n, 0:n]
        png(
            f"smooth{n}",
            np.stack(
                [
                    128 + 100 * np.sin(x / 5.0),
                    128 + 100 * np.cos(y / 4.0),
                    (x * 8 + y * 3) % 256,
                    60 + 190 * y // n,
                ],
                -1,
            ),
        )
    png("smooth_rgb", np.asarray(Image.open(files["smooth32"]))[..., :3])
    small = np.random.default_rng(5).integers(0, 256, (8, 8, 4))
    small[..., 3] = 255
    png("small", small)
    for k in range(7):
        n = 64 >> k
        y, x = np.mgrid[0:n, 0:n]
        level = np.stack(
            [(x * 256 // n + 40 * k) % 256, y * 256 // n, np.full_like(x, 30 * k), 255 + 0 * x], -1
        )
        png(f"level{k}", level)
        png(f"gray{k}", np.full((n, n, 4), [40 * k, 40 * k, 40 * k, 255]))
    y, x = np.mgrid[0:16, 0:16]
    for f, c in enumerate(
        [
            (230, 40, 40),
            (40, 200, 60),
            (50, 60, 230),
            (220, 210, 40),
            (200, 60, 210),
            (40, 210, 210),
        ]
    ):
        png(f"face{f}", np.stack([c[0] + 0 * x, (c[1] + 6 * x) % 256, (c[2] + 8 * y) % 256], -1))
    return files


def check(
    renderer, reference, scene: Scene, *, max_lsb: int = MAX_LSB, share: float = SHARE_OVER_1
):
    """Identical coverage, at least a third of the frame covered, and the colors
    within the criterion; the figures."""
    ours, ref = renderer.render(scene), reference.render(scene)
    f = figures(ours, ref)
    assert f.coverage_diff == 0, f
    assert f.covered >= f.pixels // 3, f
    assert f.max_lsb <= max_lsb and f.share_over_1 <= share, f
    return f


def square(units, *, lit: bool = True, **obj) -> Scene:
    """The plane primitive filling the viewport exactly (ortho), lit by a point
    light (a primary color that varies, alpha 0.6) or unlit (white)."""
    o = Object(
        primitive=Primitive.make("plane", size=2.0, subdivisions=2),
        textures=tuple(units),
        lighting=lit,
        material=Material(diffuse=(0.9, 0.8, 0.7, 0.6)),
        **obj,
    )
    return Scene(
        objects=(o,),
        lights=(Light(position=(0.5, 0.5, 1.5, 1.0)),),
        camera=Camera(
            eye=(0.0, 0.0, 4.0), projection="ortho", ortho=(-1.0, 1.0, -1.0, 1.0), near=0.5, far=9.0
        ),
        output=Output(size=(SIZE, SIZE)),
    )


def floor(units) -> Scene:
    """A 6 x 6 floor seen in perspective: the texture minified more and more
    towards the horizon (the lower half of the frame)."""
    o = Object(
        primitive=Primitive.make("plane", size=6.0, subdivisions=4),
        textures=tuple(units),
        lighting=False,
        matrix=(
            (1.0, 0.0, 0.0, 0.0),
            (0.0, 0.0, 1.0, -1.0),
            (0.0, -1.0, 0.0, 0.0),
            (0.0, 0.0, 0.0, 1.0),
        ),
    )
    return Scene(
        objects=(o,),
        camera=Camera(eye=(0.0, 0.2, 2.5), target=(0.0, -0.6, -1.0), fovy=60.0, near=0.3, far=20.0),
        output=Output(size=(SIZE, SIZE)),
    )


def ball(units, **obj) -> Scene:
    """An unlit icosphere in perspective."""
    o = Object(
        primitive=Primitive.make("icosphere", subdivisions=3),
        textures=tuple(units),
        lighting=False,
        **obj,
    )
    return Scene(
        objects=(o,),
        camera=Camera(eye=(0.4, 0.5, 3.0), fovy=45.0, near=0.5, far=10.0),
        output=Output(size=(SIZE, SIZE)),
    )


def scaled(rho: float, angle: float = 30.0, texels: int = 64) -> tuple:
    """A texture matrix under which a ``texels``-wide texture on the square has the
    scale factor ``rho`` everywhere (rotated by ``angle``: both u and v change
    along x and along y)."""
    k = rho * SIZE / texels
    c, s = math.cos(math.radians(angle)) * k, math.sin(math.radians(angle)) * k
    return ((c, -s, 0.0, 0.1), (s, c, 0.0, 0.2), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))


def levels(img, name: str, n: int = 7) -> dict:
    return {"image": img[f"{name}0"], "levels": tuple(img[f"{name}{k}"] for k in range(1, n))}


# ------------------------------------------------------------------ units


def test_two_units_with_their_own_coordinates(renderer, reference, img):
    """Unit 0 modulates the lit color, unit 1 adds an image through the mesh's second
    set of coordinates (rotated and tiled). GL_LINEAR: under GL_NEAREST a rotated
    mapping puts texel boundaries close enough to pixel centers for llvmpipe's
    float32 coordinates to pick the neighbouring texel (measured: 14 of 2304
    pixels; GL_NEAREST is checked on axis-aligned mappings here)."""
    v = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]])
    uv0 = (v[:, :2] + 1.0) / 2.0
    uv1 = np.array([[0.03, 0.01], [1.47, 0.71], [0.83, 2.19], [-0.69, 1.53]])
    mesh = Mesh(vertices=v, faces=np.array([[0, 1, 2], [0, 2, 3]]), uv=[uv0, uv1])
    units = (
        Texture(image=img["smooth32"], env="modulate"),
        Texture(image=img["small"], uv_set=1, env="add"),
    )
    s = square(units)
    s = replace(s, objects=(replace(s.objects[0], primitive=None, mesh=mesh),))
    # two linearly filtered texels summed: their rounding differences add up
    # (measured: at most 2 LSB on 0.8 % of the pixels)
    check(renderer, reference, s, share=0.02)


def test_a_unit_without_a_texture_reads_zero(renderer, reference, img):
    """textures = [T0, none, T2]: unit 2's combiner reads texture1 (no texture:
    (0, 0, 0, 0), as in Mesa) and texture0 through the crossbar."""
    t2 = Texture(
        image=img["small"],
        env="combine",
        combine_rgb="add",
        source0_rgb="texture1",
        source1_rgb="texture0",
        combine_alpha="add",
        source0_alpha="texture1",
        source1_alpha="previous",
    )
    f = check(renderer, reference, square((Texture(image=img["smooth32"]), None, t2)))
    assert f.max_lsb <= 1


@pytest.mark.parametrize("i", range(len(COMBINE_RGB_FUNCS)))
def test_every_combine_function(renderer, reference, img, i):
    """Each GL_COMBINE_RGB function (with a GL_COMBINE_ALPHA function, operands
    and scales varied alongside) on unit 1, its sources the unit's texel, unit 0's
    through the crossbar, the primary color, the previous unit's result and the
    constant color."""
    rgb = COMBINE_RGB_FUNCS[i]
    sources = ("texture", "texture0", "primary_color", "previous", "constant")
    rgb_ops = ("src_color", "one_minus_src_color", "src_alpha", "one_minus_src_alpha")
    unit1 = Texture(
        image=img["smooth32"],
        env="combine",
        combine_rgb=rgb,
        combine_alpha=COMBINE_ALPHA_FUNCS[i % len(COMBINE_ALPHA_FUNCS)],
        source0_rgb=sources[i % 5],
        source1_rgb=sources[(i + 2) % 5],
        source2_rgb=sources[(i + 4) % 5],
        operand0_rgb=rgb_ops[i % 4],
        operand1_rgb=rgb_ops[(i + 1) % 4],
        operand2_rgb=rgb_ops[(i + 2) % 4],
        source0_alpha=sources[(i + 1) % 5],
        source1_alpha=sources[(i + 3) % 5],
        source2_alpha="texture",
        operand0_alpha=("src_alpha", "one_minus_src_alpha")[i % 2],
        rgb_scale=(1.0, 2.0, 4.0)[i % 3],
        alpha_scale=(1.0, 2.0, 4.0)[(i + 1) % 3],
        env_color=(0.3, 0.6, 0.9, 0.45),
        filter="nearest",
        matrix=scaled(0.5, 0.0, 32),
    )
    scaled_up = unit1.rgb_scale > 1.0 or unit1.alpha_scale > 1.0
    # a scale of 2 or 4 scales the rounding differences too: measured at most 2 LSB
    # on 0.8 % of the pixels (GL_MODULATE, GL_RGB_SCALE 2), else at most 1 LSB
    f = check(
        renderer,
        reference,
        square((Texture(image=img["small"], env="modulate"), unit1)),
        share=0.02 if scaled_up else SHARE_OVER_1,
    )
    assert scaled_up or f.max_lsb <= 1, f


@pytest.mark.parametrize(
    "fmt", ["rgb", "rgba", "luminance", "luminance_alpha", "intensity", "alpha"]
)
def test_each_base_format_with_each_classic_mode(renderer, reference, img, fmt):
    """Tables 3.22 and 3.23: every classic mode on every base internal format
    (GL_DECAL on a format without color keeps the previous color)."""
    for env in ("modulate", "replace", "decal", "blend", "add"):
        tex = Texture(image=img["smooth32"], format=fmt, env=env, env_color=(0.2, 0.5, 0.9, 0.4))
        check(renderer, reference, square([tex]))


# ------------------------------------------------------------------ wrap and filters


@pytest.mark.parametrize(
    "wrap", ["repeat", "clamp_to_edge", "mirrored_repeat", "clamp", "clamp_to_border"]
)
@pytest.mark.parametrize("filter", ["nearest", "linear"])
def test_each_wrap_mode(renderer, reference, img, wrap, filter):
    """s and t from -1 to 2 (a texture matrix) on an 8 x 8 image, a border color:
    GL_CLAMP blends the border in at the edge under GL_LINEAR, GL_CLAMP_TO_BORDER
    shows it outside."""
    m = ((3.0, 0.0, 0.0, -1.0), (0.0, 3.0, 0.0, -1.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    tex = Texture(
        image=img["small"],
        wrap=wrap,
        filter=filter,
        matrix=m,
        border_color=(0.2, 0.9, 0.1, 0.5),
        env="replace",
    )
    f = check(renderer, reference, square([tex], lit=False))
    assert f.max_lsb <= (0 if filter == "nearest" else 1), f
    ref = reference.render(square([tex], lit=False)).color
    border = np.all(ref == (51, 230, 26, 128), axis=2)
    # the border color fills the outside under CLAMP_TO_BORDER (nearest: exactly 2/3 of the frame)
    if wrap == "clamp_to_border" and filter == "nearest":
        assert border.sum() == SIZE * SIZE - 16 * 16
    elif wrap != "clamp_to_border":
        assert not border.any()


def test_wrap_per_coordinate(renderer, reference, img):
    m = ((3.0, 0.0, 0.0, -1.0), (0.0, 3.0, 0.0, -1.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    tex = Texture(
        image=img["small"],
        wrap_s="clamp_to_border",
        wrap_t="mirrored_repeat",
        matrix=m,
        border_color=(1.0, 0.0, 1.0, 1.0),
    )
    check(renderer, reference, square([tex]))


MIN_FILTERS = (
    "nearest",
    "linear",
    "nearest_mipmap_nearest",
    "linear_mipmap_nearest",
    "nearest_mipmap_linear",
    "linear_mipmap_linear",
)


@pytest.mark.parametrize("min_filter", MIN_FILTERS)
def test_each_min_filter_on_explicit_levels(renderer, reference, img, min_filter):
    """rho = 2 everywhere and a bias of 0.4: lambda = 1.4 (minified; level 1, or
    levels 1 and 2 blended 0.6 : 0.4), each level its own colors; and rho = 4 with a
    bias of 0.7 (lambda 2.7) on generated levels."""
    tex = Texture(
        **levels(img, "level"),
        min_filter=min_filter,
        lod_bias=0.4,
        env="replace",
        matrix=scaled(2.0),
    )
    check(renderer, reference, square([tex], lit=False))
    gen = Texture(
        image=img["smooth64"],
        min_filter=min_filter,
        lod_bias=0.7,
        env="replace",
        matrix=scaled(4.0),
    )
    check(renderer, reference, square([gen], lit=False))


def test_explicit_level_is_the_one_lambda_picks(reference, img):
    """Closed form: lambda = 2 (rho = 4) under GL_NEAREST_MIPMAP_NEAREST reads level 2,
    uniformly gray 80, on every pixel."""
    tex = Texture(
        **levels(img, "gray"),
        min_filter="nearest_mipmap_nearest",
        env="replace",
        matrix=scaled(4.0),
    )
    color = reference.render(square([tex], lit=False)).color
    assert (color == (80, 80, 80, 255)).all()


@pytest.mark.parametrize(
    "limits",
    [
        {"min_lod": 2.2},
        {"max_lod": 0.6},
        {"base_level": 2},
        {"max_level": 2},
        {"base_level": 1, "max_level": 3, "lod_bias": 1.5},
    ],
    ids=lambda d: ",".join(d),
)
def test_level_of_detail_limits(renderer, reference, img, limits):
    tex = Texture(
        **levels(img, "level"), filter="mipmap", env="replace", matrix=scaled(2.0), **limits
    )
    check(renderer, reference, square([tex], lit=False))


@pytest.mark.parametrize("mag_filter", ["nearest", "linear"])
def test_magnification(renderer, reference, img, mag_filter):
    """rho = 1/2 (lambda = -1): the magnification filter on the base level, whatever
    the minification filter."""
    tex = Texture(
        **levels(img, "level"),
        min_filter="linear_mipmap_linear",
        mag_filter=mag_filter,
        env="replace",
        matrix=scaled(0.5),
    )
    f = check(renderer, reference, square([tex], lit=False))
    assert f.max_lsb <= (0 if mag_filter == "nearest" else 1)


def test_switch_between_magnification_and_minification(renderer, reference, img):
    """Section 3.8.9's c: 0.5 for GL_LINEAR magnification with GL_NEAREST_MIPMAP_*
    minification, else 0. At lambda = 0.3 the reference magnifies (GL_LINEAR on
    the base level) there; llvmpipe switches at 0 and minifies (GL_NEAREST on level
    0): a departure from OpenGL 2.1 that this test pins down. Elsewhere the two
    agree."""
    one = dict(**levels(img, "level"), env="replace", matrix=scaled(2**0.3))
    nmn = Texture(**one, min_filter="nearest_mipmap_nearest", mag_filter="linear")
    assert switch_point(nmn) == 0.5
    assert switch_point(Texture(**one, min_filter="linear_mipmap_nearest")) == 0.0
    assert (
        switch_point(Texture(**one, min_filter="nearest_mipmap_linear", mag_filter="nearest"))
        == 0.0
    )
    ours = renderer.render(square([nmn], lit=False)).color
    ref = reference.render(square([nmn], lit=False)).color
    magnified = reference.render(square([Texture(**one, filter="linear")], lit=False)).color
    minified = reference.render(square([Texture(**one, filter="nearest")], lit=False)).color
    assert np.array_equal(ref, magnified)
    assert figures_equal(ours, minified)
    for mn, mg in (("linear_mipmap_nearest", "nearest"), ("nearest_mipmap_nearest", "nearest")):
        check(
            renderer, reference, square([Texture(**one, min_filter=mn, mag_filter=mg)], lit=False)
        )


def figures_equal(a: np.ndarray, b: np.ndarray) -> bool:
    return int(np.abs(a.astype(int) - b.astype(int)).max()) <= 1


@pytest.mark.parametrize("min_filter", MIN_FILTERS)
def test_min_filters_in_perspective(renderer, reference, img, min_filter):
    """A floor in perspective with generated levels. Where the filter selects one
    level (nearest and linear, *_mipmap_nearest on this checkerless image) the
    criterion holds but at level boundaries; blends of two levels differ by
    llvmpipe's lambda (below)."""
    tex = Texture(image=img["smooth32"], min_filter=min_filter, mag_filter="linear", env="replace")
    ours, ref = renderer.render(floor([tex])), reference.render(floor([tex]))
    f = figures(ours, ref)
    assert f.coverage_diff == 0 and f.covered >= 0.45 * f.pixels, f
    # measured at 48 x 48: at most 85 LSB and 16 % of the covered pixels over 1 LSB
    # (nearest_mipmap_nearest: a level chosen differently at the boundaries)
    assert f.share_over_1 <= 0.25, f


def test_lambda_in_perspective(renderer, reference, img):
    """Levels of gray 40 k under GL_LINEAR_MIPMAP_LINEAR: each pixel's gray is 40
    lambda. The reference's lambda (exact derivatives at the pixel center, exact
    log2) and llvmpipe's (2 x 2 quad differences, an approximate log2) differ by
    at most 0.25 on a perspective floor (measured: at most 0.20, mean 0.056)."""
    tex = Texture(**levels(img, "gray"), min_filter="linear_mipmap_linear", env="replace")
    ours, ref = renderer.render(floor([tex])), reference.render(floor([tex]))
    covered = ours.depth < 1.0
    assert np.array_equal(covered, ref.depth < 1.0)
    lam_ours = ours.color[..., 0][covered] / 40.0
    lam_ref = ref.color[..., 0][covered] / 40.0
    assert lam_ref.max() >= 2.5  # minified to level 2 and beyond towards the horizon
    d = np.abs(lam_ours - lam_ref)
    assert d.max() <= 0.25 and d.mean() <= 0.08, (d.max(), d.mean())


# ------------------------------------------------------------------ coordinates


def _closed_form(img, name: str) -> np.ndarray:
    """The 8 x 8 image on the square with s = (x + 1) / 2, t = y / 4 + 1/2 under
    GL_NEAREST: pixel (i, j) (j from the bottom) shows texel (floor((i + 1/2) / 6),
    floor(2 + (j + 1/2) / 12)); as the renderer's image (top row first)."""
    texels = np.asarray(Image.open(img[name]).convert("RGBA"))[::-1]  # bottom row first
    i = np.arange(SIZE)
    col = np.floor((i + 0.5) / 6.0).astype(int)
    row = np.floor(2.0 + (i + 0.5) / 12.0).astype(int)
    return texels[row][:, col][::-1]


@pytest.mark.parametrize("mode", ["object_linear", "eye_linear", "eye_linear_world"])
def test_linear_texgen_closed_form(renderer, reference, img, mode):
    """Object-linear planes s = x / 2 + 1/2, t = y / 4 + 1/2; the same as eye planes
    under the identity (the camera looks down -z from (0, 0, 4): x_e = x, y_e = y),
    and under the viewing matrix ("world": carried to eye space by its inverse,
    the same planes again as the object sits at the origin)."""
    planes = {"s": (0.5, 0.0, 0.0, 0.5), "t": (0.0, 0.25, 0.0, 0.5)}
    if mode == "object_linear":
        kw = {"object_plane_s": planes["s"], "object_plane_t": planes["t"]}
    else:
        kw = {"eye_plane_s": planes["s"], "eye_plane_t": planes["t"]}
        kw["eye_plane_space"] = "eye" if mode == "eye_linear" else "world"
    gen = "object_linear" if mode == "object_linear" else "eye_linear"
    tex = Texture(image=img["small"], texgen=gen, filter="nearest", env="replace", **kw)
    want = _closed_form(img, "small")
    scene = square([tex], lit=False)
    assert np.array_equal(reference.render(scene).color, want)
    assert np.array_equal(renderer.render(scene).color, want)


@pytest.mark.parametrize("mode", ["object_linear", "eye_linear"])
def test_linear_texgen_on_a_ball(renderer, reference, img, mode):
    """All four coordinates generated (q too: projective), a tilted ball."""
    tex = Texture(
        image=img["smooth32"],
        texgen_s=mode,
        texgen_t=mode,
        texgen_q=mode,
        **{
            f"{'object' if mode == 'object_linear' else 'eye'}_plane_{c}": p
            for c, p in zip(
                "stq", [(0.6, 0.2, 0.1, 0.5), (-0.1, 0.5, 0.3, 0.4), (0.1, 0.0, 0.2, 1.5)]
            )
        },
    )
    check(renderer, reference, ball([tex]))


def test_sphere_map(renderer, reference, img):
    tex = Texture(image=img["smooth_rgb"], texgen="sphere_map", wrap="clamp_to_edge")
    check(
        renderer,
        reference,
        ball(
            [tex],
            matrix=(
                (1.0, 0.0, 0.0, 0.2),
                (0.0, 1.0, 0.0, 0.0),
                (0.0, 0.0, 1.0, 0.0),
                (0.0, 0.0, 0.0, 1.0),
            ),
        ),
    )


@pytest.mark.parametrize("texgen", ["reflection_map", "normal_map"])
def test_cube_map(renderer, reference, img, texgen):
    """A cube map looked up by the reflection vector (and by the normal): every face
    seen; its texel against the renderer's."""
    tex = Texture(
        cube=tuple(img[f"face{f}"] for f in range(6)),
        texgen=texgen,
        wrap="clamp_to_edge",
        env="replace",
    )
    check(renderer, reference, ball([tex]))


def test_cube_face_selection():
    """Table 3.20: the major axis picks the face, sc and tc its coordinates."""
    d = np.array(
        [
            [1.0, 0.2, -0.4],
            [-1.0, 0.2, -0.4],
            [0.3, 2.0, 0.5],
            [0.3, -2.0, 0.5],
            [0.1, 0.2, 4.0],
            [0.1, 0.2, -4.0],
        ]
    )
    face, s, t, _, _ = cube_faces(d, np.zeros((6, 2, 3)))
    assert face.tolist() == [0, 1, 2, 3, 4, 5]
    sc = [0.4, -0.4, 0.3, 0.3, 0.1, -0.1]
    tc = [-0.2, -0.2, 0.5, -0.5, -0.2, -0.2]
    ma = [1.0, 1.0, 2.0, 2.0, 4.0, 4.0]
    assert np.allclose(s, [(a / m + 1) / 2 for a, m in zip(sc, ma)])
    assert np.allclose(t, [(a / m + 1) / 2 for a, m in zip(tc, ma)])


@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
def test_projective_texture_matrix(renderer, reference, img, wrap):
    """A texture matrix whose last row makes q vary (a projector): the lookup divides
    by q per fragment."""
    m = ((1.6, 0.3, 0.0, -0.2), (-0.2, 1.4, 0.0, 0.1), (0.0, 0.0, 1.0, 0.0), (0.5, 0.3, 0.0, 0.8))
    tex = Texture(image=img["smooth32"], matrix=m, wrap=wrap, border_color=(0.0, 0.0, 1.0, 1.0))
    check(renderer, reference, square([tex]))


def test_box_filter_levels():
    """Generated levels: the mean of each 2 x 2 block, rounded; 1 x 2 boxes where a
    side has reached 1."""
    a = np.array([[[0, 0, 0, 0], [2, 4, 6, 255]], [[1, 1, 1, 0], [3, 255, 9, 255]]], np.uint8)
    assert box_level(a).tolist() == [[[2, 65, 4, 128]]]
    assert box_level(a[:1]).tolist() == [[[1, 2, 3, 128]]]
