"""An object's primitive and rasterization state, set before its draw.

OpenGL 2.1 draws an object's vertices as the primitive glDrawElements names
(section 2.6.1): triangles, points, independent lines, a line strip or a line
loop. How they become fragments is rasterization state (chapter 3): the line
width and GL_LINE_SMOOTH (section 3.4), the point size (3.3), the polygon mode of
each face and the polygon offset with its three enables (3.5.4, 3.5.5).

:class:`RasterOps` is an object's, :data:`DEFAULT` GL's initial state (filled
triangles, width 1, size 1, no offset), and :class:`RasterState` sets it in a
moderngl context, through the context's function lookup for what moderngl does
not wrap (glPolygonMode for GL_POINT, glPolygonOffset with each enable apart,
GL_LINE_SMOOTH). The same for the renderer and
:class:`~glsl_fixedfunc.render.fixed_function.FixedFunction`.

The core profile the programs run in has glPolygonMode for both faces at once
only (OpenGL 3.3 section 3.6.4). An object whose faces have different modes is
therefore drawn in two passes (:meth:`RasterOps.passes`): its front faces in
their mode with back faces culled, then its back faces in theirs with front
faces culled. Facing is decided before the polygon mode, as GL decides it, so
each face is drawn in its own mode; what differs from one draw in primitive
order is only the order of a front and a back face at the same pixel, which
the depth test hides unless their depths are equal or an object blends or
does not test depth (docs/SCENE_FORMAT.md).

Points are drawn exactly as Mesa draws points that are not sprites: the size
rounded as :func:`~glsl_fixedfunc.encoding.drawn_point_size` rounds it, the
square placed in the vertex stage (``shaders/vertex.glsl``, ``point_square``)
and kept by the fragment stage from a sprite one pixel larger, with
GL_PROGRAM_POINT_SIZE on.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from dataclasses import dataclass

import moderngl

from ..encoding import drawn_point_size
from ..errors import RenderError, SceneError
from ..model.scene import Object
from ..passes.screen import ScreenPasses
from ..shading.shaders import GLSL_VERSION

GL_ENUMS: dict[str, int] = {
    # glDrawElements' modes (section 2.6.1)
    "points": 0x0000,
    "lines": 0x0001,
    "line_loop": 0x0002,
    "line_strip": 0x0003,
    "triangles": 0x0004,
    # glPolygonMode (section 3.5.4)
    "point": 0x1B00,
    "line": 0x1B01,
    "fill": 0x1B02,
}
"""The OpenGL enum value of each draw mode and polygon mode."""

GL_FRONT_AND_BACK = 0x0408
GL_LINE_SMOOTH = 0x0B20
GL_POLYGON_OFFSET_ENABLES = {"fill": 0x8037, "line": 0x2A02, "point": 0x2A01}
"""GL_POLYGON_OFFSET_FILL, _LINE and _POINT, by polygon mode (section 3.5.5)."""

MODERNGL_MODES = {
    "points": moderngl.POINTS,
    "lines": moderngl.LINES,
    "line_strip": moderngl.LINE_STRIP,
    "line_loop": moderngl.LINE_LOOP,
    "triangles": moderngl.TRIANGLES,
}
"""moderngl's ``VertexArray.render`` mode of each draw mode."""


@dataclass(frozen=True)
class Pass:
    """One draw of an object: glPolygonMode for both faces, the face culled
    (``None``: culling off), whether the program is the one that places points
    (``points``: GL_POINTS, or polygons in point mode) and whether its polygons
    are offset (``offset``, :func:`mesa_offset`)."""

    polygon_mode: str
    cull: str | None
    points: bool
    offset: bool = False


