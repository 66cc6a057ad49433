"""Shared fixtures: one GLSL renderer (and one legacy-GL oracle) per test session."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"

# PyOpenGL picks its platform at first import: the oracle needs EGL.
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="session")
def renderer():
    from glsl_fixedfunc.render.renderer import Renderer

    r = Renderer()
    yield r
    r.close()


@pytest.fixture(scope="session")
def oracle():
    from glsl_fixedfunc.verify.legacy import LegacyRenderer

    o = LegacyRenderer()
    yield o
    o.close()


@pytest.fixture(scope="module")
def own_context():
    """A moderngl context of the application's own (standalone EGL, GL 3.3)."""
    import moderngl

    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as e:  # no EGL device: the renderer falls back, this test cannot
        pytest.skip(f"no standalone EGL context: {e}")
    yield ctx
    ctx.release()


def _app_draw(ctx, ff, scene):  # noqa: ANN001, ANN202
    """What an application does with FixedFunction: its framebuffer, its buffers,
    its state, each object's per-fragment state set with apply_state."""
    import moderngl
    import numpy as np

    from glsl_fixedfunc.shading.uniforms import clamped_color

    width, height = scene.output.size
    fbo = ctx.framebuffer(
        color_attachments=[ctx.renderbuffer((width, height), 4)],
        depth_attachment=ctx.depth_renderbuffer((width, height)),
    )
    fbo.use()
    ctx.viewport = (0, 0, width, height)
    ctx.enable_only(moderngl.DEPTH_TEST)
    ctx.depth_func = "<"
    fbo.clear(*clamped_color(scene.output.background), depth=1.0)
    for i, obj in enumerate(scene.objects):
        prog = ff.program(scene, i)
        vbo = ctx.buffer(ff.vertex_data(scene, i))
        ibo = ctx.buffer(ff.index_data(scene, i))
        vao = ctx.vertex_array(
            prog, [(vbo, *ff.vertex_format(scene, i))], index_buffer=ibo, index_element_size=4
        )
        ff.bind(scene, obj)
        ff.apply_state(scene, i)  # the per-fragment operations (chapter 4)
        ctx.front_face = obj.front_face
        if ff.object_plan(scene, i).draws:  # points, lines, polygon modes: its passes
            ff.draw(scene, i, vbo, ibo)
        else:
            if obj.cull == "none":
                ctx.disable(moderngl.CULL_FACE)
            else:
                ctx.enable(moderngl.CULL_FACE)
                ctx.cull_face = obj.cull
            vao.render(moderngl.TRIANGLES)
        for o in (vao, vbo, ibo):
            o.release()
    ff.reset_state()
    color = np.frombuffer(fbo.read(components=4), np.uint8).reshape(height, width, 4)
    fbo.release()
    return color[::-1]


@pytest.fixture
def app_draw():
    """The application's draw through FixedFunction: ``app_draw(ctx, ff, scene)``
    returns the RGBA image, top row first."""
    return _app_draw


@pytest.fixture(scope="session")
def legacy_trace(tmp_path_factory):
    """``legacy_trace(name)``: the apitrace trace of tests/legacy_programs/NAME.c,
    compiled and traced once per session; skips without gcc/apitrace, fails
    instead where GLSL_FIXEDFUNC_REQUIRE_APITRACE is set (CI)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "legacy_programs_build", ROOT / "tests" / "legacy_programs" / "build.py"
    )
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    out = tmp_path_factory.mktemp("legacy_traces")

    def trace(name: str) -> Path:
        reason = build.missing_tools()
        if reason is not None:
            if os.environ.get("GLSL_FIXEDFUNC_REQUIRE_APITRACE"):
                pytest.fail(f"{reason}, and GLSL_FIXEDFUNC_REQUIRE_APITRACE is set (CI)")
            pytest.skip(reason)
        return build.traced(name, out)

    return trace


@pytest.fixture(autouse=True)
def _stop_kept_batch_workers():
    """render_many keeps its workers for the next call: none outlive a test."""
    yield
    pool = sys.modules.get("glsl_fixedfunc.batch.pool")
    if pool is not None:
        pool.close_workers()
