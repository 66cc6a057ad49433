"""User clip planes (OpenGL 2.1 section 2.12, glClipPlane and GL_CLIP_PLANE0..5):
the scene model and the scene file (defaults, every error message), the state
key and the programs (nothing compiled in for objects without planes), the
eye-space equations, and the drawing: against Mesa's fixed-function pipeline
(identical coverage in flat, Gouraud and Phong; at most 1 LSB in flat and
Gouraud, which Mesa draws as GL does), against the float64 reference (at most
1 LSB in every mode), against a closed form, and with the uber-shader. The
feature matrix's rows against Mesa are in test_against_legacy.py."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.encoding import MAX_CLIP_PLANES
from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.loader import parse_scene
from glsl_fixedfunc.model.scene import (
    Camera,
    ClipPlane,
    Light,
    LightModel,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
)
from glsl_fixedfunc.model.transforms import projection_matrix, view_matrix
from glsl_fixedfunc.render.plan import plan_scene
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.shading import std140, uniforms
from glsl_fixedfunc.shading.shader_key import ShaderKey
from glsl_fixedfunc.shading.shaders import assemble
from glsl_fixedfunc.verify.compare import figures
from glsl_fixedfunc.verify.feature_matrix import CLIP_COMBINED, CLIP_PLANES, configurations
from glsl_fixedfunc.verify.reference import ReferenceRenderer

ROOT = Path(__file__).resolve().parent.parent
SPHERE = Primitive.make("icosphere", subdivisions=3)
CLIP_CONFIGS = {
    name: scene for name, scene in configurations() if name in CLIP_PLANES or name in CLIP_COMBINED
}

# --------------------------------------------------------------- the model


def test_defaults_are_gls():
    """Table 6.8: GL_CLIP_PLANEi (0, 0, 0, 0); a scene has none unless given, and an
    object is clipped by every enabled plane unless it chooses."""
    p = ClipPlane()
    assert (p.equation, p.space, p.enabled) == ((0.0, 0.0, 0.0, 0.0), "world", True)
    assert Scene().clip_planes == ()
    assert Object(primitive=SPHERE).clip_planes is None


def test_which_planes_clip_an_object():
    planes = (ClipPlane((1, 0, 0, 0)), ClipPlane((0, 1, 0, 0), enabled=False), ClipPlane())
    objects = (
        Object(primitive=SPHERE),
        Object(primitive=SPHERE, clip_planes=[2, 0, 2]),
        Object(primitive=SPHERE, clip_planes=[1]),
        Object(primitive=SPHERE, clip_planes=[]),
    )
    scene = Scene(objects=objects, clip_planes=planes)
    assert [scene.object_clip_planes(o) for o in objects] == [(0, 2), (0, 2), (), ()]
    assert objects[1].clip_planes == (2, 0, 2)  # kept as given


def _load(data: dict) -> Scene:
    return parse_scene(data, source="s.toml")


def test_the_scene_file_keys():
    scene = _load(
        {
            "clip_planes": [
                {"equation": [1, 0, 0, 0.5]},
                {"equation": [0, -1, 0, 0], "space": "eye", "enabled": False},
            ],
            "objects": [{"primitive": {"kind": "box"}, "clip_planes": [1]}],
        }
    )
    assert scene.clip_planes == (
        ClipPlane((1.0, 0.0, 0.0, 0.5)),
        ClipPlane((0.0, -1.0, 0.0, 0.0), space="eye", enabled=False),
    )
    assert scene.objects[0].clip_planes == (1,)
    assert _load({"clip_planes": []}).clip_planes == ()


BOX = {"primitive": {"kind": "box"}}


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (
            {"clip_planes": [{}] * 7},
            "s.toml: clip_planes: expected at most 6 clip planes (GL_MAX_CLIP_PLANES), got 7",
        ),
        (
            {"clip_planes": {"equation": [1, 0, 0, 0]}},
            "s.toml: clip_planes: expected a list of tables ([[clip_planes]]), got a table",
        ),
        (
            {"clip_planes": [{"equation": [1, 0, 0]}]},
            "s.toml: clip_planes[0].equation: expected a list of 4 numbers, got [1, 0, 0]",
        ),
        (
            {"clip_planes": [{"equation": [1, 0, 0, float("nan")]}]},
            "s.toml: clip_planes[0].equation[3]: expected a finite number, got nan",
        ),
        (
            {"clip_planes": [{"equation": [1e39, 0, 0, 0]}]},
            "s.toml: clip_planes[0].equation[0]: expected a number of magnitude at most "
            "3.4028235e+38 (float32), got 1e+39",
        ),
        (
            {"clip_planes": [{}, {"space": "clip"}]},
            's.toml: clip_planes[1].space: expected one of "world", "eye", got \'clip\'',
        ),
        (
            {"clip_planes": [{"enabled": 1}]},
            "s.toml: clip_planes[0].enabled: expected true or false, got 1",
        ),
        (
            {"clip_planes": [{"equaton": [1, 0, 0, 0]}]},
            "s.toml: clip_planes[0].equaton: unknown key; did you mean 'equation'?",
        ),
        (
            {"clip_plane": []},
            "s.toml: clip_plane: unknown key; did you mean 'clip_planes'?",
        ),
        (
            {"objects": [{**BOX, "clip_planes": [0]}]},
            "s.toml: objects[0].clip_planes[0]: expected no clip plane index: the scene "
            "has no clip planes, got 0",
        ),
        (
            {"clip_planes": [{}, {}], "objects": [BOX, {**BOX, "clip_planes": [1, 2]}]},
            "s.toml: objects[1].clip_planes[1]: expected the index of a plane in "
            "[clip_planes] (0 to 1), got 2",
        ),
        (
            {"clip_planes": [{}], "objects": [{**BOX, "clip_planes": [6]}]},
            "s.toml: objects[0].clip_planes[0]: expected an integer in [0, 5], got 6",
        ),
        (
            {"clip_planes": [{}], "objects": [{**BOX, "clip_planes": 0}]},
            "s.toml: objects[0].clip_planes: expected a list of clip plane indices, got 0",
        ),
    ],
)
def test_error_messages(data, message):
    with pytest.raises(SceneError) as info:
        _load(data)
    assert str(info.value) == message


def test_python_errors_name_the_field():
    with pytest.raises(SceneError, match=r"^clip_planes\[0\]: expected a ClipPlane, got"):
        Scene(clip_planes=[(1, 0, 0, 0)])
    with pytest.raises(SceneError, match=r"^equation: expected a list of 4 numbers"):
        ClipPlane((1, 0))
    with pytest.raises(SceneError, match=r"^objects\[0\]\.clip_planes\[0\]: expected no"):
        Scene(objects=(Object(primitive=SPHERE, clip_planes=(0,)),))


# ------------------------------------------------- the key and the programs


def _scene(*planes: ClipPlane, shading: str = "gouraud", size: int = 96, **obj) -> Scene:
    """A lit sphere, two-sided (its inside shows where a plane cuts it open)."""
    return Scene(
        objects=(
            Object(
                primitive=SPHERE,
                material=Material(diffuse=(0.8, 0.3, 0.2, 1), specular=(0.6,) * 3, shininess=20),
                back_material=Material(diffuse=(0.2, 0.3, 0.9, 1)),
                **obj,
            ),
        ),
        lights=(Light(position=(1, 2, 3, 0)),),
        light_model=LightModel(two_side=True),
        clip_planes=planes,
        camera=Camera(eye=(0.5, 1.0, 3.0)),
        output=Output(size=(size, size)),
        shading=shading,
    )


CUT = ClipPlane((1.0, 0.3, 0.0, 0.2))
EYE_CUT = ClipPlane((0.0, -1.0, 0.2, 0.5), space="eye")


def test_the_key_holds_the_enabled_planes_only():
    scene = _scene(CUT, replace(EYE_CUT, enabled=False), ClipPlane())
    key = ShaderKey.for_object(scene, scene.objects[0])
    assert key.clip_planes == (0, 2)
    # the same program for other equations and spaces: values are uniforms
    other = _scene(EYE_CUT, CUT, CUT, clip_planes=[0, 2])
    assert ShaderKey.for_object(other, other.objects[0]) == key
    none = _scene(CUT, clip_planes=[])
    assert ShaderKey.for_object(none, none.objects[0]) == replace(key, clip_planes=())


def test_nothing_is_compiled_in_without_planes():
    """A program whose object has no plane neither writes nor reads a clip
    distance; with planes 0 and 2 it writes exactly gl_ClipDistance[0] and [2]."""
    plain = ShaderKey(shading="phong")
    vs, fs = assemble(plain)
    assert "#define FOR_EACH_CLIP_PLANE(X) \n" in vs and "#define FOR_EACH_CLIP_PLANE(X) \n" in fs
    from glsl_fixedfunc.export.sources import standalone

    for text in standalone(plain, "glsl330"):
        code = _code(text)
        assert "ClipDistance" not in code and "clip_distance" not in code
    vs, fs = (_code(t) for t in standalone(replace(plain, clip_planes=(0, 2)), "glsl330"))
    assert "gl_ClipDistance[0] = dot(u_clip_plane[0], gl_Position);" in vs
    assert "gl_ClipDistance[2] = dot(u_clip_plane[2], gl_Position);" in vs
    assert "gl_ClipDistance[1]" not in vs and "ClipDistance" not in fs


def _code(text: str) -> str:
    """GLSL without its // comments."""
    return "\n".join(line.split("//")[0] for line in text.splitlines())


