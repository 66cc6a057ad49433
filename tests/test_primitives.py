"""The primitives without trimesh (geometry/primitives.py): the same vertices and
faces as trimesh.creation's, compared exactly, and a primitive scene that
renders without importing trimesh."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import trimesh.creation as creation

from glsl_fixedfunc import Object, Primitive
from glsl_fixedfunc.geometry import primitives
from glsl_fixedfunc.geometry.triangles import build_mesh, primitive_triangles


def _same(ours: tuple[np.ndarray, np.ndarray], theirs: object) -> None:
    v, f = ours
    tv, tf = np.asarray(theirs.vertices), np.asarray(theirs.faces)  # type: ignore[attr-defined]
    assert v.dtype == np.float64 and f.dtype == np.int64
    assert v.shape == tv.shape and f.shape == tf.shape
    assert np.array_equal(v, tv), "vertices differ"
    assert np.array_equal(f, tf), "faces differ"


@pytest.mark.parametrize("subdivisions", range(7))
@pytest.mark.parametrize("radius", [1.0, 0.37, 2.5])
def test_icosphere_is_trimeshs(subdivisions, radius):
    _same(
        primitives.icosphere(subdivisions, radius),
        creation.icosphere(subdivisions=subdivisions, radius=radius),
    )


@pytest.mark.parametrize("rings, segments", [(2, 3), (3, 3), (7, 9), (16, 32), (32, 32), (33, 64)])
@pytest.mark.parametrize("radius", [1.0, 0.5, 3.25])
def test_uv_sphere_is_trimeshs(rings, segments, radius):
    _same(
        primitives.uv_sphere(radius, (rings, segments)),
        creation.uv_sphere(radius=radius, count=[rings, segments]),
    )


@pytest.mark.parametrize("extents", [(1.0, 1.0, 1.0), (1.0, 2.0, 3.0), (0.1, 7.5, 0.003)])
def test_box_is_trimeshs(extents):
    _same(primitives.box(extents), creation.box(extents=list(extents)))


@pytest.mark.parametrize(
    "major, minor, major_segments, minor_segments",
    [(1.0, 0.25, 32, 32), (2.0, 0.5, 8, 3), (1.0, 1.0, 5, 5), (3.0, 0.1, 64, 17)],
)
def test_torus_is_trimeshs(major, minor, major_segments, minor_segments):
    _same(
        primitives.torus(major, minor, major_segments, minor_segments),
        creation.torus(major, minor, major_segments, minor_segments),
    )


@pytest.mark.parametrize("radius, height, segments", [(1.0, 1.0, 32), (0.5, 0.1, 3), (2, 7, 7)])
def test_cylinder_is_trimeshs(radius, height, segments):
    _same(
        primitives.cylinder(radius, height, segments),
        creation.cylinder(radius=radius, height=height, sections=segments),
    )


def test_a_changed_construction_would_be_seen():
    # the comparison is exact: one subdivision less, or a vertex moved by one ulp, differs
    v, f = primitives.icosphere(2, 1.0)
    with pytest.raises(AssertionError):
        _same((v, f), creation.icosphere(subdivisions=1, radius=1.0))
    moved = v.copy()
    moved[5, 0] = np.nextafter(moved[5, 0], 2.0)
    with pytest.raises(AssertionError, match="vertices differ"):
        _same((moved, f), creation.icosphere(subdivisions=2, radius=1.0))


def test_stored_normals_of_a_primitive_are_trimeshs():
    # normals = "mesh" on a primitive: trimesh's vertex normals, as before (trimesh made then)
    prim = Primitive.make("torus", major_segments=12, minor_segments=6)
    tri = primitive_triangles(prim)
    m = creation.torus(1.0, 0.25, 12, 6)
    assert np.array_equal(tri.stored_normals(), np.asarray(m.vertex_normals))
    arrays = build_mesh(Object(primitive=prim, normals="mesh"), "gouraud")
    assert np.array_equal(arrays.normals, np.asarray(m.vertex_normals, np.float32))


def test_a_primitive_scene_renders_without_trimesh_and_the_package_imports_little(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text(
        "format = 1\noutput = { size = [32, 32] }\n[[lights]]\nposition = [1, 1, 1, 0]\n"
        '[[objects]]\nprimitive = { kind = "icosphere", subdivisions = 2 }\n'
        '[[objects]]\nprimitive = { kind = "uv_sphere" }\n'
        '[[objects]]\nprimitive = { kind = "torus" }\n',
        encoding="utf-8",
    )
    heavy = ("trimesh", "pyrr", "scipy")
    code = (
        "import sys\n"
        "import glsl_fixedfunc\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'numpy', 'PIL', 'moderngl', "
        "'trimesh', 'difflib'}))\n"
        "from glsl_fixedfunc.cli import main\n"
        "try:\n"
        f"    main(['render', {str(scene)!r}, '-o', {str(tmp_path / 'o.png')!r}])\n"
        "except SystemExit as e:\n"
        "    assert not e.code, e.code\n"
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({heavy!r})))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    after_import, after_render = out.stdout.splitlines()
    assert after_import == "[]"  # import glsl_fixedfunc: no numpy, Pillow, moderngl, trimesh
    assert after_render == "[]"  # the command: no trimesh, pyrr or scipy for primitives
    assert (tmp_path / "o.png").stat().st_size > 0
