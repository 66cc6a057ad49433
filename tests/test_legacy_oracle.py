"""The legacy-GL oracle: Mesa's fixed-function pipeline against closed-form values
and against the GLSL renderer, in one process."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("OpenGL")

from glsl_fixedfunc.errors import ContextError, RenderError  # noqa: E402
from glsl_fixedfunc.gl.current import egl_current  # noqa: E402
from glsl_fixedfunc.model.materials import GOLD
from glsl_fixedfunc.model.scene import (  # noqa: E402
    Camera,
    Light,
    LightModel,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
)
from glsl_fixedfunc.output.image import Image  # noqa: E402
from glsl_fixedfunc.render.renderer import Renderer  # noqa: E402
from glsl_fixedfunc.verify import mesa_context  # noqa: E402
from glsl_fixedfunc.verify.legacy import PHONG_NOTE, LegacyImage, LegacyRenderer  # noqa: E402

BACKGROUND = (0.1, 0.2, 0.3, 1.0)

QUAD_MATERIAL = Material(
    emission=(0.05, 0.02, 0.0, 1.0),
    ambient=(0.3, 0.2, 0.1, 1.0),
    diffuse=(0.4, 0.35, 0.2, 0.75),
    specular=(0.2, 0.25, 0.3, 1.0),
    shininess=20.0,
)
QUAD_LIGHT = Light(
    position=(0.0, 0.0, 1.0, 0.0),
    ambient=(0.1, 0.1, 0.1, 1.0),
    diffuse=(0.9, 0.8, 0.7, 1.0),
    specular=(0.5, 0.6, 0.7, 1.0),
)


def quad_scene(light: Light = QUAD_LIGHT, size: int = 64) -> Scene:
    """A flat-shaded plane facing the camera, which looks straight at it."""
    return Scene(
        objects=(Object(primitive=Primitive("plane"), material=QUAD_MATERIAL, shading="flat"),),
        lights=(light,),
        light_model=LightModel(ambient=(0.2, 0.15, 0.1, 1.0)),
        output=Output(size=(size, size), background=BACKGROUND),
    )


def gold_scene(shading: str, size: int = 128) -> Scene:
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=3),
                material=GOLD,
                shading=shading,
            ),
        ),
        lights=(Light(position=(1.0, 1.0, 1.0, 0.0)),),
        output=Output(size=(size, size), background=BACKGROUND),
    )


def background_u8() -> np.ndarray:
    return np.array([round(255 * c) for c in BACKGROUND], dtype=np.uint8)


def coverage(img: Image) -> np.ndarray:
    return np.any(img.color != background_u8(), axis=2)


def lsb_diff(a: Image, b: Image) -> np.ndarray:
    """Per pixel, the largest difference over R, G, B, A in 8-bit steps."""
    return np.abs(a.color.astype(np.int16) - b.color.astype(np.int16)).max(axis=2)


# --------------------------------------------------------------------------
# The context
# --------------------------------------------------------------------------


def test_info_names_a_compatibility_context(oracle: LegacyRenderer) -> None:
    info = oracle.info()
    assert set(info) >= {"GL_RENDERER", "GL_VERSION"}
    assert "Compatibility" in info["GL_VERSION"] or info["GL_VERSION"].startswith(
        ("1.", "2.", "3.0", "3.1")
    )
    assert info["GL_RENDERER"]


def test_egl_failures_name_the_egl_error() -> None:
    err = mesa_context._egl_failure("eglInitialize", 0x3001)
    assert isinstance(err, ContextError)
    assert "EGL_NOT_INITIALIZED" in str(err) and "eglInitialize" in str(err)
    assert "0x3001" not in str(err)


def test_a_second_oracle_raises_gl_errors_as_the_first_did() -> None:
    """PyOpenGL checks errors in the context it was told of (OpenGL.dispatch): the
    oracle tells it of each switch and of the destroyed context, so an oracle made
    after another was closed (perhaps at the same address) still sees its errors."""
    from OpenGL import GL
    from OpenGL.error import GLError

    def error_of_a_bad_shininess(o: LegacyRenderer) -> int | None:
        with o.current():
            try:
                GL.glMaterialf(GL.GL_FRONT, GL.GL_SHININESS, 129.0)  # over 128: 2.14.2
            except GLError as e:
                return int(e.err)
        return None

    for _ in range(2):
        with LegacyRenderer() as o:
            assert error_of_a_bad_shininess(o) == GL.GL_INVALID_VALUE


def test_gl_failures_name_the_function_and_the_error() -> None:
    from OpenGL import GL
    from OpenGL.error import GLError

    e = GLError(err=GL.GL_INVALID_ENUM, baseOperation=GL.glShadeModel, cArguments=(3553,))
    assert mesa_context.gl_failure(e) == "glShadeModel failed: GL_INVALID_ENUM"
    e = GLError(err=0x0999, baseOperation=None)
    assert mesa_context.gl_failure(e) == "a GL call failed: GL error 0x0999"


def test_closed_oracle_refuses_to_render() -> None:
    o = LegacyRenderer()
    o.close()
    o.close()  # closing twice is harmless
    with pytest.raises(RenderError, match="closed"):
        o.render(quad_scene())


# --------------------------------------------------------------------------
# 1. Closed form: equation 2.2 for a flat quad facing the camera
# --------------------------------------------------------------------------


def closed_form_quad(light: Light, model_ambient: tuple[float, ...]) -> np.ndarray:
    """OpenGL 2.1 equation 2.2 in float64 for normal n = (0, 0, 1), a directional
    light and the infinite viewer: emission + ambient * scene ambient + light ambient
    * ambient + diffuse * (n . L) + specular * (n . h)^shininess; alpha = diffuse
    alpha; quantized round(255 * clamp(v, 0, 1))."""
    m = QUAD_MATERIAL
    n = np.array([0.0, 0.0, 1.0])
    L = np.asarray(light.position[:3], dtype=np.float64)
    L /= np.linalg.norm(L)
    h = L + np.array([0.0, 0.0, 1.0])
    h /= np.linalg.norm(h)
    n_dot_l = max(float(n @ L), 0.0)
    spec = max(float(n @ h), 0.0) ** m.shininess if n_dot_l > 0.0 else 0.0

    def c(v: tuple[float, ...] | None) -> np.ndarray:
        assert v is not None
        return np.asarray(v[:3], dtype=np.float64)

    rgb = (
        c(m.emission)
        + c(m.ambient) * c(model_ambient)
        + c(light.ambient) * c(m.ambient)
        + c(light.diffuse) * c(m.diffuse) * n_dot_l
        + c(light.specular) * c(m.specular) * spec
    )
    rgba = np.append(rgb, m.diffuse[3])
    return np.round(255.0 * np.clip(rgba, 0.0, 1.0))


@pytest.mark.parametrize(
    "position",
    [(0.0, 0.0, 1.0, 0.0), (1.0, 2.0, 2.0, 0.0)],
    ids=["head-on", "oblique"],
)
def test_flat_quad_matches_the_closed_form(
    oracle: LegacyRenderer, position: tuple[float, float, float, float]
) -> None:
    scene = quad_scene(replace(QUAD_LIGHT, position=position))
    img = oracle.render(scene)
    assert isinstance(img, LegacyImage)
    assert img.color.shape == (64, 64, 4) and img.color.dtype == np.uint8
    assert img.depth.shape == (64, 64) and img.depth.dtype == np.float32

    covered = img.depth < 1.0
    # the plane (side 2 at distance 3, fovy 45) covers the middle of the image only
    assert 0.3 < covered.mean() < 0.9
    assert covered[32, 32] and not covered[0, 0]
    expected = closed_form_quad(scene.lights[0], scene.light_model.ambient)
    diff = np.abs(img.color[covered].astype(np.float64) - expected)
    assert diff.max() <= 1.0, (img.color[32, 32], expected)
    assert (img.color[~covered] == background_u8()).all()
    assert (coverage(img) == covered).all()


def test_rows_run_top_down(oracle: LegacyRenderer) -> None:
    """A plane pushed up: only the top rows of the image see it."""
    up = ((1.0, 0, 0, 0), (0, 1.0, 0, 1.5), (0, 0, 1.0, 0), (0, 0, 0, 1.0))
    scene = quad_scene()
    scene = replace(scene, objects=(replace(scene.objects[0], matrix=up),))
    covered = oracle.render(scene).depth < 1.0
    assert covered[2, 32] and not covered[-3, 32]


# --------------------------------------------------------------------------
# 2. Both pipelines in one process, in turn
# --------------------------------------------------------------------------


@pytest.mark.parametrize("which", ["quad", "gold_gouraud"])
def test_alternating_renders_agree_and_do_not_leak(
    renderer: Renderer, oracle: LegacyRenderer, which: str
) -> None:
    scene = quad_scene() if which == "quad" else gold_scene("gouraud", 64)
    first_glsl = renderer.render(scene)
    first_oracle = oracle.render(scene)
    second_glsl = renderer.render(scene)
    second_oracle = oracle.render(scene)

    for glsl, orc in ((first_glsl, first_oracle), (second_glsl, second_oracle)):
        assert lsb_diff(glsl, orc).max() <= 1
        assert (coverage(glsl) == coverage(orc)).all()
        assert coverage(glsl).any()
    for a, b in ((first_glsl, second_glsl), (first_oracle, second_oracle)):
        assert np.array_equal(a.color, b.color)
        assert np.array_equal(a.depth, b.depth)


def test_render_leaves_the_previous_context_current(
    renderer: Renderer, oracle: LegacyRenderer
) -> None:
    outer = egl_current()
    with renderer._current():  # the GLSL renderer's context current, as an application may
        before = egl_current()
        assert before[3] and before[3] != oracle._context
        oracle.render(quad_scene())
        assert egl_current() == before
    assert egl_current() == outer


def test_renderer_made_after_the_oracle_still_works(oracle: LegacyRenderer) -> None:
    scene = gold_scene("gouraud", 64)
    before = oracle.render(scene)
    with Renderer() as r:
        glsl = r.render(scene)
        again = oracle.render(scene)
        glsl_again = r.render(scene)
    assert np.array_equal(before.color, again.color)
    assert np.array_equal(glsl.color, glsl_again.color)
    assert lsb_diff(glsl, again).max() <= 1


def test_oracle_outlives_a_closed_renderer() -> None:
    """A GLSL renderer closed while its context is current leaves a destroyed context
    current; the oracle renders and closes all the same."""
    o = LegacyRenderer()
    try:
        with Renderer() as r:
            r.render(quad_scene())
        first = o.render(quad_scene())
        assert o.render(quad_scene()).color.tobytes() == first.color.tobytes()
    finally:
        o.close()


# --------------------------------------------------------------------------
# 3. The gold sphere, Gouraud and flat
# --------------------------------------------------------------------------


@pytest.mark.parametrize("shading", ["gouraud", "flat"])
def test_gold_icosphere_agrees_with_glsl(
    renderer: Renderer, oracle: LegacyRenderer, shading: str
) -> None:
    scene = gold_scene(shading)
    glsl = renderer.render(scene)
    orc = oracle.render(scene)
    assert orc.notes == ()
    cov = coverage(glsl)
    assert 0.2 < cov.mean() < 0.8
    assert (cov == coverage(orc)).all()
    within = (lsb_diff(glsl, orc) <= 1)[cov | coverage(orc)].mean()
    assert within >= 0.999, f"{within:.5f} of the covered pixels within 1 LSB"
    assert np.array_equal(glsl.depth < 1.0, orc.depth < 1.0)
    assert np.abs(glsl.depth - orc.depth).max() <= 1e-6


def test_msaa_resolves_like_the_glsl_renderer(renderer: Renderer, oracle: LegacyRenderer) -> None:
    scene = gold_scene("gouraud", 64)
    plain = oracle.render(scene)
    msaa_scene = replace(scene, output=replace(scene.output, samples=4))
    msaa = oracle.render(msaa_scene)
    glsl = renderer.render(msaa_scene)
    # edge pixels blend the sphere and the background: colors neither had alone
    blended = coverage(msaa) & (lsb_diff(plain, msaa) > 8)
    assert 0 < blended.sum() < 0.1 * blended.size
    assert (coverage(glsl) == coverage(msaa)).all()
    assert coverage(msaa).mean() > 0.2
    assert (lsb_diff(glsl, msaa) <= 1)[coverage(msaa)].mean() >= 0.999


def test_color_material_tracks_after_an_object_with_the_same_color(
    renderer: Renderer, oracle: LegacyRenderer
) -> None:
    """Objects drawn in turn with and without glColorMaterial, all with the same
    current color: each tracked object shows its color, the untracked its material
    (Mesa applies glMaterial lazily; the oracle flushes it before tracking starts)."""
    blue = (0.2, 0.6, 0.9, 1.0)

    def at(x: float, **kw: object) -> Object:
        m = ((0.5, 0, 0, x), (0, 0.5, 0, 0), (0, 0, 0.5, 0), (0, 0, 0, 1.0))
        return Object(
            primitive=Primitive("icosphere"), material=GOLD, color=blue, matrix=m,
            normalize="normalize", **kw,
        )  # fmt: skip

    scene = replace(
        gold_scene("gouraud", 96),
        camera=Camera(eye=(0.0, 0.0, 5.0)),
        objects=(
            at(-1.2, color_material="diffuse"),
            at(0.0),
            at(1.2, color_material="ambient_and_diffuse"),
        ),
    )
    for _ in range(2):
        glsl = renderer.render(scene)
        orc = oracle.render(scene)
        assert (coverage(glsl) == coverage(orc)).all()
        assert lsb_diff(glsl, orc).max() <= 1
    # the middle sphere is gold, the outer ones blue
    row = orc.color[48].astype(int)
    left, middle, right = row[21], row[48], row[75]
    assert left[2] > left[0] + 50 and right[2] > right[0] + 50, (left, right)
    assert middle[0] > middle[2] + 50, middle


@pytest.mark.parametrize(
    "light",
    [
        Light(position=(0.3, 1.0, 1.2, 1.0), constant_attenuation=0.5, linear_attenuation=0.3,
              quadratic_attenuation=0.1),
        Light(position=(0.0, 0.6, 0.8, 0.0), spot_direction=(0.0, -0.6, -0.8), spot_cutoff=30.0),
    ],
    ids=["attenuated", "spot"],
)  # fmt: skip
def test_known_mesa_deviation_shininess_zero(oracle: LegacyRenderer, light: Light) -> None:
    """A known deviation of the oracle, not of the GLSL renderer: with shininess 0 and
    a light that has an attenuation factor (distance-attenuated or spot), Mesa's
    fixed-function vertex program takes the specular factor as (n.L)^(n.L) where
    OpenGL 2.1 equation 2.2 gives (n.h)^0 = 1 (ffvertex_prog.c feeds LIT with n.L in
    every channel when shininess is 0). Comparisons against the oracle must skip
    this combination."""
    if "Mesa" not in oracle.info()["GL_VERSION"]:
        pytest.skip("a property of Mesa's fixed-function vertex program")
    m = Material(ambient=(0, 0, 0, 1), diffuse=(0.2, 0.2, 0.2, 1), specular=(0.6, 0.6, 0.6, 1))
    scene = Scene(
        objects=(Object(primitive=Primitive("plane"), material=m, shading="flat"),),
        lights=(light,),
        light_model=LightModel(ambient=(0, 0, 0, 1)),
        output=Output(size=(64, 64), background=BACKGROUND),
    )
    img = oracle.render(scene)
    # flat shading: the triangle (v00, v10, v11) takes vertex (1, 1, 0)'s color
    vertex = np.array([1.0, 1.0, 0.0])
    if light.directional:
        L = np.asarray(light.position[:3], dtype=np.float64)
        att = 1.0  # the spot factor: -VP . s = 1 > cos 30 (inside the cone), exponent 0
    else:
        L = np.asarray(light.position[:3], dtype=np.float64) - vertex
        d = float(np.linalg.norm(L))
        att = 1.0 / (
            light.constant_attenuation
            + light.linear_attenuation * d
            + light.quadratic_attenuation * d * d
        )
    L /= np.linalg.norm(L)
    n_dot_l = float(L[2])
    mesa = round(255 * att * (0.2 * n_dot_l + 0.6 * n_dot_l**n_dot_l))
    spec = round(255 * min(att * (0.2 * n_dot_l + 0.6), 1.0))
    got = int(img.color[45, 40, 0])  # below the diagonal x = y: that triangle
    assert 0.5 < n_dot_l < 0.9  # where x^x is well below 1
    assert abs(got - mesa) <= 1, (got, mesa, spec)
    assert spec - got > 10


# --------------------------------------------------------------------------
# 4. What the fixed-function pipeline cannot draw is noted
# --------------------------------------------------------------------------


def test_phong_is_drawn_gouraud_and_noted(oracle: LegacyRenderer) -> None:
    phong = oracle.render(gold_scene("phong", 64))
    gouraud = oracle.render(gold_scene("gouraud", 64))
    assert len(phong.notes) == 1
    assert "objects[0]" in phong.notes[0] and "Gouraud" in phong.notes[0]
    assert PHONG_NOTE in phong.notes[0]
    assert oracle.last_notes == ()  # the last render (Gouraud) needed no note
    assert np.array_equal(phong.color, gouraud.color)