def test_the_equations_in_eye_and_clip_space():
    """Section 2.12: p' = p M^-1, M the modelview at glClipPlane: the viewing matrix
    for "world" planes, the identity for "eye" planes. A world-space point on the
    plane is on the eye-space plane after the viewing transform; the block holds
    p' P^-1, whose dot product with clip coordinates is the eye-space distance."""
    scene = _scene(CUT, EYE_CUT)
    view = view_matrix(scene.camera)
    projection = projection_matrix(scene.camera, 96, 96)
    eye = uniforms.eye_plane(CUT, view)
    world_point = np.array([-0.2, 0.0, 5.0, 1.0])  # 1 * -0.2 + 0.3 * 0 + 0.2 = 0
    assert abs(float(eye @ (view @ world_point))) < 1e-12
    inside = view @ np.array([1.0, 0.0, 0.0, 1.0])
    assert float(eye @ inside) == pytest.approx(1.2, abs=1e-12)
    assert uniforms.eye_plane(EYE_CUT, view).tolist() == [0.0, -1.0, 0.2, 0.5]
    block = uniforms.clip_planes_block(scene, view, projection)
    data = np.frombuffer(block, np.float32).reshape(-1, 4).astype(np.float64)
    assert data.shape == (MAX_CLIP_PLANES, 4)
    assert float(data[0] @ (projection @ inside)) == pytest.approx(1.2, rel=1e-6)
    eye_point = np.array([0.3, -0.4, -2.0, 1.0])
    assert float(data[1] @ (projection @ eye_point)) == pytest.approx(0.5, rel=1e-6)
    assert not data[2:].any()
    assert uniforms.clip_planes_block(Scene(), view, projection) == bytes(std140.CLIP_PLANES.size)


