"""The screen-space anti-aliasing filter of ``output.antialias = "post"``.

After the scene is drawn single-sampled, one full-viewport pass of
``shaders/post_fragment.glsl`` reads the color and depth attachments (as
textures) and writes the filtered color to a second framebuffer; the depth is
read back as drawn. Pixels on a geometric edge (where the depth buffer is not
affine across the pixel) are averaged with bilinear samples along the edge;
every other pixel is kept exactly. Fixed-function OpenGL has no such stage: the
oracles draw without it, and ``compare`` compares the image before it.

The constants are defined here once and emitted into the GLSL as #defines.
"""

from __future__ import annotations

import moderngl

from .shaders import GLSL_VERSION, source

EDGE_SLOPE = 0.25
"""A pixel is an edge where the depth's second difference across it (along x or
y) exceeds this times its larger first difference ..."""
EDGE_MIN = 1e-5
"""... plus this much window depth (far above DEPTH_COMPONENT24's 6e-8 steps)."""
TAPS = 2
"""Bilinear samples taken either side of an edge pixel along the edge."""

COLOR_UNIT = 14
DEPTH_UNIT = 15
"""The texture units the pass binds (objects' textures use unit 0)."""


def defines() -> str:
    return (
        f"#define POST_EDGE_SLOPE {EDGE_SLOPE!r}\n"
        f"#define POST_EDGE_MIN {EDGE_MIN!r}\n"
        f"#define POST_TAPS {TAPS}\n"
    )


def assemble() -> tuple[str, str]:
    """The (vertex, fragment) source of the filter's program."""
    vertex = GLSL_VERSION + "#line 1 6\n" + source("post_vertex.glsl")
    fragment = GLSL_VERSION + defines() + "#line 1 7\n" + source("post_fragment.glsl")
    return vertex, fragment


def prepare_attachments(color: moderngl.Texture, depth: moderngl.Texture) -> None:
    """Set the sampling the pass expects: color bilinear and clamped to the edge,
    depth nearest without comparison."""
    color.filter = (moderngl.LINEAR, moderngl.LINEAR)
    color.repeat_x = color.repeat_y = False
    depth.compare_func = ""
    depth.filter = (moderngl.NEAREST, moderngl.NEAREST)
    depth.repeat_x = depth.repeat_y = False


class PostFilter:
    """The filter's program in one context, compiled on first use."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._program: moderngl.Program | None = None
        self._vao: moderngl.VertexArray | None = None

    def apply(
        self, color: moderngl.Texture, depth: moderngl.Texture, out: moderngl.Framebuffer
    ) -> None:
        """Filter ``color`` (with its ``depth``) into ``out``, the same size."""
        ctx = self.ctx
        if self._vao is None:
            vs, fs = assemble()
            self._program = ctx.program(vertex_shader=vs, fragment_shader=fs)
            self._program["u_post_color"].value = COLOR_UNIT
            self._program["u_post_depth"].value = DEPTH_UNIT
            self._vao = ctx.vertex_array(self._program, [])
        out.use()
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        color.use(COLOR_UNIT)
        depth.use(DEPTH_UNIT)
        self._vao.render(moderngl.TRIANGLES, vertices=3)

    def release(self) -> None:
        if self._vao is not None:
            self._vao.release()
            self._vao = None
        if self._program is not None:
            self._program.release()
            self._program = None
