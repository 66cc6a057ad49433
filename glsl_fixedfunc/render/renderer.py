"""The renderer: scene model -> uniform blocks and vertex buffers -> GPU -> image.

A :class:`Renderer` owns one headless context and keeps what is expensive to
make across frames: compiled programs (by :class:`ShaderKey`), vertex buffers
and vertex arrays (by mesh), uniform buffers and framebuffers (by size).
Rendering a scene then only uploads the uniform blocks and draws.

Every cache is a bounded :class:`~glsl_fixedfunc.lru.LRU` (sizes below), so a
long-running process that renders ever new sizes, meshes or scenes keeps a
bounded amount of memory; what leaves a cache is released on the GPU.

Every operation (render, compile, info, close) makes the Renderer's own
context current first and puts back what was current before (see
:mod:`glsl_fixedfunc.gl.current`), so several Renderers, on one backend or
both, can be used side by side in one thread.
"""

from __future__ import annotations

import ctypes
import os
import sys
import threading
import weakref
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import moderngl
import numpy as np

from ..errors import RenderError
from ..geometry.triangles import VertexArrays
from ..gl.context import FORK_MESSAGE, GLContext, create_context
from ..lru import LRU
from ..model.scene import Scene
from ..output.image import Image, shadings_of
from ..passes.postfilter import PostFilter, prepare_attachments
from ..passes.resolve import Resolver
from ..shading import std140, uniforms
from ..shading.shader_key import ShaderKey
from .binder import (
    MAX_PLANS,
    MAX_PROGRAMS,
    bind_textures,
    compile_program,
    program_cache,
    set_clip_distances,
    vertex_format,
)
from .fragment_ops import DEFAULT as DEFAULT_FRAGMENT_OPS
from .fragment_ops import FragmentState
from .plan import FRAME_BLOCKS, OBJECT_BLOCKS, ObjectPlan, Planner, vertex_data
from .raster import DEFAULT as DEFAULT_RASTER
from .raster import MODERNGL_MODES, LineSmoothing, RasterState, point_uniforms
from .targets import MAX_TARGETS, check_output, target_cache
from .texture_cache import TextureCache

INSTANCE_DTYPE = "u2"
"""output.instance's attachment: one unsigned 16-bit integer per pixel (R16UI)."""
NORMAL_DTYPE = "f4"
"""output.normal's attachment: RGBA float32, the unit normal and 1 where drawn."""

MAX_MESHES = 256
MAX_MESH_BYTES = 512 * 2**20
"""Meshes kept on the GPU: at most this many, and this many bytes of vertex and
index data beyond the most recent one."""


@dataclass
class _Target:
    fbo: moderngl.Framebuffer
    resolve: moderngl.Framebuffer | None
    attachments: tuple[moderngl.Renderbuffer | moderngl.Texture, ...] = ()
    # output.antialias = "post" (fbo's attachments are textures): the filter's
    # output, its depth buffer the edge mask, and the same without the mask
    post: moderngl.Framebuffer | None = None
    post_color: moderngl.Framebuffer | None = None
    # output.instance: the drawn integer attachment alone (cleared to 0) and the
    # single-sampled one read back (the same where there is no multisampling)
    instance_drawn: moderngl.Framebuffer | None = None
    instance_read: moderngl.Framebuffer | None = None
    # output.normal: the same for the normal's float attachment
    normal_drawn: moderngl.Framebuffer | None = None
    normal_read: moderngl.Framebuffer | None = None
    # the post filter's source where fbo has the index attachment too: the drawn
    # color alone (it copies that into post_color)
    post_source: moderngl.Framebuffer | None = None

    def release(self) -> None:
        self.fbo.release()
        for extra in (
            self.resolve,
            self.post,
            self.post_color,
            self.instance_drawn,
            self.normal_drawn,
            self.post_source,
        ):
            if extra is not None:
                extra.release()
        if self.instance_read is not None and self.instance_read is not self.instance_drawn:
            self.instance_read.release()
        if self.normal_read is not None and self.normal_read is not self.normal_drawn:
            self.normal_read.release()
        for a in self.attachments:
            a.release()