# --------------------------------------------------------------- drawing


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("name", list(CLIP_CONFIGS))
def test_feature_matrix_rows_against_mesa_and_the_reference(renderer, oracle, name, shading):
    """Mesa clips by the same planes: the same pixels in every mode, and in flat and
    Gouraud (which Mesa draws as GL does) at most 1 LSB; the float64 reference,
    which clips the triangles itself, at most 1 LSB in every mode but MSAA (it
    samples once per pixel)."""
    scene = CLIP_CONFIGS[name].with_shading(shading)
    ours = renderer.render(scene)
    mesa = figures(ours, oracle.render(scene))
    assert mesa.coverage_diff == 0, mesa
    assert mesa.covered / mesa.pixels >= 0.25, mesa
    if shading != "phong":
        assert mesa.max_lsb <= 1, mesa
    if not scene.output.samples:
        ref = figures(ours, ReferenceRenderer().render(scene))
        assert ref.coverage_diff == 0 and ref.max_lsb <= 1, ref


def test_the_planes_clip_what_they_should(renderer):
    """A closed form: an orthographic camera looking down -z at a unit quad, the
    eye-space plane x_e >= 0.25 (0.25 of the way from the frame's middle to its
    right edge): exactly the columns whose centers have x_e >= 0.25 are drawn."""
    n = 64
    scene = Scene(
        objects=(Object(primitive=Primitive.make("plane", size=4.0), lighting=False),),
        clip_planes=(ClipPlane((1.0, 0.0, 0.0, -0.25), space="eye"),),
        camera=Camera(eye=(0, 0, 2), target=(0, 0, 0), projection="ortho", ortho=(-1, 1, -1, 1)),
        output=Output(size=(n, n)),
    )
    img = renderer.render(scene)
    x_e = -1.0 + (np.arange(n) + 0.5) * 2.0 / n
    want = np.broadcast_to(x_e >= 0.25, (n, n))
    assert ((img.depth < 1.0) == want).all()
    assert (img.color[want] == 255).all() and (img.color[~want][:, :3] == 0).all()


