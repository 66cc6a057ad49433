"""Shader export: the standalone GLSL of every variant of every scene compiles in
an OpenGL 3.3 core and an OpenGL ES 3.0 context and, drawn from the exported
files alone, gives the renderer's pixels; the WebGL 2 page does the same in
headless Chromium; the values in uniforms.json are the scene's."""

from __future__ import annotations

import ctypes
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.export import export_files, export_scene, scene_variants
from glsl_fixedfunc.export.preprocess import PreprocessError, fold_constant_branches, resolve
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.shading import std140
from glsl_fixedfunc.shading.shaders import shader_dir
from glsl_fixedfunc.verify.exported import (
    agreement,
    draw_export,
    find_browser,
    marked_background,
    measure_browser,
)

ROOT = Path(__file__).resolve().parent.parent
ALL_SCENES = SCENES = sorted((ROOT / "scenes").glob("*.toml"))


# ------------------------------------------------------------ the preprocessor


def test_preprocessor_decides_conditionals_and_expands_macros():
    src = (
        "#define A 2\n#define F(x, y) g(x, y);\n#define EACH(X) X(1, a) X(2, b)\n"
        "#if A == 2 && defined(A) && !defined(B)\nint yes; // kept comment\n#else\nint no;\n"
        "#endif\n#ifdef B\nint b;\n#elif A > 1\nint elif_taken;\n#endif\n"
        "    EACH(F)  // two statements\n/* F(3, 4) stays in a comment */\n"
    )
    out = resolve(src)
    assert "int yes; // kept comment" in out
    assert "int no" not in out and "int b;" not in out and "int elif_taken;" in out
    assert "    g(1, a);\n    g(2, b);  // two statements" in out
    assert "/* F(3, 4) stays in a comment */" in out
    assert "#define" not in out


def test_constant_branches_are_folded():
    src = (
        "void f() {\n    if (0 != 0) {\n        dead();\n    } else if (1 == 1) {\n"
        "        // taken\n        live(false ? a.x : b.y);\n        if (x > 0.0) {\n"
        "            kept();\n        }\n    } else {\n        dead2();\n    }\n"
        "    if (true && !false) {\n        both();\n    }\n    if (false) {\n"
        "        gone();\n    }\n}"
    )
    out = fold_constant_branches(src)
    assert out == (
        "void f() {\n    // taken\n    live(b.y);\n    if (x > 0.0) {\n        kept();\n"
        "    }\n    both();\n}"
    )


def test_preprocessor_refuses_an_undefined_name_in_if():
    with pytest.raises(PreprocessError, match="undefined name C"):
        resolve("#if C == 1\n#endif\n")
    with pytest.raises(PreprocessError, match="#if without #endif"):
        resolve("#if 1\n")


# ------------------------------------------------------- the standalone files


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """Every scene exported for glsl330 and es300 (but those es300 refuses:
    NOT_ES)."""
    base = tmp_path_factory.mktemp("export")
    out = {}
    for target in ("glsl330", "es300"):
        for path in ALL_SCENES:
            if target == "es300" and path.stem in NOT_ES:
                continue
            folder = base / target / path.stem
            export_scene(load_scene(path), target, folder)
            out[target, path.stem] = folder
    return out


NOT_ES = {
    "wireframe": "objects[1].polygon_mode_front",
    "cube_reflection": "objects[0].texture.filter",
}
"""The scenes OpenGL ES 3.0 and WebGL 2 cannot draw (they have no glPolygonMode;
they filter cube maps across faces), and the key the export names."""


@pytest.mark.parametrize("target", ["es300", "webgl2"])
def test_scenes_with_polygon_modes_are_refused_for_es_and_webgl(tmp_path, target):
    for path in ALL_SCENES:
        scene = load_scene(path)
        if NOT_ES.get(path.stem, "").endswith(".filter"):  # a linear cube map
            with pytest.raises(
                SceneError, match=re.escape(f"{NOT_ES[path.stem]}: expected nearest")
            ):
                export_scene(scene, target, tmp_path / path.stem)
            continue
        if path.stem not in NOT_ES:
            assert all(
                (o.polygon_mode_front, o.polygon_mode_back) == ("fill", "fill")
                for o in scene.objects
            ), path.stem
            continue
        with pytest.raises(SceneError) as e:
            export_scene(scene, target, tmp_path / path.stem)
        assert str(e.value) == (
            f'{path}: {NOT_ES[path.stem]}: expected "fill" for export --target {target} '
            "(OpenGL ES 3.0 and WebGL 2 have no glPolygonMode; export for glsl330), got 'line'"
        )
        assert not (tmp_path / path.stem).exists()


