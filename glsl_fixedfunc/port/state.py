"""A legacy OpenGL state machine: the calls of a trace executed up to a frame's
swap, each draw of that frame recorded with the state in force.

What it models is what the scene format can say (docs/SCENE_FORMAT.md):
matrices (float32, in the order of operations Mesa's ``m_matrix.c`` uses, so
the modelview and projection are the bits Mesa had), lights and materials
(positions and spot directions carried into eye space at the glLight call, as
GL does), the light model, color material, shading, fog, the per-fragment
state, polygon modes and offsets, clip planes (eye-space equations), widths
and sizes, texture objects with every level, texture environments and
matrices. Primitives are split into triangles, segments and points as Mesa
22.3's llvmpipe splits them, measured against its replay (:func:`split`): quad
strips (i+2, i, i+3) (i, i+1, i+3), polygons (i+1, i+2, 0), strips with the
odd triangles as (i+1, i, i+2), quads along (0, 2) when smooth and along
(1, 3) when flat or compiled into a display list; each triangle's last vertex
its provoking vertex under GL's last-vertex convention.

Whatever a draw of the frame depends on and the scene format cannot say is an
:class:`Unsupported` naming the call that set it; nothing is approximated
without one.
"""

from __future__ import annotations

import math
import re
import struct
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..encoding import MAX_CLIP_PLANES, MAX_LIGHTS, MAX_TEXTURE_UNITS
from .trace import Call

# ---------------------------------------------------------------- enums

POINTS, LINES, LINE_LOOP, LINE_STRIP = 0, 1, 2, 3
TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN, QUADS, QUAD_STRIP, POLYGON = 4, 5, 6, 7, 8, 9
PRIMITIVE_NAMES = {
    0: "GL_POINTS",
    1: "GL_LINES",
    2: "GL_LINE_LOOP",
    3: "GL_LINE_STRIP",
    4: "GL_TRIANGLES",
    5: "GL_TRIANGLE_STRIP",
    6: "GL_TRIANGLE_FAN",
    7: "GL_QUADS",
    8: "GL_QUAD_STRIP",
    9: "GL_POLYGON",
}

MODELVIEW, PROJECTION, TEXTURE = 0x1700, 0x1701, 0x1702
LIGHT0 = 0x4000
FRONT, BACK, FRONT_AND_BACK = 0x0404, 0x0405, 0x0408
TEXTURE0 = 0x84C0
CLIP_PLANE0 = 0x3000
MAX_UNITS = MAX_TEXTURE_UNITS
MAX_LIST_NESTING = 64  # GL_MAX_LIST_NESTING

LIGHT_PARAMS = {
    0x1200: "ambient",
    0x1201: "diffuse",
    0x1202: "specular",
    0x1203: "position",
    0x1204: "spot_direction",
    0x1205: "spot_exponent",
    0x1206: "spot_cutoff",
    0x1207: "constant_attenuation",
    0x1208: "linear_attenuation",
    0x1209: "quadratic_attenuation",
}
MATERIAL_PARAMS = {
    0x1600: ("emission",),
    0x1200: ("ambient",),
    0x1201: ("diffuse",),
    0x1202: ("specular",),
    0x1601: ("shininess",),
    0x1602: ("ambient", "diffuse"),
}
COLOR_MATERIAL_MODES = {
    0x1600: "emission",
    0x1200: "ambient",
    0x1201: "diffuse",
    0x1202: "specular",
    0x1602: "ambient_and_diffuse",
}
COMPARE = {
    0x200 + i: n
    for i, n in enumerate(
        ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always")
    )
}
BLEND_FACTORS = {
    0: "zero",
    1: "one",
    0x300: "src_color",
    0x301: "one_minus_src_color",
    0x302: "src_alpha",
    0x303: "one_minus_src_alpha",
    0x304: "dst_alpha",
    0x305: "one_minus_dst_alpha",
    0x306: "dst_color",
    0x307: "one_minus_dst_color",
    0x308: "src_alpha_saturate",
    0x8001: "constant_color",
    0x8002: "one_minus_constant_color",
    0x8003: "constant_alpha",
    0x8004: "one_minus_constant_alpha",
}
BLEND_EQUATIONS = {
    0x8006: "add",
    0x8007: "min",
    0x8008: "max",
    0x800A: "subtract",
    0x800B: "reverse_subtract",
}
POLYGON_MODES = {0x1B00: "point", 0x1B01: "line", 0x1B02: "fill"}
FOG_MODES = {0x0800: "exp", 0x0801: "exp2", 0x2601: "linear"}
ENV_MODES = {
    0x2100: "modulate",
    0x2101: "decal",
    0x0BE2: "blend",
    0x1E01: "replace",
    0x0104: "add",
    0x8570: "combine",
}
COMBINE_FUNCS = {
    0x1E01: "replace",
    0x2100: "modulate",
    0x0104: "add",
    0x8574: "add_signed",
    0x8575: "interpolate",
    0x84E7: "subtract",
    0x86AE: "dot3_rgb",
    0x86AF: "dot3_rgba",
}
COMBINE_SOURCES = {
    0x1702: "texture",
    0x8576: "constant",
    0x8577: "primary_color",
    0x8578: "previous",
    **{0x84C0 + i: f"texture{i}" for i in range(MAX_TEXTURE_UNITS)},
}
COMBINE_OPERANDS = {
    0x0300: "src_color",
    0x0301: "one_minus_src_color",
    0x0302: "src_alpha",
    0x0303: "one_minus_src_alpha",
}
# glTexEnv GL_COMBINE parameters: pname -> (scene key, table of values)
COMBINE_PARAMS = {
    0x8571: ("combine_rgb", COMBINE_FUNCS),
    0x8572: ("combine_alpha", COMBINE_FUNCS),
    **{0x8580 + i: (f"source{i}_rgb", COMBINE_SOURCES) for i in range(3)},
    **{0x8588 + i: (f"source{i}_alpha", COMBINE_SOURCES) for i in range(3)},
    **{0x8590 + i: (f"operand{i}_rgb", COMBINE_OPERANDS) for i in range(3)},
    **{0x8598 + i: (f"operand{i}_alpha", COMBINE_OPERANDS) for i in range(3)},
}
COMBINE_DEFAULTS = {
    "combine_rgb": "modulate",
    "combine_alpha": "modulate",
    "source0_rgb": "texture",
    "source1_rgb": "previous",
    "source2_rgb": "constant",
    "source0_alpha": "texture",
    "source1_alpha": "previous",
    "source2_alpha": "constant",
    "operand0_rgb": "src_color",
    "operand1_rgb": "src_color",
    "operand2_rgb": "src_alpha",
    "operand0_alpha": "src_alpha",
    "operand1_alpha": "src_alpha",
    "operand2_alpha": "src_alpha",
    "rgb_scale": 1.0,
    "alpha_scale": 1.0,
}
TEXGEN_MODES = {
    0x2400: "eye_linear",
    0x2401: "object_linear",
    0x2402: "sphere_map",
    0x8511: "normal_map",
    0x8512: "reflection_map",
}
TEXGEN_ALLOWED = (  # per coordinate s, t, r, q (GL_INVALID_ENUM otherwise)
    frozenset(TEXGEN_MODES.values()),
    frozenset(TEXGEN_MODES.values()),
    frozenset(TEXGEN_MODES.values()) - {"sphere_map"},
    frozenset(("eye_linear", "object_linear")),
)
TEXGEN_PLANES = (
    (1.0, 0.0, 0.0, 0.0),
    (0.0, 1.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0),
)
TEXTURE_2D, TEXTURE_CUBE_MAP = 0x0DE1, 0x8513
CUBE_FACE_TARGETS = tuple(range(0x8515, 0x851B))  # +X, -X, +Y, -Y, +Z, -Z
WRAPS = {
    0x2900: "clamp",
    0x2901: "repeat",
    0x812F: "clamp_to_edge",
    0x812D: "clamp_to_border",
    0x8370: "mirrored_repeat",
}
FILTERS = {
    0x2600: "nearest",
    0x2601: "linear",
    0x2700: "nearest_mipmap_nearest",
    0x2701: "linear_mipmap_nearest",
    0x2702: "nearest_mipmap_linear",
    0x2703: "linear_mipmap_linear",
}
BASE_FORMATS = {
    1: "luminance",
    2: "luminance_alpha",
    3: "rgb",
    4: "rgba",
    0x1906: "alpha",
    0x1907: "rgb",
    0x1908: "rgba",
    0x1909: "luminance",
    0x190A: "luminance_alpha",
    0x8049: "intensity",
    0x8051: "rgb",
    0x8058: "rgba",
    0x803C: "alpha",
    0x8040: "luminance",
    0x8045: "luminance_alpha",
    0x804B: "intensity",
}
PIXEL_FORMATS = {
    0x1906: "A",
    0x1907: "RGB",
    0x1908: "RGBA",
    0x1909: "L",
    0x190A: "LA",
    0x1903: "R",
    0x80E0: "BGR",
    0x80E1: "BGRA",
}
UNSIGNED_BYTE = 0x1401

# glEnable caps the scene format has, by name of the state they set
CAPS = {
    0x0B50: "lighting",
    0x0B60: "fog",
    0x0B57: "color_material",
    0x0BA1: "normalize",
    0x803A: "rescale_normal",
    0x0B44: "cull_face",
    0x0B71: "depth_test",
    0x0BE2: "blend",
    0x0BC0: "alpha_test",
    0x0B20: "line_smooth",
    0x8037: "polygon_offset_fill",
    0x2A02: "polygon_offset_line",
    0x2A01: "polygon_offset_point",
}
# caps that change nothing here: dither on an 8-bit buffer, multisample on a
# single-sampled surface, the point/line/polygon smooth hints' own states below
HARMLESS_CAPS = {0x0BD0: "GL_DITHER", 0x809D: "GL_MULTISAMPLE"}
# caps the port refuses while enabled at a draw, with the reason
REFUSED_CAPS = {
    0x0B90: ("GL_STENCIL_TEST", "stencil test is not reproduced"),
    0x0C11: ("GL_SCISSOR_TEST", "scissor test is not reproduced"),
    0x0BF2: ("GL_COLOR_LOGIC_OP", "logic ops are not reproduced"),
    0x0B24: ("GL_LINE_STIPPLE", "line stipple is not reproduced (the scene format refuses it)"),
    0x0B42: ("GL_POLYGON_STIPPLE", "polygon stipple is not reproduced"),
    0x0B10: ("GL_POINT_SMOOTH", "smooth points are not reproduced (the scene format refuses them)"),
    0x0B41: ("GL_POLYGON_SMOOTH", "smooth polygons are not reproduced"),
    0x0DE0: ("GL_TEXTURE_1D", "1D textures are not reproduced"),
    0x806F: ("GL_TEXTURE_3D", "3D textures are not reproduced"),
    0x809E: ("GL_SAMPLE_ALPHA_TO_COVERAGE", "alpha to coverage is not reproduced"),
    0x8458: ("GL_COLOR_SUM", "GL_COLOR_SUM with lighting off is not reproduced"),
    0x864F: ("GL_DEPTH_CLAMP", "depth clamping is not reproduced"),
    0x8620: ("GL_VERTEX_PROGRAM_ARB", "vertex programs are not reproduced"),
    0x8804: ("GL_FRAGMENT_PROGRAM_ARB", "fragment programs are not reproduced"),
    0x0D80: ("GL_AUTO_NORMAL", "evaluators are not reproduced"),
}
for _i in range(MAX_CLIP_PLANES, MAX_CLIP_PLANES + 8):
    REFUSED_CAPS.setdefault(
        0x3000 + _i,
        (f"GL_CLIP_PLANE{_i}", f"more than {MAX_CLIP_PLANES} clip planes are not reproduced"),
    )

# array kinds
VERTEX_ARRAY, NORMAL_ARRAY, COLOR_ARRAY, TEXCOORD_ARRAY = 0x8074, 0x8075, 0x8076, 0x8078
REFUSED_ARRAYS = {
    0x8077: "GL_INDEX_ARRAY",
    0x8079: "GL_EDGE_FLAG_ARRAY",
    0x8457: "GL_FOG_COORD_ARRAY",
    0x845E: "GL_SECONDARY_COLOR_ARRAY",
}
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 0x8892, 0x8893