def test_planes_move_with_the_camera_or_the_world(renderer, oracle):
    """The same plane in world and in eye space draws differently once the camera
    is not at the origin looking down -z, each as Mesa draws it."""
    world, eye = _scene(CUT), _scene(replace(CUT, space="eye"))
    a, b = renderer.render(world), renderer.render(eye)
    assert ((a.depth < 1) != (b.depth < 1)).sum() > 100
    for scene, img in ((world, a), (eye, b)):
        f = figures(img, oracle.render(scene))
        assert f.coverage_diff == 0 and f.max_lsb <= 1, f


def test_nothing_carries_over_to_the_next_object_or_frame(renderer):
    """GL_CLIP_DISTANCEi are on for the objects that use them only: an object after a
    clipped one, and the next frame, are drawn whole."""
    whole = renderer.render(_scene())
    clipped = _scene(CUT, clip_planes=(0,))
    two = replace(
        clipped, objects=(clipped.objects[0], replace(clipped.objects[0], clip_planes=()))
    )
    assert np.array_equal(renderer.render(two).color, whole.color)
    assert not np.array_equal(renderer.render(clipped).color, whole.color)
    assert np.array_equal(renderer.render(_scene()).color, whole.color)


def test_all_six_planes_and_the_uber_shader(renderer):
    """Six planes at once; the uber-shader (every plane's distance written, GL state
    choosing which clip) draws the same pixels as the specialized programs."""
    box = tuple(
        ClipPlane(e)
        for e in (
            (1, 0, 0, 0.7),
            (-1, 0, 0, 0.6),
            (0, 1, 0, 0.5),
            (0, -1, 0, 0.8),
            (0, 0, 1, 0.9),
            (0.2, 0.1, -1, 0.4),
        )
    )
    with Renderer(uber=True) as uber:
        for shading in ("flat", "gouraud", "phong"):
            scene = _scene(*box, shading=shading)
            ours = renderer.render(scene)
            f = figures(ours, uber.render(scene))
            assert f.coverage_diff == 0 and f.max_lsb <= 1, f
            only = _scene(*box, shading=shading, clip_planes=(1, 4))
            assert uber.render(only).depth.tolist() == renderer.render(only).depth.tolist()
    keys = {op.key for op in plan_scene(_scene(*box), uber=True).objects}
    assert [k.clip_planes for k in keys] == [tuple(range(MAX_CLIP_PLANES))]


# ------------------------------------------------------------- the export


EXPORT_ROWS = ("clip planes per object", "clip planes, six", "clip plane + two-sided")