def test_standalone_shaders_are_resolved_and_keep_the_comments(exported):
    lighting_comments = [
        line.strip()
        for line in (shader_dir() / "lighting.glsl").read_text().splitlines()
        if line.strip().startswith("//") and "#define" not in line
    ]
    # the one comment that explains a #define goes with it
    kept = [c for c in lighting_comments if "line continuation" not in c]
    for (target, _), folder in exported.items():
        for f in list(folder.glob("*.vert")) + list(folder.glob("*.frag")):
            text = f.read_text()
            first = "#version 330 core" if target == "glsl330" else "#version 300 es"
            assert text.splitlines()[0] == first, f
            if target == "es300":
                assert "precision highp float;" in text and "precision highp int;" in text
            assert not re.search(r"^\s*#\s*(define|if|ifdef|line|include|endif)", text, re.M), f
            code = "\n".join(line.split("//")[0] for line in text.splitlines())
            for macro in ("FOR_EACH_LIGHT", "ADD_LIGHT", "HAS_LOCAL_VIEWER", "NORMALIZE_MODE"):
                assert macro not in code, (f, macro)
            if "shade(" in text:
                missing = [c for c in kept if c not in text]
                assert not missing, (f, missing[:3])


@pytest.mark.parametrize("target", ["glsl330", "es300"])
def test_every_exported_variant_draws_the_renderers_pixels(renderer, exported, target):
    """Compiled from the files in a context of the target's API and drawn with
    the exported values, without the renderer: at most 1 LSB on 99.9% of pixels
    (measured: identical, 0 LSB, in every scene, the textured ones included, but
    where GLSL ES emulates user clip planes: clip_planes.toml's es300 files flip 4
    pixels of 262,144 on the clipped edges, each plane tested at the pixel center
    where the renderer clips the triangles; docs/EXPORT.md)."""
    assert {"textured_crate", "separate_specular_texture"} <= {p.stem for p in ALL_SCENES}
    for path in ALL_SCENES:
        if (target, path.stem) not in exported:
            continue  # NOT_ES
        image = renderer.render(load_scene(path))
        # two frames of background alone would agree: every scene covers at least
        # 0.196 of its frame (normalize_rescale)
        assert (image.depth < 1.0).mean() >= 0.19, path.stem
        ours = image.color
        theirs = draw_export(exported[target, path.stem])
        d = np.abs(ours.astype(int) - theirs.astype(int)).max(axis=2)
        assert (d > 1).mean() <= 0.001, (path.stem, int(d.max()))
        scene = load_scene(path)
        if target == "es300" and any(scene.object_clip_planes(o) for o in scene.objects):
            assert (d > 0).sum() <= 8, (path.stem, int((d > 0).sum()))
            continue
        assert d.max() == 0, (path.stem, int(d.max()))


def test_the_es300_files_run_in_an_opengl_es_context():
    from glsl_fixedfunc.gl.context import surfaceless_egl
    from glsl_fixedfunc.verify.exported import _GL

    egl = surfaceless_egl("gles")
    try:
        version = _GL(egl.proc).GetString(0x1F02).decode()  # GL_VERSION
    finally:
        egl.destroy()
    assert version.startswith("OpenGL ES 3."), version


