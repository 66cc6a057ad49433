"""``image = "mesh:NAME"``: a texture unit reads a map of the mesh's own material
(a glTF's emissive, occlusion, ... textures) as if the same image were given as a
file."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc import Renderer
from glsl_fixedfunc.errors import MeshError, SceneError
from glsl_fixedfunc.geometry.textures import unit_texels
from glsl_fixedfunc.model.scene import Camera, Light, Object, Scene, Texture

trimesh = pytest.importorskip("trimesh")


def _images():
    rng = np.random.RandomState(7)
    base = rng.randint(0, 256, (8, 8, 3)).astype(np.uint8)
    emissive = rng.randint(0, 256, (8, 8, 3)).astype(np.uint8)
    return base, emissive


@pytest.fixture
def glb(tmp_path):
    from trimesh.visual.material import PBRMaterial

    base, emissive = _images()
    box = trimesh.creation.box()
    uv = np.random.RandomState(3).rand(len(box.vertices), 2)
    material = PBRMaterial(
        baseColorTexture=Image.fromarray(base), emissiveTexture=Image.fromarray(emissive)
    )
    box.visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    path = tmp_path / "box.glb"
    box.export(path)
    Image.fromarray(base).save(tmp_path / "base.png")
    Image.fromarray(emissive).save(tmp_path / "emissive.png")
    return path


def _scene(obj):
    return Scene(
        objects=(obj,),
        lights=(Light(),),
        camera=Camera(eye=(2.0, 1.5, 2.5)),
        output=replace(Scene().output, size=(64, 64)),
    )


def test_the_emissive_map_is_the_image_the_material_holds(glb):
    _, emissive = _images()
    obj = Object(mesh=str(glb), textures=[Texture("mesh"), Texture("mesh:emissive", env="add")])
    texels = unit_texels(obj, 1)
    assert texels.base_format == "rgb"
    assert np.array_equal(texels.images[0][..., :3], emissive[::-1])  # bottom row first
    assert (texels.images[0][..., 3] == 255).all()


def test_two_maps_of_the_material_draw_as_the_same_images_given_as_files(glb, tmp_path):
    units = [Texture("mesh"), Texture("mesh:emissive", env="add")]
    files = [
        Texture(str(tmp_path / "base.png")),
        Texture(str(tmp_path / "emissive.png"), env="add"),
    ]
    with Renderer() as r:
        from_mesh = r.render(_scene(Object(mesh=str(glb), textures=units)))
        from_files = r.render(_scene(Object(mesh=str(glb), textures=files)))
        base_only = r.render(_scene(Object(mesh=str(glb), textures=units[:1])))
    assert np.array_equal(from_mesh.color, from_files.color)
    assert not np.array_equal(from_mesh.color, base_only.color)  # the emissive map is added


def test_a_map_the_material_lacks_and_a_map_that_does_not_exist(glb):
    obj = Object(mesh=str(glb), textures=[Texture("mesh:occlusion")])
    with pytest.raises(MeshError) as info:
        unit_texels(obj, 0)
    assert str(info.value) == (
        'texture.image: expected a mesh with an image of its own for image = "mesh:occlusion" '
        f"(a glTF material with its occlusionTexture), got '{glb}' (the mesh has none)"
    )
    with pytest.raises(SceneError) as info:
        Texture("mesh:shine")
    assert str(info.value) == (
        'image: expected one of "mesh", "mesh:base_color", "mesh:emissive", "mesh:occlusion", '
        '"mesh:normal", "mesh:metallic_roughness" for a map of the mesh\'s material, '
        "got 'mesh:shine'"
    )
