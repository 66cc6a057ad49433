"""std140 layout and packing of the uniform blocks in ``shaders/blocks.glsl``.

The rules are those of OpenGL 4.5 section 7.6.2.2 ("Standard Uniform Block
Layout"): scalars align to 4 bytes, vec3 and vec4 to 16, an array element or a
structure to the alignment of a vec4, a column-major matN is an array of N
column vectors. The layouts below mirror the GLSL declarations member for
member; ``tests/test_std140.py`` compares every offset with the one GL reports.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..encoding import FACES, MAX_CLIP_PLANES, MAX_LIGHTS, MAX_TEXTURE_UNITS, TEXTURE_COORDS

# (size in bytes, base alignment, component count) of the basic types used here
_BASIC: dict[str, tuple[int, int, int]] = {
    "float": (4, 4, 1),
    "int": (4, 4, 1),
    "vec2": (8, 8, 2),
    "vec3": (12, 16, 3),
    "vec4": (16, 16, 4),
}


def _short(x: np.float32) -> float:
    """The shortest decimal that reads back as the float32 ``x``."""
    return float(str(np.float32(x)))


def _round_up(x: int, a: int) -> int:
    return (x + a - 1) // a * a


@dataclass(frozen=True)
class Struct:
    """A GLSL struct: an ordered list of (member name, type) pairs; a type is a
    basic type name, ``"mat4"``/``"mat3"``, a :class:`Struct` or an :class:`Array`."""

    name: str
    members: tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class Array:
    element: Any
    length: int


@dataclass(frozen=True)
class Member:
    """One leaf of a block, at its byte offset: ``path`` is the GLSL name as GL
    reports it (``u_light[3].position``)."""

    path: str
    offset: int
    kind: str


def _alignment(t: Any) -> int:
    if isinstance(t, str):
        if t in ("mat4", "mat3"):
            return 16
        return _BASIC[t][1]
    if isinstance(t, Array):
        return _round_up(_alignment(t.element), 16)
    return _round_up(max(_alignment(mt) for _, mt in t.members), 16)


def _size(t: Any) -> int:
    if isinstance(t, str):
        if t == "mat4":
            return 64
        if t == "mat3":
            return 48
        return _BASIC[t][0]
    if isinstance(t, Array):
        return _stride(t.element) * t.length
    end = 0
    for _, mt in t.members:
        end = _round_up(end, _alignment(mt)) + _size(mt)
    return _round_up(end, _alignment(t))


def _stride(t: Any) -> int:
    return _round_up(_size(t), 16)


def _leaves(t: Any, path: str, offset: int) -> list[Member]:
    if isinstance(t, str):
        return [Member(path, offset, t)]
    if isinstance(t, Array):
        s = _stride(t.element)
        out: list[Member] = []
        for i in range(t.length):
            out += _leaves(t.element, f"{path}[{i}]", offset + i * s)
        return out
    out = []
    off = offset
    for name, mt in t.members:
        off = _round_up(off, _alignment(mt))
        out += _leaves(mt, f"{path}.{name}" if path else name, off)
        off += _size(mt)
    return out


class BlockLayout:
    """The std140 layout of one uniform block, and its packer."""

    def __init__(self, name: str, members: Sequence[tuple[str, Any]]) -> None:
        self.name = name
        self._struct = Struct(name, tuple(members))
        self.members: tuple[Member, ...] = tuple(_leaves(self._struct, "", 0))
        self.size = _size(self._struct)
        self._by_path = {m.path: m for m in self.members}

    def offset(self, path: str) -> int:
        return self._by_path[path].offset

    def pack(self, values: Mapping[str, Any]) -> bytes:
        """Pack ``values``, a mapping from leaf path (``u_light[0].ambient``) to a
        value; a leaf left out is zero. Matrices are given row-major (numpy
        layout) and stored column-major as GLSL expects."""
        buf = np.zeros(self.size // 4, dtype=np.float32)
        ints = buf.view(np.int32)
        for path, value in values.items():
            m = self._by_path.get(path)
            if m is None:
                raise KeyError(f"{self.name} has no member {path}")
            i = m.offset // 4
            if m.kind == "int":
                ints[i] = int(value)
            elif m.kind == "float":
                buf[i] = value
            elif m.kind in ("mat4", "mat3"):
                n = 4 if m.kind == "mat4" else 3
                a = np.asarray(value, dtype=np.float32)[:n, :n]
                for c in range(n):  # column c at offset + 16 * c
                    buf[i + 4 * c : i + 4 * c + n] = a[:, c]
            else:
                n = _BASIC[m.kind][2]
                buf[i : i + n] = np.asarray(value, dtype=np.float32)[:n]
        return buf.tobytes()

    def unpack(self, data: bytes) -> dict[str, Any]:
        """The member values held in ``data``, by leaf path, the inverse of
        :meth:`pack`: floats and ints as numbers, vectors as lists, matrices as
        row-major nested lists; each float as the shortest decimal that reads
        back as the same float32."""
        if len(data) != self.size:
            raise ValueError(f"{self.name} is {self.size} bytes, got {len(data)}")
        buf = np.frombuffer(data, dtype=np.float32)
        ints = buf.view(np.int32)
        out: dict[str, Any] = {}
        for m in self.members:
            i = m.offset // 4
            if m.kind == "int":
                out[m.path] = int(ints[i])
            elif m.kind == "float":
                out[m.path] = _short(buf[i])
            elif m.kind in ("mat4", "mat3"):
                n = 4 if m.kind == "mat4" else 3
                rows = np.stack([buf[i + 4 * c : i + 4 * c + n] for c in range(n)], axis=1)
                out[m.path] = [[_short(x) for x in row] for row in rows]
            else:
                n = _BASIC[m.kind][2]
                out[m.path] = [_short(x) for x in buf[i : i + n]]
        return out


LIGHT_SOURCE = Struct(
    "LightSource",
    (
        ("ambient", "vec4"),
        ("diffuse", "vec4"),
        ("specular", "vec4"),
        ("position", "vec4"),
        ("half_vector", "vec4"),
        ("spot_direction", "vec4"),
        ("attenuation", "vec4"),
    ),
)

MATERIAL = Struct(
    "MaterialParams",
    (
        ("emission", "vec4"),
        ("ambient", "vec4"),
        ("diffuse", "vec4"),
        ("specular", "vec4"),
        ("shininess", "float"),
    ),
)


def lights_layout(max_lights: int = MAX_LIGHTS) -> BlockLayout:
    """The Lights block: one LightSource per light GL has."""
    return BlockLayout("Lights", [("u_light", Array(LIGHT_SOURCE, max_lights))])


def products_layout(max_lights: int = MAX_LIGHTS) -> BlockLayout:
    """The Products block: one vec4 of each kind per face and light."""
    n = len(FACES) * max_lights
    return BlockLayout(
        "Products",
        [(f"u_{kind}_product", Array("vec4", n)) for kind in ("ambient", "diffuse", "specular")],
    )


LIGHTS = lights_layout()
MATERIALS = BlockLayout("Materials", [(f"u_{face}", MATERIAL) for face in FACES])
PRODUCTS = products_layout()
LIGHT_MODEL = BlockLayout("LightModel", [("u_scene_ambient", "vec4")])
FOG = BlockLayout("FogParams", [("u_fog_color", "vec4"), ("u_fog", "vec4")])
TRANSFORM = BlockLayout(
    "Transform",
    [
        ("u_mvp", "mat4"),
        ("u_modelview", "mat4"),
        ("u_normal_matrix", "mat4"),
        ("u_color", "vec4"),
        ("u_normal_scale", "float"),
        ("u_alpha_ref", "float"),
    ],
)

CLIP_PLANES = BlockLayout("ClipPlanes", [("u_clip_plane", Array("vec4", MAX_CLIP_PLANES))])

TEXTURE_UNIT = Struct(
    "TextureUnit",
    (
        ("matrix", "mat4"),
        ("object_plane", Array("vec4", TEXTURE_COORDS)),
        ("eye_plane", Array("vec4", TEXTURE_COORDS)),
        ("env_color", "vec4"),
        ("lod", "vec4"),
    ),
)
TEXTURE_UNITS = BlockLayout("TextureUnits", [("u_unit", Array(TEXTURE_UNIT, MAX_TEXTURE_UNITS))])

BLOCKS: tuple[BlockLayout, ...] = (
    LIGHTS,
    MATERIALS,
    PRODUCTS,
    LIGHT_MODEL,
    FOG,
    TRANSFORM,
    CLIP_PLANES,
    TEXTURE_UNITS,
)
"""Every block of shaders/blocks.glsl, with the binding index its position gives."""

BINDING = {b.name: i for i, b in enumerate(BLOCKS)}
