"""One source for every limit and encoding: glsl_fixedfunc/encoding.py.

The GLSL spells none of them out; the assembled shaders get them as #defines,
and the std140 layouts derive their array sizes from the same numbers."""

from __future__ import annotations

import ctypes
import re

import pytest

from glsl_fixedfunc import encoding
from glsl_fixedfunc.model.scene import MAX_LIGHTS, Light
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.shading import std140
from glsl_fixedfunc.shading.shader_key import LightShape, ShaderKey
from glsl_fixedfunc.shading.shaders import assemble, shader_dir, source

SHADER_FILES = sorted(p.name for p in shader_dir().glob("*.glsl"))


def _defines(text: str) -> dict[str, str]:
    out = {}
    for line in text.splitlines():
        m = re.match(r"#define (\w+) (.+)$", line)
        if m:
            out[m.group(1)] = m.group(2)
    return out


def test_assembled_shaders_define_the_python_constants():
    for key in (ShaderKey("gouraud"), ShaderKey.uber_key("phong")):
        for stage in assemble(key):
            d = _defines(stage)
            assert int(d["MAX_LIGHTS"]) == MAX_LIGHTS == 8
            assert int(d["PRODUCTS"]) == encoding.PRODUCTS == 2 * MAX_LIGHTS
            for prefix, ids in (
                ("SHADING", encoding.SHADING_IDS),
                ("NORMALIZE", encoding.NORMALIZE_IDS),
                ("FOG", encoding.FOG_IDS),
            ):
                for name, value in ids.items():
                    assert int(d[f"{prefix}_{name.upper()}"]) == value
            for name, bit in encoding.FEATURE_BITS.items():
                assert int(d[f"FEATURE_{name.upper()}"]) == bit
            for name, bit in encoding.COLOR_MATERIAL_BITS.items():
                assert int(d[f"CM_BIT_{name.upper()}"]) == bit
            assert float(d["NO_SPOT_COS"]) == encoding.NO_SPOT_COS
            assert int(d["FACE_BACK"]) == encoding.FACES.index("back")


def test_the_ids_cover_every_mode_of_the_scene_model():
    from glsl_fixedfunc.model.scene import FOG_MODES, NORMALIZE_MODES, SHADING_MODES

    assert tuple(encoding.SHADING_IDS) == SHADING_MODES
    assert tuple(encoding.NORMALIZE_IDS) == NORMALIZE_MODES
    assert tuple(encoding.FOG_IDS) == ("none", *FOG_MODES)
    # the ids are distinct, and the uber-shader's "runtime" id is none of them
    for ids, runtime in (
        (encoding.NORMALIZE_IDS, encoding.NORMALIZE_RUNTIME),
        (encoding.FOG_IDS, encoding.FOG_RUNTIME),
    ):
        assert len(set(ids.values())) == len(ids) and runtime not in ids.values()


@pytest.mark.parametrize("name", SHADER_FILES)
def test_the_glsl_spells_out_no_limit(name):
    text = source(name)
    assert not re.search(r"\[\s*\d+\s*\]", text), "an array sized by a literal"
    assert not re.search(r"\*\s*(8|16)\b", text), "a literal light count"


@pytest.mark.parametrize("name", SHADER_FILES)
def test_features_are_switched_one_way(name):
    """Features are folded constants tested with `if`; the preprocessor only
    picks what changes a stage's interface (the shading mode, a color per
    vertex, texture coordinates and a sampler; the post filter's pass and the
    resolve's probe, whose outputs differ) and declares the uber-shader's switch
    uniforms, or asks whether the compiler has an extension (textureGather)."""
    allowed = (
        r"\s*#\s*(if SHADING [!=]= SHADING_\w+|ifdef (UBER|VERTEX_COLOR|TEXTURE)"
        r"|if POST_PASS == POST_PASS_\w+"
        r"|ifdef (GL_ARB_texture_gather|POST_GATHER|RESOLVE_PROBE))\s*"
    )
    for line in source(name).splitlines():
        if re.match(r"\s*#\s*(if|ifdef|ifndef|elif)\b", line):
            assert re.fullmatch(allowed, line), f"{name}: {line}"


def test_light_predicates_follow_the_encoding():
    assert not Light().spot and Light().spot_cutoff == encoding.NO_SPOT_CUTOFF
    assert Light(spot_cutoff=90).spot and encoding.spot_cos(90.0) > encoding.NO_SPOT_COS
    assert encoding.spot_cos(encoding.NO_SPOT_CUTOFF) == encoding.NO_SPOT_COS
    point = (0.0, 0.0, 1.0, 1.0)
    assert not Light(position=point).attenuated
    assert Light(position=point, quadratic_attenuation=0.5).attenuated
    # a directional light is never attenuated, whatever its factors
    assert not Light(position=(0, 0, 1, 0), constant_attenuation=2.0).attenuated


def test_std140_arrays_follow_max_lights():
    assert std140.LIGHTS.size == MAX_LIGHTS * std140.lights_layout(1).size
    assert std140.PRODUCTS.offset("u_diffuse_product[0]") == len(encoding.FACES) * MAX_LIGHTS * 16
    assert std140.LIGHTS.offset(f"u_light[{MAX_LIGHTS - 1}].position") == (
        (MAX_LIGHTS - 1) * 112 + 48
    )


def _block_size(program_id: int, name: str) -> int:
    GL = pytest.importorskip("OpenGL.GL")
    raw = pytest.importorskip("OpenGL.raw.GL.VERSION.GL_3_1")
    index = raw.glGetUniformBlockIndex(program_id, name.encode())
    assert index != 0xFFFFFFFF, name
    size = (ctypes.c_int * 1)()
    raw.glGetActiveUniformBlockiv(program_id, index, GL.GL_UNIFORM_BLOCK_DATA_SIZE, size)
    return int(size[0])


@pytest.mark.parametrize("max_lights", [3, MAX_LIGHTS])
def test_gl_block_sizes_follow_the_emitted_limit(max_lights):
    """Change the limit in one place (the emitted define) and the GLSL blocks
    and the std140 layouts built from the same number still agree with GL."""
    key = ShaderKey(
        "phong",
        lights=tuple(LightShape(i, True, True, True) for i in range(max_lights)),
        two_side=True,
    )
    vs, fs = (
        s.replace(encoding.glsl_defines(), encoding.glsl_defines(max_lights)) for s in assemble(key)
    )
    with Renderer() as r:  # its context is current from here on
        prog = r.ctx.program(vertex_shader=vs, fragment_shader=fs)
        assert _block_size(prog.glo, "Lights") == std140.lights_layout(max_lights).size
        assert _block_size(prog.glo, "Products") == std140.products_layout(max_lights).size
        prog.release()
