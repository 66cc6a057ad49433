"""Texture units in every export path (issue 24): the exported shaders of
glsl330 and es300, drawn from their files alone in OpenGL 3.3 core and OpenGL ES
3.0 contexts, and the WebGL 2 page in headless Chromium, against the renderer;
uniforms.json's units (images, sampler state, the TextureUnits block where GL
reads it); what OpenGL ES and WebGL 2 refuse and why; and ``export
--legacy-calls`` replayed on Mesa's fixed-function pipeline. The scenes cover
several units and coordinate sets, GL_COMBINE with crossbar sources and scales,
the base formats under the classic modes, texgen (sphere map, eye and object
linear with a texture matrix and q), cube maps, explicit mip levels with their
limits and bias beside a generated chain, and the wrap modes with GL_CLAMP and
borders."""

from __future__ import annotations

import ctypes
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.export import export_files, export_scene, legacy_calls
from glsl_fixedfunc.model.mesh import Mesh
from glsl_fixedfunc.model.scene import Camera, Light, Object, Output, Primitive, Scene
from glsl_fixedfunc.model.texturing import Texture
from glsl_fixedfunc.render.plan import plan_scene
from glsl_fixedfunc.render.texture_cache import sampling_state
from glsl_fixedfunc.verify.compare import figures
from glsl_fixedfunc.verify.exported import (
    agreement,
    browser_images,
    draw_export,
    find_browser,
    marked_background,
)


def make_images(folder: Path) -> dict[str, str]:
    """Small images: RGBA and RGB noise, gray, gray with alpha, a mip chain of flat
    colors (16x16 .. 1x1), six cube faces."""
    rng = np.random.default_rng(24)
    out = {}

    def save(name: str, array: np.ndarray, mode: str) -> None:
        path = folder / f"{name}.png"
        Image.fromarray(array, mode).save(path)
        out[name] = str(path)

    save("rgba", rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), "RGBA")
    save("rgb", rng.integers(0, 256, (16, 16, 3), dtype=np.uint8), "RGB")
    save("gray", rng.integers(0, 256, (8, 8), dtype=np.uint8), "L")
    save("gray_alpha", rng.integers(0, 256, (4, 4, 2), dtype=np.uint8), "LA")
    for k, size in enumerate((16, 8, 4, 2, 1)):
        color = np.array([50 * k + 20, 230 - 45 * k, (90 + 70 * k) % 256], np.uint8)
        save(f"level{k}", np.tile(color, (size, size, 1)), "RGB")
    for k in range(6):
        save(f"face{k}", rng.integers(0, 256, (4, 4, 3), dtype=np.uint8), "RGB")
    return out


QUAD = Primitive.make("plane", size=2.0, subdivisions=1)
SPHERE = Primitive.make("icosphere", subdivisions=2)
ORTHO = Camera(projection="ortho", ortho=(-1.25, 1.25, -1.25, 1.25), near=0.5, far=5.0)
LIGHT = (Light(position=(1.0, 1.0, 2.0, 0.0)),)


def _two_sets() -> Mesh:
    """A quad with two sets of texture coordinates (set 1 scaled by 3)."""
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    uv0 = (v[:, :2] + 1) / 2
    return Mesh(vertices=v, faces=[[0, 1, 2], [0, 2, 3]], uv=[uv0, uv0 * 3 - 1])


