"""The legacy-GL oracle: a scene drawn by Mesa's own fixed-function pipeline.

:class:`LegacyRenderer` renders a :class:`~glsl_fixedfunc.model.scene.Scene` the way
an OpenGL 2.1 program would: ``glMatrixMode``/``glLoadMatrixf``, ``glLight``,
``glLightModel``, ``glMaterial``, ``glColorMaterial``, ``glShadeModel``,
``glFog`` and client-side vertex arrays, in a compatibility-profile context of
its own (EGL, Mesa's llvmpipe on a machine without a GPU). The result is an
:class:`~glsl_fixedfunc.output.image.Image` of the same kind the GLSL
:class:`~glsl_fixedfunc.render.renderer.Renderer` returns, so that the two can be
compared pixel by pixel.

Both pipelines are fed the same numbers: the arrays of
:func:`~glsl_fixedfunc.geometry.triangles.build_mesh`, the projection of
:func:`~glsl_fixedfunc.model.transforms.projection_matrix` and the modelview
``view @ model`` formed in float64 and rounded to float32, as
:func:`~glsl_fixedfunc.shading.uniforms.object_matrices` forms it.

The oracle's context is made current for each operation, and what was
current before (the GLSL renderer's context, an application's, or none) is
current again afterwards (:mod:`glsl_fixedfunc.gl.current`), so that both
renderers can be used in turn in one process and thread.

Phong shading has no fixed-function equivalent: such objects are drawn with
Gouraud shading (``GL_SMOOTH``) and the result's :attr:`LegacyImage.notes`
says so.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..encoding import MAX_TEXTURE_UNITS
from ..errors import ContextError, RenderError
from ..geometry.textures import UnitTexels, unit_texels
from ..geometry.triangles import build_mesh
from ..lru import LRU
from ..model.gl_names import (
    BLEND_EQUATIONS,
    BLEND_FACTORS,
    COLOR_MATERIAL_MODES,
    COMBINE_FUNCS,
    COMBINE_OPERANDS,
    COMBINE_SOURCES,
    COMPARE_FUNCS,
    CUBE_FACES,
    DRAW_MODES,
    FOG_MODES,
    INTERNAL_FORMATS,
    MAG_FILTERS,
    MIN_FILTERS,
    POLYGON_MODES,
    POLYGON_OFFSET_ENABLES,
    TEXGEN_COORDS,
    TEXGEN_MODES,
    TEXTURE_ENV_MODES,
    TEXTURE_TARGETS,
    TEXTURE_WRAP_MODES,
)
from ..model.scene import MAX_CLIP_PLANES, MAX_LIGHTS, Light, Material, Object, Scene
from ..model.texturing import CUBE_FACES as CUBE_FACE_ORDER
from ..model.texturing import TEXGEN_COORDS as TEXGEN_COORD_ORDER
from ..model.texturing import Texture
from ..model.transforms import gl_float32, model_matrix, projection_matrix, view_matrix
from ..output.image import Image
from ..render.auto import resolve as resolve_auto
from ..render.targets import MAX_TARGETS, check_output, target_cache
from .mesa_context import GL, GLError, MesaContext, flush_material, gl_failure
from .replay import execute, parse

PHONG_NOTE = "phong has no fixed-function equivalent: drawn with Gouraud shading (GL_SMOOTH)"


@dataclass(frozen=True, eq=False)
class LegacyImage(Image):
    """An :class:`~glsl_fixedfunc.output.image.Image` from the oracle, with ``notes``:
    where the fixed-function pipeline could not draw the scene as asked (one line
    per object drawn otherwise, e.g. Phong shading drawn as Gouraud)."""

    notes: tuple[str, ...] = ()


@dataclass
class _Target:
    """The framebuffer objects of one (width, height, samples)."""

    fbo: int
    renderbuffers: tuple[int, ...]
    resolve: int | None  # single-sample framebuffer the MSAA one is blitted into


def _delete_target(t: _Target) -> None:
    """Delete one target's GL objects (the oracle's context is current)."""
    GL.glDeleteFramebuffers(1, [t.fbo])
    if t.resolve is not None:
        GL.glDeleteFramebuffers(1, [t.resolve])
    GL.glDeleteRenderbuffers(len(t.renderbuffers), list(t.renderbuffers))


def _f32(values: Any) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=np.float32)


def _enum(name: str) -> int:
    return int(getattr(GL, name))


class LegacyRenderer:
    """Renders scenes through the fixed-function pipeline of a compatibility-profile
    context (OpenGL 2.1 sections 2.11-2.14 and 3.10).

    Use as a context manager or call :meth:`close`. One LegacyRenderer belongs to
    the thread that created it. :attr:`last_notes` holds the notes of the last
    render (also in the returned :class:`LegacyImage`).
    """

    def __init__(self) -> None:
        self._closed = True
        self._targets: LRU[tuple[int, int, int], _Target] = target_cache(
            _delete_target, MAX_TARGETS
        )
        self.last_notes: tuple[str, ...] = ()
        self._gl = MesaContext()
        self._display, self._context = self._gl.display, self._gl.handle
        self._closed = False
        token = self._gl.activate()
        try:
            self._info = {
                "GL_RENDERER": GL.glGetString(GL.GL_RENDERER).decode(),
                "GL_VERSION": GL.glGetString(GL.GL_VERSION).decode(),
            }
            self._max_size = min(
                int(GL.glGetIntegerv(GL.GL_MAX_RENDERBUFFER_SIZE)),
                int(np.asarray(GL.glGetIntegerv(GL.GL_MAX_VIEWPORT_DIMS)).ravel()[0]),
            )
            self._max_samples = int(GL.glGetIntegerv(GL.GL_MAX_SAMPLES))
            mask = int(GL.glGetIntegerv(GL.GL_CONTEXT_PROFILE_MASK))
            if mask & GL.GL_CONTEXT_CORE_PROFILE_BIT:
                raise ContextError(
                    "cannot create the legacy OpenGL context: EGL gave a core-profile "
                    f"context ({self._info['GL_VERSION']}), which has no fixed-function "
                    "pipeline"
                )
        except BaseException:
            self._gl.restore(token)
            self.close()
            raise
        self._gl.restore(token)

    # ----------------------------------------------------------------- public

    def info(self) -> dict[str, str]:
        """GL_RENDERER and GL_VERSION of the oracle's context."""
        return dict(self._info)

    @contextlib.contextmanager
    def current(self) -> Iterator[None]:
        """Make the oracle's context current for direct GL calls (state queries,
        error checks), and what was current before current again afterwards."""
        if self._closed:
            raise RenderError("this LegacyRenderer is closed")
        token = self._gl.activate()
        try:
            yield
        finally:
            self._gl.restore(token)

    def render(self, scene: Scene) -> LegacyImage:
        """Draw ``scene`` with the fixed-function pipeline and read it back."""
        scene = resolve_auto(scene)
        if self._closed:
            raise RenderError("this LegacyRenderer is closed")
        check_output(scene, self._max_size, self._max_samples)
        token = self._gl.activate()
        try:
            color, depth, notes = self._draw(scene)
        except GLError as e:
            raise RenderError(f"the legacy oracle's {gl_failure(e)}") from None
        finally:
            self._gl.restore(token)
        self.last_notes = notes
        return LegacyImage(color, depth, None, notes)

    def replay(self, text: str, scene: Scene) -> LegacyImage:
        """Issue the calls of ``export --legacy-calls`` (``text``, the listing of
        ``scene``) in this context, into the framebuffer :meth:`render` draws
        into, and read it back the same way (multisample resolve included); the
        vertex data and texels are ``scene``'s (:mod:`.replay`). The listing
        assumes GL's initial state; what :meth:`render` changes and the listing
        does not set (lights beyond the scene's, dithering, blending, the write
        masks) is returned to that state first. A GL error of one of the
        listing's calls is a RenderError naming its line, the statement and the
        GL function (:func:`.replay.execute`)."""
        scene = resolve_auto(scene)
        if self._closed:
            raise RenderError("this LegacyRenderer is closed")
        check_output(scene, self._max_size, self._max_samples)
        statements = parse(text)
        token = self._gl.activate()
        try:
            target = self._begin(scene)
            for i in range(MAX_LIGHTS):
                GL.glDisable(GL.GL_LIGHT0 + i)
            for i in range(MAX_CLIP_PLANES):
                GL.glDisable(GL.GL_CLIP_PLANE0 + i)
            try:
                execute(statements, scene)
            finally:
                for array in (
                    GL.GL_VERTEX_ARRAY,
                    GL.GL_NORMAL_ARRAY,
                    GL.GL_COLOR_ARRAY,
                    GL.GL_TEXTURE_COORD_ARRAY,
                    GL.GL_EDGE_FLAG_ARRAY,
                ):
                    GL.glDisableClientState(array)
                self._reset_texture_units()
            color, depth = self._read_back(scene, target)
        except GLError as e:  # outside the listing's calls: setting up, reading back
            raise RenderError(f"the legacy oracle's {gl_failure(e)} in the replay") from None
        finally:
            self._gl.restore(token)
        notes = _phong_notes(scene)
        self.last_notes = notes
        return LegacyImage(color, depth, None, notes)

    def close(self) -> None:
        """Delete the framebuffers and destroy the context (the EGL display stays
        initialized: other contexts of the process may share it)."""
        if self._closed:
            return
        self._closed = True
        token, active = None, False
        try:
            token, active = self._gl.activate(), True
        except ContextError:
            pass  # it cannot be made current: destroy it all the same
        try:
            if active:
                self._targets.clear()
        finally:
            self._targets.data.clear()  # what is left is destroyed with the context
            self._gl.destroy(token, current=active)

    def __enter__(self) -> LegacyRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- internals

    def _target(self, width: int, height: int, samples: int) -> _Target:
        """An FBO with an RGBA8 color and a 24-bit depth renderbuffer (multisampled
        where ``samples`` > 0, with a single-sample FBO to resolve into)."""
        key = (width, height, samples)
        t = self._targets.get(key)
        if t is not None:
            return t
        rbs: list[int] = []

        def framebuffer(n_samples: int) -> int:
            fbo = int(GL.glGenFramebuffers(1))
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
            for fmt, attachment in (
                (GL.GL_RGBA8, GL.GL_COLOR_ATTACHMENT0),
                (GL.GL_DEPTH_COMPONENT24, GL.GL_DEPTH_ATTACHMENT),
            ):
                rb = int(GL.glGenRenderbuffers(1))
                rbs.append(rb)
                GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
                GL.glRenderbufferStorageMultisample(
                    GL.GL_RENDERBUFFER, n_samples, fmt, width, height
                )
                GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, attachment, GL.GL_RENDERBUFFER, rb)
            status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
            if status != GL.GL_FRAMEBUFFER_COMPLETE:
                raise RenderError(
                    f"the legacy oracle's framebuffer ({width}x{height}, {n_samples} samples) "
                    f"is incomplete: status 0x{int(status):04X}"
                )
            return fbo

        resolve = framebuffer(0) if samples > 0 else None
        fbo = framebuffer(samples)
        t = _Target(fbo, tuple(rbs), resolve)
        self._targets.put(key, t)
        return t

    def _forget_line_smooth(self) -> None:
        """Make Mesa forget smooth lines drawn single-sampled before a multisampled
        frame. Mesa 22.3 keeps drawing lines antialiased into a multisampled
        framebuffer after a single-sampled frame drew smooth lines, GL_LINE_SMOOTH
        on or off (in a context's first frame it draws them as GL 2.1 section 3.2.1
        says: multisample rasterization, no line antialiasing), until it draws a line
        without smoothing into a single-sampled framebuffer: one line into a 1x1
        framebuffer of the oracle's own, so that no image depends on what the
        oracle drew before (measured: tests/test_lines_points.py)."""
        target = self._target(1, 1, 0)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, target.fbo)
        GL.glViewport(0, 0, 1, 1)
        GL.glDisable(GL.GL_LINE_SMOOTH)
        GL.glMatrixMode(GL.GL_PROJECTION)
        GL.glLoadIdentity()
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadIdentity()
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        line = np.zeros((2, 3), np.float32)
        line[1, 0] = 1.0
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, line)
        GL.glDrawArrays(GL.GL_LINES, 0, 2)
        GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
        del line

    def _begin(self, scene: Scene) -> _Target:
        """Bind the scene's framebuffer and set what :meth:`render` and
        :meth:`replay` share: the viewport and the per-fragment operations."""
        width, height = scene.output.size
        if scene.output.samples > 0:
            self._forget_line_smooth()
        target = self._target(width, height, scene.output.samples)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, target.fbo)
        GL.glViewport(0, 0, width, height)
        # Per-fragment operations (chapter 4) as GL starts them, the depth test on
        # (each object sets its own, _set_fragment_ops). Dithering is on by default in
        # GL; the GLSL renderer does not dither, so neither does this.
        GL.glDisable(GL.GL_DITHER)
        GL.glDisable(GL.GL_ALPHA_TEST)
        GL.glAlphaFunc(GL.GL_ALWAYS, 0.0)
        GL.glDisable(GL.GL_BLEND)
        GL.glBlendFuncSeparate(GL.GL_ONE, GL.GL_ZERO, GL.GL_ONE, GL.GL_ZERO)
        GL.glBlendEquationSeparate(GL.GL_FUNC_ADD, GL.GL_FUNC_ADD)
        GL.glBlendColor(0.0, 0.0, 0.0, 0.0)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
        GL.glClearDepth(1.0)
        # Rasterization (chapter 3) as GL starts it: each object sets its own
        GL.glLineWidth(1.0)
        GL.glDisable(GL.GL_LINE_SMOOTH)
        GL.glPointSize(1.0)
        GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
        GL.glPolygonOffset(0.0, 0.0)
        for cap in POLYGON_OFFSET_ENABLES.values():
            GL.glDisable(_enum(cap))
        GL.glNormal3f(0.0, 0.0, 1.0)
        self._reset_texture_units()
        return target

    def _draw(self, scene: Scene) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
        width, height = scene.output.size
        view = view_matrix(scene.camera)
        projection = projection_matrix(scene.camera, width, height)

        target = self._begin(scene)
        GL.glClearColor(*scene.output.background)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)

        # Section 2.11.2: the projection matrix.
        GL.glMatrixMode(GL.GL_PROJECTION)
        GL.glLoadMatrixf(gl_float32(projection))
        GL.glMatrixMode(GL.GL_MODELVIEW)

        self._set_lights(scene, view)
        self._set_clip_planes(scene, view)
        self._set_light_model(scene)
        self._set_fog(scene)

        for obj in scene.objects:
            self._draw_object(scene, obj, obj.shading_mode(scene.shading), view)
        color, depth = self._read_back(scene, target)
        return color, depth, _phong_notes(scene)

    @staticmethod
    def _read_back(scene: Scene, target: _Target) -> tuple[np.ndarray, np.ndarray]:
        """Resolve a multisampled target and read color and depth, top row first."""
        width, height = scene.output.size
        read_from = target.fbo
        if target.resolve is not None:
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, target.fbo)
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, target.resolve)
            GL.glBlitFramebuffer(
                0,
                0,
                width,
                height,
                0,
                0,
                width,
                height,
                GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT,
                GL.GL_NEAREST,
            )
            read_from = target.resolve
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, read_from)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        color = np.empty((height, width, 4), dtype=np.uint8)
        depth = np.empty((height, width), dtype=np.float32)
        GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, color)
        GL.glReadPixels(0, 0, width, height, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, depth)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        # GL's row 0 is the bottom; the image's is the top.
        return np.ascontiguousarray(color[::-1]), np.ascontiguousarray(depth[::-1])

    def _set_lights(self, scene: Scene, view: np.ndarray) -> None:
        """glLight for GL_LIGHT0 .. GL_LIGHTn-1 (section 2.14.1, table 2.10).

        GL_POSITION and GL_SPOT_DIRECTION are transformed by the modelview in force
        when they are given: the viewing matrix for "world" lights, the identity for
        "eye" lights. Which lights are enabled is set per object."""
        view32 = gl_float32(view)
        for i in range(MAX_LIGHTS):
            GL.glDisable(GL.GL_LIGHT0 + i)
        for i, light in enumerate(scene.lights):
            self._set_light(GL.GL_LIGHT0 + i, light, view32)

    @staticmethod
    def _set_light(gl_light: int, light: Light, view32: np.ndarray) -> None:
        if light.space == "world":
            GL.glLoadMatrixf(view32)
        else:
            GL.glLoadIdentity()
        GL.glLightfv(gl_light, GL.GL_AMBIENT, _f32(light.ambient))
        GL.glLightfv(gl_light, GL.GL_DIFFUSE, _f32(light.diffuse))
        GL.glLightfv(gl_light, GL.GL_SPECULAR, _f32(light.specular))
        GL.glLightfv(gl_light, GL.GL_POSITION, _f32(light.position))
        GL.glLightfv(gl_light, GL.GL_SPOT_DIRECTION, _f32(light.spot_direction))
        GL.glLightf(gl_light, GL.GL_SPOT_EXPONENT, light.spot_exponent)
        GL.glLightf(gl_light, GL.GL_SPOT_CUTOFF, light.spot_cutoff)
        GL.glLightf(gl_light, GL.GL_CONSTANT_ATTENUATION, light.constant_attenuation)
        GL.glLightf(gl_light, GL.GL_LINEAR_ATTENUATION, light.linear_attenuation)
        GL.glLightf(gl_light, GL.GL_QUADRATIC_ATTENUATION, light.quadratic_attenuation)

    @staticmethod
    def _set_clip_planes(scene: Scene, view: np.ndarray) -> None:
        """glClipPlane for GL_CLIP_PLANE0 .. n-1 (section 2.12): GL transforms each
        equation by the inverse of the modelview current when it is given, the
        viewing matrix for "world" planes, the identity for "eye" planes. Which
        planes are enabled is set per object."""
        view32 = gl_float32(view)
        for i in range(MAX_CLIP_PLANES):
            GL.glDisable(GL.GL_CLIP_PLANE0 + i)
        for i, plane in enumerate(scene.clip_planes):
            if plane.space == "world":
                GL.glLoadMatrixf(view32)
            else:
                GL.glLoadIdentity()
            GL.glClipPlane(GL.GL_CLIP_PLANE0 + i, np.asarray(plane.equation, dtype=np.float64))

    @staticmethod
    def _set_light_model(scene: Scene) -> None:
        """glLightModel (section 2.14.1, table 2.10)."""
        model = scene.light_model
        GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, _f32(model.ambient))
        GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, int(model.local_viewer))
        GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, int(model.two_side))
        GL.glLightModeli(
            GL.GL_LIGHT_MODEL_COLOR_CONTROL,
            GL.GL_SEPARATE_SPECULAR_COLOR if model.separate_specular else GL.GL_SINGLE_COLOR,
        )

    @staticmethod
    def _set_fog(scene: Scene) -> None:
        """glFog (section 3.10); the fog coordinate source and hint keep their
        defaults (GL_FRAGMENT_DEPTH, GL_DONT_CARE)."""
        fog = scene.fog
        if fog is None:
            GL.glDisable(GL.GL_FOG)
            return
        GL.glEnable(GL.GL_FOG)
        GL.glFogi(GL.GL_FOG_MODE, _enum(FOG_MODES[fog.mode]))
        GL.glFogfv(GL.GL_FOG_COLOR, _f32(fog.color))
        GL.glFogf(GL.GL_FOG_DENSITY, fog.density)
        GL.glFogf(GL.GL_FOG_START, fog.start)
        GL.glFogf(GL.GL_FOG_END, fog.end)

    @staticmethod
    def _set_material(face: int, m: Material) -> None:
        """glMaterial for one face (section 2.14.2, table 2.11)."""
        GL.glMaterialfv(face, GL.GL_EMISSION, _f32(m.emission))
        GL.glMaterialfv(face, GL.GL_AMBIENT, _f32(m.ambient))
        GL.glMaterialfv(face, GL.GL_DIFFUSE, _f32(m.diffuse))
        GL.glMaterialfv(face, GL.GL_SPECULAR, _f32(m.specular))
        GL.glMaterialf(face, GL.GL_SHININESS, m.shininess)

    def _draw_object(self, scene: Scene, obj: Object, shading: str, view: np.ndarray) -> None:
        # Section 2.14.7: flat shading takes the provoking (last) vertex's color.
        GL.glShadeModel(GL.GL_FLAT if shading == "flat" else GL.GL_SMOOTH)

        # Section 2.11.2: the modelview, formed exactly as uniforms.object_matrices
        # forms it (float64 product, rounded to float32).
        modelview = view @ model_matrix(obj)
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadMatrixf(gl_float32(modelview))

        # Section 2.14.1: lighting and the lights that light this object.
        chosen = set(scene.object_lights(obj)) if obj.lighting else set()
        for i in range(MAX_LIGHTS):
            (GL.glEnable if i in chosen else GL.glDisable)(GL.GL_LIGHT0 + i)

        # Section 2.12: the user clip planes that clip this object.
        planes = set(scene.object_clip_planes(obj))
        for i in range(MAX_CLIP_PLANES):
            (GL.glEnable if i in planes else GL.glDisable)(GL.GL_CLIP_PLANE0 + i)

        # Sections 2.14.2-2.14.3: materials first, with color material off, so
        # that glMaterial sets every parameter; then color tracking, then the
        # current color, which the tracking copies into the material.
        GL.glDisable(GL.GL_COLOR_MATERIAL)
        self._set_material(GL.GL_FRONT, obj.material)
        self._set_material(GL.GL_BACK, obj.back)
        # Mesa (22.3) keeps glMaterial values given outside Begin/End pending in its
        # vbo module; applied only at the draw's flush, they overwrite what color
        # tracking has set when the current color did not change (an object drawn
        # after another with the same color). A glGet flushes them now, before
        # tracking starts (see flush_material).
        flush_material()
        if obj.lighting and obj.color_material != "none":
            GL.glColorMaterial(
                GL.GL_FRONT_AND_BACK, _enum(COLOR_MATERIAL_MODES[obj.color_material])
            )
            GL.glEnable(GL.GL_COLOR_MATERIAL)
        (GL.glEnable if obj.lighting else GL.glDisable)(GL.GL_LIGHTING)
        GL.glColor4f(*obj.color)

        # Section 2.11.3: GL_NORMALIZE / GL_RESCALE_NORMAL.
        (GL.glEnable if obj.normalize == "normalize" else GL.glDisable)(GL.GL_NORMALIZE)
        (GL.glEnable if obj.normalize == "rescale" else GL.glDisable)(GL.GL_RESCALE_NORMAL)

        # Section 2.14.6 (3.5.1 in the rasterization chapter): facing and culling.
        GL.glFrontFace(GL.GL_CCW if obj.front_face == "ccw" else GL.GL_CW)
        if obj.cull == "none":
            GL.glDisable(GL.GL_CULL_FACE)
        else:
            GL.glEnable(GL.GL_CULL_FACE)
            GL.glCullFace(GL.GL_BACK if obj.cull == "back" else GL.GL_FRONT)

        self._set_fragment_ops(obj)
        self._set_raster(obj)

        # Section 2.8: client-side vertex arrays, no buffer objects bound.
        mesh = build_mesh(obj, shading)
        positions = np.ascontiguousarray(mesh.positions, dtype=np.float32)
        normals = np.ascontiguousarray(mesh.normals, dtype=np.float32)
        indices = np.ascontiguousarray(mesh.indices, dtype=np.uint32)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, 0)
        GL.glDisableClientState(GL.GL_COLOR_ARRAY)
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, positions)
        if mesh.current_normal:
            # no normals of the mesh's own: GL lights every vertex with the current
            # normal (section 2.7), the normal array off
            GL.glDisableClientState(GL.GL_NORMAL_ARRAY)
            GL.glNormal3f(*obj.normal)
        else:
            GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
            GL.glNormalPointer(GL.GL_FLOAT, 0, normals)
        uv = self._set_textures(obj, mesh, view)
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadMatrixf(gl_float32(modelview))  # (eye planes are given under another)
        colors = None
        if mesh.colors is not None:
            # the current color of each vertex, tracked by glColorMaterial (2.14.3)
            colors = np.ascontiguousarray(mesh.colors, dtype=np.float32)
            GL.glEnableClientState(GL.GL_COLOR_ARRAY)
            GL.glColorPointer(4, GL.GL_FLOAT, 0, colors)
        edges = None
        if mesh.vertex_edge_flags is not None:
            # glEdgeFlagPointer (section 2.6.2): the boundary edges polygon modes draw
            edges = np.ascontiguousarray(mesh.vertex_edge_flags, dtype=np.uint8)
            GL.glEnableClientState(GL.GL_EDGE_FLAG_ARRAY)
            GL.glEdgeFlagPointer(0, edges)
        try:
            mode = _enum(DRAW_MODES[mesh.mode])
            GL.glDrawElements(mode, int(indices.size), GL.GL_UNSIGNED_INT, indices)
        finally:
            GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
            GL.glDisableClientState(GL.GL_NORMAL_ARRAY)
            GL.glDisableClientState(GL.GL_COLOR_ARRAY)
            GL.glDisableClientState(GL.GL_EDGE_FLAG_ARRAY)
            self._reset_texture_units()
        # the arrays are referenced up to here, so they outlive the draw
        del positions, normals, indices, colors, uv, edges

    @staticmethod
    def _set_fragment_ops(obj: Object) -> None:
        """The object's per-fragment operations, in the order chapter 4 applies
        them: the alpha test (glAlphaFunc, section 4.1.4; GL clamps the reference),
        the depth test (glDepthFunc, glDepthMask, 4.1.5), blending
        (glBlendFuncSeparate, glBlendEquationSeparate, glBlendColor, 4.1.8) and the
        color mask (glColorMask, 4.2.2). Every one is set for every object, so
        nothing of one object's carries over to the next."""
        (GL.glEnable if obj.alpha_test else GL.glDisable)(GL.GL_ALPHA_TEST)
        GL.glAlphaFunc(_enum(COMPARE_FUNCS[obj.alpha_func]), obj.alpha_ref)
        (GL.glEnable if obj.depth_test else GL.glDisable)(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(_enum(COMPARE_FUNCS[obj.depth_func]))
        GL.glDepthMask(GL.GL_TRUE if obj.depth_mask else GL.GL_FALSE)
        (GL.glEnable if obj.blend else GL.glDisable)(GL.GL_BLEND)
        GL.glBlendFuncSeparate(
            *(
                _enum(BLEND_FACTORS[f])
                for f in (
                    obj.blend_src_rgb,
                    obj.blend_dst_rgb,
                    obj.blend_src_alpha,
                    obj.blend_dst_alpha,
                )
            )
        )
        GL.glBlendEquationSeparate(
            _enum(BLEND_EQUATIONS[obj.blend_equation_rgb]),
            _enum(BLEND_EQUATIONS[obj.blend_equation_alpha]),
        )
        # GL 2.1 clamps GL_BLEND_COLOR to [0, 1] when it is given (section 4.1.8);
        # Mesa's compatibility context keeps it unclamped and clamps it for the 8-bit
        # buffer, which comes to the same
        GL.glBlendColor(*obj.blend_color)
        GL.glColorMask(*(GL.GL_TRUE if m else GL.GL_FALSE for m in obj.color_mask))

    @staticmethod
    def _set_raster(obj: Object) -> None:
        """The object's rasterization state, set for every object as GL has it:
        glLineWidth and GL_LINE_SMOOTH (section 3.4), glPointSize (3.3; the
        pipeline rounds the size itself), glPolygonMode for each face apart (3.5.4),
        glPolygonOffset and its three enables (3.5.5)."""
        GL.glLineWidth(obj.line_width)
        (GL.glEnable if obj.line_smooth else GL.glDisable)(GL.GL_LINE_SMOOTH)
        GL.glPointSize(obj.point_size)
        GL.glPolygonMode(GL.GL_FRONT, _enum(POLYGON_MODES[obj.polygon_mode_front]))
        GL.glPolygonMode(GL.GL_BACK, _enum(POLYGON_MODES[obj.polygon_mode_back]))
        GL.glPolygonOffset(obj.polygon_offset_factor, obj.polygon_offset_units)
        for mode, cap in POLYGON_OFFSET_ENABLES.items():
            on = getattr(obj, f"polygon_offset_{mode}")
            (GL.glEnable if on else GL.glDisable)(_enum(cap))

    _textures: tuple[int, ...] = ()

    def _set_textures(self, obj: Object, mesh: Any, view: np.ndarray) -> list[np.ndarray]:
        """Every texture unit of ``obj`` (sections 2.11.2, 2.11.4, 3.8, 3.8.13), each
        with glActiveTexture and glClientActiveTexture: its texture object (the
        images with the base format's sized internal format, the mip levels given
        or generated, wrap, border color, filters, level-of-detail limits and
        bias), its texture environment (the classic mode as GL_TEXTURE_ENV_MODE,
        or GL_COMBINE with its functions, sources, operands and scales), texgen per
        coordinate, the texture matrix, and the coordinate set the unit reads as a
        client array. The modelview is ``view @ model`` again afterwards (eye
        planes are given under another). Returns the coordinate arrays (kept
        alive for the draw)."""
        arrays: list[np.ndarray] = []
        names: list[int] = []
        view32 = gl_float32(view)
        try:
            for unit, tex in obj.units():
                texels = unit_texels(obj, unit)
                key = "texture" if unit == 0 else f"textures[{unit}]"
                limit = GL.GL_MAX_TEXTURE_SIZE
                if texels.target == "cube":
                    limit = GL.GL_MAX_CUBE_MAP_TEXTURE_SIZE
                texels.check_size(int(GL.glGetIntegerv(limit)), f"{key}.image")
                GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
                name = int(GL.glGenTextures(1))
                names.append(name)
                self._texture_object(tex, texels, name)
                self._texture_env(tex)
                self._texgen(tex, view32)
                GL.glMatrixMode(GL.GL_TEXTURE)
                GL.glLoadMatrixf(gl_float32(np.asarray(tex.matrix, np.float64)))
                GL.glMatrixMode(GL.GL_MODELVIEW)
                GL.glEnable(_enum(TEXTURE_TARGETS[tex.target]))
                GL.glClientActiveTexture(GL.GL_TEXTURE0 + unit)
                if tex.reads_coordinates:
                    field = "uv" if tex.uv_set == 0 else f"uv{tex.uv_set}"
                    uv = np.ascontiguousarray(getattr(mesh, field), dtype=np.float32)
                    arrays.append(uv)
                    GL.glEnableClientState(GL.GL_TEXTURE_COORD_ARRAY)
                    GL.glTexCoordPointer(2, GL.GL_FLOAT, 0, uv)
                else:
                    # every coordinate generated: r and q not generated are the
                    # current texture coordinate's, GL's initial (0, 0, 0, 1)
                    GL.glDisableClientState(GL.GL_TEXTURE_COORD_ARRAY)
                    GL.glMultiTexCoord4f(GL.GL_TEXTURE0 + unit, 0.0, 0.0, 0.0, 1.0)
        finally:
            self._textures = tuple(names)
            GL.glActiveTexture(GL.GL_TEXTURE0)
            GL.glClientActiveTexture(GL.GL_TEXTURE0)
        return arrays

    @staticmethod
    def _texture_object(tex: Texture, texels: UnitTexels, name: int) -> None:
        """The texture object bound to the active unit (sections 3.8.1, 3.8.4,
        3.8.7-3.8.10): glTexImage2D of level 0 (or of each cube face, top row
        first as the files store them) with the base format's sized internal
        format, from the RGBA8 texels (GL takes red for luminance and intensity,
        alpha for alpha); the explicit levels each with its glTexImage2D, or
        glGenerateMipmap from level 0 for a mipmap filter, before the base and
        maximum levels are set; then wrap, border color, filters, LOD limits,
        base and maximum level and GL_TEXTURE_LOD_BIAS as the object's own."""
        target = _enum(TEXTURE_TARGETS[tex.target])
        internal = _enum(INTERNAL_FORMATS[texels.base_format])
        GL.glBindTexture(target, name)
        GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)

        def image(face: int, level: int, pixels: np.ndarray) -> None:
            h, w = pixels.shape[:2]
            GL.glTexImage2D(face, level, internal, w, h, 0, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE,
                            np.ascontiguousarray(pixels))  # fmt: skip

        if texels.target == "cube":
            for k, face in enumerate(CUBE_FACE_ORDER):
                image(_enum(CUBE_FACES[face]), 0, texels.images[k][::-1])
        else:
            for level, pixels in enumerate(texels.images):
                image(target, level, pixels)
        if tex.mipmapped and not texels.explicit_levels:
            GL.glGenerateMipmap(target)
        for pname, mode in zip(
            (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T, GL.GL_TEXTURE_WRAP_R), tex.wraps
        ):
            GL.glTexParameteri(target, pname, _enum(TEXTURE_WRAP_MODES[mode]))
        GL.glTexParameterfv(target, GL.GL_TEXTURE_BORDER_COLOR, _f32(tex.border_color))
        min_filter, mag_filter = tex.filters
        GL.glTexParameteri(target, GL.GL_TEXTURE_MIN_FILTER, _enum(MIN_FILTERS[min_filter]))
        GL.glTexParameteri(target, GL.GL_TEXTURE_MAG_FILTER, _enum(MAG_FILTERS[mag_filter]))
        GL.glTexParameterf(target, GL.GL_TEXTURE_MIN_LOD, tex.min_lod)
        GL.glTexParameterf(target, GL.GL_TEXTURE_MAX_LOD, tex.max_lod)
        GL.glTexParameteri(target, GL.GL_TEXTURE_BASE_LEVEL, tex.base_level)
        GL.glTexParameteri(target, GL.GL_TEXTURE_MAX_LEVEL, tex.max_level)
        GL.glTexParameterf(target, GL.GL_TEXTURE_LOD_BIAS, tex.lod_bias)

    @staticmethod
    def _texture_env(tex: Texture) -> None:
        """The active unit's texture environment (section 3.8.13): every parameter
        set, so that nothing of an earlier object's stays: the mode, the color,
        and the GL_COMBINE state (which only GL_COMBINE reads)."""
        env = GL.GL_TEXTURE_ENV
        GL.glTexEnvi(env, GL.GL_TEXTURE_ENV_MODE, _enum(TEXTURE_ENV_MODES[tex.env]))
        GL.glTexEnvfv(env, GL.GL_TEXTURE_ENV_COLOR, _f32(tex.env_color))
        GL.glTexEnvi(env, GL.GL_COMBINE_RGB, _enum(COMBINE_FUNCS[tex.combine_rgb]))
        GL.glTexEnvi(env, GL.GL_COMBINE_ALPHA, _enum(COMBINE_FUNCS[tex.combine_alpha]))
        for i in range(3):
            for half in ("RGB", "ALPHA"):
                source = getattr(tex, f"source{i}_{half.lower()}")
                operand = getattr(tex, f"operand{i}_{half.lower()}")
                GL.glTexEnvi(env, _enum(f"GL_SRC{i}_{half}"), _enum(COMBINE_SOURCES[source]))
                GL.glTexEnvi(env, _enum(f"GL_OPERAND{i}_{half}"), _enum(COMBINE_OPERANDS[operand]))
        GL.glTexEnvf(env, GL.GL_RGB_SCALE, tex.rgb_scale)
        GL.glTexEnvf(env, GL.GL_ALPHA_SCALE, tex.alpha_scale)

    @staticmethod
    def _texgen(tex: Texture, view32: np.ndarray) -> None:
        """glTexGen of the active unit (section 2.11.4): each coordinate's mode and
        enable, its object plane, and its eye plane given under the viewing matrix
        ("world") or the identity ("eye"), which GL carries into eye space by
        the inverse of the modelview in force. Leaves the modelview changed."""
        GL.glMatrixMode(GL.GL_MODELVIEW)
        if tex.eye_plane_space == "world":
            GL.glLoadMatrixf(view32)
        else:
            GL.glLoadIdentity()
        for c, mode, obj_plane, eye_plane in zip(
            TEXGEN_COORD_ORDER, tex.texgens, tex.object_planes, tex.eye_planes
        ):
            coord = _enum(TEXGEN_COORDS[c])
            GL.glTexGenfv(coord, GL.GL_OBJECT_PLANE, _f32(obj_plane))
            GL.glTexGenfv(coord, GL.GL_EYE_PLANE, _f32(eye_plane))
            enable = _enum(f"GL_TEXTURE_GEN_{c.upper()}")
            if mode == "none":
                GL.glDisable(enable)
            else:
                GL.glTexGeni(coord, GL.GL_TEXTURE_GEN_MODE, _enum(TEXGEN_MODES[mode]))
                GL.glEnable(enable)

    def _reset_texture_units(self) -> None:
        """Every texture unit as GL starts it, and the textures of the last object
        deleted: no target enabled, no texgen (mode GL_EYE_LINEAR, planes as table
        6.18), the identity texture matrix, GL_MODULATE with GL_COMBINE's initial
        state (table 6.19), no coordinate array, current coordinate (0, 0, 0, 1)."""
        for unit in range(MAX_TEXTURE_UNITS):
            GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
            GL.glDisable(GL.GL_TEXTURE_2D)
            GL.glDisable(GL.GL_TEXTURE_CUBE_MAP)
            GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
            GL.glBindTexture(GL.GL_TEXTURE_CUBE_MAP, 0)
            for c in TEXGEN_COORD_ORDER:
                GL.glDisable(_enum(f"GL_TEXTURE_GEN_{c.upper()}"))
            GL.glMatrixMode(GL.GL_TEXTURE)
            GL.glLoadIdentity()
            self._texture_env(_DEFAULT_UNIT)
            GL.glClientActiveTexture(GL.GL_TEXTURE0 + unit)
            GL.glDisableClientState(GL.GL_TEXTURE_COORD_ARRAY)
            GL.glMultiTexCoord4f(GL.GL_TEXTURE0 + unit, 0.0, 0.0, 0.0, 1.0)
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glClientActiveTexture(GL.GL_TEXTURE0)
        if self._textures:
            GL.glDeleteTextures(len(self._textures), list(self._textures))
            self._textures = ()


_DEFAULT_UNIT = Texture(image="(initial state)")
"""A texture unit's initial environment (table 6.19), for
:meth:`LegacyRenderer._reset_texture_units`."""


def _phong_notes(scene: Scene) -> tuple[str, ...]:
    """One note per Phong object: drawn with Gouraud shading."""
    return tuple(
        f"objects[{i}]: {PHONG_NOTE}"
        for i, obj in enumerate(scene.objects)
        if obj.shading_mode(scene.shading) == "phong"
    )
