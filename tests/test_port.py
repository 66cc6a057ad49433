"""glsl-fixedfunc port: the state machine on hand-made calls, and real legacy
programs (tests/legacy_programs/) traced with apitrace, ported and proven
against apitrace's replay on Mesa: within 1 LSB on at least 99.9 % of the
covered pixels, no pixel over 8 LSB, the same coverage."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.port import state as st
from glsl_fixedfunc.port.command import import_frame, port
from glsl_fixedfunc.port.scene_writer import (
    f32,
    group_draws,
    port_scene,
    scene_toml,
    texture_files,
)
from glsl_fixedfunc.port.trace import Call, read_calls

ROOT = Path(__file__).resolve().parents[1]

# ---------------------------------------------------------------- hand-made calls


def calls(*items: tuple) -> list[Call]:
    """Calls numbered from 0: each item (name, {arg: value}) or (name,)."""
    out = []
    for i, item in enumerate(items):
        name = item[0]
        args = tuple(item[1].items()) if len(item) > 1 else ()
        out.append(Call(i, name, args))
    return out


def frame_of(*items: tuple, size=(8, 8)) -> st.Frame:
    seq = calls(*items, ("eglSwapBuffers", {}))
    return st.run_frame(seq, 0, len(seq) - 1, size)


CLEAR = (("glClearColor", {"red": 0.0, "green": 0.0, "blue": 0.0, "alpha": 1.0}),
         ("glClear", {"mask": 0x4100}))  # fmt: skip


def tri(mode=st.TRIANGLES, n=3) -> list[tuple]:
    items = [("glBegin", {"mode": mode})]
    for i in range(n):
        items.append(("glVertex2f", {"x": float(i % 2), "y": float(i // 2)}))
    items.append(("glEnd", {}))
    return items


def test_matrix_stack_push_translate_pop():
    s = st.LegacyState((8, 8))
    for c in calls(
        ("glMatrixMode", {"mode": st.MODELVIEW}),
        ("glLoadIdentity", {}),
        ("glTranslatef", {"x": 1.0, "y": 2.0, "z": 3.0}),
        ("glPushMatrix", {}),
        ("glRotatef", {"angle": 90.0, "x": 0.0, "y": 0.0, "z": 1.0}),
        ("glScalef", {"x": 2.0, "y": 2.0, "z": 2.0}),
    ):
        s.execute(c)
    m = s.modelview.astype(np.float64)
    expected = np.array([[0, -2, 0, 1], [2, 0, 0, 2], [0, 0, 2, 3], [0, 0, 0, 1]], float)
    assert np.allclose(m, expected, atol=1e-6)
    assert len(s.matrices[st.MODELVIEW]) == 2
    s.execute(Call(9, "glPopMatrix", ()))
    assert np.array_equal(s.modelview[:, 3], np.array([1, 2, 3, 1], np.float32))
    assert len(s.matrices[st.MODELVIEW]) == 1
    s.execute(Call(10, "glPopMatrix", ()))  # underflow: GL_STACK_UNDERFLOW, nothing changes
    assert len(s.matrices[st.MODELVIEW]) == 1


def test_matrices_are_float32_in_mesas_order():
    # glMultMatrixd arrives as doubles; Mesa keeps floats
    s = st.LegacyState((8, 8))
    third = 1.0 / 3.0
    s.execute(
        Call(0, "glMultMatrixd", (("m", (third, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1)),))
    )
    assert s.modelview.dtype == np.float32
    assert s.modelview[0, 0] == np.float32(third)
    # glFrustum and glOrtho as _math_matrix_frustum/_ortho compute them
    f = st.frustum(-1, 1, -1, 1, 1, 10)
    assert f[2, 2] == np.float32(-np.float32(11) / np.float32(9))
    o = st.ortho(-2, 2, -1, 1, -1, 1)
    assert o[0, 0] == np.float32(0.5) and o[2, 2] == np.float32(-1)


@pytest.mark.parametrize(
    ("mode", "n", "flat", "expected"),
    [
        (st.QUADS, 4, True, [(0, 1, 3), (1, 2, 3)]),
        (st.QUADS, 4, False, [(0, 1, 2), (0, 2, 3)]),
        (st.QUADS, 6, False, [(0, 1, 2), (0, 2, 3)]),  # the incomplete second quad dropped
        (st.QUAD_STRIP, 6, False, [(2, 0, 3), (0, 1, 3), (4, 2, 5), (2, 3, 5)]),
        (st.POLYGON, 5, False, [(1, 2, 0), (2, 3, 0), (3, 4, 0)]),
        (st.TRIANGLE_STRIP, 5, False, [(0, 1, 2), (2, 1, 3), (2, 3, 4)]),
        (st.TRIANGLE_FAN, 4, False, [(0, 1, 2), (0, 2, 3)]),
        (st.LINE_LOOP, 3, False, [(0, 1), (1, 2), (2, 0)]),
        (st.LINE_STRIP, 3, False, [(0, 1), (1, 2)]),
        (st.LINES, 5, False, [(0, 1), (2, 3)]),
    ],
)
def test_split_as_mesa(mode, n, flat, expected):
    assert st.split(mode, n, flat)[1] == expected


def test_flat_quads_keep_the_last_vertex_provoking():
    # each triangle of a flat quad ends with the quad's vertex 3, GL's provoking vertex
    for *_, c in st.split(st.QUADS, 8, True)[1]:
        assert c % 4 == 3


def test_consecutive_draws_under_one_state_merge():
    f = frame_of(*CLEAR, *tri(st.TRIANGLE_STRIP, 4), *tri(st.TRIANGLE_STRIP, 4),
                 ("glTranslatef", {"x": 1.0, "y": 0.0, "z": 0.0}), *tri())  # fmt: skip
    assert len(f.draws) == 3
    groups = group_draws(f.draws)
    assert [len(g) for g in groups] == [2, 1]
    ported = port_scene(f)
    assert len(ported.objects) == 2
    assert len(ported.objects[0].faces) == 4  # two strips of two triangles


def test_a_color_change_splits_unlit_objects():
    f = frame_of(*CLEAR, ("glColor3f", {"red": 1.0, "green": 0.0, "blue": 0.0}), *tri(),
                 ("glColor3f", {"red": 0.3, "green": 0.0, "blue": 0.0}), *tri())  # fmt: skip
    ported = port_scene(f)
    assert [o.keys["color"][0] for o in ported.objects] == [1.0, float(np.float32(0.3))]
    assert not ported.unsupported


def test_display_lists_nested_with_state():
    f = frame_of(
        *CLEAR,
        ("glNewList", {"list": 1, "mode": 0x1300}),
        ("glColor3f", {"red": 0.0, "green": 1.0, "blue": 0.0}),
        *tri(),
        ("glEndList", {}),
        ("glNewList", {"list": 2, "mode": 0x1300}),
        ("glTranslatef", {"x": 2.0, "y": 0.0, "z": 0.0}),
        ("glCallList", {"list": 1}),
        ("glCallList", {"list": 1}),
        ("glEndList", {}),
        ("glColor3f", {"red": 1.0, "green": 0.0, "blue": 0.0}),
        ("glCallList", {"list": 2}),
    )
    assert len(f.draws) == 2  # nothing drawn while compiling, two triangles at execution
    assert all(d.vertices[0].color == (0.0, 1.0, 0.0, 1.0) for d in f.draws)  # the list's color
    assert f.draws[0].state.modelview[3] == 2.0  # row 0, column 3: the list's translate


def test_push_attrib_restores_the_lighting_group():
    f = frame_of(
        *CLEAR,
        ("glPushAttrib", {"mask": st.LIGHTING_BIT | st.ENABLE_BIT}),
        ("glEnable", {"cap": 0x0B50}),
        ("glEnable", {"cap": st.LIGHT0}),
        *tri(),
        ("glPopAttrib", {}),
        *tri(),
    )
    assert [d.state.lighting for d in f.draws] == [True, False]
    assert f.draws[0].state.lights[0][0] == 0


def test_light_position_is_carried_by_the_modelview_at_the_call():
    f = frame_of(
        *CLEAR,
        ("glTranslatef", {"x": 0.0, "y": 0.0, "z": -5.0}),
        ("glLightfv", {"light": st.LIGHT0, "pname": 0x1203, "params": (1.0, 2.0, 3.0, 1.0)}),
        ("glLoadIdentity", {}),
        ("glEnable", {"cap": 0x0B50}),
        ("glEnable", {"cap": st.LIGHT0}),
        *tri(),
    )
    ported = port_scene(f)
    assert ported.lights[0]["space"] == "eye"
    assert ported.lights[0]["position"] == [1.0, 2.0, -2.0, 1.0]


def test_unsupported_names_the_call_that_set_it():
    f = frame_of(*CLEAR, ("glEnable", {"cap": 0x0B90}), *tri())
    assert [u.message() for u in f.unsupported] == [
        "call 2 glEnable(GL_STENCIL_TEST): stencil test is not reproduced"
    ]
    # disabled again before the draw: nothing to refuse
    f = frame_of(*CLEAR, ("glEnable", {"cap": 0x0B90}), ("glDisable", {"cap": 0x0B90}), *tri())
    assert f.unsupported == []


RED, BLUE = (0.8, 0.1, 0.1, 1.0), (0.1, 0.2, 0.9, 1.0)
AMBIENT, DIFFUSE, SPECULAR, AMBIENT_AND_DIFFUSE = 0x1200, 0x1201, 0x1202, 0x1602
MATERIAL_REFUSAL = (
    "glMaterial between the vertices of one primitive is not reproduced exactly: an "
    "object has one material (--allow-unsupported carries the changing colors as 8-bit "
    "color-material colors)"
)


def material(pname: int, params: tuple, face: int = st.FRONT_AND_BACK) -> tuple:
    return ("glMaterialfv", {"face": face, "pname": pname, "params": params})


NORMAL = ("glNormal3f", {"nx": 0.0, "ny": 0.0, "nz": 1.0})


def lit_strip(first: tuple, second: tuple | list, *before: tuple) -> st.Frame:
    """A lit triangle strip whose third vertex comes after ``second`` (a call, or
    a list of them)."""
    return frame_of(
        *CLEAR,
        ("glEnable", {"cap": 0x0B50}),
        ("glEnable", {"cap": st.LIGHT0}),
        *before,
        ("glBegin", {"mode": st.TRIANGLE_STRIP}),
        NORMAL,
        first,
        ("glVertex2f", {"x": 0.0, "y": 0.0}),
        ("glVertex2f", {"x": 0.0, "y": 1.0}),
        *(second if isinstance(second, list) else [second]),
        ("glVertex2f", {"x": 1.0, "y": 0.0}),
        ("glVertex2f", {"x": 1.0, "y": 1.0}),
        ("glEnd", {}),
    )


def test_a_strip_of_two_materials_becomes_vertex_colors_and_color_material():
    f = lit_strip(material(AMBIENT_AND_DIFFUSE, RED), material(AMBIENT_AND_DIFFUSE, BLUE))
    assert f.unsupported == []
    (obj,) = port_scene(f).objects
    assert obj.keys["color_material"] == "ambient_and_diffuse"
    assert obj.keys["vertex_colors"] == "mesh"
    assert obj.colors.dtype == np.float32  # 0.1 is no multiple of 1/255: exact floats
    expected = np.array([RED, RED, BLUE, BLUE], np.float32)
    assert np.array_equal(obj.colors, expected)
    assert obj.keys["material"]["specular"] == [0.0, 0.0, 0.0, 1.0]
    # the diffuse alone, on the front alone (one-sided lighting uses the front)
    f = lit_strip(material(DIFFUSE, RED, st.FRONT), material(DIFFUSE, BLUE, st.FRONT))
    assert f.unsupported == []
    (obj,) = port_scene(f).objects
    assert obj.keys["color_material"] == "diffuse"
    assert obj.keys["material"]["ambient"] == [f32(0.2)] * 3 + [1.0]
    # objects without such changes keep one material and no vertex colors
    (obj,) = port_scene(lit_strip(NORMAL, NORMAL)).objects
    assert "color_material" not in obj.keys and obj.colors is None


def test_material_changes_one_color_material_mode_cannot_carry_stay_refused():
    two_side = ("glLightModeli", {"pname": 0x0B52, "param": 1})
    cases = [
        # two unrelated properties
        (material(DIFFUSE, RED), [material(DIFFUSE, BLUE), material(SPECULAR, BLUE)]),
        # ambient and diffuse changing together but unequal
        (material(AMBIENT, RED), material(AMBIENT_AND_DIFFUSE, BLUE)),
    ]
    for first, second in cases:
        f = lit_strip(first, second)
        assert [(u.call, u.reason) for u in f.unsupported] == [(9, MATERIAL_REFUSAL)]
    # two-sided lighting: the front changes, the back does not
    f = lit_strip(material(DIFFUSE, RED, st.FRONT), material(DIFFUSE, BLUE, st.FRONT), two_side)
    assert [u.reason for u in f.unsupported] == [MATERIAL_REFUSAL]
    # each strip carried (diffuse, then ambient), the object they merge into not
    half = {DIFFUSE: (0.5, 0.5, 0.5, 1.0), AMBIENT: (0.25, 0.25, 0.25, 1.0)}
    strips = [
        c
        for change in (DIFFUSE, AMBIENT)
        for c in (
            ("glBegin", {"mode": st.TRIANGLE_STRIP}),
            ("glVertex2f", {"x": 0.0, "y": 0.0}),
            material(change, BLUE),
            ("glVertex2f", {"x": 0.0, "y": 1.0}),
            ("glVertex2f", {"x": 1.0, "y": 0.0}),
            ("glEnd", {}),
            material(change, half[change]),
        )
    ]
    f = frame_of(
        *CLEAR,
        ("glEnable", {"cap": 0x0B50}),
        ("glEnable", {"cap": st.LIGHT0}),
        material(DIFFUSE, half[DIFFUSE]),
        material(AMBIENT, half[AMBIENT]),
        *strips,
    )
    assert f.unsupported == [] and len(group_draws(f.draws)) == 1
    assert [(u.call, u.reason) for u in port_scene(f).unsupported] == [(8, MATERIAL_REFUSAL)]
    # under glColorMaterial the vertex colors are taken
    cm = ("glEnable", {"cap": 0x0B57})
    f = lit_strip(material(SPECULAR, RED), material(SPECULAR, BLUE), cm)
    assert [u.reason for u in f.unsupported] == [MATERIAL_REFUSAL]


def test_draws_before_the_last_clear_are_gone():
    f = frame_of(*tri(), *CLEAR, *tri(st.TRIANGLES, 6))
    assert len(f.draws) == 1 and len(f.draws[0].elements) == 2


def test_client_arrays_and_buffer_objects():
    import struct

    data = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
    f = frame_of(
        *CLEAR,
        ("glGenBuffers", {"n": 1, "buffers": (1,)}),
        ("glBindBuffer", {"target": st.ARRAY_BUFFER, "buffer": 1}),
        ("glBufferData", {"target": st.ARRAY_BUFFER, "size": 24, "data": data, "usage": 0}),
        (
            "glBufferSubData",
            {"target": st.ARRAY_BUFFER, "offset": 8, "size": 4, "data": struct.pack("<f", 0.5)},
        ),  # fmt: skip
        ("glEnableClientState", {"array": st.VERTEX_ARRAY}),
        ("glVertexPointer", {"size": 2, "type": 0x1406, "stride": 0, "pointer": 0}),
        (
            "glDrawElements",
            {
                "mode": st.TRIANGLES,
                "count": 3,
                "type": 0x1403,
                "indices": struct.pack("<3H", 2, 1, 0),
            },
        ),  # fmt: skip
    )
    (d,) = f.draws
    assert [v.position[:2] for v in d.vertices] == [(0.0, 1.0), (0.5, 0.0), (0.0, 0.0)]


def test_texture_levels_and_unpack_alignment():
    rows = bytes(
        [10, 20, 30, 40, 50, 60, 0, 0, 70, 80, 90, 100, 110, 120, 0, 0]
    )  # 2x2 RGB, align 4
    f = frame_of(
        *CLEAR,
        ("glBindTexture", {"target": 0x0DE1, "texture": 3}),
        (
            "glTexImage2D",
            {
                "target": 0x0DE1,
                "level": 0,
                "internalformat": 0x1907,
                "width": 2,
                "height": 2,
                "border": 0,
                "format": 0x1907,
                "type": 0x1401,
                "pixels": rows,
            },
        ),  # fmt: skip
        ("glEnable", {"cap": 0x0DE1}),
        ("glTexCoord2f", {"s": 0.0, "t": 0.0}),
        *tri(),
    )
    tex = f.draws[0].state.units[0].texture
    w, h, base, data = tex.level_map()[0]
    assert (w, h, base) == (2, 2, "rgb")
    assert data[:8] == bytes([10, 20, 30, 255, 40, 50, 60, 255])
    ported = port_scene(f)
    unit = ported.objects[0].textures[0]
    assert unit["min_filter"] == "nearest_mipmap_linear"  # GL's default, so mipmaps are missing
    assert any("level 1" in u.reason for u in ported.unsupported)


def _image(fmt: int, pixels: bytes) -> dict:
    """glTexImage2D's arguments for a 1x1 level 0 of format ``fmt``."""
    return {"target": 0x0DE1, "level": 0, "internalformat": fmt, "width": 1, "height": 1,
            "border": 0, "format": fmt, "type": st.UNSIGNED_BYTE, "pixels": pixels}  # fmt: skip