@dataclass(frozen=True)
class RasterOps:
    """An object's primitive and rasterization state. ``mode``: what it draws
    (the geometry's :attr:`~glsl_fixedfunc.geometry.triangles.VertexArrays.mode`);
    ``point_size``: the square's side in pixels as drawn single-sampled (a whole
    number), ``given_point_size`` glPointSize's value (drawn as it is multisampled);
    ``polygon_modes``: front, back; ``polygon_offset``: factor, units;
    ``offset_enables``: GL_POLYGON_OFFSET_FILL, _LINE, _POINT."""

    mode: str = "triangles"
    line_width: float = 1.0
    line_smooth: bool = False
    point_size: int = 1
    given_point_size: float = 1.0
    polygon_modes: tuple[str, str] = ("fill", "fill")
    polygon_offset: tuple[float, float] = (0.0, 0.0)
    offset_enables: tuple[bool, bool, bool] = (False, False, False)

    @classmethod
    def of(cls, obj: Object, mode: str) -> RasterOps:
        """``obj``'s state when it draws ``mode``; :data:`DEFAULT` itself where it is
        GL's initial state (what a triangle object that sets none of these has). A
        SceneError where its polygon offset depends on which polygon Mesa draws
        first (:func:`mesa_offset`)."""
        if mode == "triangles" and obj.cull == "none":
            front, back = obj.polygon_mode_front, obj.polygon_mode_back
            keys = (f"polygon_offset_{front}", f"polygon_offset_{back}")
            if front != back and getattr(obj, keys[0]) != getattr(obj, keys[1]):
                raise SceneError(
                    keys[0],
                    f"the value of {keys[1]} where polygon_mode_front is "
                    f'"{front}", polygon_mode_back "{back}" and no face is culled',
                    getattr(obj, keys[0]),
                    detail="Mesa offsets every polygon of such a draw or none, as the mode "
                    "of the first polygon it draws decides, where OpenGL 2.1 section 3.5.5 "
                    "offsets each polygon by its own mode: the image would depend on the "
                    "camera",
                )
        ops = cls(
            mode,
            obj.line_width,
            obj.line_smooth,
            drawn_point_size(obj.point_size),
            obj.point_size,
            (obj.polygon_mode_front, obj.polygon_mode_back),
            (obj.polygon_offset_factor, obj.polygon_offset_units),
            (obj.polygon_offset_fill, obj.polygon_offset_line, obj.polygon_offset_point),
        )
        return DEFAULT if ops == DEFAULT else ops

    def passes(self, cull: str) -> tuple[Pass, ...]:
        """The draws of an object culling ``cull`` ("none", "back", "front"): one,
        or for triangles whose faces have different polygon modes, the front faces
        then the back faces, each in its mode (a face the object culls is not
        drawn)."""
        if self.mode != "triangles":
            return (Pass("fill", None, self.mode == "points"),)
        front, back = self.polygon_modes
        if cull == "back":  # the culled face's mode changes nothing
            back = front
        elif cull == "front":
            front = back
        offset = mesa_offset(self.offset_enables, front, back)
        if front == back:
            return (Pass(front, None if cull == "none" else cull, front == "point", offset),)
        return (
            Pass(front, "back", front == "point", offset),
            Pass(back, "front", back == "point", offset),
        )


def mesa_offset(enables: tuple[bool, bool, bool], front: str, back: str) -> bool:
    """Whether Mesa offsets the polygons of a draw whose faces are drawn in the
    modes ``front`` and ``back`` (a culled face taking the other's mode), with
    GL_POLYGON_OFFSET_FILL, _LINE and _POINT as ``enables``.

    OpenGL 2.1 section 3.5.5 offsets a polygon where the enable of the mode it is
    drawn in is on. Mesa (22.3, llvmpipe; measured against its fixed-function
    pipeline, tests/test_lines_points.py) decides once for the whole draw: where
    both faces are filled, any of the three enables offsets them (a departure,
    verify/departures.py); where both are drawn as lines or as points, that
    mode's enable; where they differ, the enable of the first polygon's mode
    (RasterOps.of refuses the objects for which that choice would matter)."""
    index = {"fill": 0, "line": 1, "point": 2}
    if front == back == "fill":
        return any(enables)
    return enables[index[front]]


DEFAULT = RasterOps()
"""GL's initial state: filled triangles, line width 1 without smoothing, point size
1, no polygon offset (tables 6.14-6.15)."""


class RasterState:
    """Sets :class:`RasterOps` and a :class:`Pass` in one moderngl context.
    ``proc_address(name)``: the context's function lookup."""

    def __init__(self, ctx: moderngl.Context, proc_address: Callable[[str], int]) -> None:
        self.ctx = ctx
        self._proc_address = proc_address
        self._gl: dict[str, object] | None = None

    def _functions(self) -> dict[str, object]:
        if self._gl is None:
            signatures = {
                "glPolygonMode": (ctypes.c_uint, ctypes.c_uint),
                "glPolygonOffset": (ctypes.c_float, ctypes.c_float),
                "glEnable": (ctypes.c_uint,),
                "glDisable": (ctypes.c_uint,),
            }
            gl = {}
            for name, argtypes in signatures.items():
                addr = self._proc_address(name)
                if not addr:
                    raise RenderError(f"{name} is not available in this context")
                gl[name] = ctypes.CFUNCTYPE(None, *argtypes)(addr)
            self._gl = gl
        return self._gl

    def apply(self, ops: RasterOps, draw: Pass) -> None:
        """Set ``ops`` with ``draw``'s polygon mode for the next draw; culling is
        the caller's (it knows the object's front face)."""
        gl = self._functions()
        ctx = self.ctx
        gl["glPolygonMode"](GL_FRONT_AND_BACK, GL_ENUMS[draw.polygon_mode])  # type: ignore[operator]
        gl["glPolygonOffset"](*ops.polygon_offset)  # type: ignore[operator]
        # the enable of the pass's mode alone, on where Mesa offsets its polygons
        # (mesa_offset), so that every driver offsets what Mesa offsets
        for mode, cap in GL_POLYGON_OFFSET_ENABLES.items():
            on = draw.offset and mode == draw.polygon_mode
            gl["glEnable" if on else "glDisable"](cap)  # type: ignore[operator]
        ctx.line_width = ops.line_width
        gl["glEnable" if ops.line_smooth else "glDisable"](GL_LINE_SMOOTH)  # type: ignore[operator]
        if draw.points:
            ctx.enable(moderngl.PROGRAM_POINT_SIZE)
        else:
            ctx.disable(moderngl.PROGRAM_POINT_SIZE)

    def reset(self) -> None:
        """GL's initial state again (what the passes after drawing and the next
        frame expect)."""
        self.apply(DEFAULT, Pass("fill", None, False))


