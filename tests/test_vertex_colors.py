"""Per-vertex colors as glColorPointer gives them: read from the file, tracked by
glColorMaterial per vertex, provoking vertex in flat shading, interpolated in
Phong shading; checked against the float64 reference and Mesa's pipeline."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.geometry.triangles import build_mesh
from glsl_fixedfunc.model.loader import parse_scene
from glsl_fixedfunc.model.materials import JADE
from glsl_fixedfunc.model.scene import Camera, Light, LightModel, Material, Object, Output, Scene
from glsl_fixedfunc.shading.shader_key import ShaderKey
from glsl_fixedfunc.shading.shaders import assemble
from glsl_fixedfunc.verify.compare import figures
from glsl_fixedfunc.verify.feature_matrix import base_scene, data_file
from glsl_fixedfunc.verify.reference import ReferenceRenderer
from glsl_fixedfunc.verify.spec import eye_lights, light_equation


@pytest.fixture(scope="module")
def reference():
    return ReferenceRenderer()


SPHERE_PLY = data_file("colored_sphere.ply")
MODES = ("none", "ambient_and_diffuse", "ambient", "diffuse", "specular", "emission")


def _ply_colors(path: str) -> np.ndarray:
    """The uchar RGBA of the PLY scripts/make_assets.py writes, read without trimesh."""
    raw = open(path, "rb").read()
    end = raw.index(b"end_header\n") + len(b"end_header\n")
    header = raw[:end].decode()
    count = int(header.split("element vertex ")[1].split()[0])
    vdt = np.dtype([("p", "<f4", 3), ("c", "u1", 4)])
    return np.frombuffer(raw[end : end + count * vdt.itemsize], vdt)["c"]


def test_ply_colors_are_the_bytes_over_255():
    mesh = build_mesh(Object(mesh=SPHERE_PLY), "gouraud")
    want = _ply_colors(SPHERE_PLY).astype(np.float64) / 255.0
    assert mesh.colors is not None and mesh.colors.shape == (642, 4)
    assert np.array_equal(mesh.colors, want.astype(np.float32))
    assert len(np.unique(mesh.colors[:, 3])) > 10  # alpha varies too


def test_obj_vertex_colors_and_faceted_corners(tmp_path):
    p = tmp_path / "c.obj"
    p.write_text("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nv 1 1 0 1 1 1\nf 1 2 3\nf 2 4 3\n")
    smooth = build_mesh(Object(mesh=str(p)), "gouraud")
    assert smooth.colors.tolist()[2] == pytest.approx([0, 0, 128 / 255, 1])
    faceted = build_mesh(Object(mesh=str(p)), "flat")
    # every corner keeps its vertex's color
    assert faceted.colors.shape == (6, 4)
    assert np.array_equal(faceted.colors[3:], smooth.colors[[1, 3, 2]])


def test_vertex_colors_none_ignores_them():
    assert build_mesh(Object(mesh=SPHERE_PLY, vertex_colors="none"), "gouraud").colors is None
    plain = Object(mesh=SPHERE_PLY, vertex_colors="none", color_material="diffuse")
    s = Scene(objects=(plain,), lights=(Light(),))
    assert ShaderKey.for_object(s, plain, vertex_colors=False) == ShaderKey.for_object(
        Scene(objects=(Object(mesh=SPHERE_PLY),), lights=(Light(),)),
        Object(mesh=SPHERE_PLY),
    )


def test_the_key_holds_the_tracked_property_only_with_vertex_colors():
    shiny = Material(specular=(1, 1, 1, 1))  # a specular term in every mode
    s = Scene(objects=(Object(mesh=SPHERE_PLY, material=shiny),), lights=(Light(),))
    keys = {
        m: ShaderKey.for_object(s, replace(s.objects[0], color_material=m), vertex_colors=True)
        for m in MODES
    }
    assert len(set(keys.values())) == len(MODES)
    one_color = {
        ShaderKey.for_object(s, replace(s.objects[0], color_material=m), vertex_colors=False)
        for m in MODES
    }
    assert len(one_color) == 1
    assert "#define VERTEX_COLOR" not in assemble(one_color.pop())[0]
    vs, _ = assemble(keys["diffuse"])
    assert "#define VERTEX_COLOR 1" in vs and "#define CM_DIFFUSE true" in vs


def test_loader_vertex_colors_key():
    s = parse_scene({"objects": [{"mesh": SPHERE_PLY, "vertex_colors": "none"}]})
    assert s.objects[0].vertex_colors == "none"
    with pytest.raises(SceneError) as e:
        parse_scene({"objects": [{"mesh": SPHERE_PLY, "vertex_colors": "yes"}]}, source="s.toml")
    assert str(e.value) == (
        's.toml: objects[0].vertex_colors: expected one of "mesh", "none", got \'yes\''
    )


def _triangle_scene(tmp_path, **obj) -> Scene:
    p = tmp_path / "tri.obj"
    p.write_text("v -1 -1 0 1 0 0\nv 1 -1 0 0 1 0\nv 0 1 0 0.2 0.4 0.9\nf 1 2 3\n")
    return Scene(
        objects=(Object(mesh=str(p), **obj),),
        lights=(Light(position=(0.3, 0.2, 1.0, 0.0)),),
        camera=Camera(eye=(0, 0, 3)),
        output=Output(size=(48, 48)),
    )


def test_flat_takes_the_provoking_vertex_color(renderer, tmp_path):
    s = _triangle_scene(tmp_path, lighting=False, shading="flat")
    out = renderer.render(s)
    img, covered = out.color, out.depth < 1.0
    assert covered.sum() > 200
    assert (img[covered] == [51, 102, 230, 255]).all()  # the last vertex's color


def test_flat_lights_the_provoking_vertex_with_its_color(renderer, tmp_path):
    s = _triangle_scene(tmp_path, shading="flat", color_material="ambient_and_diffuse")
    obj = s.objects[0]
    out = renderer.render(s)
    img, covered = out.color, out.depth < 1.0
    # the provoking vertex (0, 1, 0), normal +z, lit with its color as the material
    p, _ = light_equation(
        s,
        obj,
        eye_lights(s, np.eye(4)),
        obj.material,
        np.array([[0.0, 1.0, -3.0]]),
        np.array([[0.0, 0.0, 1.0]]),
        np.array([[0.2, 0.4, 0.9, 1.0]]),
    )
    want = np.floor(np.clip(p[0], 0, 1) * 255 + 0.5)
    assert np.abs(img[covered].astype(int) - want).max() <= 1


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_against_the_reference(renderer, reference, mode, shading):
    """Every color-material mode in every shading mode, two-sided with separate
    specular; Phong interpolates the color perspective-correctly."""
    base = base_scene(80)
    sphere = replace(
        base.objects[0], primitive=None, mesh=SPHERE_PLY, color_material=mode, back_material=JADE
    )
    s = replace(
        base,
        objects=(sphere, base.objects[1]),
        light_model=LightModel(two_side=True, color_control="separate_specular_color"),
    ).with_shading(shading)
    f = figures(renderer.render(s), reference.render(s))
    assert f.coverage_diff == 0
    assert f.share_over_1 <= 0.001 and f.max_lsb <= 2, f


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_unlit_against_the_reference(renderer, reference, shading):
    base = base_scene(80)
    sphere = replace(base.objects[0], primitive=None, mesh=SPHERE_PLY, lighting=False)
    s = replace(base, objects=(sphere,)).with_shading(shading)
    ours = renderer.render(s)
    f = figures(ours, reference.render(s))
    assert f.coverage_diff == 0 and f.max_lsb <= 1, f
    assert len(np.unique(ours.color.reshape(-1, 4), axis=0)) > 100


def test_colors_change_the_image(renderer):
    base = base_scene(64)
    sphere = replace(
        base.objects[0], primitive=None, mesh=SPHERE_PLY, color_material="ambient_and_diffuse"
    )
    a = replace(base, objects=(sphere,))
    b = replace(base, objects=(replace(sphere, vertex_colors="none"),))
    assert figures(renderer.render(a), renderer.render(b)).max_lsb > 50


def test_uber_shader_draws_vertex_colors(renderer):
    from glsl_fixedfunc.render.renderer import Renderer

    base = base_scene(64)
    sphere = replace(base.objects[0], primitive=None, mesh=SPHERE_PLY, color_material="diffuse")
    s = replace(base, objects=(sphere, base.objects[1]))
    with Renderer(uber=True) as u:
        assert figures(u.render(s), renderer.render(s)).max_lsb <= 1
