"""One source for every limit and encoding: glsl_fixedfunc/encoding.py.

The GLSL spells none of them out; the assembled shaders get them as #defines,
and the std140 layouts derive their array sizes from the same numbers. The
checks stand outside that one source: the driver compiles the emitted defines
and hands back what the GLSL sees; the numbers with a meaning in OpenGL are
written out as the specification gives them and read from Mesa's
fixed-function state; the block sizes are the ones GL reports."""

from __future__ import annotations

import ctypes
import re

import moderngl
import numpy as np
import pytest

from glsl_fixedfunc import encoding
from glsl_fixedfunc.model.scene import MAX_LIGHTS, Light
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.shading import std140
from glsl_fixedfunc.shading.shader_key import LightShape, ShaderKey
from glsl_fixedfunc.shading.shaders import assemble, shader_dir, source

SHADER_FILES = sorted(p.name for p in shader_dir().glob("*.glsl"))


def _prelude(key: ShaderKey) -> str:
    """What an assembled vertex stage has before its lighting code: #version, the
    key's defines and the uniform blocks (with the LightSource struct)."""
    vertex, _ = assemble(key)
    return vertex.split("#line 1 2\n", 1)[0]


def _run_vertex_shader(ctx, body: str, count: int, inputs=None) -> np.ndarray:
    """Run ``body`` (a vertex shader writing the int ``v_out``) for ``count``
    vertices and read ``v_out`` back by transform feedback."""
    prog = ctx.program(vertex_shader=body, varyings=["v_out"])
    out = ctx.buffer(reserve=count * 4)
    buffers = []
    content = []
    for name, data in (inputs or {}).items():
        buf = ctx.buffer(np.ascontiguousarray(data, np.float32).tobytes())
        buffers.append(buf)
        content.append((buf, "4f", name))
    vao = ctx.vertex_array(prog, content)
    vao.transform(out, mode=moderngl.POINTS, vertices=count)
    assert ctx.error == "GL_NO_ERROR"
    values = np.frombuffer(out.read(), np.int32).copy()
    for obj in (vao, out, prog, *buffers):
        obj.release()
    return values


@pytest.fixture
def ctx():
    with Renderer() as r, r.current():  # its context current for the calls below
        # a draw needs a complete framebuffer, even with rasterization off
        fbo = r.ctx.simple_framebuffer((1, 1))
        fbo.use()
        yield r.ctx
        fbo.release()


def _named_ids() -> dict[str, int]:
    """Every integer the Python side encodes, by the name of its #define."""
    named = {
        "MAX_LIGHTS": encoding.MAX_LIGHTS,
        "PRODUCTS": encoding.PRODUCTS,
        "NORMALIZE_RUNTIME": encoding.NORMALIZE_RUNTIME,
        "FOG_RUNTIME": encoding.FOG_RUNTIME,
    }
    named |= {f"FACE_{f.upper()}": i for i, f in enumerate(encoding.FACES)}
    for prefix, ids in (
        ("SHADING", encoding.SHADING_IDS),
        ("NORMALIZE", encoding.NORMALIZE_IDS),
        ("FOG", encoding.FOG_IDS),
        ("TEXENV", encoding.TEXENV_IDS),
        ("FEATURE", encoding.FEATURE_BITS),
        ("CM_BIT", encoding.COLOR_MATERIAL_BITS),
    ):
        named |= {f"{prefix}_{name.upper()}": value for name, value in ids.items()}
    return named