@dataclass
class _GPUMesh:
    mesh: weakref.ref  # the VertexArrays, weakly: its buffers go when it does
    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    vaos: dict[ShaderKey, moderngl.VertexArray] = field(default_factory=dict)
    # Phong drawn split (phong_split.py): the triangles reordered, those drawn
    # Gouraud first, rewritten when the split changes; its vertex arrays by key
    split_ibo: moderngl.Buffer | None = None
    split_vaos: dict[ShaderKey, moderngl.VertexArray] = field(default_factory=dict)
    split_indices: Any = None  # the array split_ibo holds now

    @property
    def nbytes(self) -> int:
        return int(self.vbo.size + 2 * self.ibo.size)

    def release(self) -> None:
        for vao in (*self.vaos.values(), *self.split_vaos.values()):
            vao.release()
        self.vaos.clear()
        self.split_vaos.clear()
        self.vbo.release()
        self.ibo.release()
        if self.split_ibo is not None:
            self.split_ibo.release()


class _ReadbackArrays:
    """The arrays a frame is read back into, per role (color of each dtype, depth,
    instance, normal): one of the last :data:`KEPT` frames' arrays where nothing
    but this holder refers to it any more (the Image it went into, and every view
    of it, are gone), else a new one, which this then holds in place of the
    oldest. Two, because ``image = renderer.render(scene)`` in a loop still holds
    the previous frame's Image while the next one is read back.

    Every Image still owns its arrays: one that is alive (or whose array or a view
    of it is) keeps them from being read into again. What the reuse saves is the
    kernel's work on fresh memory: a new 512 x 512 RGBA and depth pair is 2 MiB
    whose pages fault in as the readback first writes them (0.4-0.7 ms a frame on
    the 2-core benchmark machine, as much as reading the pixels themselves)."""

    KEPT = 2
    # the holder's list's reference, the loop name's and getrefcount's argument's
    _UNREFERENCED = 3

    def __init__(self) -> None:
        self._held: dict[str, list[np.ndarray]] = {}

    def get(self, role: str, shape: tuple[int, ...], dtype: str) -> np.ndarray:
        held = self._held.setdefault(role, [])
        for a in held:
            if (
                sys.getrefcount(a) == self._UNREFERENCED
                and a.shape == shape
                and a.dtype == dtype
                and a.flags.writeable
            ):
                return a
        a = None  # (the loop's last array is not held here while a new one is made)
        if len(held) >= self.KEPT:
            del held[0]  # the oldest, which its Image keeps (or nothing: freed)
        a = np.empty(shape, dtype)
        held.append(a)
        return a


def _release_context(gl: GLContext, pid: int, thread: int) -> None:
    """A Renderer that was never closed is collected: destroy its context, in the
    process and thread it belongs to (elsewhere its GL objects must not be touched)."""
    if os.getpid() == pid and threading.get_ident() == thread and gl.binding is not None:
        gl.release()


def _with_outputs(op: ObjectPlan, instance: bool, normal: tuple[float, ...] | None) -> ObjectPlan:
    """``op`` drawn with the extra outputs asked for: its programs (its passes')
    with the index output (``instance``: its 1-based index in the scene the value
    written) and the normal output (``normal``: the column-major 3x3 matrix from
    eye space to the space asked for)."""
    switches: dict[str, Any] = dict(op.switches)
    if instance:
        switches["u_instance"] = op.index + 1
    if normal is not None:
        switches["u_normal_to_output"] = normal
    more = {"instance": instance, "normal": normal is not None}
    draws = tuple((draw, replace(key, **more)) for draw, key in op.draws)
    return replace(op, key=replace(op.key, **more), switches=switches, draws=draws)


class _ClearBuffers:
    """glClearBufferuiv / glClearBufferfv for the attachments after the color
    (output.instance's at draw buffer 1, then output.normal's), loaded on first use."""

    GL_COLOR = 0x1800

    def __init__(self, proc_address: Any) -> None:
        self._proc_address = proc_address
        self._uiv: Any = None
        self._fv: Any = None
        self._zeros_u = (ctypes.c_uint * 4)()
        self._zeros_f = (ctypes.c_float * 4)()

    def _load(self, name: str, value: Any) -> Any:
        addr = self._proc_address(name)
        if not addr:
            raise RenderError(f"{name} is not available in this context")
        proto = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_int, ctypes.POINTER(value))
        return proto(addr)

    def clear(self, instance: bool, normal: bool) -> None:
        """Clear the index (if ``instance``) and the normal (if ``normal``) of the
        bound framebuffer to zeros."""
        if instance:
            if self._uiv is None:
                self._uiv = self._load("glClearBufferuiv", ctypes.c_uint)
            self._uiv(self.GL_COLOR, 1, self._zeros_u)
        if normal:
            if self._fv is None:
                self._fv = self._load("glClearBufferfv", ctypes.c_float)
            self._fv(self.GL_COLOR, 1 + int(instance), self._zeros_f)