def scenes(img: dict[str, str], size: int = 40) -> dict[str, Scene]:
    """Scenes by name: each a few units' worth of texture state."""
    out = Output(size=(size, size))
    flat = dict(lighting=False)

    def one(*objects: Object, camera: Camera = ORTHO, lights=()) -> Scene:
        return Scene(objects=objects, camera=camera, lights=lights, output=out)

    tilted = Camera(eye=(0.0, -2.2, 1.0), target=(0.0, 0.3, 0.0), fovy=60.0)
    return {
        # three units: modulate, a luminance unit combined by interpolation with the
        # constant, a second coordinate set added signed, a crossbar source
        "multi_unit": one(
            Object(
                mesh=_two_sets(),
                color=(0.9, 0.8, 0.7, 1.0),
                textures=(
                    Texture(image=img["rgba"], filter="nearest"),
                    Texture(
                        image=img["gray"],
                        env="combine",
                        combine_rgb="interpolate",
                        source1_rgb="constant",
                        source2_rgb="texture0",
                        operand2_rgb="src_color",
                        combine_alpha="replace",
                        source0_alpha="previous",
                        env_color=(0.2, 0.5, 0.9, 1.0),
                    ),
                    Texture(
                        image=img["rgb"],
                        uv_set=1,
                        env="combine",
                        combine_rgb="add_signed",
                        source0_rgb="previous",
                        source1_rgb="texture",
                        rgb_scale=2.0,
                        combine_alpha="modulate",
                        alpha_scale=1.0,
                        wrap="mirrored_repeat",
                    ),
                ),
                **flat,
            )
        ),
        # combine functions and scales: subtract, dot3_rgba, modulate x4
        "combine": one(
            Object(
                primitive=QUAD,
                color=(0.6, 0.3, 0.8, 0.9),
                textures=(
                    Texture(
                        image=img["rgb"],
                        env="combine",
                        combine_rgb="subtract",
                        source0_rgb="primary_color",
                        source1_rgb="texture",
                        operand1_rgb="one_minus_src_color",
                        combine_alpha="add",
                        source1_alpha="constant",
                        env_color=(0.1, 0.2, 0.3, 0.25),
                    ),
                    Texture(
                        image=img["rgba"],
                        env="combine",
                        combine_rgb="dot3_rgba",
                        source0_rgb="texture",
                        source1_rgb="previous",
                        filter="nearest",
                    ),
                    Texture(
                        image=img["gray"],
                        env="combine",
                        combine_rgb="modulate",
                        combine_alpha="modulate",
                        rgb_scale=4.0,
                        alpha_scale=2.0,
                        operand0_rgb="one_minus_src_color",
                    ),
                ),
                **flat,
            )
        ),  # fmt: skip
        # base formats under the classic modes
        "formats": one(
            *(
                Object(
                    primitive=Primitive.make("plane", size=1.0, subdivisions=1),
                    matrix=((1, 0, 0, x), (0, 1, 0, y), (0, 0, 1, 0), (0, 0, 0, 1)),
                    color=(0.8, 0.6, 0.4, 0.7),
                    texture=Texture(
                        image=img[image],
                        format=fmt,
                        env=env,
                        filter="nearest",
                        env_color=(0.3, 0.9, 0.2, 0.6),
                    ),
                    **flat,
                )
                for (image, fmt, env), (x, y) in zip(
                    (
                        ("gray", None, "modulate"),
                        ("gray_alpha", None, "blend"),
                        ("rgba", "intensity", "add"),
                        ("rgba", "alpha", "replace"),
                        ("rgba", "luminance", "decal"),
                        ("gray_alpha", "luminance_alpha", "decal"),
                    ),
                    ((-0.6, 0.6), (0.6, 0.6), (-0.6, 0.0), (0.6, 0.0), (-0.6, -0.6), (0.6, -0.6)),
                )
            )
        ),  # fmt: skip
        # texgen: a sphere map on a lit sphere, eye-linear planes with a texture
        # matrix (projective), object-linear with q generated
        "texgen": one(
            Object(
                primitive=SPHERE,
                matrix=((0.6, 0, 0, -0.55), (0, 0.6, 0, 0.4), (0, 0, 0.6, 0), (0, 0, 0, 1)),
                texture=Texture(image=img["rgb"], texgen="sphere_map"),
            ),
            Object(
                primitive=SPHERE,
                matrix=((0.6, 0, 0, 0.55), (0, 0.6, 0, 0.4), (0, 0, 0.6, 0), (0, 0, 0, 1)),
                texture=Texture(
                    image=img["rgba"],
                    texgen="eye_linear",
                    eye_plane_s=(1.5, 0.2, 0.0, 0.5),
                    eye_plane_t=(0.0, 1.0, 0.5, 0.25),
                    matrix=((1, 0.2, 0, 0.1), (0, 1, 0, 0), (0, 0, 1, 0), (0.1, 0, 0, 1)),
                ),
            ),
            Object(
                primitive=Primitive.make("plane", size=1.1, subdivisions=2),
                matrix=((1, 0, 0, 0), (0, 1, 0, -0.6), (0, 0, 1, 0), (0, 0, 0, 1)),
                texture=Texture(
                    image=img["rgb"],
                    texgen="object_linear",
                    texgen_q="object_linear",
                    object_plane_s=(1.0, 0.0, 0.0, 0.5),
                    object_plane_q=(0.3, 0.0, 0.0, 1.0),
                    eye_plane_space="eye",
                    filter="nearest",
                ),
                lighting=False,
            ),
            lights=LIGHT,
        ),  # fmt: skip
        # a cube map by reflection mapping, nearest (OpenGL ES filters cube maps
        # across faces: linear ones are glsl330's alone)
        "cube_nearest": one(
            Object(
                primitive=SPHERE,
                texture=Texture(
                    cube=tuple(img[f"face{k}"] for k in range(6)),
                    texgen="reflection_map",
                    filter="nearest",
                    env="replace",
                ),
            ),
        ),  # fmt: skip
        "cube_linear": one(
            Object(
                primitive=SPHERE,
                texture=Texture(
                    cube=tuple(img[f"face{k}"] for k in range(6)),
                    texgen="normal_map",
                    env="modulate",
                ),
            ),
            lights=LIGHT,
        ),  # fmt: skip
        # explicit mip levels on a receding plane, their limits and a bias; and a
        # generated chain beside it
        "mip_levels": one(
            Object(
                primitive=Primitive.make("plane", size=1.5, subdivisions=2),
                matrix=((1, 0, 0, -0.8), (0, 4, 0, 2.5), (0, 0, 1, 0), (0, 0, 0, 1)),
                texture=Texture(
                    image=img["level0"],
                    levels=tuple(img[f"level{k}"] for k in range(1, 5)),
                    min_filter="linear_mipmap_linear",
                    base_level=1,
                    max_level=3,
                    min_lod=0.25,
                    max_lod=2.5,
                    lod_bias=0.5,
                    wrap="repeat",
                ),
                **flat,
            ),
            Object(
                primitive=Primitive.make("plane", size=1.5, subdivisions=2),
                matrix=((1, 0, 0, 0.8), (0, 4, 0, 2.5), (0, 0, 1, 0), (0, 0, 0, 1)),
                texture=Texture(
                    image=img["rgb"], filter="mipmap", min_filter="nearest_mipmap_nearest"
                ),
                **flat,
            ),
            camera=tilted,
        ),  # fmt: skip
        # wraps: GL_CLAMP and GL_CLAMP_TO_BORDER under nearest filters (exact in
        # every target), mirrored repeat, a different wrap per coordinate
        "wrap_nearest": one(
            *(
                Object(
                    mesh=Mesh(
                        vertices=np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) * 0.55
                        + [x, y, 0],
                        faces=[[0, 1, 2], [0, 2, 3]],
                        uv=np.array([[-0.5, -0.5], [1.5, -0.5], [1.5, 1.5], [-0.5, 1.5]]),
                    ),
                    texture=texture,
                    **flat,
                )
                for texture, (x, y) in zip(
                    (
                        Texture(image=img["rgba"], wrap="clamp", filter="nearest"),
                        Texture(
                            image=img["rgba"],
                            wrap="clamp_to_border",
                            filter="nearest",
                            border_color=(0.9, 0.1, 0.4, 0.8),
                            env="replace",
                        ),
                        Texture(
                            image=img["rgba"],
                            wrap_s="clamp_to_border",
                            wrap_t="mirrored_repeat",
                            filter="nearest",
                            border_color=(0.2, 1.5, -1.0, 1.0),
                        ),
                        Texture(
                            image=img["rgba"],
                            wrap_s="repeat",
                            wrap_t="clamp_to_border",
                            filter="nearest",
                            min_filter="nearest_mipmap_linear",
                            border_color=(0.0, 0.3, 0.6, 1.0),
                        ),
                    ),
                    ((-0.6, 0.6), (0.6, 0.6), (-0.6, -0.6), (0.6, -0.6)),
                )
            )
        ),  # fmt: skip
        # borders read by a linear filter: glsl330's alone
        "wrap_linear_border": one(
            *(
                Object(
                    mesh=Mesh(
                        vertices=np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) * 0.55
                        + [x, 0, 0],
                        faces=[[0, 1, 2], [0, 2, 3]],
                        uv=np.array([[-0.5, -0.5], [1.5, -0.5], [1.5, 1.5], [-0.5, 1.5]]),
                    ),
                    texture=Texture(
                        image=img["rgba"], wrap=wrap, border_color=(0.9, 0.1, 0.4, 0.8)
                    ),
                    **flat,
                )
                for wrap, x in (("clamp", -0.6), ("clamp_to_border", 0.6))
            )
        ),  # fmt: skip
    }


