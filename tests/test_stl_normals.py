"""STL facet normals with `normals = "mesh"`: read as the file stores them, ASCII and
binary, even where they disagree with the triangles' winding (trimesh drops such
normals when it loads the file)."""

from __future__ import annotations

import struct
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.geometry.triangles import build_mesh
from glsl_fixedfunc.model.scene import Light, Material, Object, Output, Scene
from glsl_fixedfunc.verify.compare import figures

N = 6  # a grid of N x N cells in z = 0, two triangles each, facing +z by winding


def _facets() -> tuple[np.ndarray, np.ndarray]:
    """(F, 3, 3) triangles and (F, 3) stored normals: each facet's normal leans
    away from the grid's centre (a bump), and every tenth one points backwards,
    so most disagree with the winding's (0, 0, 1). Binary fractions, exact in
    float32 and in decimal."""
    c = np.linspace(-1.0, 1.0, N + 1)
    tris, normals = [], []
    for i in range(N):
        for j in range(N):
            a, b = (c[i], c[j], 0.0), (c[i + 1], c[j], 0.0)
            d, e = (c[i + 1], c[j + 1], 0.0), (c[i], c[j + 1], 0.0)
            for t in ((a, b, d), (a, d, e)):
                centre = np.mean(t, axis=0)
                n = np.array([0.5 * centre[0], 0.5 * centre[1], 0.75])
                if len(tris) % 10 == 3:
                    n = -n
                tris.append(t)
                normals.append(np.round(n * 64.0) / 64.0)
    return np.asarray(tris, np.float64), np.asarray(normals, np.float64)


def _num(x: float) -> str:
    return repr(float(x))


def write_ascii_stl(path: Path, tris: np.ndarray, normals: np.ndarray) -> Path:
    lines = ["solid bump"]
    for t, n in zip(tris, normals, strict=True):
        lines.append("  facet normal " + " ".join(map(_num, n)))
        lines.append("    outer loop")
        lines += ["      vertex " + " ".join(map(_num, v)) for v in t]
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append("endsolid bump")
    path.write_text("\n".join(lines) + "\n")
    return path


def write_binary_stl(path: Path, tris: np.ndarray, normals: np.ndarray) -> Path:
    body = b"".join(
        struct.pack("<12fH", *n, *t.ravel(), 0) for t, n in zip(tris, normals, strict=True)
    )
    path.write_bytes(b"binary bump".ljust(80, b" ") + struct.pack("<I", len(tris)) + body)
    return path


def write_obj(path: Path, tris: np.ndarray, normals: np.ndarray) -> Path:
    """The same triangles as an OBJ whose `vn` give every vertex its facet's normal."""
    lines = ["v " + " ".join(map(_num, v)) for v in tris.reshape(-1, 3)]
    lines += ["vn " + " ".join(map(_num, n)) for n in np.repeat(normals, 3, axis=0)]
    lines += [
        "f " + " ".join(f"{k}//{k}" for k in (3 * f + 1, 3 * f + 2, 3 * f + 3))
        for f in range(len(tris))
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


WRITERS = {"ascii": write_ascii_stl, "binary": write_binary_stl}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("stl")
    tris, normals = _facets()
    out = {
        kind: write(folder / f"bump_{kind}.stl", tris, normals) for kind, write in WRITERS.items()
    }
    out["obj"] = write_obj(folder / "bump.obj", tris, normals)
    return out, tris, normals


def _scene(path: Path, shading: str) -> Scene:
    material = Material(diffuse=(0.7, 0.6, 0.5, 1.0), specular=(0.5, 0.5, 0.5, 1.0), shininess=8.0)
    return Scene(
        objects=(Object(mesh=str(path), normals="mesh", material=material, shading=shading),),
        lights=(Light(position=(0.5, 0.3, 1.0, 0.0)), Light(position=(-1.0, 0.0, 0.3, 0.0))),
        output=Output(size=(64, 64)),
    )


@pytest.mark.parametrize("kind", list(WRITERS))
def test_stored_facet_normals_reach_the_vertex_arrays(files, kind):
    paths, tris, normals = files
    assert (normals[:, 2] < 0).any() and not np.allclose(normals, [0.0, 0.0, 1.0])
    mesh = build_mesh(Object(mesh=str(paths[kind]), normals="mesh"), "gouraud")
    np.testing.assert_array_equal(mesh.positions, tris.reshape(-1, 3).astype(np.float32))
    np.testing.assert_array_equal(mesh.normals, np.repeat(normals, 3, axis=0).astype(np.float32))


@pytest.mark.parametrize("kind", list(WRITERS))
def test_smooth_normals_of_an_stl_stay_the_winding_s(files, kind):
    """Only `normals = "mesh"` reads the stored normals; "faceted" is the winding's."""
    paths, tris, _ = files
    mesh = build_mesh(Object(mesh=str(paths[kind]), normals="faceted"), "flat")
    np.testing.assert_allclose(mesh.normals, np.tile([0.0, 0.0, 1.0], (len(tris) * 3, 1)))


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
@pytest.mark.parametrize("kind", list(WRITERS))
def test_stl_against_mesa_drawing_the_stored_normals(renderer, oracle, files, kind, shading):
    """Ours from the STL against Mesa's pipeline drawing the same triangles with the
    stored normals (given as OBJ `vn`, which glNormalPointer passes on as they are)."""
    paths, _, _ = files
    ours = renderer.render(_scene(paths[kind], shading))
    mesa = oracle.render(_scene(paths["obj"], shading))
    f = figures(ours, mesa)
    assert (ours.depth < 1.0).mean() > 0.3
    assert f.coverage_diff == 0, f
    assert f.max_lsb <= 1, f
    # and the stored normals matter: the winding's normals give another image
    scene = _scene(paths[kind], shading)
    winding = replace(scene, objects=(replace(scene.objects[0], normals="faceted"),))
    assert figures(ours, renderer.render(winding)).max_lsb > 32
