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
bindings of ``glsl_fixedfunc.shading.std140.BINDING`` (0 to 5); :meth:`bind` binds
its own buffers there, so rebind yours afterwards if you share those
bindings. An object is given by its index in ``scene.objects`` or as the
object itself.

A textured object (OpenGL 2.1 sections 3.8.1, 3.8.4, 3.8.7-3.8.10, 3.8.13)
also reads ``in_uv`` (vec2 at location 3, in :meth:`vertex_data`), and
:meth:`bind` binds its texture to unit 0 (the program's ``u_texture``) with
the object's wrap and filter modes set as GL sets them (glTexParameteri, with
GL_MIRRORED_REPEAT; glGenerateMipmap for ``filter = "mipmap"``) and sets the
environment color. Textures are uploaded once per image (file, modification
time, size); :meth:`texture` returns the moderngl texture bound, so that an
application can bind it itself. Rebind your own unit 0 texture afterwards if
you use that unit.
"""

from __future__ import annotations

import ctypes
import ctypes.util

import moderngl
import numpy as np

from ..errors import RenderError
from ..model.scene import Object, Scene
from ..shading import std140, uniforms
from ..shading.shader_key import ShaderKey
from ..shading.shaders import SOURCE_NUMBERS, assemble
from .plan import ObjectPlan, ScenePlan, mesh_attributes, plan_scene, vertex_data
from .texture_cache import TextureCache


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


class FixedFunction:
    """Programs and uniform blocks for scenes' objects, in the context ``ctx``."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._programs: dict[ShaderKey, moderngl.Program] = {}
        self._plans: dict[Scene, ScenePlan] = {}
        self._buffers = {
            b.name: ctx.buffer(reserve=b.size) for b in std140.BLOCKS
        }  # one buffer per block
        self._textures = TextureCache(_ForeignGL(ctx))  # type: ignore[arg-type]

    def plan(self, scene: Scene) -> ScenePlan:
        """The scene's plan (kept per scene; "auto" shading resolved)."""
        plan = self._plans.get(scene)
        if plan is None:
            if len(self._plans) >= 64:
                self._plans.clear()
            plan = self._plans[scene] = plan_scene(scene)
        return plan

    def object_plan(self, scene: Scene, obj: int | Object) -> ObjectPlan:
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
        key = self.object_plan(scene, obj).key
        prog = self._programs.get(key)
        if prog is None:
            prog = self._programs[key] = compile_program(self.ctx, key)
        return prog

    def bind(self, scene: Scene, obj: int | Object) -> None:
        """Pack the object's uniform blocks (the scene's lights, light model and
        fog, the object's transform, materials and products) into this
        instance's buffers and bind each at its binding."""
        op = self.object_plan(scene, obj)
        for name, data in self.plan(scene).blocks(op.index).items():
            buf = self._buffers[name]
            buf.write(data)
            buf.bind_to_uniform_block(std140.BINDING[name])
        if op.texture is not None:
            self.texture(scene, obj)
            prog = self.program(scene, obj)
            if "u_env_color" in prog:
                tex = scene.objects[op.index].texture
                assert tex is not None
                prog["u_env_color"].value = uniforms.clamped_color(tex.env_color)
            if "u_texture" in prog:
                prog["u_texture"].value = 0

    def texture(self, scene: Scene, obj: int | Object) -> moderngl.Texture | None:
        """The object's texture, uploaded where it is not yet, bound to unit 0
        with the object's wrap and filter modes; None for an untextured object.
        An image beyond GL_MAX_TEXTURE_SIZE is a SceneError naming
        ``objects[i].texture.image``."""
        op = self.object_plan(scene, obj)
        image = op.texture
        if image is None:
            return None
        image.check_size(
            int(self.ctx.info["GL_MAX_TEXTURE_SIZE"]),
            f"objects[{op.index}].texture.image",
            scene.source,
        )
        tex = scene.objects[op.index].texture
        assert tex is not None
        return self._textures.bind(image, tex.wrap, tex.filter)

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
        op = self.object_plan(scene, obj)
        prog = self.program(scene, obj)
        present = [a for a, _ in mesh_attributes(op.mesh)]
        fmt = " ".join(a.format if a.name in prog else f"{4 * a.components}x" for a in present)
        return (fmt, *[a.name for a in present if a.name in prog])

    def release(self) -> None:
        for p in self._programs.values():
            p.release()
        for b in self._buffers.values():
            b.release()
        self._textures.release()
        self._programs.clear()
        self._plans.clear()


class _ForeignGL:
    """The context and function lookup a TextureCache needs, for a context the
    application made: GL functions moderngl does not wrap come from
    eglGetProcAddress, else glXGetProcAddressARB (whichever finds it)."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx

    def proc_address(self, name: str) -> int:
        for lib_name, fn in (("EGL", "eglGetProcAddress"), ("GL", "glXGetProcAddressARB")):
            path = ctypes.util.find_library(lib_name)
            if path is None:
                continue
            try:
                f = getattr(ctypes.CDLL(path), fn)
            except (OSError, AttributeError):
                continue
            f.restype = ctypes.c_void_p
            f.argtypes = [ctypes.c_char_p]
            addr = f(name.encode())
            if addr:
                return int(addr)
        return 0
