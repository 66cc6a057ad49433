"""The per-fragment operations of one object as GL state, set before its draw.

OpenGL 2.1 chapter 4 applies, after a fragment's color is computed, the alpha
test (section 4.1.4), the depth test (4.1.5), blending (4.1.8) and the color
mask (4.2.2). The alpha test needs no state here: it is compiled into the
object's program (``ShaderKey.alpha_func``, the reference in
``Transform.u_alpha_ref``). The rest is GL state, the same in the renderer and
in :class:`~glsl_fixedfunc.render.fixed_function.FixedFunction`:
:class:`FragmentOps` is an object's, :class:`FragmentState` sets it in a
moderngl context (moderngl for what it wraps, glBlendColor through the
context's function lookup), and :data:`DEFAULT` is GL's initial state, which
the renderer puts back after the objects of a frame so that nothing reaches
the resolve, the post filter or the next frame.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import moderngl

from ..errors import RenderError
from ..model.checks import Color
from ..model.scene import Object

GL_ENUMS: dict[str, int] = {
    # glDepthFunc / glAlphaFunc (GL_NEVER ... GL_ALWAYS)
    "never": 0x0200,
    "less": 0x0201,
    "equal": 0x0202,
    "lequal": 0x0203,
    "greater": 0x0204,
    "notequal": 0x0205,
    "gequal": 0x0206,
    "always": 0x0207,
    # glBlendFuncSeparate (table 4.2)
    "zero": 0x0000,
    "one": 0x0001,
    "src_color": 0x0300,
    "one_minus_src_color": 0x0301,
    "src_alpha": 0x0302,
    "one_minus_src_alpha": 0x0303,
    "dst_alpha": 0x0304,
    "one_minus_dst_alpha": 0x0305,
    "dst_color": 0x0306,
    "one_minus_dst_color": 0x0307,
    "src_alpha_saturate": 0x0308,
    "constant_color": 0x8001,
    "one_minus_constant_color": 0x8002,
    "constant_alpha": 0x8003,
    "one_minus_constant_alpha": 0x8004,
    # glBlendEquationSeparate (table 4.1)
    "add": 0x8006,
    "min": 0x8007,
    "max": 0x8008,
    "subtract": 0x800A,
    "reverse_subtract": 0x800B,
}
"""The OpenGL enum value of each choice of the scene format's per-fragment keys."""

GL_BLEND = 0x0BE2

GL_NAMES: dict[str, str] = {
    **{k: k.upper() for k in GL_ENUMS},
    "add": "FUNC_ADD",
    "subtract": "FUNC_SUBTRACT",
    "reverse_subtract": "FUNC_REVERSE_SUBTRACT",
}
"""Their names without the ``GL_`` prefix (WebGL's ``gl.SRC_ALPHA``, uniforms.json)."""

DEPTH_FUNCS = {
    "never": "0",
    "less": "<",
    "equal": "==",
    "lequal": "<=",
    "greater": ">",
    "notequal": "!=",
    "gequal": ">=",
    "always": "1",
}
"""moderngl's ``Context.depth_func`` strings for glDepthFunc's functions."""


def _clamp(c: Color) -> Color:
    return tuple(min(max(float(x), 0.0), 1.0) for x in c)  # type: ignore[return-value]