def test_texture_units_combine_texgen_and_matrix_per_unit():
    """glActiveTexture selects the unit glTexEnv (GL_COMBINE and its parameters),
    glTexGen, glEnable and glMatrixMode(GL_TEXTURE) act on; an eye plane is carried
    into eye space by the inverse modelview at the glTexGen call."""
    image = _image(0x1909, b"\x80")
    fr = frame_of(
        *CLEAR,
        ("glBindTexture", {"target": 0x0DE1, "texture": 1}),
        ("glTexImage2D", image),
        ("glActiveTexture", {"texture": st.TEXTURE0 + 1}),
        ("glBindTexture", {"target": 0x0DE1, "texture": 1}),
        ("glEnable", {"cap": 0x0DE1}),
        ("glTexEnvi", {"target": 0x2300, "pname": 0x2200, "param": 0x8570}),
        ("glTexEnvi", {"target": 0x2300, "pname": 0x8571, "param": 0x8574}),  # ADD_SIGNED
        ("glTexEnvi", {"target": 0x2300, "pname": 0x8581, "param": 0x8577}),  # SRC1 primary
        ("glTexEnvi", {"target": 0x2300, "pname": 0x8590, "param": 0x0301}),
        ("glTexEnvf", {"target": 0x2300, "pname": 0x8573, "param": 4.0}),
        ("glTexEnvf", {"target": 0x2300, "pname": 0x0D1C, "param": 3.0}),  # invalid: ignored
        ("glMatrixMode", {"mode": st.TEXTURE}),
        ("glTranslatef", {"x": 0.5, "y": 0.0, "z": 0.0}),
        ("glMatrixMode", {"mode": st.MODELVIEW}),
        ("glTranslatef", {"x": 0.0, "y": 0.0, "z": -2.0}),
        ("glTexGeni", {"coord": 0x2001, "pname": 0x2500, "param": 0x2400}),
        ("glTexGenfv", {"coord": 0x2001, "pname": 0x2502, "params": (0.0, 0.0, 1.0, 0.0)}),
        ("glTexGeni", {"coord": 0x2003, "pname": 0x2500, "param": 0x2402}),  # invalid for q
        ("glEnable", {"cap": 0x0C61}),
        ("glLoadIdentity", {}),
        *tri(),
    )
    (unit0, unit1) = fr.draws[0].state.units
    assert unit0 is None and unit1.texture.name == 1
    env = dict(unit1.env)
    assert env["mode"] == "combine" and env["combine_rgb"] == "add_signed"
    assert env["source1_rgb"] == "primary_color" and env["operand0_rgb"] == "one_minus_src_color"
    assert env["rgb_scale"] == 4.0 and "alpha_scale" not in env
    assert unit1.matrix[3] == 0.5  # row-major translation of the texture matrix
    modes = [g[0] for g in unit1.texgen]
    assert modes == ["none", "eye_linear", "none", "none"]
    assert unit1.texgen[1][2] == (0.0, 0.0, 1.0, 2.0)  # (0, 0, 1, 0) M^-1 with M = T(0, 0, -2)
    ported = port_scene(fr)
    keys = ported.objects[0].textures[1]
    assert keys["env"] == "combine" and keys["rgb_scale"] == 4.0
    assert keys["texgen_t"] == "eye_linear" and keys["eye_plane_space"] == "eye"
    assert keys["eye_plane_t"] == [0.0, 0.0, 1.0, 2.0]