@pytest.mark.parametrize("target", ["glsl330", "es300"])
@pytest.mark.parametrize("name", EXPORT_ROWS)
def test_the_exported_files_draw_the_renderers_pixels(renderer, oracle, tmp_path, name, target):
    """GLSL 3.30 clips by gl_ClipDistance with GL_CLIP_DISTANCEi enabled as
    uniforms.json lists them: the renderer's pixels. GLSL ES 3.00 has no clip
    distances; the variant tests the interpolated distance per fragment and
    enables nothing. Measured at 96x96: the same pixels as the renderer and as
    Mesa (at 512x512 up to 4 pixels on the clipped edges flip, docs/EXPORT.md)."""
    from glsl_fixedfunc.export import export_scene
    from glsl_fixedfunc.verify.exported import draw_export

    scene = CLIP_CONFIGS[name].with_shading("gouraud")
    export_scene(scene, target, tmp_path)
    doc = json.loads((tmp_path / "uniforms.json").read_text())
    plan = plan_scene(scene)
    for op, obj in zip(plan.objects, doc["objects"]):
        entry = obj["clip_planes"]
        assert entry["planes"] == list(op.clip_planes)
        if target == "glsl330":
            assert entry["enable"] == [f"CLIP_DISTANCE{i}" for i in op.clip_planes]
            assert entry["gl_enums"] == {f"CLIP_DISTANCE{i}": 0x3000 + i for i in op.clip_planes}
        else:
            assert entry["enable"] == [] and "discard" in entry["in"]
        clip_block = next(b for b in obj["blocks"] if b["name"] == "ClipPlanes")
        assert clip_block["binding"] == std140.BINDING["ClipPlanes"]
    for f in list(tmp_path.glob("*.vert")) + list(tmp_path.glob("*.frag")):
        code = _code(f.read_text())
        assert ("gl_ClipDistance" in code) == (target == "glsl330" and f.suffix == ".vert"), f
        assert ("v_clip_distance" in code) == (target == "es300"), f
    ours = renderer.render(scene).color.astype(int)
    theirs = draw_export(tmp_path).astype(int)
    assert np.abs(ours - theirs).max() == 0
    assert np.abs(oracle.render(scene).color.astype(int) - theirs).max() <= 1


def test_the_export_without_planes_enables_nothing(tmp_path):
    from glsl_fixedfunc.export import export_scene

    export_scene(_scene(), "glsl330", tmp_path)
    doc = json.loads((tmp_path / "uniforms.json").read_text())
    assert "clip_planes" not in doc["objects"][0]
    block = next(b for b in doc["objects"][0]["blocks"] if b["name"] == "ClipPlanes")
    assert set(block["std140"]) == {"0"}


def test_fixed_function_enables_the_clip_distances(renderer, own_context, app_draw):
    """FixedFunction.bind enables GL_CLIP_DISTANCEi for the object's planes and
    disables the others: an application's draws give the renderer's pixels, and
    an object without planes after a clipped one is drawn whole."""
    from glsl_fixedfunc.render.fixed_function import FixedFunction

    with own_context:
        ff = FixedFunction(own_context)
        try:
            for name in ("clip planes per object", "clip planes, six"):
                scene = CLIP_CONFIGS[name]
                theirs = app_draw(own_context, ff, scene)
                assert np.array_equal(theirs, renderer.render(scene).color), name
                assert ff.clip_planes(scene, 0) == scene.object_clip_planes(scene.objects[0])
            whole = _scene()
            theirs = app_draw(own_context, ff, whole)
            assert np.array_equal(theirs, renderer.render(whole).color)
        finally:
            ff.release()


# --------------------------------------------------- the legacy calls, replayed