def point_values(ops: RasterOps, samples: int) -> tuple[float, float]:
    """``u_point_size`` (gl_PointSize) and ``u_point_square`` (the square's side, 0
    for none) of a point-placing program (``shaders/vertex.glsl``).

    Single-sampled, Mesa draws the point of GL 2.1 section 3.3.1, a square of the
    size rounded to whole pixels (:attr:`RasterOps.point_size`) on the pixel grid:
    the program places it and draws a sprite one pixel larger to cut it from.
    Into a multisampled framebuffer Mesa draws a square of the size as given,
    centered on the point, sample by sample: the sprite itself (measured against
    Mesa's fixed-function pipeline at sizes 1 to 5.3, tests/test_lines_points.py)."""
    if samples > 0:
        return ops.given_point_size, 0.0
    return float(ops.point_size + 1), float(ops.point_size)


def point_uniforms(
    prog: moderngl.Program, ops: RasterOps, viewport: tuple[int, int, int, int], samples: int
) -> None:
    """Set a point-placing program's ``u_point_size``, ``u_point_square``
    (:func:`point_values`) and ``u_viewport`` (glViewport's x, y, width, height)."""
    size, square = point_values(ops, samples)
    for name, value in (("u_point_size", size), ("u_point_square", square)):
        if name in prog:
            prog[name].value = value
    if "u_viewport" in prog:
        prog["u_viewport"].value = tuple(float(v) for v in viewport)


class LineSmoothing:
    """What a renderer does so that its multisampled frames do not depend on its
    earlier ones.

    After a single-sampled frame has drawn smooth lines, Mesa 22.3 (llvmpipe)
    keeps antialiasing lines into multisampled framebuffers, GL_LINE_SMOOTH on or
    off, until a line without smoothing is drawn into a single-sampled
    framebuffer; a context's first multisampled frame draws them as GL 2.1
    section 3.2.1 says (multisample rasterization, no line antialiasing), and so
    does Mesa's fixed-function pipeline as the oracle drives it
    (verify/legacy.py). :meth:`note` records a single-sampled frame that drew
    smooth lines; :meth:`before_lines` then draws one line into a 1x1
    framebuffer before the lines of the next multisampled frame."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.pending = False
        self._made: tuple[moderngl.Framebuffer, moderngl.Renderbuffer] | None = None
        self._passes = ScreenPasses(ctx)

    def note(self, samples: int) -> None:
        """A frame of ``samples`` samples draws smooth lines."""
        if samples == 0:
            self.pending = True

    def before_lines(self, samples: int) -> None:
        """Before a frame of ``samples`` samples draws lines: the line that makes
        Mesa forget, where one is due; the framebuffer bound before is bound again."""
        if samples == 0 or not self.pending:
            return
        ctx = self.ctx
        bound = ctx.fbo
        if self._made is None:
            color = ctx.renderbuffer((1, 1))
            self._made = (ctx.framebuffer(color_attachments=[color]), color)
        self._made[0].use()
        ctx.disable_direct(GL_LINE_SMOOTH)
        vao = self._passes.get("forget_line_smooth", _blank_fragment)
        vao.render(moderngl.LINES, vertices=2)
        bound.use()
        self.pending = False

    def release(self) -> None:
        self._passes.release()
        if self._made is not None:
            for obj in self._made:
                obj.release()
            self._made = None


def _blank_fragment() -> str:
    return GLSL_VERSION + "out vec4 frag_color;\nvoid main() { frag_color = vec4(0.0); }\n"
