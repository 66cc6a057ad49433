"""The printed legacy calls (``export --legacy-calls``) replayed on Mesa's
fixed-function pipeline (glsl_fixedfunc/verify/replay.py) draw the renderer's
image, and the oracle's own drawing of the scene within 1 LSB."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from glsl_fixedfunc import fit
from glsl_fixedfunc.errors import RenderError
from glsl_fixedfunc.export import legacy_calls
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.model.scene import Camera, Light, Material, Object, Output, Primitive, Scene
from glsl_fixedfunc.render.plan import plan_scene
from glsl_fixedfunc.verify import replay
from glsl_fixedfunc.verify.compare import covered_pixels, figures, passes, per_pixel_lsb
from glsl_fixedfunc.verify.replay import ReplayError, parse

SCENES = sorted((Path(__file__).resolve().parent.parent / "scenes").glob("*.toml"))


def _as_gouraud(scene: Scene) -> Scene:
    """Phong objects drawn Gouraud: what the listing prints for them (glShadeModel
    GL_SMOOTH; Phong has no fixed-function equivalent)."""
    objects = tuple(
        replace(o, shading="gouraud") if o.shading_mode(scene.shading) == "phong" else o
        for o in scene.objects
    )
    return replace(scene, objects=objects)


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_every_scenes_listing_replayed_on_mesa(renderer, oracle, path):
    scene = load_scene(path)
    text = legacy_calls(plan_scene(scene))
    replayed = oracle.replay(text, scene)
    # against the renderer: Phong objects as the listing draws them, with Gouraud shading
    phong = any(o.shading_mode(scene.shading) == "phong" for o in scene.objects)
    if phong:
        assert any("Gouraud" in n for n in replayed.notes)
    ours = renderer.render(_as_gouraud(scene) if phong else scene)
    f = figures(ours, replayed)
    assert passes(per_pixel_lsb(ours, replayed), 1, covered=covered_pixels(ours, replayed)), f
    assert f.coverage_diff == 0 and f.max_lsb <= 1, f
    # against the oracle's own drawing: within 1 LSB. Measured: 15 scenes bit for bit;
    # fog_linear, two_sided and textured_crate 1 LSB on 1-9 pixels (model matrices
    # other than the identity: glMultMatrixf forms view x model in float32, the
    # oracle rounds the float64 product once)
    mesa = oracle.render(scene)
    own = figures(mesa, replayed)
    assert own.max_lsb <= 1 and own.coverage_diff == 0, own
    assert (per_pixel_lsb(mesa, replayed) > 0).mean() <= 0.0001, own


def _cameras():
    import numpy as np

    from glsl_fixedfunc.model.transforms import look_at, perspective

    view = look_at((1.0, 2.0, 4.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    return {
        "ortho": Camera(eye=(0.5, 1.0, 4.0), projection="ortho", ortho=(-1.5, 1.5, -1.2, 1.2)),
        "own_matrices": Camera(
            view=np.asarray(view).tolist(),
            projection_matrix=np.asarray(perspective(35.0, 1.0, 0.5, 20.0)).tolist(),
        ),
    }


@pytest.mark.parametrize("name", ["ortho", "own_matrices"])
def test_glortho_and_glloadmatrixf_replayed(renderer, oracle, name):
    """The listing's other camera forms: glOrtho, and glLoadMatrixf of a camera's
    own view and projection matrices."""
    scene = replace(_scene(), camera=_cameras()[name]).with_size(128, 128)
    text = legacy_calls(plan_scene(scene))
    assert ("glOrtho(" in text) == (name == "ortho")
    assert ("glLoadMatrixf(" in text) == (name == "own_matrices")
    replayed = oracle.replay(text, scene)
    f = figures(renderer.render(scene), replayed)
    assert f.coverage_diff == 0 and f.max_lsb <= 1, f
    assert figures(oracle.render(scene), replayed).max_lsb <= 1


def test_a_phong_listing_differs_from_phong_pixels(renderer, oracle):
    """The Gouraud stand-in is real: against the renderer's Phong image the replay
    of shading_modes differs."""
    scene = load_scene(next(p for p in SCENES if p.stem == "shading_modes"))
    replayed = oracle.replay(legacy_calls(plan_scene(scene)), scene)
    assert figures(renderer.render(scene), replayed).max_lsb > 8


def _same_color_scene(mode: str) -> Scene:
    """Two objects with one color and two materials under color tracking: Mesa's
    pending-glMaterial case (verify/legacy.py, flush_material)."""
    sphere = Primitive.make("icosphere", subdivisions=2)

    def obj(x: float, material: Material) -> Object:
        m = ((1, 0, 0, x), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
        return Object(
            primitive=sphere, material=material, color=(0.9, 0.1, 0.1, 1), color_material=mode,
            matrix=m,
        )  # fmt: skip

    objects = (
        obj(-1.2, Material(diffuse=(0.2, 0.9, 0.2, 1))),
        obj(1.2, Material(diffuse=(0.2, 0.2, 0.9, 1), ambient=(0.1, 0.5, 0.1, 1))),
    )
    return Scene(
        objects=objects,
        lights=(Light(position=(1, 1, 1, 0)),),
        camera=fit(objects),
        output=Output(size=(96, 96)),
    )


def test_pending_materials_are_flushed_before_color_tracking(renderer, oracle, monkeypatch):
    scene = _same_color_scene("diffuse")
    text = legacy_calls(plan_scene(scene))
    ours = renderer.render(scene)
    assert figures(ours, oracle.replay(text, scene)).max_lsb <= 1
    # without the flush Mesa 22.3 draws the second sphere with its glMaterial diffuse
    monkeypatch.setattr(replay, "flush_material", lambda: None)
    assert figures(ours, oracle.replay(text, scene)).max_lsb > 100


# ---------------------------------------------------------------- bad listings


def _scene():
    return load_scene(next(p for p in SCENES if p.stem == "gold_sphere"))


def test_a_malformed_statement_names_its_line(oracle):
    text = "glViewport(0, 0, 512, 512);\n// a comment\nglEnable(GL_LIGHTING;\n"
    with pytest.raises(ReplayError) as e:
        oracle.replay(text, _scene())
    assert str(e.value) == (
        "line 3: glEnable(GL_LIGHTING;: malformed statement (expected ')', got ';')"
    )


def test_an_unknown_function_names_its_line(oracle):
    text = "/* two\nlines */ glEnable(GL_LIGHTING); glFrobnicate(1.0f);\n"
    with pytest.raises(ReplayError) as e:
        oracle.replay(text, _scene())
    assert str(e.value) == "line 2: glFrobnicate(1.0f);: unknown function glFrobnicate"


def test_a_gl_error_names_the_line_the_statement_and_the_gl_function(oracle):
    """A call of the right kinds that GL refuses (glShadeModel takes GL_FLAT or
    GL_SMOOTH: OpenGL 2.1 section 2.14.7, GL_INVALID_ENUM otherwise)."""
    text = "glViewport(0, 0, 16, 16);\nglShadeModel(GL_TEXTURE_2D);\n"
    with pytest.raises(RenderError) as e:
        oracle.replay(text, _scene().with_size(16, 16))
    assert str(e.value) == (
        "line 2: glShadeModel(GL_TEXTURE_2D);: the legacy oracle's glShadeModel failed: "
        "GL_INVALID_ENUM"
    )
    # and the oracle draws on: the error is not left behind for the next call
    assert oracle.replay(legacy_calls(plan_scene(_scene())), _scene()).color.any()


def test_wrong_arguments_and_names_are_refused():
    with pytest.raises(ReplayError) as e:
        replay.check(parse("glLightf(GL_LIGHT0, GL_SPOT_CUTOFF);"))
    assert str(e.value) == (
        "line 1: glLightf(GL_LIGHT0, GL_SPOT_CUTOFF);: glLightf takes 3 arguments, got 2"
    )
    with pytest.raises(ReplayError) as e:
        parse("glEnable(GL_LIGHTNING);")
    assert str(e.value) == (
        "line 1: glEnable(GL_LIGHTNING);: malformed statement (unknown GL name GL_LIGHTNING)"
    )
    with pytest.raises(ReplayError) as e:
        parse("glColorPointer(4, GL_FLOAT, 0, colours);")
    assert "unknown name 'colours'" in str(e.value)
    with pytest.raises(ReplayError) as e:
        replay.check(parse("glShadeModel(1.5);"))
    assert (
        str(e.value)
        == "line 1: glShadeModel(1.5);: argument 1 of glShadeModel: expected a GL_ name"
    )


def test_the_grammar():
    st = parse(
        "gluPerspective(45.0, 512.0 / 384.0, 0.1, 100.0); // c\n"
        "glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);\n"
        "glLightfv(GL_LIGHT0, GL_POSITION, (GLfloat[]){0.1f, -2.0f, 1e-3f, 0.0f});"
    )
    assert [s.line for s in st] == [1, 2, 3]
    assert st[0].args[1].value == 512.0 / 384.0
    from OpenGL import GL

    assert st[1].args[0].value == GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT
    assert st[2].args[2].values == (pytest.approx(0.1, rel=1e-7), -2.0, pytest.approx(1e-3), 0.0)
    assert st[2].args[2].values[0] != 0.1  # rounded to float32, as a GLfloat[] is


def test_glu_matrices_from_the_specification():
    """gluPerspective and gluLookAt against closed forms: a 90 degree field of view
    has f = 1; looking from +z at the origin is a translation by -eye."""
    import numpy as np

    p = replay.glu_perspective(90.0, 2.0, 1.0, 3.0)
    assert np.allclose(p, [[0.5, 0, 0, 0], [0, 1, 0, 0], [0, 0, -2, -3], [0, 0, -1, 0]])
    v = replay.glu_look_at(np.array([0, 0, 5.0]), np.zeros(3), np.array([0, 2.0, 0]))
    assert np.allclose(v, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -5], [0, 0, 0, 1]])
    # an up vector not perpendicular to the line of sight: s is normalized
    v = replay.glu_look_at(np.array([0, -3.0, 3.0]), np.zeros(3), np.array([0, 0, 1.0]))
    assert np.allclose(np.linalg.norm(v[:3, :3], axis=1), 1.0)
    assert np.allclose(v @ [0, -3.0, 3.0, 1.0], [0, 0, 0, 1])
