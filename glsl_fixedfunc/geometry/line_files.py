"""Lines and points of mesh files: OBJ ``l`` and ``p`` elements, PLY ``edge``
elements, and files of vertices alone (a point cloud).

trimesh reads a mesh file's faces (:mod:`.triangles`) but not its lines: an OBJ
file's ``l`` elements are dropped (a file of lines alone loads as a point cloud
of its vertices), and a PLY file with an ``edge`` element fails to load without
scipy. What an object draws as lines or points is therefore read here, with the
file's own vertex list in the file's order, which is what the indices of ``l``,
``p`` and ``edge`` refer to:

- OBJ: ``v x y z [r g b]`` (colors in [0, 1]), ``vn`` where there is one per
  vertex, ``l a b c ...`` polylines (as segments a-b, b-c, ...; ``a/t`` takes
  the vertex index; negative indices count back from the last vertex read), ``p a
  b ...`` points;
- PLY (ASCII or binary, through trimesh's own PLY element reader): the vertex
  element's ``x y z``, ``nx ny nz`` and ``red green blue [alpha]``, the ``edge``
  element's ``vertex1 vertex2``.

Colors are 8 bits per channel, as trimesh and :class:`~glsl_fixedfunc.model.mesh.Mesh`
keep them (floats rounded to the nearest of 255 steps), then / 255.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError


@dataclass(frozen=True, eq=False)
class LineData:
    """The vertices (float64 (V, 3)) of a file in its order, its line indices (a
    1-D array read as segments, two per line) and point indices (1-D), each
    ``None`` where the file has none, the per-vertex normals and RGBA colors
    (float64, the 8-bit values / 255) where it gives them, and the number of faces
    the file has (which trimesh reads)."""

    vertices: np.ndarray
    lines: np.ndarray | None = None
    points: np.ndarray | None = None
    normals: np.ndarray | None = None
    colors: np.ndarray | None = None
    faces: int = 0  # how many faces the file has (read by trimesh, not here)


def has_lines_or_points(path: str) -> bool:
    """Whether a mesh file may hold lines or points this module reads (by its
    extension: OBJ and PLY)."""
    return path.lower().endswith((".obj", ".ply"))


def read_line_data(path: str) -> LineData | None:
    """The lines and points of the OBJ or PLY file ``path``, or None for another
    kind of file. A MeshError naming the file where an element is malformed."""
    lower = path.lower()
    if lower.endswith(".obj"):
        return _read_obj(path)
    if lower.endswith(".ply"):
        return _read_ply(path)
    return None


def _bad(path: str, detail: str) -> MeshError:
    return MeshError("mesh", "a mesh file whose lines and points can be read", path, detail=detail)


def _colors8(rgb: np.ndarray) -> np.ndarray:
    """Float colors in [0, 1] as 8-bit values / 255 (RGBA, alpha 1)."""
    c8 = np.round(np.clip(rgb, 0.0, 1.0) * 255.0)
    return np.hstack([c8, np.full((len(c8), 1), 255.0)]) / 255.0


def _obj_index(token: str, count: int, path: str, line: int) -> int:
    """An OBJ vertex reference (``7``, ``7/2``, ``-1``) as a 0-based index."""
    head = token.split("/", 1)[0]
    try:
        i = int(head)
    except ValueError:
        raise _bad(path, f"line {line}: {token!r} is no vertex index") from None
    if i > 0:
        return i - 1
    if i < 0:
        return count + i
    raise _bad(path, f"line {line}: vertex index 0 (OBJ counts from 1)")


def _read_obj(path: str) -> LineData:
    vertices: list[list[float]] = []
    colors: list[list[float]] = []
    normals: list[list[float]] = []
    lines: list[int] = []
    points: list[int] = []
    faces = 0
    with open(path, encoding="utf-8", errors="replace") as f:
        for number, raw in enumerate(f, start=1):
            parts = raw.split("#", 1)[0].split()
            if not parts:
                continue
            tag, args = parts[0], parts[1:]
            try:
                if tag == "v":
                    values = [float(x) for x in args]
                    if len(values) < 3:
                        raise ValueError
                    vertices.append(values[:3])
                    if len(values) >= 6:
                        colors.append(values[3:6])
                elif tag == "vn":
                    normals.append([float(x) for x in args[:3]])
            except ValueError:
                raise _bad(path, f"line {number}: {raw.strip()!r}") from None
            if tag == "l":
                refs = [_obj_index(t, len(vertices), path, number) for t in args]
                for a, b in zip(refs, refs[1:]):
                    lines += [a, b]
            elif tag == "p":
                points += [_obj_index(t, len(vertices), path, number) for t in args]
            elif tag == "f":
                faces += 1
    v = np.asarray(vertices, np.float64).reshape(-1, 3)
    c = _colors8(np.asarray(colors, np.float64)) if colors and len(colors) == len(v) else None
    n = np.asarray(normals, np.float64) if normals and len(normals) == len(v) else None
    return _checked(path, v, lines, points, n, c, faces)


def _read_ply(path: str) -> LineData:
    from trimesh.exchange import ply

    try:
        with open(path, "rb") as f:
            elements, is_ascii, _ = ply._parse_header(f)
            (ply._ply_ascii if is_ascii else ply._ply_binary)(elements, f)
    except Exception as e:  # trimesh's reader raises many kinds for bad files
        raise _bad(path, f"{type(e).__name__}: {e}") from None

    def column(element: str, name: str) -> np.ndarray | None:
        data = elements.get(element, {}).get("data")  # a dict (ASCII), a record array
        if isinstance(data, np.ndarray) and data.dtype.names and name in data.dtype.names:
            return np.asarray(data[name]).reshape(-1)
        if not isinstance(data, dict) or name not in data:
            return None
        return np.asarray(data[name]).reshape(-1)

    xyz = [column("vertex", k) for k in ("x", "y", "z")]
    if any(a is None for a in xyz):
        return LineData(np.zeros((0, 3)))
    v = np.stack(xyz, axis=1).astype(np.float64)
    nxyz = [column("vertex", k) for k in ("nx", "ny", "nz")]
    n = np.stack(nxyz, axis=1).astype(np.float64) if all(a is not None for a in nxyz) else None
    rgb = [column("vertex", k) for k in ("red", "green", "blue")]
    c = None
    if all(a is not None for a in rgb):
        alpha = column("vertex", "alpha")
        floats = np.issubdtype(np.asarray(rgb[0]).dtype, np.floating)
        one = 1.0 if floats else 255
        channels = [*rgb, alpha if alpha is not None else np.full(len(v), one)]
        c = np.stack(channels, axis=1).astype(np.float64) / (1.0 if floats else 255.0)
    lines: list[int] = []
    ends = (column("edge", "vertex1"), column("edge", "vertex2"))
    if ends[0] is not None and ends[1] is not None:
        lines = np.stack(ends, axis=1).reshape(-1).astype(np.int64).tolist()
    faces = int(elements.get("face", {}).get("length", 0) or 0)
    return _checked(path, v, lines, [], n, c, faces)


def _checked(
    path: str,
    v: np.ndarray,
    lines: list[int],
    points: list[int],
    normals: np.ndarray | None,
    colors: np.ndarray | None,
    faces: int,
) -> LineData:
    """The data, its indices checked against the vertex count."""
    for name, idx in (("lines", lines), ("points", points)):
        if any(not 0 <= i < len(v) for i in idx):
            raise _bad(path, f"{name} name a vertex beyond the {len(v)} the file has")
    return LineData(
        v,
        np.asarray(lines, np.int64) if lines else None,
        np.asarray(points, np.int64) if points else None,
        normals,
        colors,
        faces,
    )


def ply_header_properties(path: str) -> dict[str, str]:
    """The vertex element's properties of the PLY file ``path`` by name, each with
    its type ("float", "uchar", ...); {} where the header cannot be read."""
    props: dict[str, str] = {}
    element = None
    try:
        with open(path, "rb") as f:
            if f.readline().strip() != b"ply":
                return {}
            for _ in range(1000):
                line = f.readline()
                if not line:
                    return {}
                words = line.decode("ascii", "replace").split()
                if not words:
                    continue
                if words[0] == "end_header":
                    return props
                if words[0] == "element" and len(words) >= 2:
                    element = words[1]
                elif words[0] == "property" and element == "vertex" and len(words) == 3:
                    props[words[2]] = words[1]
    except OSError:
        return {}
    return {}


def ply_vertex_columns(path: str, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The vertex element's columns ``names`` of the PLY file ``path`` (those it
    has), in the file's vertex order, through trimesh's PLY element reader."""
    from trimesh.exchange import ply

    try:
        with open(path, "rb") as f:
            elements, is_ascii, _ = ply._parse_header(f)
            (ply._ply_ascii if is_ascii else ply._ply_binary)(elements, f)
    except Exception as e:  # trimesh's reader raises many kinds for bad files
        raise _bad(path, f"{type(e).__name__}: {e}") from None
    data = elements.get("vertex", {}).get("data")
    out = {}
    for name in names:
        if isinstance(data, np.ndarray) and data.dtype.names and name in data.dtype.names:
            out[name] = np.asarray(data[name]).reshape(-1)
        elif isinstance(data, dict) and name in data:
            out[name] = np.asarray(data[name]).reshape(-1)
    return out