NOT_ES = {
    "cube_linear": "objects[0].texture.filter",
    "wrap_linear_border": "objects[0].texture.wrap",
}
"""The scenes OpenGL ES and WebGL 2 cannot draw exactly, and the key refused."""


NOT_ES = {
    "cube_linear": "objects[0].texture.filter",
    "wrap_linear_border": "objects[0].texture.wrap",
}
"""The scenes OpenGL ES 3.0 and WebGL 2 cannot draw exactly, and the key refused."""


@pytest.fixture(scope="module")
def textured(tmp_path_factory):
    return scenes(make_images(tmp_path_factory.mktemp("units")))


@pytest.fixture(scope="module")
def rendered(renderer, textured):
    return {name: renderer.render(marked_background(s)).color for name, s in textured.items()}


@pytest.mark.parametrize("target", ["glsl330", "es300"])
def test_the_exported_units_draw_the_renderers_pixels(textured, rendered, target, tmp_path):
    """Drawn from the exported files alone (raw GL calls, no renderer code), every
    scene gives the renderer's image bit for bit (measured: 0 LSB in all, the
    emulated GL_CLAMP_TO_BORDER of es300 included)."""
    for name, scene in textured.items():
        if target != "glsl330" and name in NOT_ES:
            continue
        scene = marked_background(scene)
        export_scene(scene, target, tmp_path / name)
        f = agreement(rendered[name], draw_export(tmp_path / name), scene.output.background)
        assert f["max_lsb"] == 0 and f["coverage_differs"] == 0, (name, f)
        assert f["covered"] >= 0.25 * f["pixels"], (name, f)


