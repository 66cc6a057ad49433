"""Every value of the scene model against OpenGL 2.1 as Mesa implements it: the
rows of the table "Values: clamped, unclamped, refused" in docs/SCENE_FORMAT.md.

- clamped: GL clamps the value to [0, 1] (when it is specified, or before
  rasterization); Mesa's image with the value equals Mesa's image with the value
  clamped by hand, and ours equals Mesa's (and so does the float64 reference's,
  which clamps on its own);
- unclamped: GL keeps the value as given; Mesa's image with the value differs
  from its image with the value clamped by hand (so the value really is used
  unclamped), and ours equals Mesa's;
- any finite value: GL accepts it without a range; ours equals Mesa's;
- GL error: the GL call that sets the value records GL_INVALID_VALUE or
  GL_INVALID_ENUM in Mesa, and the scene is refused with its one-line message;
- refused here: GL accepts the value (no error in Mesa) but the result is
  undefined or infinite; the scene is refused with its one-line message.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.loader import parse_scene
from glsl_fixedfunc.verify.compare import figures
from glsl_fixedfunc.verify.feature_matrix import data_file
from glsl_fixedfunc.verify.reference import ReferenceRenderer

GL = pytest.importorskip("OpenGL.GL")
GLError = pytest.importorskip("OpenGL.error").GLError

SOURCE = "audit.toml"

BASE: dict[str, Any] = {
    "output": {"size": [32, 32]},
    "lights": [
        {
            "position": [0.3, 0.4, 1.0, 0.0],
            "diffuse": [0.5, 0.5, 0.5, 1.0],
            "specular": [0.4, 0.4, 0.4, 1.0],
        }
    ],
    "materials": {
        "m": {
            "ambient": [0.2, 0.2, 0.2, 1.0],
            "diffuse": [0.4, 0.4, 0.4, 1.0],
            "specular": [0.3, 0.3, 0.3, 1.0],
            "shininess": 10.0,
        }
    },
    "objects": [{"primitive": {"kind": "icosphere", "subdivisions": 2}, "material": "m"}],
}


@dataclass(frozen=True)
class Row:
    """One row of the table: the key path, the GL call that sets the value, what GL
    does with it, the value tried and, for refused values, the message."""

    key: str
    gl_call: str
    treatment: str  # "clamped", "unclamped", "any finite", "GL error", "refused here"
    value: Any
    extra: dict[str, Any] | None = None  # keys the row's scene needs besides BASE
    message: str = ""
    gl_probe: Callable[[], None] | None = None  # the GL call with the refused value
    gl_error: int | None = None  # GL_INVALID_VALUE, GL_INVALID_ENUM or None (accepted)
    at_render: bool = False  # refused when drawn (it depends on the context), not when read
    other: Any = None  # clamped rows: a value in range whose image differs from the clamped one


def _set(data: dict[str, Any], key: str, value: Any) -> None:
    node: Any = data
    parts = key.replace("]", "").replace("[", ".").split(".")
    for part in parts[:-1]:
        node = node[int(part)] if part.isdigit() else node.setdefault(part, {})
    last = parts[-1]
    if last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value


def scene_data(row: Row, value: Any) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    for k, v in (row.extra or {}).items():
        _set(data, k, copy.deepcopy(v))
    _set(data, row.key, value)
    return data


def _clamp(value: Any) -> Any:
    if not isinstance(value, list):
        return min(max(float(value), 0.0), 1.0)
    return [min(max(float(x), 0.0), 1.0) for x in value]


FOG = {"fog": {"mode": "linear", "start": 2.0, "end": 4.5}}
SPOT = {
    "lights[0].position": [0.0, 0.0, 3.0, 1.0],
    "lights[0].spot_cutoff": 20.0,
    "lights[0].spot_exponent": 2.0,
}
ORTHO = {"camera": {"projection": "ortho", "ortho": [-1.5, 1.5, -1.5, 1.5]}}
# the lit plane under the checker texture, GL_BLEND: the environment color shows
# where the texture is bright (C = Cf (1 - Cs) + Cc Cs, table 3.22)
TEXTURED = {
    "objects[0].primitive": {"kind": "plane", "size": 2.0},
    "objects[0].texture": {"image": data_file("checker.png"), "env": "blend"},
}
WIDE = "<an image one texel wider than GL_MAX_TEXTURE_SIZE>"  # made by the test


_T90 = 0.1 * math.tan(math.radians(90.0))  # gluPerspective's top at fovy 180, near 0.1


def _multisample(samples: int) -> None:
    rb = GL.glGenRenderbuffers(1)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
    try:
        GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, samples, GL.GL_RGBA8, 4, 4)
    finally:
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, 0)
        GL.glDeleteRenderbuffers(1, [rb])


def _light(pname: str, value: float) -> Callable[[], None]:
    return lambda: GL.glLightf(GL.GL_LIGHT0, getattr(GL, pname), value)


def _tex_parameter(pname: str) -> Callable[[], None]:
    """glTexParameteri(pname) with a name that is no wrap mode or filter."""
    return lambda: GL.glTexParameteri(GL.GL_TEXTURE_2D, getattr(GL, pname), GL.GL_LINE)


def _max_texture_size() -> int:
    return int(GL.glGetIntegerv(GL.GL_MAX_TEXTURE_SIZE))


def _wide_texture() -> None:
    """glTexImage2D of an image one texel wider than the maximum (section 3.8.1)."""
    width = _max_texture_size() + 1
    GL.glTexImage2D(
        GL.GL_TEXTURE_2D, 0, GL.GL_RGBA8, width, 1, 0, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, None
    )


def _wide_image(folder: Path, width: int) -> str:
    path = folder / "wide.png"
    Image.new("RGB", (width, 1), (200, 100, 50)).save(path)
    return str(path)


ROWS = [
    # -------------------------------------------------- clamped to [0, 1]
    Row("fog.color", "glFogfv(GL_FOG_COLOR)", "clamped", [1.8, -0.5, 0.5, 1.0], FOG),
    Row("output.background", "glClearColor", "clamped", [1.5, -0.5, 0.6, 2.0]),
    Row(
        "objects[0].color",
        "glColor, lighting off",
        "clamped",
        [1.8, -0.5, 0.5, 1.0],
        {"objects[0].lighting": False},
    ),
    Row(
        "objects[0].texture.env_color",
        "glTexEnvfv(GL_TEXTURE_ENV_COLOR)",
        "clamped",
        [1.8, -0.5, 0.5, 1.0],
        TEXTURED,
    ),
    # the per-fragment operations (chapter 4): the alpha test's reference, the sphere's
    # alpha 1 is equal to 1.7 clamped and to no other value; the constant blend color
    Row(
        "objects[0].alpha_ref",
        "glAlphaFunc",
        "clamped",
        1.7,
        {"objects[0].alpha_test": True, "objects[0].alpha_func": "equal"},
        other=0.3,
    ),
    Row(
        "objects[0].blend_color",
        "glBlendColor",
        "clamped",
        [1.6, -0.4, 0.7, 2.0],
        {
            "objects[0].blend": True,
            "objects[0].blend_src": "constant_color",
            "objects[0].blend_dst": "one_minus_constant_alpha",
        },
    ),
    # ------------------------------------------ kept as given, clamped after lighting
    Row("lights[0].ambient", "glLightfv(GL_AMBIENT)", "unclamped", [0.6, -0.3, 1.5, 1.0]),
    Row("lights[0].diffuse", "glLightfv(GL_DIFFUSE)", "unclamped", [1.8, -0.5, 0.5, 1.0]),
    Row("lights[0].specular", "glLightfv(GL_SPECULAR)", "unclamped", [2.5, -1.0, 0.5, 1.0]),
    Row(
        "light_model.ambient",
        "glLightModelfv(GL_LIGHT_MODEL_AMBIENT)",
        "unclamped",
        [1.5, -0.5, 0.5, 1.0],
    ),
    Row("materials.m.emission", "glMaterialfv(GL_EMISSION)", "unclamped", [-0.3, 0.2, -0.5, 1.0]),
    Row("materials.m.ambient", "glMaterialfv(GL_AMBIENT)", "unclamped", [1.5, -0.5, 0.5, 1.0]),
    Row("materials.m.diffuse", "glMaterialfv(GL_DIFFUSE)", "unclamped", [1.8, -0.5, 0.5, 1.0]),
    Row("materials.m.specular", "glMaterialfv(GL_SPECULAR)", "unclamped", [2.0, -0.5, 0.5, 1.0]),
    Row(
        "objects[0].color",
        "glColor, color_material on",
        "unclamped",
        [1.8, -0.5, 0.5, 1.0],
        {"objects[0].color_material": "ambient_and_diffuse"},
    ),
    # ------------------------------------------------ any finite value, no range
    Row("lights[0].position", "glLightfv(GL_POSITION)", "any finite", [0.5, 0.5, 2.0, 1.0]),
    Row(
        "lights[0].spot_direction",
        "glLightfv(GL_SPOT_DIRECTION)",
        "any finite",
        [-0.6, -0.3, -4.0],
        SPOT,
    ),
    Row("fog.end", "glFogf(GL_FOG_END), end < start", "any finite", 1.5, {"fog.start": 4.5}),
    Row(
        "objects[0].matrix",
        "glLoadMatrix / glMultMatrix",
        "any finite",
        [[1.5, 0.0, 0.0, 0.0], [0.0, -0.5, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]],
        {"objects[0].normalize": "none"},
    ),
    Row(
        "camera.view",
        "glLoadMatrix (the viewing part of the modelview)",
        "any finite",
        [[0.8, 0.0, 0.0, 0.1], [0.0, 0.8, 0.0, 0.0], [0.0, 0.0, 0.8, -2.6], [0.0, 0.0, 0.0, 1.0]],
    ),
    Row(
        "camera.projection_matrix",
        "glLoadMatrix (GL_PROJECTION)",
        "any finite",
        [
            [2.0, 0.0, 0.2, 0.0],
            [0.0, 2.2, 0.0, 0.0],
            [0.0, 0.0, -1.02, -0.202],
            [0.0, 0.0, -1.0, 0.0],
        ],
    ),
    # user clip planes (section 2.12): any equation, transformed by the inverse modelview
    Row(
        "clip_planes[0].equation",
        "glClipPlane",
        "any finite",
        [0.4, -1.0, 0.3, 0.35],
        {"clip_planes": [{}]},
    ),
    # ------------------------------------------------------- GL errors
    Row(
        "materials.m.shininess",
        "glMaterialf(GL_SHININESS)",
        "GL error",
        129,
        message="audit.toml: materials.m.shininess: expected a number in [0, 128], got 129",
        gl_probe=lambda: GL.glMaterialf(GL.GL_FRONT, GL.GL_SHININESS, 129.0),
        gl_error=0x0501,
    ),
    Row(
        "lights[0].spot_exponent",
        "glLightf(GL_SPOT_EXPONENT)",
        "GL error",
        129,
        message="audit.toml: lights[0].spot_exponent: expected a number in [0, 128], got 129",
        gl_probe=_light("GL_SPOT_EXPONENT", 129.0),
        gl_error=0x0501,
    ),
    Row(
        "lights[0].spot_cutoff",
        "glLightf(GL_SPOT_CUTOFF)",
        "GL error",
        95,
        message="audit.toml: lights[0].spot_cutoff: expected a number in [0, 90] or 180, got 95",
        gl_probe=_light("GL_SPOT_CUTOFF", 95.0),
        gl_error=0x0501,
    ),
    Row(
        "lights[0].linear_attenuation",
        "glLightf(GL_LINEAR_ATTENUATION)",
        "GL error",
        -1,
        message="audit.toml: lights[0].linear_attenuation: expected a number >= 0, got -1",
        gl_probe=_light("GL_LINEAR_ATTENUATION", -1.0),
        gl_error=0x0501,
    ),
    Row(
        "fog.density",
        "glFogf(GL_FOG_DENSITY)",
        "GL error",
        -1,
        FOG,
        message="audit.toml: fog.density: expected a number >= 0, got -1",
        gl_probe=lambda: GL.glFogf(GL.GL_FOG_DENSITY, -1.0),
        gl_error=0x0501,
    ),
    Row(
        "fog.mode",
        "glFogi(GL_FOG_MODE)",
        "GL error",
        "line",
        FOG,
        message='audit.toml: fog.mode: expected one of "linear", "exp", "exp2", got \'line\'',
        gl_probe=lambda: GL.glFogi(GL.GL_FOG_MODE, GL.GL_LINE),
        gl_error=0x0500,
    ),
    Row(
        "camera.ortho",
        "glOrtho, left = right",
        "GL error",
        [1.0, 1.0, -1.0, 1.0],
        ORTHO,
        message="audit.toml: camera.ortho: expected left != right and bottom != top, "
        "got [1.0, 1.0, -1.0, 1.0]",
        gl_probe=lambda: GL.glOrtho(1.0, 1.0, -1.0, 1.0, 0.1, 100.0),
        gl_error=0x0501,
    ),
    Row(
        "camera.far",
        "glOrtho, near = far",
        "GL error",
        1.0,
        {**ORTHO, "camera.near": 1.0},
        message="audit.toml: camera.far: expected a number != near (1), got 1.0",
        gl_probe=lambda: GL.glOrtho(-1.0, 1.0, -1.0, 1.0, 1.0, 1.0),
        gl_error=0x0501,
    ),
    Row(
        "camera.near",
        "glFrustum, near <= 0",
        "GL error",
        0.0,
        message="audit.toml: camera.near: expected a number > 0 for a perspective projection, "
        "got 0.0",
        gl_probe=lambda: GL.glFrustum(-1.0, 1.0, -1.0, 1.0, 0.0, 100.0),
        gl_error=0x0501,
    ),
    Row(
        "output.size",
        "glViewport, negative size",
        "GL error",
        [-1, 32],
        message="audit.toml: output.size[0]: expected an integer >= 1, got -1",
        gl_probe=lambda: GL.glViewport(0, 0, -1, 32),
        gl_error=0x0501,
    ),
    Row(
        "lights",
        "glLight(GL_LIGHT8): a ninth light",
        "GL error",
        [{}] * 9,
        message="audit.toml: lights: expected at most 8 lights (GL_MAX_LIGHTS), got 9",
        gl_probe=lambda: GL.glLightf(GL.GL_LIGHT0 + 8, GL.GL_SPOT_EXPONENT, 1.0),
        gl_error=0x0500,
    ),
    # -------------------------------------- accepted by GL, refused here
    # a seventh clip plane: Mesa's llvmpipe has 8 (GL_MAX_CLIP_PLANES), OpenGL 2.1
    # guarantees 6, the most the format allows
    Row(
        "clip_planes",
        "glClipPlane(GL_CLIP_PLANE6)",
        "refused here",
        [{}] * 7,
        message="audit.toml: clip_planes: expected at most 6 clip planes (GL_MAX_CLIP_PLANES), "
        "got 7",
        gl_probe=lambda: GL.glClipPlane(GL.GL_CLIP_PLANE0 + 6, np.zeros(4)),
    ),
    Row(
        "lights[0].constant_attenuation",
        "glLightf(GL_CONSTANT_ATTENUATION), all three 0, positional",
        "refused here",
        0.0,
        {"lights[0].position": [0.0, 0.0, 2.0, 1.0]},
        message="audit.toml: lights[0].constant_attenuation: expected attenuation factors "
        "that are not all 0 for a positional light (the light would be infinitely bright), "
        "got 0.0",
        gl_probe=_light("GL_CONSTANT_ATTENUATION", 0.0),
    ),
    Row(
        "camera.far",
        "glFrustum, far < near",
        "refused here",
        0.05,
        message="audit.toml: camera.far: expected a number > near (0.1), got 0.05",
        gl_probe=lambda: GL.glFrustum(-1.0, 1.0, -1.0, 1.0, 0.1, 0.05),
    ),
    Row(
        "lights[0].spot_exponent",
        "glLightf(GL_SPOT_EXPONENT), NaN",
        "refused here",
        math.nan,
        message="audit.toml: lights[0].spot_exponent: expected a finite number, got nan",
        gl_probe=_light("GL_SPOT_EXPONENT", math.nan),
    ),
    Row(
        "camera.fovy",
        "gluPerspective (its glFrustum), fovy 180",
        "refused here",
        180.0,
        message="audit.toml: camera.fovy: expected a number in (0, 180), got 180.0",
        gl_probe=lambda: GL.glFrustum(-_T90, _T90, -_T90, _T90, 0.1, 100.0),
    ),
    Row(
        "camera.target",
        "gluLookAt (its glMultMatrix), eye = target",
        "refused here",
        [0.0, 0.0, 3.0],
        message="audit.toml: camera.target: expected a point other than eye, got [0.0, 0.0, 3.0]",
        gl_probe=lambda: GL.glLoadMatrixf(np.full(16, np.nan, np.float32)),
    ),
    Row(
        "camera.view",
        "glLoadMatrix, a singular matrix",
        "refused here",
        [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, -3.0], [0.0, 0.0, 0.0, 1.0]],
        message="audit.toml: camera.view: expected an invertible 4x4 matrix (it is singular)",
        gl_probe=lambda: GL.glLoadMatrixf(np.diag([1.0, 1.0, 0.0, 1.0]).astype(np.float32)),
    ),
    Row(
        "objects[0].texture.env",
        "glTexEnvi(GL_TEXTURE_ENV_MODE)",
        "GL error",
        "multiply",
        TEXTURED,
        message='audit.toml: objects[0].texture.env: expected one of "modulate", "replace", '
        '"decal", "blend", "add", "combine", got \'multiply\'',
        gl_probe=lambda: GL.glTexEnvi(GL.GL_TEXTURE_ENV, GL.GL_TEXTURE_ENV_MODE, GL.GL_LINE),
        gl_error=0x0500,
    ),
    Row(
        "objects[0].texture.wrap",
        "glTexParameteri(GL_TEXTURE_WRAP_S)",
        "GL error",
        "tile",
        TEXTURED,
        message='audit.toml: objects[0].texture.wrap: expected one of "repeat", '
        '"clamp_to_edge", "mirrored_repeat", "clamp", "clamp_to_border", got \'tile\'',
        gl_probe=_tex_parameter("GL_TEXTURE_WRAP_S"),
        gl_error=0x0500,
    ),
    Row(
        "objects[0].texture.filter",
        "glTexParameteri(GL_TEXTURE_MIN_FILTER)",
        "GL error",
        "cubic",
        TEXTURED,
        message='audit.toml: objects[0].texture.filter: expected one of "linear", "nearest", '
        "\"mipmap\", got 'cubic'",
        gl_probe=_tex_parameter("GL_TEXTURE_MIN_FILTER"),
        gl_error=0x0500,
    ),
    Row(
        "objects[0].texture.image",
        "glTexImage2D, wider than GL_MAX_TEXTURE_SIZE",
        "GL error",
        WIDE,
        TEXTURED,
        message="audit.toml: objects[0].texture.image: expected an image of at most {max} x "
        "{max} pixels (this context's GL_MAX_TEXTURE_SIZE), got {value} ({width} x 1)",
        gl_probe=_wide_texture,
        gl_error=0x0501,
        at_render=True,
    ),
    Row(
        "objects[0].line_width",
        "glLineWidth, 0",
        "GL error",
        0.0,
        message="audit.toml: objects[0].line_width: expected a number > 0 and at most 255 "
        "(Mesa's widest line), got 0.0",
        gl_probe=lambda: GL.glLineWidth(0.0),
        gl_error=0x0501,
    ),
    Row(
        "objects[0].point_size",
        "glPointSize, 300",
        "refused here",
        300.0,
        message="audit.toml: objects[0].point_size: expected a number > 0 and at most 254 "
        "(the largest point drawn exactly), got 300.0",
        gl_probe=lambda: GL.glPointSize(300.0),
    ),
    Row(
        "output.samples",
        "glRenderbufferStorageMultisample, more than the maximum",
        "GL error",
        64,
        message="audit.toml: output.samples: expected at most {max} samples "
        "(this context's maximum), got 64",
        gl_probe=lambda: _multisample(64),
        gl_error=0x0502,
        at_render=True,
    ),
]

RENDERED = [r for r in ROWS if r.treatment in ("clamped", "unclamped", "any finite")]
REFUSED = [r for r in ROWS if r.treatment in ("GL error", "refused here")]


def _id(row: Row) -> str:
    return f"{row.key} ({row.gl_call})"


def test_the_table_has_every_kind_of_row():
    kinds = {r.treatment for r in ROWS}
    assert kinds == {"clamped", "unclamped", "any finite", "GL error", "refused here"}


def test_the_documented_table_lists_every_row():
    """docs/SCENE_FORMAT.md has a row for each key tested here, with its treatment."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parent.parent / "docs" / "SCENE_FORMAT.md").read_text()
    table = doc.split("## Values: clamped, unclamped, refused", 1)[1].split("\n## ", 1)[0]
    tested = {row.key.replace("[0]", "[i]").replace(".m.", ".NAME.") for row in ROWS}
    for key in tested:
        assert f"`{key}`" in table, key
    lines = [line for line in table.splitlines() if line.startswith("| `")]
    assert len(lines) >= 20
    for line in lines:  # a test per row: one of the row's keys is tried here
        keys = set(re.findall(r"`([^`]+)`", line.split(" | ")[0]))
        assert keys & tested, line


