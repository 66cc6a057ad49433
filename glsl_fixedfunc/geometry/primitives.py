"""The primitives' triangles in numpy alone: the vertices and faces
``trimesh.creation`` builds (its icosphere, uv_sphere, box, torus and cylinder),
the same numbers in the same order, without importing trimesh, whose import
costs about a third of a second.

Each function follows trimesh 5's construction step by step, the floating-point
operations included: the icosahedron and the unit box as trimesh stores them,
icosphere's midpoint subdivision (edges ordered as ``grouping.unique_rows``
orders them) and projection onto the sphere, and ``revolve``'s surface of
revolution, whose zero-area triangles are dropped and whose duplicate vertices
are merged as ``Trimesh(process=True)`` merges them (positions rounded to
``tol.merge``, 1e-8, first occurrence kept). ``tests/test_primitives.py``
compares every kind with trimesh.creation's arrays exactly.
"""

from __future__ import annotations

import numpy as np

_R = 0.5257311121191336
_P = 0.85065080835204
ICOSAHEDRON_VERTICES = (
    (-_R, _P, 0.0), (_R, _P, 0.0), (-_R, -_P, 0.0), (_R, -_P, 0.0),
    (0.0, -_R, _P), (0.0, _R, _P), (0.0, -_R, -_P), (0.0, _R, -_P),
    (_P, 0.0, -_R), (_P, 0.0, _R), (-_P, 0.0, -_R), (-_P, 0.0, _R),
)  # fmt: skip
ICOSAHEDRON_FACES = (
    (0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
    (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
    (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1),
)  # fmt: skip
BOX_VERTICES = (
    (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 1.0),
    (1.0, 0.0, 0.0), (1.0, 0.0, 1.0), (1.0, 1.0, 0.0), (1.0, 1.0, 1.0),
)  # fmt: skip
BOX_FACES = (
    (1, 3, 0), (4, 1, 0), (0, 3, 2), (2, 4, 0), (1, 7, 3), (5, 1, 4),
    (5, 7, 1), (3, 7, 2), (6, 4, 2), (2, 7, 6), (6, 5, 4), (7, 5, 6),
)  # fmt: skip

MERGE_DIGITS = 8
"""trimesh's ``tol.merge`` (1e-8) as decimal digits: vertices closer than this merge."""


def _edge_keys(edges: np.ndarray) -> np.ndarray:
    """The uint64 key ``grouping.hashable_rows`` packs a row of two small ints
    into: np.unique over these orders edges as trimesh orders them."""
    threshold = 2**31 - 1
    if edges.max() >= threshold:  # pragma: no cover - 2**31 vertices
        raise ValueError("too many vertices to subdivide")
    packed = (edges.T + (threshold + 1)).astype(np.uint64)
    return packed[0] ^ (packed[1] << np.uint64(32))


def _subdivide(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``trimesh.remesh.subdivide`` of every face: a midpoint per edge, four faces
    per face."""
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape((-1, 2)), axis=1)
    _, unique, inverse = np.unique(_edge_keys(edges), return_index=True, return_inverse=True)
    mid = vertices[edges[unique]].mean(axis=1)
    mid_idx = inverse.reshape((-1, 3)) + len(vertices)
    f = np.column_stack(
        [
            faces[:, 0], mid_idx[:, 0], mid_idx[:, 2],
            mid_idx[:, 0], faces[:, 1], mid_idx[:, 1],
            mid_idx[:, 2], mid_idx[:, 1], faces[:, 2],
            mid_idx[:, 0], mid_idx[:, 1], mid_idx[:, 2],
        ]
    ).reshape((-1, 3))  # fmt: skip
    return np.vstack((vertices, mid)), f


def _to_radius(vertices: np.ndarray, radius: float) -> None:
    scalar = np.sqrt(np.dot(vertices**2, [1, 1, 1]))
    unit = vertices / scalar.reshape((-1, 1))
    vertices += unit * (radius - scalar).reshape((-1, 1))


def icosphere(subdivisions: int = 3, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """``trimesh.creation.icosphere(subdivisions, radius)``'s vertices and faces."""
    radius = float(radius)
    vertices = np.array(ICOSAHEDRON_VERTICES, dtype=np.float64)
    faces = np.array(ICOSAHEDRON_FACES, dtype=np.int64)
    for _ in range(int(subdivisions)):
        vertices, faces = _subdivide(vertices, faces)
        _to_radius(vertices, radius)
    if int(subdivisions) <= 0:
        _to_radius(vertices, radius)
    return vertices, faces


def box(extents: tuple[float, float, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``trimesh.creation.box(extents=extents)``'s vertices and faces."""
    vertices = np.array(BOX_VERTICES, order="C", dtype=np.float64)
    faces = np.array(BOX_FACES, order="C", dtype=np.int64)
    vertices -= 0.5
    if extents is not None:
        e = np.asanyarray(extents, dtype=np.float64)
        if e.shape != (3,):
            raise ValueError("Extents must be (3,)!")
        vertices *= e
    return vertices, faces


def _merge_vertices(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``Trimesh(vertices, faces)``'s processing: referenced vertices whose positions
    round alike at :data:`MERGE_DIGITS` merged into their first occurrence."""
    referenced = np.zeros(len(vertices), dtype=bool)
    if len(faces):
        referenced[faces] = True
    else:  # pragma: no cover - every revolution has faces
        referenced[:] = True
    stacked = (vertices * (10**MERGE_DIGITS)).round().astype(np.int64)
    rows = np.ascontiguousarray(stacked[referenced])
    keys = rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).reshape(-1)
    _, index, inverse = np.unique(keys, return_index=True, return_inverse=True)
    order = index.argsort()
    u, i = index[order], order.argsort()[inverse.reshape(-1)]
    full = np.zeros(len(vertices), dtype=np.int64)
    full[referenced] = i
    mask = np.nonzero(referenced)[0][u]
    if len(mask) == len(vertices) and (mask == np.arange(len(vertices))).all():
        return vertices, faces
    return vertices[mask], full[faces.reshape(-1)].reshape((-1, 3))


def revolve(linestring: object, sections: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``trimesh.creation.revolve(linestring, sections=sections)`` (a full turn),
    processed as its Trimesh is."""
    line = np.asanyarray(linestring, dtype=np.float64)
    angle = np.pi * 2.0
    if sections is None:
        sections = int(angle / (np.pi * 2) * 32)
    theta = np.linspace(0, angle, sections + 1)
    points = np.column_stack((np.cos(theta), np.sin(theta)))
    per = len(line)
    radius, height = line[:, 0], line[:, 1]
    vertices = np.column_stack(
        (
            np.tile(points, (1, per)).reshape((-1, 2))
            * np.tile(radius, len(points)).reshape((-1, 1)),
            np.tile(height, len(points)),
        )
    )
    vertices = vertices[:-per]
    slices = len(theta) - 1
    quad = np.array([0, per, 1, 1, per, per + 1])
    single = np.tile(quad, per - 1).reshape((-1, 3))
    single += np.tile(np.arange(per - 1), (2, 1)).T.reshape((-1, 1))
    tri = vertices[single]
    vectors = tri[:, 1:, :] - tri[:, :2, :]
    crosses = np.cross(vectors[:, 0], vectors[:, 1])
    single = single[np.sqrt((crosses**2).sum(axis=1)) / 2.0 > 1e-8]
    offset = np.tile(np.arange(slices) * per, (len(single), 1)).T.reshape((-1, 1))
    stacked = np.tile(single.ravel(), slices).reshape((-1, 3))
    faces = (stacked + offset) % len(vertices)
    return _merge_vertices(vertices, faces)


def uv_sphere(
    radius: float = 1.0, count: tuple[int, int] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """``trimesh.creation.uv_sphere(radius, count=[rings, segments])``'s vertices and faces."""
    if count is None:
        c = np.array([32, 64], dtype=np.int64)
    else:
        c = np.array(count, dtype=np.int64)
        c += np.mod(c, 2)
        c[1] *= 2
    theta = np.linspace(0.0, np.pi, num=c[0])
    line = np.column_stack((np.sin(theta), -np.cos(theta))) * radius
    return revolve(line, sections=c[1])


def torus(
    major_radius: float, minor_radius: float, major_sections: int = 32, minor_sections: int = 32
) -> tuple[np.ndarray, np.ndarray]:
    """``trimesh.creation.torus(...)``'s vertices and faces."""
    phi = np.linspace(0, 2 * np.pi, minor_sections + 1, endpoint=True)
    line = np.column_stack((minor_radius * np.cos(phi), minor_radius * np.sin(phi))) + [
        major_radius,
        0,
    ]
    return revolve(line, sections=major_sections)


def cylinder(
    radius: float, height: float, sections: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """``trimesh.creation.cylinder(radius, height, sections)``'s vertices and faces."""
    half = abs(float(height)) / 2.0
    return revolve([[0, -half], [radius, -half], [radius, half], [0, half]], sections=sections)
