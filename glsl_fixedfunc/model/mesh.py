"""A mesh given in memory: :class:`Mesh`, numpy arrays an :class:`~glsl_fixedfunc.Object`
draws as it draws a mesh file.

A Mesh is a snapshot: its arrays are copied when it is made and the copies are
read-only, so the mesh cannot change under a renderer that has its vertex
buffers (writing to them raises numpy's "assignment destination is
read-only"). To draw changed geometry, make a new Mesh. It is drawn through a
``trimesh.Trimesh`` built from the arrays (:meth:`Mesh.to_trimesh`), the same
path a mesh file or a Trimesh given directly takes, so the three give the same
pixels for the same arrays. A mesh with both per-vertex colors and texture
coordinates is drawn with both, taken from its own arrays (a trimesh visual holds
one of them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..encoding import MAX_TEXTURE_UNITS
from ..errors import MeshError, keyword_errors
from .checks import FLOAT32_EXPECTED, fits_float32
from .lazynp import np
from .texels import TexelError, image_rgba8


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True, order="C")
    a.flags.writeable = False
    return a


def _shape_text(a: np.ndarray) -> str:
    return f"an array of shape {tuple(a.shape)} ({a.dtype})"


def _array(key: str, value: Any, columns: tuple[int, ...], rows: int | None, what: str) -> Any:
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        raise MeshError(key, what, value) from None
    if (
        a.ndim != 2
        or a.shape[1] not in columns
        or (rows is not None and a.shape[0] != rows)
        or not (
            np.issubdtype(a.dtype, np.number) and not np.issubdtype(a.dtype, np.complexfloating)
        )
    ):
        raise MeshError(key, what, detail=f"got {_shape_text(a)}")
    return a


def _index_list(key: str, value: Any, columns: tuple[int, ...], what: str, least: int) -> Any:
    """A 1-D index array, or a 2-D one of ``columns`` columns read row by row, as
    one 1-D array of at least ``least`` indices (not yet checked as indices)."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        raise MeshError(key, what, value) from None
    a = _array(key, a.reshape(-1, 1) if a.ndim == 1 else a, columns, None, what).reshape(-1)
    if len(a) < least:
        raise MeshError(key, what, detail=f"got {len(a)} {'index' if len(a) == 1 else 'indices'}")
    return a


def _indices(key: str, a: np.ndarray, count: int) -> np.ndarray:
    """``a`` as int64 vertex indices, refused (naming ``key``) unless every one is
    an integer in [0, count - 1]."""
    if not np.issubdtype(a.dtype, np.integer):
        if not (np.isfinite(a).all() and (a == np.round(a)).all()):
            raise MeshError(key, "integer vertex indices", detail=f"got {_shape_text(a)}")
    a = a.astype(np.int64)
    if a.min() < 0 or a.max() >= count:
        raise MeshError(
            key,
            f"vertex indices in [0, {count - 1}]",
            detail=f"got indices from {int(a.min())} to {int(a.max())}",
        )
    return a


def _finite(key: str, a: np.ndarray) -> np.ndarray:
    """``a`` as float64, refused (MeshError naming ``key`` and the row) where a value
    is NaN or infinite or beyond float32, in which every array is drawn (as
    scene files refuse such numbers)."""
    f = np.asarray(a, np.float64)
    bad = ~np.isfinite(f).all(axis=1)
    if bad.any():
        raise MeshError(
            key, "finite numbers", detail=f"row {int(np.argmax(bad))} is NaN or infinite"
        )
    big = ~fits_float32(f).all(axis=1)
    if big.any():
        row = int(np.argmax(big))
        value = f[row][~fits_float32(f[row])][0]
        raise MeshError(key, f"numbers {FLOAT32_EXPECTED}", detail=f"row {row} has {value:g}")
    return f


