"""The application's OpenGL context is never taken.

An application with an EGL context of its own (a moderngl standalone context,
made outside this package) draws between renders. After ``Renderer()``,
``render()``, ``program()``, ``info``, ``close()``, every ``FixedFunction`` call
and every legacy-oracle operation, the application's context is current again
(EGL 1.4 section 3.7.3: a context is current per thread and every GL call goes
to it), its framebuffer binding and state are what it set, its pixels are what
it drew, and nothing it does to its own context changes a Renderer's images.
"""

from __future__ import annotations

import ctypes
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import moderngl
import numpy as np
import pytest

from glsl_fixedfunc.gl import egl
from glsl_fixedfunc.gl.current import egl_current
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.render.fixed_function import FixedFunction
from glsl_fixedfunc.render.renderer import Renderer

ROOT = Path(__file__).resolve().parent.parent
SCENES = [
    load_scene(ROOT / "scenes" / f"{name}.toml").with_size(48, 40)
    for name in ("gold_sphere", "textured_crate", "spot")
]
MSAA = replace(SCENES[0], output=replace(SCENES[0].output, samples=4))

# glGet names (OpenGL 3.3 core profile, table 6.x)
GL_VIEWPORT = 0x0BA2
GL_BLEND = 0x0BE2
GL_DRAW_FRAMEBUFFER_BINDING = 0x8CA6
GL_ARRAY_BUFFER_BINDING = 0x8894
GL_TEXTURE_BINDING_2D = 0x8069
GL_UNIFORM_BUFFER_BINDING = 0x8A28

APP_COLOR = (0.25, 0.5, 0.75, 1.0)
APP_PIXEL = [64, 128, 191, 255]


def _gl(name: str, restype: object, *argtypes: object):
    addr = egl.proc_address(name)
    assert addr, name
    return ctypes.CFUNCTYPE(restype, *argtypes)(addr)


_get_integerv = _gl("glGetIntegerv", None, ctypes.c_uint, ctypes.POINTER(ctypes.c_int))
_is_enabled = _gl("glIsEnabled", ctypes.c_ubyte, ctypes.c_uint)


def _integers(pname: int, n: int = 1) -> tuple[int, ...]:
    """glGetIntegerv in whatever context is current in this thread."""
    out = (ctypes.c_int * 4)()
    _get_integerv(pname, out)
    return tuple(out[:n])


class App:
    """An application's own context and what it draws: a framebuffer of its own
    bound, its viewport, blending and scissor on, its program, buffer and texture
    bound, cleared to APP_COLOR."""

    def __init__(self) -> None:
        try:
            self.ctx = moderngl.create_standalone_context(backend="egl", require=330)
        except Exception as e:  # no EGL device: the application's context cannot be made
            pytest.skip(f"no standalone EGL context: {e}")
        ctx = self.ctx
        self.fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((8, 6), 4)])
        self.prog = ctx.program(
            vertex_shader="#version 330\nin vec2 p; void main() { gl_Position = vec4(p, 0, 1); }",
            fragment_shader="#version 330\nout vec4 c; void main() { c = vec4(1, 0, 0, 1); }",
        )
        self.vbo = ctx.buffer(np.zeros(6, np.float32).tobytes())
        self.tex = ctx.texture((2, 2), 4, bytes(16))
        self.ubo = ctx.buffer(reserve=64)
        self.current = egl_current()
        assert self.current[3], "the application's context is current"

    def draw(self, color: tuple[float, ...] = APP_COLOR) -> None:
        """What the application does between renders, in its own context."""
        ctx = self.ctx
        self.fbo.use()
        ctx.viewport = (1, 1, 5, 4)
        ctx.enable(moderngl.BLEND | moderngl.CULL_FACE)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        ctx.depth_func = ">"
        ctx.front_face = "cw"
        self.fbo.clear(*color)
        self.tex.use(0)
        self.ubo.bind_to_uniform_block(0)
        self.vbo.write(np.ones(6, np.float32).tobytes())

    def state(self) -> dict[str, object]:
        """The application's GL state as its context reports it."""
        return {
            "framebuffer": _integers(GL_DRAW_FRAMEBUFFER_BINDING)[0],
            "viewport": _integers(GL_VIEWPORT, 4),
            "blend": bool(_is_enabled(GL_BLEND)),
            "texture": _integers(GL_TEXTURE_BINDING_2D)[0],
            "uniform buffer": _integers(GL_UNIFORM_BUFFER_BINDING)[0],
            "array buffer": _integers(GL_ARRAY_BUFFER_BINDING)[0],
        }

    def pixels(self) -> np.ndarray:
        return np.frombuffer(self.fbo.read(components=4), np.uint8).reshape(6, 8, 4)

    def release(self) -> None:
        self.ctx.release()


