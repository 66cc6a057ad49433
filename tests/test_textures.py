"""Textures on one unit (OpenGL 2.1 sections 3.8 and 3.8.13): coordinates and
orientation, every environment mode against the float64 reference, separate
specular after texturing, the cache, and the errors for bad textures."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.errors import MeshError, SceneError
from glsl_fixedfunc.geometry.triangles import build_mesh, plane
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.model.scene import (
    Camera,
    Light,
    LightModel,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
    Texture,
)
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.shading.shader_key import ShaderKey
from glsl_fixedfunc.verify.compare import figures
from glsl_fixedfunc.verify.feature_matrix import base_scene, configurations, data_file
from glsl_fixedfunc.verify.reference import ReferenceRenderer, sample_texture

ROOT = Path(__file__).resolve().parent.parent
CHECKER = data_file("checker.png")
QUAD = data_file("tiled_quad.obj")
CRATE = str(ROOT / "scenes" / "meshes" / "crate.obj")


@pytest.fixture(scope="module")
def reference():
    return ReferenceRenderer()


def _square(texture: Texture, size: int = 16, **obj) -> Scene:
    """The plane primitive filling the viewport exactly (ortho), unlit, textured."""
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("plane", size=2.0, subdivisions=1),
                lighting=False,
                texture=texture,
                **obj,
            ),
        ),
        camera=Camera(projection="ortho", ortho=(-1.0, 1.0, -1.0, 1.0), near=0.5, far=5.0),
        output=Output(size=(size, size)),
    )


def test_plane_texture_coordinates_follow_the_format():
    t = plane(4.0, 2)
    # (0, 0) at (-size/2, -size/2), (1, 1) at (+size/2, +size/2), linear between
    assert np.allclose(t.uv, (t.vertices[:, :2] + 2.0) / 4.0)


def test_obj_texture_coordinates_as_stored():
    mesh = build_mesh(Object(mesh=QUAD, texture=Texture(image=CHECKER)), "gouraud")
    vt = np.array(
        [[float(x) for x in line.split()[1:]] for line in open(QUAD) if line.startswith("vt ")]
    )
    assert mesh.uv is not None and mesh.uv.min() == -1.0 and mesh.uv.max() == 2.0
    assert sorted(map(tuple, mesh.uv.tolist())) == sorted(map(tuple, vt.tolist()))
    # untextured objects carry no coordinates
    assert build_mesh(Object(mesh=QUAD), "gouraud").uv is None


def test_bottom_left_of_the_image_is_texture_origin(renderer):
    """An 8 x 8 texture on a 16 x 16 viewport, GL_NEAREST, GL_REPLACE: each texel
    covers 2 x 2 pixels, the image's bottom-left texel at the window's bottom-left."""
    img = renderer.render(_square(Texture(image=CHECKER, env="replace", filter="nearest")))
    png = np.asarray(Image.open(CHECKER).convert("RGBA"))
    # image rows are top first on both sides: pixel (y, x) shows texel (y // 2, x // 2)
    assert np.array_equal(img.color, np.repeat(np.repeat(png, 2, axis=0), 2, axis=1))
    assert tuple(img.color[-1, 0]) == (220, 30, 30, 255)  # the marked bottom-left texel


def test_image_without_alpha_gets_alpha_255(renderer, tmp_path):
    p = tmp_path / "rgb.png"
    Image.fromarray(np.full((2, 2, 3), (10, 20, 30), np.uint8)).save(p)
    img = renderer.render(_square(Texture(image=str(p), env="replace")))
    assert (img.color == (10, 20, 30, 255)).all()


@pytest.mark.parametrize("env", ["modulate", "replace", "decal", "blend", "add"])
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_env_modes_against_the_reference(renderer, reference, env, shading):
    """Lit, two-sided, separate specular, fog; the texture applied per fragment
    after lighting in every shading mode."""
    name = f"texture env {env}"
    s = dict(configurations(80))[name]
    s = replace(
        s,
        light_model=LightModel(two_side=True, color_control="separate_specular_color"),
        fog=None if env != "blend" else s.fog,
    ).with_shading(shading)
    f = figures(renderer.render(s), reference.render(s))
    assert f.coverage_diff == 0 and f.covered >= 0.7 * f.pixels, f  # measured 0.734
    # the share is of the covered pixels; measured at most 6 of 4698 (replace)
    assert f.share_over_1 <= 0.0015 and f.max_lsb <= 2, f


@pytest.mark.parametrize("wrap", ["repeat", "clamp_to_edge", "mirrored_repeat"])
@pytest.mark.parametrize("filter", ["nearest", "linear"])
def test_wrap_and_filter_against_the_reference(renderer, reference, wrap, filter):
    s = dict(configurations(80))[f"texture wrap {wrap}"]
    floor = s.objects[1]
    s = replace(
        s, objects=(s.objects[0], replace(floor, texture=replace(floor.texture, filter=filter)))
    )
    f = figures(renderer.render(s), reference.render(s))
    assert f.coverage_diff == 0
    # measured: 0 LSB (nearest), at most 1 (linear); the reference interpolates
    # from unsnapped window coordinates, as llvmpipe does
    assert f.max_lsb <= (0 if filter == "nearest" else 1), f


@pytest.mark.parametrize("wrap", ["repeat", "clamp_to_edge", "mirrored_repeat"])
def test_nearest_exactly_on_texel_boundaries(oracle, reference, tmp_path, wrap):
    """Every pixel center exactly on a texel boundary (u = 8 s an odd integer, exact
    in float32), s from -1 to 3: GL_NEAREST takes texel floor(u) after the wrap
    (sections 3.8.7, 3.8.8), in mirrored sections too, and Mesa picks the same."""
    obj = tmp_path / "quad.obj"
    obj.write_text(
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt -1 -1\nvt 3 -1\nvt 3 3\nvt -1 3\n"
        "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n"
    )
    png = tmp_path / "ramp.png"
    i = np.arange(8)
    texels = np.zeros((8, 8, 3), np.uint8)
    texels[..., 0] = i[None, :] * 30
    texels[..., 1] = i[::-1, None] * 30
    Image.fromarray(texels).save(png)
    s = _square(Texture(image=str(png), env="replace", filter="nearest", wrap=wrap))
    s = replace(s, objects=(replace(s.objects[0], primitive=None, mesh=str(obj)),))
    mesa = oracle.render(s).color
    ref = reference.render(s).color
    assert np.array_equal(ref, mesa)
    assert len(np.unique(mesa[8, :, 0])) >= 4


def test_reference_sampler_rules():
    """Texel centers at half-integers; wrap modes on the coordinate (3.8.7)."""
    tex = np.arange(4, dtype=np.float64).reshape(1, 4, 1).repeat(4, axis=2)  # 1 x 4 texels
    at = np.array([[0.125, 0.5], [0.25, 0.5], [1.125, 0.5], [-0.125, 0.5], [0.0, 0.5]])
    lin = sample_texture(tex, at, "repeat", "linear")[:, 0]
    assert lin.tolist() == [0.0, 0.5, 0.0, 3.0, 1.5]  # 0.0 blends texels 3 and 0
    assert sample_texture(tex, at, "clamp_to_edge", "linear")[:, 0].tolist() == [
        0.0,
        0.5,
        3.0,
        0.0,
        0.0,
    ]
    assert sample_texture(tex, at, "mirrored_repeat", "nearest")[:, 0].tolist() == [
        0.0,
        1.0,
        3.0,
        0.0,
        0.0,
    ]


def test_separate_specular_survives_a_dark_texture(renderer, reference):
    """GL_SEPARATE_SPECULAR_COLOR adds the specular term after texturing: on a dark
    texture the highlight stays white; with a single color it is darkened too."""
    scene = load_scene(ROOT / "scenes" / "separate_specular_texture.toml").with_size(96, 72)
    single = replace(scene, light_model=replace(scene.light_model, color_control="single_color"))
    sep_img = renderer.render(scene).color
    single_img = renderer.render(single).color
    assert sep_img[..., :3].max() >= 250
    assert single_img[..., :3].max() < 120
    for s in (scene, single):
        f = figures(renderer.render(s), reference.render(s))
        assert f.coverage_diff == 0 and f.share_over_1 <= 0.001, f


def test_mesh_image_from_obj_and_mtl():
    from glsl_fixedfunc.geometry.textures import texture_image

    obj = Object(mesh=CRATE, texture=Texture(image="mesh"))
    img = texture_image(obj)
    png = np.asarray(Image.open(ROOT / "scenes" / "meshes" / "crate.png").convert("RGBA"))
    assert np.array_equal(img.pixels, png[::-1])  # bottom row first


def test_env_mode_is_shape_wrap_and_filter_are_not(tmp_path):
    def key(**kw):
        s = _square(Texture(image=CHECKER, **kw))
        return ShaderKey.for_object(s, s.objects[0])

    assert key(wrap="repeat", filter="nearest") == key(wrap="mirrored_repeat", filter="mipmap")
    assert key(env_color=(1, 0, 0, 1)) == key(env_color=(0, 1, 0, 1))
    assert len({key(env=e) for e in ("modulate", "replace", "decal", "blend", "add")}) == 5
    untextured = replace(_square(Texture(image=CHECKER)).objects[0], texture=None)
    assert ShaderKey.for_object(Scene(objects=(untextured,)), untextured).texture_env == "none"


def test_textures_are_cached_by_file_and_time(tmp_path):
    p = tmp_path / "t.png"
    Image.fromarray(np.full((2, 2, 4), (200, 0, 0, 255), np.uint8)).save(p)
    s = _square(Texture(image=str(p), env="replace"), size=8)
    other = replace(s, output=Output(size=(8, 8), background=(0, 0, 1, 1)))
    with Renderer() as r:
        assert (r.render(s).color == (200, 0, 0, 255)).all()
        r.render(s)
        r.render(other)  # another scene, same image
        assert r.texture_uploads == 1
        Image.fromarray(np.full((2, 2, 4), (0, 90, 0, 255), np.uint8)).save(p)
        st = p.stat()
        os.utime(p, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
        assert (r.render(s).color == (0, 90, 0, 255)).all()
        assert r.texture_uploads == 2


# ------------------------------------------------------------------ bad input


def _scene_file(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "scene.toml"
    path.write_text(body)
    return path


def _cases(tmp_path: Path, limit: int = 16384) -> dict[str, tuple[str, str]]:
    (tmp_path / "bad.png").write_text("not an image\n")
    Image.fromarray(np.zeros((1, limit + 1, 3), np.uint8)).save(tmp_path / "wide.png")
    (tmp_path / "uv_only.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"
    )
    return {
        "no-uv": (
            '[[objects]]\nprimitive = { kind = "icosphere" }\n'
            f'texture = {{ image = "{CHECKER}" }}\n',
            "objects[0].texture: expected texture coordinates for a textured object (OBJ vt, "
            'PLY s/t or u/v, glTF TEXCOORD_0; of the primitives only "plane" has them), got '
            "'primitive \"icosphere\"' (the mesh has none)",
        ),
        "unreadable-image": (
            '[[objects]]\nprimitive = { kind = "plane" }\ntexture = { image = "bad.png" }\n',
            f"objects[0].texture.image: expected a PNG or JPEG image Pillow can read, got "
            f"'{tmp_path}/bad.png' (UnidentifiedImageError: cannot identify image file "
            f"'{tmp_path}/bad.png')",
        ),
        "too-large": (
            '[[objects]]\nprimitive = { kind = "plane" }\ntexture = { image = "wide.png" }\n',
            f"objects[0].texture.image: expected an image of at most {limit} x {limit} pixels "
            f"(this context's GL_MAX_TEXTURE_SIZE), got '{tmp_path}/wide.png' ({limit + 1} x 1)",
        ),
        "no-mesh-image": (
            '[[objects]]\nmesh = "uv_only.obj"\ntexture = { image = "mesh" }\n',
            "objects[0].texture.image: expected a mesh with an image of its own for image = "
            '"mesh" (OBJ+MTL map_Kd, glTF base color texture), got '
            f"'{tmp_path}/uv_only.obj' (the mesh has none)",
        ),
    }


@pytest.mark.parametrize("case", ["no-uv", "unreadable-image", "too-large", "no-mesh-image"])
def test_bad_textures(tmp_path, renderer, case):
    limit = int(renderer.ctx.info["GL_MAX_TEXTURE_SIZE"])
    body, message = _cases(tmp_path, limit)[case]
    path = _scene_file(tmp_path, body)
    with pytest.raises(SceneError) as info:
        renderer.render(load_scene(path))
    if case in ("no-uv", "no-mesh-image"):
        assert isinstance(info.value, MeshError)
    assert str(info.value) == f"{path}: {message}"


def test_bad_texture_from_the_command_line(tmp_path):
    body, message = _cases(tmp_path)["unreadable-image"]
    path = _scene_file(tmp_path, body)
    out = tmp_path / "out.png"
    out.write_bytes(b"keep me")
    res = subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", "render", str(path), "-o", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert res.returncode == 2, res.stderr
    assert res.stderr.strip() == f"glsl-fixedfunc: error: {path}: {message}"
    assert out.read_bytes() == b"keep me"


def test_texture_table_errors(tmp_path):
    path = _scene_file(
        tmp_path,
        '[[objects]]\nprimitive = { kind = "plane" }\n'
        f'texture = {{ image = "{CHECKER}", env = "multiply" }}\n',
    )
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value) == (
        f"{path}: objects[0].texture.env: expected one of "
        '"modulate", "replace", "decal", "blend", "add", got \'multiply\''
    )


def test_material_of_a_textured_object_still_lights(renderer, reference):
    """GL_MODULATE: the lit color times the texel, the lit color from the
    material and lights (a sanity check against the reference with a point light)."""
    s = base_scene(64)
    floor = replace(
        s.objects[1],
        material=Material(diffuse=(1, 1, 1, 1), specular=(1, 1, 1, 1), shininess=20),
        texture=Texture(image=CHECKER, filter="nearest"),
    )
    s = replace(s, objects=(s.objects[0], floor), lights=(Light(position=(0.5, -0.5, 1.0, 1.0)),))
    f = figures(renderer.render(s), reference.render(s))
    assert f.coverage_diff == 0 and f.share_over_1 <= 0.001, f


def test_image_of_a_mesh_in_memory(renderer, oracle):
    """``image = "mesh"`` on a glsl_fixedfunc.Mesh takes the image given with it,
    row 0 at the top as image arrays have it."""
    from glsl_fixedfunc import Mesh

    texels = np.zeros((2, 2, 3), np.uint8)
    texels[0, 0] = (255, 0, 0)
    texels[1, 1] = (0, 255, 0)
    m = Mesh(
        vertices=[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
        faces=[[0, 1, 2], [0, 2, 3]],
        uv=[[0, 0], [1, 0], [1, 1], [0, 1]],
        texture=texels,
    )
    s = _square(Texture(image="mesh", env="replace", filter="nearest"), size=8)
    s = replace(s, objects=(replace(s.objects[0], primitive=None, mesh=m),))
    img = renderer.render(s)
    want = np.repeat(np.repeat(np.dstack([texels, np.full((2, 2), 255, np.uint8)]), 4, 0), 4, 1)
    assert np.array_equal(img.color, want)
    assert figures(img, oracle.render(s)).max_lsb == 0


def test_the_texture_cache_is_bounded(tmp_path, monkeypatch):
    """At most TEXTURE_CACHE_SIZE images stay uploaded; an evicted one comes back
    right."""
    from glsl_fixedfunc.render import texture_cache

    monkeypatch.setattr(texture_cache, "TEXTURE_CACHE_SIZE", 2)
    scenes = []
    for k in range(4):
        p = tmp_path / f"t{k}.png"
        Image.fromarray(np.full((2, 2, 4), (40 * k, 10, 200, 255), np.uint8)).save(p)
        scenes.append(_square(Texture(image=str(p), env="replace"), size=4))
    with Renderer() as r:
        for k, s in enumerate(scenes + scenes[:1]):
            assert (r.render(s).color == (40 * (k % 4), 10, 200, 255)).all()
        assert r.cache_sizes["textures"] == 2 and r.texture_uploads == 5


def test_gltf_base_color_texture(tmp_path):
    """``image = "mesh"`` on a glTF binary: its base color texture, as trimesh loads it."""
    import trimesh

    from glsl_fixedfunc.geometry.textures import texture_image

    texels = np.zeros((4, 4, 3), np.uint8)
    texels[0, :] = (250, 20, 20)  # the top row
    m = trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces=[[0, 1, 2]], process=False
    )
    m.visual = trimesh.visual.TextureVisuals(
        uv=[[0, 0], [1, 0], [0, 1]], image=Image.fromarray(texels)
    )
    path = tmp_path / "tri.glb"
    m.export(path)
    img = texture_image(Object(mesh=str(path), texture=Texture(image="mesh")))
    assert img.pixels.shape == (4, 4, 4)
    assert tuple(img.pixels[-1, 0]) == (250, 20, 20, 255)  # bottom row first: the top is last
    assert (
        build_mesh(Object(mesh=str(path), texture=Texture(image="mesh")), "gouraud").uv is not None
    )


def test_editing_the_png_of_an_obj_and_mtl_changes_the_next_render(renderer, tmp_path):
    """image = "mesh": the cache sees the files trimesh resolved (the MTL and its
    map_Kd image), not only the mesh file's time."""
    import shutil

    from glsl_fixedfunc.geometry.triangles import mesh_inputs

    for name in ("crate.obj", "crate.mtl", "crate.png"):
        shutil.copy(ROOT / "scenes" / "meshes" / name, tmp_path / name)
    obj = str(tmp_path / "crate.obj")
    s = _square(Texture(image="mesh", env="replace", filter="nearest"), size=8)
    s = replace(s, objects=(replace(s.objects[0], primitive=None, mesh=obj),))
    before = renderer.render(s).color
    assert str(tmp_path / "crate.png") in {p for p, _, _ in mesh_inputs(obj)}
    mesh_time = os.stat(obj).st_mtime_ns
    Image.new("RGB", (4, 4), (10, 200, 30)).save(tmp_path / "crate.png")
    assert os.stat(obj).st_mtime_ns == mesh_time  # the mesh file is untouched
    img = renderer.render(s)
    after = img.color
    drawn = img.depth < 1.0
    assert drawn.sum() > 10
    assert (after[drawn][:, :3] == (10, 200, 30)).all()
    assert not np.array_equal(before, after)