TYPES = {  # struct code, size, normalize divisor rule
    0x1400: ("b", 1),
    0x1401: ("B", 1),
    0x1402: ("h", 2),
    0x1403: ("H", 2),
    0x1404: ("i", 4),
    0x1405: ("I", 4),
    0x1406: ("f", 4),
    0x140A: ("d", 8),
}

# glPushAttrib groups
CURRENT_BIT, POINT_BIT, LINE_BIT, POLYGON_BIT = 0x1, 0x2, 0x4, 0x8
LIGHTING_BIT, FOG_BIT, DEPTH_BUFFER_BIT, VIEWPORT_BIT = 0x40, 0x80, 0x100, 0x800
TRANSFORM_BIT, ENABLE_BIT, COLOR_BUFFER_BIT, TEXTURE_BIT = 0x1000, 0x2000, 0x4000, 0x40000
STENCIL_BIT, SCISSOR_BIT = 0x400, 0x80000
CLEAR_COLOR, CLEAR_DEPTH, CLEAR_STENCIL, CLEAR_ACCUM = 0x4000, 0x100, 0x400, 0x200


def enum_name(value: int) -> str:
    """A readable name for the GL enums the port speaks of (hex otherwise)."""
    for table in (PRIMITIVE_NAMES,):
        if value in table:
            return table[value]
    if value in REFUSED_CAPS:
        return REFUSED_CAPS[value][0]
    if 0x4000 <= value < 0x4008:
        return f"GL_LIGHT{value - 0x4000}"
    if 0x3000 <= value < 0x3006:
        return f"GL_CLIP_PLANE{value - 0x3000}"
    names = {
        0x0B50: "GL_LIGHTING",
        0x0B60: "GL_FOG",
        0x0B57: "GL_COLOR_MATERIAL",
        0x0BA1: "GL_NORMALIZE",
        0x803A: "GL_RESCALE_NORMAL",
        0x0B44: "GL_CULL_FACE",
        0x0B71: "GL_DEPTH_TEST",
        0x0BE2: "GL_BLEND",
        0x0BC0: "GL_ALPHA_TEST",
        0x0DE1: "GL_TEXTURE_2D",
        0x8513: "GL_TEXTURE_CUBE_MAP",
        0x0C60: "GL_TEXTURE_GEN_S",
        0x0C61: "GL_TEXTURE_GEN_T",
        0x0C62: "GL_TEXTURE_GEN_R",
        0x0C63: "GL_TEXTURE_GEN_Q",
        0x8570: "GL_COMBINE",
        0x2500: "GL_TEXTURE_GEN_MODE",
        0x2501: "GL_OBJECT_PLANE",
        0x2502: "GL_EYE_PLANE",
        0x2000: "GL_S",
        0x2001: "GL_T",
        0x2002: "GL_R",
        0x2003: "GL_Q",
        0x0B20: "GL_LINE_SMOOTH",
        0x0BD0: "GL_DITHER",
        0x8037: "GL_POLYGON_OFFSET_FILL",
        0x2A02: "GL_POLYGON_OFFSET_LINE",
        0x2A01: "GL_POLYGON_OFFSET_POINT",
        0x809D: "GL_MULTISAMPLE",
        0x1D00: "GL_FLAT",
        0x1D01: "GL_SMOOTH",
        0x2300: "GL_TEXTURE_ENV",
        0x2200: "GL_TEXTURE_ENV_MODE",
        0x0DE1 + 0: "GL_TEXTURE_2D",
        0x1700: "GL_MODELVIEW",
        0x1701: "GL_PROJECTION",
        0x1702: "GL_TEXTURE",
        0x0404: "GL_FRONT",
        0x0405: "GL_BACK",
        0x0408: "GL_FRONT_AND_BACK",
        0x1203: "GL_POSITION",
        0x1602: "GL_AMBIENT_AND_DIFFUSE",
        0x1200: "GL_AMBIENT",
        0x1201: "GL_DIFFUSE",
        0x1202: "GL_SPECULAR",
        0x1600: "GL_EMISSION",
        0x1601: "GL_SHININESS",
        0x1401: "GL_UNSIGNED_BYTE",
        0x1406: "GL_FLOAT",
        0x1908: "GL_RGBA",
        0x1907: "GL_RGB",
    }
    names.update(REFUSED_ARRAYS)
    return names.get(value, f"0x{value:04X}")


def call_text(call: Call) -> str:
    """``glEnable(GL_STENCIL_TEST)``: the call as a person reads it (enums named
    where the argument is one, blobs by their size)."""
    parts = []
    for key, value in call.args:
        if isinstance(value, bytes):
            parts.append(f"blob({len(value)})")
        elif isinstance(value, int) and call.name == "glClear" and key == "mask":
            bits = (
                (0x4000, "GL_COLOR_BUFFER_BIT"),
                (0x100, "GL_DEPTH_BUFFER_BIT"),
                (0x400, "GL_STENCIL_BUFFER_BIT"),
                (0x200, "GL_ACCUM_BUFFER_BIT"),
            )
            parts.append(" | ".join(n for b, n in bits if value & b) or "0")
        elif isinstance(value, int) and key in _ENUM_ARGS:
            parts.append(enum_name(value))
        elif isinstance(value, float):
            parts.append(f"{value:.7g}")
        elif isinstance(value, tuple) and len(value) <= 16:
            parts.append(
                "{" + ", ".join(f"{v:.7g}" if isinstance(v, float) else str(v) for v in value) + "}"
            )
        else:
            parts.append(str(value))
    return f"{call.name}({', '.join(parts)})"


_ENUM_ARGS = {
    "cap",
    "mode",
    "target",
    "pname",
    "light",
    "face",
    "array",
    "func",
    "sfactor",
    "dfactor",
    "type",
    "format",
    "internalformat",
    "plane",
    "texture",
    "coord",
}


@dataclass(frozen=True)
class Unsupported:
    """State a draw of the frame uses that the scene format cannot say."""

    call: int
    text: str
    reason: str

    def message(self) -> str:
        return f"call {self.call} {self.text}: {self.reason}"

    def as_dict(self) -> dict[str, object]:
        return {"call": self.call, "gl_call": self.text, "reason": self.reason}


# ------------------------------------------------ float32 matrices (as Mesa's m_matrix.c)

F = np.float32


def identity() -> np.ndarray:
    return np.eye(4, dtype=F)


def mat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b in float32, each element summed left to right as Mesa's matmul4."""
    a = np.asarray(a, F)
    b = np.asarray(b, F)
    out = np.empty((4, 4), F)
    for i in range(4):
        for j in range(4):
            s = F(a[i, 0] * b[0, j])
            s = F(s + F(a[i, 1] * b[1, j]))
            s = F(s + F(a[i, 2] * b[2, j]))
            out[i, j] = F(s + F(a[i, 3] * b[3, j]))
    return out


def from_gl(m: Iterable[float]) -> np.ndarray:
    """A row-major matrix from GL's column-major 16 values (as float32)."""
    return np.array([F(v) for v in m], F).reshape(4, 4).T.copy()


def translate(m: np.ndarray, x: float, y: float, z: float) -> np.ndarray:
    x, y, z = F(x), F(y), F(z)
    out = m.copy()
    for i in range(4):  # column 3 += m0*x + m1*y + m2*z, in that order
        s = F(F(F(m[i, 0] * x) + F(m[i, 1] * y)) + F(m[i, 2] * z))
        out[i, 3] = F(s + m[i, 3])
    return out


def scale(m: np.ndarray, x: float, y: float, z: float) -> np.ndarray:
    out = m.copy()
    out[:, 0] = m[:, 0] * F(x)
    out[:, 1] = m[:, 1] * F(y)
    out[:, 2] = m[:, 2] * F(z)
    return out


def rotation(angle: float, x: float, y: float, z: float) -> np.ndarray | None:
    """The rotation matrix of _math_matrix_rotate (None: an axis too short)."""
    angle, x, y, z = F(angle), F(x), F(y), F(z)
    s = F(math.sin(float(angle) * math.pi / 180.0))
    c = F(math.cos(float(angle) * math.pi / 180.0))
    m = identity()
    optimized = False
    if x == 0.0:
        if y == 0.0:
            if z != 0.0:
                optimized = True
                if z < 0.0:
                    s = -s
                m[0, 0] = c
                m[1, 1] = c
                m[0, 1] = -s
                m[1, 0] = s
        elif z == 0.0:
            optimized = True
            if y < 0.0:
                s = -s
            m[0, 0] = c
            m[2, 2] = c
            m[0, 2] = s
            m[2, 0] = -s
    elif y == 0.0 and z == 0.0:
        optimized = True
        if x < 0.0:
            s = -s
        m[1, 1] = c
        m[2, 2] = c
        m[1, 2] = -s
        m[2, 1] = s
    if not optimized:
        mag = F(math.sqrt(float(F(F(F(x * x) + F(y * y)) + F(z * z)))))
        if mag <= F(1.0e-4):
            return None
        x, y, z = F(x / mag), F(y / mag), F(z / mag)
        xx, yy, zz = F(x * x), F(y * y), F(z * z)
        xy, yz, zx = F(x * y), F(y * z), F(z * x)
        xs, ys, zs = F(x * s), F(y * s), F(z * s)
        one_c = F(F(1.0) - c)
        m[0, 0] = F(one_c * xx) + c
        m[0, 1] = F(one_c * xy) - zs
        m[0, 2] = F(one_c * zx) + ys
        m[1, 0] = F(one_c * xy) + zs
        m[1, 1] = F(one_c * yy) + c
        m[1, 2] = F(one_c * yz) - xs
        m[2, 0] = F(one_c * zx) - ys
        m[2, 1] = F(one_c * yz) + xs
        m[2, 2] = F(one_c * zz) + c
    return m


def frustum(left: float, right: float, bottom: float, top: float, near: float, far: float):
    left, right, bottom, top, near, far = (F(v) for v in (left, right, bottom, top, near, far))
    m = np.zeros((4, 4), F)
    m[0, 0] = F(F(F(2.0) * near) / F(right - left))
    m[1, 1] = F(F(F(2.0) * near) / F(top - bottom))
    m[0, 2] = F(F(right + left) / F(right - left))
    m[1, 2] = F(F(top + bottom) / F(top - bottom))
    m[2, 2] = F(-F(far + near) / F(far - near))
    m[2, 3] = F(-F(F(F(2.0) * far) * near) / F(far - near))
    m[3, 2] = F(-1.0)
    return m


def ortho(left: float, right: float, bottom: float, top: float, near: float, far: float):
    left, right, bottom, top, near, far = (F(v) for v in (left, right, bottom, top, near, far))
    m = identity()
    m[0, 0] = F(F(2.0) / F(right - left))
    m[0, 3] = F(-F(right + left) / F(right - left))
    m[1, 1] = F(F(2.0) / F(top - bottom))
    m[1, 3] = F(-F(top + bottom) / F(top - bottom))
    m[2, 2] = F(F(-2.0) / F(far - near))
    m[2, 3] = F(-F(far + near) / F(far - near))
    return m


def transform_point(m: np.ndarray, p: Iterable[float]) -> tuple[float, ...]:
    """m @ p in float32, summed as Mesa's TRANSFORM_POINT."""
    p = [F(v) for v in p]
    return tuple(
        float(
            F(F(F(F(m[i, 0] * p[0]) + F(m[i, 1] * p[1])) + F(m[i, 2] * p[2])) + F(m[i, 3] * p[3]))
        )
        for i in range(4)
    )


def transform_direction(m: np.ndarray, d: Iterable[float]) -> tuple[float, ...]:
    """The upper-left 3x3 of m times d in float32 (Mesa's TRANSFORM_DIRECTION)."""
    d = [F(v) for v in d]
    return tuple(
        float(F(F(F(m[i, 0] * d[0]) + F(m[i, 1] * d[1])) + F(m[i, 2] * d[2]))) for i in range(3)
    )


def key_of(m: np.ndarray) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(m, F).ravel())


# ---------------------------------------------------------------- state records