@pytest.mark.parametrize("key", [ShaderKey("gouraud"), ShaderKey.uber_key("phong")])
def test_the_compiled_glsl_sees_the_python_numbers(ctx, key):
    """The driver compiles the assembled prelude and a shader that writes every
    id, limit and bit out: each is the number the Python side packs."""
    named = _named_ids()
    names = list(named)
    body = (
        _prelude(key)
        + f"const int IDS[{len(names)}] = int[{len(names)}]({', '.join(names)});\n"
        + "flat out int v_out;\n"
        + "void main() { v_out = IDS[gl_VertexID]; gl_Position = vec4(0.0); }\n"
    )
    seen = _run_vertex_shader(ctx, body, len(names))
    assert dict(zip(names, seen.tolist())) == named
    # the product index, as the shader forms it and as the packing does
    pairs = [(f, light) for f in range(len(encoding.FACES)) for light in range(MAX_LIGHTS)]
    body = (
        _prelude(key)
        + f"const ivec2 PAIRS[{len(pairs)}] = ivec2[{len(pairs)}]("
        + ", ".join(f"ivec2({f}, {light})" for f, light in pairs)
        + ");\nflat out int v_out;\n"
        + "void main() { ivec2 p = PAIRS[gl_VertexID];\n"
        + "    v_out = PRODUCT_INDEX(p.x, p.y); gl_Position = vec4(0.0); }\n"
    )
    seen = _run_vertex_shader(ctx, body, len(pairs))
    assert seen.tolist() == [encoding.product_index(f, light) for f, light in pairs]
    assert seen.tolist() == list(range(16))  # front lights 0-7, then back lights 0-7


def test_the_limits_are_the_specifications():
    """The numbers with a meaning outside this package, as OpenGL 2.1 gives them:
    at least 8 lights (table 6.46, GL_MAX_LIGHTS, which Mesa reports as 8), the
    default spot cutoff 180 degrees and attenuation (1, 0, 0) (table 2.10), and
    the cosine of 180 degrees."""
    assert MAX_LIGHTS == encoding.MAX_LIGHTS == 8
    assert encoding.PRODUCTS == 16 and encoding.FACES == ("front", "back")
    assert encoding.NO_SPOT_CUTOFF == 180.0 and encoding.NO_SPOT_COS == -1.0
    assert encoding.UNATTENUATED == (1.0, 0.0, 0.0)


def test_mesa_reports_the_limits_and_defaults():
    """Mesa's own fixed-function state, in a fresh compatibility context:
    GL_MAX_LIGHTS and every light's default cutoff and attenuation."""
    from glsl_fixedfunc.verify.legacy import LegacyRenderer

    GL = pytest.importorskip("OpenGL.GL")
    with LegacyRenderer() as oracle, oracle.current():
        assert int(GL.glGetIntegerv(GL.GL_MAX_LIGHTS)) == MAX_LIGHTS
        for i in range(MAX_LIGHTS):
            light = GL.GL_LIGHT0 + i
            assert (
                float(np.ravel(GL.glGetLightfv(light, GL.GL_SPOT_CUTOFF))[0])
                == encoding.NO_SPOT_CUTOFF
            )
            factors = tuple(
                float(np.ravel(GL.glGetLightfv(light, pname))[0])
                for pname in (
                    GL.GL_CONSTANT_ATTENUATION,
                    GL.GL_LINEAR_ATTENUATION,
                    GL.GL_QUADRATIC_ATTENUATION,
                )
            )
            assert factors == encoding.UNATTENUATED


# (position w, spot cutoff, attenuation factors): positional, spot, attenuated
PREDICATE_CASES = [
    ((0.0, 180.0, (1.0, 0.0, 0.0)), (False, False, False)),
    ((1.0, 180.0, (1.0, 0.0, 0.0)), (True, False, False)),
    ((2.0, 90.0, (1.0, 0.0, 0.0)), (True, True, False)),
    ((1.0, 0.0, (1.0, 0.0, 0.0)), (True, True, False)),
    ((1.0, 180.0, (1.0, 0.0, 0.5)), (True, False, True)),
    ((1.0, 45.0, (2.0, 0.0, 0.0)), (True, True, True)),
    ((1.0, 180.0, (1.0, 0.2, 0.0)), (True, False, True)),
    ((0.0, 30.0, (2.0, 1.0, 1.0)), (False, True, False)),  # directional: never attenuated
    ((-1.0, 89.0, (0.5, 0.0, 0.0)), (True, True, True)),
]