def test_units_reading_equal_coordinates_share_a_set():
    image = _image(0x1907, b"\x80\x80\x80")
    setup = [("glBindTexture", {"target": 0x0DE1, "texture": 1}), ("glTexImage2D", image)]
    for u in range(3):
        setup += [("glActiveTexture", {"texture": st.TEXTURE0 + u}),
                  ("glBindTexture", {"target": 0x0DE1, "texture": 1}),
                  ("glEnable", {"cap": 0x0DE1})]  # fmt: skip
    verts = [("glBegin", {"mode": st.TRIANGLES})]
    for i in range(3):
        verts += [("glMultiTexCoord2f", {"target": st.TEXTURE0, "s": float(i), "t": 0.0}),
                  ("glMultiTexCoord2f", {"target": st.TEXTURE0 + 1, "s": 0.5, "t": float(i)}),
                  ("glMultiTexCoord2f", {"target": st.TEXTURE0 + 2, "s": float(i), "t": 0.0}),
                  ("glVertex2f", {"x": float(i % 2), "y": float(i // 2)})]  # fmt: skip
    verts.append(("glEnd", {}))
    ported = port_scene(frame_of(*CLEAR, *setup, *verts))
    obj = ported.objects[0]
    assert len(obj.uv) == 2  # units 0 and 2 read one set
    assert [t.get("uv_set", 0) for t in obj.textures] == [0, 1, 0]
    assert ported.unsupported == []


def test_scene_toml_is_readable_and_loads(tmp_path):
    import tomllib

    from glsl_fixedfunc.port.scene_writer import files

    f = frame_of(*CLEAR, ("glColor3f", {"red": 0.3, "green": 0.6, "blue": 0.9}), *tri())
    ported = port_scene(f)
    text = scene_toml(ported, texture_files(ported))
    data = tomllib.loads(text)
    assert data["objects"][0]["color"] == [0.3, 0.6, 0.9, 1.0]  # float32 values, shortest text
    for name, content in files(ported).items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes(content)
    from glsl_fixedfunc import load_scene

    scene = load_scene(tmp_path / "scene.toml")
    assert len(scene.objects) == 1 and scene.output.size == (8, 8)


# ---------------------------------------------------------------- real programs

PROVEN = [
    "quadrics",
    "lists",
    "textures",
    "moving_light",
    "multitexture",
    "envmaps",
    "arrays",
    "colored_textures",
    "primitives",
]


def _proven(report: dict) -> None:
    assert report["share_over_1"] <= 0.001, report
    assert report["max_lsb"] <= 8, report
    assert report["coverage_diff"] == 0, report
    assert report["covered"] > 0
    assert report["proven"] is True


@pytest.mark.parametrize("name", PROVEN)
def test_program_ports_within_1_lsb_of_mesa(legacy_trace, tmp_path, name):
    trace = legacy_trace(name)
    result = port(trace, tmp_path / "out", targets=("glsl330",))
    assert result.unsupported == []
    _proven(result.report)
    out = tmp_path / "out"
    for f in ("scene.toml", "mesa.png", "render.png", "report.json", "report.html"):
        assert (out / f).is_file(), f
    assert (out / "export" / "glsl330" / "uniforms.json").is_file()
    assert json.loads((out / "report.json").read_text())["unsupported"] == []
    assert list((out / "meshes").glob("*.ply"))


def test_every_frame_of_the_moving_light(legacy_trace, tmp_path):
    trace = legacy_trace("moving_light")
    positions = []
    for frame in range(3):
        result = port(trace, tmp_path / f"f{frame}", frame=frame, targets=())
        _proven(result.report)
        positions.append(result.ported.lights[0]["position"])
    assert len({tuple(p) for p in positions}) == 3  # the light moves


QUAD_PROBE = r"""
#include "legacy.h"
static const GLfloat pos[] = {-2.9f,-1.f, -1.1f,-0.9f, -1.0f,1.f, -2.8f,0.8f, -0.9f,-1.f,
    -0.8f,1.f, 0.f,-0.7f, 0.1f,0.9f, 0.9f,-1.f, 0.8f,1.f};
static const GLubyte col[] = {255,0,0,255, 0,255,0,255, 0,0,255,255, 255,255,255,255,
    255,0,0,255, 0,255,0,255, 0,0,255,255, 255,255,0,255, 0,255,255,255, 255,0,255,255};
static void v(float x, float y, int i) { glColor4ubv(col + 4 * i); glVertex2f(x, y); }
int main(void) {
    int flat;
    legacy_open();
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glMatrixMode(GL_PROJECTION); glLoadIdentity(); glOrtho(-3, 3, -2.25, 2.25, -1, 1);
    glMatrixMode(GL_MODELVIEW); glLoadIdentity();
    glNewList(1, GL_COMPILE);
    glBegin(GL_QUADS); v(-2.9f, -1, 0); v(-1.1f, -0.9f, 1);
    v(-1.f, 1, 2); v(-2.8f, 0.8f, 3); glEnd();
    glEndList();
    for (flat = 0; flat < 2; flat++) {
        glShadeModel(flat ? GL_FLAT : GL_SMOOTH);
        glPushMatrix();
        glTranslatef(0.0f, flat ? -1.1f : 1.1f, 0.0f);
        glScalef(1.0f, 0.5f, 1.0f);
        glBegin(GL_QUADS); v(-2.9f, -1, 0); v(-1.1f, -0.9f, 1);
        v(-1.f, 1, 2); v(-2.8f, 0.8f, 3); glEnd();
        glEnableClientState(GL_VERTEX_ARRAY); glEnableClientState(GL_COLOR_ARRAY);
        glVertexPointer(2, GL_FLOAT, 0, pos); glColorPointer(4, GL_UNSIGNED_BYTE, 0, col);
        glTranslatef(2.0f, 0.0f, 0.0f);
        glDrawArrays(GL_QUAD_STRIP, 4, 6);
        glDisableClientState(GL_VERTEX_ARRAY); glDisableClientState(GL_COLOR_ARRAY);
        glTranslatef(1.9f, 0.0f, 0.0f);
        glBegin(GL_POLYGON); v(1.0f, 0, 0); v(0.5f, 0.9f, 1); v(-0.4f, 1, 2); v(-0.8f, 0, 3);
        v(-0.4f, -1, 4); v(0.5f, -0.8f, 5); glEnd();
        glTranslatef(-3.0f, 0.0f, 0.0f);
        glCallList(1);
        glPopMatrix();
    }
    legacy_swap();
    legacy_close();
    return 0;
}
"""


def test_quads_strips_and_polygons_split_as_mesa_splits_them(legacy_trace, tmp_path):
    """Four-colored quads (immediate, in a display list), a quad strip of client
    arrays and a polygon, smooth and flat: a wrong diagonal is up to 250 LSB."""
    legacy_trace("lists")  # skips where gcc or apitrace is missing
    src = tmp_path / "quads.c"
    src.write_text(QUAD_PROBE)
    exe = tmp_path / "quads"
    subprocess.run(["gcc", "-std=c99", "-O1", "-I", str(ROOT / "tests" / "legacy_programs"),
                    "-o", str(exe), str(src), "-lEGL", "-lGL", "-lGLU", "-lm"],
                   check=True, capture_output=True, timeout=120)  # fmt: skip
    trace = tmp_path / "quads.trace"
    subprocess.run(["apitrace", "trace", "--api", "egl", "-o", str(trace), str(exe)],
                   check=True, capture_output=True, timeout=120, cwd=tmp_path,
                   env=dict(os.environ, EGL_PLATFORM="surfaceless"))  # fmt: skip
    result = port(trace, tmp_path / "out", targets=())
    assert result.unsupported == []
    _proven(result.report)
    assert result.report["max_lsb"] <= 1


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "glsl_fixedfunc", "port", *args],
                          capture_output=True, text=True, timeout=300)  # fmt: skip


def test_cli_exit_3_names_the_stencil_test(legacy_trace, tmp_path):
    trace = legacy_trace("stencil")
    enable = next(c.number for c in read_calls(trace)
                  if c.name == "glEnable" and c["cap"] == 0x0B90)  # fmt: skip
    run = _cli(str(trace), "--out", str(tmp_path / "out"))
    assert run.returncode == 3, run.stderr
    lines = run.stderr.splitlines()
    assert lines[0] == (
        f"glsl-fixedfunc port: call {enable} glEnable(GL_STENCIL_TEST): stencil test is not "
        "reproduced"
    )
    assert "nothing written" in lines[-1]
    assert not (tmp_path / "out").exists()
    run = _cli(str(trace), "--out", str(tmp_path / "out"), "--allow-unsupported",
               "--targets", "glsl330")  # fmt: skip
    assert run.returncode == 0, run.stderr
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["unsupported"][0]["message"] == lines[0].removeprefix("glsl-fixedfunc port: ")
    assert report["max_lsb"] > 8  # the stencil's effect is missing, and the report says so


def test_cli_writes_every_target_and_a_self_contained_report(legacy_trace, tmp_path):
    trace = legacy_trace("quadrics")
    run = _cli(str(trace), "--out", str(tmp_path / "out"))
    assert run.returncode == 0, run.stderr
    assert "proven" in run.stdout
    out = tmp_path / "out"
    for target in ("glsl330", "es300", "webgl2"):
        assert (out / "export" / target).is_dir()
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 3 and "render.png, mesa.png" in html


def test_cli_bad_input_is_exit_2(tmp_path):
    if shutil.which("apitrace") is None:
        pytest.skip("apitrace is not installed")
    bogus = tmp_path / "not.trace"
    bogus.write_bytes(b"this is not a trace\n" * 10)
    run = _cli(str(bogus), "--out", str(tmp_path / "out"))
    assert run.returncode == 2
    assert "expected an apitrace trace" in run.stderr
    run = _cli(str(tmp_path / "missing.trace"), "--out", str(tmp_path / "out"))
    assert run.returncode == 2 and "no such file" in run.stderr


def test_cli_frame_out_of_range_is_exit_2(legacy_trace, tmp_path):
    trace = legacy_trace("moving_light")
    run = _cli(str(trace), "--out", str(tmp_path / "out"), "--frame", "7")
    assert run.returncode == 2
    assert "expected a frame number from 0 to 2" in run.stderr


def test_texture_units_as_the_scene_says_them(legacy_trace, tmp_path):
    """multitexture.c: two coordinate sets in one PLY (s t, s1 t1), GL_COMBINE,
    the formats; envmaps.c: a cube map's six faces, texgen per coordinate."""
    from glsl_fixedfunc.model.loader import load_scene

    mt = import_frame(legacy_trace("multitexture"))
    assert mt.unsupported == []
    first = mt.objects[0]
    assert len(first.uv) == 2 and first.textures[1]["uv_set"] == 1
    assert first.textures[1]["env"] == "combine" and first.textures[1]["rgb_scale"] == 2.0
    assert "uv_set" not in mt.objects[1].textures[1]  # both units read one array: one set
    formats = {t["format"] for o in mt.objects for t in o.textures if t}
    assert formats == {"rgb", "luminance", "alpha", "intensity"}
    clamped = mt.objects[4].textures[0]
    assert clamped["wrap_s"] == "clamp" and clamped["wrap_t"] == "clamp_to_border"
    em = import_frame(legacy_trace("envmaps"))
    assert em.unsupported == []
    cube = em.objects[1].textures[0]
    assert cube["_cube"] and cube["texgen_r"] == "reflection_map" and "matrix" in cube
    assert em.objects[0].textures[0]["texgen_s"] == "sphere_map"
    plane = em.objects[2].textures[0]
    assert plane["texgen_s"] == "object_linear" and plane["texgen_t"] == "eye_linear"
    result = port(legacy_trace("multitexture"), tmp_path / "mt", targets=())
    scene = load_scene(tmp_path / "mt" / "scene.toml")  # the PLY's set 1 read back
    assert scene.objects[0].textures[1].uv_set == 1
    assert result.report["max_lsb"] <= 1


def test_textured_objects_keep_their_per_vertex_colors(legacy_trace, tmp_path):
    """colored_textures.c: textured quad strips with glColor per vertex under
    GL_MODULATE (lit through glColorMaterial, smooth; unlit, flat, glColor3f) and
    GL_DECAL. The PLY holds colors beside s t, the loaded mesh has both; within
    1 LSB of apitrace's Mesa replay on 99.9% of pixels, none over 8, same
    coverage (measured: 0 LSB)."""
    from glsl_fixedfunc.geometry.triangles import load_mesh_file
    from glsl_fixedfunc.model.loader import load_scene

    result = port(legacy_trace("colored_textures"), tmp_path / "out", targets=("glsl330",))
    assert result.unsupported == []
    _proven(result.report)
    objects = result.ported.objects
    assert len(objects) == 3
    assert all(o.colors is not None and o.uv is not None for o in objects)
    assert {o.colors.dtype for o in objects} == {np.dtype(np.uint8), np.dtype(np.float32)}
    scene = load_scene(tmp_path / "out" / "scene.toml")
    assert scene.objects[0].color_material == "ambient_and_diffuse"
    assert [o.textures[0].env for o in scene.objects] == ["modulate", "modulate", "decal"]
    for o, loaded in zip(objects, scene.objects, strict=True):
        tri = load_mesh_file(loaded.mesh)
        assert loaded.vertex_colors == "mesh"
        want = o.colors / 255.0 if o.colors.dtype == np.uint8 else o.colors
        assert np.array_equal(tri.colors.astype(np.float32), want.astype(np.float32))
        assert np.array_equal(tri.uv.astype(np.float32), o.uv[0])


def test_float_colors_travel_as_floats(legacy_trace, tmp_path):
    """arrays.c's colors that are not multiples of 1/255: the PLY holds them as
    float properties, the loaded mesh keeps them as float32 as Mesa has them."""
    from glsl_fixedfunc.geometry.triangles import load_mesh_file
    from glsl_fixedfunc.model.loader import load_scene

    result = port(legacy_trace("arrays"), tmp_path / "out", targets=())
    assert result.unsupported == []
    floats = [
        o for o in result.ported.objects if o.colors is not None and o.colors.dtype != np.uint8
    ]
    assert floats
    scene = load_scene(tmp_path / "out" / "scene.toml")
    i = result.ported.objects.index(floats[0])
    tri = load_mesh_file(scene.objects[i].mesh)
    assert np.array_equal(tri.colors.astype(np.float32), floats[0].colors)
    assert not np.array_equal(np.round(tri.colors * 255) / 255, tri.colors)


def test_scene_toml_renders_as_the_in_memory_scene(legacy_trace, tmp_path):
    from glsl_fixedfunc import Renderer, load_scene
    from glsl_fixedfunc.port.scene_writer import to_scene

    trace = legacy_trace("textures")
    result = port(trace, tmp_path / "out", targets=(), allow_unsupported=True)
    from_file = load_scene(tmp_path / "out" / "scene.toml")
    in_memory = to_scene(result.ported, tmp_path / "out")
    with Renderer() as r:
        a = r.render(from_file)
        b = r.render(in_memory)
    assert np.array_equal(a.color, b.color)
    assert np.array_equal(a.depth, b.depth)
    ported = import_frame(trace)
    assert len(ported.objects) == len(from_file.objects)


def test_cli_truncated_trace_is_exit_2(legacy_trace, tmp_path):
    whole = legacy_trace("quadrics").read_bytes()
    cut = tmp_path / "cut.trace"
    cut.write_bytes(whole[: len(whole) * 2 // 3])
    run = _cli(str(cut), "--out", str(tmp_path / "out"))
    assert run.returncode == 2, run.stderr
    assert "truncated" in run.stderr
    assert not (tmp_path / "out").exists()