@pytest.mark.parametrize("target", ["es300", "webgl2"])
def test_what_es_and_webgl_cannot_draw_is_refused_by_key(textured, target):
    for name, key in NOT_ES.items():
        with pytest.raises(SceneError) as e:
            export_files(textured[name], target)
        assert str(e.value).startswith(f"{key}: expected ") and f"--target {target}" in str(e.value)
        assert "export for glsl330" in str(e.value)
    # the same border under nearest filters is emulated, exactly (above)
    doc = json.loads(export_files(textured["wrap_nearest"], "es300")["uniforms.json"])
    # (the objects share one variant, and so its uniforms: each sets them)
    borders = [o["textures"][0]["border"]["uniforms"] for o in doc["objects"]]
    assert [b["u_border_wrap0"] for b in borders] == [[0, 0], [1, 1], [1, 0], [0, 1]]
    assert borders[2]["u_border_color0"] == [0.2, 1.0, 0.0, 1.0]  # clamped


def test_es_shaders_emulate_the_border_and_glsl330_sets_it(textured):
    scene = textured["wrap_nearest"]
    for target in ("glsl330", "es300"):
        files = export_files(scene, target)
        frag = "".join(v.decode() for k, v in files.items() if k.endswith(".frag"))
        doc = json.loads(files["uniforms.json"])
        params = [o["textures"][0]["parameters"] for o in doc["objects"]]
        if target == "glsl330":
            assert "border_texel" not in frag
            assert params[1]["TEXTURE_WRAP_S"] == "CLAMP_TO_BORDER"
            assert params[1]["TEXTURE_BORDER_COLOR"] == [0.9, 0.1, 0.4, 0.8]
            assert params[0]["TEXTURE_WRAP_S"] == "CLAMP_TO_EDGE"  # GL_CLAMP, nearest
        else:
            assert "vec4 border_texel(" in frag and "uniform vec4 u_border_color0;" in frag
            assert all("TEXTURE_BORDER_COLOR" not in p for p in params)
            assert "CLAMP_TO_BORDER" not in json.dumps(params)
        assert frag.count("vec3 combine_rgb(int function") == len(doc["variants"])