def test_the_glsl_light_predicates_agree_with_the_python(ctx):
    """LIGHT_POSITIONAL, LIGHT_SPOT and LIGHT_ATTENUATED evaluated by the driver
    on lights packed as the uniforms pack them (the cosine of the cutoff in
    spot_direction.w), against the specification's cases written out and the
    Python predicates."""
    n = len(PREDICATE_CASES)
    position = np.zeros((n, 4))
    spot = np.zeros((n, 4))
    attenuation = np.zeros((n, 4))
    for i, ((w, cutoff, factors), _) in enumerate(PREDICATE_CASES):
        position[i] = (0.0, 0.0, 1.0, w)
        spot[i] = (0.0, 0.0, -1.0, encoding.spot_cos(cutoff))
        attenuation[i, :3] = factors
    body = (
        _prelude(ShaderKey("gouraud"))
        + "in vec4 in_position;\nin vec4 in_spot;\nin vec4 in_attenuation;\n"
        + "flat out int v_out;\n"
        + "void main() {\n"
        + "    LightSource L;\n"
        + "    L.position = in_position;\n"
        + "    L.spot_direction = in_spot;\n"
        + "    L.attenuation = in_attenuation;\n"
        + "    v_out = (LIGHT_POSITIONAL(L) ? 1 : 0) + (LIGHT_SPOT(L) ? 2 : 0)\n"
        + "        + (LIGHT_ATTENUATED(L) ? 4 : 0);\n"
        + "    gl_Position = vec4(0.0);\n"
        + "}\n"
    )
    inputs = {"in_position": position, "in_spot": spot, "in_attenuation": attenuation}
    seen = _run_vertex_shader(ctx, body, n, inputs)
    for ((w, cutoff, factors), expected), bits in zip(PREDICATE_CASES, seen.tolist()):
        glsl = (bool(bits & 1), bool(bits & 2), bool(bits & 4))
        python = (w != 0.0, encoding.is_spot(cutoff), encoding.is_attenuated(w, factors))
        assert glsl == expected == python, (w, cutoff, factors)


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
    vertex, texture coordinates and a sampler, the emulated clip distances'
    varying, the edge-flag attributes and varyings, the extra fragment outputs
    of output.instance and output.normal; the post filter's pass and the
    resolve's probe and its index and normal passes, whose outputs differ) and
    declares the uber-shader's switch uniforms, or asks whether the
    compiler has an extension (textureGather)."""
    allowed = (
        r"\s*#\s*(if SHADING [!=]= SHADING_\w+"
        r"|ifdef (UBER|VERTEX_COLOR|TEXTURE|CLIP_DISTANCE_VARYING|EDGE_FLAGS)"
        r"|ifdef (INSTANCE_OUTPUT|NORMAL_OUTPUT|EXTRA_OUTPUTS)"
        r"|if POST_PASS == POST_PASS_\w+"
        r"|elif defined\((RESOLVE_INSTANCE|RESOLVE_NORMAL)\)"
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
    """std140 by hand: a LightSource is 7 vec4 (112 bytes), position the fourth;
    each product array 16 vec4 (2 faces x 8 lights)."""
    assert std140.LIGHTS.size == 8 * 112
    assert std140.PRODUCTS.offset("u_diffuse_product[0]") == 16 * 16
    assert std140.PRODUCTS.size == 3 * 16 * 16
    assert std140.LIGHTS.offset("u_light[7].position") == 7 * 112 + 3 * 16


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
    with Renderer() as r, r.current():  # its context current for the calls below
        prog = r.ctx.program(vertex_shader=vs, fragment_shader=fs)
        assert _block_size(prog.glo, "Lights") == std140.lights_layout(max_lights).size
        assert _block_size(prog.glo, "Products") == std140.products_layout(max_lights).size
        prog.release()