@dataclass(frozen=True)
class LightState:
    ambient: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)
    diffuse: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)
    specular: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)
    position: tuple[float, ...] = (0.0, 0.0, 1.0, 0.0)  # eye space
    spot_direction: tuple[float, ...] = (0.0, 0.0, -1.0)  # eye space
    spot_exponent: float = 0.0
    spot_cutoff: float = 180.0
    constant_attenuation: float = 1.0
    linear_attenuation: float = 0.0
    quadratic_attenuation: float = 0.0
    enabled: bool = False


LIGHT0_STATE = LightState(diffuse=(1.0, 1.0, 1.0, 1.0), specular=(1.0, 1.0, 1.0, 1.0))


@dataclass(frozen=True)
class MaterialState:
    emission: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)
    ambient: tuple[float, ...] = (0.2, 0.2, 0.2, 1.0)
    diffuse: tuple[float, ...] = (0.8, 0.8, 0.8, 1.0)
    specular: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)
    shininess: float = 0.0


MATERIAL_COLORS = ("emission", "ambient", "diffuse", "specular")


def lit_faces(two_side: bool) -> tuple[int, ...]:
    """The faces whose materials lighting uses: the front alone, unless two-sided
    lighting (section 2.14.1)."""
    return (0, 1) if two_side else (0,)


def materials_vary(materials: list[tuple[MaterialState, MaterialState]], two_side: bool) -> bool:
    """Whether the materials in force at the vertices differ on a face lighting uses."""
    faces = lit_faces(two_side)
    return any(m[k] != materials[0][k] for m in materials for k in faces)


def material_as_colors(
    materials: list[tuple[MaterialState, MaterialState]], two_side: bool
) -> tuple[str, list[tuple[float, ...]]] | None:
    """Where the materials in force at the vertices differ, on the faces lighting
    uses, only in what one glColorMaterial mode tracks (ambient and diffuse equal
    and changing together: "ambient_and_diffuse"; one color alone: its name), and
    on both faces alike where both are lit (the scene's color_material sets both),
    each tracked color in [0, 1] (a mesh's float colors): (the mode, the tracked
    color at each vertex). None where they differ otherwise (or not at all)."""
    faces = lit_faces(two_side)
    first = materials[0]
    varying = [
        n
        for n in MATERIAL_COLORS
        if any(getattr(m[k], n) != getattr(first[k], n) for m in materials for k in faces)
    ]
    if not varying or any(m[k].shininess != first[k].shininess for m in materials for k in faces):
        return None
    if len(faces) == 2 and any(
        getattr(m[0], n) != getattr(m[1], n) for m in materials for n in varying
    ):
        return None
    if varying == ["ambient", "diffuse"]:
        if any(m[0].ambient != m[0].diffuse for m in materials):
            return None
        mode = "ambient_and_diffuse"
    elif len(varying) == 1:
        mode = varying[0]
    else:
        return None
    key = "diffuse" if mode == "ambient_and_diffuse" else mode
    colors = [tuple(getattr(m[0], key)) for m in materials]
    if any(not 0.0 <= v <= 1.0 for c in colors for v in c):
        return None
    return mode, colors


@dataclass(frozen=True)
class TextureObject:
    """A texture object's levels (level -> (width, height, base format, RGBA8
    rows bottom first as bytes)) and parameters."""

    name: int
    levels: tuple[tuple[int, tuple[int, int, str, bytes]], ...] = ()
    params: tuple[tuple[str, Any], ...] = ()
    version: int = 0
    target: str = "2d"  # "2d" or "cube", as first bound
    # a cube map's images: ((face 0..5, level), (width, height, base format, rows))
    faces: tuple[tuple[tuple[int, int], tuple[int, int, str, bytes]], ...] = ()

    def param(self, key: str, default: Any) -> Any:
        return dict(self.params).get(key, default)

    def level_map(self) -> dict[int, tuple[int, int, str, bytes]]:
        return dict(self.levels)

    def face_map(self) -> dict[tuple[int, int], tuple[int, int, str, bytes]]:
        return dict(self.faces)

    @property
    def has_images(self) -> bool:
        return bool(self.faces if self.target == "cube" else self.levels)


@dataclass(frozen=True)
class UnitState:
    """What a draw sees of one texture unit: its texture (None when GL_TEXTURE_2D
    is off or nothing is bound), environment and matrix."""

    texture: TextureObject | None
    env: tuple[tuple[str, Any], ...]
    matrix: tuple[float, ...]
    # per coordinate s, t, r, q: (mode or "none", object plane, eye plane in eye space)
    texgen: tuple[tuple[str, tuple[float, ...], tuple[float, ...]], ...] = ()


@dataclass(frozen=True)
class DrawState:
    """Everything a draw's pixels depend on, but its vertices. Draws with equal
    states (and the same kind of primitive) merge into one object."""

    modelview: tuple[float, ...]
    projection: tuple[float, ...]
    viewport: tuple[int, int, int, int]
    lighting: bool
    lights: tuple[tuple[int, LightState], ...]
    light_model: tuple[tuple[str, Any], ...]
    front: MaterialState
    back: MaterialState
    color_material: str | None
    flat: bool
    fog: tuple[tuple[str, Any], ...] | None
    normalize: str
    cull: str
    front_face: str
    fragment: tuple[tuple[str, Any], ...]
    raster: tuple[tuple[str, Any], ...]
    clip_planes: tuple[tuple[int, tuple[float, ...]], ...]
    units: tuple[UnitState | None, ...]


@dataclass
class Vertex:
    position: tuple[float, ...]
    normal: tuple[float, ...]
    color: tuple[float, ...]
    texcoords: tuple[tuple[float, ...], ...]
    materials: tuple[MaterialState, MaterialState]


@dataclass
class Draw:
    """One draw of the frame: its calls, state, kind ("triangles", "lines" or
    "points") and its vertices, each element the vertex indices of one
    triangle (provoking vertex last), segment or point."""

    calls: list[int]
    state: DrawState
    kind: str
    vertices: list[Vertex]
    elements: list[tuple[int, ...]]
    unsupported: list[Unsupported] = field(default_factory=list)
    view: tuple[float, ...] | None = None
    # glMaterial between its vertices that per-vertex colors under one
    # color_material mode carry: the refusal the scene writer makes where the
    # merged object's vertices cannot be carried so
    material_change: Unsupported | None = None


@dataclass
class Frame:
    """What the state machine found in the chosen frame."""

    draws: list[Draw]
    background: tuple[float, ...]
    size: tuple[int, int]
    unsupported: list[Unsupported]
    first_call: int
    swap_call: int
    light_calls: dict[int, int] = field(default_factory=dict)


# ---------------------------------------------------------------- the machine

_DEFAULT_ENV = (("mode", "modulate"), ("color", (0.0, 0.0, 0.0, 0.0)))

# every attribute-stack field with the glPushAttrib groups that save it
FIELD_GROUPS: dict[str, int] = {
    "color": CURRENT_BIT,
    "normal": CURRENT_BIT,
    "texcoords": CURRENT_BIT,
    "lights": LIGHTING_BIT,
    "front": LIGHTING_BIT,
    "back": LIGHTING_BIT,
    "light_model": LIGHTING_BIT,
    "color_material_mode": LIGHTING_BIT,
    "flat": LIGHTING_BIT,
    "light_enables": LIGHTING_BIT | ENABLE_BIT,
    "fog": FOG_BIT,
    "depth_func": DEPTH_BUFFER_BIT,
    "depth_mask": DEPTH_BUFFER_BIT,
    "blend_func": COLOR_BUFFER_BIT,
    "blend_eq": COLOR_BUFFER_BIT,
    "blend_color": COLOR_BUFFER_BIT,
    "alpha_func": COLOR_BUFFER_BIT,
    "color_mask": COLOR_BUFFER_BIT,
    "clear_color": COLOR_BUFFER_BIT,
    "cull_mode": POLYGON_BIT,
    "front_face": POLYGON_BIT,
    "polygon_mode": POLYGON_BIT,
    "polygon_offset": POLYGON_BIT,
    "line_width": LINE_BIT,
    "point_size": POINT_BIT,
    "viewport": VIEWPORT_BIT,
    "depth_range": VIEWPORT_BIT,
    "clip_equations": TRANSFORM_BIT,
    "matrix_mode": TRANSFORM_BIT,
    "units": TEXTURE_BIT,
    "active_unit": TEXTURE_BIT,
    "unit_enables": TEXTURE_BIT | ENABLE_BIT,
    "cube_enables": TEXTURE_BIT | ENABLE_BIT,
    "texgen_enables": TEXTURE_BIT | ENABLE_BIT,
    "texgen": TEXTURE_BIT,
    "caps": ENABLE_BIT,
    "clip_enables": TRANSFORM_BIT | ENABLE_BIT,
    "refused_caps": ENABLE_BIT,
    "refused_state": 0,
}
CAP_GROUPS = {
    "lighting": LIGHTING_BIT,
    "color_material": LIGHTING_BIT,
    "fog": FOG_BIT,
    "depth_test": DEPTH_BUFFER_BIT,
    "blend": COLOR_BUFFER_BIT,
    "alpha_test": COLOR_BUFFER_BIT,
    "cull_face": POLYGON_BIT,
    "polygon_offset_fill": POLYGON_BIT,
    "polygon_offset_line": POLYGON_BIT,
    "polygon_offset_point": POLYGON_BIT,
    "line_smooth": LINE_BIT,
    "normalize": TRANSFORM_BIT,
    "rescale_normal": TRANSFORM_BIT,
}


