"""Binding one object for a draw, the one way for both drawing front ends.

:class:`~glsl_fixedfunc.render.renderer.Renderer` (its own headless context) and
:class:`~glsl_fixedfunc.render.fixed_function.FixedFunction` (a context the
application owns) compile the same programs, read the same interleaved
vertices and bind textures the same way; the functions here are that one way,
and the limits of the caches both keep are defined here once.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import moderngl

from ..errors import RenderError
from ..geometry.textures import UnitTexels
from ..lru import LRU
from ..model.scene import Scene
from ..shading import std140
from ..shading.shader_key import ShaderKey
from ..shading.shaders import SOURCE_NUMBERS, assemble
from .plan import mesh_attributes
from .texture_cache import TEXTURE_UNIT, TextureCache

MAX_PLANS = 64
"""Scenes whose prepared uniform bytes and meshes are kept."""
MAX_PROGRAMS = 128
"""Compiled shader variants kept."""

GL_CLIP_DISTANCE0 = 0x3000
"""glEnable(GL_CLIP_DISTANCE0 + i): gl_ClipDistance[i] clips (OpenGL 3.3 section
2.20; the value of fixed-function GL_CLIP_PLANE0)."""


def set_clip_distances(
    ctx: moderngl.Context, enabled: tuple[int, ...], wanted: tuple[int, ...]
) -> tuple[int, ...]:
    """Enable GL_CLIP_DISTANCEi for the planes in ``wanted``, disable those in
    ``enabled`` that are not (moderngl wraps neither: ``enable_direct``); returns
    ``wanted``, what is now enabled."""
    for i in enabled:
        if i not in wanted:
            ctx.disable_direct(GL_CLIP_DISTANCE0 + i)
    for i in wanted:
        if i not in enabled:
            ctx.enable_direct(GL_CLIP_DISTANCE0 + i)
    return wanted


def compile_program(ctx: moderngl.Context, key: ShaderKey) -> moderngl.Program:
    """``key``'s program in ``ctx``, its uniform blocks set to their bindings;
    compiler messages name the source files."""
    vs, fs = assemble(key)
    try:
        prog = ctx.program(vertex_shader=vs, fragment_shader=fs)
    except moderngl.Error as e:
        msg = str(e)
        for n, name in SOURCE_NUMBERS.items():
            msg = msg.replace(f"{n}:", f"{name}:")
        raise RenderError(f"shader variant {key} failed to compile: {msg}") from None
    for name, binding in std140.BINDING.items():
        if name in prog:
            prog[name].binding = binding
    return prog


def program_cache(on_evict: Any = None, capacity: int | None = None) -> LRU:
    """The bounded cache of compiled programs by :class:`ShaderKey`: the least
    recently used goes first, released (after ``on_evict(key, program)``, if given).
    ``capacity`` defaults to :data:`MAX_PROGRAMS`."""

    def evict(key: ShaderKey, prog: moderngl.Program) -> None:
        if on_evict is not None:
            on_evict(key, prog)
        prog.release()

    return LRU(MAX_PROGRAMS if capacity is None else capacity, evict)


def vertex_format(mesh: Any, prog: moderngl.Program) -> tuple[str, ...]:
    """moderngl's buffer format and attribute names for ``mesh``'s interleaved
    vertices (:func:`~glsl_fixedfunc.render.plan.vertex_data`) as ``prog`` reads
    them: ``("3f 3f", "in_position", "in_normal")``; attributes the program does
    not read are skipped (``12x``)."""
    present = [a for a, _ in mesh_attributes(mesh)]
    fmt = " ".join(a.format if a.name in prog else f"{4 * a.components}x" for a in present)
    return (fmt, *[a.name for a in present if a.name in prog])


def bind_textures(
    textures: TextureCache,
    scene: Scene,
    index: int,
    texels: Sequence[UnitTexels | None],
    prog: moderngl.Program,
    max_size: int,
) -> list[Any]:
    """Object ``index``'s textures bound, unit i's to texture unit
    ``TEXTURE_UNIT + i`` (the program's ``u_textureI``), with each unit's wrap
    modes, filters and level limits (glTexParameter; OpenGL 2.1 sections 3.8.4,
    3.8.7-3.8.10). An image beyond GL_MAX_TEXTURE_SIZE (``max_size``) is a
    SceneError naming ``objects[index].texture.image`` (``textures[i]`` for unit
    i > 0); the moderngl textures bound, by unit (None where a unit has none)."""
    obj = scene.objects[index]
    bound: list[Any] = []
    for unit, t in enumerate(texels):
        if t is None:
            bound.append(None)
            continue
        where = "texture" if unit == 0 else f"textures[{unit}]"
        what = "cube[0]" if t.target == "cube" else "image"
        t.check_size(max_size, f"objects[{index}].{where}.{what}", scene.source)
        tex = obj.textures[unit]
        assert tex is not None
        bound.append(textures.bind(t, tex, unit))
        name = f"u_texture{unit}"
        if name in prog:
            prog[name].value = TEXTURE_UNIT + unit
    return bound
