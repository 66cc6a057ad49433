"""Triangles and normals for an object: primitives, mesh files, vertex normals.

Vertex normals follow the seed's algorithm (slide "Vertex normals"): a unit
normal per triangle, summed over the triangles around each vertex, then
normalized. Faceted normals give each triangle its own three vertices carrying
the triangle's normal. The result is what every renderer here draws: the GLSL
renderer, the legacy-GL oracle and the reference rasterizer.
"""

from __future__ import annotations

import logging
import os
import weakref
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from ..encoding import MAX_TEXTURE_UNITS
from ..errors import MeshError
from ..model.checks import FLOAT32_EXPECTED, fits_float32
from ..model.inputs import input_file_problem
from ..model.mesh import Mesh
from ..model.scene import Object, Primitive
from .line_files import (
    has_lines_or_points,
    ply_header_properties,
    ply_vertex_columns,
    read_line_data,
)

# trimesh logs a traceback when scipy is missing and it falls back to a slower
# normal computation; the fallback is fine, the noise is not.
logging.getLogger("trimesh").setLevel(logging.ERROR)


@dataclass(frozen=True, eq=False)
class VertexArrays:
    """Vertex arrays ready to draw: float32 positions and normals (N, 3) and
    uint32 triangle indices (F, 3), counter-clockwise as stored; where the object
    uses them, float32 RGBA colors (N, 4), the current color of each vertex as
    glColorPointer gives it, and float32 texture coordinates (N, 2).

    ``mode`` is what the indices draw (``Object.draw``'s choices): "triangles", or
    "points", "lines", "line_strip", "line_loop", whose indices are 1-D (N,) as
    glDrawElements reads them. ``current_normal``: the mesh has no normals, so every
    normal is the object's current normal (glNormal3f), which the legacy pipeline
    is given as such.

    Edge flags (a mesh's ``edge_flags``, for an object with a polygon mode other
    than "fill"): every triangle has three vertices of its own, and each carries
    ``edge_corner``, which corner of its triangle it is ((1, 0, 0), (0, 1, 0) or
    (0, 0, 1)), and ``edge_flags``, the flags of its triangle's three corners in
    order, 1.0 or 0.0 (float32 (N, 3) both); the flag of corner i is that of the
    edge from corner i to corner i + 1 (OpenGL 2.1 section 2.6.2)."""

    positions: np.ndarray
    normals: np.ndarray
    indices: np.ndarray
    colors: np.ndarray | None = None
    uv: np.ndarray | None = None
    mode: str = "triangles"
    current_normal: bool = False
    edge_corner: np.ndarray | None = None
    edge_flags: np.ndarray | None = None
    # texture coordinate sets 1 .. 7 (set 0 is ``uv``), where the mesh has them
    uv1: np.ndarray | None = None
    uv2: np.ndarray | None = None
    uv3: np.ndarray | None = None
    uv4: np.ndarray | None = None
    uv5: np.ndarray | None = None
    uv6: np.ndarray | None = None
    uv7: np.ndarray | None = None

    @property
    def uv_set_count(self) -> int:
        """How many sets of texture coordinates the arrays carry."""
        if self.uv is None:
            return 0
        return 1 + sum(getattr(self, name) is not None for name in UV_FIELDS)

    @property
    def vertex_edge_flags(self) -> np.ndarray | None:
        """Each vertex's own edge flag (glEdgeFlagPointer's array), where there are
        edge flags."""
        if self.edge_corner is None or self.edge_flags is None:
            return None
        return (self.edge_corner * self.edge_flags).sum(axis=1) > 0.5

    @property
    def triangle_count(self) -> int:
        """The number of triangles drawn (0 for points and lines)."""
        return int(self.indices.shape[0]) if self.mode == "triangles" else 0


UV_FIELDS = tuple(f"uv{k}" for k in range(1, MAX_TEXTURE_UNITS))
"""VertexArrays' fields of texture coordinate sets 1, 2, ... (set 0 is ``uv``): one
per texture unit after the first, as shading.shaders.ATTRIBUTES reads them."""
assert all(name in VertexArrays.__dataclass_fields__ for name in UV_FIELDS), "uv1 .. fields"


@dataclass(frozen=True, eq=False)
class Triangles:
    """Vertices (float64, (V, 3)) and faces (int, (F, 3)) as built or loaded, with
    the stored vertex normals where the source had them, and the source's visual:
    per-vertex RGBA colors (float64 (V, 4), the 8-bit values / 255), texture
    coordinates (float64 (V, 2), origin at the image's bottom-left) and the
    material's own image (a PIL image), each ``None`` where the source has none.
    ``lines`` and ``points`` are the source's line and point indices (1-D int64,
    :class:`~glsl_fixedfunc.model.mesh.Mesh`'s ``lines`` and ``points``, a file's
    :mod:`.line_files`), ``edge_flags`` a Mesh's (V,) booleans; ``faces`` is (0, 3)
    for a source of lines or points alone."""

    vertices: np.ndarray
    faces: np.ndarray
    vertex_normals: np.ndarray | None = None
    source: object = None  # the trimesh.Trimesh, for normals computed on demand
    path: str | None = None  # the mesh file, for the normals it stores
    colors: np.ndarray | None = None
    uv: np.ndarray | None = None
    image: object = None
    lines: np.ndarray | None = None
    points: np.ndarray | None = None
    edge_flags: np.ndarray | None = None
    uv_sets: tuple[np.ndarray, ...] = ()  # texture coordinate sets 1, 2, ... (set 0: uv)
    uv_sets_problem: str | None = None  # why a file's sets 1, 2, ... could not be read

    def stored_normals(self) -> np.ndarray:
        """The normals as stored in the mesh (trimesh's vertex normals where the
        source has none)."""
        if self.vertex_normals is not None:
            return self.vertex_normals
        stored = _file_normals(self.path, self.vertices, self.faces) if self.path else None
        if stored is not None:
            return stored
        if self.source is not None:
            vn = np.asarray(self.source.vertex_normals, np.float64)  # type: ignore[attr-defined]
            if vn.shape == self.vertices.shape:
                return np.where(np.isfinite(vn), vn, 0.0)
        return smooth_normals(self.vertices, self.faces)