def test_uniforms_json_holds_every_unit(textured, tmp_path):
    """Each unit's images are its texels (PNG top row first, flipped for a 2D
    level), its parameters the renderer's sampling state, and the whole."""
    for name in ("multi_unit", "mip_levels", "cube_nearest", "formats"):
        scene = textured[name]
        plan = plan_scene(scene)
        export_scene(scene, "glsl330", tmp_path / name)
        doc = json.loads((tmp_path / name / "uniforms.json").read_text())
        for op, entry in zip(plan.objects, doc["objects"]):
            units = entry["textures"]
            assert [t["unit"] for t in units] == [u for u, _ in op.object.units()]
            for t in units:
                texels = op.textures[t["unit"]]
                tex = op.object.textures[t["unit"]]
                assert t["base_format"] == texels.base_format
                assert t["target"] == ("TEXTURE_CUBE_MAP" if tex.cube else "TEXTURE_2D")
                assert len(t["images"]) == len(texels.images)
                for k, image in enumerate(t["images"]):
                    with Image.open(tmp_path / name / image["file"]) as im:
                        png = np.asarray(im)
                    want = texels.images[k] if tex.cube is None else texels.images[k][::-1]
                    assert np.array_equal(png[::-1] if image["flip_rows"] else png, want)
                    assert image["level"] == (k if tex.cube is None else 0)
                wraps, min_f, mag_f, border, *lods = sampling_state(tex, texels.base_format)
                p = t["parameters"]
                assert [t["gl_enums"][p[f"TEXTURE_WRAP_{a}"]] for a in "STR"] == list(wraps)
                assert t["gl_enums"][p["TEXTURE_MIN_FILTER"]] == min_f
                assert p["TEXTURE_BORDER_COLOR"] == list(border)
                assert [p[k] for k in ("TEXTURE_MIN_LOD", "TEXTURE_MAX_LOD", "TEXTURE_BASE_LEVEL",
                                       "TEXTURE_MAX_LEVEL")] == lods  # fmt: skip
                assert t["generate_mipmap"] == (tex.mipmapped and not tex.levels)
                assert t["lod_bias"]["value"] == tex.lod_bias
        assert doc["state"]["disable"] == {"TEXTURE_CUBE_MAP_SEAMLESS": 0x884F}


def test_the_texture_units_block_is_where_gl_reads_it(textured, tmp_path):
    """The TextureUnits bytes of uniforms.json, read at the offsets GL's
    introspection of the exported program reports, hold the values the file
    names: each unit's matrix, planes, environment color and bias."""
    from glsl_fixedfunc.render.renderer import Renderer

    GL = pytest.importorskip("OpenGL.GL")
    raw = pytest.importorskip("OpenGL.raw.GL.VERSION.GL_3_1")
    export_scene(textured["texgen"], "glsl330", tmp_path)
    doc = json.loads((tmp_path / "uniforms.json").read_text())
    checked = 0
    with Renderer() as r, r.current():
        for obj in doc["objects"]:
            v = doc["variants"][obj["variant"]]
            prog = r.ctx.program(
                vertex_shader=(tmp_path / v["vertex"]).read_text(),
                fragment_shader=(tmp_path / v["fragment"]).read_text(),
            )
            (block,) = [b for b in obj["blocks"] if b["name"] == "TextureUnits"]
            data = bytes.fromhex(block["std140"])
            for member, value in block["members"].items():
                name = re.sub(r"\[(\d+)\]$", "[\\1]", member)
                m = re.fullmatch(r"(.*)\[(\d+)\]", name)
                base, k = (m.group(1) + "[0]", int(m.group(2))) if m and "plane" in name else (
                    name, 0)  # fmt: skip
                index = (ctypes.c_uint * 1)()
                buf = ctypes.create_string_buffer(base.encode())
                names = (ctypes.POINTER(ctypes.c_char) * 1)(
                    ctypes.cast(buf, ctypes.POINTER(ctypes.c_char))
                )
                raw.glGetUniformIndices(prog.glo, 1, names, index)
                assert index[0] != GL.GL_INVALID_INDEX, base

                def query(pname: int, glo: int = prog.glo, index=index) -> int:
                    out = (ctypes.c_int * 1)()
                    raw.glGetActiveUniformsiv(glo, 1, index, pname, out)
                    return out[0]

                offset = query(GL.GL_UNIFORM_OFFSET) + k * max(query(GL.GL_UNIFORM_ARRAY_STRIDE), 0)
                if query(GL.GL_UNIFORM_TYPE) == GL.GL_FLOAT_MAT4:
                    stride = query(GL.GL_UNIFORM_MATRIX_STRIDE)
                    cols = [np.frombuffer(data, "<f4", 4, offset + c * stride) for c in range(4)]
                    seen = np.stack(cols, axis=1)
                else:
                    seen = np.frombuffer(data, "<f4", 4, offset)
                assert np.array_equal(seen, np.asarray(value, np.float32)), (member, seen, value)
                checked += 1
            prog.release()
    assert checked >= 3 * 8 * 11  # 8 units: matrix, 4 + 4 planes, color, lod