@pytest.fixture(scope="module")
def reference():
    return ReferenceRenderer()


@pytest.mark.parametrize("row", RENDERED, ids=_id)
def test_rendered_values_match_mesa(renderer, oracle, reference, row):
    scene = parse_scene(scene_data(row, row.value), source=SOURCE)
    ours = renderer.render(scene)
    mesa = oracle.render(scene)
    for f in (figures(ours, mesa), figures(reference.render(scene), mesa)):
        assert f.covered >= 0.3 * f.pixels, f  # measured 0.375 to 0.660 of the frame
        assert f.coverage_diff == 0, f
        assert f.max_lsb <= 1, f
    if row.treatment == "any finite":
        return
    clamped = oracle.render(parse_scene(scene_data(row, _clamp(row.value)), source=SOURCE))
    diff = figures(mesa, clamped).max_lsb
    if row.treatment == "clamped":
        assert diff == 0, f"Mesa does not clamp {row.key}: {diff} LSB"
        # ... and the value matters: the clamped value differs from the default
        other = row.other if row.other is not None else [0.3, 0.3, 0.3, 1.0]
        default = oracle.render(parse_scene(scene_data(row, other)))
        assert figures(clamped, default).max_lsb > 8
    else:
        assert diff > 8, f"Mesa clamps {row.key}: only {diff} LSB apart"


