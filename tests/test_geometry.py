"""Triangles and normals as the scene format defines them."""

from __future__ import annotations

import numpy as np
import trimesh

from glsl_fixedfunc.geometry.triangles import build_mesh, plane, smooth_normals
from glsl_fixedfunc.model.scene import Object, Primitive


def test_plane_layout_follows_the_format():
    t = plane(2.0, 2)
    # vertex (i, j) at x = -1 + i, y = -1 + j; index i * 3 + j
    assert np.allclose(t.vertices[1 * 3 + 2], [0.0, 1.0, 0.0])
    # cell (0, 0): (v00, v10, v11) and (v00, v11, v01)
    assert t.faces[:2].tolist() == [[0, 3, 4], [0, 4, 1]]
    n = np.cross(*(t.vertices[t.faces[:, 1:]] - t.vertices[t.faces[:, :1]]).transpose(1, 0, 2))
    assert (n[:, 2] > 0).all()  # counter-clockwise seen from +z


def test_primitives_are_trimesh_creation_meshes():
    m = build_mesh(
        Object(
            primitive=Primitive.make(
                "torus", major_radius=1.0, minor_radius=0.3, major_segments=10, minor_segments=6
            )
        ),
        "gouraud",
    )
    ref = trimesh.creation.torus(1.0, 0.3, 10, 6)
    assert np.allclose(m.positions, ref.vertices) and (m.indices == ref.faces).all()
    m = build_mesh(Object(primitive=Primitive.make("uv_sphere", rings=5, segments=7)), "gouraud")
    ref = trimesh.creation.uv_sphere(1.0, count=[5, 7])
    assert np.allclose(m.positions, ref.vertices)


def test_smooth_normals_sum_unit_face_normals():
    # two triangles sharing an edge, one large and one small, at 90 degrees:
    # area weighting would favor the large one; the format sums unit normals
    v = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 1.0]], dtype=float)
    f = np.array([[0, 1, 2], [0, 3, 1]])
    n = smooth_normals(v, f)
    assert np.allclose(n[0], np.array([0, 1, 1]) / np.sqrt(2))
    assert np.allclose(n[2], [0, 0, 1]) and np.allclose(n[3], [0, 1, 0])


def test_faceted_normals_give_each_triangle_its_own_vertices():
    m = build_mesh(Object(primitive=Primitive.make("icosphere", subdivisions=0)), "flat")
    assert m.positions.shape == (60, 3) and m.indices.shape == (20, 3)
    tri = m.positions[m.indices]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    assert np.allclose(m.normals[m.indices[:, 0]], fn, atol=1e-6)


def test_mesh_normals_are_the_files_own(tmp_path):
    path = tmp_path / "tri.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 1 1\nf 1//1 2//1 3//1\n")
    m = build_mesh(Object(mesh=str(path), normals="mesh"), "gouraud")
    assert np.allclose(m.normals, [[0, 1, 1]] * 3)  # as stored, not normalized
    smooth = build_mesh(Object(mesh=str(path)), "gouraud")
    assert np.allclose(smooth.normals, [[0, 0, 1]] * 3)


def test_zero_area_triangles_add_no_normal():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], dtype=float)
    f = np.array([[0, 1, 2], [0, 1, 3]])  # the second is degenerate (collinear)
    n = smooth_normals(v, f)
    assert np.allclose(n[0], [0, 0, 1]) and np.allclose(n[3], [0, 0, 0])


def test_one_check_names_what_is_wrong_with_a_mesh_file(tmp_path):
    from glsl_fixedfunc.model.inputs import input_file_problem

    good = tmp_path / "tri.obj"
    good.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert input_file_problem(str(good)) is None
    assert input_file_problem(str(tmp_path / "missing.obj")) == "no such file"
    assert input_file_problem(str(tmp_path)) == "not a regular file"