def test_the_page_binds_every_unit(textured):
    from glsl_fixedfunc.export import scene_variants
    from glsl_fixedfunc.export.page import page_data

    for name in ("multi_unit", "cube_nearest"):
        plan = plan_scene(textured[name])
        data = page_data(plan, scene_variants(plan, "webgl2"))
        for op, obj in zip(plan.objects, data["objects"]):
            assert [t["unit"] for t in obj["textures"]] == [u for u, _ in op.object.units()]
            for t in obj["textures"]:
                texels = op.textures[t["unit"]]
                assert len(t["images"]) == len(texels.images)
                assert "file" not in t["images"][0] and "rgba_base64" in t["images"][0]
    assert data["objects"][0]["textures"][0]["images"][0]["target"] == (
        "TEXTURE_CUBE_MAP_POSITIVE_X"
    )


WEBGL_LIMITS = {
    # scene: (max LSB, share of covered pixels over 1 LSB); measured: 2, 0.016;
    # 252, 0.125 (one pixel whose alpha rounds to 0 on one side: counted as
    # coverage); 0, 0; 131, 0.225; 231, 0.023; 194, 0.261; 235, 0.034
    "multi_unit": (3, 0.03),
    "combine": (255, 0.15),
    "formats": (0, 0.0),
    "texgen": (150, 0.26),
    "cube_nearest": (255, 0.03),
    "mip_levels": (220, 0.30),
    "wrap_nearest": (250, 0.04),
}
"""How SwiftShader's WebGL 2 samples against the renderer (llvmpipe), and why
(measured here, SwiftShader of Debian's chromium-headless-shell):

- magnified GL_LINEAR (combine's unit 0 alone, multi_unit): <= 1-2 LSB;
- minified GL_LINEAR without mipmaps (texgen's sphere map, combine's units):
  SwiftShader's bilinear weights differ from llvmpipe's by a few percent where
  the footprint shrinks (6-9 LSB on noise at 0.8 texels a pixel, 40-68 LSB on
  the sphere map's edge), with mip selection ruled out (textureLod(.., 0.0)
  draws the same), scaled up by GL_RGB_SCALE 4 in combine;
- mipmapped lookups: SwiftShader's lambda is within 0.04 levels of llvmpipe's
  (both per 2x2 quad), which selects another level of GL_NEAREST_MIPMAP_NEAREST
  near the rounding points and changes the blend of a linear mipmap filter:
  255 on noise textures, though the mip chain is the same (the renderer's own
  generated levels uploaded explicitly draw alike);
- GL_NEAREST (cube_nearest, wrap_nearest): the other texel where a pixel's
  coordinate lies on a texel boundary (single rows and columns of pixels).

None of these is state the export could set otherwise: the emulated border,
the base formats and the combiners agree exactly (formats: 0 LSB)."""