def test_uniforms_json_holds_the_scenes_values(exported):
    scene = load_scene(ROOT / "scenes" / "spot.toml")
    doc = json.loads((exported["glsl330", "spot"] / "uniforms.json").read_text())
    obj = doc["objects"][0]
    assert obj["variant"] == "gouraud_l0ps" and obj["variant"] in doc["variants"]
    blocks = {b["name"]: b for b in obj["blocks"]}
    assert [b["binding"] for b in obj["blocks"]] == list(range(len(std140.BLOCKS)))
    light = blocks["Lights"]["members"]
    assert light["u_light[0].diffuse"] == [1.0, 0.95, 0.8, 1.0]
    assert light["u_light[0].attenuation"][3] == 8.0  # spot exponent
    assert light["u_light[0].spot_direction"][3] == pytest.approx(np.cos(np.radians(25)), 1e-7)
    mat = blocks["Materials"]["members"]
    assert mat["u_front.diffuse"] == [0.7, 0.7, 0.7, 1.0] and mat["u_front.shininess"] == 20.0
    product = np.float32(blocks["Products"]["members"]["u_diffuse_product[0]"])
    expected = np.float32([1.0, 0.95, 0.8, 1.0]) * np.float32([0.7, 0.7, 0.7, 1.0])
    assert np.array_equal(product, expected)  # Dcli * Dcm in float32
    m = obj["matrices"]
    mvp = np.array(m["projection"]) @ np.array(m["view"]) @ np.array(m["model"])
    assert np.allclose(np.array(blocks["Transform"]["members"]["u_mvp"]), mvp, atol=1e-6)
    assert [a["name"] for a in obj["attributes"]] == ["in_position", "in_normal"]
    assert [(a["location"], a["offset"], a["stride"]) for a in obj["attributes"]] == [
        (0, 0, 24),
        (1, 12, 24),
    ]
    assert doc["output"]["size"] == list(scene.output.size)
    verts = np.fromfile(exported["glsl330", "spot"] / obj["mesh"]["vertices"], dtype="<f4")
    assert verts.size == obj["mesh"]["vertex_count"] * 6
    # a floor at z = 0 of size 4
    assert np.allclose(verts.reshape(-1, 6)[:, 2], 0) and verts.reshape(-1, 6)[:, 0].max() == 2


def _gl_query(program_id: int, name: str, pname: int) -> int:
    """One glGetActiveUniformsiv value of the uniform ``name`` (the GL name)."""
    GL = pytest.importorskip("OpenGL.GL")
    raw = pytest.importorskip("OpenGL.raw.GL.VERSION.GL_3_1")
    buf = ctypes.create_string_buffer(name.encode())
    c_names = (ctypes.POINTER(ctypes.c_char) * 1)(ctypes.cast(buf, ctypes.POINTER(ctypes.c_char)))
    index = (ctypes.c_uint * 1)()
    raw.glGetUniformIndices(program_id, 1, c_names, index)
    assert index[0] != GL.GL_INVALID_INDEX, f"{name} is no active uniform"
    value = (ctypes.c_int * 1)()
    raw.glGetActiveUniformsiv(program_id, 1, index, pname, value)
    return int(value[0])


def _read_as_gl_lays_out(program_id: int, data: bytes, name: str) -> np.ndarray:
    """The member ``name`` read from a block's bytes where GL's own introspection
    (offset, array stride, matrix stride, type) of the compiled program puts it:
    a matrix as rows, the way uniforms.json writes it."""
    GL = pytest.importorskip("OpenGL.GL")
    element = re.fullmatch(r"(.*\w)\[(\d+)\]", name)
    if element:  # an array of a basic type: one uniform "name[0]" with a stride
        gl_name, k = element.group(1) + "[0]", int(element.group(2))
        offset = _gl_query(program_id, gl_name, GL.GL_UNIFORM_OFFSET)
        offset += k * _gl_query(program_id, gl_name, GL.GL_UNIFORM_ARRAY_STRIDE)
    else:
        gl_name = name
        offset = _gl_query(program_id, gl_name, GL.GL_UNIFORM_OFFSET)
    kind = _gl_query(program_id, gl_name, GL.GL_UNIFORM_TYPE)
    if kind == GL.GL_FLOAT_MAT4:
        stride = _gl_query(program_id, gl_name, GL.GL_UNIFORM_MATRIX_STRIDE)
        assert _gl_query(program_id, gl_name, GL.GL_UNIFORM_IS_ROW_MAJOR) == 0
        columns = [np.frombuffer(data, "<f4", 4, offset + c * stride) for c in range(4)]
        return np.stack(columns, axis=1)
    count, dtype = {
        GL.GL_FLOAT: (1, "<f4"),
        GL.GL_FLOAT_VEC4: (4, "<f4"),
        GL.GL_INT: (1, "<i4"),
    }[kind]
    values = np.frombuffer(data, dtype, count, offset)
    return values[0] if count == 1 else values


