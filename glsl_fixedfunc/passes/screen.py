"""Full-viewport passes over a drawn image (the multisample resolve, the post
filter): one triangle from ``shaders/screen_vertex.glsl`` and a fragment stage
of their own, compiled on first use and kept by key for one context."""

from __future__ import annotations

from collections.abc import Callable, Hashable

import moderngl

from ..shading.shaders import GLSL_VERSION, numbered

SAMPLER_UNITS = {
    "u_resolve_normal": 10,
    "u_resolve_instance": 11,
    "u_resolve_color": 12,
    "u_resolve_depth": 13,
    "u_post_color": 14,
    "u_post_depth": 15,
}
"""The texture unit of every sampler the passes read, one table so that no two
share a unit (objects' textures use unit 0)."""


def vertex_source() -> str:
    """The vertex stage every such pass shares."""
    return GLSL_VERSION + numbered("screen_vertex.glsl")


class ScreenPasses:
    """The passes of one context, by key, their samplers set to
    :data:`SAMPLER_UNITS`."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._passes: dict[Hashable, tuple[moderngl.Program, moderngl.VertexArray]] = {}

    def get(
        self, key: Hashable, fragment: Callable[[], str], z: float = 0.0
    ) -> moderngl.VertexArray:
        """The pass ``key``, compiled from ``fragment()`` on first use, its
        triangle at normalized device z ``z``; render it with ``vertices=3``."""
        hit = self._passes.get(key)
        if hit is None:
            prog = self.ctx.program(vertex_shader=vertex_source(), fragment_shader=fragment())
            for name, unit in SAMPLER_UNITS.items():
                if name in prog:
                    prog[name].value = unit
            prog["u_screen_z"].value = z
            hit = self._passes[key] = (prog, self.ctx.vertex_array(prog, []))
        return hit[1]

    def release(self) -> None:
        for prog, vao in self._passes.values():
            vao.release()
            prog.release()
        self._passes.clear()