def test_the_webgl2_page_draws_every_unit(textured, rendered, tmp_path):
    if find_browser() is None:
        if os.environ.get("GLSL_FIXEDFUNC_REQUIRE_BROWSER"):
            pytest.fail("no headless Chromium, and GLSL_FIXEDFUNC_REQUIRE_BROWSER is set (CI)")
        pytest.skip("no headless Chromium (scripts/system-deps.sh installs it)")
    names = [n for n in textured if n not in NOT_ES]
    assert set(names) == set(WEBGL_LIMITS)
    pages = []
    for name in names:
        export_scene(marked_background(textured[name]), "webgl2", tmp_path / name)
        pages.append(tmp_path / name / "index.html")
    for name, image in zip(names, browser_images(pages)):
        f = agreement(rendered[name], image, textured[name].output.background)
        most, share = WEBGL_LIMITS[name]
        assert f["max_lsb"] <= most and f["over_1"] <= share, (name, f)
        assert f["coverage_differs"] <= 0.005 * f["covered"], (name, f)


# ---------------------------------------------------------- export --legacy-calls


def test_the_listing_sets_every_unit(textured):
    text = legacy_calls(plan_scene(textured["multi_unit"]))
    for call in (
        "glActiveTexture(GL_TEXTURE2); glBindTexture(GL_TEXTURE_2D, texture);",
        "glTexImage2D(GL_TEXTURE_2D, 0, GL_LUMINANCE8, 8, 8, 0, GL_RGBA, GL_UNSIGNED_BYTE, "
        "texels);",
        "glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);",
        "glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_INTERPOLATE);",
        "glTexEnvi(GL_TEXTURE_ENV, GL_SRC2_RGB, GL_TEXTURE0); "
        "glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND2_RGB, GL_SRC_COLOR);",
        "glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, 2.0f);",
        "glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_MIRRORED_REPEAT);",
        "glClientActiveTexture(GL_TEXTURE2); glEnableClientState(GL_TEXTURE_COORD_ARRAY); "
        "glTexCoordPointer(2, GL_FLOAT, 0, texcoords1);",
    ):
        assert call in text, call
    text = legacy_calls(plan_scene(textured["mip_levels"]))
    assert "glTexImage2D(GL_TEXTURE_2D, 3, GL_RGB8, 2, 2," in text
    assert "glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 1);" in text
    assert "glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_LOD_BIAS, 0.5f);" in text
    generate = text.index("glGenerateMipmap(GL_TEXTURE_2D);")
    assert text.index("GL_NEAREST_MIPMAP_NEAREST") > generate
    text = legacy_calls(plan_scene(textured["texgen"]))
    assert "glTexGeni(GL_S, GL_TEXTURE_GEN_MODE, GL_SPHERE_MAP);" in text
    assert "glTexGenfv(GL_T, GL_EYE_PLANE, (GLfloat[]){0.0f, 1.0f, 0.5f, 0.25f});" in text
    assert "glTexGeni(GL_Q, GL_TEXTURE_GEN_MODE, GL_OBJECT_LINEAR);" in text
    assert "glMatrixMode(GL_TEXTURE);" in text
    text = legacy_calls(plan_scene(textured["cube_nearest"]))
    assert "glTexImage2D(GL_TEXTURE_CUBE_MAP_NEGATIVE_Z, 0, GL_RGB8, 4, 4," in text
    assert "glTexGeni(GL_R, GL_TEXTURE_GEN_MODE, GL_REFLECTION_MAP);" in text
    text = legacy_calls(plan_scene(textured["wrap_linear_border"]))
    assert "GL_TEXTURE_WRAP_S, GL_CLAMP);" in text and "GL_CLAMP_TO_BORDER);" in text
    assert "glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR," in text


def test_the_listing_replayed_on_mesa_draws_the_renderers_image(textured, renderer, oracle):
    """Every scene's listing replayed on Mesa's fixed-function pipeline: within 1
    LSB of the renderer and of the oracle's own drawing, the same coverage
    (measured: 0 LSB but texgen, 1 LSB against the renderer)."""
    for name, scene in textured.items():
        replayed = oracle.replay(legacy_calls(plan_scene(scene)), scene)
        f = figures(renderer.render(scene), replayed)
        assert f.max_lsb <= 1 and f.coverage_diff == 0, (name, f)
        own = figures(oracle.render(scene), replayed)
        assert own.max_lsb <= 1 and own.coverage_diff == 0, (name, own)
