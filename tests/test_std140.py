"""The std140 packing against the offsets GL itself reports for every block member."""

from __future__ import annotations

import ctypes
import re

import numpy as np
import pytest

from glsl_fixedfunc.shading import std140
from glsl_fixedfunc.shading.shader_key import LightShape, ShaderKey

GL = pytest.importorskip("OpenGL.GL")
raw = pytest.importorskip("OpenGL.raw.GL.VERSION.GL_3_1")


def _full_key() -> ShaderKey:
    # a variant that uses every member of every block
    return ShaderKey(
        shading="phong",
        lights=tuple(LightShape(i, True, True, True) for i in range(8)),
        two_side=True,
        local_viewer=False,
        separate_specular=True,
        normalize="rescale",
        fog="exp2",
        clip_planes=(0, 1, 2, 3, 4, 5),
    )


def _gl_offsets(program_id: int, names: list[str]) -> dict[str, int]:
    """GL_UNIFORM_OFFSET of each named member, through the raw GL 3.1 entry points."""
    n = len(names)
    bufs = [ctypes.create_string_buffer(s.encode()) for s in names]
    c_names = (ctypes.POINTER(ctypes.c_char) * n)(
        *[ctypes.cast(b, ctypes.POINTER(ctypes.c_char)) for b in bufs]
    )
    indices = (ctypes.c_uint * n)()
    raw.glGetUniformIndices(program_id, n, c_names, indices)
    out = {}
    for name, idx in zip(names, indices):
        if idx == 0xFFFFFFFF:  # GL_INVALID_INDEX: optimized out of this variant
            continue
        off = (ctypes.c_int * 1)()
        one = (ctypes.c_uint * 1)(idx)
        raw.glGetActiveUniformsiv(program_id, 1, one, GL.GL_UNIFORM_OFFSET, off)
        out[name] = int(off[0])
    return out


def _gl_names(block: std140.BlockLayout) -> list[str]:
    # GL names members of struct arrays "u_light[3].ambient"; an array of a basic
    # type is one uniform, "u_ambient_product[0]", with an array stride
    return [m.path for m in block.members if not re.search(r"\[[1-9][0-9]*\]$", m.path)]


def _gl_stride(program_id: int, name: str) -> int:
    buf = ctypes.create_string_buffer(name.encode())
    c_names = (ctypes.POINTER(ctypes.c_char) * 1)(ctypes.cast(buf, ctypes.POINTER(ctypes.c_char)))
    index = (ctypes.c_uint * 1)()
    raw.glGetUniformIndices(program_id, 1, c_names, index)
    stride = (ctypes.c_int * 1)()
    raw.glGetActiveUniformsiv(program_id, 1, index, GL.GL_UNIFORM_ARRAY_STRIDE, stride)
    return int(stride[0])


def test_every_member_offset_matches_gl(renderer):
    with renderer.current():  # the GL queries below go to the renderer's context
        _check_member_offsets(renderer.program(_full_key()))


def _check_member_offsets(prog) -> None:
    checked = 0
    for block in std140.BLOCKS:
        names = _gl_names(block)
        offsets = _gl_offsets(prog.glo, names)
        assert offsets, f"no member of {block.name} is active"
        for name, off in offsets.items():
            assert off == block.offset(name), f"{block.name}.{name}"
            checked += 1
            if name.endswith("[0]") and "." not in name:  # an array of vec4
                stride = _gl_stride(prog.glo, name)
                assert stride == block.offset(name[:-3] + "[1]") - off, f"{block.name}.{name}"
                checked += 1
    assert checked >= 75  # 8 lights x 7, 2 materials x 5, 3 product arrays, and the rest


def test_block_sizes_match_gl(renderer):
    with renderer.current():
        _check_block_sizes(renderer.program(_full_key()))


def _check_block_sizes(prog) -> None:
    for block in std140.BLOCKS:
        index = raw.glGetUniformBlockIndex(prog.glo, block.name.encode())
        assert index != 0xFFFFFFFF, block.name
        size = (ctypes.c_int * 1)()
        raw.glGetActiveUniformBlockiv(prog.glo, index, GL.GL_UNIFORM_BLOCK_DATA_SIZE, size)
        assert int(size[0]) == block.size, block.name


def test_layout_rules_by_hand():
    # LightSource: 7 vec4 = 112 bytes; 8 of them
    assert std140.LIGHTS.size == 8 * 112
    assert std140.LIGHTS.offset("u_light[3].position") == 3 * 112 + 48
    # MaterialParams: 4 vec4 + float -> 68, rounded to 80
    assert std140.MATERIALS.offset("u_back.emission") == 80
    assert std140.MATERIALS.offset("u_back.shininess") == 80 + 64
    assert std140.MATERIALS.size == 160
    # Transform: 3 mat4, vec4, float
    assert std140.TRANSFORM.offset("u_color") == 192
    assert std140.TRANSFORM.offset("u_normal_scale") == 208
    # ClipPlanes: one vec4 per plane GL has
    assert std140.CLIP_PLANES.offset("u_clip_plane[5]") == 5 * 16
    assert std140.CLIP_PLANES.size == 6 * 16


def test_pack_stores_matrices_column_major():
    m = np.arange(16, dtype=np.float64).reshape(4, 4)  # row-major m[r, c] = 4r + c
    data = np.frombuffer(std140.TRANSFORM.pack({"u_mvp": m}), dtype=np.float32)
    # column 1 (m[:, 1] = 1, 5, 9, 13) is the second vec4
    assert list(data[4:8]) == [1.0, 5.0, 9.0, 13.0]


def test_pack_rejects_unknown_member():
    with pytest.raises(KeyError, match="Lights has no member u_light\\[8\\].ambient"):
        std140.LIGHTS.pack({"u_light[8].ambient": (1, 1, 1, 1)})
