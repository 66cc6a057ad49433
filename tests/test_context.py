"""Headless contexts: moderngl's EGL backend, Mesa's surfaceless EGL platform as
its fallback, and the messages when neither works."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.errors import ContextError
from glsl_fixedfunc.gl import context
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.render.renderer import Renderer

SCENES = Path(__file__).resolve().parent.parent / "scenes"


def test_surfaceless_context_renders_the_same_image(renderer):
    scene = load_scene(SCENES / "gold_sphere.toml").with_size(64, 64)
    gl = context.create_surfaceless_context()
    try:
        assert gl.backend == "egl" and gl.version.startswith(("3.3", "4."))
        with Renderer(context=gl) as r:
            first = r.render(scene)
            other = renderer.render(scene)  # another context in between
            again = r.render(scene)
        assert np.array_equal(first.color, other.color)
        assert np.array_equal(first.color, again.color)
    finally:
        gl.release()


def test_one_surfaceless_setup_serves_the_fallback_and_the_oracle(oracle):
    """The renderer's fallback (core profile) and the legacy oracle (compatibility
    profile) make their contexts on the one surfaceless display of glsl_fixedfunc.gl.egl."""
    from glsl_fixedfunc.gl import egl

    gl = context.create_surfaceless_context()
    try:
        assert "Compatibility" not in gl.version
        assert oracle._display == egl.surfaceless_display()
        assert "Compatibility" in oracle.info()["GL_VERSION"]
    finally:
        gl.release()


def test_falls_back_to_surfaceless_when_the_egl_device_backend_fails(monkeypatch):
    def broken(**kwargs):
        raise Exception("requested device index 0, but found 0 devices")

    made = []

    def surfaceless():
        made.append(real())
        return made[-1]

    real = context.create_surfaceless_context
    monkeypatch.setattr(context.moderngl, "create_standalone_context", broken)
    monkeypatch.setattr(context, "create_surfaceless_context", surfaceless)
    gl = context.create_context("egl")
    try:
        assert made == [gl]  # the fallback was taken, and its context returned
        assert gl.backend == "egl" and gl.version.startswith(("3.3", "4."))
        assert "Compatibility" not in gl.version
    finally:
        gl.release()


def test_message_when_no_egl_context_can_be_made(monkeypatch):
    def broken(**kwargs):
        raise Exception("eglInitialize failed (0x3001)")

    def also_broken():
        raise ContextError("eglInitialize failed: EGL_NOT_INITIALIZED")

    monkeypatch.setattr(context.moderngl, "create_standalone_context", broken)
    monkeypatch.setattr(context, "create_surfaceless_context", also_broken)
    with pytest.raises(ContextError) as info:
        context.create_context("egl")
    text = str(info.value)
    assert text.startswith(
        "cannot create an EGL context: eglInitialize failed (EGL_NOT_INITIALIZED)"
    )
    assert "surfaceless platform: eglInitialize failed: EGL_NOT_INITIALIZED" in text
    assert "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri" in text
    assert "0x3001" not in text


def test_unknown_backend():
    with pytest.raises(ContextError, match="unknown backend 'vulkan': expected one of egl, osmesa"):
        context.create_context("vulkan")


def test_egl_error_names():
    assert context.egl_error_name(0x3008) == "EGL_BAD_DISPLAY"
    assert context.egl_error_name(0x3999) == "unknown EGL error 0x3999"
