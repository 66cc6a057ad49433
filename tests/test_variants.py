"""The state key: only shape goes in it, values stay in uniforms; programs are
cached by key; disabled lights and unused features are compiled out."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from glsl_fixedfunc.model.scene import Fog, Light, LightModel, Material, Object, Primitive, Scene
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.shading.shader_key import LightShape, ShaderKey
from glsl_fixedfunc.shading.shaders import assemble

SPHERE = Primitive.make("icosphere", subdivisions=1)


def scene(**kw) -> Scene:
    base = dict(objects=(Object(primitive=SPHERE),), lights=(Light(),))
    base.update(kw)
    s = Scene(**base)
    return s.with_size(32, 32)


def test_values_do_not_change_the_key():
    a = scene()
    b = scene(
        objects=(Object(primitive=SPHERE, material=Material(diffuse=(1, 0, 0, 1), shininess=90)),),
        lights=(Light(position=(3, 2, 1, 0), diffuse=(0.2, 0.3, 0.4, 1)),),
        light_model=LightModel(ambient=(0.5, 0.5, 0.5, 1)),
    )
    assert ShaderKey.for_object(a, a.objects[0]) == ShaderKey.for_object(b, b.objects[0])


def test_shape_changes_the_key():
    base = ShaderKey.for_object(scene(), scene().objects[0])
    variants = [
        scene(lights=(Light(position=(0, 0, 1, 1)),)),  # positional
        scene(lights=(Light(spot_cutoff=45),)),  # spot
        scene(lights=(Light(position=(0, 0, 1, 1), linear_attenuation=1),)),  # attenuated
        scene(lights=(Light(), Light())),  # a second light
        scene(light_model=LightModel(two_side=True)),
        scene(light_model=LightModel(local_viewer=True)),
        scene(light_model=LightModel(color_control="separate_specular_color")),
        scene(fog=Fog(mode="linear")),
        scene(objects=(Object(primitive=SPHERE, normalize="rescale"),)),
        scene(objects=(Object(primitive=SPHERE, shading="phong"),)),
    ]
    keys = {ShaderKey.for_object(s, s.objects[0]) for s in variants}
    assert base not in keys and len(keys) == len(variants)


def test_color_material_is_a_value_not_a_shape():
    """The current color is one value per object: the materials in force are
    formed on the CPU, so glColorMaterial needs no variant of its own."""
    plain = scene(objects=(Object(primitive=SPHERE, material=Material(specular=(1, 1, 1, 1))),))
    cm = scene(
        objects=(
            Object(
                primitive=SPHERE,
                material=Material(specular=(1, 1, 1, 1)),
                color=(1, 0, 0, 1),
                color_material="diffuse",
            ),
        )
    )
    assert ShaderKey.for_object(plain, plain.objects[0]) == ShaderKey.for_object(cm, cm.objects[0])


def test_attenuation_of_a_directional_light_is_not_compiled_in():
    s = scene(lights=(Light(position=(0, 0, 1, 0), linear_attenuation=2.0),))
    key = ShaderKey.for_object(s, s.objects[0])
    assert key.lights == (
        LightShape(0, positional=False, spot=False, attenuated=False, specular=False),
    )


def test_disabled_and_unselected_lights_are_compiled_out():
    lights = tuple(Light(position=(i, 1, 1, 0)) for i in range(8))
    lights = lights[:3] + (replace(lights[3], enabled=False),) + lights[4:]
    obj = Object(primitive=SPHERE, lights=(1, 3, 5))
    s = scene(lights=lights, objects=(obj,))
    key = ShaderKey.for_object(s, obj)
    assert [l.index for l in key.lights] == [1, 5]
    vs, _ = assemble(key)
    define = next(line for line in vs.splitlines() if line.startswith("#define FOR_EACH_LIGHT"))
    assert "X(1," in define and "X(5," in define and "X(3," not in define
    assert "X(0," not in define


def test_unused_features_are_folded_constants(renderer):
    """A specialized program states every feature it does not use as a constant
    false (or mode none), so the compiler drops that code; an unlit program
    even drops the normal attribute."""
    key = ShaderKey(shading="gouraud", lights=(LightShape(0, False, False, False),))
    for stage in assemble(key):
        for flag in ("HAS_TWO_SIDE", "HAS_LOCAL_VIEWER", "HAS_SEPARATE_SPECULAR"):
            assert f"#define {flag} false" in stage
        assert "#define FOG_MODE 0" in stage and "#define FOG_NONE 0" in stage
        assert "#define UBER" not in stage
    assert "in_normal" in renderer.program(key)
    assert "in_normal" not in renderer.program(ShaderKey(shading="gouraud", lighting=False))


def test_unlit_objects_share_one_program_whatever_their_shading():
    a = scene(objects=(Object(primitive=SPHERE, lighting=False, shading="flat"),))
    b = scene(objects=(Object(primitive=SPHERE, lighting=False, shading="phong"),))
    assert ShaderKey.for_object(a, a.objects[0]) == ShaderKey.for_object(b, b.objects[0])


def test_programs_are_cached_by_key():
    with Renderer() as r:
        a = r.render(scene())
        assert r.compile_count == 1
        # different values: same program, different picture
        b = r.render(scene(lights=(Light(diffuse=(1, 0, 0, 1)),)))
        assert r.compile_count == 1
        assert not np.array_equal(a.color, b.color)
        r.render(scene(lights=(Light(spot_cutoff=30),)))
        assert r.compile_count == 2
        r.render(scene())
        assert r.compile_count == 2
        assert len(r.programs) == 2


def test_uber_shader_draws_the_same_images():
    """The uber-shader (every feature a runtime branch) and the specialized
    programs agree on every configuration of the feature matrix, in every mode."""
    from glsl_fixedfunc.render.plan import plan_scene
    from glsl_fixedfunc.verify.compare import figures
    from glsl_fixedfunc.verify.feature_matrix import configurations

    inputs = set()  # (color per vertex, textured) of every object drawn
    with Renderer() as special, Renderer(uber=True) as uber:
        for name, s in configurations(48):
            for o, op in zip(s.objects, plan_scene(s).objects):
                if op.key.textures and not op.key.uber_textures:
                    continue  # more than unit 0's combiner: drawn with its own program
                colored = op.mesh.colors is not None
                discards = o.alpha_test and o.alpha_func != "always"
                clipped = bool(s.object_clip_planes(o))
                # each pass's program: whether it places points, tests edge flags
                drawn = {(k.points, k.edge_flags) for _, k in op.draws} or {(False, False)}
                for points, edges in drawn:
                    inputs.add((colored, o.texture is not None, discards, clipped, points, edges))
            for shading in ("flat", "gouraud", "phong"):
                sc = s.with_shading(shading)
                f = figures(special.render(sc), uber.render(sc))
                # measured: 0.257 of the frame covered (cull front) to 0.83
                assert f.covered >= 0.25 * f.pixels, (name, shading, f)
                assert f.max_lsb <= 1 and f.coverage_diff == 0, (name, shading, f)
        # one per shading mode and vertex input (a color per vertex or not,
        # texture coordinates or not), whether it may discard (an alpha test),
        # whether it writes clip distances, places points or tests edge flags
        # (points, lines and polygon modes: a program per pass); the texture environment, the alpha
        # function and which clip planes are on are switches (GL state for those)
        # (texture units beyond the uber-shader's one unit with its switchable
        # combiner, texgen or a texture matrix are drawn by specialized programs)
        assert len([k for k in uber.programs if k.uber]) == 3 * len(inputs)
        assert len(special.programs) > 40


def test_a_changed_mesh_file_is_drawn_anew(tmp_path):
    import os

    path = tmp_path / "tri.obj"
    path.write_text("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")
    s = Scene(objects=(Object(mesh=str(path)),), lights=(Light(),)).with_size(32, 32)
    with Renderer() as r:
        first = r.render(s).depth < 1.0
        path.write_text("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n")
        os.utime(path, ns=(1, 1))  # a different mtime even on a coarse clock
        second = r.render(s).depth < 1.0
    assert first.sum() > 0 and second.sum() > 0
    assert not np.array_equal(first, second)


def test_lights_without_specular_leave_the_specular_term_out():
    black = Light(position=(0, 0, 1, 0), specular=(0, 0, 0, 1))
    shiny = Material(specular=(1, 1, 1, 1), shininess=20)
    white = Light(specular=(1, 1, 1, 1))
    s = scene(lights=(black, white), objects=(Object(primitive=SPHERE, material=shiny),))
    assert [l.specular for l in ShaderKey.for_object(s, s.objects[0]).lights] == [False, True]
    # a material without specular on every face it shows: no light needs the term
    dull = scene(lights=(Light(),), objects=(Object(primitive=SPHERE),))
    assert not ShaderKey.for_object(dull, dull.objects[0]).lights[0].specular
    # ... unless glColorMaterial feeds the specular color
    cm = scene(objects=(Object(primitive=SPHERE, color_material="specular"),))
    assert ShaderKey.for_object(cm, cm.objects[0]).lights[0].specular
