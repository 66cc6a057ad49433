"""Resolving a multisampled frame into the single-sampled image read back.

A frame with ``output.samples`` > 0 is drawn into multisampled color and depth
textures; one full-viewport pass of ``shaders/resolve_fragment.glsl`` then writes
each pixel's color as the mean of its samples and its depth as sample 0's into
the single-sampled framebuffer that is read back. That is what two
glBlitFramebuffer calls (color, then depth) give on llvmpipe, bit for bit
(tests/test_resolve.py), in one pass (docs/bench/llvmpipe.md, the msaa rows:
the depth blit costs as much as the color one).

An implementation may give a texture more samples than were asked for (llvmpipe
makes 1 and 2 into 4), so the pass is compiled for the number the texture
really has, learnt once per requested number and format from a 1 x 1 probe that
writes ``textureSamples()``. Both need GL_ARB_shader_texture_image_samples
(core in OpenGL 4.5); without it the frame is resolved with the two blits.

The integer target of ``output.instance`` is resolved by a pass of its own
(:meth:`Resolver.apply_instance`): each pixel takes sample 0's object index, the
sample its depth comes from, so that an index is never a mean of two objects';
that of ``output.normal`` likewise takes sample 0's normal
(:meth:`Resolver.apply_normal`).
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..shading.shaders import GLSL_VERSION, numbered
from .screen import SAMPLER_UNITS, ScreenPasses, vertex_source

EXTENSION = "GL_ARB_shader_texture_image_samples"
COLOR_UNIT = SAMPLER_UNITS["u_resolve_color"]
DEPTH_UNIT = SAMPLER_UNITS["u_resolve_depth"]
INSTANCE_UNIT = SAMPLER_UNITS["u_resolve_instance"]
NORMAL_UNIT = SAMPLER_UNITS["u_resolve_normal"]


def assemble(samples: int | str | None) -> tuple[str, str]:
    """The (vertex, fragment) source of the resolve of ``samples`` samples, of
    the probe (``None``), of the instance target (``"instance"``) or of the
    normal target (``"normal"``)."""
    vertex = vertex_source()
    if samples is None:
        which = "#define RESOLVE_PROBE 1\n"
    elif samples == "instance":
        which = "#define RESOLVE_INSTANCE 1\n"
    elif samples == "normal":
        which = "#define RESOLVE_NORMAL 1\n"
    else:
        which = f"#define RESOLVE_SAMPLES {samples}\n"
    fragment = (
        GLSL_VERSION
        + f"#extension {EXTENSION} : require\n"
        + which
        + numbered("resolve_fragment.glsl")
    )
    return vertex, fragment


class Resolver:
    """The resolve passes of one context (one per real sample count), compiled on
    first use."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.available = EXTENSION in ctx.extensions
        self._passes = ScreenPasses(ctx)
        self._counts: dict[tuple[int, str], int] = {}

    def _pass(self, samples: int | str | None) -> moderngl.VertexArray:
        return self._passes.get(samples, lambda: assemble(samples)[1])

    def samples(self, color: moderngl.Texture) -> int:
        """How many samples ``color`` really has."""
        key = (color.samples, color.dtype)
        n = self._counts.get(key)
        if n is None:
            ctx = self.ctx
            rb = ctx.renderbuffer((1, 1), 4)
            fbo = ctx.framebuffer(color_attachments=[rb])
            try:
                fbo.use()
                ctx.disable(moderngl.DEPTH_TEST)
                color.use(COLOR_UNIT)
                self._pass(None).render(moderngl.TRIANGLES, vertices=3)
                n = int(np.frombuffer(fbo.read(components=4), np.uint8)[0])
            finally:
                fbo.release()
                rb.release()
            self._counts[key] = n
        return n

    def apply(
        self,
        color: moderngl.Texture,
        depth: moderngl.Texture,
        drawn: moderngl.Framebuffer,
        out: moderngl.Framebuffer,
    ) -> None:
        """Resolve the multisampled ``color`` and ``depth`` (``drawn``'s
        attachments) into ``out`` (single-sampled color and depth, the same size)."""
        ctx = self.ctx
        if not self.available:
            ctx.copy_framebuffer(out, drawn)
            return
        resolve = self._pass(self.samples(color))
        out.color_mask = (True,) * 4
        out.depth_mask = True
        out.use()  # moderngl applies a framebuffer's masks when it is bound
        ctx.enable_only(moderngl.DEPTH_TEST)
        ctx.depth_func = "1"  # GL_ALWAYS: every pixel's depth is written
        color.use(COLOR_UNIT)
        depth.use(DEPTH_UNIT)
        resolve.render(moderngl.TRIANGLES, vertices=3)
        ctx.disable(moderngl.DEPTH_TEST)

    def apply_instance(self, instance: moderngl.Texture, out: moderngl.Framebuffer) -> None:
        """Resolve the multisampled integer ``instance`` texture into ``out`` (its
        one single-sampled attachment): sample 0's index in each pixel."""
        ctx = self.ctx
        out.color_mask = (True,) * 4
        out.use()
        ctx.disable(moderngl.DEPTH_TEST)
        instance.use(INSTANCE_UNIT)
        self._pass("instance").render(moderngl.TRIANGLES, vertices=3)

    def apply_normal(self, normal: moderngl.Texture, out: moderngl.Framebuffer) -> None:
        """Resolve the multisampled float ``normal`` texture into ``out`` (its one
        single-sampled attachment): sample 0's normal in each pixel."""
        ctx = self.ctx
        out.color_mask = (True,) * 4
        out.use()
        ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND)
        normal.use(NORMAL_UNIT)
        self._pass("normal").render(moderngl.TRIANGLES, vertices=3)

    def release(self) -> None:
        self._passes.release()