@pytest.mark.parametrize("row", REFUSED, ids=_id)
def test_refused_values(renderer, oracle, row, tmp_path):
    with oracle.current():
        try:
            row.gl_probe()  # type: ignore[misc]
            code = None
        except GLError as e:
            code = int(e.err)
        GL.glGetError()
        over = _max_texture_size() + 1
    assert code == row.gl_error, f"Mesa: {code!r} for {row.gl_call}"
    if row.at_render:  # the maximum is the renderer's context's
        value = _wide_image(tmp_path, over) if row.value is WIDE else row.value
        scene = parse_scene(scene_data(row, value), source=SOURCE)
        with pytest.raises(SceneError) as err:
            renderer.render(scene)
        pattern = (
            re.escape(row.message)
            .replace(re.escape("{max}"), r"(\d+)")
            .replace(re.escape("{value}"), re.escape(repr(value)))
            .replace(re.escape("{width}"), str(over))
        )
        match = re.fullmatch(pattern, str(err.value))
        limit = over if row.value is WIDE else row.value
        assert match and int(match.group(1)) < limit, str(err.value)
        return
    with pytest.raises(SceneError) as err:
        parse_scene(scene_data(row, row.value), source=SOURCE)
    assert str(err.value) == row.message


def test_clamped_colors_in_the_float_target(renderer):
    """The fog and clear colors are clamped when specified, so the float target
    (no 8-bit conversion to clamp them) holds the clamped values: fog of color
    (1.8, -0.5, 0.5) fully covering an object gives exactly (1, 0, 0.5), a
    background of (1.5, -0.5, 0.6, 2) gives (1, 0, 0.6, 1)."""
    data = scene_data(ROWS[0], ROWS[0].value)
    data["fog"] = {"mode": "linear", "start": 0.0, "end": 0.5, "color": [1.8, -0.5, 0.5, 1.0]}
    data["output"]["background"] = [1.5, -0.5, 0.6, 2.0]
    img = renderer.render(parse_scene(data, source=SOURCE), float_color=True)
    covered = img.depth < 1.0
    assert 100 < covered.sum() < covered.size - 100
    fogged = img.float_color[covered][:, :3]
    np.testing.assert_array_equal(fogged, np.tile([1.0, 0.0, 0.5], (fogged.shape[0], 1)))
    clear = img.float_color[~covered]
    want = np.float32([1.0, 0.0, 0.6, 1.0])
    np.testing.assert_array_equal(clear, np.tile(want, (clear.shape[0], 1)))


@pytest.mark.parametrize("filter", ["nearest", "linear"])
def test_texture_images_of_any_size_match_mesa(renderer, oracle, tmp_path, filter):
    """glTexImage2D takes any width and height up to GL_MAX_TEXTURE_SIZE, powers of
    two or not (OpenGL 2.0 dropped the power-of-two rule): a 5 x 3 image draws as
    Mesa draws it, under every texel."""
    rng = np.random.default_rng(5)
    path = tmp_path / "odd.png"
    Image.fromarray(rng.integers(0, 256, (3, 5, 3), dtype=np.uint8)).save(path)
    texture = {"image": str(path), "env": "modulate", "filter": filter}
    data = scene_data(Row("objects[0].texture", "", "", None, TEXTURED), texture)
    scene = parse_scene(data, source=SOURCE)
    ours, mesa = renderer.render(scene), oracle.render(scene)
    f = figures(ours, mesa)
    assert f.coverage_diff == 0 and f.max_lsb <= 1, f
    assert len(np.unique(mesa.color.reshape(-1, 4), axis=0)) > 15  # the texels show
