"""Phong shading drawn split (render/phong_split.py): per fragment only on the
triangles where lighting per vertex could change the 8-bit image; within 1 LSB
of lighting every fragment."""

from __future__ import annotations

import glob
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.model.scene import Camera, Light, Material, Object, Output, Primitive, Scene
from glsl_fixedfunc.render.phong_split import TOLERANCE_LSB, bound_lsb, ineligible
from glsl_fixedfunc.render.plan import Planner

GOLD = str(Path(__file__).parent.parent / "scenes" / "gold_sphere.toml")
SCENES = sorted(glob.glob(str(Path(__file__).parent.parent / "scenes" / "*.toml")))


def _split(scene: Scene) -> Scene:
    return replace(scene, output=replace(scene.output, phong="split"))


def _bounds(scene: Scene, i: int = 0) -> np.ndarray:
    plan = Planner().plan(scene)
    op = plan.objects[i]
    reason = ineligible(scene, op.object, op.key, op.mesh, op.fragment, op.raster)
    assert reason is None, reason
    return bound_lsb(scene, op.object, op.key, op.mesh, op.matrices, plan.view)


def _lit(primitive: Primitive, shininess: float, light: Light, **obj) -> Scene:
    material = Material(
        ambient=(0.2, 0.2, 0.2, 1.0),
        diffuse=(0.8, 0.6, 0.4, 1.0),
        specular=(1.0, 1.0, 1.0, 1.0),
        shininess=shininess,
    )
    return _split(
        Scene(
            objects=(Object(primitive=primitive, material=material, shading="phong", **obj),),
            lights=(light,),
            camera=Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0)),
            output=Output(size=(64, 64)),
            shading="phong",
        )
    )


def test_a_flat_plane_under_a_directional_light_is_all_gouraud():
    """Equal normals, a constant light and half vector: the lit color is the same
    at every point, so the bound is the float slack alone."""
    light = Light(position=(0.3, 0.4, 1.0, 0.0))
    scene = _lit(Primitive.make("plane", size=2.0, subdivisions=4), 20.0, light)
    bound = _bounds(scene)
    assert bound.max() < 0.01
    plan = Planner().plan(scene)
    split = plan.objects[0].split
    assert split is not None and split.gouraud == split.triangles


def test_a_highlight_inside_a_coarse_triangle_needs_phong():
    """An icosahedron lit head on with a sharp highlight: the triangle facing the
    light and the eye holds the highlight inside, which its vertices miss."""
    light = Light(position=(0.0, 0.0, 1.0, 0.0))
    scene = _lit(Primitive.make("icosphere", subdivisions=1, radius=1.0), 60.0, light)
    bound = _bounds(scene)
    plan = Planner().plan(scene)
    mesh = plan.objects[0].mesh
    centers = mesh.positions[mesh.indices.reshape(-1, 3)].mean(axis=1)
    facing = int(np.argmax(centers[:, 2]))  # the triangle nearest the eye
    assert bound[facing] >= TOLERANCE_LSB
    # and the image shows why: Gouraud's own image is far from Phong there
    from glsl_fixedfunc.render.renderer import Renderer

    with Renderer() as r:
        gouraud = r.render(scene.with_shading("gouraud"))
        phong = r.render(replace(scene, output=replace(scene.output, phong="per_fragment")))
        split = r.render(scene)
    far = np.abs(gouraud.color.astype(int) - phong.color.astype(int)).max()
    near = np.abs(split.color.astype(int) - phong.color.astype(int)).max()
    assert far > 8 and near <= 1


def test_the_bound_holds_where_it_is_measured():
    """Over a sphere under a directional and a point light, every triangle the
    bound passes is within it: the largest difference of the split image from
    per-fragment Phong is at most 1 LSB, and most triangles pass."""
    from glsl_fixedfunc.render.renderer import Renderer
    from glsl_fixedfunc.tools.bench.frames import frame_scene, next_scene

    base = frame_scene(3, 128, "phong")
    with Renderer() as r:
        for frame in (0, 40, 130):
            scene = next_scene(base, "camera", frame)
            a = r.render(_split(scene)).color.astype(int)
            b = r.render(scene).color.astype(int)
            assert np.abs(a - b).max() <= 1
    bound = _bounds(_split(base))
    assert (bound < TOLERANCE_LSB).mean() > 0.5


@pytest.mark.parametrize("path", SCENES, ids=lambda p: Path(p).stem)
def test_every_demo_scene_within_1_lsb_of_per_fragment_phong(renderer, path):
    scene = load_scene(path).with_shading("phong")
    per_fragment = renderer.render(scene)
    split = renderer.render(_split(scene))
    diff = np.abs(split.color.astype(int) - per_fragment.color.astype(int))
    assert diff.max() <= 1
    assert np.array_equal(split.depth, per_fragment.depth)


def test_per_fragment_is_the_default_and_restores_todays_phong(renderer):
    scene = load_scene(GOLD).with_shading("phong")
    assert scene.output.phong == "per_fragment"
    plan = Planner().plan(scene)
    assert all(op.split is None for op in plan.objects)
    again = replace(scene, output=replace(scene.output, phong="per_fragment"))
    assert np.array_equal(renderer.render(scene).color, renderer.render(again).color)
    assert any(op.split is not None for op in Planner().plan(_split(scene)).objects)


def test_what_is_not_split(renderer):
    """Multisampling, blending, spotlights: lit per fragment, and said why."""
    light = Light(position=(0.3, 0.4, 1.0, 0.0))
    scene = _lit(Primitive.make("icosphere", subdivisions=2, radius=1.0), 20.0, light)
    cases = {
        "multisampling": replace(scene, output=replace(scene.output, samples=4)),
        "order of triangles": replace(scene, objects=(replace(scene.objects[0], blend=True),)),
        "spotlight": replace(
            scene, lights=(replace(light, position=(0, 0, 3, 1), spot_cutoff=30),)
        ),
    }
    for what, s in cases.items():
        plan = Planner().plan(s)
        op = plan.objects[0]
        assert op.split is None, what
        reason = ineligible(s, op.object, op.key, op.mesh, op.fragment, op.raster)
        assert reason is not None and what in reason


def test_the_scene_format_key():
    scene = load_scene(SCENES[0])
    text = Path(SCENES[0]).read_text()
    assert scene.output.phong == "per_fragment"
    with pytest.raises(SceneError, match="phong"):
        Output(phong="sometimes")
    assert "phong" not in text or "phong =" not in text  # the demo scenes keep the default