@pytest.mark.parametrize("stem", ["spot", "two_sided", "textured_crate", "fog_exp2"])
def test_uniforms_json_members_are_where_gl_reads_them(exported, stem):
    """Each block's bytes in uniforms.json, compiled from the exported files and
    read at the offsets GL's introspection reports, hold the values the file
    names member by member (the export packs the bytes with its own std140
    layout; the driver is the independent judge of where each member lies)."""
    from glsl_fixedfunc.render.renderer import Renderer

    GL = pytest.importorskip("OpenGL.GL")
    raw = pytest.importorskip("OpenGL.raw.GL.VERSION.GL_3_1")
    folder = exported["glsl330", stem]
    doc = json.loads((folder / "uniforms.json").read_text())
    checked = 0
    with Renderer() as r, r.current():  # its context current for the calls below
        programs = {}
        for name, v in doc["variants"].items():
            programs[name] = r.ctx.program(
                vertex_shader=(folder / v["vertex"]).read_text(),
                fragment_shader=(folder / v["fragment"]).read_text(),
            )
        for obj in doc["objects"]:
            prog = programs[obj["variant"]].glo
            for b in obj["blocks"]:
                data = bytes.fromhex(b["std140"])
                index = raw.glGetUniformBlockIndex(prog, b["name"].encode())
                assert index != GL.GL_INVALID_INDEX, b["name"]
                size = (ctypes.c_int * 1)()
                raw.glGetActiveUniformBlockiv(prog, index, GL.GL_UNIFORM_BLOCK_DATA_SIZE, size)
                assert len(data) == size[0], b["name"]
                # the file names every member GL has (an array of vec4 is one
                # uniform to GL, "name[0]", and one entry per element in the file)
                count = (ctypes.c_int * 1)()
                raw.glGetActiveUniformBlockiv(
                    prog, index, GL.GL_UNIFORM_BLOCK_ACTIVE_UNIFORMS, count
                )
                gl_names = {re.sub(r"(\w)\[\d+\]$", r"\1[0]", m) for m in b["members"]}
                assert len(gl_names) == count[0] > 0, b["name"]
                for member, value in b["members"].items():
                    seen = _read_as_gl_lays_out(prog, data, member)
                    want = np.asarray(value, dtype=seen.dtype)
                    assert np.array_equal(seen, want), (stem, b["name"], member, seen, want)
                    checked += 1
        for prog in programs.values():
            prog.release()
    # every object: 8 lights x 7, 2 faces x 5, 3 x 16 products and the rest
    assert checked >= len(doc["objects"]) * (56 + 10 + 48 + 1 + 2 + 5)


def test_uniforms_json_describes_the_texture_and_the_png_holds_it(exported):
    from PIL import Image

    scene = load_scene(ROOT / "scenes" / "textured_crate.toml")
    folder = exported["es300", "textured_crate"]
    doc = json.loads((folder / "uniforms.json").read_text())
    assert doc["format"] == 2
    for i, obj in enumerate(scene.objects):
        entry = doc["objects"][i]
        if obj.texture is None:
            assert "textures" not in entry
            continue
        (t,) = entry["textures"]
        assert (t["sampler"], t["unit"], t["target"]) == ("u_texture0", 0, "TEXTURE_2D")
        (image,) = t["images"]
        assert image["file"] == f"object{i}.texture.png" and image["flip_rows"]
        p = t["parameters"]
        assert (p["TEXTURE_WRAP_S"], p["TEXTURE_WRAP_T"]) == (obj.texture.wrap.upper(),) * 2
        assert "TEXTURE_BORDER_COLOR" not in p  # (OpenGL ES 3.0 has none)
        assert t["env"]["mode"] == obj.texture.env.upper()
        want = {"nearest": ("NEAREST", "NEAREST", False), "linear": ("LINEAR", "LINEAR", False),
                "mipmap": ("LINEAR_MIPMAP_LINEAR", "LINEAR", True)}[obj.texture.filter]  # fmt: skip
        assert (p["TEXTURE_MIN_FILTER"], p["TEXTURE_MAG_FILTER"], t["generate_mipmap"]) == want
        assert all(t["gl_enums"][v] for v in p.values() if isinstance(v, str))
        assert "in_uv" in [a["name"] for a in entry["attributes"]]
        assert "TextureUnits" in [b["name"] for b in entry["blocks"]]
        with Image.open(folder / image["file"]) as im:
            assert im.mode == "RGBA" and im.size == (image["width"], image["height"])
            png = np.asarray(im)
        if not obj.texture.from_mesh:  # the PNG holds the image file's pixels, top row first
            with Image.open(ROOT / "scenes" / obj.texture.image) as im:
                assert np.array_equal(png, np.asarray(im.convert("RGBA")))