@pytest.fixture
def app() -> Iterator[App]:
    a = App()
    try:
        yield a
    finally:
        a.release()


def _check(app: App, state: dict[str, object], what: str) -> None:
    """The application's context is current, with its state and its pixels."""
    assert egl_current() == app.current, f"{what}: another context is current"
    assert app.state() == state, what
    assert (app.pixels() == APP_PIXEL).all(), what
    assert state["framebuffer"] == app.fbo.glo


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_every_renderer_operation_puts_the_applications_context_back(app, backend):
    app.draw()
    state = app.state()
    r = Renderer(backend)
    try:
        _check(app, state, "Renderer()")
        r.render(SCENES[0])
        _check(app, state, "render()")
        r.render(MSAA)
        _check(app, state, "render() with MSAA")
        assert r.info["backend"] == backend
        _check(app, state, "info")
        r.program(next(iter(r.programs)))
        _check(app, state, "program()")
        with r.current():
            assert r._gl.binding.is_current()
            r.ctx.buffer(reserve=16).release()  # a call of one's own, in its context
        _check(app, state, "current()")
    finally:
        r.close()
    _check(app, state, "close()")


def test_the_applications_drawing_does_not_change_the_renderers_images(app):
    with Renderer() as alone:
        want = [alone.render(s).color for s in (*SCENES, MSAA)]
    app.draw()
    with Renderer() as r:
        for k in range(3):
            for s, image in zip((*SCENES, MSAA), want, strict=True):
                # the application draws (its own colour each time) between renders
                color = (0.1 * k, 0.2, 0.3, 1.0)
                app.draw(color)
                got = r.render(s).color
                assert np.array_equal(got, image), s.source
                expect = [round(c * 255) for c in color]
                assert (app.pixels() == expect).all()


def test_a_renderer_collected_unclosed_puts_the_applications_context_back(app):
    import gc

    app.draw()
    state = app.state()
    r = Renderer()
    r.render(SCENES[0])
    del r
    gc.collect()
    _check(app, state, "the collected Renderer's release")


def test_fixed_function_calls_leave_the_applications_context_current(app, renderer):
    """FixedFunction draws in the application's context (the one current) and
    switches to no other."""
    scene = SCENES[1]  # textured: bind() uploads and binds a texture
    app.draw()
    ff = FixedFunction(app.ctx)
    assert egl_current() == app.current
    for i in range(len(scene.objects)):
        ff.program(scene, i)
        ff.vertex_format(scene, i)
        ff.bind(scene, i)
        ff.texture(scene, i)
        assert egl_current() == app.current, "FixedFunction switched contexts"
    # its objects are the application's context's: a texture name bound there
    tex = ff.texture(scene, next(i for i, o in enumerate(scene.objects) if o.texture))
    assert tex is not None and _integers(GL_TEXTURE_BINDING_2D)[0] == tex.glo
    ff.release()
    assert egl_current() == app.current
    # a Renderer used in between does not disturb it
    renderer.render(SCENES[0])
    assert egl_current() == app.current


def test_the_legacy_oracle_puts_the_applications_context_back(app):
    from glsl_fixedfunc.export import legacy_calls
    from glsl_fixedfunc.render.plan import plan_scene
    from glsl_fixedfunc.verify.legacy import LegacyRenderer

    app.draw()
    state = app.state()
    o = LegacyRenderer()
    try:
        _check(app, state, "LegacyRenderer()")
        o.render(SCENES[0])
        _check(app, state, "LegacyRenderer.render()")
        o.replay(legacy_calls(plan_scene(SCENES[0])), SCENES[0])
        _check(app, state, "LegacyRenderer.replay()")
        with o.current():
            assert egl_current()[3] != app.current[3]
        _check(app, state, "LegacyRenderer.current()")
    finally:
        o.close()
    _check(app, state, "LegacyRenderer.close()")


