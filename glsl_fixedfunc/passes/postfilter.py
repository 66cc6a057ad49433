"""The screen-space anti-aliasing filter of ``output.antialias = "post"``.

After the scene is drawn single-sampled into a color and a depth texture, the
filter (``shaders/post_fragment.glsl``) writes the filtered image into a second
framebuffer, in three steps:

1. the color is copied across (glBlitFramebuffer), and that framebuffer's own
   depth buffer, the edge mask, is cleared to 1;
2. the mark pass runs over every pixel, reads the drawn depth around it and
   keeps only the pixels on a geometric edge (where the depth is not affine
   across the pixel), writing depth 0 into the mask there, no color;
3. the blend pass draws at depth 0.5 with GL_GREATER against the mask, so it
   shades only the edge pixels (llvmpipe skips the fragment program for blocks
   of pixels that all fail the depth test), each averaged with bilinear samples
   along the edge.

Every other pixel keeps its color exactly, and the depth read back is the drawn
one. Fixed-function OpenGL has no such stage: the oracles draw without it, and
``compare`` compares the image before it. The constants are defined here once
and emitted into the GLSL as #defines.
"""

from __future__ import annotations

import moderngl

from ..shading.shaders import GLSL_VERSION, numbered
from .screen import SAMPLER_UNITS, ScreenPasses, vertex_source

EDGE_SLOPE = 0.25
"""A pixel is an edge where the depth's second difference across it (along x or
y) exceeds this times its larger first difference ..."""
EDGE_MIN = 1e-5
"""... plus this much window depth (far above DEPTH_COMPONENT24's 6e-8 steps)."""
TAPS = 2
"""Bilinear samples taken either side of an edge pixel along the edge."""

PASSES = {"mark": 0, "blend": 1}
"""The two passes of shaders/post_fragment.glsl (POST_PASS_MARK, POST_PASS_BLEND)."""
MARK_Z = -1.0
BLEND_Z = 0.0
"""Where each pass draws its triangle (normalized device z): the mark pass writes
window depth 0 into the mask, the blend pass tests window depth 0.5 against it."""

COLOR_UNIT = SAMPLER_UNITS["u_post_color"]
DEPTH_UNIT = SAMPLER_UNITS["u_post_depth"]


def defines(name: str) -> str:
    """The #defines of pass ``name`` ("mark" or "blend")."""
    ids = "".join(f"#define POST_PASS_{k.upper()} {v}\n" for k, v in PASSES.items())
    return (
        ids
        + f"#define POST_PASS {PASSES[name]}\n"
        + f"#define POST_EDGE_SLOPE {EDGE_SLOPE!r}\n"
        + f"#define POST_EDGE_MIN {EDGE_MIN!r}\n"
        + f"#define POST_TAPS {TAPS}\n"
    )


def assemble(name: str) -> tuple[str, str]:
    """The (vertex, fragment) source of pass ``name``'s program."""
    vertex = vertex_source()
    fragment = (
        GLSL_VERSION
        + "#extension GL_ARB_texture_gather : enable\n"
        + defines(name)
        + numbered("post_fragment.glsl")
    )
    return vertex, fragment


def prepare_attachments(color: moderngl.Texture, depth: moderngl.Texture) -> None:
    """Set the sampling the passes expect: color bilinear and clamped to the
    edge, depth nearest without comparison, clamped."""
    color.filter = (moderngl.LINEAR, moderngl.LINEAR)
    color.repeat_x = color.repeat_y = False
    depth.compare_func = ""
    depth.filter = (moderngl.NEAREST, moderngl.NEAREST)
    depth.repeat_x = depth.repeat_y = False


class PostFilter:
    """The filter's two programs in one context, compiled on first use."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._passes = ScreenPasses(ctx)

    def _pass(self, name: str, z: float) -> moderngl.VertexArray:
        # assemble is looked up when called, so that a test can replace it
        return self._passes.get(name, lambda: assemble(name)[1], z)

    def apply(
        self,
        color: moderngl.Texture,
        depth: moderngl.Texture,
        drawn: moderngl.Framebuffer,
        out: moderngl.Framebuffer,
        out_color: moderngl.Framebuffer,
    ) -> None:
        """Filter ``color`` (with its ``depth``; both attached to ``drawn``) into
        ``out``, whose depth buffer is the mask; ``out_color`` is ``out``'s color
        attachment alone, ``drawn``'s color is copied into it first."""
        ctx = self.ctx
        mark = self._pass("mark", MARK_Z)
        blend = self._pass("blend", BLEND_Z)
        ctx.copy_framebuffer(out_color, drawn)
        # moderngl applies a framebuffer's masks when it is bound: set, then use
        out.color_mask = (False,) * 4
        out.depth_mask = True
        out.use()
        out.clear(depth=1.0)
        ctx.enable_only(moderngl.DEPTH_TEST)
        ctx.depth_func = "1"  # GL_ALWAYS: the mark pass writes where it keeps a pixel
        color.use(COLOR_UNIT)
        depth.use(DEPTH_UNIT)
        mark.render(moderngl.TRIANGLES, vertices=3)
        out.color_mask = (True,) * 4
        out.depth_mask = False
        out.use()
        ctx.depth_func = ">"
        blend.render(moderngl.TRIANGLES, vertices=3)
        out.depth_mask = True
        ctx.disable(moderngl.DEPTH_TEST)

    def release(self) -> None:
        self._passes.release()
