"""The multisample resolve pass (glsl_fixedfunc/resolve.py) against GL's own
resolve, glBlitFramebuffer of the same multisampled frame: the same color (the
mean of the samples) and the same depth, bit for bit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.passes import resolve
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.tools.bench.frames import frame_scene

SCENES = ["shading_modes.toml", "textured_crate.toml", "two_sided.toml", "fog_exp2.toml"]


def _blit(self, color, depth, drawn, out):
    self.ctx.copy_framebuffer(out, drawn)


def _scenes(samples):
    out = [frame_scene(3, 96, shading, samples=samples) for shading in ("gouraud", "phong")]
    for name in SCENES:
        s = load_scene(f"scenes/{name}")
        out.append(replace(s, output=replace(s.output, size=(96, 80), samples=samples)))
    return out


@pytest.mark.parametrize("samples", [1, 2, 4])
def test_the_pass_resolves_as_the_blit_does(renderer, monkeypatch, samples):
    assert renderer._resolver.available  # llvmpipe has textureSamples: the pass is used
    if samples > renderer.ctx.max_samples:
        pytest.skip(f"the context has at most {renderer.ctx.max_samples} samples")
    scenes = _scenes(samples)
    ours = [(renderer.render(s), renderer.render(s, float_color=True)) for s in scenes]
    monkeypatch.setattr(resolve.Resolver, "apply", _blit)
    with Renderer() as blitting:
        for s, (eight, floats) in zip(scenes, ours):
            ref = blitting.render(s)
            assert np.array_equal(eight.color, ref.color)
            assert np.array_equal(eight.depth, ref.depth)
            ref_f = blitting.render(s, float_color=True)
            assert np.array_equal(floats.float_color, ref_f.float_color)
    # and multisampling did something: edges differ from the single-sampled frame
    single = renderer.render(replace(scenes[0], output=replace(scenes[0].output, samples=0)))
    if samples > 1:
        assert (single.color != ours[0][0].color).any()


def test_the_probe_finds_the_samples_the_texture_really_has(renderer):
    llvmpipe = "llvmpipe" in renderer.info["GL_RENDERER"]
    with renderer._current():
        for asked in (1, 2, 4):
            tex = renderer.ctx.texture((4, 4), 4, samples=asked)
            real = renderer._resolver.samples(tex)
            tex.release()
            assert real >= asked
            if llvmpipe:  # llvmpipe makes 1 and 2 into 4, what the blit above averages
                assert real == 4