_IDENTITY3 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


def _normal_matrix(space: str, view: np.ndarray) -> tuple[float, ...]:
    """Column-major, from eye space to ``space``: the identity, or for world space
    the transpose of the viewing matrix's upper 3x3 (a normal goes from world to
    eye by its inverse transpose; the way back is its transpose)."""
    if space == "eye":
        return _IDENTITY3
    # the transpose, column-major: the upper 3x3's rows one after another
    return tuple(float(v) for v in np.asarray(view, np.float64)[:3, :3].ravel())


def _as_scene(value: object) -> Scene:
    if isinstance(value, (str, os.PathLike)):
        from ..model.loader import load_scene

        return load_scene(value)
    raise TypeError(
        "Renderer.render takes a Scene or the path of a scene file (a Scene is made "
        f"from a file by glsl_fixedfunc.load_scene(path)), got {type(value).__name__}"
    )


class Renderer:
    """Renders :class:`~glsl_fixedfunc.model.scene.Scene` objects offscreen.

    ``backend`` is "egl" (default) or "osmesa"; ``device`` picks an EGL device by
    number (``glsl-fixedfunc info --devices``). Use as a context manager or call
    :meth:`close`. One Renderer belongs to the thread that created it.
    ``uber=True`` draws every object with one program per shading mode that has
    every feature as a runtime branch instead of the specialized variants: the
    benchmark's measure of what the state key is worth.
    """

    def __init__(
        self,
        backend: str = "egl",
        *,
        device: int | None = None,
        context: GLContext | None = None,
        uber: bool = False,
    ) -> None:
        self.uber = uber
        self._closed = True
        self._pid = os.getpid()
        self._thread = threading.get_ident()
        self._gl = context if context is not None else create_context(backend, device)
        self._owns_context = context is None
        self.ctx = self._gl.ctx
        self._programs: LRU[ShaderKey, moderngl.Program] = program_cache(
            self._evict_vaos, MAX_PROGRAMS
        )
        self.compile_count = 0
        self._meshes: LRU[int, _GPUMesh] = LRU(
            MAX_MESHES,
            lambda _, gm: gm.release(),
            weigh=lambda gm: gm.nbytes,
            max_weight=MAX_MESH_BYTES,
        )
        self._targets: LRU[tuple[int, int, int, str, bool, bool], _Target] = target_cache(
            _Target.release, MAX_TARGETS
        )
        self._object_ubos: list[tuple[moderngl.Buffer, ...]] = []
        # plans by scene identity, holding scenes weakly (glsl_fixedfunc/plan.py)
        self._planner = Planner(self.uber, max_plans=MAX_PLANS)
        self._contents: dict[int, bytes] = {}
        self._dead_meshes: list[int] = []
        self._readback = _ReadbackArrays()
        token = self._gl.activate()  # what follows is made in this context
        try:
            self._textures = TextureCache(self._gl)
            self._post = PostFilter(self.ctx)
            self._resolver = Resolver(self.ctx)
            self._fragment_state = FragmentState(self.ctx, self._gl.proc_address)
            self._raster_state = RasterState(self.ctx, self._gl.proc_address)
            self._line_smoothing = LineSmoothing(self.ctx)
            self._clear_buffers = _ClearBuffers(self._gl.proc_address)
            self._frame_ubos = {
                name: self.ctx.buffer(reserve=std140.BLOCKS[std140.BINDING[name]].size)
                for name in FRAME_BLOCKS
            }
        finally:
            self._gl.restore(token)
        self._closed = False
        self._finalizer = (
            weakref.finalize(self, _release_context, self._gl, self._pid, self._thread)
            if self._owns_context
            else None
        )

    # ----------------------------------------------------------------- public

    @property
    def programs(self) -> Mapping[ShaderKey, moderngl.Program]:
        """The compiled programs kept, by key (read-only)."""
        return MappingProxyType(self._programs.data)

    @property
    def cache_sizes(self) -> dict[str, int]:
        """How many entries each cache holds now."""
        return {
            "targets": len(self._targets),
            "plans": len(self._planner),
            "meshes": len(self._meshes),
            "programs": len(self._programs),
            "textures": len(self._textures),
        }

    @property
    def texture_uploads(self) -> int:
        """How many texture images this renderer has uploaded (glTexImage2D)."""
        return self._textures.uploads

    @property
    def backend(self) -> str:
        """The context's backend: ``"egl"`` or ``"osmesa"``."""
        return self._gl.backend

    @contextmanager
    def current(self) -> Iterator[None]:
        """This Renderer's context current for the duration, for GL calls of your
        own through :attr:`ctx` (objects, state queries); what was current before
        is current again afterwards. Outside it, and outside the Renderer's own
        operations, the Renderer's context is not current (EGL 1.4 section 3.7.3:
        the calls of the thread go to the context current in it). State you change
        in it that the Renderer does not set for each frame is put back at the end
        (:meth:`~glsl_fixedfunc.gl.context.GLContext.reset_state`), so that its
        images stay what they were."""
        with self._current():
            try:
                yield
            finally:
                self._gl.reset_state()

    @property
    def info(self) -> dict[str, str]:
        """The backend, GL_RENDERER and GL_VERSION of the Renderer's context."""
        with self._current():
            return {
                "backend": self._gl.backend,
                "GL_RENDERER": self._gl.renderer,
                "GL_VERSION": self._gl.version,
            }

    def render(self, scene: Scene | str | os.PathLike, *, float_color: bool = False) -> Image:
        """Draw ``scene`` and read it back; with ``float_color`` also into an RGBA
        float32 target (the same image before 8-bit quantization). A path is read
        with :func:`~glsl_fixedfunc.load_scene` first."""
        if not isinstance(scene, Scene):
            scene = _as_scene(scene)
        shading = shadings_of(scene)
        if scene.output.show_lights:
            from ..geometry.markers import with_light_markers

            scene = with_light_markers(scene)
        token = self._enter()  # not the context manager: this is the per-frame path
        try:
            check_output(scene, self._gl.max_size, self._gl.max_samples)
            color, depth, instance, normal = self._draw(scene, "f1")
            float_img = None
            if float_color:
                float_img, _, _, _ = self._draw(scene, "f4")
        finally:
            self._gl.restore(token)
        return Image(
            color,
            depth,
            float_img,
            camera=scene.camera,
            shading=shading,
            instance=instance,
            normal=normal,
        )

    def prepare(self, scene: Scene) -> None:
        """Do the CPU side of drawing ``scene`` now (its plan: variant keys, meshes,
        uniform bytes; see :mod:`glsl_fixedfunc.render.plan`); a :meth:`render` of the same
        scene object then only uploads, draws and reads back. What the benchmark
        times as a frame's Python work."""
        self._planner.plan(scene)

    def program(self, key: ShaderKey) -> moderngl.Program:
        """The compiled program for ``key``, compiled on first use. It stays valid
        while it is among the MAX_PROGRAMS most recently used (an evicted program is
        released; asking again compiles it anew)."""
        with self._current():
            return self._program(key)

    def _program(self, key: ShaderKey) -> moderngl.Program:
        prog = self._programs.get(key)
        if prog is None:
            prog = compile_program(self.ctx, key)
            self._programs.put(key, prog)
            self.compile_count += 1
        return prog

    def _evict_vaos(self, key: ShaderKey, prog: moderngl.Program) -> None:
        """Release the vertex arrays of an evicted program (the cache releases it)."""
        for gm in self._meshes.values():
            for vaos in (gm.vaos, gm.split_vaos):
                vao = vaos.pop(key, None)
                if vao is not None:
                    vao.release()

    def close(self) -> None:
        """Release every GL object and the context (with it current, then put back
        what was current before). In a process forked from the one that made the
        Renderer nothing is touched: the GL objects are the parent's."""
        if self._closed:
            return
        self._closed = True
        if self._finalizer is not None:
            self._finalizer.detach()
        self._planner.clear()
        if os.getpid() != self._pid:
            return
        token = self._gl.activate() if self._gl.binding is not None else None
        try:
            self._meshes.clear()
            self._targets.clear()
            self._programs.clear()
            self._post.release()
            self._resolver.release()
            self._line_smoothing.release()
            self._textures.release()
            for b in self._frame_ubos.values():
                b.release()
            for bufs in self._object_ubos:
                for b in bufs:
                    b.release()
        finally:
            self._object_ubos.clear()
            self._contents.clear()
            if self._owns_context:
                self._gl.release(token)  # destroyed, then what was current put back
            else:
                self._gl.restore(token)

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- internals

    @contextmanager
    def _current(self) -> Iterator[None]:
        """This Renderer's context current for the duration (and what was current
        before put back afterwards)."""
        token = self._enter()
        try:
            yield
        finally:
            self._gl.restore(token)

    def _enter(self) -> object:
        """Check that this Renderer may be used here, make its context current and
        release what the collector noted; the token for ``self._gl.restore``."""
        self._check_open()
        token = self._gl.activate()
        if self._dead_meshes:
            try:
                self._release_dead_meshes()
            except BaseException:
                self._gl.restore(token)
                raise
        return token

    def _check_open(self) -> None:
        if self._closed:
            raise RenderError("this Renderer is closed")
        if os.getpid() != self._pid:
            raise RenderError(
                FORK_MESSAGE.format(
                    what="a Renderer made before fork() cannot be used in the child process"
                )
            )
        if threading.get_ident() != self._thread:
            raise RenderError(
                "this Renderer belongs to the thread that created it (its OpenGL context "
                "is current there): create one Renderer per thread"
            )

    def _target(
        self,
        width: int,
        height: int,
        samples: int,
        dtype: str,
        post: bool = False,
        instance: bool = False,
        normal: bool = False,
    ) -> _Target:
        key = (width, height, samples, dtype, post, instance, normal)
        t = self._targets.get(key)
        if t is not None:
            return t
        made: list = []  # everything created so far, released if a step fails

        def keep(obj: Any) -> Any:
            made.append(obj)
            return obj

        ctx = self.ctx
        size = (width, height)
        try:
            post_fbo = post_color = None
            if post:  # single-sampled, both attachments textures the filter reads
                color = keep(ctx.texture(size, 4, dtype=dtype))
                depth = keep(ctx.depth_texture(size))
                prepare_attachments(color, depth)
                out = keep(ctx.renderbuffer(size, 4, dtype=dtype))
                mask = keep(ctx.depth_renderbuffer(size))
                post_fbo = keep(ctx.framebuffer(color_attachments=[out], depth_attachment=mask))
                post_color = keep(ctx.framebuffer(color_attachments=[out]))
            elif samples > 0:  # textures the resolve pass reads (resolve.py)
                color = keep(ctx.texture(size, 4, samples=samples, dtype=dtype))
                depth = keep(ctx.depth_texture(size, samples=samples))
            else:
                color = keep(ctx.renderbuffer(size, 4, dtype=dtype))
                depth = keep(ctx.depth_texture(size))
            colors = [color]

            def extra_target(components: int, dtype: str) -> tuple[Any, Any]:
                """An extra color target drawn beside the color: (what is drawn into,
                the framebuffer read back; a resolve pass's single-sampled target
                where the frame is multisampled)."""
                if samples > 0:
                    drawn = keep(ctx.texture(size, components, samples=samples, dtype=dtype))
                    read = keep(ctx.renderbuffer(size, components, dtype=dtype))
                    read_fbo = keep(ctx.framebuffer(color_attachments=[read]))
                else:
                    drawn = keep(ctx.renderbuffer(size, components, dtype=dtype))
                    read_fbo = None
                drawn_fbo = keep(ctx.framebuffer(color_attachments=[drawn]))
                colors.append(drawn)
                return drawn_fbo, read_fbo or drawn_fbo

            instance_drawn = instance_read = None
            if instance:  # the object's index, an unsigned integer per pixel (or sample)
                instance_drawn, instance_read = extra_target(1, INSTANCE_DTYPE)
            normal_drawn = normal_read = None
            if normal:  # the unit normal, float RGB and 1 in alpha where drawn
                normal_drawn, normal_read = extra_target(4, NORMAL_DTYPE)
            fbo = keep(ctx.framebuffer(color_attachments=colors, depth_attachment=depth))
            post_source = None
            if post and (instance or normal):
                post_source = keep(ctx.framebuffer(color_attachments=[color]))
            resolve = None
            if samples > 0:
                rcolor = keep(ctx.renderbuffer(size, 4, dtype=dtype))
                rdepth = keep(ctx.depth_texture(size))
                resolve = keep(ctx.framebuffer(color_attachments=[rcolor], depth_attachment=rdepth))
        except (moderngl.Error, MemoryError) as e:
            for obj in reversed(made):
                obj.release()
            mib = width * height * (4 if dtype == "f1" else 16) * max(samples, 1) / 2**20
            raise RenderError(
                f"cannot make a {width}x{height} framebuffer ({samples} samples, "
                f"{mib:,.0f} MiB of color): {e or type(e).__name__}; out of memory?"
            ) from None
        fbos = (
            fbo,
            resolve,
            post_fbo,
            post_color,
            instance_drawn,
            instance_read,
            normal_drawn,
            normal_read,
            post_source,
        )
        t = _Target(
            fbo,
            resolve,
            tuple(o for o in made if not any(o is f for f in fbos)),
            post_fbo,
            post_color,
            instance_drawn,
            instance_read,
            normal_drawn,
            normal_read,
            post_source,
        )
        self._targets.put(key, t)
        return t

    def _gpu_mesh(self, mesh: VertexArrays) -> _GPUMesh:
        key = id(mesh)
        gm = self._meshes.get(key)
        if gm is not None and gm.mesh() is mesh:
            return gm
        if gm is not None:  # the id was reused by a new mesh: the old one is gone
            self._meshes.pop(key)
            gm.release()
        data = vertex_data(mesh)
        dead = self._dead_meshes
        gm = _GPUMesh(
            weakref.ref(mesh, lambda _: dead.append(key)),
            self.ctx.buffer(data.tobytes()),
            self.ctx.buffer(np.ascontiguousarray(mesh.indices, np.uint32).tobytes()),
        )
        self._meshes.put(key, gm)
        return gm

    def _release_dead_meshes(self) -> None:
        """Release the buffers of meshes collected since the last operation (the
        collector may run in any context, so it only notes them)."""
        while self._dead_meshes:
            key = self._dead_meshes.pop()
            gm = self._meshes.data.get(key)
            if gm is not None and gm.mesh() is None:
                self._meshes.pop(key)
                gm.release()

    def _vao(self, gm: _GPUMesh, key: ShaderKey, prog: moderngl.Program) -> moderngl.VertexArray:
        vao = gm.vaos.get(key)
        if vao is None:
            content = [(gm.vbo, *vertex_format(gm.mesh(), prog))]
            vao = self.ctx.vertex_array(prog, content, index_buffer=gm.ibo, index_element_size=4)
            gm.vaos[key] = vao
        return vao

    def _split_vao(
        self, gm: _GPUMesh, key: ShaderKey, prog: moderngl.Program
    ) -> moderngl.VertexArray:
        """The vertex array of ``key`` on the mesh's reordered index buffer."""
        if gm.split_ibo is None:
            gm.split_ibo = self.ctx.buffer(reserve=gm.ibo.size)
        vao = gm.split_vaos.get(key)
        if vao is None:
            content = [(gm.vbo, *vertex_format(gm.mesh(), prog))]
            vao = self.ctx.vertex_array(
                prog, content, index_buffer=gm.split_ibo, index_element_size=4
            )
            gm.split_vaos[key] = vao
        return vao

    def _draw_split(
        self, scene: Scene, op: ObjectPlan, phong: moderngl.Program, gm: _GPUMesh
    ) -> None:
        """Draw an object whose Phong shading is split (phong_split.py): the
        triangles that pass with the Gouraud program, the rest with the Phong one,
        in one index buffer (blocks bound, state set; only the programs differ)."""
        split = op.split
        assert split is not None
        key = replace(op.key, shading="gouraud")  # (with the extra outputs of op.key)
        prog = self._prepared_program(scene, op, key)
        if split.gouraud == split.triangles:  # every triangle: the mesh's own order
            self._vao(gm, key, prog).render(moderngl.TRIANGLES)
            return
        gouraud = self._split_vao(gm, key, prog)
        if gm.split_indices is not split.indices:
            assert gm.split_ibo is not None
            gm.split_ibo.write(split.indices)
            gm.split_indices = split.indices
        gouraud.render(moderngl.TRIANGLES, vertices=3 * split.gouraud)
        rest = 3 * (split.triangles - split.gouraud)
        self._split_vao(gm, op.key, phong).render(
            moderngl.TRIANGLES, vertices=rest, first=3 * split.gouraud
        )

    def _prepared_program(self, scene: Scene, op: ObjectPlan, key: ShaderKey) -> moderngl.Program:
        """The program of ``key`` for object ``op``: its switch uniforms set, and its
        textures bound with each unit's sampler uniform (binder.bind_textures)."""
        prog = self._program(key)
        for name, value in op.switches.items():
            if name in prog:
                prog[name].value = value
        if op.textures:
            bind_textures(
                self._textures, scene, op.index, op.textures, prog, self._gl.max_texture_size
            )
        return prog

    def _object_buffers(self, i: int) -> tuple[moderngl.Buffer, ...]:
        """Object ``i``'s buffers for the OBJECT_BLOCKS, in that order."""
        while len(self._object_ubos) <= i:
            self._object_ubos.append(
                tuple(
                    self.ctx.buffer(reserve=std140.BLOCKS[std140.BINDING[name]].size)
                    for name in OBJECT_BLOCKS
                )
            )
        return self._object_ubos[i]

    def _write(self, buf: moderngl.Buffer, data: bytes) -> None:
        """Upload ``data`` unless the buffer already holds exactly it."""
        if self._contents.get(buf.glo) != data:
            buf.write(data)
            self._contents[buf.glo] = data

    def _draw_passes(self, scene: Scene, op: ObjectPlan) -> None:
        """Draw an object that is not filled triangles in GL's initial
        rasterization state: each of its passes (raster.py) with its program, its
        polygon mode and the face it culls, its primitive, line width, point size and
        polygon offset (its blocks are bound, its per-fragment state set)."""
        ctx = self.ctx
        gm = self._gpu_mesh(op.mesh)
        width, height = scene.output.size
        mode = MODERNGL_MODES[op.raster.mode]
        samples = scene.output.samples
        self._line_smoothing.before_lines(samples)
        if op.raster.line_smooth:
            self._line_smoothing.note(samples)
        for draw, key in op.draws:
            prog = self._prepared_program(scene, op, key)
            if draw.points:
                point_uniforms(prog, op.raster, (0, 0, width, height), samples)
            if draw.cull is None:
                ctx.disable(moderngl.CULL_FACE)
            else:
                ctx.enable(moderngl.CULL_FACE)
                ctx.cull_face = draw.cull
            self._raster_state.apply(op.raster, draw)
            self._vao(gm, key, prog).render(mode)

    def _draw(
        self, scene: Scene, dtype: str
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
        ctx = self.ctx
        width, height = scene.output.size
        post = scene.output.antialias == "post"
        # the object index only into the 8-bit image's frame, never the float one
        instance = scene.output.instance and dtype == "f1"
        normal = scene.output.normal and dtype == "f1"
        extras = int(instance) + int(normal)  # attachments after the color
        target = self._target(width, height, scene.output.samples, dtype, post, instance, normal)
        plan = self._planner.plan(scene)
        to_output = _normal_matrix(scene.output.normal_space, plan.view) if normal else None

        for name, data in plan.frame.items():
            buf = self._frame_ubos[name]
            self._write(buf, data)
            buf.bind_to_uniform_block(std140.BINDING[name])

        fbo = target.fbo
        fbo.use()
        ctx.viewport = (0, 0, width, height)
        ctx.enable_only(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        fbo.clear(*uniforms.clamped_color(scene.output.background), depth=1.0)
        if extras:
            # index 0 (no object) and normal (0, 0, 0, 0) with fbo still bound:
            # llvmpipe then clears every attachment as each tile is first drawn,
            # where binding another framebuffer to clear would write them all first
            self._clear_buffers.clear(instance, normal)

        # per-fragment operations: GL's initial state here (just set above and put
        # back below), an object's own where it has other (fragment_ops.py)
        fragment = DEFAULT_FRAGMENT_OPS
        rasterized = False  # whether an object set other rasterization state (raster.py)
        clip: tuple[int, ...] = ()  # the GL_CLIP_DISTANCEi enabled (none at the start)
        try:
            for i, op in enumerate(plan.objects):
                if extras:
                    op = _with_outputs(op, instance, to_output)
                prog = self._prepared_program(scene, op, op.key)
                gm = self._gpu_mesh(op.mesh)
                vao = self._vao(gm, op.key, prog)
                buffers = self._object_buffers(i)
                for buf, block in zip(buffers, OBJECT_BLOCKS):
                    data = op.blocks.get(block)
                    if data is not None:  # (TextureUnits: textured objects alone)
                        self._write(buf, data)
                        buf.bind_to_uniform_block(std140.BINDING[block])
                ctx.front_face = op.front_face
                if op.cull == "none":
                    ctx.disable(moderngl.CULL_FACE)
                else:
                    ctx.enable(moderngl.CULL_FACE)
                    ctx.cull_face = op.cull
                if op.fragment is not fragment:
                    fragment = op.fragment
                    self._fragment_state.apply(fbo, fragment, extras)
                if op.clip_planes != clip:
                    clip = set_clip_distances(ctx, clip, op.clip_planes)
                if op.raster is DEFAULT_RASTER:
                    if rasterized:  # nothing of the previous object's passes stays
                        self._raster_state.reset()
                        rasterized = False
                    if op.split is not None and op.split.gouraud:
                        self._draw_split(scene, op, prog, gm)
                    else:
                        vao.render(moderngl.TRIANGLES)
                else:
                    rasterized = True
                    self._draw_passes(scene, op)
        finally:
            if rasterized:
                self._raster_state.reset()
            if clip:
                set_clip_distances(ctx, clip, ())
            if fragment is not DEFAULT_FRAGMENT_OPS:
                # nothing of the last object's reaches the passes or the next frame
                self._fragment_state.apply(fbo, DEFAULT_FRAGMENT_OPS, extras)

        read_from = depth_from = fbo
        if target.resolve is not None:
            self._resolver.apply(
                fbo.color_attachments[0],  # type: ignore[arg-type]
                fbo.depth_attachment,  # type: ignore[arg-type]
                fbo,
                target.resolve,
            )
            read_from = depth_from = target.resolve
        if target.post is not None and target.post_color is not None:
            color_tex, depth_tex = fbo.color_attachments[0], fbo.depth_attachment
            self._post.apply(
                color_tex,  # type: ignore[arg-type]
                depth_tex,  # type: ignore[arg-type]
                target.post_source or fbo,
                target.post,
                target.post_color,
            )
            read_from = target.post
        if target.instance_read is not target.instance_drawn:
            self._resolver.apply_instance(
                target.fbo.color_attachments[1],  # type: ignore[arg-type]
                target.instance_read,  # type: ignore[arg-type]
            )
        if target.normal_read is not target.normal_drawn:
            self._resolver.apply_normal(
                target.fbo.color_attachments[extras],  # type: ignore[arg-type]
                target.normal_read,  # type: ignore[arg-type]
            )
        # arrays the Image owns, nothing is copied again: the last frame's where
        # nothing holds them any more (_ReadbackArrays), else fresh ones
        arrays = self._readback
        try:
            color = arrays.get(
                f"color {dtype}", (height, width, 4), "u1" if dtype == "f1" else "f4"
            )
            depth = arrays.get("depth", (height, width), "f4")
            ids = arrays.get("instance", (height, width), "u2") if instance else None
            normals = arrays.get("normal", (height, width, 4), "f4") if normal else None
        except MemoryError:
            raise RenderError(f"out of memory for a {width}x{height} image") from None
        read_from.read_into(color, components=4, dtype=dtype)
        depth_from.read_into(depth, components=1, attachment=-1, dtype="f4")
        if ids is not None and target.instance_read is not None:
            target.instance_read.read_into(ids, components=1, dtype=INSTANCE_DTYPE)
            ids = ids[::-1]
        if normals is not None and target.normal_read is not None:
            target.normal_read.read_into(normals, components=4, dtype=NORMAL_DTYPE)
            normals = normals[::-1, :, :3]  # RGBA read whole: the fast path
        return color[::-1], depth[::-1], ids, normals