def _release_current() -> None:
    lib = egl.library()
    dpy = lib.eglGetCurrentDisplay()
    if dpy:
        lib.eglMakeCurrent(dpy, None, None, None)


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_where_nothing_was_current_nothing_is_current_afterwards(backend):
    """No context of this package is left current for an application's stray GL
    calls to reach (moderngl's ``with ctx:`` leaves none current on exit)."""
    _release_current()
    r = Renderer(backend)
    try:
        binding = r._gl.binding
        for what in ("Renderer()", "render()", "info"):
            if what == "render()":
                r.render(SCENES[1])
            elif what == "info":
                assert r.info["backend"] == backend
            assert egl_current() == (None, None, None, None), what
            assert not binding.is_current(), what
    finally:
        r.close()
    assert egl_current() == (None, None, None, None), "close()"


def test_another_renderers_context_current_before_is_current_afterwards(renderer):
    with renderer._current():
        before = egl_current()
        assert before[3]
        with Renderer() as other:
            assert egl_current() == before, "Renderer()"
            other.render(SCENES[0])
            assert egl_current() == before, "render()"
        assert egl_current() == before, "close()"


_U, _I, _F, _B = ctypes.c_uint, ctypes.c_int, ctypes.c_float, ctypes.c_ubyte
OWN_STATE = {
    # GL calls an application may make in Renderer.current() that changed the
    # Renderer's next image before it put the state back (measured: 114 to 183 LSB)
    "polygon mode GL_LINE": [("glPolygonMode", (_U, _U), (0x0408, 0x1B01))],
    "polygon offset": [
        ("glEnable", (_U,), (0x8037,)),
        ("glPolygonOffset", (_F, _F), (10.0, 10.0)),
    ],
    "depth range": [("glDepthRange", (ctypes.c_double, ctypes.c_double), (0.5, 1.0))],
    "pack row length": [("glPixelStorei", (_U, _I), (0x0D02, 7))],
    "first vertex provoking": [("glProvokingVertex", (_U,), (0x8E4D,))],
    "primitive restart at index 0": [
        ("glEnable", (_U,), (0x8F9D,)),
        ("glPrimitiveRestartIndex", (_U,), (0,)),
    ],
    "scissor": [("glEnable", (_U,), (0x0C11,)), ("glScissor", (_I,) * 4, (0, 0, 4, 4))],
    "multisample off": [("glDisable", (_U,), (0x809D,))],
    "sampler on unit 0": [],  # made below: a sampler with GL_NEAREST bound to unit 0
}
FLAT = replace(
    SCENES[0],
    objects=tuple(replace(o, shading="flat") for o in SCENES[0].objects),
)


@pytest.mark.parametrize("what", list(OWN_STATE))
def test_state_changed_in_renderer_current_does_not_change_its_images(what):
    scenes = (*SCENES, MSAA, FLAT)
    with Renderer() as r:
        want = [r.render(s) for s in scenes]
        with r.current():
            for name, argtypes, args in OWN_STATE[what]:
                _gl(name, None, *argtypes)(*args)
            if what == "sampler on unit 0":
                sampler = r.ctx.sampler(filter=(moderngl.NEAREST, moderngl.NEAREST))
                sampler.use(0)
            assert r.ctx.error == "GL_NO_ERROR"
        with r.current():
            assert r.ctx.error == "GL_NO_ERROR"  # and putting it back made none
        for s, image in zip(scenes, want, strict=True):
            got = r.render(s)
            assert np.array_equal(got.color, image.color), (what, s.source)
            assert np.array_equal(got.depth, image.depth), (what, s.source)


@pytest.mark.parametrize("api", ["opengl", "gles"])
def test_a_surfaceless_context_puts_the_applications_back_when_destroyed(app, api):
    """The context the export's check draws in (verify.exported.draw_export)."""
    from glsl_fixedfunc.gl.context import surfaceless_egl

    app.draw()
    state = app.state()
    s = surfaceless_egl(api)
    assert egl_current()[3] == s.binding.handle
    s.destroy()
    _check(app, state, f"surfaceless_egl({api!r}).destroy()")