def test_one_file_pair_per_distinct_variant(exported):
    folder = exported["glsl330", "shading_modes"]
    doc = json.loads((folder / "uniforms.json").read_text())
    names = sorted(doc["variants"])
    assert names == ["flat_l0", "gouraud_l0", "phong_l0"]
    assert sorted(p.stem for p in folder.glob("*.vert")) == names
    assert (folder / "README.md").read_text().count("glUniformBlockBinding") == 1


# ------------------------------------------------------------------- WebGL 2


MIPMAPPED = {"lightmap"}
"""Scenes whose textures are mipmapped: SwiftShader's level of detail is within
0.04 levels of llvmpipe's, enough to blend other levels on contrasty texels
(tests/test_export_textures.py, WEBGL_LIMITS)."""


@pytest.fixture(scope="module")
def browser_rows(tmp_path_factory):
    if find_browser() is None and os.environ.get("GLSL_FIXEDFUNC_REQUIRE_BROWSER"):
        pytest.fail("no headless Chromium, and GLSL_FIXEDFUNC_REQUIRE_BROWSER is set (CI)")
    if find_browser() is None:
        pytest.skip(
            "no headless Chromium (scripts/system-deps.sh installs chromium-headless-shell)"
        )
    pages = [p for p in SCENES if p.stem not in NOT_ES]
    return measure_browser(pages, tmp_path_factory.mktemp("webgl"))


def test_the_webgl2_page_draws_every_scene_as_the_renderer_does(browser_rows):
    """Every scene in one browser launch (SwiftShader's WebGL 2). Measured: at most
    0.211% of the covered pixels more than 2 LSB off (spot: one row of pixels
    along the floor's far edge, which passes 0.01 px from the pixel centres and
    falls to the other side in a rasterizer with 4 subpixel bits); every
    difference over 2 LSB lies on an edge but for at most 4 pixels a scene; each
    scene covers at least 0.196 of its frame (normalize_rescale)."""
    assert len(browser_rows) == len(SCENES) - len(NOT_ES)
    for name, f in browser_rows:
        assert f["covered"] >= 0.19 * f["pixels"], (name, f)
        if name in MIPMAPPED:  # measured: 0.78% > 2 LSB, 429 pixels away from edges
            assert f["over_2"] <= 0.009 and f["max_lsb"] <= 80, (name, f)
            continue
        assert f["over_2"] <= 0.0022, (name, f)
        assert f["coverage_differs"] <= 0.0022 * f["covered"], (name, f)
        assert f["over_2_elsewhere"] <= 4, (name, f)
    by_name = dict(browser_rows)
    assert {"textured_crate", "separate_specular_texture"} <= set(by_name)
    assert by_name["local_viewer"]["max_lsb"] <= 1  # no edges in view: rounding only


def test_agreement_counts_coverage_and_edges():
    bg = (0, 0, 0, 1)
    ours = np.zeros((4, 4, 4), np.uint8)
    ours[1:3, 1:3] = (100, 100, 100, 255)
    theirs = ours.copy()
    theirs[1, 1] = (0, 0, 0, 0)  # not covered there
    theirs[2, 2] = (110, 100, 100, 255)  # a silhouette pixel 10 LSB off
    f = agreement(ours, theirs, bg)
    assert f["max_lsb"] == 100 and f["coverage_differs"] == 1
    assert f["over_2_coverage"] == 1 and f["over_2_at_edges"] == 1
    assert f["covered"] == 4 and f["over_2"] == 2 / 4  # a share of the covered pixels
    # two frames of background alone: nothing covered, no agreement
    empty = np.zeros((4, 4, 4), np.uint8)
    f = agreement(empty, empty.copy(), bg)
    assert f["covered"] == 0 and f["max_lsb"] == 0 and f["over_1"] == f["over_2"] == 1.0


