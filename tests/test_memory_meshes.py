"""Meshes given in memory: a path, a trimesh.Trimesh or a glsl_fixedfunc.Mesh draw alike."""

from __future__ import annotations

import gc
import weakref
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image as PILImage

from glsl_fixedfunc import Light, Material, Mesh, MeshError, Object, Output, Scene, SceneError
from glsl_fixedfunc.errors import UnknownKeyError
from glsl_fixedfunc.model.scene import Camera

ROOT = Path(__file__).resolve().parents[1]
TUBE = ROOT / "scenes" / "meshes" / "open_tube.obj"  # stores its vertex normals (vn)

GOLD = Material(
    ambient=(0.25, 0.2, 0.07, 1), diffuse=(0.75, 0.61, 0.23, 1), specular=(0.6, 0.5, 0.3, 1)
)
GOLD = Material(ambient=GOLD.ambient, diffuse=GOLD.diffuse, specular=GOLD.specular, shininess=40)


def scene_of(mesh: object, **obj: object) -> Scene:
    return Scene(
        objects=(Object(mesh=mesh, material=GOLD, **obj),),
        lights=(
            Light(position=(0.5, 1.0, 1.0, 0.0)),
            Light(position=(-1, 0, 2, 1), diffuse=(0.3,) * 3),
        ),
        camera=Camera(eye=(0.4, 1.6, 2.4)),
        output=Output(size=(64, 64)),
    )


def same_pixels(renderer, a: Scene, b: Scene) -> None:
    ia, ib = renderer.render(a), renderer.render(b)
    assert (ia.color[..., 3] > 0).any() and ia.color[..., :3].std() > 10  # something lit
    np.testing.assert_array_equal(ia.color, ib.color)
    np.testing.assert_array_equal(ia.depth, ib.depth)


@pytest.mark.parametrize(
    ("shading", "normals"),
    [("gouraud", "smooth"), ("flat", "faceted"), ("phong", "smooth"), ("gouraud", None)],
)
def test_memory_meshes_draw_the_file_bit_for_bit(renderer, shading, normals) -> None:
    loaded = trimesh.load(str(TUBE), force="mesh", process=False)
    kw = {"shading": shading, "normals": normals}
    from_file = scene_of(str(TUBE), **kw)
    for mesh in (
        TUBE,  # a pathlib.Path
        loaded,
        Mesh(loaded.vertices, loaded.faces),
        Mesh(np.asarray(loaded.vertices, np.float32).astype(np.float64), loaded.faces.tolist()),
    ):
        same_pixels(renderer, from_file, scene_of(mesh, **kw))


def test_stored_normals_from_memory_are_the_files(renderer) -> None:
    with_vn = trimesh.load(str(TUBE), process=False)  # keeps the file's vn
    vn = np.asarray(with_vn.vertex_normals)
    from_file = scene_of(str(TUBE), normals="mesh")
    same_pixels(renderer, from_file, scene_of(with_vn, normals="mesh"))
    same_pixels(
        renderer,
        from_file,
        scene_of(Mesh(with_vn.vertices, with_vn.faces, normals=vn), normals="mesh"),
    )
    # and they are not the smooth normals: the comparison above can fail
    flipped = Mesh(with_vn.vertices, with_vn.faces, normals=-vn)
    assert not np.array_equal(
        renderer.render(from_file).color, renderer.render(scene_of(flipped, normals="mesh")).color
    )


def test_gpu_buffers_are_kept_per_mesh_and_dropped_with_it(renderer) -> None:
    def new_buffers(scene: Scene) -> set[int]:
        before = set(renderer._meshes)
        renderer.render(scene)
        return set(renderer._meshes) - before

    box = trimesh.creation.box()
    mesh = Mesh(box.vertices, box.faces)
    first = new_buffers(scene_of(mesh))
    assert len(first) == 1
    # the same mesh object again, moved: the same buffers
    assert new_buffers(scene_of(mesh, matrix=np.diag([0.5, 0.5, 0.5, 1.0]))) == set()
    other = Mesh(box.vertices, box.faces)
    second = new_buffers(scene_of(other))  # another mesh object: its own buffers
    third = new_buffers(scene_of(box))
    assert len(second) == len(third) == 1 and len(first | second | third) == 3

    refs = [weakref.ref(mesh), weakref.ref(other), weakref.ref(box)]
    del mesh, other, box
    gc.collect()
    assert [r() for r in refs] == [None, None, None]  # nothing kept them alive
    # the collector only notes them; the next operation, with the renderer's own
    # context current, releases the buffers
    assert renderer.info["backend"] == "egl"
    assert not (first | second | third) & set(renderer._meshes)  # their buffers are gone


