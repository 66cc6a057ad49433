"""Several Renderers in one thread: each operation runs in the Renderer's own
context, so creating, using, collecting or closing one never changes what
another draws, and what was current before is current again afterwards."""

from __future__ import annotations

import gc
from dataclasses import replace

import moderngl
import numpy as np
import pytest

from glsl_fixedfunc.geometry import triangles
from glsl_fixedfunc.gl.current import egl_current
from glsl_fixedfunc.model.scene import Object, Output, Primitive, Scene
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.tools.soak import mixed_scenes

SCENES = mixed_scenes()


def _images(r: Renderer) -> list[np.ndarray]:
    return [r.render(s).color for s in SCENES]


def _same(a: list[np.ndarray], b: list[np.ndarray]) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_a_second_renderer_does_not_change_the_first(backend, renderer):
    want = _images(renderer)  # another context, the suite's EGL renderer
    with Renderer(backend) as first:
        assert _same(_images(first), want)
        with Renderer(backend) as second:
            assert _same(_images(first), want)
            assert _same(_images(second), want)
            assert _same(_images(first), want)
        # the second closed while the first's objects exist
        assert _same(_images(first), want)


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_closing_one_renderer_while_another_is_current(backend, renderer):
    want = _images(renderer)
    first = Renderer(backend)
    second = Renderer(backend)
    try:
        _images(second)
        _images(first)  # the first's context is current now
        second.close()
        for _ in range(2):
            assert _same(_images(first), want)
    finally:
        first.close()
        second.close()


def test_egl_and_osmesa_renderers_alternate(renderer):
    want = _images(renderer)
    with Renderer("osmesa") as osm, Renderer("egl") as egl:
        for _ in range(2):
            assert _same(_images(osm), want)
            assert _same(_images(egl), want)
        assert osm.info["backend"] == "osmesa" and egl.info["backend"] == "egl"
        assert _same(_images(osm), want)


def test_an_applications_context_is_current_again_afterwards(renderer):
    app = moderngl.create_standalone_context(backend="egl", require=330)
    try:
        before = egl_current()
        assert before[3]
        fbo = app.simple_framebuffer((4, 4))
        fbo.use()
        renderer.render(SCENES[0])
        assert renderer.info["backend"] == "egl"
        assert egl_current() == before
        # and it is the application's context that GL calls reach
        fbo.clear(0.0, 1.0, 0.0, 1.0)
        pixels = np.frombuffer(fbo.read(components=4), np.uint8).reshape(4, 4, 4)
        assert (pixels == [0, 255, 0, 255]).all()
    finally:
        app.release()


def test_meshes_collected_while_another_renderer_is_current(renderer):
    # a primitive no other test uses: its meshes live only in the caches cleared below
    sphere = Object(primitive=Primitive.make("icosphere", subdivisions=1, radius=0.9375))
    scene = Scene(objects=(sphere,), output=Output(size=(48, 48)))
    want = renderer.render(scene).color
    others = _images(renderer)
    with Renderer() as first, Renderer() as second:
        assert np.array_equal(first.render(scene).color, want)
        assert _same(_images(second), others)  # the second's context is current
        first._planner.clear()
        triangles.primitive_triangles.cache_clear()
        triangles._mesh_cache.clear()
        gc.collect()
        assert _same(_images(second), others)
        assert np.array_equal(first.render(replace(scene)).color, want)


def test_an_unclosed_renderer_collected_while_another_is_current(renderer):
    want = _images(renderer)
    with Renderer() as kept:
        dropped = Renderer()
        _images(dropped)
        _images(kept)
        del dropped
        gc.collect()
        assert _same(_images(kept), want)
