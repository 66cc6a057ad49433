"""Fixed-function lighting in a moderngl context you own.

For applications that have their own context, framebuffers and vertex arrays
(moderngl-window, a Qt or GLFW window): :class:`FixedFunction` compiles each
object's specialized program and packs and binds its uniform blocks, exactly as
:class:`~glsl_fixedfunc.render.renderer.Renderer` does (it uses the same plan,
:func:`~glsl_fixedfunc.render.plan.plan_scene`, and the same assembly). Drawing,
depth testing, culling and the vertex arrays stay yours::

    ff = FixedFunction(ctx)
    prog = ff.program(scene, 0)               # object 0's variant
    vbo = ctx.buffer(ff.vertex_data(scene, 0))  # or your own buffer, same layout
    vao = ctx.vertex_array(prog, [(vbo, "3f 3f", "in_position", "in_normal")])
    ff.bind(scene, 0)                         # every uniform block, at its binding
    vao.render(moderngl.TRIANGLES)

Vertex attributes (``glsl_fixedfunc.shading.shaders.ATTRIBUTES``), float32:
``in_position`` vec3 at location 0, ``in_normal`` vec3 at 1, ``in_color``
vec4 at 2 (objects with per-vertex colors). The uniform blocks use the
bindings of ``glsl_fixedfunc.shading.std140.BINDING`` (0 to 6); :meth:`bind` binds
its own buffers there, so rebind yours afterwards if you share those
bindings. An object is given by its index in ``scene.objects`` or as the
object itself.

User clip planes (OpenGL 2.1 section 2.12) clip where the program's
``gl_ClipDistance[i]`` is enabled: :meth:`bind` enables GL_CLIP_DISTANCEi for
the object's planes (:meth:`clip_planes`) and disables the other five or six,
as glEnable(GL_CLIP_PLANEi) would for a fixed-function draw.

A textured object (OpenGL 2.1 sections 3.8.1, 3.8.4, 3.8.7-3.8.10, 3.8.13)
also reads ``in_uv`` (vec2 at location 3, in :meth:`vertex_data`), and
:meth:`bind` binds its texture to unit 0 (the program's ``u_texture``) with
the object's wrap and filter modes set as GL sets them (glTexParameteri, with
GL_MIRRORED_REPEAT; glGenerateMipmap for ``filter = "mipmap"``) and sets the
environment color. Textures are uploaded once per image (file, modification
time, size); :meth:`texture` returns the moderngl texture bound, so that an
application can bind it itself. Rebind your own unit 0 texture afterwards if
you use that unit.

An object's per-fragment operations (OpenGL 2.1 chapter 4) are GL state an
application sets before the draw, as it sets its front face and culling:
:meth:`fragment_ops` reports them (depth test and function, depth and color
masks, blend factors, equations and color), :meth:`apply_state` sets them in
the context for the framebuffer drawn into, :meth:`reset_state` puts back GL's
initial state. The alpha test needs nothing: it is compiled into the object's
program, with its reference in the Transform block :meth:`bind` binds.

An object of points or lines, or whose faces are drawn in a polygon mode or
with polygon offset (OpenGL 2.1 sections 3.3-3.5), is drawn in passes, each
with its own program and rasterization state: :meth:`draw` draws any object
from the application's vertex and index buffers as the renderer draws it.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
from collections.abc import Callable
from typing import Any

import moderngl
import numpy as np

from ..encoding import MAX_CLIP_PLANES
from ..gl import egl
from ..model.scene import Object, Scene
from ..shading import std140
from ..shading.shader_key import ShaderKey
from .binder import (
    GL_CLIP_DISTANCE0,
    MAX_PLANS,
    bind_textures,
    compile_program,
    program_cache,
    vertex_format,
)
from .fragment_ops import DEFAULT as DEFAULT_FRAGMENT_OPS
from .fragment_ops import FragmentOps, FragmentState
from .plan import ObjectPlan, Planner, ScenePlan, vertex_data
from .raster import MODERNGL_MODES, RasterState, point_uniforms
from .texture_cache import TextureCache


class FixedFunction:
    """Programs and uniform blocks for scenes' objects, in the context ``ctx``."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._programs = program_cache()
        self._planner = Planner(max_plans=MAX_PLANS)
        self._buffers = {
            b.name: ctx.buffer(reserve=b.size) for b in std140.BLOCKS
        }  # one buffer per block
        self._textures = TextureCache(_ForeignGL(ctx))  # type: ignore[arg-type]
        self._fragment_state = FragmentState(ctx, _ForeignGL(ctx).proc_address)
        self._raster_state = RasterState(ctx, _ForeignGL(ctx).proc_address)

    def plan(self, scene: Scene) -> ScenePlan:
        """The scene's plan ("auto" shading resolved), kept for the MAX_PLANS most
        recently planned scenes as the Renderer keeps them."""
        return self._planner.plan(scene)

    def object_plan(self, scene: Scene, obj: int | Object) -> ObjectPlan:
        """The plan of one object of ``scene``, given by its index or as the
        object itself (a ValueError where it is not in the scene)."""
        plan = self.plan(scene)
        if isinstance(obj, Object):
            matches = [i for i, o in enumerate(scene.objects) if o is obj]
            matches = matches or [i for i, o in enumerate(scene.objects) if o == obj]
            if not matches:
                raise ValueError("the object is not in the scene")
            obj = matches[0]
        return plan.objects[obj]

    def program(self, scene: Scene, obj: int | Object) -> moderngl.Program:
        """The object's program, compiled on first use of its variant, with its
        uniform blocks set to their bindings."""
        return self._program(self.object_plan(scene, obj).key)

    def _program(self, key: ShaderKey) -> moderngl.Program:
        prog = self._programs.get(key)
        if prog is None:
            prog = compile_program(self.ctx, key)
            self._programs.put(key, prog)
        return prog

    def draw(
        self, scene: Scene, obj: int | Object, vbo: moderngl.Buffer, ibo: moderngl.Buffer
    ) -> None:
        """Draw the object from the application's buffers of :meth:`vertex_data` and
        :meth:`index_data`, after :meth:`bind` (and :meth:`apply_state`), as the
        renderer draws it: filled triangles with :meth:`program`, culling as the
        object culls; an object of points or lines, or whose faces have a polygon
        mode or offset (OpenGL 2.1 sections 3.3-3.5, render/raster.py), in each of
        its passes with the pass's program, primitive, polygon mode, culling, line
        width, point size (for the viewport current in the context) and polygon
        offset, GL's initial rasterization state put back afterwards. The front face
        is the application's to set (``ctx.front_face``)."""
        op = self.object_plan(scene, obj)
        ctx = self.ctx
        draws = op.draws or ((None, op.key),)
        try:
            for draw, key in draws:
                prog = self._program(key)
                if op.textures:
                    self._bind_textures(scene, op, prog)
                cull = op.cull if draw is None else draw.cull or "none"
                if cull == "none":
                    ctx.disable(moderngl.CULL_FACE)
                else:
                    ctx.enable(moderngl.CULL_FACE)
                    ctx.cull_face = cull
                mode = moderngl.TRIANGLES
                if draw is not None:
                    if draw.points:
                        point_uniforms(prog, op.raster, ctx.viewport, scene.output.samples)
                    self._raster_state.apply(op.raster, draw)
                    mode = MODERNGL_MODES[op.raster.mode]
                content = [(vbo, *vertex_format(op.mesh, prog))]
                vao = ctx.vertex_array(prog, content, index_buffer=ibo, index_element_size=4)
                try:
                    vao.render(mode)
                finally:
                    vao.release()
        finally:
            if op.draws:
                self._raster_state.reset()

    def bind(self, scene: Scene, obj: int | Object) -> None:
        """Pack the object's uniform blocks (the scene's lights, light model, fog
        and clip planes, the object's transform, materials and products) into this
        instance's buffers and bind each at its binding; enable GL_CLIP_DISTANCEi
        for the object's clip planes, disable the others."""
        op = self.object_plan(scene, obj)
        for name, data in self.plan(scene).blocks(op.index).items():
            buf = self._buffers[name]
            buf.write(data)
            buf.bind_to_uniform_block(std140.BINDING[name])
        if op.textures:
            self._bind_textures(scene, op)
        for i in range(MAX_CLIP_PLANES):
            if i in op.clip_planes:
                self.ctx.enable_direct(GL_CLIP_DISTANCE0 + i)
            else:
                self.ctx.disable_direct(GL_CLIP_DISTANCE0 + i)

    def clip_planes(self, scene: Scene, obj: int | Object) -> tuple[int, ...]:
        """The user clip planes that clip the object (section 2.12), ascending: the
        GL_CLIP_DISTANCEi :meth:`bind` enables."""
        return self.object_plan(scene, obj).clip_planes

    def texture(self, scene: Scene, obj: int | Object, unit: int = 0) -> moderngl.Texture | None:
        """The object's texture of texture unit ``unit``, uploaded where it is not
        yet, bound (every unit of the object is) with the unit's wrap modes,
        filters and level limits; None for a unit without a texture. An image
        beyond GL_MAX_TEXTURE_SIZE is a SceneError naming
        ``objects[i].texture.image``."""
        op = self.object_plan(scene, obj)
        if unit >= len(op.textures) or op.textures[unit] is None:
            return None
        return self._bind_textures(scene, op)[unit]

    def textures(self, scene: Scene, obj: int | Object) -> list[Any]:
        """Every texture unit's texture of the object, bound (None where a unit has
        none)."""
        op = self.object_plan(scene, obj)
        return self._bind_textures(scene, op) if op.textures else []

    def _bind_textures(
        self, scene: Scene, op: ObjectPlan, prog: moderngl.Program | None = None
    ) -> list[Any]:
        prog = prog if prog is not None else self.program(scene, op.index)
        max_size = int(self.ctx.info["GL_MAX_TEXTURE_SIZE"])
        return bind_textures(self._textures, scene, op.index, op.textures, prog, max_size)

    def fragment_ops(self, scene: Scene, obj: int | Object) -> FragmentOps:
        """The object's depth test, blending and color mask (OpenGL 2.1 sections
        4.1.5, 4.1.8, 4.2.2), as the renderer sets them before its draw."""
        return self.object_plan(scene, obj).fragment

    def apply_state(
        self, scene: Scene, obj: int | Object, fbo: moderngl.Framebuffer | None = None
    ) -> None:
        """Set the object's :meth:`fragment_ops` in this context for draws into
        ``fbo`` (default: the context's bound framebuffer, ``ctx.fbo``), which is
        bound again: moderngl applies a framebuffer's write masks when it is bound.
        What the next object needs, it sets again; :meth:`reset_state` puts back
        GL's initial state."""
        target = fbo if fbo is not None else self.ctx.fbo
        self._fragment_state.apply(target, self.fragment_ops(scene, obj))

    def reset_state(self, fbo: moderngl.Framebuffer | None = None) -> None:
        """GL's initial per-fragment state: depth test GL_LESS writing depth, every
        channel written, blending off (GL_ONE, GL_ZERO, GL_FUNC_ADD, color 0)."""
        target = fbo if fbo is not None else self.ctx.fbo
        self._fragment_state.apply(target, DEFAULT_FRAGMENT_OPS)

    def vertex_data(self, scene: Scene, obj: int | Object) -> bytes:
        """The vertices the renderer draws for the object, interleaved float32."""
        return vertex_data(self.object_plan(scene, obj).mesh).tobytes()

    def index_data(self, scene: Scene, obj: int | Object) -> bytes:
        """The object's triangle indices, uint32."""
        indices = self.object_plan(scene, obj).mesh.indices
        return np.ascontiguousarray(indices, dtype=np.uint32).tobytes()

    def vertex_format(self, scene: Scene, obj: int | Object) -> tuple[str, ...]:
        """moderngl's buffer format and attribute names for :meth:`vertex_data`
        (``("3f 3f", "in_position", "in_normal")``), where the program reads
        them; the others are skipped."""
        return vertex_format(self.object_plan(scene, obj).mesh, self.program(scene, obj))

    def release(self) -> None:
        """Release the programs, buffers and textures this instance made."""
        self._programs.clear()
        for b in self._buffers.values():
            b.release()
        self._textures.release()
        self._planner.clear()


class _ForeignGL:
    """The context and function lookup a TextureCache needs, for a context the
    application made: GL functions moderngl does not wrap come from
    eglGetProcAddress (:func:`glsl_fixedfunc.gl.egl.proc_address`), else
    glXGetProcAddressARB (whichever finds it)."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx

    def proc_address(self, name: str) -> int:
        addr = egl.proc_address(name)
        if addr:
            return addr
        glx = _glx_get_proc_address()
        return int(glx(name.encode()) or 0) if glx is not None else 0


@functools.cache
def _glx_get_proc_address() -> Callable[[bytes], int | None] | None:
    """libGL's glXGetProcAddressARB (GLX 1.4 section 3.3.12), loaded once; None
    where there is no libGL."""
    path = ctypes.util.find_library("GL")
    if path is None:
        return None
    try:
        f = ctypes.CDLL(path).glXGetProcAddressARB
    except (OSError, AttributeError):
        return None
    f.restype = ctypes.c_void_p
    f.argtypes = [ctypes.c_char_p]
    return f  # type: ignore[no-any-return]