def test_the_listing_sets_the_planes_under_the_modelview_gl_needs():
    from glsl_fixedfunc.export import legacy_calls

    scene = _scene(CUT, EYE_CUT, clip_planes=(1,))
    text = legacy_calls(plan_scene(scene))
    lines = [line.split("//")[0].strip() for line in text.splitlines()]
    world = lines.index("glClipPlane(GL_CLIP_PLANE0, (GLdouble[]){1.0, 0.3, 0.0, 0.2});")
    eye = lines.index("glClipPlane(GL_CLIP_PLANE1, (GLdouble[]){0.0, -1.0, 0.2, 0.5});")
    assert lines.index("gluLookAt(0.5, 1.0, 3.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);") < world
    assert lines[eye - 1] == "glPushMatrix(); glLoadIdentity();" and lines[eye + 1] == (
        "glPopMatrix();"
    )
    assert "glDisable(GL_CLIP_PLANE0);" in lines and "glEnable(GL_CLIP_PLANE1);" in lines
    assert "CLIP_PLANE" not in legacy_calls(plan_scene(_scene()))


@pytest.mark.parametrize("name", ["clip planes per object", "clip plane, eye space"])
def test_the_listing_replayed_on_mesa(renderer, oracle, name):
    """The printed glClipPlane and glEnable(GL_CLIP_PLANEi) replayed on Mesa: the
    renderer's pixels within 1 LSB, and the same with the planes named
    GL_CLIP_DISTANCEi, as a trace may name them (the same values)."""
    from glsl_fixedfunc.export import legacy_calls

    scene = CLIP_CONFIGS[name].with_shading("gouraud")
    text = legacy_calls(plan_scene(scene))
    ours = renderer.render(scene)
    for listing in (text, text.replace("GL_CLIP_PLANE", "GL_CLIP_DISTANCE")):
        f = figures(ours, oracle.replay(listing, scene))
        assert f.coverage_diff == 0 and f.max_lsb <= 1, f
    unclipped = oracle.replay(
        text.replace("glEnable(GL_CLIP_PLANE", "glDisable(GL_CLIP_PLANE"), scene
    )
    assert figures(ours, unclipped).coverage_diff > 100


def test_the_replay_refuses_a_float_plane():
    from glsl_fixedfunc.verify.replay import ReplayError, check, parse

    with pytest.raises(ReplayError, match=r"line 1: glClipPlane\(GL_CLIP_PLANE0, "):
        check(parse("glClipPlane(GL_CLIP_PLANE0, (GLfloat[]){1.0f, 0.0f, 0.0f, 0.0f});"))
    check(parse("glClipPlane(GL_CLIP_PLANE0, (GLdouble[]){1.0, 0.0, -0.5, 2.0});"))


def test_the_export_readme_says_what_to_enable():
    from glsl_fixedfunc.export import export_files

    scene = CLIP_CONFIGS["clip planes per object"]
    native = export_files(scene, "glsl330")["README.md"].decode()
    assert "- object 0: `GL_CLIP_DISTANCE0`\n- object 1: `GL_CLIP_DISTANCE1`\n" in native
    for target in ("es300", "webgl2"):
        text = export_files(scene, target)["README.md"].decode()
        assert "nothing is enabled" in text and "GL_CLIP_DISTANCE" not in text
    assert "## User clip planes" not in export_files(_scene(), "glsl330")["README.md"].decode()


def test_the_analytic_renderer_clips_its_exact_surfaces(renderer):
    """The ray-cast exact surfaces drop the hits outside the planes and show what
    lies behind them (the sphere's inside): against the renderer's tessellated
    sphere in Phong shading, measured at 160x120 on clip_planes.toml: 1 pixel of
    coverage and 0.16 % of the covered pixels more than 2 LSB apart (the
    tessellation); the same surfaces unclipped differ in 718 pixels."""
    from glsl_fixedfunc.model.loader import load_scene
    from glsl_fixedfunc.verify.analytic import AnalyticRenderer

    scene = load_scene(ROOT / "scenes" / "clip_planes.toml").with_size(160, 120)
    ours = renderer.render(scene)
    f = figures(ours, AnalyticRenderer().render(scene))
    assert f.coverage_diff <= 4 and f.share_over_2 <= 0.005, f
    unclipped = replace(
        scene, clip_planes=(), objects=tuple(replace(o, clip_planes=None) for o in scene.objects)
    )
    assert figures(ours, AnalyticRenderer().render(unclipped)).coverage_diff > 500