def test_a_mesh_cannot_change_under_the_renderer() -> None:
    box = trimesh.creation.box()
    vertices = np.array(box.vertices)
    mesh = Mesh(vertices, box.faces)
    vertices[0] = 5.0  # the Mesh made its own copy
    assert mesh.vertices[0, 0] == -0.5
    with pytest.raises(ValueError, match="read-only"):
        mesh.vertices[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        mesh.faces[0] = (0, 0, 0)


def test_a_trimesh_changed_in_place_is_drawn_as_changed(renderer) -> None:
    tm = trimesh.load(str(TUBE), force="mesh", process=False)
    scene = scene_of(tm)
    first = renderer.render(scene).color
    tm.vertices[:, 0] += 0.4  # trimesh tracks in-place changes of its arrays
    changed = renderer.render(scene).color
    assert not np.array_equal(first, changed)
    fresh = trimesh.Trimesh(np.array(tm.vertices), np.array(tm.faces), process=False)
    np.testing.assert_array_equal(changed, renderer.render(scene_of(fresh)).color)


def test_render_takes_a_path_or_says_load_scene(renderer, tmp_path) -> None:
    f = tmp_path / "s.toml"
    f.write_text('[output]\nsize = [8, 8]\n[[objects]]\nprimitive = { kind = "box" }\n')
    assert renderer.render(f).color.shape == (8, 8, 4)
    assert renderer.render(str(f)).size == (8, 8)
    with pytest.raises(TypeError, match=r"glsl_fixedfunc\.load_scene\(path\)"):
        renderer.render({"objects": []})


BAD = [
    (
        lambda: Object(mesh=3),
        "mesh: expected a path (str or pathlib.Path), a glsl_fixedfunc.Mesh or a "
        "trimesh.Trimesh, got 3",
    ),
    (
        lambda: Object(mesh=trimesh.Scene()),
        "mesh: expected a path (str or pathlib.Path), a glsl_fixedfunc.Mesh or a "
        "trimesh.Trimesh, got a trimesh.Scene (load with trimesh.load(path, force='mesh'))",
    ),
    (
        lambda: Mesh(np.zeros((4, 2)), [[0, 1, 2]]),
        "vertices: expected an array of shape (V, 3) (got an array of shape (4, 2) (float64))",
    ),
    (
        lambda: Mesh(np.zeros((3, 3)), [[0, 1, 3]]),
        "faces: expected vertex indices in [0, 2] (got indices from 0 to 3)",
    ),
    (
        lambda: Mesh(np.zeros((3, 3)), np.zeros((0, 3), int)),
        "faces: expected an array of shape (F, 3), F >= 1 (got no faces)",
    ),
    (
        lambda: Mesh([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], [[0, 1, 2]]),
        "vertices: expected finite numbers (row 1 is NaN or infinite)",
    ),
    (
        lambda: Mesh(np.eye(3), [[0, 1, 2]], normals=np.ones((2, 3))),
        "normals: expected an array of shape (3, 3) (got an array of shape (2, 3) (float64))",
    ),
    (
        lambda: Mesh(np.eye(3), [[0, 1, 2]], colors=np.ones((3, 3)) * 2),
        "colors: expected floats in [0, 1] (or uint8)",
    ),
    (
        lambda: Mesh(np.eye(3), [[0, 1, 2]], texture=np.zeros((4, 4, 3), np.uint8)),
        "texture: expected texture coordinates (uv) with it (no uv given)",
    ),
    (
        lambda: Mesh(
            np.eye(3), [[0, 1, 2]], uv=np.zeros((3, 2)), texture=np.zeros((0, 4, 3), "u1")
        ),
        "texture: expected an image of at least 1 x 1 pixels "
        "(got an array of shape (0, 4, 3) (uint8))",
    ),
    (
        lambda: Mesh(
            np.eye(3), [[0, 1, 2]], uv=np.zeros((3, 2)), texture=PILImage.new("L", (4, 0))
        ),
        "texture: expected an image of at least 1 x 1 pixels (4 x 0 pixels)",
    ),
    (
        lambda: Mesh(np.eye(3) * -1e39, [[0, 1, 2]]),
        "vertices: expected numbers of magnitude at most 3.4028235e+38 (float32) "
        "(row 0 has -1e+39)",
    ),
    (
        lambda: Mesh(np.eye(3), [[0, 1, 2]], normals=[[0, 0, 1], [0, 0, 1], [0, 0, 3.5e38]]),
        "normals: expected numbers of magnitude at most 3.4028235e+38 (float32) "
        "(row 2 has 3.5e+38)",
    ),
    (
        lambda: Mesh(np.eye(3), [[0, 1, 2]], uv=[[0, 0], [1, -3.5e38], [0, 1]]),
        "uv: expected numbers of magnitude at most 3.4028235e+38 (float32) (row 1 has -3.5e+38)",
    ),
    (
        lambda: Object(mesh=Mesh(np.eye(3), [[0, 1, 2]]), matrix=np.eye(4) * 1e39),
        "matrix[0][0]: expected a number of magnitude at most 3.4028235e+38 (float32), got 1e+39",
    ),
]


@pytest.mark.parametrize(("make", "message"), BAD)
def test_bad_meshes(make, message) -> None:
    with pytest.raises(SceneError) as info:
        make()
    assert str(info.value) == message


def test_mesh_keyword_typo() -> None:
    with pytest.raises(UnknownKeyError, match=r"^normal: unknown key; did you mean 'normals'\?$"):
        Mesh(np.eye(3), [[0, 1, 2]], normal=np.eye(3))


def test_a_bad_trimesh_is_reported_at_render_time(renderer) -> None:
    tm = trimesh.Trimesh([[0, 0, 0], [1, np.inf, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    with pytest.raises(MeshError) as info:
        renderer.render(scene_of(tm))
    assert str(info.value) == (
        "objects[0].mesh: expected finite vertex coordinates (vertex 1 is NaN or infinite)"
    )


QUAD_V = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
QUAD_F = [[0, 1, 2], [0, 2, 3]]


def test_vertices_beyond_float32_are_refused_not_drawn_blank(renderer, tmp_path) -> None:
    """A Trimesh and an OBJ line ``v -1e39 -1 0``: refused naming the mesh and the
    vertex (they drew a blank image), as a Mesh and scene files refuse them."""
    tm = trimesh.Trimesh(QUAD_V * 1e39, QUAD_F, process=False)
    with pytest.raises(MeshError) as info:
        renderer.render(scene_of(tm))
    assert str(info.value) == (
        "objects[0].mesh: expected vertex coordinates of magnitude at most 3.4028235e+38 "
        "(float32) (vertex 0 has -1e+39)"
    )
    obj = tmp_path / "far.obj"
    obj.write_text("v 0 0 0\nv -1e39 -1 0\nv 1 1 0\nf 1 2 3\n")
    with pytest.raises(MeshError) as info:
        renderer.render(scene_of(str(obj)))
    assert str(info.value) == (
        "objects[0].mesh: expected vertex coordinates of magnitude at most 3.4028235e+38 "
        f"(float32), got '{obj}' (vertex 1 has -1e+39)"
    )


def test_the_largest_float32_is_accepted(renderer) -> None:
    """3.4028235e38 (FLOAT32_MAX as printed; it rounds to FLOAT32_MAX) is a float32:
    accepted in every array; the next value that rounds to infinity is not."""
    from glsl_fixedfunc.model.checks import FLOAT32_MAX, FLOAT32_OVERFLOW

    assert np.float32(3.4028235e38) == np.float32(FLOAT32_MAX)
    for big in (3.4028235e38, -3.4028235e38, FLOAT32_MAX, np.nextafter(FLOAT32_OVERFLOW, 0)):
        v = np.vstack([np.eye(3), [[big, 0, 0]]])
        m = Mesh(v, [[0, 1, 2]], normals=np.full((4, 3), big), uv=np.full((4, 2), big))
        assert np.isfinite(np.float32(m.vertices[3, 0]))
        renderer.render(scene_of(m, normals="mesh"))  # drawn, whatever it shows
        renderer.render(scene_of(trimesh.Trimesh(v, [[0, 1, 2]], process=False)))
    with pytest.raises(MeshError, match=r"^vertices: .* \(row 3 has 3\.40282e\+38\)$"):
        Mesh(np.vstack([np.eye(3), [[FLOAT32_OVERFLOW, 0, 0]]]), [[0, 1, 2]])


def test_stored_normals_beyond_float32_are_refused(renderer) -> None:
    tm = trimesh.Trimesh(
        QUAD_V, QUAD_F, vertex_normals=np.tile([0, 0, 1e39], (4, 1)), process=False
    )
    with pytest.raises(MeshError) as info:
        renderer.render(scene_of(tm, normals="mesh"))
    assert str(info.value) == (
        "objects[0].mesh: expected vertex normals of magnitude at most 3.4028235e+38 "
        "(float32) (normal 0 has 1e+39)"
    )


def test_a_trimesh_with_a_nan_uv_is_refused_as_a_mesh_is(renderer) -> None:
    """It was drawn with that coordinate as 0, where Mesh refuses the same array."""
    from glsl_fixedfunc import Texture

    uv = [[0, 0], [np.nan, 0], [1, 1], [0, 1]]
    with pytest.raises(MeshError, match=r"^uv: expected finite numbers \(row 1 is NaN"):
        Mesh(QUAD_V, QUAD_F, uv=uv)
    tm = trimesh.Trimesh(QUAD_V, QUAD_F, process=False)
    tm.visual = trimesh.visual.TextureVisuals(uv=uv)
    checker = str(ROOT / "glsl_fixedfunc" / "data" / "checker.png")
    with pytest.raises(MeshError) as info:
        renderer.render(scene_of(tm, texture=Texture(image=checker)))
    assert str(info.value) == (
        "objects[0].mesh: expected finite texture coordinates (uv row 1 is NaN or infinite)"
    )


def test_a_trimesh_with_an_empty_image(renderer) -> None:
    """It raised a bare ``ValueError: an empty image``: a scene error naming the
    texture."""
    from glsl_fixedfunc import Texture

    tm = trimesh.Trimesh(QUAD_V, QUAD_F, process=False)
    tm.visual = trimesh.visual.TextureVisuals(
        uv=[[0, 0], [1, 0], [1, 1], [0, 1]], image=PILImage.new("RGB", (4, 0))
    )
    with pytest.raises(SceneError) as info:
        renderer.render(scene_of(tm, texture=Texture(image="mesh")))
    assert str(info.value) == (
        "objects[0].texture.image: expected an image of at least 1 x 1 pixels (4 x 0 pixels)"
    )


def test_mesh_visuals_reach_the_trimesh() -> None:
    v, f = np.eye(3), [[0, 1, 2]]
    colored = Mesh(v, f, colors=np.array([[1.0, 0.0, 0.0], [0, 1, 0], [0, 0, 0.5]]))
    assert colored.colors.dtype == np.uint8
    np.testing.assert_array_equal(
        colored.to_trimesh().visual.vertex_colors,
        [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 128, 255]],
    )
    textured = Mesh(v, f, uv=[[0, 0], [1, 0], [0, 1]], texture=np.full((2, 2, 3), 7, np.uint8))
    tm = textured.to_trimesh()
    np.testing.assert_array_equal(tm.visual.uv, [[0, 0], [1, 0], [0, 1]])
    # kept as its RGBA8 texels
    assert np.asarray(tm.visual.material.image).tolist() == [[[7, 7, 7, 255]] * 2] * 2


def test_vertex_colors_from_memory_are_the_files(renderer) -> None:
    ply = ROOT / "scenes" / "meshes" / "colored_torus.ply"
    loaded = trimesh.load(str(ply), force="mesh", process=False)
    colors = np.asarray(loaded.visual.vertex_colors)
    kw = {"color_material": "ambient_and_diffuse"}
    from_file = scene_of(str(ply), **kw)
    same_pixels(renderer, from_file, scene_of(loaded, **kw))
    same_pixels(
        renderer, from_file, scene_of(Mesh(loaded.vertices, loaded.faces, colors=colors), **kw)
    )
    same_pixels(
        renderer,
        from_file,
        scene_of(Mesh(loaded.vertices, loaded.faces, colors=colors / 255.0), **kw),
    )
    plain = renderer.render(scene_of(Mesh(loaded.vertices, loaded.faces), **kw)).color
    assert not np.array_equal(plain, renderer.render(from_file).color)  # the colors count


def test_a_mesh_pickles_as_its_arrays(renderer) -> None:
    import pickle

    loaded = trimesh.load(str(TUBE), force="mesh", process=False)
    mesh = Mesh(loaded.vertices, loaded.faces)
    scene = scene_of(mesh)
    renderer.render(scene)  # caches made on the mesh
    copy = pickle.loads(pickle.dumps(scene))
    again = copy.objects[0].mesh
    assert again is not mesh and "_triangles" not in again.__dict__
    assert not again.vertices.flags.writeable
    np.testing.assert_array_equal(again.vertices, mesh.vertices)
    same_pixels(renderer, scene, copy)


def test_textured_meshes_from_memory_are_the_files(renderer) -> None:
    from glsl_fixedfunc.model.scene import Texture

    obj_file = ROOT / "scenes" / "meshes" / "crate.obj"  # uv and its own image (crate.mtl)
    loaded = trimesh.load(str(obj_file), force="mesh", process=False)
    image = loaded.visual.material.image
    kw = {"texture": Texture("mesh"), "shading": "phong"}
    from_file = scene_of(str(obj_file), **kw)
    same_pixels(renderer, from_file, scene_of(loaded, **kw))
    for texture in (image, np.asarray(image.convert("RGBA"))):
        mesh = Mesh(loaded.vertices, loaded.faces, uv=loaded.visual.uv, texture=texture)
        same_pixels(renderer, from_file, scene_of(mesh, **kw))
    bare = renderer.render(scene_of(Mesh(loaded.vertices, loaded.faces), shading="phong")).color
    assert not np.array_equal(bare, renderer.render(from_file).color)  # the texture counts