@keyword_errors
@dataclass(frozen=True, eq=False)
class Mesh:
    """Triangles, lines and points as numpy arrays, for :class:`~glsl_fixedfunc.Object`
    ``(mesh=...)``.

    - ``vertices``: (V, 3) positions, any real dtype (kept as float64);
    - ``faces``: (F, 3) vertex indices, counter-clockwise front faces, F >= 1, or
      ``None`` for a mesh of lines or points only;
    - ``lines``: vertex indices as glDrawElements reads them for lines, an (L, 2)
      array of segments or a 1-D array (kept 1-D): the object draws them as
      independent segments, one strip or one loop (``Object.draw``);
    - ``points``: a 1-D array of the vertex indices drawn as points (where not
      given, an object that draws points draws every vertex);
    - ``edge_flags``: (V,) booleans, glEdgeFlagPointer's flag per vertex: false
      keeps the edge from the vertex to the next vertex of its triangle (and the
      vertex itself, in point mode) from being drawn where a polygon mode draws
      the triangle as lines or points (OpenGL 2.1 section 2.6.2); needs ``faces``;
    - ``normals``: (V, 3) vertex normals, used where the object asks for
      ``normals = "mesh"`` (without them "mesh" takes trimesh's vertex normals,
      as for a mesh file that stores none);
    - ``colors``: (V, 3) or (V, 4) per-vertex colors, 8 bits per channel as in mesh
      files: uint8, or floats in [0, 1] rounded to 8 bits;
    - ``uv``: (V, 2) texture coordinates, origin at the image's bottom-left, or
      (K, V, 2) (a list of K such arrays): K sets, read by the texture units
      through their ``uv_set`` (set 0 stays ``uv``, the others ``uv_sets``);
    - ``texture``: the material's image, a PIL image or an (H, W, 3|4) uint8 array
      (row 0 at the top); it needs ``uv``. It is kept as the RGBA8 texels
      glTexImage2D would store (:mod:`glsl_fixedfunc.model.texels`: a 16-bit or
      float image converted to [0, 1] and then to 8 bits; a mode that has no
      reading as texels is refused).

    Colors and texture coordinates may be given together: each vertex carries its
    current color (glColorPointer) and its texture coordinates (glTexCoordPointer),
    and a texture environment such as "modulate" combines the texture with the
    interpolated (lit or unlit) color, as legacy programs do with glColor per
    vertex. A mesh without faces needs vertices, and is drawn as its lines or
    points. Equality is identity: GPU buffers are kept per Mesh object, for as long
    as it lives.
    """

    vertices: Any
    faces: Any = None
    normals: Any = None
    colors: Any = None
    uv: Any = None
    texture: Any = None
    lines: Any = None
    points: Any = None
    edge_flags: Any = None

    def __post_init__(self) -> None:
        v = _array("vertices", self.vertices, (3,), None, "an array of shape (V, 3)")
        v = _finite("vertices", v)
        if self.faces is None:
            if len(v) == 0:
                raise MeshError(
                    "vertices", "at least one vertex for a mesh without faces", detail="got none"
                )
            f = np.zeros((0, 3), np.int64)
        else:
            f = _array("faces", self.faces, (3,), None, "an array of shape (F, 3), F >= 1")
            if len(f) == 0:
                raise MeshError("faces", "an array of shape (F, 3), F >= 1", detail="got no faces")
            f = _indices("faces", f, len(v))
        object.__setattr__(self, "vertices", _frozen(v))
        object.__setattr__(self, "faces", _frozen(f))
        n = len(v)
        if self.lines is not None:
            what = "an array of shape (L, 2) or (N,), N >= 2"
            lines = _index_list("lines", self.lines, (1, 2), what, 2)
            object.__setattr__(self, "lines", _frozen(_indices("lines", lines, n)))
        if self.points is not None:
            points = _index_list("points", self.points, (1,), "an array of shape (P,), P >= 1", 1)
            object.__setattr__(self, "points", _frozen(_indices("points", points, n)))
        if self.edge_flags is not None:
            if len(f) == 0:
                raise MeshError("edge_flags", "faces with them (edge flags belong to polygons)")
            ef = np.asarray(self.edge_flags)
            if ef.shape != (n,) or ef.dtype != np.bool_:
                raise MeshError(
                    "edge_flags",
                    f"an array of shape ({n},) of booleans, one per vertex",
                    detail=f"got {_shape_text(ef)}",
                )
            object.__setattr__(self, "edge_flags", _frozen(ef))
        if self.normals is not None:
            nv = _array("normals", self.normals, (3,), n, f"an array of shape ({n}, 3)")
            object.__setattr__(self, "normals", _frozen(_finite("normals", nv)))
        if self.colors is not None:
            c = _array("colors", self.colors, (3, 4), n, f"an array of shape ({n}, 3) or ({n}, 4)")
            object.__setattr__(self, "colors", _frozen(_colors8(c)))
        sets: tuple[np.ndarray, ...] = ()
        if self.uv is not None:
            raw = self.uv
            several = not isinstance(raw, np.ndarray) and isinstance(raw, (list, tuple))
            several = several and len(raw) > 0 and np.ndim(raw[0]) == 2
            if several or (isinstance(raw, np.ndarray) and raw.ndim == 3):
                if not 1 <= len(raw) <= MAX_TEXTURE_UNITS:
                    raise MeshError(
                        "uv",
                        f"1 to {MAX_TEXTURE_UNITS} sets of texture coordinates",
                        detail=f"got {len(raw)}",
                    )
                sets = tuple(
                    _frozen(
                        _finite(
                            f"uv[{k}]",
                            _array(f"uv[{k}]", a, (2,), n, f"an array of shape ({n}, 2)"),
                        )
                    )
                    for k, a in enumerate(raw)
                )
                object.__setattr__(self, "uv", sets[0])
                sets = sets[1:]
            else:
                uv = _array("uv", self.uv, (2,), n, f"an array of shape ({n}, 2)")
                object.__setattr__(self, "uv", _frozen(_finite("uv", uv)))
        object.__setattr__(self, "uv_sets", sets)
        if self.texture is not None:
            if self.uv is None:
                raise MeshError("texture", "texture coordinates (uv) with it", detail="no uv given")
            object.__setattr__(self, "texture", _image(self.texture))

    @property
    def triangle_count(self) -> int:
        """The number of triangles (rows of ``faces``)."""
        return int(self.faces.shape[0])

    def to_trimesh(self) -> Any:
        """The ``trimesh.Trimesh`` this mesh is drawn through (made once, sharing the
        read-only arrays): vertex normals, ColorVisuals or TextureVisuals as given.
        With both colors and uv: a TextureVisuals, and the colors in its
        ``vertex_attributes["color"]``, where trimesh's OBJ and PLY readers put
        the colors of a textured mesh (the drawing takes both from the Mesh's own
        arrays)."""
        cached = self.__dict__.get("_trimesh")
        if cached is not None:
            return cached
        import trimesh

        visual = None
        attributes = None
        if self.uv is not None:
            visual = trimesh.visual.TextureVisuals(uv=self.uv, image=self.texture)
            if self.colors is not None:
                attributes = {"color": self.colors}
        elif self.colors is not None:
            visual = trimesh.visual.ColorVisuals(vertex_colors=self.colors)
        m = trimesh.Trimesh(
            vertices=self.vertices,
            faces=self.faces,
            vertex_normals=self.normals,
            visual=visual,
            vertex_attributes=attributes,
            process=False,
            validate=False,
        )
        object.__setattr__(self, "_trimesh", m)
        return m

    def __reduce__(self) -> tuple[Any, ...]:
        # pickled (for worker processes) as its arrays: made, checked and frozen again
        # on the other side, without the caches
        faces = self.faces if len(self.faces) else None
        uv = self.uv if not self.uv_sets or self.uv is None else [self.uv, *self.uv_sets]
        arrays = (self.normals, self.colors, uv, self.texture)
        return (Mesh, (self.vertices, faces, *arrays, self.lines, self.points, self.edge_flags))

    def __repr__(self) -> str:
        parts = [f"{len(self.vertices)} vertices", f"{len(self.faces)} faces"]
        if self.lines is not None:
            parts.append(f"{len(self.lines)} line indices")
        if self.points is not None:
            parts.append(f"{len(self.points)} points")
        parts += [
            k
            for k in ("normals", "colors", "uv", "texture", "edge_flags")
            if getattr(self, k) is not None
        ]
        return f"Mesh({', '.join(parts)})"