def _file_normals(path: str, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray | None:
    """The vertex normals a mesh file stores (OBJ ``vn``, PLY ``nx ny nz``, STL facet
    normals), as stored.

    ``trimesh.load(..., force="mesh")`` drops them; loading without ``force`` keeps
    them, and they are used where that load has the very same vertices."""
    import trimesh

    if path.lower().endswith(".stl"):
        return _stl_facet_normals(path, vertices, faces)

    try:
        m = trimesh.load(path, process=False)
    except Exception:
        return None
    if not isinstance(m, trimesh.Trimesh) or "vertex_normals" not in m._cache.cache:
        return None
    v = np.asarray(m.vertices, np.float64)
    if v.shape != vertices.shape or not np.array_equal(v, vertices):
        return None
    vn = np.asarray(m.vertex_normals, np.float64)
    return np.where(np.isfinite(vn), vn, 0.0)


def _stl_facet_normals(path: str, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray | None:
    """An STL file's facet normals (ASCII or binary) as stored, one per vertex.

    trimesh discards facet normals that disagree with the triangles' winding; its
    STL reader (``trimesh.exchange.stl.load_stl``) returns them as the file has
    them. Loaded with ``process=False`` an STL has three vertices of its own per
    facet, so each vertex takes its facet's normal; where the loaded vertices are
    not exactly the reader's, the file's normals cannot be matched and None is
    returned."""
    from trimesh.exchange.stl import load_stl

    try:
        with open(path, "rb") as f:
            raw = load_stl(f)
    except Exception:
        return None
    normals = np.asarray(raw.get("face_normals", ()), np.float64)
    raw_faces = np.asarray(raw.get("faces", ()), np.int64)
    raw_vertices = np.asarray(raw.get("vertices", ()), np.float64)
    if (
        normals.shape != faces.shape
        or not np.array_equal(raw_faces, faces)
        or not np.array_equal(raw_vertices, vertices)
        or np.bincount(faces.ravel(), minlength=len(vertices)).max(initial=0) != 1
    ):
        return None
    per_vertex = np.zeros_like(vertices)
    per_vertex[faces] = normals[:, None, :]
    return np.where(np.isfinite(per_vertex), per_vertex, 0.0)


def plane(size: float, subdivisions: int) -> Triangles:
    """The scene format's plane: a square of side ``size`` in z = 0 facing +z, cut
    into subdivisions x subdivisions cells of two CCW triangles each."""
    n = subdivisions
    coords = -size / 2.0 + np.arange(n + 1) * (size / n)
    # vertex (i, j) has index i * (n + 1) + j, at x = coords[i], y = coords[j]
    xs, ys = np.meshgrid(coords, coords, indexing="ij")
    vertices = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], axis=1)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    i, j = i.ravel(), j.ravel()

    def v(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a * (n + 1) + b

    t1 = np.stack([v(i, j), v(i + 1, j), v(i + 1, j + 1)], axis=1)
    t2 = np.stack([v(i, j), v(i + 1, j + 1), v(i, j + 1)], axis=1)
    faces = np.stack([t1, t2], axis=1).reshape(-1, 3)
    normals = np.tile([0.0, 0.0, 1.0], (vertices.shape[0], 1))
    # texture coordinates: (0, 0) at (-size/2, -size/2) to (1, 1) at (+size/2, +size/2)
    uv = np.stack([xs.ravel(), ys.ravel()], axis=1) / size + 0.5
    return Triangles(vertices, faces, normals, uv=uv)


class _CreationNormals:
    """trimesh.creation's mesh of a primitive, made on first use of its vertex
    normals (``normals = "mesh"`` on a primitive): the only use of trimesh for a
    primitive, whose triangles :mod:`.primitives` builds without it."""

    def __init__(self, primitive: Primitive) -> None:
        self.primitive = primitive

    @property
    def vertex_normals(self) -> np.ndarray:
        import trimesh.creation as creation

        p = dict(self.primitive.params)
        kind = self.primitive.kind
        if kind == "icosphere":
            m = creation.icosphere(subdivisions=p["subdivisions"], radius=p["radius"])
        elif kind == "uv_sphere":
            m = creation.uv_sphere(radius=p["radius"], count=[p["rings"], p["segments"]])
        elif kind == "box":
            m = creation.box(extents=list(p["extents"]))
        elif kind == "torus":
            m = creation.torus(
                p["major_radius"], p["minor_radius"], p["major_segments"], p["minor_segments"]
            )
        else:
            m = creation.cylinder(radius=p["radius"], height=p["height"], sections=p["segments"])
        return np.asarray(m.vertex_normals, np.float64)


@lru_cache(maxsize=64)
def primitive_triangles(primitive: Primitive) -> Triangles:
    """The triangles of a primitive, exactly as trimesh.creation builds them
    (:mod:`.primitives`, without importing trimesh)."""
    from . import primitives

    p = dict(primitive.params)
    kind = primitive.kind
    if kind == "plane":
        return plane(p["size"], p["subdivisions"])
    if kind == "icosphere":
        v, f = primitives.icosphere(p["subdivisions"], p["radius"])
    elif kind == "uv_sphere":
        v, f = primitives.uv_sphere(p["radius"], (p["rings"], p["segments"]))
    elif kind == "box":
        v, f = primitives.box(tuple(p["extents"]))
    elif kind == "torus":
        v, f = primitives.torus(
            p["major_radius"], p["minor_radius"], p["major_segments"], p["minor_segments"]
        )
    elif kind == "cylinder":
        v, f = primitives.cylinder(p["radius"], p["height"], p["segments"])
    else:  # pragma: no cover - Primitive validates the kind
        raise MeshError("primitive.kind", "a known primitive kind", kind)
    return Triangles(v, f, None, _CreationNormals(primitive))


FileStamp = tuple[str, int, int]
"""(path, mtime_ns, size); (path, -1, -1) for a file that is missing."""

_RESOLVED: dict[FileStamp, tuple[str, ...]] = {}
"""The files trimesh resolved (an OBJ's MTL and images, a glTF's buffers and
images) when it loaded each version of a mesh file."""
_MESHES: dict[tuple[FileStamp, ...], Triangles] = {}
MESH_FILE_CACHE_SIZE = 16


def file_stamp(path: str) -> FileStamp:
    try:
        st = os.stat(path)
    except OSError:
        return (path, -1, -1)
    return (path, st.st_mtime_ns, st.st_size)


def mesh_inputs(path: str) -> tuple[FileStamp, ...]:
    """The stamps of a mesh file and of the files trimesh resolved when it last
    loaded this version of it, as they are now: what says whether it changed."""
    head = file_stamp(path)
    return (head, *(file_stamp(p) for p in _RESOLVED.get(head, ())))


def load_mesh_file(path: str) -> Triangles:
    """A mesh file as stored: ``trimesh.load(path, force="mesh", process=False)``,
    loaded again when the file or a file it refers to (MTL, image) changes."""
    stat = _stat(path)
    head = (path, stat.st_mtime_ns, stat.st_size)
    key = mesh_inputs(path) if head in _RESOLVED else None
    hit = _MESHES.get(key) if key is not None and key[0] == head else None
    if hit is not None:
        return hit
    tri, resolved = _load_mesh(path, stat.st_size)
    if len(_RESOLVED) >= 16 * MESH_FILE_CACHE_SIZE:
        _RESOLVED.clear()
    _RESOLVED[head] = tuple(p for p, _, _ in resolved)
    if len(_MESHES) >= MESH_FILE_CACHE_SIZE:
        _MESHES.pop(next(iter(_MESHES)))
    _MESHES[(head, *resolved)] = tri
    return tri


class _NotRegular(OSError):
    """A file a mesh file refers to that exists and is no regular file (a FIFO, a
    device, a socket): trimesh is kept from opening it, which could block."""


def _recording_resolver(path: str):  # noqa: ANN202
    """trimesh's resolver for files beside ``path``, noting the stamp of every
    file it is asked for (as it is before being read), and refusing to open one
    that :func:`~glsl_fixedfunc.model.inputs.input_file_problem` finds no regular
    file (``refused`` keeps its path; a folder is left to trimesh, whose open
    fails at once)."""
    from trimesh.resolvers import FilePathResolver

    class Recording(FilePathResolver):
        def get(self, name: str):  # noqa: ANN202
            opened = None  # the first that exists is the one trimesh opens
            for candidate in (name.strip(), name.strip().lstrip("/"), os.path.split(name)[-1]):
                full = os.path.join(self.parent, candidate)
                if all(s[0] != full for s in self.stamps):
                    self.stamps.append(file_stamp(full))
                if opened is None and os.path.exists(full):
                    opened = full
            if opened is not None and not os.path.isdir(opened):
                problem = input_file_problem(opened)
                if problem == "not a regular file":
                    self.refused.append(opened)
                    raise _NotRegular(problem)
            return super().get(name)

    r = Recording(path)
    r.stamps = []
    r.refused = []
    return r


_PROBLEM_EXPECTED = {"no such file": "an existing mesh file", "not a regular file": "a mesh file"}


def _stat(path: str) -> os.stat_result:
    problem = input_file_problem(path)
    if problem is not None:
        expected = _PROBLEM_EXPECTED.get(problem, "a readable mesh file")
        raise MeshError("mesh", expected, path, detail=problem)
    return os.stat(path)


def _load_mesh(path: str, size: int) -> tuple[Triangles, tuple[FileStamp, ...]]:
    import trimesh

    if path.lower().endswith(".stl"):
        _check_binary_stl(path, size)
    resolver = _recording_resolver(path)
    try:
        m = trimesh.load(path, force="mesh", process=False, resolver=resolver)
    except _NotRegular:
        pass  # reported below
    except ImportError:  # trimesh guessing the text encoding of what is no text
        lines = _lines_instead(path)  # or a PLY of edges, which trimesh reads with scipy
        if lines is not None:
            return lines, tuple(resolver.stamps)
        kind = os.path.splitext(path)[1].lstrip(".").upper() or "mesh"
        raise MeshError(
            "mesh", "a mesh file trimesh can read", path, detail=f"not a valid {kind} file"
        ) from None
    except Exception as e:  # trimesh raises many kinds of errors for bad files
        lines = _lines_instead(path)
        if lines is not None:
            return lines, tuple(resolver.stamps)
        raise MeshError(
            "mesh", "a mesh file trimesh can read", path, detail=f"{type(e).__name__}: {e}"
        ) from None
    if resolver.refused:  # whether or not trimesh went on without it
        raise MeshError(
            "mesh",
            "a mesh file whose material and image files are regular files",
            path,
            detail=f"{resolver.refused[0]}: not a regular file",
        )
    if len(getattr(m, "faces", ())) == 0 and has_lines_or_points(path):
        # no faces: the file's own lines and points (trimesh keeps neither)
        lines = file_lines(path)
        if lines is None:
            raise MeshError("mesh", "a mesh with at least one triangle, line or point", path)
        return lines, tuple(resolver.stamps)
    tri = triangles_from_trimesh(m, path, path)
    if path.lower().endswith(".ply"):
        tri = _ply_extras(path, tri)
    if _is_gltf(path):
        sets, problem = gltf_uv_sets(path, tri.uv)
        tri = replace(tri, uv_sets=sets, uv_sets_problem=problem)
    return tri, tuple(resolver.stamps)


def _ply_extras(path: str, tri: Triangles) -> Triangles:
    """A PLY file's texture coordinate sets 1, 2, ... (vertex properties ``s1 t1``,
    ``s2 t2``, ... beside set 0's ``s t``), which trimesh does not read; read in
    the file's vertex order, which trimesh keeps (``process=False``)."""
    props = ply_header_properties(path)
    if props.get("red") in FLOAT_TYPES and len(tri.vertices):
        tri = _ply_float_colors(path, tri)
    names = []
    for k in range(1, MAX_UV_SETS):
        if f"s{k}" not in props or f"t{k}" not in props:
            break
        names += [f"s{k}", f"t{k}"]
    if not names or tri.uv is None:
        return tri
    cols = ply_vertex_columns(path, tuple(names))
    sets = []
    for k in range(1, len(names) // 2 + 1):
        a = np.stack([cols[f"s{k}"], cols[f"t{k}"]], axis=1).astype(np.float64)
        if a.shape[0] != len(tri.vertices):
            return replace(
                tri,
                uv_sets_problem=f"{a.shape[0]} rows of s{k} t{k} for {len(tri.vertices)} vertices",
            )
        check_numbers(a, path, "texture coordinates", f"s{k} t{k} row")
        sets.append(a)
    return replace(tri, uv_sets=tuple(sets))


MAX_UV_SETS = 8
FLOAT_TYPES = ("float", "float32", "double", "float64")
"""PLY property types of floating point."""


def _ply_float_colors(path: str, tri: Triangles) -> Triangles:
    """A PLY file's float ``red green blue [alpha]`` as they are (in [0, 1]), where
    trimesh rounds them to 8 bits: the current color of each vertex as
    glColorPointer with GL_FLOAT gives it (OpenGL 2.1 table 2.9: no conversion)."""
    cols = ply_vertex_columns(path, ("red", "green", "blue", "alpha"))
    if any(c not in cols for c in ("red", "green", "blue")):
        return tri
    n = len(tri.vertices)
    alpha = cols.get("alpha", np.ones(n))
    c = np.stack([cols["red"], cols["green"], cols["blue"], alpha], axis=1).astype(np.float64)
    if c.shape[0] != n:
        return tri
    check_numbers(c, path, "vertex colors", "color row")
    if c.min() < 0.0 or c.max() > 1.0:
        raise MeshError("mesh", "float vertex colors in [0, 1]", path)
    return replace(tri, colors=c)


def _lines_instead(path: str) -> Triangles | None:
    """Where trimesh fails on an OBJ or PLY file: its lines and points, if it has
    some and no faces (which only trimesh reads); None otherwise, and then the
    failure is trimesh's."""
    if not has_lines_or_points(path):
        return None
    try:
        data = read_line_data(path)
    except MeshError:
        return None
    if data is None or data.faces or (data.lines is None and data.points is None):
        return None
    return file_lines(path)


def file_lines(path: str) -> Triangles | None:
    """The lines and points of the mesh file ``path`` over its own vertex list
    (:mod:`.line_files`), as Triangles without faces; None where the file has no
    vertices or is of a kind that holds no lines."""
    data = read_line_data(path)
    if data is None or len(data.vertices) == 0:
        return None
    check_numbers(data.vertices, path, "vertex coordinates", "vertex")
    if data.normals is not None:
        check_numbers(data.normals, path, "vertex normals", "normal")
    return Triangles(
        data.vertices,
        np.zeros((0, 3), np.int64),
        data.normals,
        None,
        path,
        data.colors,
        lines=data.lines,
        points=data.points,
    )


def _check_binary_stl(path: str, size: int) -> None:
    """A binary STL is an 80-byte header, a triangle count n and n records of 50
    bytes; one shorter than its count says is truncated. (A file that starts with
    ``solid`` is taken for ASCII STL unless its size fits the binary layout.)"""
    try:
        with open(path, "rb") as f:
            head = f.read(84)
    except OSError:
        return  # reported by the load
    if len(head) < 84 or head[:5].lower() == b"solid":
        return
    count = int.from_bytes(head[80:84], "little")
    needed = 84 + 50 * count
    if size < needed:
        raise MeshError(
            "mesh",
            "a valid STL file",
            path,
            detail=f"a truncated binary STL: its header counts {count:,} triangles "
            f"({needed:,} bytes), the file has {size:,} bytes",
        )


def triangles_from_trimesh(m: object, what: str | None, path: str | None = None) -> Triangles:
    """The triangles of a loaded or in-memory ``trimesh.Trimesh``, as stored.

    The one conversion for mesh files and meshes given in memory, so that both
    draw the same. ``what`` names the mesh in errors (its file, or a description
    of the object given); ``path`` is the file, for the normals it stores.
    """
    vertices = np.asarray(getattr(m, "vertices", np.zeros((0, 3))), np.float64)
    faces = np.asarray(getattr(m, "faces", np.zeros((0, 3))), np.int64)
    check_triangles(vertices, faces, what)
    colors, uv, image = visual_arrays(getattr(m, "visual", None), len(vertices))
    if uv is not None:  # refused as a Mesh refuses the same array
        check_numbers(uv, what, "texture coordinates", "uv row")
        colors = attribute_colors(m, len(vertices))
    return Triangles(vertices, faces, None, m, path, colors, uv, image)


def attribute_colors(m: object, count: int) -> np.ndarray | None:
    """The per-vertex colors of a textured trimesh, which a TextureVisuals cannot
    hold: trimesh's OBJ reader (``v x y z r g b`` beside ``vt``) and PLY reader
    (``red green blue [alpha]`` beside ``s t``, ``u v`` or ``texture_u
    texture_v``) keep them in ``vertex_attributes["color"]``, as
    :meth:`~glsl_fixedfunc.model.mesh.Mesh.to_trimesh` does. Converted to 8 bits
    as a ColorVisuals converts them (floats in [0, 1] rounded), then / 255 as
    :func:`visual_arrays` gives a ColorVisuals' colors; None where there are none."""
    attributes = getattr(m, "vertex_attributes", None)
    try:
        raw = attributes.get("color") if attributes is not None else None
    except Exception:
        return None
    if raw is None:
        return None
    a = np.array(raw)
    if (
        a.ndim != 2
        or a.shape[0] != count
        or a.shape[1] not in (3, 4)
        or a.dtype.kind not in "uif"
        or count == 0
    ):
        return None
    from trimesh.visual.color import to_rgba

    return to_rgba(a).astype(np.float64) / 255.0


def visual_arrays(visual: object, count: int) -> tuple[np.ndarray | None, ...]:
    """(colors, uv, image) of a trimesh visual for ``count`` vertices.

    Colors: a ColorVisuals of kind "vertex" (PLY ``red green blue [alpha]``, OBJ
    ``v x y z r g b``), its 8-bit values / 255 as glColorPointer with
    GL_UNSIGNED_BYTE normalizes them (OpenGL 2.1 table 2.9). Texture coordinates and
    image: a TextureVisuals' ``uv`` and its material's image (SimpleMaterial's
    ``image``, PBRMaterial's ``baseColorTexture``); the single-color image trimesh
    makes up for a mesh without a material of its own is not an image of the mesh.
    """
    colors = uv = image = None
    kind = getattr(visual, "kind", None)
    if kind == "vertex" and hasattr(visual, "vertex_colors"):
        vc = np.asarray(visual.vertex_colors)
        if vc.ndim == 2 and vc.shape[0] == count and vc.shape[1] in (3, 4):
            vc = vc.astype(np.float64)
            if vc.shape[1] == 3:
                vc = np.hstack([vc, np.full((count, 1), 255.0)])
            colors = vc / 255.0
    elif kind == "texture":
        raw = getattr(visual, "uv", None)
        if raw is not None:
            a = np.asarray(raw, np.float64)
            if a.ndim == 2 and a.shape[0] == count and a.shape[1] >= 2:
                uv = a[:, :2]
        image = _material_image(getattr(visual, "material", None))
    return colors, uv, image


def _material_image(material: object) -> object:
    """The image a trimesh material really has, or None."""
    if material is None:
        return None
    image = getattr(material, "image", None)
    if image is None:
        image = getattr(material, "baseColorTexture", None)
    if image is None:
        return None
    from PIL import ImageFile

    if not isinstance(image, ImageFile.ImageFile):
        from trimesh.visual.material import color_image

        placeholder = color_image()
        if image.size == placeholder.size and np.array_equal(
            np.asarray(image.convert("RGBA")), np.asarray(placeholder.convert("RGBA"))
        ):
            return None
    return image


def check_triangles(vertices: np.ndarray, faces: np.ndarray, what: str | None) -> None:
    """Raise MeshError unless ``vertices`` (V, 3) and ``faces`` (F >= 1, 3) make
    finite triangles whose indices name existing vertices."""
    if (
        vertices.ndim != 2
        or faces.ndim != 2
        or len(faces) == 0
        or vertices.shape[1] != 3
        or faces.shape[1] != 3
    ):
        raise MeshError("mesh", "a mesh with at least one triangle", what)
    check_numbers(vertices, what, "vertex coordinates", "vertex")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise MeshError("mesh", "faces that index existing vertices", what)


def check_numbers(a: np.ndarray, what: str | None, noun: str, row: str) -> None:
    """Raise MeshError (key ``mesh``, naming the mesh ``what``, the row and its
    value) unless every value of the (N, k) array ``a`` is finite and within
    float32, in which everything is drawn (as scene files refuse such numbers)."""
    finite = np.isfinite(a).all(axis=1)
    if not finite.all():
        bad = int(np.argmin(finite))
        raise MeshError("mesh", f"finite {noun}", what, detail=f"{row} {bad} is NaN or infinite")
    fits = fits_float32(a)
    if not fits.all():
        bad = int(np.argmin(fits.all(axis=1)))
        value = float(a[bad][~fits[bad]][0])
        raise MeshError(
            "mesh", f"{noun} {FLOAT32_EXPECTED}", what, detail=f"{row} {bad} has {value:g}"
        )


def face_unit_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The unit normal of each triangle (right-handed, CCW front); zero for a
    triangle of zero area, which has no normal."""
    v = vertices[faces]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(length > 0.0, n / np.where(length > 0.0, length, 1.0), 0.0)
    return unit


def smooth_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Per vertex: the sum of the unit normals of the faces around it, normalized
    (zero where that sum is zero)."""
    fn = face_unit_normals(vertices, faces)
    acc = np.zeros_like(vertices, dtype=np.float64)
    for k in range(3):
        np.add.at(acc, faces[:, k], fn)
    length = np.linalg.norm(acc, axis=1, keepdims=True)
    return np.where(length > 0.0, acc / np.where(length > 0.0, length, 1.0), 0.0)


def object_triangles(obj: Object) -> Triangles:
    if obj.primitive is not None:
        return primitive_triangles(obj.primitive)
    assert obj.mesh is not None
    if isinstance(obj.mesh, str):
        return load_mesh_file(obj.mesh)
    return memory_triangles(obj.mesh)


_memory: dict[int, tuple[weakref.ref, int, Triangles]] = {}
"""Triangles of in-memory trimeshes by id: a weak reference to the trimesh, its
content hash when converted, the triangles."""


def memory_triangles(mesh: object) -> Triangles:
    """The triangles of a :class:`~glsl_fixedfunc.model.mesh.Mesh` or a ``trimesh.Trimesh``,
    through :func:`triangles_from_trimesh` as for a mesh file.

    Kept as long as the mesh lives and no longer: on the Mesh itself (it cannot
    change), or for a Trimesh by id with a weak reference, redone when trimesh's
    content hash says the mesh was changed in place. The triangles refer to a
    Trimesh given directly only weakly, so that caching never keeps it alive.
    """
    if isinstance(mesh, Mesh):
        tri = mesh.__dict__.get("_triangles")
        if tri is None:
            tri = _mesh_triangles(mesh)
            object.__setattr__(mesh, "_triangles", tri)
        return tri
    key = id(mesh)
    content = hash(mesh)
    hit = _memory.get(key)
    if hit is not None and hit[0]() is mesh and hit[1] == content:
        return hit[2]
    tri = triangles_from_trimesh(mesh, None)  # type: ignore[arg-type]
    tri = replace(tri, source=weakref.proxy(mesh))
    _memory[key] = (weakref.ref(mesh, lambda _, key=key: _memory.pop(key, None)), content, tri)
    return tri


def _mesh_triangles(mesh: Mesh) -> Triangles:
    """A Mesh's triangles through its Trimesh, with its lines, points and edge
    flags (with both colors and uv, both from the Mesh's arrays); a Mesh without
    faces directly from its arrays (colors / 255 as a trimesh's vertex colors
    give them, texture coordinates and image as given)."""
    extra = {
        "lines": mesh.lines,
        "points": mesh.points,
        "edge_flags": mesh.edge_flags,
        "uv_sets": mesh.uv_sets,
    }
    if len(mesh.faces):
        tri = replace(triangles_from_trimesh(mesh.to_trimesh(), None), **extra)
        if mesh.colors is not None and mesh.uv is not None:
            # both: from the Mesh's own arrays, whatever its trimesh holds of them
            colors = mesh.colors.astype(np.float64) / 255.0
            tri = replace(tri, colors=colors, uv=np.asarray(mesh.uv, np.float64))
        return tri
    colors = None if mesh.colors is None else mesh.colors.astype(np.float64) / 255.0
    return Triangles(
        np.asarray(mesh.vertices, np.float64),
        np.zeros((0, 3), np.int64),
        mesh.normals,
        None,
        None,
        colors,
        mesh.uv,
        mesh.texture,
        **extra,
    )


LINE_MODES = ("lines", "line_strip", "line_loop")
"""The draw modes that read a mesh's line indices."""

_file_lines: weakref.WeakKeyDictionary[Triangles, Triangles | None] = weakref.WeakKeyDictionary()
"""The lines and points of a mesh file that has faces too, by its Triangles (so
read again when the file changes and its Triangles are loaded anew)."""


def draw_mode(obj: Object, tri: Triangles) -> str:
    """What ``obj`` draws of ``tri``: its ``draw``, else triangles where the mesh
    has faces, lines where it has lines, points otherwise."""
    if obj.draw is not None:
        return obj.draw
    if len(tri.faces):
        return "triangles"
    return "lines" if tri.lines is not None else "points"


def _mesh_name(obj: Object) -> object:
    kind = obj.primitive.kind if obj.primitive is not None else ""
    return obj.mesh if obj.mesh is not None else f'primitive "{kind}"'


def object_geometry(obj: Object) -> tuple[Triangles, str]:
    """The geometry ``obj`` draws and its mode: for lines, a mesh file's own lines
    where trimesh read its faces (:func:`file_lines`). A MeshError naming
    ``draw`` where the mesh has nothing of the kind asked for."""
    tri = object_triangles(obj)
    mode = draw_mode(obj, tri)
    if mode in LINE_MODES and tri.lines is None and isinstance(obj.mesh, str) and len(tri.faces):
        if tri not in _file_lines:
            _file_lines[tri] = file_lines(obj.mesh)
        lines = _file_lines[tri]
        if lines is not None and lines.lines is not None:
            tri = lines
    if mode == "triangles" and not len(tri.faces):
        raise MeshError(
            "draw",
            'a mesh with faces for draw = "triangles"',
            _mesh_name(obj),
            detail="the mesh has lines or points only",
        )
    if mode in LINE_MODES and tri.lines is None:
        raise MeshError(
            "draw",
            f'a mesh with lines for draw = "{mode}" (Mesh(lines=...), OBJ l elements, PLY edges)',
            _mesh_name(obj),
            detail="the mesh has none",
        )
    return tri, mode


def build_mesh(obj: Object, shading: str) -> VertexArrays:
    """The vertex arrays an object is drawn with, for its effective shading mode:
    with the mesh's vertex colors unless ``vertex_colors = "none"``, and with its
    texture coordinates where the object has a texture."""
    tri, mode = object_geometry(obj)
    colors = obj.vertex_colors == "mesh" and tri.colors is not None
    reading = [(i, t) for i, t in obj.units() if t.reads_coordinates]
    textured = bool(reading)
    available = 0 if tri.uv is None else 1 + len(tri.uv_sets)
    for i, t in reading:
        if t.uv_set >= available and t.uv_set > 0 and tri.uv_sets_problem is not None:
            raise MeshError(
                f"textures[{i}].uv_set",
                f"a mesh file whose texture coordinate set {t.uv_set} (glTF "
                f"TEXCOORD_{t.uv_set}) can be read",
                _mesh_name(obj),
                detail=tri.uv_sets_problem,
            )
        if t.uv_set >= available:
            key = "texture" if i == 0 and t.uv_set == 0 else f"textures[{i}].uv_set"
            raise MeshError(
                key,
                "texture coordinates for a textured object (OBJ vt, PLY s/t or u/v, glTF "
                'TEXCOORD_0; of the primitives only "plane" has them; or texgen)'
                if t.uv_set == 0
                else f"a mesh with texture coordinate set {t.uv_set} (Mesh(uv=[...]) "
                "with several sets)",
                _mesh_name(obj),
                detail="the mesh has none" if available == 0 else f"the mesh has {available}",
            )
    if mode != "triangles":
        return _build_lines_points(tri, mode, obj, colors, textured)
    built = _build(tri, obj.normal_source(shading), colors, textured)
    outlined = obj.polygon_mode_front != "fill" or obj.polygon_mode_back != "fill"
    if tri.edge_flags is not None and outlined:
        return _with_edge_flags(tri, built)
    return built


def _with_edge_flags(tri: Triangles, built: VertexArrays) -> VertexArrays:
    """``built`` with three vertices of its own per triangle, each with its corner
    and its triangle's edge flags (see :class:`VertexArrays`)."""
    cache = _mesh_cache.setdefault(tri, {})
    key = ("edge_flags", id(built))
    hit = cache.get(key)
    if hit is not None and hit.positions.shape[0] == built.indices.size:
        return hit
    corners = built.indices.reshape(-1)
    count = len(built.indices)

    def expand(a: np.ndarray | None) -> np.ndarray | None:
        return None if a is None else np.ascontiguousarray(a[corners])

    assert tri.edge_flags is not None
    flags = tri.edge_flags[tri.faces].astype(np.float32)  # (F, 3): the corners' flags
    mesh = VertexArrays(
        expand(built.positions),  # type: ignore[arg-type]
        expand(built.normals),  # type: ignore[arg-type]
        np.arange(3 * count, dtype=np.uint32).reshape(-1, 3),
        expand(built.colors),
        expand(built.uv),
        edge_corner=np.tile(np.eye(3, dtype=np.float32), (count, 1)),
        edge_flags=np.ascontiguousarray(np.repeat(flags, 3, axis=0)),
        **{name: expand(getattr(built, name)) for name in UV_FIELDS},
    )
    cache[key] = mesh
    return mesh


def _build_lines_points(
    tri: Triangles, mode: str, obj: Object, with_colors: bool, with_uv: bool
) -> VertexArrays:
    """The vertex arrays of ``tri``'s points or lines: every vertex, indexed by the
    line indices (or the point indices, or every vertex in order, for points).

    A vertex's normal (section 2.7): the mesh's own where it has them
    (``normals`` "mesh" or unset), else the smooth vertex normals of its faces
    (``normals`` "smooth", or unset for a mesh with faces), else the object's
    current normal ``normal`` for every vertex. Faceted normals belong to
    triangles and are refused."""
    if obj.normals == "faceted":
        raise MeshError(
            "normals",
            f'"smooth" or "mesh" for an object drawn as {mode} (faceted normals are per triangle)',
            "faceted",
        )
    normal = tuple(obj.normal)
    built = _mesh_cache.setdefault(tri, {})
    key = (mode, obj.normals, with_colors, with_uv, normal)
    hit = built.get(key)
    if hit is not None:
        return hit
    vertices, faces = tri.vertices, tri.faces
    stored = tri.vertex_normals
    if stored is None and len(faces) and obj.normals == "mesh":
        stored = tri.stored_normals()
    current = False
    if stored is not None and obj.normals != "smooth":
        normals = stored
        check_numbers(normals, tri.path, "vertex normals", "normal")
    elif len(faces):
        normals = smooth_normals(vertices, faces)
    else:
        normals = np.tile(np.asarray(normal, np.float64), (len(vertices), 1))
        current = True
    if mode in LINE_MODES:
        indices = tri.lines
    elif tri.points is not None:
        indices = tri.points
    else:
        indices = np.arange(len(vertices))
    colors = tri.colors if with_colors else None
    uv = tri.uv if with_uv else None
    mesh = VertexArrays(
        np.ascontiguousarray(vertices, dtype=np.float32),
        np.ascontiguousarray(normals, dtype=np.float32),
        np.ascontiguousarray(indices, dtype=np.uint32),
        None if colors is None else np.ascontiguousarray(colors, dtype=np.float32),
        None if uv is None else np.ascontiguousarray(uv, dtype=np.float32),
        mode=mode,
        current_normal=current,
        **_more_uv(tri.uv_sets if with_uv else (), None),
    )
    built[key] = mesh
    return mesh


_mesh_cache: weakref.WeakKeyDictionary[Triangles, dict[tuple[object, ...], VertexArrays]] = (
    weakref.WeakKeyDictionary()
)
"""The vertex arrays built from each Triangles, kept as long as the Triangles live."""


def _build(
    tri: Triangles, source: str, with_colors: bool = False, with_uv: bool = False
) -> VertexArrays:
    built = _mesh_cache.setdefault(tri, {})
    key = (source, with_colors, with_uv)
    hit = built.get(key)
    if hit is not None:
        return hit
    vertices, faces = tri.vertices, tri.faces
    colors = tri.colors if with_colors else None
    uv = tri.uv if with_uv else None
    if source == "faceted":
        fn = face_unit_normals(vertices, faces)
        positions = vertices[faces].reshape(-1, 3)
        normals = np.repeat(fn, 3, axis=0)
        indices = np.arange(positions.shape[0], dtype=np.uint32).reshape(-1, 3)
        # each corner keeps its vertex's color and texture coordinates
        colors = colors[faces].reshape(-1, 4) if colors is not None else None
        uv = uv[faces].reshape(-1, 2) if uv is not None else None
    else:
        if source == "mesh":
            normals = tri.stored_normals()
            check_numbers(normals, tri.path, "vertex normals", "normal")
        else:
            normals = smooth_normals(vertices, faces)
        positions = vertices
        indices = faces.astype(np.uint32)
    mesh = VertexArrays(
        np.ascontiguousarray(positions, dtype=np.float32),
        np.ascontiguousarray(normals, dtype=np.float32),
        np.ascontiguousarray(indices, dtype=np.uint32),
        None if colors is None else np.ascontiguousarray(colors, dtype=np.float32),
        None if uv is None else np.ascontiguousarray(uv, dtype=np.float32),
        **_more_uv(tri.uv_sets if with_uv else (), faces if source == "faceted" else None),
    )
    built[key] = mesh
    return mesh


def _more_uv(sets: tuple[np.ndarray, ...], faces: np.ndarray | None) -> dict[str, np.ndarray]:
    """VertexArrays' ``uv1`` .. of texture coordinate sets 1, 2, ...: per vertex, or
    per corner of ``faces`` (faceted normals give each corner a vertex of its own)."""
    out = {}
    for k, a in enumerate(sets, start=1):
        a = a[faces].reshape(-1, 2) if faces is not None else a
        out[f"uv{k}"] = np.ascontiguousarray(a, dtype=np.float32)
    return out


# -- glTF's texture coordinate sets 1, 2, ... -----------------------------------
#
# trimesh reads a glTF primitive's TEXCOORD_0 alone (into TextureVisuals.uv); the
# other sets are read here from the file's accessors, in the vertex order of
# trimesh's concatenated mesh, which is checked against its TEXCOORD_0.

GLTF_SUFFIXES = (".glb", ".gltf")
_GLB_MAGIC = b"glTF"
_GLB_JSON = 0x4E4F534A
_GLB_BIN = 0x004E4942
_GLTF_TRIANGLES = (4, 5)  # TRIANGLES and TRIANGLE_STRIP: the primitives trimesh keeps
_TEXCOORD_TYPES = {5126: ("<f4", None), 5121: ("u1", 255.0), 5123: ("<u2", 65535.0)}
"""The accessor component types glTF 2.0 allows for TEXCOORD_n (section 3.7.2.1:
float, and unsigned byte and short normalized) and the divisor of the normalized."""
_COMPONENT_SIZES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
_INDEX_TYPES = {5121: "u1", 5123: "<u2", 5125: "<u4"}


def _is_gltf(path: str) -> bool:
    return path.lower().endswith(GLTF_SUFFIXES)


class _GltfProblem(Exception):
    """What keeps a file's texture coordinate sets 1, 2, ... from being read."""


def gltf_uv_sets(path: str, uv: np.ndarray | None) -> tuple[tuple[np.ndarray, ...], str | None]:
    """The texture coordinate sets 1, 2, ... (TEXCOORD_1, ...) of the glTF or GLB
    file ``path``, per vertex of the mesh trimesh loaded from it, whose set 0 is
    ``uv`` (TEXCOORD_0 with v flipped to a bottom-left origin); each flipped the
    same way. Returns (sets, None), or ((), why) where the file has such sets that
    cannot be matched to trimesh's vertices or read; ((), None) where it has none."""
    try:
        return _gltf_uv_sets(path, uv), None
    except _GltfProblem as e:
        return (), str(e)
    except (KeyError, IndexError, TypeError, ValueError, AttributeError) as e:
        return (), f"its JSON is not valid glTF ({type(e).__name__}: {e})"


def _gltf_uv_sets(path: str, uv: np.ndarray | None) -> tuple[np.ndarray, ...]:
    import json

    doc, binary = _gltf_document(path)
    try:
        gltf = json.loads(doc)
    except ValueError as e:
        raise _GltfProblem(f"its JSON cannot be read ({e})") from None
    if not isinstance(gltf, dict):
        raise _GltfProblem("its JSON is not an object")
    meshes = gltf.get("meshes") or []
    count = 0
    for mesh in meshes:
        for prim in mesh.get("primitives", []) if isinstance(mesh, dict) else []:
            attrs = prim.get("attributes", {}) if isinstance(prim, dict) else {}
            while f"TEXCOORD_{count + 1}" in attrs:
                count += 1
    if count == 0:
        return ()
    if uv is None:
        raise _GltfProblem(
            "trimesh loaded no TEXCOORD_0 (it reads texture coordinates of primitives "
            "with a material only)"
        )
    reader = _Accessors(gltf, binary, path)
    problems = []
    for order in _primitive_orders(gltf):
        prims = [p for p in order if p.get("mode", 4) in _GLTF_TRIANGLES]
        sizes = [reader.count(p["attributes"]["POSITION"]) for p in prims]
        if sum(sizes) != len(uv):
            problems.append(f"{sum(sizes)} vertices in the file's primitives, {len(uv)} loaded")
            continue
        first = [reader.texcoord(p, 0, n) for p, n in zip(prims, sizes, strict=True)]
        if any(a is None for a in first):
            problems.append("a primitive has no TEXCOORD_0")
            continue
        set0 = np.concatenate(first)
        if not np.allclose(set0, uv, rtol=0.0, atol=1e-6):
            problems.append("trimesh's TEXCOORD_0 is not the file's, in the file's order")
            continue
        sets = []
        for k in range(1, count + 1):
            parts = [reader.texcoord(p, k, n) for p, n in zip(prims, sizes, strict=True)]
            if any(a is None for a in parts):
                raise _GltfProblem(f"a primitive has no TEXCOORD_{k} where another has")
            a = np.concatenate(parts)
            check_numbers(a, path, f"TEXCOORD_{k} texture coordinates", "uv row")
            sets.append(a)
        return tuple(sets)
    raise _GltfProblem(
        "the vertices trimesh loaded do not follow the file's primitives ("
        + "; ".join(dict.fromkeys(problems))
        + ")"
    )


def _gltf_document(path: str) -> tuple[bytes, bytes | None]:
    """The JSON of a glTF or GLB file and, for a GLB, its BIN chunk."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise _GltfProblem(e.strerror or type(e).__name__) from None
    if data[:4] != _GLB_MAGIC:
        return data, None
    if len(data) < 20:
        raise _GltfProblem("a GLB shorter than its header")
    offset, doc, binary = 12, None, None
    while offset + 8 <= len(data):
        size = int.from_bytes(data[offset : offset + 4], "little")
        kind = int.from_bytes(data[offset + 4 : offset + 8], "little")
        chunk = data[offset + 8 : offset + 8 + size]
        if len(chunk) != size:
            raise _GltfProblem("a truncated GLB chunk")
        if kind == _GLB_JSON and doc is None:
            doc = chunk
        elif kind == _GLB_BIN and binary is None:
            binary = chunk
        offset += 8 + size
    if doc is None:
        raise _GltfProblem("a GLB without a JSON chunk")
    return doc, binary


def _primitive_orders(gltf: dict) -> list[list[dict]]:
    """The primitives the file's scene draws, one entry per instance, in the orders
    trimesh may concatenate them in: its nodes depth first and breadth first from
    the scene's roots, and every mesh once in the file's order."""
    nodes = gltf.get("nodes") or []
    meshes = gltf.get("meshes") or []

    def prims(node: int) -> list[dict]:
        n = nodes[node] if isinstance(node, int) and 0 <= node < len(nodes) else {}
        m = n.get("mesh") if isinstance(n, dict) else None
        if isinstance(m, int) and 0 <= m < len(meshes):
            return list(meshes[m].get("primitives", []))
        return []

    def children(node: int) -> list[int]:
        n = nodes[node] if isinstance(node, int) and 0 <= node < len(nodes) else {}
        return list(n.get("children", [])) if isinstance(n, dict) else []

    scenes = gltf.get("scenes") or []
    index = gltf.get("scene", 0)
    scene = scenes[index] if isinstance(index, int) and 0 <= index < len(scenes) else {}
    roots = list(scene.get("nodes", [])) if isinstance(scene, dict) else []
    orders = []
    if roots:
        depth: list[dict] = []
        stack = list(reversed(roots))
        seen = 0
        while stack and seen < 100_000:
            node = stack.pop()
            seen += 1
            depth += prims(node)
            stack += reversed(children(node))
        breadth: list[dict] = []
        queue, seen = list(roots), 0
        while queue and seen < 100_000:
            node = queue.pop(0)
            seen += 1
            breadth += prims(node)
            queue += children(node)
        orders += [depth, breadth]
    orders.append([p for m in meshes for p in m.get("primitives", [])])
    keys = [[id(p) for p in o] for o in orders]
    return [o for i, o in enumerate(orders) if keys[i] not in keys[:i]]


class _Accessors:
    """A glTF file's accessors, read from its buffers (the GLB's BIN chunk, data
    URIs or files beside it)."""

    def __init__(self, gltf: dict, binary: bytes | None, path: str) -> None:
        self.gltf = gltf
        self.binary = binary
        self.folder = os.path.dirname(path)
        self.buffers: dict[int, bytes] = {}

    def _accessor(self, index: object) -> dict:
        accessors = self.gltf.get("accessors") or []
        if not isinstance(index, int) or not 0 <= index < len(accessors):
            raise _GltfProblem(f"no accessor {index}")
        return accessors[index]

    def count(self, index: object) -> int:
        return int(self._accessor(index).get("count", 0))

    def texcoord(self, prim: dict, k: int, vertices: int) -> np.ndarray | None:
        """TEXCOORD_k of a primitive, float64 (vertices, 2) with v flipped; None
        where the primitive has none."""
        index = prim.get("attributes", {}).get(f"TEXCOORD_{k}")
        if index is None:
            return None
        acc = self._accessor(index)
        kind = acc.get("componentType")
        if kind not in _TEXCOORD_TYPES or acc.get("type") != "VEC2":
            raise _GltfProblem(
                f"TEXCOORD_{k} is a {acc.get('type')} of component type {kind}: glTF "
                "allows VEC2 of float (5126), normalized unsigned byte (5121) or short (5123)"
            )
        if kind != 5126 and not acc.get("normalized", False):
            raise _GltfProblem(f"TEXCOORD_{k} of component type {kind} is not normalized")
        if acc.get("count") != vertices:
            raise _GltfProblem(
                f"TEXCOORD_{k} has {acc.get('count')} entries for {vertices} vertices"
            )
        dtype, divisor = _TEXCOORD_TYPES[kind]
        a = self._read(acc, np.dtype(dtype), 2)
        a = a.astype(np.float64)
        if divisor is not None:
            a = a / divisor
        a[:, 1] = 1.0 - a[:, 1]  # glTF's origin is the image's top-left (as trimesh flips)
        return a

    def _read(self, acc: dict, dtype: np.dtype, width: int) -> np.ndarray:
        count = int(acc["count"])
        if "bufferView" in acc:
            out = self._view(acc["bufferView"], int(acc.get("byteOffset", 0)), dtype, width, count)
        else:
            out = np.zeros((count, width), dtype)
        sparse = acc.get("sparse")
        if sparse:
            n = int(sparse["count"])
            ind = sparse["indices"]
            kind = _INDEX_TYPES.get(ind.get("componentType"))
            if kind is None:
                raise _GltfProblem("a sparse accessor with indices of no index type")
            where = self._view(
                ind["bufferView"], int(ind.get("byteOffset", 0)), np.dtype(kind), 1, n
            ).ravel()
            values = sparse["values"]
            new = self._view(
                values["bufferView"], int(values.get("byteOffset", 0)), dtype, width, n
            )
            if len(where) and where.max() >= count:
                raise _GltfProblem("a sparse accessor's index beyond its count")
            out = out.copy()
            out[where.astype(np.int64)] = new
        return out

    def _view(self, index: object, offset: int, dtype: np.dtype, width: int, count: int):  # noqa: ANN202
        views = self.gltf.get("bufferViews") or []
        if not isinstance(index, int) or not 0 <= index < len(views):
            raise _GltfProblem(f"no bufferView {index}")
        view = views[index]
        data = self._buffer(view.get("buffer"))
        start = int(view.get("byteOffset", 0)) + offset
        element = dtype.itemsize * width
        stride = int(view.get("byteStride", element) or element)
        end = start + stride * (count - 1) + element if count else start
        if (
            start < 0
            or end > int(view.get("byteOffset", 0)) + int(view["byteLength"])
            or end > len(data)
        ):
            raise _GltfProblem(f"an accessor beyond the end of bufferView {index}")
        if count == 0:
            return np.zeros((0, width), dtype)
        return (
            np.lib.stride_tricks.as_strided(
                np.frombuffer(data, np.uint8, end - start, start).view(np.uint8),
                shape=(count, element),
                strides=(stride, 1),
            )
            .copy()
            .view(dtype)
            .reshape(count, width)
        )

    def _buffer(self, index: object) -> bytes:
        if index in self.buffers:
            return self.buffers[index]
        buffers = self.gltf.get("buffers") or []
        if not isinstance(index, int) or not 0 <= index < len(buffers):
            raise _GltfProblem(f"no buffer {index}")
        uri = buffers[index].get("uri")
        if uri is None:
            if index != 0 or self.binary is None:
                raise _GltfProblem(f"buffer {index} has no data")
            data = self.binary
        elif uri.startswith("data:"):
            import base64

            head, _, payload = uri.partition(",")
            if not head.endswith(";base64"):
                raise _GltfProblem(f"buffer {index}: a data URI that is not base64")
            data = base64.b64decode(payload)
        else:
            from urllib.parse import unquote

            full = os.path.join(self.folder, unquote(uri))
            problem = input_file_problem(full)
            if problem is not None:
                raise _GltfProblem(f"buffer {index} ({uri}): {problem}")
            with open(full, "rb") as f:
                data = f.read()
        self.buffers[index] = data
        return data
