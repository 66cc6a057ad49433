"""FixedFunction in a moderngl context of the application's own: the same pixels
as Renderer.render, with the application's framebuffer and vertex arrays."""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np
import pytest

from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.render.fixed_function import FixedFunction
from glsl_fixedfunc.shading import std140

ROOT = Path(__file__).resolve().parent.parent
SCENES = sorted((ROOT / "scenes").glob("*.toml"))
TEXTURED = [p for p in SCENES if any(o.texture is not None for o in load_scene(p).objects)]


def test_fixed_function_in_an_own_context_gives_the_renderers_pixels(
    renderer, own_context, app_draw
):
    with own_context:
        ff = FixedFunction(own_context)
    for path in SCENES:
        scene = load_scene(path)
        ours = renderer.render(scene).color
        with own_context:  # the application's context is current while it draws
            theirs = app_draw(own_context, ff, scene)
        assert np.array_equal(ours, theirs), path.stem
    with own_context:
        ff.release()


def test_bind_puts_every_block_at_its_binding(own_context):
    scene = load_scene(ROOT / "scenes" / "spot.toml")
    with own_context:
        ff = FixedFunction(own_context)
        prog = ff.program(scene, 0)
        assert {name: prog[name].binding for name in std140.BINDING if name in prog} == {
            name: b for name, b in std140.BINDING.items() if name in prog
        }
        assert "Lights" in prog and "Transform" in prog
        ff.bind(scene, scene.objects[0])
        assert ff._buffers["Lights"].read() == ff.plan(scene).frame["Lights"]
        assert ff.program(scene, scene.objects[0]) is prog  # one program per variant
        with pytest.raises(ValueError, match="not in the scene"):
            ff.program(scene, load_scene(ROOT / "scenes" / "two_sided.toml").objects[0])
        ff.release()


def test_textured_scenes_are_among_those_compared():
    assert {p.stem for p in TEXTURED} >= {"textured_crate", "separate_specular_texture"}


def test_texture_is_bound_to_unit_0_with_the_objects_wrap_and_filter(own_context):
    scene = load_scene(ROOT / "scenes" / "textured_crate.toml")
    i = next(i for i, o in enumerate(scene.objects) if o.texture is not None)
    tex_state = scene.objects[i].texture
    with own_context:
        ff = FixedFunction(own_context)
        assert "in_uv" in ff.vertex_format(scene, i)
        ff.bind(scene, i)
        tex = ff.texture(scene, i)
        assert tex is not None
        image = ff.object_plan(scene, i).textures[0]
        assert (tex.width, tex.height) == (image.width, image.height)
        assert tex.read() == image.images[0].tobytes()  # rows bottom first, RGBA8
        assert ff.program(scene, i)["u_texture0"].value == 0
        want_min = {"nearest": moderngl.NEAREST, "linear": moderngl.LINEAR}.get(
            tex_state.filter, moderngl.LINEAR_MIPMAP_LINEAR
        )
        assert tex.filter[0] == want_min
        untextured = load_scene(ROOT / "scenes" / "spot.toml")
        assert ff.texture(untextured, 0) is None
        ff.release()


def test_wrap_modes_match_the_renderer(renderer, own_context, app_draw):
    """GL_MIRRORED_REPEAT and GL_CLAMP_TO_EDGE (set with glTexParameteri in the
    application's context) give the renderer's pixels, which differ from repeat's."""
    import dataclasses

    scene = load_scene(ROOT / "scenes" / "textured_crate.toml")
    repeat = renderer.render(scene).color
    with own_context:
        ff = FixedFunction(own_context)
    for wrap in ("mirrored_repeat", "clamp_to_edge", "repeat"):
        objects = tuple(
            o
            if o.texture is None
            else dataclasses.replace(o, texture=dataclasses.replace(o.texture, wrap=wrap))
            for o in scene.objects
        )
        wrapped = dataclasses.replace(scene, objects=objects)
        ours = renderer.render(wrapped).color
        with own_context:
            theirs = app_draw(own_context, ff, wrapped)
        assert np.array_equal(ours, theirs), wrap
        assert np.array_equal(ours, repeat) == (wrap == "repeat"), wrap
    with own_context:
        ff.release()


def test_programs_are_kept_in_a_bounded_cache(own_context, monkeypatch):
    """FixedFunction keeps at most MAX_PROGRAMS compiled variants, as the Renderer
    does; the least recently used is released and compiled anew when asked for."""
    from glsl_fixedfunc.render import binder

    monkeypatch.setattr(binder, "MAX_PROGRAMS", 2)
    with own_context:  # the application's context current for FixedFunction's calls
        ff = FixedFunction(own_context)
        scenes = [load_scene(p) for p in SCENES]
        programs, keys = [], []
        for scene in scenes:
            key = ff.object_plan(scene, 0).key
            if key not in keys:
                keys.append(key)
                programs.append(ff.program(scene, 0))
            if len(keys) == 3:
                break
        assert len(keys) == 3
        assert type(programs[0].mglo).__name__ == "InvalidObject"  # released
        assert type(programs[2].mglo).__name__ != "InvalidObject"
        first = next(s for s in scenes if ff.object_plan(s, 0).key == keys[0])
        again = ff.program(first, 0)
        assert again is not programs[0] and type(again.mglo).__name__ != "InvalidObject"
        ff.release()


def test_every_texture_unit_configuration_draws_as_the_renderer(renderer, own_context, app_draw):
    """Several texture units, GL_COMBINE, base formats, texgen, the texture matrix
    and cube maps through FixedFunction in the application's own context: the
    renderer's pixels exactly (the same programs, blocks and texture parameters),
    for every texture-unit configuration of the feature matrix in one shading."""
    from glsl_fixedfunc.verify.feature_matrix import TEXTURE_UNITS, base_scene

    base = base_scene(48)
    with own_context:
        ff = FixedFunction(own_context)
    try:
        for name, make in TEXTURE_UNITS.items():
            scene = make(base).with_shading("gouraud")
            ours = renderer.render(scene).color
            with own_context:
                theirs = app_draw(own_context, ff, scene)
            assert np.array_equal(ours, theirs), name
        with own_context:
            units = [o for o in range(len(scene.objects)) if scene.objects[o].textures]
            bound = ff.textures(scene, units[0])
            assert len(bound) == len(scene.objects[units[0]].textures)
    finally:
        with own_context:
            ff.release()
