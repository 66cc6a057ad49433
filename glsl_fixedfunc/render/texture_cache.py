"""The textures a renderer keeps on the GPU: uploaded once per image files and
modification times, bound to their texture units with each unit's wrap modes,
filters and level-of-detail limits (OpenGL 2.1 sections 3.8.1, 3.8.4,
3.8.7-3.8.11).

Texture parameters are set on the texture before a draw only when they differ
from what the texture has. moderngl wraps few of them (no GL_MIRRORED_REPEAT,
no border color, no level limits), so they are set with glTexParameter
directly, and explicit mip levels are uploaded with glTexImage2D per level as a
legacy program uploads them.

Two of GL's parameters have no equal in a core-profile context and are formed
from what it has, as Mesa's drivers form them:

- GL_CLAMP (section 3.8.7): under a linear filter the coordinate is clamped to
  [0, 1] in the shader (shader_key's ``clamp``) and the texture wraps with
  GL_CLAMP_TO_BORDER, so that the filter reads the border at the edges; under a
  nearest filter it is GL_CLAMP_TO_EDGE, which then gives the same texels.
- the level-of-detail bias is the lookup's ``bias`` argument in the shader.

A generated mip chain is made (glGenerateMipmap) from level 0 before the base and
maximum levels are set, the order the legacy oracle and the exported calls use.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import Any

import moderngl

from ..geometry.textures import UnitTexels
from ..gl.context import GLContext
from ..lru import LRU
from ..model.texturing import Texture
from ..shading.uniforms import clamped_color

TEXTURE_CACHE_SIZE = 32
"""How many textures a renderer keeps uploaded (least recently used dropped)."""

GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE_CUBE_MAP = 0x8513
GL_TARGETS = {"2d": GL_TEXTURE_2D, "cube": GL_TEXTURE_CUBE_MAP}
GL_TEXTURE_WRAP = (0x2802, 0x2803, 0x8072)  # GL_TEXTURE_WRAP_S, _T, _R
GL_TEXTURE_BORDER_COLOR = 0x1004
GL_TEXTURE_MIN_LOD = 0x813A
GL_TEXTURE_MAX_LOD = 0x813B
GL_TEXTURE_BASE_LEVEL = 0x813C
GL_TEXTURE_MAX_LEVEL = 0x813D
GL_RGBA = 0x1908
GL_RGBA8 = 0x8058
GL_UNSIGNED_BYTE = 0x1401
GL_UNPACK_ALIGNMENT = 0x0CF5
GL_CLAMP_TO_BORDER = 0x812D
GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F
GL_CLAMP_TO_EDGE = 0x812F
GL_WRAP = {
    "repeat": 0x2901,
    "clamp_to_edge": GL_CLAMP_TO_EDGE,
    "mirrored_repeat": 0x8370,
    "clamp_to_border": GL_CLAMP_TO_BORDER,
}
GL_FILTER = {
    "nearest": 0x2600,
    "linear": 0x2601,
    "nearest_mipmap_nearest": 0x2700,
    "linear_mipmap_nearest": 0x2701,
    "nearest_mipmap_linear": 0x2702,
    "linear_mipmap_linear": 0x2703,
}

TEXTURE_UNIT = 0
"""The texture unit of unit 0's texture (the programs' ``u_texture0``); unit i's
is TEXTURE_UNIT + i."""


def core_wraps(tex: Texture) -> tuple[int, int, int]:
    """GL_TEXTURE_WRAP_S, _T and _R as a core-profile context is given them:
    GL_CLAMP as GL_CLAMP_TO_BORDER under a linear filter (the shader clamps the
    coordinate) and as GL_CLAMP_TO_EDGE under a nearest one."""
    clamp = GL_CLAMP_TO_BORDER if tex.linear_filtering else GL_CLAMP_TO_EDGE
    return tuple(clamp if w == "clamp" else GL_WRAP[w] for w in tex.wraps)  # type: ignore[return-value]


def border_in_format(color: tuple[float, ...], fmt: str | None) -> tuple[float, ...]:
    """The border color as a texture of base format ``fmt`` samples it, expanded
    as its texels are (:func:`~glsl_fixedfunc.model.texels.as_base_format`):
    Mesa's state tracker converts GL_TEXTURE_BORDER_COLOR to the base format
    (``st_translate_color``), luminance (R, R, R, 1), intensity (R, R, R, R), alpha
    (0, 0, 0, A), rgb (R, G, B, 1), while the texels here are uploaded expanded to
    RGBA8 (measured: a luminance or intensity texture under GL_CLAMP with a red
    border differed from Mesa by up to 122 LSB before)."""
    r, g, b, a = color
    return {
        "rgb": (r, g, b, 1.0),
        "luminance": (r, r, r, 1.0),
        "luminance_alpha": (r, r, r, a),
        "intensity": (r, r, r, r),
        "alpha": (0.0, 0.0, 0.0, a),
    }.get(fmt or "rgba", (r, g, b, a))


def sampling_state(tex: Texture, fmt: str | None = None) -> tuple[Any, ...]:
    """What a texture object holds of ``tex``'s parameters, in one comparable value
    (``fmt``: the texture's base internal format, for its border color)."""
    min_filter, mag_filter = tex.filters
    return (
        core_wraps(tex),
        GL_FILTER[min_filter],
        GL_FILTER[mag_filter],
        border_in_format(clamped_color(tex.border_color), fmt),
        tex.min_lod,
        tex.max_lod,
        tex.base_level,
        tex.max_level,
    )


@dataclass
class _Entry:
    texture: moderngl.Texture | moderngl.TextureCube
    key: tuple[Any, ...]
    target: int
    state: tuple[Any, ...] | None = None
    mipmaps: bool = False


class TextureCache:
    """Textures by what they were made from and the parameters they are sampled
    with (one texture object each), at most TEXTURE_CACHE_SIZE of them."""

    def __init__(self, gl: GLContext, capacity: int | None = None) -> None:
        self._gl = gl
        self._ctx = gl.ctx
        self._entries: LRU[tuple[Any, ...], _Entry] = LRU(
            capacity or TEXTURE_CACHE_SIZE, lambda _, e: e.texture.release()
        )
        self._functions: dict[str, Any] = {}
        self.uploads = 0

    def __len__(self) -> int:
        return len(self._entries)

    def bind(self, texels: UnitTexels, tex: Texture, unit: int) -> Any:
        """Bind ``texels``' texture to texture unit ``TEXTURE_UNIT + unit`` with the
        parameters of ``tex``, uploading it first where it is not on the GPU yet;
        the moderngl texture."""
        # one texture object per (texels, parameters): two units of one draw that
        # sample the same image with different wrap modes, filters or levels need
        # two objects, as a fixed-function program has them (the parameters are
        # the object's, section 3.8; one object bound to both units would sample
        # both with the parameters set last)
        state = sampling_state(tex, texels.base_format)
        key = (texels.key, state)
        e = self._entries.get(key)
        if e is None:
            e = self._upload(texels, key)
        e.texture.use(TEXTURE_UNIT + unit)
        if e.target == GL_TEXTURE_CUBE_MAP:
            # OpenGL 2.1 filters each cube face alone, its wrap modes at its edges
            # (section 3.8.6); moderngl enables seamless filtering across faces for
            # the whole context (GL 3.2's GL_TEXTURE_CUBE_MAP_SEAMLESS), which
            # differs from Mesa's fixed-function lookups by up to 39 LSB under a
            # mipmap filter (measured: tests/test_texture_units.py)
            self._f("glDisable")(GL_TEXTURE_CUBE_MAP_SEAMLESS)
        if state != e.state:
            if tex.mipmapped and not texels.explicit_levels and not e.mipmaps:
                self._f("glTexParameteri")(e.target, GL_TEXTURE_BASE_LEVEL, 0)
                self._f("glTexParameteri")(e.target, GL_TEXTURE_MAX_LEVEL, 1000)
                e.texture.build_mipmaps()  # glGenerateMipmap: the context's own levels
                e.mipmaps = True
            self._set(e.target, state)
            e.texture.filter = (state[1], state[2])  # (what moderngl reports, too)
            e.state = state
        return e.texture

    def release(self) -> None:
        """Delete every texture (with the renderer's context current)."""
        self._entries.clear()

    # ------------------------------------------------------------- internals

    def _set(self, target: int, state: tuple[Any, ...]) -> None:
        wraps, _, _, border, min_lod, max_lod, base, top = state  # (filters: bind)
        parameteri, parameterf = self._f("glTexParameteri"), self._f("glTexParameterf")
        for name, mode in zip(GL_TEXTURE_WRAP, wraps):
            parameteri(target, name, mode)
        self._f("glTexParameterfv")(target, GL_TEXTURE_BORDER_COLOR, (ctypes.c_float * 4)(*border))
        parameterf(target, GL_TEXTURE_MIN_LOD, min_lod)
        parameterf(target, GL_TEXTURE_MAX_LOD, max_lod)
        parameteri(target, GL_TEXTURE_BASE_LEVEL, base)
        parameteri(target, GL_TEXTURE_MAX_LEVEL, top)

    def _upload(self, texels: UnitTexels, key: tuple[Any, ...]) -> _Entry:
        if texels.target == "cube":
            # the faces as their files store them, top row first (texels hold them
            # bottom row first, as 2D images are given to glTexImage2D)
            data = b"".join(face[::-1].tobytes() for face in texels.images)
            tex: Any = self._ctx.texture_cube((texels.width, texels.height), 4, data)
        else:
            tex = self._ctx.texture((texels.width, texels.height), 4, texels.images[0].tobytes())
            if texels.explicit_levels:
                tex.use(TEXTURE_UNIT)
                image = self._f("glTexImage2D")
                self._f("glPixelStorei")(GL_UNPACK_ALIGNMENT, 1)
                for level, pixels in enumerate(texels.images[1:], start=1):
                    h, w = pixels.shape[:2]
                    data = pixels.tobytes()
                    image(GL_TEXTURE_2D, level, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, data)
        self.uploads += 1
        e = _Entry(tex, key, GL_TARGETS[texels.target])
        self._entries.put(key, e)
        return e

    _PROTOTYPES = {
        "glTexParameteri": (ctypes.c_uint, ctypes.c_uint, ctypes.c_int),
        "glTexParameterf": (ctypes.c_uint, ctypes.c_uint, ctypes.c_float),
        "glTexParameterfv": (ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_float)),
        "glPixelStorei": (ctypes.c_uint, ctypes.c_int),
        "glDisable": (ctypes.c_uint,),
        "glTexImage2D": (
            ctypes.c_uint,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_uint,
            ctypes.c_uint,
            ctypes.c_char_p,
        ),
    }

    def _f(self, name: str) -> Any:
        f = self._functions.get(name)
        if f is None:
            addr = self._gl.proc_address(name)
            if not addr:
                from ..errors import RenderError

                raise RenderError(f"{name} is not available in this context")
            f = ctypes.CFUNCTYPE(None, *self._PROTOTYPES[name])(addr)
            self._functions[name] = f
        return f
