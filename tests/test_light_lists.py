"""An object's `lights` list selects among the enabled lights (docs/SCENE_FORMAT.md):
a listed light whose `enabled` is false stays off; an unlisted enabled light does
not light the object; no list means every enabled light."""

from __future__ import annotations

from dataclasses import replace

import pytest

from glsl_fixedfunc.model.scene import Light, Material, Object, Output, Primitive, Scene
from glsl_fixedfunc.verify.compare import figures

WHITE_KEY = Light(position=(0.3, 0.4, 1.0, 0.0))
RED_FILL = Light(
    position=(-0.6, -0.2, 1.0, 0.0), diffuse=(1.0, 0.0, 0.0, 1.0), specular=(1.0, 0.2, 0.2, 1.0)
)
MATERIAL = Material(diffuse=(0.6, 0.6, 0.6, 1.0), specular=(0.5, 0.5, 0.5, 1.0), shininess=12.0)
SPHERE = Object(primitive=Primitive.make("icosphere", subdivisions=2), material=MATERIAL)


def _scene(lights: tuple[Light, ...], listed: tuple[int, ...] | None) -> Scene:
    return Scene(
        objects=(replace(SPHERE, lights=listed),), lights=lights, output=Output(size=(40, 40))
    )


def test_object_lights_selects_among_the_enabled():
    off = replace(RED_FILL, enabled=False)
    lights = (WHITE_KEY, off, RED_FILL)
    scene = _scene(lights, None)
    obj = scene.objects[0]
    assert scene.object_lights(obj) == (0, 2)
    assert scene.object_lights(replace(obj, lights=(1, 0))) == (0,)
    assert scene.object_lights(replace(obj, lights=(2, 2, 1))) == (2,)
    assert scene.object_lights(replace(obj, lights=(1,))) == ()
    assert scene.object_lights(replace(obj, lights=())) == ()


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_a_listed_disabled_light_stays_off(renderer, oracle, shading):
    """Ours with lights = [0, 1] and light 1 disabled equals Mesa drawing light 0
    alone (a scene without light 1); the same light enabled changes the image."""
    listed_off = _scene((WHITE_KEY, replace(RED_FILL, enabled=False)), (0, 1))
    listed_on = _scene((WHITE_KEY, RED_FILL), (0, 1))
    alone = _scene((WHITE_KEY,), None)
    fixed = "gouraud" if shading == "phong" else shading
    ours = renderer.render(listed_off.with_shading(shading))
    if shading == "phong":
        assert figures(ours, renderer.render(alone.with_shading("phong"))).max_lsb == 0
    else:
        f = figures(ours, oracle.render(alone.with_shading(fixed)))
        assert f.covered >= 0.55 * f.pixels, f  # measured 0.5625
        assert f.max_lsb <= 1 and f.coverage_diff == 0, f
    lit = renderer.render(listed_on.with_shading(shading))
    assert figures(ours, lit).max_lsb > 32  # light 1 would be visible if it were on


def test_an_unlisted_enabled_light_does_not_light_the_object(renderer, oracle):
    only_key = _scene((WHITE_KEY, RED_FILL), (0,))
    alone = _scene((WHITE_KEY,), None)
    f = figures(renderer.render(only_key), oracle.render(alone))
    assert f.covered >= 0.55 * f.pixels, f  # measured 0.5625
    assert f.max_lsb <= 1 and f.coverage_diff == 0, f
    both = renderer.render(_scene((WHITE_KEY, RED_FILL), None))
    assert figures(renderer.render(only_key), both).max_lsb > 32


def test_the_loader_keeps_the_list_and_the_flag(tmp_path):
    from glsl_fixedfunc.model.loader import load_scene

    path = tmp_path / "lists.toml"
    path.write_text(
        "format = 1\n"
        "[[lights]]\n"
        "[[lights]]\nenabled = false\ndiffuse = [1, 0, 0]\n"
        "[[objects]]\nprimitive = { kind = 'icosphere' }\nlights = [0, 1]\n"
    )
    scene = load_scene(path)
    assert scene.objects[0].lights == (0, 1)
    assert scene.lights[1].enabled is False
    assert scene.object_lights(scene.objects[0]) == (0,)
