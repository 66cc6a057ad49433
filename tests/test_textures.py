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
    assert ShaderKey.for_object(Scene(objects=(untextured,)), untextured).textures == ()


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
            'PLY s/t or u/v, glTF TEXCOORD_0; of the primitives only "plane" has them; or '
            "texgen), got "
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
        '"modulate", "replace", "decal", "blend", "add", "combine", got \'multiply\''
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


# ---------------------------------------------------------------- 16-bit and float texels


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    import struct
    import zlib

    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _paeth(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    p = a + b - c
    pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
    return np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))


def png16(samples: np.ndarray, color_type: int) -> bytes:
    """A 16-bit PNG written by hand (Pillow writes none of several channels): the
    (H, W, C) unsigned shorts, row k filtered with PNG filter k mod 5 (None, Sub,
    Up, Average, Paeth), so that undoing every filter is exercised."""
    import struct
    import zlib

    h, w, channels = samples.shape
    bpp = 2 * channels
    raw = np.ascontiguousarray(samples, ">u2").view(np.uint8).reshape(h, w * bpp).astype(np.int64)
    rows = []
    for y in range(h):
        x = raw[y]
        prior = raw[y - 1] if y else np.zeros_like(x)
        left = np.concatenate([np.zeros(bpp, np.int64), x[:-bpp]])
        up_left = np.concatenate([np.zeros(bpp, np.int64), prior[:-bpp]])
        kind = y % 5
        predictor = [0, left, prior, (left + prior) // 2, _paeth(left, prior, up_left)][kind]
        rows.append(bytes([kind]) + ((x - predictor) % 256).astype(np.uint8).tobytes())
    header = struct.pack(">IIBBBBB", w, h, 16, color_type, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + _png_chunk(b"IHDR", header)
        + _png_chunk(b"IDAT", zlib.compress(b"".join(rows)))
        + _png_chunk(b"IEND", b"")
    )


def mesa_texels(oracle, data: np.ndarray, fmt: str, kind: str) -> np.ndarray:
    """What Mesa stores for ``data`` given to glTexImage2D (internal format
    GL_RGBA8, ``fmt``/``kind`` the data's format and type), read back with
    glGetTexImage as RGBA unsigned bytes: the independent reference of the
    conversion to texels (section 3.8.1, table 2.9)."""
    from OpenGL import GL

    h, w = data.shape[:2]
    with oracle.current():
        name = GL.glGenTextures(1)
        try:
            GL.glBindTexture(GL.GL_TEXTURE_2D, name)
            GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
            GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
            GL.glTexImage2D(
                GL.GL_TEXTURE_2D, 0, GL.GL_RGBA8, w, h, 0,
                getattr(GL, f"GL_{fmt}"), getattr(GL, f"GL_{kind}"), np.ascontiguousarray(data),
            )  # fmt: skip
            out = GL.glGetTexImage(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE)
        finally:
            GL.glDeleteTextures(1, [name])
    return np.frombuffer(out, np.uint8).reshape(h, w, 4)


def test_a_16_bit_gray_png_renders_its_value(renderer, oracle, tmp_path):
    """150 x 257 in a 16-bit PNG is 150 / 255 (table 2.9: c / 65535), not the
    saturated white Pillow's conversion to 8 bits made of it."""
    path = tmp_path / "gray16.png"
    Image.fromarray(np.full((4, 4), 150 * 257, np.uint16)).save(path)
    assert path.read_bytes()[24] == 16  # IHDR's bit depth: the file is 16-bit
    for env in ("replace", "modulate"):  # unlit, current color white: both give the texel
        s = _square(Texture(image=str(path), env=env, filter="nearest"), size=8)
        img = renderer.render(s)
        assert (img.color == (150, 150, 150, 255)).all(), env
        assert figures(img, oracle.render(s)).max_lsb == 0


@pytest.mark.parametrize(
    "color_type,fmt", [(0, "LUMINANCE"), (2, "RGB"), (4, "LUMINANCE_ALPHA"), (6, "RGBA")]
)
def test_16_bit_pngs_are_the_texels_mesa_stores(oracle, tmp_path, color_type, fmt):
    """Every 16-bit PNG color type, all five row filters, random samples: the
    texels are what Mesa's glTexImage2D stores for the same unsigned shorts, and
    round(c x 255 / 65535) (Pillow alone keeps c // 256 of several channels)."""
    from glsl_fixedfunc.geometry.textures import texture_image

    channels = {0: 1, 2: 3, 4: 2, 6: 4}[color_type]
    samples = np.random.default_rng(color_type).integers(0, 65536, (10, 7, channels), np.uint16)
    samples[0, :2] = [[150 * 257] * channels, [255] * channels]  # 150, and 1 not 0
    path = tmp_path / f"type{color_type}.png"
    path.write_bytes(png16(samples, color_type))
    got = texture_image(Object(primitive=Primitive.make("plane"), texture=Texture(str(path))))
    top_first = got.pixels[::-1]
    # glTexImage2D's rows are as given here, top first
    want = mesa_texels(oracle, samples, fmt, "UNSIGNED_SHORT")
    assert np.array_equal(top_first, want)
    expanded = {1: [0, 0, 0], 2: [0, 0, 0, 1], 3: [0, 1, 2], 4: [0, 1, 2, 3]}[channels]
    computed = np.round(samples[..., expanded] * 255.0 / 65535.0).astype(np.uint8)
    assert np.array_equal(top_first[..., : len(expanded)], computed)
    assert tuple(top_first[0, 0, :3]) == (150, 150, 150) and top_first[0, 1, 0] == 1


def test_the_transparent_color_of_a_16_bit_png(tmp_path):
    """A tRNS chunk's 16-bit color is alpha 0, every other pixel alpha 255."""
    from glsl_fixedfunc.geometry.textures import texture_image

    samples = np.array([[[1000, 2000, 3000], [1000, 2000, 3001]]], np.uint16)
    data = png16(samples, 2)
    trns = _png_chunk(b"tRNS", np.array([1000, 2000, 3000], ">u2").tobytes())
    path = tmp_path / "trns.png"
    path.write_bytes(data[:-12] + trns + data[-12:])  # before IEND
    got = texture_image(Object(primitive=Primitive.make("plane"), texture=Texture(str(path))))
    assert got.pixels[0, :, 3].tolist() == [0, 255]


def test_float_and_unsigned_short_conversions_are_mesas(oracle):
    """Every unsigned short, and floats at every halfway point (k + 0.5) / 255
    (rounded to even as Mesa rounds), below 0, above 1 and infinite."""
    from glsl_fixedfunc.model.texels import float_to_8, unsigned_short_to_8

    c = np.arange(65536, dtype=np.uint16).reshape(256, 256)
    assert np.array_equal(
        mesa_texels(oracle, c, "LUMINANCE", "UNSIGNED_SHORT")[..., 0], unsigned_short_to_8(c)
    )
    k = np.arange(256)
    f = np.concatenate([(k + 0.5) / 255, k / 255, [-1.0, 2.0, np.inf, -np.inf, 1e-45, 0.999]])
    f = f.astype(np.float32).reshape(1, -1)
    ours = float_to_8(f)
    assert np.array_equal(mesa_texels(oracle, f, "LUMINANCE", "FLOAT")[..., 0], ours)
    assert (ours != np.floor(f * np.float32(255) + np.float32(0.5))).any()  # ties to even
    assert ours[0, -6:].tolist() == [0, 255, 255, 0, 0, 255]


@pytest.mark.parametrize(
    "mode,values,texel",
    [
        ("I;16", np.full((2, 2), 150 * 257, np.uint16), 150),
        ("I;16B", np.full((2, 2), 150 * 257, ">u2"), 150),
        ("I;16", np.full((2, 2), 255, np.uint16), 1),
        ("F", np.full((2, 2), 150 / 255, np.float32), 150),
        ("F", np.full((2, 2), 7.5, np.float32), 255),
        ("F", np.full((2, 2), -0.5, np.float32), 0),
    ],
)
def test_pil_images_in_memory_of_16_bit_and_float_pixels(renderer, oracle, mode, values, texel):
    """``Mesh(texture=PIL image)`` in mode I;16 or F: c / 65535 and the float
    clamped to [0, 1], then 8 bits (mode I;16 came out white and F black)."""
    from glsl_fixedfunc import Mesh

    im = Image.fromarray(values)
    assert im.mode == mode
    m = Mesh(
        vertices=[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
        faces=[[0, 1, 2], [0, 2, 3]],
        uv=[[0, 0], [1, 0], [1, 1], [0, 1]],
        texture=im,
    )
    s = _square(Texture(image="mesh", env="replace", filter="nearest"), size=4)
    s = replace(s, objects=(replace(s.objects[0], primitive=None, mesh=m),))
    img = renderer.render(s)
    assert (img.color == (texel, texel, texel, 255)).all()
    assert figures(img, oracle.render(s)).max_lsb == 0


@pytest.mark.parametrize(
    "mode,reason",
    [
        ("I", "32-bit signed integers have no one reading as texels: convert the image to "
              "I;16 (c / 65535), F (clamped to [0, 1]) or an 8-bit mode"),
        ("LAB", "CIELAB needs a color profile to become RGB: convert the image to RGB first"),
    ],
)  # fmt: skip
def test_modes_without_a_reading_as_texels_are_refused_by_name(renderer, tmp_path, mode, reason):
    from glsl_fixedfunc import Mesh
    from glsl_fixedfunc.model.texels import MODES_EXPECTED

    im = Image.new(mode, (2, 2))
    with pytest.raises(MeshError) as info:
        Mesh(np.eye(3), [[0, 1, 2]], uv=np.zeros((3, 2)), texture=im)
    assert str(info.value) == f"texture: expected {MODES_EXPECTED} (mode {mode}: {reason})"
    assert MODES_EXPECTED.startswith("an image of 8-bit channels (1, L, P, PA, LA, La, RGB,")
    if mode == "I":  # a file in mode I: a 32-bit TIFF
        path = tmp_path / "i32.tif"
        Image.fromarray(np.full((2, 2), 70000, np.int32)).save(path)
        assert Image.open(path).mode == "I"
        with pytest.raises(SceneError) as info:
            renderer.render(_square(Texture(image=str(path))))
        assert str(info.value) == (
            f"objects[0].texture.image: expected {MODES_EXPECTED}, got '{path}' (mode I: {reason})"
        )


@pytest.mark.parametrize("mode", ["1", "L", "P", "PA", "LA", "La", "RGBa", "CMYK", "YCbCr", "HSV"])
def test_8_bit_modes_are_pillows_rgba(mode):
    """The 8-bit modes become the RGBA Pillow converts them to (La by way of LA)."""
    from glsl_fixedfunc.model.texels import image_rgba8

    rgba = Image.fromarray(np.random.default_rng(1).integers(0, 256, (3, 5, 4), np.uint8), "RGBA")
    im = rgba.convert(mode)
    want = np.asarray((im.convert("LA") if mode == "La" else im).convert("RGBA"))
    assert np.array_equal(image_rgba8(im), want)