def _colors8(c: np.ndarray) -> np.ndarray:
    """Per-vertex colors as RGBA uint8, the way mesh files store them."""
    if np.issubdtype(c.dtype, np.integer):
        if c.min() < 0 or c.max() > 255:
            raise MeshError("colors", "integers in [0, 255] (or floats in [0, 1])")
        c8 = c.astype(np.uint8)
    else:
        f = _finite("colors", c)
        if f.min() < 0.0 or f.max() > 1.0:
            raise MeshError("colors", "floats in [0, 1] (or uint8)")
        c8 = np.round(f * 255.0).astype(np.uint8)
    if c8.shape[1] == 3:
        c8 = np.hstack([c8, np.full((len(c8), 1), 255, np.uint8)])
    return c8


def _image(value: Any) -> Any:
    from PIL import Image as PILImage

    if isinstance(value, PILImage.Image):
        image = value
    else:
        a = np.asarray(value)
        if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in (3, 4):
            raise MeshError(
                "texture",
                "a PIL image or an (H, W, 3|4) uint8 array",
                detail=f"got {_shape_text(a)}",
            )
        if a.shape[0] == 0 or a.shape[1] == 0:
            raise MeshError(
                "texture", "an image of at least 1 x 1 pixels", detail=f"got {_shape_text(a)}"
            )
        image = PILImage.fromarray(np.ascontiguousarray(a), "RGBA" if a.shape[2] == 4 else "RGB")
    try:
        texels = image_rgba8(image)
    except TexelError as e:
        raise MeshError("texture", e.expected, detail=e.detail) from None
    return PILImage.fromarray(texels, "RGBA")
