"""Texture images: the RGBA8 pixels given to the one texture unit (OpenGL 2.1
section 3.8.1, glTexImage2D).

An image file is read with Pillow; ``image = "mesh"`` takes the material image
trimesh loaded with the mesh (OBJ+MTL ``map_Kd``, glTF base color texture).
Either way the image becomes RGBA8 (an image without alpha gets alpha 255) and
its rows are reordered bottom row first: glTexImage2D's first row is t = 0, and
texture coordinate (0, 0) is the image's bottom-left corner. Images are cached
by file, modification time and size, like mesh files.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from ..errors import MeshError, SceneError
from ..model.scene import Object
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

    @property
    def width(self) -> int:
        return int(self.pixels.shape[1])

    @property
    def height(self) -> int:
        return int(self.pixels.shape[0])

    def check_size(self, limit: int, key: str, file: str | None = None) -> None:
        """Refuse an image wider or taller than ``limit`` (the context's
        GL_MAX_TEXTURE_SIZE; section 3.8.1 makes a larger image an error)."""
        if self.width > limit or self.height > limit:
            raise SceneError(
                key,
                f"an image of at most {limit} x {limit} pixels (this context's "
                "GL_MAX_TEXTURE_SIZE)",
                self.source,
                file=file,
                detail=f"{self.width} x {self.height}",
            )


def texture_key(obj: Object) -> tuple[str, int, int]:
    """(file, mtime_ns, size) of ``obj``'s texture source: the image file, or for
    ``image = "mesh"`` the mesh file the image came with."""
    assert obj.texture is not None
    path = obj.mesh if obj.texture.from_mesh else obj.texture.image
    assert path is None or isinstance(path, str)
    if path is None:  # "mesh" on a primitive
        raise MeshError(
            "texture.image",
            'a mesh file for image = "mesh" (a primitive has no image of its own)',
            obj.primitive.kind if obj.primitive is not None else None,
        )
    try:
        st = os.stat(path)
    except OSError as e:
        key = "texture.image" if not obj.texture.from_mesh else "mesh"
        raise SceneError(key, "a readable image file", path, detail=e.strerror) from None
    return (path, st.st_mtime_ns, st.st_size)


def texture_image(obj: Object) -> TextureImage:
    """The texels of ``obj``'s texture (SceneError naming ``texture.image`` for a
    file that cannot be read or a mesh without an image of its own)."""
    assert obj.texture is not None
    if obj.texture.from_mesh and obj.mesh is not None and not isinstance(obj.mesh, str):
        return _memory_image(obj)
    key = texture_key(obj)
    if obj.texture.from_mesh:
        load_mesh_file(key[0])  # (re)loaded where it or a file it refers to changed
        return _mesh_image(mesh_inputs(key[0]))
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
    pixels = _rgba8(image)
    digest = hashlib.sha1(pixels.tobytes()).hexdigest()
    return TextureImage(pixels, (f"<in-memory image {digest}>", 0, pixels.size), "<in-memory>")


@lru_cache(maxsize=16)
def _file_image(path: str, mtime_ns: int, size: int) -> TextureImage:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            im.load()
            pixels = _rgba8(im)
    except (OSError, UnidentifiedImageError, ValueError) as e:
        raise SceneError(
            "texture.image", IMAGE_EXPECTED, path, detail=f"{type(e).__name__}: {e}"
        ) from None
    return TextureImage(pixels, (path, mtime_ns, size), path)


@lru_cache(maxsize=16)
def _mesh_image(inputs: tuple[tuple[str, int, int], ...]) -> TextureImage:
    """Keyed by the stamps of the mesh file and the files it refers to (MTL, images)."""
    path = inputs[0][0]
    image = load_mesh_file(path).image
    if image is None:
        raise MeshError(
            "texture.image",
            'a mesh with an image of its own for image = "mesh" (OBJ+MTL map_Kd, '
            "glTF base color texture)",
            path,
            detail="the mesh has none",
        )
    try:
        pixels = _rgba8(image)
    except (OSError, ValueError) as e:
        raise SceneError(
            "texture.image", IMAGE_EXPECTED, path, detail=f"{type(e).__name__}: {e}"
        ) from None
    return TextureImage(pixels, inputs, path)


def _rgba8(im: object) -> np.ndarray:
    """A PIL image as RGBA8, bottom row first."""
    rgba = np.asarray(im.convert("RGBA"), dtype=np.uint8)  # type: ignore[attr-defined]
    if rgba.ndim != 3 or rgba.shape[0] == 0 or rgba.shape[1] == 0:
        raise ValueError("an empty image")
    return np.ascontiguousarray(rgba[::-1])
