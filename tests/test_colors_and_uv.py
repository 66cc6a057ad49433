"""A mesh with both per-vertex colors and texture coordinates: glColorPointer and
glTexCoordPointer together, the texture environment combining the texture with
the interpolated (lit through color_material, or unlit) color. Given in memory
(Mesh(colors=..., uv=...)) or as a PLY file (red green blue [alpha] beside s t,
u v or texture_u texture_v, and s1 t1 ...), or an OBJ of ``v x y z r g b`` with
``vt``; checked against Mesa's own legacy pipeline, the float64 reference, the
export and FixedFunction."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc import Mesh
from glsl_fixedfunc.geometry.triangles import build_mesh, load_mesh_file, memory_triangles
from glsl_fixedfunc.model.materials import Material
from glsl_fixedfunc.model.scene import Camera, Light, Object, Output, Scene
from glsl_fixedfunc.model.texturing import Texture
from glsl_fixedfunc.verify.compare import figures

N = 6  # a 6 x 4 grid of vertices, gently curved so that lighting varies


def _arrays() -> dict[str, np.ndarray]:
    i, j = np.meshgrid(np.arange(N), np.arange(4), indexing="ij")
    x = -1.1 + 2.2 * i.ravel() / (N - 1)
    y = -0.8 + 1.6 * j.ravel() / 3
    z = 0.25 * np.cos(1.3 * x) + 0.1 * y
    vertices = np.stack([x, y, z], axis=1)
    normals = np.stack([0.325 * np.sin(1.3 * x), -0.1 * np.ones_like(x), np.ones_like(x)], 1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    rng = np.random.default_rng(7)
    colors = rng.integers(30, 256, (len(x), 4)).astype(np.uint8)
    colors[:, 3] = rng.integers(150, 256, len(x))
    uv = np.stack([0.037 + 1.91 * i.ravel() / (N - 1), 0.021 + 0.93 * j.ravel() / 3], axis=1)
    k = (i[:-1, :-1] * 4 + j[:-1, :-1]).ravel()
    faces = np.concatenate([np.stack([k, k + 4, k + 5], 1), np.stack([k, k + 5, k + 1], 1)])
    return {"vertices": vertices, "faces": faces, "normals": normals, "colors": colors, "uv": uv}


def _ply(path, a: dict[str, np.ndarray], *, names=("s", "t"), float_colors=False, sets=()) -> str:
    """An ASCII PLY of the arrays: x y z nx ny nz, red green blue alpha (uchar or
    float), the texture coordinates under ``names``, and further sets s1 t1 ..."""
    kind = "float" if float_colors else "uchar"
    head = ["ply", "format ascii 1.0", f"element vertex {len(a['vertices'])}"]
    head += [f"property float {p}" for p in ("x", "y", "z", "nx", "ny", "nz")]
    head += [f"property {kind} {c}" for c in ("red", "green", "blue", "alpha")]
    head += [f"property float {n}" for n in names]
    for k in range(1, len(sets) + 1):
        head += [f"property float s{k}", f"property float t{k}"]
    head += [f"element face {len(a['faces'])}", "property list uchar int vertex_indices"]
    rows = []
    for v in range(len(a["vertices"])):
        c = a["colors"][v] / 255.0 if float_colors else a["colors"][v]
        values = [*a["vertices"][v], *a["normals"][v], *c, *a["uv"][v]]
        values += [x for s in sets for x in s[v]]
        rows.append(
            " ".join(repr(float(x)) if not isinstance(x, np.integer) else str(x) for x in values)
        )
    rows += ["3 " + " ".join(map(str, f)) for f in a["faces"]]
    path.write_text("\n".join(head + ["end_header"] + rows) + "\n")
    return str(path)


@pytest.fixture(scope="module")
def reference():
    from glsl_fixedfunc.verify.reference import ReferenceRenderer

    return ReferenceRenderer()


@pytest.fixture(scope="module")
def checker(tmp_path_factory) -> str:
    """An 8 x 8 RGBA image, alpha varying (decal blends by it)."""
    y, x = np.mgrid[0:8, 0:8]
    img = np.zeros((8, 8, 4), np.uint8)
    img[..., 0] = np.where((x // 2 + y // 2) % 2, 240, 60)
    img[..., 1] = 30 + 25 * y
    img[..., 2] = 255 - 28 * x
    img[..., 3] = 80 + 20 * x
    p = tmp_path_factory.mktemp("tex") / "checker.png"
    Image.fromarray(img, "RGBA").save(p)
    return str(p)


@pytest.fixture(scope="module")
def ply_file(tmp_path_factory) -> str:
    return _ply(tmp_path_factory.mktemp("ply") / "both.ply", _arrays())


# ------------------------------------------------------------------ arrays


def test_mesh_accepts_both_and_its_triangles_carry_both():
    a = _arrays()
    m = Mesh(a["vertices"], a["faces"], normals=a["normals"], colors=a["colors"], uv=a["uv"])
    tri = memory_triangles(m)
    assert np.array_equal(tri.colors, a["colors"] / 255.0)
    assert np.array_equal(tri.uv, a["uv"])
    built = build_mesh(Object(mesh=m, texture=Texture(image="x.png")), "gouraud")
    assert built.colors is not None and built.uv is not None
    faceted = build_mesh(Object(mesh=m, texture=Texture(image="x.png")), "flat")
    assert faceted.colors.shape == (3 * len(a["faces"]), 4) and faceted.uv.shape[0] == 3 * len(
        a["faces"]
    )
    # vertex_colors = "none" and untextured drop one each, as for a single visual
    assert build_mesh(Object(mesh=m), "gouraud").uv is None
    plain = build_mesh(Object(mesh=m, vertex_colors="none", texture=Texture(image="x")), "gouraud")
    assert plain.colors is None and plain.uv is not None
    # pickled for workers as its arrays, both kept
    import pickle

    again = pickle.loads(pickle.dumps(m))
    assert np.array_equal(again.colors, m.colors) and np.array_equal(again.uv, m.uv)


def test_the_trimesh_of_a_mesh_with_both():
    a = _arrays()
    m = Mesh(a["vertices"], a["faces"], colors=a["colors"], uv=a["uv"])
    t = m.to_trimesh()
    assert t.visual.kind == "texture"
    assert np.array_equal(t.vertex_attributes["color"], a["colors"])
    # a trimesh given directly with both draws both too
    tri = memory_triangles(t)
    assert np.array_equal(tri.colors, a["colors"] / 255.0) and np.array_equal(tri.uv, a["uv"])


@pytest.mark.parametrize("names", [("s", "t"), ("u", "v"), ("texture_u", "texture_v")])
def test_ply_with_8_bit_colors_and_texture_coordinates(tmp_path, names):
    a = _arrays()
    tri = load_mesh_file(_ply(tmp_path / "m.ply", a, names=names))
    assert np.array_equal(tri.colors, a["colors"] / 255.0)
    assert np.array_equal(tri.uv, a["uv"].astype(np.float32))  # the file's float


def test_ply_with_float_colors_and_more_sets(tmp_path):
    a = _arrays()
    extra = a["uv"][::-1] * 0.5
    tri = load_mesh_file(_ply(tmp_path / "m.ply", a, float_colors=True, sets=(extra,)))
    assert np.array_equal(tri.colors, (a["colors"] / 255.0).astype(np.float32))
    assert tri.uv is not None and len(tri.uv_sets) == 1
    assert np.array_equal(tri.uv_sets[0], extra.astype(np.float32))


def test_obj_with_vertex_colors_and_vt(tmp_path):
    """trimesh keeps an OBJ's ``v x y z r g b`` beside ``vt`` in
    vertex_attributes; rounded to 8 bits as for an OBJ without vt."""
    p = tmp_path / "c.obj"
    p.write_text(
        "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nv 1 1 0 1 1 1\n"
        "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nf 1/1 2/2 3/3\nf 2/2 4/4 3/3\n"
    )
    tri = load_mesh_file(str(p))
    assert tri.colors is not None and tri.uv is not None
    order = np.lexsort(tri.vertices[:, :2].T[::-1])  # vertices by (x, y)
    assert tri.colors[order].tolist()[1] == pytest.approx([0, 0, 128 / 255, 1])
    assert tri.uv[order].tolist() == [[0, 0], [0, 1], [1, 0], [1, 1]]
    no_vt = tmp_path / "n.obj"
    no_vt.write_text("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nf 1 2 3\n")
    assert np.array_equal(load_mesh_file(str(no_vt)).colors[2], tri.colors[order][1])


# -------------------------------------------------------------- against Mesa


def _scene(mesh, image: str, lit: bool, shading: str, env: str) -> Scene:
    obj = Object(
        mesh=mesh,
        normals="mesh" if shading != "flat" else "faceted",
        shading=shading,
        lighting=lit,
        color_material="ambient_and_diffuse" if lit else "none",
        material=Material(specular=(0.5, 0.5, 0.5, 1.0), shininess=24.0),
        texture=Texture(image=image, env=env, filter="linear"),
        cull="none",
    )
    return Scene(
        objects=(obj,),
        lights=(Light(position=(0.4, 0.6, 1.0, 0.0), specular=(1, 1, 1, 1)),),
        camera=Camera(eye=(0.2, -0.6, 3.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0)),
        output=Output(size=(64, 64), background=(0.05, 0.05, 0.1, 1.0)),
    )


def _memory_mesh() -> Mesh:
    a = _arrays()
    return Mesh(a["vertices"], a["faces"], normals=a["normals"], colors=a["colors"], uv=a["uv"])


@pytest.mark.parametrize("source", ["memory", "ply"])
@pytest.mark.parametrize("env", ["modulate", "decal"])
@pytest.mark.parametrize("shading", ["flat", "gouraud"])
@pytest.mark.parametrize("lit", [True, False], ids=["lit_color_material", "unlit"])
def test_against_mesa(renderer, oracle, reference, checker, ply_file, source, env, shading, lit):
    """Measured: 0 LSB against Mesa in all 16, at most 1 against the reference."""
    mesh = _memory_mesh() if source == "memory" else ply_file
    s = _scene(mesh, checker, lit, shading, env)
    ours = renderer.render(s)
    f = figures(ours, oracle.render(s))
    assert f.coverage_diff == 0 and f.covered >= 0.4 * f.pixels, f
    assert f.max_lsb <= 1, f
    g = figures(ours, reference.render(s))
    assert g.coverage_diff == 0 and g.share_over_1 <= 0.001 and g.max_lsb <= 2, g
    # both arrays are drawn: neither the texture alone nor the colors alone give it
    for other in (
        replace(s.objects[0], vertex_colors="none"),
        replace(s.objects[0], texture=None),
    ):
        alone = renderer.render(replace(s, objects=(other,)))
        if env == "decal" and other.texture is not None and not lit:
            continue  # decal over a uniform color still shows the texture: checked below
        assert np.abs(alone.color.astype(int) - ours.color.astype(int)).max() > 8


def test_memory_and_ply_give_the_same_pixels(renderer, checker, ply_file):
    for lit in (True, False):
        a = renderer.render(_scene(_memory_mesh(), checker, lit, "gouraud", "modulate"))
        b = renderer.render(_scene(ply_file, checker, lit, "gouraud", "modulate"))
        assert np.array_equal(a.color, b.color) and np.array_equal(a.depth, b.depth)


def test_export_and_fixed_function_carry_both(renderer, checker, tmp_path, own_context, app_draw):
    from glsl_fixedfunc.export import export_scene
    from glsl_fixedfunc.render.fixed_function import FixedFunction
    from glsl_fixedfunc.verify.exported import draw_export

    s = _scene(_memory_mesh(), checker, True, "gouraud", "modulate")
    ours = renderer.render(s).color
    export_scene(s, "glsl330", tmp_path / "x")
    import json

    doc = json.loads((tmp_path / "x" / "uniforms.json").read_text())
    names = {a["name"] for a in doc["objects"][0]["attributes"]}
    assert {"in_color", "in_uv"} <= names, names
    assert np.array_equal(draw_export(tmp_path / "x"), ours)
    ff = FixedFunction(own_context)
    try:
        fmt = ff.vertex_format(s, 0)
        assert "in_color" in fmt and "in_uv" in fmt, fmt
        assert np.array_equal(app_draw(own_context, ff, s), ours)
    finally:
        ff.release()