class LegacyState:
    """Executes calls (:meth:`execute`) and records the draws made while
    ``recording`` is on."""

    def __init__(self, size: tuple[int, int]) -> None:
        self.size = size
        self.s: dict[str, Any] = {
            "color": (1.0, 1.0, 1.0, 1.0),
            "normal": (0.0, 0.0, 1.0),
            "texcoords": tuple((0.0, 0.0, 0.0, 1.0) for _ in range(MAX_UNITS)),
            "lights": tuple(LIGHT0_STATE if i == 0 else LightState() for i in range(MAX_LIGHTS)),
            "light_enables": frozenset(),
            "front": MaterialState(),
            "back": MaterialState(),
            "light_model": (
                ("ambient", (0.2, 0.2, 0.2, 1.0)),
                ("local_viewer", False),
                ("two_side", False),
                ("color_control", "single_color"),
            ),
            "color_material_mode": (FRONT_AND_BACK, "ambient_and_diffuse"),
            "flat": False,
            "fog": (
                ("mode", "exp"),
                ("color", (0.0, 0.0, 0.0, 0.0)),
                ("density", 1.0),
                ("start", 0.0),
                ("end", 1.0),
            ),
            "depth_func": "less",
            "depth_mask": True,
            "blend_func": ("one", "zero", "one", "zero"),
            "blend_eq": ("add", "add"),
            "blend_color": (0.0, 0.0, 0.0, 0.0),
            "alpha_func": ("always", 0.0),
            "color_mask": (True, True, True, True),
            "clear_color": (0.0, 0.0, 0.0, 0.0),
            "cull_mode": "back",
            "front_face": "ccw",
            "polygon_mode": ("fill", "fill"),
            "polygon_offset": (0.0, 0.0),
            "line_width": 1.0,
            "point_size": 1.0,
            "viewport": (0, 0, size[0], size[1]),
            "depth_range": (0.0, 1.0),
            "clip_equations": tuple((0.0, 0.0, 0.0, 0.0) for _ in range(MAX_CLIP_PLANES)),
            "clip_enables": frozenset(),
            "matrix_mode": MODELVIEW,
            "units": tuple(_DEFAULT_ENV for _ in range(MAX_UNITS)),
            "active_unit": 0,
            "unit_enables": frozenset(),
            "cube_enables": frozenset(),
            "texgen_enables": frozenset(),  # (unit, coordinate 0..3)
            "texgen": tuple(
                tuple(("eye_linear", TEXGEN_PLANES[c], TEXGEN_PLANES[c]) for c in range(4))
                for _ in range(MAX_UNITS)
            ),
            "caps": frozenset({"dither"}),
            "refused_caps": {},  # cap -> Unsupported; replaced, never mutated
            "refused_state": {},  # what -> Unsupported (non-default state refused)
        }
        self.bindings = [0] * MAX_UNITS  # GL_TEXTURE_BINDING_2D per unit (TEXTURE_BIT too)
        self.cube_bindings = [0] * MAX_UNITS  # GL_TEXTURE_BINDING_CUBE_MAP per unit
        self.attrib_stack: list[tuple[dict[str, Any], list[int]]] = []
        self.matrices: dict[Any, list[np.ndarray]] = {
            MODELVIEW: [identity()],
            PROJECTION: [identity()],
        }
        for u in range(MAX_UNITS):
            self.matrices[(TEXTURE, u)] = [identity()]
        self.textures: dict[int, TextureObject] = {}
        self.buffers: dict[int, bytes] = {}
        self.bound_buffer = {ARRAY_BUFFER: 0, ELEMENT_ARRAY_BUFFER: 0}
        self.arrays: dict[Any, dict[str, Any]] = {}
        self.array_enables: set[Any] = set()
        self.client_unit = 0
        self.unpack: dict[int, int] = {0x0CF5: 4}
        self.lists: dict[int, list[Any]] = {}
        self.compiling: tuple[int, bool] | None = None
        self.compiled: list[Any] = []
        self.list_base = 0
        self.begin: tuple[int, int] | None = None  # (mode, call)
        self.begin_vertices: list[Vertex] = []
        self.begin_state: DrawState | None = None
        self.recording = False
        self.draws: list[Draw] = []
        self.frame_unsupported: list[Unsupported] = []
        self.background: tuple[float, ...] | None = None
        self.call: Call | None = None
        self.light_calls: dict[int, int] = {}
        self.depth = 0
        self.material_call: Call | None = None
        self.material_change: Unsupported | None = None
        self.depth_uncleared: Call | None = None

    # -------------------------------------------------------- helpers

    def _refuse(self, reason: str, call: Call | None = None) -> None:
        """Something of the frame the port cannot say (while recording)."""
        c = call or self.call
        if self.recording and c is not None:
            self.frame_unsupported.append(Unsupported(c.number, call_text(c), reason))

    def _refuse_state(self, what: str, reason: str | None) -> None:
        """Non-default state that makes every following draw unsupported (None
        clears it)."""
        d = dict(self.s["refused_state"])
        if reason is None:
            d.pop(what, None)
        else:
            assert self.call is not None
            d[what] = Unsupported(self.call.number, call_text(self.call), reason)
        self.s["refused_state"] = d

    def _mode_stack(self) -> list[np.ndarray]:
        mode = self.s["matrix_mode"]
        if mode == TEXTURE:
            return self.matrices[(TEXTURE, self.s["active_unit"])]
        return self.matrices[mode]

    def _set_top(self, m: np.ndarray) -> None:
        self._mode_stack()[-1] = np.asarray(m, F)

    def _top(self) -> np.ndarray:
        return self._mode_stack()[-1]

    @property
    def modelview(self) -> np.ndarray:
        return self.matrices[MODELVIEW][-1]

    # -------------------------------------------------------- execution

    def execute(self, call: Call) -> None:
        """Execute one call (or compile it into the display list being built)."""
        if (
            self.compiling is not None
            and call.name not in _NOT_COMPILED
            and not call.name.startswith(_NOT_COMPILED_PREFIX)
        ):
            if call.name == "glEndList":
                self._end_list(call)
                return
            self.compiled.append(self._compiled_form(call))
            if not self.compiling[1]:
                return
        self._run(call)

    def _run(self, call: Call) -> None:
        self.call = call
        handler = _HANDLERS.get(call.name)
        if handler is not None:
            handler(self, call)
            return
        if call.name.startswith(("egl", "glX", "wgl")) or call.name in _HARMLESS:
            return
        if call.name.startswith("glGet") or call.name.startswith("glIs"):
            return
        if call.name.startswith(
            ("glVertex", "glNormal", "glColor", "glTexCoord", "glMultiTexCoord")
        ):
            self._attribute(call)
            return
        self._refuse_state(
            f"call:{call.name}", f"{call.name} is not understood by the port (not reproduced)"
        )

    def _compiled_form(self, call: Call) -> Any:
        """A call as a display list keeps it: array draws are resolved now, with
        the arrays in force at glNewList time (GL dereferences them then)."""
        if call.name in ("glDrawArrays", "glDrawElements", "glDrawRangeElements"):
            mode, indices = self._array_indices(call)
            verts = [self._array_vertex(i) for i in indices]
            return ("resolved", call, mode, verts)
        return call

    # --------------------------------------------- display lists

    def _new_list(self, call: Call) -> None:
        if self.begin is not None:
            return
        self.compiling = (int(call["list"]), int(call["mode"]) == 0x1301)
        self.compiled = []

    def _end_list(self, call: Call) -> None:
        assert self.compiling is not None
        self.lists[self.compiling[0]] = self.compiled
        self.compiling = None
        self.compiled = []

    def _call_list(self, number: int) -> None:
        body = self.lists.get(number)
        if body is None:
            return
        if self.depth >= MAX_LIST_NESTING:
            return
        self.depth += 1
        outer = self.call
        try:
            for item in body:
                if isinstance(item, tuple) and item[0] == "resolved":
                    _, c, mode, verts = item
                    self.call = c
                    self._primitive(mode, verts, [c.number])
                else:
                    self._run(item)
        finally:
            self.depth -= 1
            self.call = outer

    def _call_lists(self, call: Call) -> None:
        n = int(call["n"])
        kind = int(call["type"])
        data = call["lists"]
        codes = {
            0x1400: "b",
            0x1401: "B",
            0x1402: "h",
            0x1403: "H",
            0x1404: "i",
            0x1405: "I",
            0x1406: "f",
        }
        if isinstance(data, tuple):
            values = list(data)[:n]
        elif isinstance(data, bytes) and kind in codes:
            size = struct.calcsize(codes[kind])
            values = [v[0] for v in struct.iter_unpack("<" + codes[kind], data[: n * size])]
        else:
            self._refuse("glCallLists with this list type is not understood by the port")
            return
        for v in values:
            self._call_list(self.list_base + int(v))

    # --------------------------------------------- immediate mode

    def _current_vertex(self, position: tuple[float, ...]) -> Vertex:
        return Vertex(
            position,
            self.s["normal"],
            self.s["color"],
            self.s["texcoords"],
            (self.s["front"], self.s["back"]),
        )

    def _attribute(self, call: Call) -> None:
        m = _ATTRIBUTE.match(call.name)
        if m is None:
            self._refuse_state(f"call:{call.name}", f"{call.name} is not understood by the port")
            return
        what, count, kind = m.group(1), int(m.group(2)), m.group(3)
        values = list(call.values)
        unit = 0
        if what == "MultiTexCoord":
            unit = int(values[0]) - TEXTURE0
            values = values[1:]
        if len(values) == 1 and isinstance(values[0], tuple):
            values = list(values[0])
        values = values[:count]
        normalized = what in ("Color", "Normal")
        floats = [_convert(v, kind, normalized=normalized) for v in values]
        if what == "Vertex":
            self._vertex(tuple((floats + [0.0, 0.0, 0.0, 1.0][len(floats) :])[:4]))
        elif what == "Normal":
            self.s["normal"] = tuple(floats[:3])
        elif what == "Color":
            self.s["color"] = tuple(floats[:4]) if len(floats) >= 4 else (*floats[:3], 1.0)
            self._color_material_update()
        else:
            tc = (floats + [0.0, 0.0, 0.0, 1.0][len(floats) :])[:4]
            units = list(self.s["texcoords"])
            if 0 <= unit < MAX_UNITS:
                units[unit] = tuple(tc)
            self.s["texcoords"] = tuple(units)

    def _vertex(self, position: tuple[float, ...]) -> None:
        if self.begin is None:
            return  # a vertex outside glBegin/glEnd: undefined, nothing drawn
        self.begin_vertices.append(self._current_vertex(position))

    def _color_material_update(self) -> None:
        if "color_material" not in self.s["caps"]:
            return
        face, mode = self.s["color_material_mode"]
        names = ("ambient", "diffuse") if mode == "ambient_and_diffuse" else (mode,)
        color = self.s["color"]
        for side in ("front", "back"):
            if face == FRONT_AND_BACK or (face == FRONT) == (side == "front"):
                self.s[side] = replace(self.s[side], **{n: color for n in names})

    def _untracked(self, materials: tuple[MaterialState, ...]) -> tuple[MaterialState, ...]:
        """A vertex's materials less what glColorMaterial tracks while it is enabled:
        those follow the vertex's current color, which the scene's per-vertex colors
        carry (color_material), so they may differ between the vertices."""
        if "color_material" not in self.s["caps"]:
            return materials
        face, mode = self.s["color_material_mode"]
        names = ("ambient", "diffuse") if mode == "ambient_and_diffuse" else (mode,)
        blank = dict.fromkeys(names, ())
        return tuple(
            replace(m, **blank) if face == FRONT_AND_BACK or (face == FRONT) == (k == 0) else m
            for k, m in enumerate(materials)
        )

    def _begin(self, call: Call) -> None:
        self.begin = (int(call["mode"]), call.number)
        self.begin_vertices = []
        self.material_call = None

    def _end(self, call: Call) -> None:
        if self.begin is None:
            return
        mode, first = self.begin
        self.begin = None
        self._primitive(mode, self.begin_vertices, [first, call.number])
        self.begin_vertices = []

    # --------------------------------------------- arrays

    def _pointer(self, call: Call, kind: Any) -> None:
        size = int(call.arg("size", 3 if kind == NORMAL_ARRAY else 0))
        if call.name == "glNormalPointer":
            size = 3
        self.arrays[kind] = {
            "size": size,
            "type": int(call["type"]),
            "stride": int(call["stride"]),
            "pointer": call["pointer"],
            "buffer": self.bound_buffer[ARRAY_BUFFER],
            "call": call,
        }

    def _array_key(self, call: Call) -> Any:
        a = int(call["array"])
        return (TEXCOORD_ARRAY, self.client_unit) if a == TEXCOORD_ARRAY else a

    def _array_data(self, kind: Any) -> tuple[bytes, int] | None:
        a = self.arrays.get(kind)
        if a is None:
            return None
        ptr = a["pointer"]
        if isinstance(ptr, bytes):
            return ptr, 0
        offset = int(getattr(ptr, "address", ptr) or 0)
        data = self.buffers.get(a["buffer"])
        if data is None:
            return None
        return data, offset

    def _read(self, kind: Any, index: int) -> list[float] | None:
        a = self.arrays.get(kind)
        found = self._array_data(kind)
        if a is None or found is None:
            return None
        data, offset = found
        code, width = TYPES.get(a["type"], ("f", 4))
        size = a["size"]
        stride = a["stride"] or width * size
        start = offset + index * stride
        raw = data[start : start + width * size]
        if len(raw) < width * size:
            return None
        values = struct.unpack("<" + code * size, raw)
        normalized = kind in (NORMAL_ARRAY, COLOR_ARRAY)
        return [_convert(v, _KIND_OF_CODE[code], normalized=normalized) for v in values]

    def _array_vertex(self, index: int) -> Vertex:
        pos = self._read(VERTEX_ARRAY, index) if VERTEX_ARRAY in self.array_enables else None
        if pos is None:
            pos = [0.0, 0.0, 0.0, 1.0]
        pos = (pos + [0.0, 0.0, 0.0, 1.0][len(pos) :])[:4]
        normal = self.s["normal"]
        if NORMAL_ARRAY in self.array_enables:
            n = self._read(NORMAL_ARRAY, index)
            if n is not None:
                normal = tuple(n[:3])
        color = self.s["color"]
        if COLOR_ARRAY in self.array_enables:
            c = self._read(COLOR_ARRAY, index)
            if c is not None:
                color = tuple(c) if len(c) == 4 else (*c[:3], 1.0)
        tcs = list(self.s["texcoords"])
        for u in range(MAX_UNITS):
            if (TEXCOORD_ARRAY, u) in self.array_enables:
                t = self._read((TEXCOORD_ARRAY, u), index)
                if t is not None:
                    tc = (list(t) + [0.0, 0.0, 0.0, 1.0][len(t) :])[:4]
                    if len(t) < 4:
                        tc[3] = 1.0
                    tcs[u] = tuple(tc)
        return Vertex(tuple(pos), normal, color, tuple(tcs), (self.s["front"], self.s["back"]))

    def _array_indices(self, call: Call) -> tuple[int, list[int]]:
        mode = int(call["mode"])
        for kind, name in REFUSED_ARRAYS.items():
            if kind in self.array_enables:
                self._refuse(f"{name} is not reproduced")
        if call.name == "glDrawArrays":
            first, count = int(call["first"]), int(call["count"])
            return mode, list(range(first, first + count))
        count = int(call["count"])
        kind = int(call["type"])
        code, width = {0x1401: ("B", 1), 0x1403: ("H", 2), 0x1405: ("I", 4)}.get(kind, ("I", 4))
        idx = call["indices"]
        if isinstance(idx, bytes):
            data = idx
        else:
            offset = int(getattr(idx, "address", idx) or 0)
            buf = self.buffers.get(self.bound_buffer[ELEMENT_ARRAY_BUFFER], b"")
            data = buf[offset:]
        data = data[: count * width]
        return mode, [v[0] for v in struct.iter_unpack("<" + code, data)]

    def _draw_arrays(self, call: Call) -> None:
        mode, indices = self._array_indices(call)
        if self.recording:
            verts = [self._array_vertex(i) for i in indices]
            self._primitive(mode, verts, [call.number])

    # --------------------------------------------- primitives

    def _primitive(self, mode: int, verts: list[Vertex], calls: list[int]) -> None:
        """Split a primitive as Mesa does and record it with the state in force."""
        if not self.recording or not verts:
            return
        kind, elements = split(mode, len(verts), self.s["flat"] or self.depth > 0)
        if not elements:
            return
        state = self._draw_state()
        if state.lighting:  # the material of the draw is its first vertex's
            state = replace(state, front=verts[0].materials[0], back=verts[0].materials[1])
        self.material_change = None
        draw = Draw(
            calls,
            state,
            kind,
            verts,
            elements,
            self._draw_refusals(mode, verts, kind),
            key_of(self.matrices[MODELVIEW][0]),
            self.material_change,
        )
        self.draws.append(draw)

    def _draw_refusals(self, mode: int, verts: list[Vertex], kind: str) -> list[Unsupported]:
        out: list[Unsupported] = list(self.s["refused_caps"].values())
        out += list(self.s["refused_state"].values())
        c = self.call
        assert c is not None
        here = (c.number, call_text(c))
        if self.s["viewport"] != (0, 0, *self.size):
            out.append(
                Unsupported(
                    *here,
                    f"the viewport {self.s['viewport']} is not the whole "
                    f"surface {self.size}: a scene draws into its whole image",
                )
            )
        if self.depth_uncleared is not None and "depth_test" in self.s["caps"]:
            u = self.depth_uncleared
            out.append(
                Unsupported(
                    u.number,
                    call_text(u),
                    "the depth test on a depth buffer this frame did not clear is not reproduced",
                )
            )
        if self.s["depth_range"] != (0.0, 1.0):
            out.append(Unsupported(*here, "glDepthRange other than [0, 1] is not reproduced"))
        if any(v.position[3] != 1.0 for v in verts):
            out.append(
                Unsupported(
                    *here, "vertices with w != 1 are not reproduced (mesh files hold x, y, z)"
                )
            )
        untracked = [self._untracked(v.materials) for v in verts]
        if "lighting" in self.s["caps"] and any(m != untracked[0] for m in untracked):
            c = self.material_call or c
            refusal = Unsupported(
                c.number,
                call_text(c),
                "glMaterial between the vertices of "
                "one primitive is not reproduced exactly: an object has one "
                "material (--allow-unsupported carries the changing colors "
                "as 8-bit color-material colors)",
            )
            two_side = dict(self.s["light_model"])["two_side"]
            materials = [v.materials for v in verts]
            if "color_material" in self.s["caps"]:
                out.append(refusal)
            elif not materials_vary(materials, two_side):
                pass  # the faces that change are not lit
            elif material_as_colors(materials, two_side) is not None:
                self.material_change = refusal  # carried as vertex colors + color_material
            else:
                out.append(refusal)
        if kind == "triangles" and mode in (QUADS, QUAD_STRIP, POLYGON):
            if self.s["polygon_mode"] != ("fill", "fill"):
                out.append(
                    Unsupported(
                        *here,
                        f"{PRIMITIVE_NAMES[mode]} in polygon mode "
                        "line or point is not reproduced (the inner edges' "
                        "flags are not carried)",
                    )
                )
        return out

    def _draw_state(self) -> DrawState:
        s = self.s
        caps = s["caps"]
        lighting = "lighting" in caps
        mv = self.modelview
        units = []
        for u in range(MAX_UNITS):
            tex = None
            if u in s["cube_enables"]:  # GL_TEXTURE_CUBE_MAP takes precedence (3.8.15)
                name = self.cube_bindings[u]
                tex = self.textures.get(name) or TextureObject(name, target="cube")
            elif u in s["unit_enables"]:
                tex = self.textures.get(self.bindings[u]) or TextureObject(self.bindings[u])
            if tex is None:
                units.append(None)
                continue
            texgen = tuple(
                (mode, obj, eye) if (u, c) in s["texgen_enables"] else ("none", (), ())
                for c, (mode, obj, eye) in enumerate(s["texgen"][u])
            )
            units.append(
                UnitState(tex, s["units"][u], key_of(self.matrices[(TEXTURE, u)][-1]), texgen)
            )
        while units and units[-1] is None:
            units.pop()
        cull = "none"
        if "cull_face" in caps:
            cull = {"back": "back", "front": "front", "front_and_back": "front_and_back"}[
                s["cull_mode"]
            ]
        fragment = (
            ("alpha_test", "alpha_test" in caps),
            ("alpha_func", s["alpha_func"] if "alpha_test" in caps else ("always", 0.0)),
            ("depth_test", "depth_test" in caps),
            ("depth_func", s["depth_func"]),
            ("depth_mask", s["depth_mask"]),
            ("blend", "blend" in caps),
            ("blend_func", s["blend_func"] if "blend" in caps else None),
            ("blend_eq", s["blend_eq"] if "blend" in caps else None),
            ("blend_color", s["blend_color"] if "blend" in caps else None),
            ("color_mask", s["color_mask"]),
        )
        raster = (
            ("line_width", s["line_width"]),
            ("line_smooth", "line_smooth" in caps),
            ("point_size", s["point_size"]),
            ("polygon_mode", s["polygon_mode"]),
            ("polygon_offset", s["polygon_offset"]),
            (
                "offset_enables",
                tuple(
                    c in caps
                    for c in ("polygon_offset_fill", "polygon_offset_line", "polygon_offset_point")
                ),
            ),
        )
        normalize = "none"
        if "normalize" in caps:
            normalize = "normalize"
        elif "rescale_normal" in caps:
            normalize = "rescale"
        cm = None
        if lighting and "color_material" in caps:
            face, mode = s["color_material_mode"]
            cm = mode if face == FRONT_AND_BACK else f"{mode}@{face}"
        return DrawState(
            modelview=key_of(mv),
            projection=key_of(self.matrices[PROJECTION][-1]),
            viewport=s["viewport"],
            lighting=lighting,
            lights=tuple((i, s["lights"][i]) for i in sorted(s["light_enables"]))
            if lighting
            else (),
            light_model=s["light_model"] if lighting else (),
            front=s["front"] if lighting else MaterialState(),
            back=s["back"] if lighting else MaterialState(),
            color_material=cm,
            flat=s["flat"],
            fog=s["fog"] if "fog" in caps else None,
            normalize=normalize if lighting else "none",
            cull=cull,
            front_face=s["front_face"],
            fragment=fragment,
            raster=raster,
            clip_planes=tuple((i, s["clip_equations"][i]) for i in sorted(s["clip_enables"])),
            units=tuple(units),
        )

    # --------------------------------------------- state calls

    def _enable(self, call: Call, on: bool) -> None:
        cap = int(call["cap"])
        s = self.s
        if cap in CAPS:
            name = CAPS[cap]
            caps = set(s["caps"])
            (caps.add if on else caps.discard)(name)
            s["caps"] = frozenset(caps)
            if name == "color_material" and on:
                self._color_material_update()
        elif LIGHT0 <= cap < LIGHT0 + MAX_LIGHTS:
            e = set(s["light_enables"])
            (e.add if on else e.discard)(cap - LIGHT0)
            s["light_enables"] = frozenset(e)
        elif CLIP_PLANE0 <= cap < CLIP_PLANE0 + MAX_CLIP_PLANES:
            e = set(s["clip_enables"])
            (e.add if on else e.discard)(cap - CLIP_PLANE0)
            s["clip_enables"] = frozenset(e)
        elif cap in (TEXTURE_2D, TEXTURE_CUBE_MAP):
            field = "unit_enables" if cap == TEXTURE_2D else "cube_enables"
            e = set(s[field])
            (e.add if on else e.discard)(s["active_unit"])
            s[field] = frozenset(e)
        elif 0x0C60 <= cap <= 0x0C63:
            e = set(s["texgen_enables"])
            (e.add if on else e.discard)((s["active_unit"], cap - 0x0C60))
            s["texgen_enables"] = frozenset(e)
        elif cap in HARMLESS_CAPS:
            pass
        else:
            refused = dict(s["refused_caps"])
            key = (cap, s["active_unit"]) if cap in (0x0DE0, 0x806F) else cap
            if on:
                reason = REFUSED_CAPS.get(cap, (None, f"{enum_name(cap)} is not reproduced"))[1]
                refused[key] = Unsupported(call.number, call_text(call), reason)
            else:
                refused.pop(key, None)
            s["refused_caps"] = refused

    def _client_state(self, call: Call, on: bool) -> None:
        key = self._array_key(call)
        (self.array_enables.add if on else self.array_enables.discard)(key)

    def _matrix_mode(self, call: Call) -> None:
        self.s["matrix_mode"] = int(call["mode"])

    def _load_identity(self, call: Call) -> None:
        self._set_top(identity())

    def _load_matrix(self, call: Call) -> None:
        self._set_top(from_gl(call["m"]))

    def _mult_matrix(self, call: Call) -> None:
        self._set_top(mat_mul(self._top(), from_gl(call["m"])))

    def _translate(self, call: Call) -> None:
        self._set_top(translate(self._top(), call["x"], call["y"], call["z"]))

    def _scale(self, call: Call) -> None:
        self._set_top(scale(self._top(), call["x"], call["y"], call["z"]))

    def _rotate(self, call: Call) -> None:
        r = rotation(call["angle"], call["x"], call["y"], call["z"])
        if r is not None:
            self._set_top(mat_mul(self._top(), r))

    def _frustum(self, call: Call) -> None:
        m = frustum(*(call[k] for k in ("left", "right", "bottom", "top", "zNear", "zFar")))
        self._set_top(mat_mul(self._top(), m))

    def _ortho(self, call: Call) -> None:
        m = ortho(*(call[k] for k in ("left", "right", "bottom", "top", "zNear", "zFar")))
        self._set_top(mat_mul(self._top(), m))

    def _push_matrix(self, call: Call) -> None:
        st = self._mode_stack()
        st.append(st[-1].copy())

    def _pop_matrix(self, call: Call) -> None:
        st = self._mode_stack()
        if len(st) > 1:
            st.pop()

    def _push_attrib(self, call: Call) -> None:
        mask = int(call["mask"])
        saved = {}
        for k, groups in FIELD_GROUPS.items():
            if groups & mask:
                saved[k] = self.s[k]
        if mask & ENABLE_BIT:
            saved["caps"] = self.s["caps"]
        elif mask:
            # a group's own enables are saved with it (GL 2.1 table 6.x)
            saved["caps"] = ("partial", mask, self.s["caps"])
        self.attrib_stack.append(
            (
                saved,
                [list(self.bindings), list(self.cube_bindings)] if mask & TEXTURE_BIT else [],
            )
        )

    def _pop_attrib(self, call: Call) -> None:
        if not self.attrib_stack:
            return
        saved, bindings = self.attrib_stack.pop()
        caps = saved.pop("caps", None)
        self.s.update(saved)
        if isinstance(caps, frozenset):
            self.s["caps"] = caps
        elif isinstance(caps, tuple):
            _, mask, old = caps
            current = set(self.s["caps"])
            for name, group in CAP_GROUPS.items():
                if group & mask:
                    (current.add if name in old else current.discard)(name)
            self.s["caps"] = frozenset(current)
        if bindings:
            self.bindings, self.cube_bindings = bindings

    def _light(self, call: Call) -> None:
        i = int(call["light"]) - LIGHT0
        if not 0 <= i < MAX_LIGHTS:
            return
        pname = int(call["pname"])
        key = LIGHT_PARAMS.get(pname)
        if key is None:
            return
        params = _params(call)
        vals = [_to_float(v, call.name) for v in params]
        if key == "position":
            value: Any = transform_point(self.modelview, vals[:4])
        elif key == "spot_direction":
            value = transform_direction(self.modelview, vals[:3])
        elif key in ("ambient", "diffuse", "specular"):
            value = tuple(vals[:4])
        else:
            value = vals[0]
        lights = list(self.s["lights"])
        lights[i] = replace(lights[i], **{key: value})
        self.s["lights"] = tuple(lights)
        if key == "position":
            self.light_calls[i] = call.number

    def _material(self, call: Call) -> None:
        if self.begin is not None and self.begin_vertices and self.material_call is None:
            self.material_call = call
        face = int(call["face"])
        names = MATERIAL_PARAMS.get(int(call["pname"]))
        if names is None:
            return
        params = _params(call)
        vals = [_to_float(v, call.name) for v in params]
        value: Any = vals[0] if names == ("shininess",) else tuple(vals[:4])
        for side in ("front", "back"):
            if face == FRONT_AND_BACK or (face == FRONT) == (side == "front"):
                self.s[side] = replace(self.s[side], **{n: value for n in names})

    def _light_model(self, call: Call) -> None:
        pname = int(call["pname"])
        params = _params(call)
        vals = [_to_float(v, call.name) for v in params]
        lm = dict(self.s["light_model"])
        if pname == 0x0B53:
            lm["ambient"] = tuple(vals[:4])
        elif pname == 0x0B51:
            lm["local_viewer"] = vals[0] != 0.0
        elif pname == 0x0B52:
            lm["two_side"] = vals[0] != 0.0
        elif pname == 0x81F8:
            lm["color_control"] = (
                "separate_specular_color" if int(params[0]) == 0x81FA else "single_color"
            )
        self.s["light_model"] = tuple(lm.items())

    def _color_material(self, call: Call) -> None:
        mode = COLOR_MATERIAL_MODES.get(int(call["mode"]), "ambient_and_diffuse")
        self.s["color_material_mode"] = (int(call["face"]), mode)
        self._color_material_update()

    def _fog(self, call: Call) -> None:
        pname = int(call["pname"])
        params = _params(call)
        fog = dict(self.s["fog"])
        if pname == 0x0B65:
            fog["mode"] = FOG_MODES.get(int(params[0]), "exp")
        elif pname == 0x0B62:
            fog["density"] = _to_float(params[0], call.name)
        elif pname == 0x0B63:
            fog["start"] = _to_float(params[0], call.name)
        elif pname == 0x0B64:
            fog["end"] = _to_float(params[0], call.name)
        elif pname == 0x0B66:
            fog["color"] = tuple(min(1.0, max(0.0, _to_float(v, call.name))) for v in params[:4])
        elif pname == 0x8450:  # GL_FOG_COORD_SRC
            self._refuse_state(
                "fog_coord",
                None if int(params[0]) == 0x8452 else "fog coordinates are not reproduced",
            )
        self.s["fog"] = tuple(fog.items())

    def _tex_env(self, call: Call) -> None:
        target = int(call["target"])
        pname = int(call["pname"])
        params = _params(call)
        if target == 0x8500 and pname == 0x8501:  # GL_TEXTURE_FILTER_CONTROL, LOD bias
            self._set_env("lod_bias", _to_float(params[0], call.name))
            return
        if target != 0x2300:
            self._refuse_state(f"texenv:{target}", "this glTexEnv target is not reproduced")
            return
        if pname == 0x2200:
            mode = ENV_MODES.get(int(params[0]))
            if mode is None:
                self._refuse_state(
                    f"envmode:{self.s['active_unit']}",
                    "this texture environment mode is not reproduced by the port",
                )
                return
            self._refuse_state(f"envmode:{self.s['active_unit']}", None)
            self._set_env("mode", mode)
        elif pname == 0x2201:
            self._set_env(
                "color", tuple(min(1.0, max(0.0, _to_float(v, call.name))) for v in params[:4])
            )
        elif pname in COMBINE_PARAMS:
            key, table = COMBINE_PARAMS[pname]
            value = table.get(int(params[0]))
            if value is None or (key == "combine_alpha" and value.startswith("dot3")):
                return  # GL_INVALID_ENUM: nothing changes
            self._set_env(key, value)
        elif pname in (0x8573, 0x0D1C):  # GL_RGB_SCALE, GL_ALPHA_SCALE
            scale = _to_float(params[0], call.name)
            if scale in (1.0, 2.0, 4.0):  # others: GL_INVALID_VALUE, nothing changes
                self._set_env("rgb_scale" if pname == 0x8573 else "alpha_scale", scale)
        else:
            self._refuse_state(
                f"texenv:{pname}",
                f"glTexEnv {enum_name(pname)} is not reproduced by the port",
            )

    def _set_env(self, key: str, value: Any) -> None:
        u = self.s["active_unit"]
        units = list(self.s["units"])
        env = dict(units[u])
        env[key] = value
        units[u] = tuple(env.items())
        self.s["units"] = tuple(units)

    def _bind_texture(self, call: Call) -> None:
        target = int(call["target"])
        name = int(call["texture"])
        if target == TEXTURE_CUBE_MAP:
            self.cube_bindings[self.s["active_unit"]] = name
            if name and name not in self.textures:
                self.textures[name] = TextureObject(name, target="cube")
            return
        if target != TEXTURE_2D:
            self._refuse_state(
                "bind_target",
                "textures other than GL_TEXTURE_2D and GL_TEXTURE_CUBE_MAP are not reproduced",
            )
            return
        self.bindings[self.s["active_unit"]] = name

    def _texture(self, target: int = TEXTURE_2D) -> TextureObject:
        """The texture object bound to ``target`` (GL_TEXTURE_2D, GL_TEXTURE_CUBE_MAP
        or a cube face) on the active unit."""
        u = self.s["active_unit"]
        if target == TEXTURE_CUBE_MAP or target in CUBE_FACE_TARGETS:
            name = self.cube_bindings[u]
            return self.textures.get(name) or TextureObject(name, target="cube")
        name = self.bindings[u]
        return self.textures.get(name) or TextureObject(name)

    def _tex_gen(self, call: Call) -> None:
        c = int(call["coord"]) - 0x2000
        if not 0 <= c < 4:
            return
        pname = int(call["pname"])
        params = _params(call)
        u = self.s["active_unit"]
        mode, obj, eye = self.s["texgen"][u][c]
        if pname == 0x2500:
            m = TEXGEN_MODES.get(int(params[0]))
            if m is None or m not in TEXGEN_ALLOWED[c]:
                return  # GL_INVALID_ENUM: nothing changes
            mode = m
        elif pname == 0x2501:
            obj = tuple(_to_float(v, call.name) for v in params[:4])
        elif pname == 0x2502:
            # GL carries the eye plane into eye space by the inverse modelview now
            eq = np.array([float(F(v)) for v in params[:4]], np.float64)
            inv = np.linalg.inv(self.modelview.astype(np.float64))
            eye = tuple(float(F(v)) for v in eq @ inv)
        else:
            return
        units = list(self.s["texgen"])
        coords = list(units[u])
        coords[c] = (mode, obj, eye)
        units[u] = tuple(coords)
        self.s["texgen"] = tuple(units)

    def _generate_mipmap(self, call: Call) -> None:
        target = int(call["target"])
        if target not in (TEXTURE_2D, TEXTURE_CUBE_MAP):
            return
        tex = self._texture(target)
        p = dict(tex.params)
        p["generated"] = True
        if tex.target == "cube":
            faces = {k: v for k, v in tex.faces if k[1] == 0}
            tex = replace(tex, faces=tuple(sorted(faces.items())))
        else:
            levels = {k: v for k, v in tex.levels if k == 0}
            tex = replace(tex, levels=tuple(sorted(levels.items())))
        self.textures[tex.name] = replace(
            tex, params=tuple(sorted(p.items())), version=tex.version + 1
        )

    def _tex_parameter(self, call: Call) -> None:
        target = int(call["target"])
        if target not in (TEXTURE_2D, TEXTURE_CUBE_MAP):
            return
        pname = int(call["pname"])
        params = _params(call)
        tex = self._texture(target)
        p = dict(tex.params)
        v0 = params[0]
        names = {
            0x2802: ("wrap_s", WRAPS),
            0x2803: ("wrap_t", WRAPS),
            0x8072: ("wrap_r", WRAPS),
            0x2800: ("mag_filter", FILTERS),
            0x2801: ("min_filter", FILTERS),
        }
        if pname in names:
            key, table = names[pname]
            p[key] = table.get(int(v0), "repeat")
        elif pname == 0x1004:
            p["border_color"] = tuple(_to_float(v, call.name) for v in params[:4])
        elif pname in (0x813A, 0x813B, 0x8501):
            p[{0x813A: "min_lod", 0x813B: "max_lod", 0x8501: "lod_bias"}[pname]] = _to_float(
                v0, call.name
            )
        elif pname in (0x813C, 0x813D):
            p["base_level" if pname == 0x813C else "max_level"] = int(v0)
        elif pname == 0x8191:
            p["generate_mipmap"] = bool(v0)
        elif pname == 0x8066:  # GL_TEXTURE_PRIORITY
            pass
        else:
            self._refuse_state(
                f"texparam:{pname}",
                f"glTexParameter {enum_name(pname)} is not reproduced by the port",
            )
        self.textures[tex.name] = replace(
            tex, params=tuple(sorted(p.items())), version=tex.version + 1
        )

    def _unpacked_rows(self, call: Call, width: int, height: int) -> bytes | None:
        """The texels of a glTexImage2D/glTexSubImage2D as RGBA8, bottom row first."""
        fmt = PIXEL_FORMATS.get(int(call["format"]))
        if fmt is None or int(call["type"]) != UNSIGNED_BYTE:
            self._refuse_state(
                f"teximage:{call.number}",
                "texture uploads other than "
                "GL_UNSIGNED_BYTE in RGB(A)/BGR(A)/LUMINANCE(_ALPHA)/ALPHA/RED "
                "are not reproduced by the port",
            )
            return None
        for pname in (0x0CF2, 0x0CF3, 0x0CF4, 0x0CF0):
            if self.unpack.get(pname, 0):
                self._refuse_state(
                    f"unpack:{pname}",
                    "GL_UNPACK_ROW_LENGTH/SKIP_*/SWAP_BYTES are not reproduced by the port",
                )
                return None
        pixels = call["pixels"]
        if not isinstance(pixels, bytes):
            if pixels in (None, 0) or not pixels:
                return bytes(width * height * 4)
            self._refuse_state(
                f"teximage:{call.number}",
                "texture uploads from a pixel buffer object are not reproduced by the port",
            )
            return None
        bpp = len(fmt.replace("BGR", "RGB"))
        align = self.unpack.get(0x0CF5, 4)
        row = width * bpp
        stride = -(-row // align) * align
        out = bytearray()
        for y in range(height):
            r = pixels[y * stride : y * stride + row]
            if len(r) < row:
                r = r + bytes(row - len(r))
            a = np.frombuffer(r, np.uint8).reshape(width, bpp)
            rgba = np.zeros((width, 4), np.uint8)
            rgba[:, 3] = 255
            if fmt == "RGB":
                rgba[:, :3] = a
            elif fmt == "RGBA":
                rgba[:] = a
            elif fmt == "BGR":
                rgba[:, :3] = a[:, ::-1]
            elif fmt == "BGRA":
                rgba[:, :3] = a[:, 2::-1]
                rgba[:, 3] = a[:, 3]
            elif fmt in ("L",):
                rgba[:, :3] = a[:, :1]
            elif fmt == "LA":
                rgba[:, :3] = a[:, :1]
                rgba[:, 3] = a[:, 1]
            elif fmt == "A":
                rgba[:, :3] = 0
                rgba[:, 3] = a[:, 0]
            elif fmt == "R":
                rgba[:, 0] = a[:, 0]
                rgba[:, 1:3] = 0
            out += rgba.tobytes()
        return bytes(out)

    def _tex_image(self, call: Call) -> None:
        if int(call["target"]) in (0x8063, 0x8064, 0x8070, 0x851B):  # proxy targets: queries
            return
        target = int(call["target"])
        if target != TEXTURE_2D and target not in CUBE_FACE_TARGETS:
            self._refuse_state(
                "teximage_target",
                "textures other than GL_TEXTURE_2D and GL_TEXTURE_CUBE_MAP are not reproduced",
            )
            return
        level, w, h = int(call["level"]), int(call["width"]), int(call["height"])
        if int(call["border"]) != 0:
            self._refuse_state(
                f"border:{self._texture().name}", "texture borders are not reproduced"
            )
        base = BASE_FORMATS.get(int(call["internalformat"]))
        if base is None:
            self._refuse_state(
                f"internalformat:{self._texture().name}",
                f"internal format {enum_name(int(call['internalformat']))} is not "
                "reproduced by the port",
            )
            base = "rgba"
        data = self._unpacked_rows(call, w, h)
        if data is None:
            return
        tex = self._texture(target)
        p = dict(tex.params)
        if p.get("generated") and not p.get("generate_mipmap"):
            p["generated"] = "stale"  # levels generated from an image since replaced
        if target in CUBE_FACE_TARGETS:
            faces = tex.face_map()
            faces[(target - CUBE_FACE_TARGETS[0], level)] = (w, h, base, data)
            tex = replace(tex, faces=tuple(sorted(faces.items())))
        else:
            levels = tex.level_map()
            levels[level] = (w, h, base, data)
            tex = replace(tex, levels=tuple(sorted(levels.items())))
        self.textures[tex.name] = replace(
            tex, params=tuple(sorted(p.items())), version=tex.version + 1
        )

    def _tex_sub_image(self, call: Call) -> None:
        target = int(call["target"])
        tex = self._texture(target)
        level = int(call["level"])
        cube = target in CUBE_FACE_TARGETS
        key: Any = (target - CUBE_FACE_TARGETS[0], level) if cube else level
        levels: dict[Any, Any] = tex.face_map() if cube else tex.level_map()
        if key not in levels:
            return
        w, h, base, data = levels[key]
        x, y = int(call["xoffset"]), int(call["yoffset"])
        sw, sh = int(call["width"]), int(call["height"])
        sub = self._unpacked_rows(call, sw, sh)
        if sub is None:
            return
        a = np.frombuffer(data, np.uint8).reshape(h, w, 4).copy()
        b = np.frombuffer(sub, np.uint8).reshape(sh, sw, 4)
        a[y : y + sh, x : x + sw] = b[: max(0, h - y), : max(0, w - x)]
        levels[key] = (w, h, base, a.tobytes())
        p = dict(tex.params)
        if p.get("generated") and not p.get("generate_mipmap"):
            p["generated"] = "stale"
        field = "faces" if cube else "levels"
        self.textures[tex.name] = replace(
            tex,
            **{field: tuple(sorted(levels.items()))},
            params=tuple(sorted(p.items())),
            version=tex.version + 1,
        )

    def _clear(self, call: Call) -> None:
        mask = int(call["mask"])
        if not self.recording:
            return
        if 0x0C11 in self.s["refused_caps"]:
            self._refuse("a glClear under the scissor test is not reproduced")
            return
        if mask & CLEAR_COLOR:
            # everything drawn before is gone: the frame starts here
            self.draws = []
            self.background = tuple(min(1.0, max(0.0, v)) for v in self.s["clear_color"])
            self.depth_uncleared = None if mask & CLEAR_DEPTH else call
            if self.s["color_mask"] != (True, True, True, True):
                self._refuse("glClear under a color mask is not reproduced")
        elif mask & CLEAR_DEPTH:
            self._refuse(
                "a glClear of the depth buffer alone is not reproduced: a scene starts from "
                "one clear of color and depth"
            )

    def _buffer_data(self, call: Call) -> None:
        target = int(call["target"])
        name = self.bound_buffer.get(target, 0)
        data = call["data"]
        size = int(call["size"])
        self.buffers[name] = data if isinstance(data, bytes) else bytes(size)

    def _buffer_sub_data(self, call: Call) -> None:
        target = int(call["target"])
        name = self.bound_buffer.get(target, 0)
        buf = bytearray(self.buffers.get(name, b""))
        off = int(call["offset"])
        data = call["data"]
        if isinstance(data, bytes):
            end = off + len(data)
            if len(buf) < end:
                buf += bytes(end - len(buf))
            buf[off:end] = data
        self.buffers[name] = bytes(buf)

    def _bind_buffer(self, call: Call) -> None:
        target = int(call["target"])
        if target in self.bound_buffer:
            self.bound_buffer[target] = int(call["buffer"])

    def _interleaved(self, call: Call) -> None:
        fmt = int(call["format"])
        layouts = {  # format: (tex size, color size, color type, normal, vertex size)
            0x2A20: (0, 0, None, False, 2),
            0x2A21: (0, 0, None, False, 3),
            0x2A22: (0, 4, 0x1401, False, 2),
            0x2A23: (0, 4, 0x1401, False, 3),
            0x2A24: (0, 3, 0x1406, False, 3),
            0x2A25: (0, 0, None, True, 3),
            0x2A26: (0, 4, 0x1406, True, 3),
            0x2A27: (2, 0, None, False, 3),
            0x2A28: (4, 0, None, False, 4),
            0x2A29: (2, 4, 0x1401, False, 3),
            0x2A2A: (2, 3, 0x1406, False, 3),
            0x2A2B: (2, 0, None, True, 3),
            0x2A2C: (2, 4, 0x1406, True, 3),
            0x2A2D: (4, 4, 0x1406, True, 4),
        }
        if fmt not in layouts:
            return
        tsize, csize, ctype, normal, vsize = layouts[fmt]
        ptr = call["pointer"]
        csz = csize * (1 if ctype == 0x1401 else 4)
        stride_all = tsize * 4 + csz + (12 if normal else 0) + vsize * 4
        stride = int(call["stride"]) or stride_all
        offset = 0
        tu = (TEXCOORD_ARRAY, self.client_unit)
        for key, size, typ, on in (
            (tu, tsize, 0x1406, tsize > 0),
            (COLOR_ARRAY, csize, ctype, csize > 0),
            (NORMAL_ARRAY, 3, 0x1406, normal),
            (VERTEX_ARRAY, vsize, 0x1406, True),
        ):
            if on:
                p = (
                    ptr[offset:]
                    if isinstance(ptr, bytes)
                    else int(getattr(ptr, "address", ptr) or 0) + offset
                )
                self.arrays[key] = {
                    "size": size,
                    "type": typ,
                    "stride": stride,
                    "pointer": p,
                    "buffer": self.bound_buffer[ARRAY_BUFFER],
                    "call": call,
                }
                self.array_enables.add(key)
                offset += size * (1 if typ == 0x1401 else 4)
            else:
                self.array_enables.discard(key)

    def _viewport(self, call: Call) -> None:
        self.s["viewport"] = (
            int(call["x"]),
            int(call["y"]),
            int(call["width"]),
            int(call["height"]),
        )

    def _clip_plane(self, call: Call) -> None:
        i = int(call["plane"]) - CLIP_PLANE0
        if not 0 <= i < MAX_CLIP_PLANES:
            return
        eq = np.array([float(v) for v in call["equation"]], np.float64)
        inv = np.linalg.inv(self.modelview.astype(np.float64))
        eye = tuple(float(F(v)) for v in eq @ inv)
        eqs = list(self.s["clip_equations"])
        eqs[i] = eye
        self.s["clip_equations"] = tuple(eqs)


def _one(name: str, convert: Any = float) -> Any:
    def handler(st: LegacyState, call: Call) -> None:
        st.s[name] = convert(call.values)

    return handler


def _params(call: Call) -> tuple[Any, ...]:
    """The values of a glFoo{f,i}v call's ``params`` array, or of a glFoo{f,i}
    call's one ``param``, as a tuple."""
    params = call.arg("params", None)
    if params is None:
        params = (call["param"],)
    return params if isinstance(params, tuple) else (params,)


def _to_float(v: Any, name: str) -> float:
    """A GL parameter as the float32 Mesa keeps (integer forms of glLight/glMaterial
    map colors from [-2^31, 2^31 - 1] to [-1, 1], positions stay as given)."""
    return float(F(v))


def _convert(v: Any, kind: str, *, normalized: bool) -> float:
    """A vertex attribute component as Mesa stores it (float32)."""
    if not normalized or kind in ("f", "d"):
        return float(F(v))
    v = int(v)
    if kind == "ub":
        return float(F(v) / F(255.0))
    if kind == "b":
        return float(F(F(F(2.0) * F(v) + F(1.0)) * F(1.0 / 255.0)))
    if kind == "us":
        return float(F(v) / F(65535.0))
    if kind == "s":
        return float(F(F(F(2.0) * F(v) + F(1.0)) * F(1.0 / 65535.0)))
    if kind == "ui":
        return float(F(float(v) / 4294967295.0))
    return float(F((2.0 * v + 1.0) / 4294967295.0))


_ATTRIBUTE = re.compile(
    r"gl(Vertex|Normal|Color|TexCoord|MultiTexCoord)([1-4])(ub|us|ui|b|s|i|f|d)v?(?:ARB)?$"
)

_KIND_OF_CODE = {"b": "b", "B": "ub", "h": "s", "H": "us", "i": "i", "I": "ui", "f": "f", "d": "d"}


def split(mode: int, n: int, flat: bool = False) -> tuple[str, list[tuple[int, ...]]]:
    """A primitive of ``n`` vertices as Mesa's llvmpipe draws it: ("triangles",
    [(a, b, c), ...]) with each triangle's provoking vertex last, ("lines",
    [(a, b), ...]) or ("points", [(a,), ...]); incomplete primitives dropped."""
    if mode == POINTS:
        return "points", [(i,) for i in range(n)]
    if mode == LINES:
        return "lines", [(i, i + 1) for i in range(0, n - 1, 2)]
    if mode == LINE_STRIP:
        return "lines", [(i, i + 1) for i in range(n - 1)] if n >= 2 else []
    if mode == LINE_LOOP:
        if n < 2:
            return "lines", []
        return "lines", [(i, i + 1) for i in range(n - 1)] + [(n - 1, 0)]
    if mode == TRIANGLES:
        return "triangles", [(i, i + 1, i + 2) for i in range(0, n - 2, 3)]
    if mode == TRIANGLE_STRIP:
        return "triangles", [
            (i + 1, i, i + 2) if i % 2 else (i, i + 1, i + 2) for i in range(n - 2)
        ]
    if mode == TRIANGLE_FAN:
        return "triangles", [(0, i + 1, i + 2) for i in range(n - 2)]
    if mode == QUADS:
        # measured against Mesa 22.3 llvmpipe: smooth quads are cut along (0, 2),
        # flat ones along (1, 3), so that vertex 3 provokes both halves
        pattern = ((0, 1, 3), (1, 2, 3)) if flat else ((0, 1, 2), (0, 2, 3))
        tris = []
        for i in range(0, n - 3, 4):
            tris += [tuple(i + k for k in t) for t in pattern]
        return "triangles", tris
    if mode == QUAD_STRIP:
        tris = []
        for i in range(0, n - 3, 2):
            tris += [(i + 2, i, i + 3), (i, i + 1, i + 3)]
        return "triangles", tris
    if mode == POLYGON:
        return "triangles", [(i + 1, i + 2, 0) for i in range(n - 2)] if n >= 3 else []
    return "points", []


_NOT_COMPILED = (
    frozenset(
        {
            "glNewList",
            "glGenLists",
            "glDeleteLists",
            "glIsList",
            "glFeedbackBuffer",
            "glSelectBuffer",
            "glRenderMode",
            "glClientActiveTexture",
            "glColorPointer",
            "glEdgeFlagPointer",
            "glIndexPointer",
            "glInterleavedArrays",
            "glNormalPointer",
            "glTexCoordPointer",
            "glVertexPointer",
            "glDisableClientState",
            "glEnableClientState",
            "glFlush",
            "glFinish",
            "glIsEnabled",
            "glPixelStorei",
            "glPixelStoref",
            "glReadPixels",
            "glGenTextures",
            "glDeleteTextures",
            "glIsTexture",
            "glGenBuffers",
            "glBindBuffer",
            "glBufferData",
            "glBufferSubData",
            "glDeleteBuffers",
            "glPushClientAttrib",
            "glPopClientAttrib",
            "glGetError",
        }
    )
    | frozenset()
)
_NOT_COMPILED_PREFIX = ("glGet", "egl", "glX")

_HARMLESS = frozenset(
    {
        "glFlush",
        "glFinish",
        "glHint",
        "glGenTextures",
        "glGenLists",
        "glDeleteLists",
        "glDeleteTextures",
        "glDeleteBuffers",
        "glReadPixels",
        "glReadBuffer",
        "glDrawBuffer",
        "glPixelStoref",
        "glGenBuffers",
        "glScissor",
        "glStencilFunc",
        "glStencilOp",
        "glStencilMask",
        "glClearStencil",
        "glClearDepth",
        "glLineStipple",
        "glPolygonStipple",
        "glPixelTransferf",
        "glPixelTransferi",
        "glPrioritizeTextures",
        "glClearAccum",
    }
)


def _pixel_store(st: LegacyState, call: Call) -> None:
    st.unpack[int(call["pname"])] = int(call["param"])


def _active_texture(st: LegacyState, call: Call) -> None:
    st.s["active_unit"] = int(call["texture"]) - TEXTURE0


def _client_active(st: LegacyState, call: Call) -> None:
    st.client_unit = int(call["texture"]) - TEXTURE0


def _depth_func(st: LegacyState, call: Call) -> None:
    st.s["depth_func"] = COMPARE.get(int(call["func"]), "less")


def _alpha_func(st: LegacyState, call: Call) -> None:
    st.s["alpha_func"] = (
        COMPARE.get(int(call["func"]), "always"),
        min(1.0, max(0.0, float(F(call["ref"])))),
    )


def _blend_func(st: LegacyState, call: Call) -> None:
    if call.name == "glBlendFuncSeparate":
        v = [BLEND_FACTORS.get(int(x), "one") for x in call.values]
        st.s["blend_func"] = (v[0], v[1], v[2], v[3])
    else:
        a, b = (BLEND_FACTORS.get(int(x), "one") for x in call.values)
        st.s["blend_func"] = (a, b, a, b)


def _blend_eq(st: LegacyState, call: Call) -> None:
    v = [BLEND_EQUATIONS.get(int(x), "add") for x in call.values]
    st.s["blend_eq"] = (v[0], v[-1])


def _cull_face(st: LegacyState, call: Call) -> None:
    st.s["cull_mode"] = {FRONT: "front", BACK: "back", FRONT_AND_BACK: "front_and_back"}.get(
        int(call["mode"]), "back"
    )
    if st.s["cull_mode"] == "front_and_back":
        st._refuse_state("cull_both", "glCullFace(GL_FRONT_AND_BACK) is not reproduced")
    else:
        st._refuse_state("cull_both", None)


def _polygon_mode(st: LegacyState, call: Call) -> None:
    face = int(call["face"])
    mode = POLYGON_MODES.get(int(call["mode"]), "fill")
    front, back = st.s["polygon_mode"]
    if face in (FRONT, FRONT_AND_BACK):
        front = mode
    if face in (BACK, FRONT_AND_BACK):
        back = mode
    st.s["polygon_mode"] = (front, back)


_HANDLERS: dict[str, Any] = {
    "glBegin": LegacyState._begin,
    "glEnd": LegacyState._end,
    "glEnable": lambda st, c: st._enable(c, True),
    "glDisable": lambda st, c: st._enable(c, False),
    "glEnableClientState": lambda st, c: st._client_state(c, True),
    "glDisableClientState": lambda st, c: st._client_state(c, False),
    "glMatrixMode": LegacyState._matrix_mode,
    "glLoadIdentity": LegacyState._load_identity,
    "glLoadMatrixf": LegacyState._load_matrix,
    "glLoadMatrixd": LegacyState._load_matrix,
    "glMultMatrixf": LegacyState._mult_matrix,
    "glMultMatrixd": LegacyState._mult_matrix,
    "glTranslatef": LegacyState._translate,
    "glTranslated": LegacyState._translate,
    "glScalef": LegacyState._scale,
    "glScaled": LegacyState._scale,
    "glRotatef": LegacyState._rotate,
    "glRotated": LegacyState._rotate,
    "glFrustum": LegacyState._frustum,
    "glOrtho": LegacyState._ortho,
    "glPushMatrix": LegacyState._push_matrix,
    "glPopMatrix": LegacyState._pop_matrix,
    "glPushAttrib": LegacyState._push_attrib,
    "glPopAttrib": LegacyState._pop_attrib,
    "glLightf": LegacyState._light,
    "glLighti": LegacyState._light,
    "glLightfv": LegacyState._light,
    "glLightiv": LegacyState._light,
    "glMaterialf": LegacyState._material,
    "glMateriali": LegacyState._material,
    "glMaterialfv": LegacyState._material,
    "glMaterialiv": LegacyState._material,
    "glLightModelf": LegacyState._light_model,
    "glLightModeli": LegacyState._light_model,
    "glLightModelfv": LegacyState._light_model,
    "glLightModeliv": LegacyState._light_model,
    "glColorMaterial": LegacyState._color_material,
    "glShadeModel": lambda st, c: st.s.__setitem__("flat", int(c["mode"]) == 0x1D00),
    "glFogf": LegacyState._fog,
    "glFogi": LegacyState._fog,
    "glFogfv": LegacyState._fog,
    "glFogiv": LegacyState._fog,
    "glFrontFace": lambda st, c: st.s.__setitem__(
        "front_face", "cw" if int(c["mode"]) == 0x900 else "ccw"
    ),
    "glCullFace": _cull_face,
    "glDepthFunc": _depth_func,
    "glDepthMask": lambda st, c: st.s.__setitem__("depth_mask", bool(c["flag"])),
    "glDepthRange": lambda st, c: st.s.__setitem__(
        "depth_range", (float(c.values[0]), float(c.values[1]))
    ),
    "glClearColor": lambda st, c: st.s.__setitem__(
        "clear_color", tuple(float(F(v)) for v in c.values)
    ),
    "glClear": LegacyState._clear,
    "glViewport": LegacyState._viewport,
    "glDrawArrays": LegacyState._draw_arrays,
    "glDrawElements": LegacyState._draw_arrays,
    "glDrawRangeElements": LegacyState._draw_arrays,
    "glVertexPointer": lambda st, c: st._pointer(c, VERTEX_ARRAY),
    "glNormalPointer": lambda st, c: st._pointer(c, NORMAL_ARRAY),
    "glColorPointer": lambda st, c: st._pointer(c, COLOR_ARRAY),
    "glTexCoordPointer": lambda st, c: st._pointer(c, (TEXCOORD_ARRAY, st.client_unit)),
    "glInterleavedArrays": LegacyState._interleaved,
    "glBindBuffer": LegacyState._bind_buffer,
    "glBufferData": LegacyState._buffer_data,
    "glBufferSubData": LegacyState._buffer_sub_data,
    "glNewList": LegacyState._new_list,
    "glCallList": lambda st, c: st._call_list(int(c["list"])),
    "glCallLists": LegacyState._call_lists,
    "glListBase": lambda st, c: setattr(st, "list_base", int(c["base"])),
    "glBindTexture": LegacyState._bind_texture,
    "glTexImage2D": LegacyState._tex_image,
    "glTexSubImage2D": LegacyState._tex_sub_image,
    "glTexParameteri": LegacyState._tex_parameter,
    "glTexParameterf": LegacyState._tex_parameter,
    "glTexParameteriv": LegacyState._tex_parameter,
    "glTexParameterfv": LegacyState._tex_parameter,
    "glTexGeni": LegacyState._tex_gen,
    "glTexGenf": LegacyState._tex_gen,
    "glTexGend": LegacyState._tex_gen,
    "glTexGeniv": LegacyState._tex_gen,
    "glTexGenfv": LegacyState._tex_gen,
    "glTexGendv": LegacyState._tex_gen,
    "glGenerateMipmap": LegacyState._generate_mipmap,
    "glGenerateMipmapEXT": LegacyState._generate_mipmap,
    "glTexEnvi": LegacyState._tex_env,
    "glTexEnvf": LegacyState._tex_env,
    "glTexEnviv": LegacyState._tex_env,
    "glTexEnvfv": LegacyState._tex_env,
    "glPixelStorei": _pixel_store,
    "glActiveTexture": _active_texture,
    "glActiveTextureARB": _active_texture,
    "glClientActiveTexture": _client_active,
    "glClientActiveTextureARB": _client_active,
    "glAlphaFunc": _alpha_func,
    "glBlendFunc": _blend_func,
    "glBlendFuncSeparate": _blend_func,
    "glBlendEquation": _blend_eq,
    "glBlendEquationSeparate": _blend_eq,
    "glBlendColor": lambda st, c: st.s.__setitem__(
        "blend_color", tuple(min(1.0, max(0.0, float(F(v)))) for v in c.values)
    ),
    "glColorMask": lambda st, c: st.s.__setitem__("color_mask", tuple(bool(v) for v in c.values)),
    "glPolygonMode": _polygon_mode,
    "glPolygonOffset": lambda st, c: st.s.__setitem__(
        "polygon_offset", (float(F(c["factor"])), float(F(c["units"])))
    ),
    "glLineWidth": lambda st, c: st.s.__setitem__("line_width", float(F(c["width"]))),
    "glPointSize": lambda st, c: st.s.__setitem__("point_size", float(F(c["size"]))),
    "glClipPlane": LegacyState._clip_plane,
}
for _name in (
    "glDrawPixels",
    "glBitmap",
    "glRasterPos2f",
    "glRasterPos2i",
    "glRasterPos3f",
    "glCopyPixels",
    "glAccum",
    "glRectf",
    "glRecti",
    "glRectd",
    "glEvalCoord1f",
    "glEvalCoord2f",
    "glEvalMesh1",
    "glEvalMesh2",
    "glCopyTexImage2D",
    "glCopyTexSubImage2D",
    "glUseProgram",
    "glLogicOp",
):
    _HANDLERS[_name] = lambda st, c: st._refuse(f"{c.name} is not reproduced by the port")
# glLogicOp alone changes nothing until GL_COLOR_LOGIC_OP is enabled
_HANDLERS["glLogicOp"] = lambda st, c: None


def run_frame(
    calls: Iterable[Call], first_call: int, swap_call: int, size: tuple[int, int]
) -> Frame:
    """Execute ``calls`` (the trace from its start up to ``swap_call``) and return
    the draws made from ``first_call`` (the call after the previous swap) on."""
    st = LegacyState(size)
    for call in calls:
        if call.number > swap_call:
            break
        if call.number >= first_call and not st.recording:
            st.recording = True
        if call.number == swap_call:
            break
        st.execute(call)
    unsupported = list(st.frame_unsupported)
    seen = {u.message() for u in unsupported}
    for d in st.draws:
        for u in d.unsupported:
            if u.message() not in seen:
                seen.add(u.message())
                unsupported.append(u)
    if st.background is None:
        unsupported.append(
            Unsupported(
                swap_call,
                "eglSwapBuffers()",
                "the frame has no glClear of color and depth: what the "
                "previous frame left would show",
            )
        )
    return Frame(
        st.draws,
        st.background or (0.0, 0.0, 0.0, 0.0),
        size,
        unsupported,
        first_call,
        swap_call,
        dict(st.light_calls),
    )
