"""Texture units (issue 24) against Mesa's own fixed-function pipeline: the legacy
oracle (verify/legacy.py) sets every unit's state with GL's own calls, the
renderer matches it to 1 LSB per state (the feature matrix's "units: ..."
configurations, also run by test_against_legacy.py, here one per state at 64 x 64
with the regressions that were measured), and the model refuses what cannot be
matched, with exact messages."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.geometry.textures import unit_texels
from glsl_fixedfunc.model.scene import Object, Primitive, Texture
from glsl_fixedfunc.verify import feature_matrix as fm
from glsl_fixedfunc.verify.compare import figures
from glsl_fixedfunc.verify.legacy import GL

UNIT_CONFIGS = {n: make for n, make in fm.TEXTURE_UNITS.items()}
SIZE = 64


def _check(renderer, oracle, scene, shading: str) -> None:
    scene = scene.with_shading(shading)
    ours, mesa = renderer.render(scene), oracle.render(scene)
    f = figures(ours, mesa)
    assert f.coverage_diff == 0, f
    assert f.covered > 0.5 * f.pixels, f
    assert f.max_lsb <= 1, f


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
@pytest.mark.parametrize("name", list(UNIT_CONFIGS))
def test_each_unit_state_against_mesa(renderer, oracle, name, shading):
    """Every texture-unit state of the feature matrix, lit, at most 1 LSB from Mesa
    on every pixel, the same coverage."""
    _check(renderer, oracle, UNIT_CONFIGS[name](fm.base_scene(SIZE)), shading)


def test_the_unit_images_are_what_the_generator_makes(tmp_path):
    """glsl_fixedfunc/data/units holds the images write_unit_assets makes."""
    for path in fm.write_unit_assets(str(tmp_path)):
        name = path.rsplit("/", 1)[-1]
        made = np.asarray(Image.open(path))
        stored = np.asarray(Image.open(fm.unit_asset(name)))
        assert made.shape == stored.shape and (made == stored).all(), name


def test_every_unit_is_back_to_gl_defaults_after_a_render(oracle):
    """The oracle leaves no unit enabled, generating, transformed or combining."""
    scene = fm.TEXTURE_UNITS["units: eight units"](fm.base_scene(32))
    scene = fm.TEXTURE_UNITS["units: texgen reflection_map, cube"](scene)
    oracle.render(scene)
    with oracle.current():
        for unit in range(8):
            GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
            for cap in (
                GL.GL_TEXTURE_2D,
                GL.GL_TEXTURE_CUBE_MAP,
                GL.GL_TEXTURE_GEN_S,
                GL.GL_TEXTURE_GEN_T,
                GL.GL_TEXTURE_GEN_R,
                GL.GL_TEXTURE_GEN_Q,
            ):
                assert not GL.glIsEnabled(cap), (unit, cap)
            mode = GL.glGetTexEnviv(GL.GL_TEXTURE_ENV, GL.GL_TEXTURE_ENV_MODE)
            assert int(np.asarray(mode).ravel()[0]) == GL.GL_MODULATE
            m = np.asarray(GL.glGetFloatv(GL.GL_TEXTURE_MATRIX)).reshape(4, 4)
            assert (m == np.eye(4)).all()
        GL.glActiveTexture(GL.GL_TEXTURE0)
        assert GL.glGetError() == GL.GL_NO_ERROR


def test_one_image_on_two_units_with_different_wraps(renderer, oracle):
    """Two units sampling one image with different wrap modes: two texture objects
    (one object for both, as the renderer first had, sampled both with the wrap set
    last: 252 LSB)."""
    scene = fm._units(
        fm._tex(wrap="mirrored_repeat"),
        fm._tex(env="combine", combine_rgb="replace", source0_rgb="texture0"),
    )(fm.base_scene(SIZE))
    _check(renderer, oracle, scene, "flat")


@pytest.mark.parametrize("filter", ["linear", "mipmap"])
def test_cube_maps_are_filtered_per_face(renderer, oracle, filter):
    """OpenGL 2.1 filters each cube face alone; moderngl's context-wide seamless
    filtering differed from Mesa by up to 39 LSB (mipmap) before the renderer
    turned it off."""
    tex = Texture(cube=fm.CUBE_FILES, texgen="reflection_map", filter=filter, env="replace")
    scene = fm._units(fm._BASE, sphere=(tex,))(fm.base_scene(SIZE))
    sphere = replace(scene.objects[0], lighting=False, color=(1, 1, 1, 1))
    _check(renderer, oracle, replace(scene, objects=(sphere, *scene.objects[1:])), "gouraud")


@pytest.mark.parametrize("min_filter", ["linear_mipmap_linear", "nearest_mipmap_linear"])
def test_clamp_keeps_the_level_of_detail_of_the_given_coordinates(renderer, oracle, min_filter):
    """GL_CLAMP drawn as the coordinate clamped to [0, 1] in the shader: the level
    of detail is still that of the coordinates as given (textureGrad; the clamped
    ones' derivatives are 0 beyond the edge, which gave up to 26 LSB)."""
    mag = "linear" if min_filter.startswith("linear") else "nearest"
    tex = fm._tex(
        wrap="clamp",
        min_filter=min_filter,
        mag_filter=mag,
        border_color=(0.9, 0.2, 0.1, 0.8),
        matrix=fm._matrix(2.0, 1.2, -0.1, -0.05),
    )
    _check(renderer, oracle, fm._units(tex)(fm.base_scene(SIZE)), "flat")


# ------------------------------------------------------------------ refused


def _error(make) -> str:
    with pytest.raises(SceneError) as e:
        make()
    return str(e.value)


PLANE = Primitive.make("plane", size=2.0)


def test_a_cube_of_five_faces():
    faces = ["a.png", "b.png", "c.png", "d.png", "e.png"]
    assert _error(lambda: Texture(cube=faces)) == (
        "cube: expected a list of 6 image files (+x, -x, +y, -y, +z, -z), "
        "got ['a.png', 'b.png', 'c.png', 'd.png', 'e.png']"
    )


def test_rgb_scale_3():
    assert _error(lambda: Texture(image="a.png", rgb_scale=3)) == (
        "rgb_scale: expected 1, 2 or 4 (GL_RGB_SCALE / GL_ALPHA_SCALE), got 3"
    )


def test_texgen_r_sphere_map_and_q_normal_map():
    assert _error(lambda: Texture(image="a.png", texgen_r="sphere_map")) == (
        'texgen_r: expected one of "none", "object_linear", "eye_linear", "normal_map", '
        "\"reflection_map\", got 'sphere_map'"
    )
    assert _error(lambda: Texture(image="a.png", texgen_q="normal_map")) == (
        'texgen_q: expected one of "none", "object_linear", "eye_linear", got \'normal_map\''
    )


def test_nine_units():
    units = tuple(Texture(image="a.png") for _ in range(9))
    assert _error(lambda: Object(primitive=PLANE, textures=units)) == (
        "textures: expected at most 8 texture units (GL_MAX_TEXTURE_UNITS of Mesa's "
        "fixed-function pipeline) (9 given)"
    )


def test_a_level_of_the_wrong_size(tmp_path):
    base, odd = tmp_path / "base.png", tmp_path / "odd.png"
    Image.fromarray(np.zeros((8, 8, 3), np.uint8)).save(base)
    Image.fromarray(np.zeros((3, 4, 3), np.uint8)).save(odd)
    obj = Object(primitive=PLANE, texture=Texture(image=str(base), levels=(str(odd),)))
    assert _error(lambda: unit_texels(obj, 0)) == (
        "texture.levels[0]: expected level 1 of 4 x 4 pixels (each level half the one "
        f"before, rounded down, to 1 x 1: section 3.8.10), got '{odd}' (4 x 3)"
    )
    obj = Object(primitive=PLANE, textures=(None, Texture(image=str(base), levels=(str(base),))))
    assert _error(lambda: unit_texels(obj, 1)).startswith(
        "textures[1].levels[0]: expected level 1 of 4 x 4 pixels"
    )


def test_clamp_under_mixed_filters_is_refused():
    """llvmpipe draws GL_CLAMP per fragment as the filter in force there says (the
    renderer, in a core profile without GL_CLAMP, chooses once per object: up to
    144 LSB); verify/departures.py, CLAMP_REFUSED."""
    assert _error(
        lambda: Texture(image="a.png", wrap="clamp", min_filter="nearest", mag_filter="linear")
    ) == (
        "wrap: expected a minification filter that filters within a level as the "
        'magnification filter does (linear: linear, linear_mipmap_linear) for "clamp", '
        "or another wrap mode: GL_CLAMP under mixed filters is drawn per fragment by Mesa "
        "and cannot be reproduced in a core profile, got 'clamp' (min_filter nearest, "
        "mag_filter linear)"
    )
    assert _error(
        lambda: Texture(image="a.png", wrap_t="clamp", min_filter="linear", mag_filter="nearest")
    ).startswith("wrap_t: expected a minification filter that filters within a level")
    assert _error(
        lambda: Texture(image="a.png", wrap_s="clamp", min_filter="linear_mipmap_nearest")
    ) == (
        'wrap_s: expected a minification filter other than linear_mipmap_nearest for "clamp" '
        "(its level choice under the clamped coordinates' derivatives differs from Mesa's), "
        "or another wrap mode, got 'clamp' (min_filter linear_mipmap_nearest)"
    )
    # what is drawn as Mesa draws it stays allowed
    Texture(image="a.png", wrap="clamp", filter="mipmap")
    Texture(image="a.png", wrap="clamp", min_filter="nearest_mipmap_linear", mag_filter="nearest")
    Texture(image="a.png", wrap_r="clamp", min_filter="nearest", mag_filter="linear")  # 2D: no r
