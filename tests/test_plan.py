"""The planner's identity caches: a scene made from another with
``dataclasses.replace`` is drawn exactly as a fresh renderer draws it, whatever
changed (camera, a light, a material, the default shading), and what did not
change is reused."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc import Renderer
from glsl_fixedfunc.model.scene import Camera, Light, Material, Object, Output, Primitive, Scene
from glsl_fixedfunc.render.plan import Planner


def _scene() -> Scene:
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=2),
                material=Material(diffuse=(0.8, 0.3, 0.2, 1), specular=(0.5, 0.5, 0.5, 1)),
                shading="gouraud",
            ),
        ),
        lights=(
            Light(position=(0.6, 0.6, 0.6, 0.0), diffuse=(0.8, 0.8, 0.8, 1)),
            Light(position=(2.0, 2.0, 2.0, 1.0), diffuse=(0.6, 0.6, 0.6, 1)),
        ),
        camera=Camera(eye=(0.0, 1.0, 2.8), near=0.5, far=10.0),
        output=Output(size=(48, 48)),
    )


def _changes(base: Scene) -> dict[str, Scene]:
    obj = base.objects[0]
    return {
        "camera": replace(base, camera=replace(base.camera, eye=(0.5, 1.0, 2.7))),
        "light": replace(
            base, lights=(base.lights[0], replace(base.lights[1], position=(-2, 1, 2, 1)))
        ),
        "light shape": replace(
            base, lights=(base.lights[0], replace(base.lights[1], spot_cutoff=30.0))
        ),
        "material": replace(
            base, objects=(replace(obj, material=replace(obj.material, shininess=60.0)),)
        ),
        "shading": replace(base, objects=(replace(obj, shading=None),), shading="phong"),
        "matrix": replace(
            base, objects=(replace(obj, matrix=np.diag([1.0, 0.5, 1.0, 1.0]).tolist()),)
        ),
    }


@pytest.mark.parametrize("change", list(_changes(_scene())))
def test_a_changed_scene_draws_as_a_fresh_renderer_draws_it(renderer, change):
    base = _scene()
    renderer.render(base)  # fills the caches with the unchanged scene's parts
    changed = _changes(base)[change]
    got = renderer.render(changed)
    with Renderer() as fresh:
        want = fresh.render(changed)
    assert np.array_equal(got.color, want.color)
    assert np.array_equal(got.depth, want.depth)
    assert not np.array_equal(got.color, renderer.render(base).color)  # it did change


def test_what_did_not_change_is_reused():
    planner = Planner()
    base = _scene()
    first = planner.plan(base)
    again = planner.plan(base)  # the same scene: the same blocks and objects
    assert again.frame is first.frame and again.objects is first.objects
    moved = _changes(base)["camera"]
    plan = planner.plan(moved)
    assert plan is not first
    assert plan.objects[0].blocks["Materials"] is first.objects[0].blocks["Materials"]
    assert plan.objects[0].blocks["Products"] is first.objects[0].blocks["Products"]
    assert plan.frame["LightModel"] is first.frame["LightModel"]
    assert plan.frame["Lights"] != first.frame["Lights"]  # eye-space positions moved
    assert plan.objects[0].blocks["Transform"] != first.objects[0].blocks["Transform"]
    changed = planner.plan(_changes(base)["material"])
    assert changed.objects[0].blocks["Materials"] != first.objects[0].blocks["Materials"]


def test_an_explicit_projection_matrix_is_not_confused_with_the_parameters():
    planner = Planner()
    base = replace(_scene(), camera=Camera())  # the default parameters
    first = planner.plan(base).projection
    m = ((2.0, 0, 0, 0), (0, 2.0, 0, 0), (0, 0, -1.0, -0.2), (0, 0, -1.0, 0))
    explicit = replace(base, camera=Camera(projection_matrix=m))
    assert np.array_equal(planner.plan(explicit).projection, np.array(m))
    assert np.array_equal(planner.plan(base).projection, first)
