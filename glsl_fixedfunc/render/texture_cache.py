"""The textures a renderer keeps on the GPU: uploaded once per image file and
modification time, bound to unit 0 with an object's wrap and filter modes
(OpenGL 2.1 sections 3.8.1, 3.8.4, 3.8.7-3.8.10).

Wrap and filter modes are texture parameters, set on the texture before a draw
only when they differ from what the texture has. moderngl has no
GL_MIRRORED_REPEAT, so the wrap modes are set with glTexParameteri directly.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import Any

import moderngl

from ..geometry.textures import TextureImage
from ..gl.context import GLContext
from ..lru import LRU

TEXTURE_CACHE_SIZE = 32
"""How many texture images a renderer keeps uploaded (least recently used dropped)."""

GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE_WRAP_S = 0x2802
GL_TEXTURE_WRAP_T = 0x2803
GL_WRAP = {"repeat": 0x2901, "clamp_to_edge": 0x812F, "mirrored_repeat": 0x8370}
FILTERS = {
    "nearest": (moderngl.NEAREST, moderngl.NEAREST),
    "linear": (moderngl.LINEAR, moderngl.LINEAR),
    "mipmap": (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR),
}


TEXTURE_UNIT = 0
"""The texture unit an object's texture is bound to (the programs' ``u_texture``)."""


@dataclass
class _Entry:
    texture: moderngl.Texture
    key: tuple[Any, ...]
    wrap: str | None = None
    filter: str | None = None
    mipmaps: bool = False


class TextureCache:
    """Textures by (file, mtime, size), at most TEXTURE_CACHE_SIZE of them."""

    def __init__(self, gl: GLContext, capacity: int | None = None) -> None:
        self._gl = gl
        self._ctx = gl.ctx
        self._entries: LRU[tuple[Any, ...], _Entry] = LRU(
            capacity or TEXTURE_CACHE_SIZE, lambda _, e: e.texture.release()
        )
        self._tex_parameteri = None
        self.uploads = 0

    def __len__(self) -> int:
        return len(self._entries)

    def bind(self, image: TextureImage, wrap: str, filter: str) -> moderngl.Texture:
        """Bind ``image``'s texture to unit 0 with ``wrap`` and ``filter``,
        uploading it first where it is not on the GPU yet; the texture."""
        e = self._entries.get(image.key)
        if e is None:
            e = self._upload(image)
        e.texture.use(TEXTURE_UNIT)
        if filter != e.filter:
            if filter == "mipmap" and not e.mipmaps:
                e.texture.build_mipmaps()  # glGenerateMipmap: the context's own levels
                e.mipmaps = True
            e.texture.filter = FILTERS[filter]
            e.filter = filter
        if wrap != e.wrap:
            f = self._parameteri()
            f(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_WRAP[wrap])
            f(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_WRAP[wrap])
            e.wrap = wrap
        return e.texture

    def release(self) -> None:
        """Delete every texture (with the renderer's context current)."""
        self._entries.clear()

    def _upload(self, image: TextureImage) -> _Entry:
        # rows bottom first: glTexImage2D's first row is t = 0
        tex = self._ctx.texture((image.width, image.height), 4, image.pixels.tobytes())
        self.uploads += 1
        e = _Entry(tex, image.key)
        self._entries.put(image.key, e)
        return e

    def _parameteri(self):  # noqa: ANN202
        if self._tex_parameteri is None:
            addr = self._gl.proc_address("glTexParameteri")
            if not addr:
                from ..errors import RenderError

                raise RenderError("glTexParameteri is not available in this context")
            proto = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint, ctypes.c_int)
            self._tex_parameteri = proto(addr)
        return self._tex_parameteri