@dataclass(frozen=True)
class FragmentOps:
    """An object's depth test, blending and color mask as GL state (sections
    4.1.5, 4.1.8, 4.2.2). ``blend_func``: source RGB, destination RGB, source
    alpha, destination alpha (glBlendFuncSeparate's order); ``blend_equation``:
    RGB, alpha; ``blend_color`` clamped to [0, 1] as glBlendColor clamps it."""

    depth_test: bool = True
    depth_func: str = "less"
    depth_mask: bool = True
    color_mask: tuple[bool, bool, bool, bool] = (True, True, True, True)
    blend: bool = False
    blend_func: tuple[str, str, str, str] = ("one", "zero", "one", "zero")
    blend_equation: tuple[str, str] = ("add", "add")
    blend_color: Color = (0.0, 0.0, 0.0, 0.0)

    @classmethod
    def of(cls, obj: Object) -> FragmentOps:
        """``obj``'s state; :data:`DEFAULT` itself where it is GL's initial state."""
        ops = cls(
            obj.depth_test,
            obj.depth_func,
            obj.depth_mask,
            obj.color_mask,
            obj.blend,
            (obj.blend_src_rgb, obj.blend_dst_rgb, obj.blend_src_alpha, obj.blend_dst_alpha),
            (obj.blend_equation_rgb, obj.blend_equation_alpha),
            _clamp(obj.blend_color),
        )
        return DEFAULT if ops == DEFAULT else ops

    def describe(self) -> dict[str, Any]:
        """The state as an application sets it, for ``uniforms.json`` and the WebGL 2
        page: GL names without the ``GL_`` prefix (``gl_enums`` gives their values)."""
        names = [self.depth_func, *self.blend_func, *self.blend_equation]
        return {
            "depth_test": self.depth_test,
            "depth_func": GL_NAMES[self.depth_func],
            "depth_mask": self.depth_mask,
            "color_mask": list(self.color_mask),
            "blend": self.blend,
            "blend_func": {
                "src_rgb": GL_NAMES[self.blend_func[0]],
                "dst_rgb": GL_NAMES[self.blend_func[1]],
                "src_alpha": GL_NAMES[self.blend_func[2]],
                "dst_alpha": GL_NAMES[self.blend_func[3]],
            },
            "blend_equation": {
                "rgb": GL_NAMES[self.blend_equation[0]],
                "alpha": GL_NAMES[self.blend_equation[1]],
            },
            "blend_color": list(self.blend_color),
            "gl_enums": {GL_NAMES[n]: GL_ENUMS[n] for n in dict.fromkeys(names)},
        }


DEFAULT = FragmentOps()
"""GL's initial state (table 6.20-6.21): depth test GL_LESS writing depth, every
channel written, blending off with GL_ONE, GL_ZERO, GL_FUNC_ADD and color 0."""


class FragmentState:
    """Sets :class:`FragmentOps` in one moderngl context. ``proc_address(name)``:
    the context's function lookup, for glBlendColor (moderngl has no blend color)."""

    def __init__(self, ctx: moderngl.Context, proc_address: Callable[[str], int]) -> None:
        self.ctx = ctx
        self._proc_address = proc_address
        self._blend_color: Any = None
        self._disablei: Any = None

    def apply(self, fbo: moderngl.Framebuffer, ops: FragmentOps, extras: int = 0) -> None:
        """Set ``ops`` for the next draws into ``fbo``, which is bound again: the
        write masks are moderngl's per framebuffer, applied when it is bound (and
        by its clear), with its own viewport and scissor, which stay as they were.
        ``extras``: how many attachments after the color hold output.instance's
        index and output.normal's normal; each is written where the object writes
        any channel of the color (an object that writes none is not seen there)
        and never blended."""
        ctx = self.ctx
        if ops.depth_test:
            ctx.enable(moderngl.DEPTH_TEST)
        else:
            ctx.disable(moderngl.DEPTH_TEST)
        ctx.depth_func = DEPTH_FUNCS[ops.depth_func]
        mask: Any = ops.color_mask
        if extras:
            mask = (mask, *((any(mask),) * 4,) * extras)
        if fbo.depth_mask != ops.depth_mask or fbo.color_mask != mask:
            fbo.depth_mask = ops.depth_mask
            fbo.color_mask = mask
            fbo.use()
        if ops.blend:
            ctx.enable(moderngl.BLEND)
            for i in range(1, extras + 1):
                self._disable_blend(i)
        else:
            ctx.disable(moderngl.BLEND)
        ctx.blend_func = tuple(GL_ENUMS[f] for f in ops.blend_func)
        ctx.blend_equation = tuple(GL_ENUMS[e] for e in ops.blend_equation)
        self._set_blend_color(ops.blend_color)

    def _disable_blend(self, buffer: int) -> None:
        """glDisablei(GL_BLEND, buffer): no blending into draw buffer ``buffer``."""
        if self._disablei is None:
            addr = self._proc_address("glDisablei")
            if not addr:
                raise RenderError("glDisablei is not available in this context")
            self._disablei = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint)(addr)
        self._disablei(GL_BLEND, buffer)

    def _set_blend_color(self, color: Color) -> None:
        if self._blend_color is None:
            addr = self._proc_address("glBlendColor")
            if not addr:
                raise RenderError("glBlendColor is not available in this context")
            proto = ctypes.CFUNCTYPE(None, *(ctypes.c_float,) * 4)
            self._blend_color = proto(addr)
        self._blend_color(*color)