def test_the_page_carries_the_texels_and_the_texture_state():
    import base64

    from glsl_fixedfunc.export.page import page_data
    from glsl_fixedfunc.render.plan import plan_scene

    plan = plan_scene(load_scene(ROOT / "scenes" / "textured_crate.toml"))
    data = page_data(plan, scene_variants(plan, "webgl2"))
    for op, obj in zip(plan.objects, data["objects"]):
        tex = plan.scene.objects[op.index].texture
        if tex is None:
            assert obj["textures"] == []
            continue
        (t,) = obj["textures"]
        (image,) = t["images"]
        texels = op.textures[0]
        assert base64.b64decode(image["rgba_base64"]) == texels.images[0].tobytes()
        assert (image["width"], image["height"]) == (texels.width, texels.height)
        assert t["parameters"]["TEXTURE_WRAP_S"] == tex.wrap.upper()
        assert t["generate_mipmap"] == (tex.filter == "mipmap")


def test_the_page_is_self_contained():
    files = export_files(marked_background(load_scene(SCENES[0])), "webgl2")
    assert sorted(files) == ["README.md", "index.html"]
    page = files["index.html"].decode()
    assert "http://" not in page and "https://" not in page and "src=" not in page
    assert 'id="result"' in page and "preserveDrawingBuffer: true" in page
    assert 'width="512" height="512"' in page


# ------------------------------------------------------------------- the CLI


def test_cli_export_and_legacy_calls(tmp_path, capsys):
    out = tmp_path / "spot"
    assert main(["export", str(ROOT / "scenes" / "spot.toml"), "--target", "es300",
                 "--out", str(out)]) == 0  # fmt: skip
    assert (out / "gouraud_l0ps.vert").is_file() and (out / "uniforms.json").is_file()
    capsys.readouterr()
    assert main(["export", "--legacy-calls", str(ROOT / "scenes" / "spot.toml")]) == 0
    text = capsys.readouterr().out
    assert "glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 25.0f);" in text
    assert "glLightfv(GL_LIGHT0, GL_DIFFUSE, (GLfloat[]){1.0f, 0.95f, 0.8f, 1.0f});" in text
    assert "glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 20.0f);" in text
    assert "gluLookAt(0.0, -3.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);" in text
    assert "Lights.u_light[0].attenuation.w" in text  # what replaces the spot exponent


def test_cli_export_bad_input(tmp_path, capsys):
    scene = str(ROOT / "scenes" / "spot.toml")
    with pytest.raises(SystemExit) as e:
        main(["export", scene, "--target", "gles2", "--out", str(tmp_path)])
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        main(["export", scene, "--target", "es300"])
    assert e.value.code == 2
    assert "export needs --target and --out" in capsys.readouterr().err
    blocker = tmp_path / "file"
    blocker.write_text("keep")
    assert main(["export", scene, "--target", "es300", "--out", str(blocker)]) == 2
    assert "expected a folder, got a file" in capsys.readouterr().err
    assert blocker.read_text() == "keep"


def test_legacy_calls_load_a_cameras_own_matrices():
    from dataclasses import replace

    from glsl_fixedfunc.export import legacy_calls
    from glsl_fixedfunc.model.scene import Camera
    from glsl_fixedfunc.render.plan import plan_scene

    view = np.eye(4)
    view[2, 3] = -4.0  # the camera 4 units back: a translation, column 3
    scene = replace(load_scene(SCENES[0]), camera=Camera(view=view.tolist()))
    text = legacy_calls(plan_scene(scene))
    # glLoadMatrixf takes columns: the translation comes last
    assert (
        "glLoadMatrixf((GLfloat[]){1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, "
        "0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, -4.0f, 1.0f});" in text
    )
    assert "gluLookAt" not in text and "gluPerspective(45.0" in text
