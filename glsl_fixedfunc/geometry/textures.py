"""Texture images: the RGBA8 pixels given to the one texture unit (OpenGL 2.1
section 3.8.1, glTexImage2D).

An image file is read with Pillow; ``image = "mesh"`` takes the material image
trimesh loaded with the mesh (OBJ+MTL ``map_Kd``, glTF base color texture).
Either way the image becomes RGBA8 as glTexImage2D stores it in a GL_RGBA8
texture (:mod:`glsl_fixedfunc.model.texels`: 16-bit and float images converted
to [0, 1] and then to 8 bits, an image without alpha gets alpha 255) and its
rows are reordered bottom row first: glTexImage2D's first row is t = 0, and
texture coordinate (0, 0) is the image's bottom-left corner. Images are cached
by file, modification time and size, like mesh files.

Pillow reads a 16-bit PNG of several channels (RGB, RGBA, gray with alpha) as 8
bits, the high byte of each sample; such a file is decoded a second time for
the low bytes, so that its texels are the unsigned shorts' c / 65535 rounded to
8 bits (table 2.9) and not c / 256 cut down.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from ..errors import MeshError, SceneError
from ..model.inputs import NotRegularFile, input_file_problem, open_input_file
from ..model.scene import Object
from ..model.texels import (
    TexelError,
    as_base_format,
    image_rgba8,
    luminance_rgba8,
    natural_format,
    unsigned_short_to_8,
)
from ..model.texturing import MESH_MAPS, Texture, mesh_map
from .triangles import load_mesh_file, mesh_inputs, object_triangles

IMAGE_EXPECTED = "a PNG or JPEG image Pillow can read"


@dataclass(frozen=True, eq=False)
class TextureImage:
    """RGBA8 texels (H, W, 4) uint8, row 0 the image's bottom row (t = 0), and
    ``key``: what they were made from (file, modification time, size), so that a
    renderer uploads them again only when that changes."""

    pixels: np.ndarray
    key: tuple[Any, ...]
    source: str  # the file named in messages
    natural: str = "rgba"  # the image's own base internal format (texels.natural_format)

    @property
    def width(self) -> int:
        return int(self.pixels.shape[1])

    @property
    def height(self) -> int:
        return int(self.pixels.shape[0])


def texture_key(obj: Object, tex: Texture | None = None) -> tuple[str, int, int]:
    """(file, mtime_ns, size) of ``obj``'s texture source (``tex``, default unit 0's):
    the image file, or for ``image = "mesh"`` the mesh file the image came with."""
    tex = tex if tex is not None else obj.texture
    assert tex is not None
    return _file_key(obj, tex.image if not tex.from_mesh else None, tex.from_mesh)


def _file_key(obj: Object, image: str | None, from_mesh: bool) -> tuple[str, int, int]:
    path = obj.mesh if from_mesh else image
    assert path is None or isinstance(path, str)
    if path is None:  # "mesh" on a primitive
        raise MeshError(
            "texture.image",
            'a mesh file for image = "mesh" (a primitive has no image of its own)',
            obj.primitive.kind if obj.primitive is not None else None,
        )
    key = "texture.image" if not from_mesh else "mesh"
    if not from_mesh:  # (a mesh file is checked as it is loaded)
        problem = input_file_problem(path)  # before anything opens it: a FIFO would block
        if problem is not None:
            raise SceneError(key, "a readable image file", path, detail=problem)
    try:
        st = os.stat(path)
    except OSError as e:
        raise SceneError(key, "a readable image file", path, detail=e.strerror) from None
    return (path, st.st_mtime_ns, st.st_size)


def texture_image(obj: Object, tex: Texture | None = None) -> TextureImage:
    """The texels of ``obj``'s texture ``tex`` (default unit 0's) level 0 as its
    image gives them (SceneError naming ``texture.image`` for a file that cannot be
    read or a mesh without an image of its own)."""
    tex = tex if tex is not None else obj.texture
    assert tex is not None
    material_map = mesh_map(tex.image)
    if tex.from_mesh and obj.mesh is not None and not isinstance(obj.mesh, str):
        if material_map != "base_color":
            raise MeshError(
                "texture.image",
                f'a mesh file for image = "{tex.image}" (a Mesh or Trimesh given in '
                "memory has its base color image alone)",
                detail="the mesh is in memory",
            )
        return _memory_image(obj)
    key = texture_key(obj, tex)
    if tex.from_mesh:
        load_mesh_file(key[0])  # (re)loaded where it or a file it refers to changed
        return _mesh_image(mesh_inputs(key[0]), material_map or "base_color")
    return _file_image(*key)


def _memory_image(obj: Object) -> TextureImage:
    """The image of a mesh given in memory; keyed by a digest of its texels, as
    there is no file whose time could say that it changed."""
    import hashlib

    image = object_triangles(obj).image
    if image is None:
        raise MeshError(
            "texture.image",
            'a mesh with an image of its own for image = "mesh" (a texture image given '
            "with the mesh)",
            detail="the mesh has none",
        )
    try:
        pixels = _rgba8(image)
    except TexelError as e:
        raise SceneError("texture.image", e.expected, detail=e.detail) from None
    digest = hashlib.sha1(pixels.tobytes()).hexdigest()
    key = (f"<in-memory image {digest}>", 0, pixels.size)
    return TextureImage(pixels, key, "<in-memory>", _image_format(image))


@lru_cache(maxsize=16)
def _file_image(path: str, mtime_ns: int, size: int) -> TextureImage:
    from PIL import Image, UnidentifiedImageError

    try:
        with open_input_file(path) as f:
            pixels, natural = _decoded(f)
    except Image.DecompressionBombError as e:  # raised where the header claims the size
        raise SceneError(
            "texture.image", _bomb_expected(), path, detail=f"DecompressionBombError: {e}"
        ) from None
    except NotRegularFile as e:
        raise SceneError("texture.image", "a readable image file", path, detail=str(e)) from None
    except TexelError as e:
        raise SceneError("texture.image", e.expected, path, detail=e.detail) from None
    except UnidentifiedImageError:  # its own text names the file object, not the path
        raise SceneError(
            "texture.image",
            IMAGE_EXPECTED,
            path,
            detail=f"UnidentifiedImageError: cannot identify image file {path!r}",
        ) from None
    except (OSError, ValueError) as e:
        raise SceneError(
            "texture.image", IMAGE_EXPECTED, path, detail=f"{type(e).__name__}: {e}"
        ) from None
    return TextureImage(pixels, (path, mtime_ns, size), path, natural)


def _bomb_expected() -> str:
    """What an image may be under Pillow's decompression-bomb limit (which refuses
    an image whose header claims more than twice ``PIL.Image.MAX_IMAGE_PIXELS``
    pixels before any of them is decoded)."""
    from PIL import Image

    limit = 2 * (Image.MAX_IMAGE_PIXELS or 0)
    return (
        f"an image of at most {limit:,} pixels (Pillow's decompression-bomb limit, "
        "twice PIL.Image.MAX_IMAGE_PIXELS)"
    )


@lru_cache(maxsize=16)
def _mesh_image(inputs: tuple[tuple[str, int, int], ...], material_map: str) -> TextureImage:
    """Keyed by the stamps of the mesh file and the files it refers to (MTL, images)
    and the map of its material (MESH_MAPS)."""
    path = inputs[0][0]
    loaded = load_mesh_file(path)
    if material_map == "base_color":
        image = loaded.image
    else:
        material = getattr(getattr(loaded.source, "visual", None), "material", None)
        image = getattr(material, MESH_MAPS[material_map], None)
    if image is None:
        given = "mesh" if material_map == "base_color" else f"mesh:{material_map}"
        raise MeshError(
            "texture.image",
            f'a mesh with an image of its own for image = "{given}" ('
            + (
                "OBJ+MTL map_Kd, glTF base color texture)"
                if material_map == "base_color"
                else f"a glTF material with its {MESH_MAPS[material_map]})"
            ),
            path,
            detail="the mesh has none",
        )
    try:
        pixels = _rgba8(image)
    except TexelError as e:
        raise SceneError("texture.image", e.expected, path, detail=e.detail) from None
    except (OSError, ValueError) as e:
        raise SceneError(
            "texture.image", IMAGE_EXPECTED, path, detail=f"{type(e).__name__}: {e}"
        ) from None
    return TextureImage(pixels, (*inputs, material_map), path, _image_format(image))


def _rgba8(im: object) -> np.ndarray:
    """A PIL image as RGBA8 texels (:func:`~glsl_fixedfunc.model.texels.image_rgba8`),
    bottom row first."""
    return np.ascontiguousarray(image_rgba8(im)[::-1])


PNG16_LOW_BYTES = {"RGB;16B": "RGB;16L", "RGBA;16B": "RGBA;16L", "LA;16B": "RGBA"}
"""For each raw mode Pillow decodes a 16-bit PNG of several channels with (keeping
the high byte of each big-endian sample), the raw mode that gives the low bytes
instead with the same bytes per pixel (so that PNG's filters are undone alike):
the little-endian unpacker takes the second byte of each pair; for gray with
alpha, plain RGBA keeps all four bytes of a pixel."""


def _image_format(image: Any) -> str:
    """The base internal format of a mesh's own image (a PIL image or an array)."""
    mode = getattr(image, "mode", None)
    if isinstance(mode, str):
        return natural_format(mode, getattr(image, "info", {}) or {})
    channels = np.shape(image)[-1] if np.ndim(image) == 3 else 1
    return {1: "luminance", 2: "luminance_alpha", 3: "rgb"}.get(channels, "rgba")


def _decoded(f: Any) -> tuple[np.ndarray, str]:
    """The RGBA8 texels (bottom row first) of the image file open as ``f``, and the
    image's own base internal format."""
    from PIL import Image

    with Image.open(f) as im:
        natural = natural_format(im.mode, im.info)
        rawmode = _png_rawmode(im)
        im.load()
        if rawmode == "I;16B" and im.mode == "I":  # a 16-bit gray PNG, older Pillow
            c = np.asarray(im).astype(np.uint16)
            return np.ascontiguousarray(luminance_rgba8(unsigned_short_to_8(c))[::-1]), natural
        if rawmode not in PNG16_LOW_BYTES:
            return _rgba8(im), natural
        transparency = im.info.get("transparency")
        high = np.asarray(im)
    low = _decode_as(f, PNG16_LOW_BYTES[rawmode])
    if rawmode == "LA;16B":  # low holds every byte: L high, L low, A high, A low
        gray = (low[..., 0].astype(np.uint16) << 8) | low[..., 1]
        alpha = (low[..., 2].astype(np.uint16) << 8) | low[..., 3]
        rgba16 = np.stack([gray, gray, gray, alpha], axis=-1)
    else:
        rgba16 = (high.astype(np.uint16) << 8) | low
        if rgba16.shape[-1] == 3:
            opaque = np.full(rgba16.shape[:2] + (1,), 65535, np.uint16)
            if isinstance(transparency, tuple) and len(transparency) == 3:
                opaque[(rgba16 == np.array(transparency, np.uint16)).all(axis=-1)] = 0
            rgba16 = np.concatenate([rgba16, opaque], axis=-1)
    return np.ascontiguousarray(unsigned_short_to_8(rgba16)[::-1]), natural


def _png_rawmode(im: Any) -> str | None:
    """The raw mode a PNG's pixels are decoded with (before ``load``), else None."""
    if im.format != "PNG" or len(im.tile) != 1:
        return None
    args = im.tile[0][3]
    return args if isinstance(args, str) else None


def _decode_as(f: Any, rawmode: str) -> np.ndarray:
    """The image file ``f`` decoded once more, its one tile with ``rawmode``."""
    from PIL import Image

    f.seek(0)
    with Image.open(f) as im:
        (tile,) = im.tile
        im.tile = [tile._replace(args=rawmode) if hasattr(tile, "_replace") else
                   (*tile[:3], rawmode)]  # fmt: skip
        im.load()
        return np.asarray(im)


@dataclass(frozen=True, eq=False)
class UnitTexels:
    """What one texture unit samples (OpenGL 2.1 sections 3.8.1 and 3.8.11): the
    texture's ``target`` ("2d" or "cube"), its base internal format, and its
    images as RGBA8 (each bottom row first) holding what that format keeps
    (:func:`~glsl_fixedfunc.model.texels.as_base_format`): for a 2D texture level
    0 and the levels given explicitly, for a cube map its six faces. ``key`` is
    what they were made from, so that a renderer uploads them again only when
    that changes."""

    target: str
    base_format: str
    images: tuple[np.ndarray, ...]
    key: tuple[Any, ...]
    source: str
    explicit_levels: bool = False

    @property
    def width(self) -> int:
        return int(self.images[0].shape[1])

    @property
    def height(self) -> int:
        return int(self.images[0].shape[0])

    def check_size(self, limit: int, key: str, file: str | None = None) -> None:
        """Refuse a level 0 wider or taller than ``limit`` (GL_MAX_TEXTURE_SIZE,
        or GL_MAX_CUBE_MAP_TEXTURE_SIZE for a cube map; section 3.8.1 makes a
        larger image an error)."""
        if self.width > limit or self.height > limit:
            raise SceneError(
                key,
                f"an image of at most {limit} x {limit} pixels (this context's "
                "GL_MAX_TEXTURE_SIZE)",
                self.source,
                file=file,
                detail=f"{self.width} x {self.height}",
            )


def unit_texels(obj: Object, unit: int) -> UnitTexels:
    """The texels of texture unit ``unit`` of ``obj`` (SceneErrors naming
    ``textures[unit]``'s key: a file that cannot be read, mip levels whose sizes
    do not halve, cube faces that are not square and alike)."""
    tex = obj.textures[unit]
    assert tex is not None
    where = "texture" if unit == 0 else f"textures[{unit}]"
    if tex.cube is not None:
        faces = [
            _relocated(lambda f=f: _file_image(*_file_key(obj, f, False)), f"{where}.cube[{i}]")
            for i, f in enumerate(tex.cube)
        ]
        size = faces[0].pixels.shape[:2]
        for i, face in enumerate(faces):
            h, w = face.pixels.shape[:2]
            if h != w or (h, w) != size:
                raise SceneError(
                    f"{where}.cube[{i}]",
                    f"square faces of one size ({size[1]} x {size[0]} as +x; section "
                    "3.8.1 makes other cube maps incomplete)",
                    face.source,
                    detail=f"{w} x {h}",
                )
        fmt = tex.format or faces[0].natural
        return UnitTexels(
            "cube",
            fmt,
            tuple(_in_format(f, fmt) for f in faces),
            ("cube", fmt, *(f.key for f in faces)),
            faces[0].source,
        )
    base = _relocated(lambda: texture_image(obj, tex), f"{where}.image")
    levels = [base]
    for i, f in enumerate(tex.levels):
        level = _relocated(
            lambda f=f: _file_image(*_file_key(obj, f, False)), f"{where}.levels[{i}]"
        )
        h, w = levels[-1].pixels.shape[:2]
        want = (max(1, h // 2), max(1, w // 2))
        if level.pixels.shape[:2] != want or (h, w) == (1, 1):
            raise SceneError(
                f"{where}.levels[{i}]",
                f"level {i + 1} of {want[1]} x {want[0]} pixels (each level half the one "
                "before, rounded down, to 1 x 1: section 3.8.10)"
                if (h, w) != (1, 1)
                else "no level after a 1 x 1 level",
                level.source,
                detail=f"{level.pixels.shape[1]} x {level.pixels.shape[0]}",
            )
        levels.append(level)
    fmt = tex.format or base.natural
    return UnitTexels(
        "2d",
        fmt,
        tuple(_in_format(level, fmt) for level in levels),
        ("2d", fmt, *(level.key for level in levels)),
        base.source,
        explicit_levels=bool(tex.levels),
    )


@lru_cache(maxsize=16)
def _in_format(image: TextureImage, fmt: str) -> np.ndarray:
    """``image``'s texels as base format ``fmt`` holds them, once per image (an
    image is one object per file and stamp, :func:`_file_image`): a plan built
    again, every frame for a scene made anew, converts nothing again."""
    return as_base_format(image.pixels, fmt)


def _relocated(load: Any, key: str) -> TextureImage:
    """``load()``, its SceneError's key ``texture.image`` replaced by ``key``."""
    try:
        return load()
    except SceneError as e:
        if e.key != "texture.image" or key == "texture.image":
            raise
        raise type(e)(key, e.expected, e.got, file=e.file, detail=e.detail) from None
