"""What the CPU prepares to draw a scene: per object the variant key, the mesh
and the bytes of every uniform block; the vertex layout the shaders read.

One source for the renderer (:mod:`glsl_fixedfunc.renderer`), the API for
users' own contexts (:mod:`glsl_fixedfunc.fixed_function`) and the shader
export (:mod:`glsl_fixedfunc.export`): all three draw what this module plans.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import std140, uniforms
from .auto import resolve as resolve_auto
from .errors import SceneError
from .geometry import VertexArrays, build_mesh
from .scene import Object, Scene
from .shader_key import ShaderKey
from .shaders import ATTRIBUTES, Attribute
from .transforms import model_matrix, projection_matrix, view_matrix

FRAME_BLOCKS = ("Lights", "LightModel", "FogParams")
"""The uniform blocks written once per frame."""

OBJECT_BLOCKS = ("Transform", "Materials", "Products")
"""The uniform blocks written per object."""

__all__ = [
    "ATTRIBUTES",
    "FRAME_BLOCKS",
    "OBJECT_BLOCKS",
    "Attribute",
    "ObjectPlan",
    "ScenePlan",
    "plan_scene",
    "mesh_attributes",
    "vertex_data",
]


def mesh_attributes(mesh: VertexArrays) -> list[tuple[Attribute, int]]:
    """The attributes ``mesh`` has, each with its byte offset in the interleaved
    vertex; the stride is the sum of their sizes."""
    out = []
    offset = 0
    for a in ATTRIBUTES:
        if getattr(mesh, a.field) is not None:
            out.append((a, offset))
            offset += 4 * a.components
    return out


def vertex_data(mesh: VertexArrays) -> np.ndarray:
    """The mesh's vertices interleaved as :func:`mesh_attributes` lays them out (float32)."""
    arrays = [getattr(mesh, a.field) for a, _ in mesh_attributes(mesh)]
    return np.ascontiguousarray(np.hstack(arrays), dtype=np.float32)


@dataclass(frozen=True, eq=False)
class ObjectPlan:
    """One object, ready to draw: ``blocks`` holds the bytes of the
    :data:`OBJECT_BLOCKS`; ``switches`` the uber-shader's switch uniforms."""

    index: int
    object: Object
    key: ShaderKey
    switches: dict[str, int]
    mesh: VertexArrays
    blocks: dict[str, bytes]
    matrices: uniforms.ObjectMatrices
    model: np.ndarray
    front_face: str
    cull: str


@dataclass(frozen=True, eq=False)
class ScenePlan:
    """A scene, ready to draw: ``scene`` with "auto" shading resolved, the
    bytes of the :data:`FRAME_BLOCKS` and one :class:`ObjectPlan` per object."""

    scene: Scene
    view: np.ndarray
    projection: np.ndarray
    frame: dict[str, bytes]
    objects: tuple[ObjectPlan, ...]

    def blocks(self, i: int) -> dict[str, bytes]:
        """Every block object ``i`` is drawn with, by name, in binding order."""
        both = {**self.frame, **self.objects[i].blocks}
        return {b.name: both[b.name] for b in std140.BLOCKS}


def plan_scene(scene: Scene, *, uber: bool = False) -> ScenePlan:
    """Plan ``scene``; with ``uber`` every key is the uber-shader's and the
    specialized key's choices go to the switch uniforms."""
    scene = resolve_auto(scene)
    width, height = scene.output.size
    view = view_matrix(scene.camera)
    projection = projection_matrix(scene.camera, width, height)
    frame = {
        "Lights": uniforms.lights_block(scene, view),
        "LightModel": uniforms.light_model_block(scene.light_model),
        "FogParams": uniforms.fog_block(scene.fog),
    }
    objects = tuple(
        _plan_object(scene, i, obj, view, projection, uber) for i, obj in enumerate(scene.objects)
    )
    return ScenePlan(scene, view, projection, frame, objects)


def _plan_object(
    scene: Scene, i: int, obj: Object, view: np.ndarray, projection: np.ndarray, uber: bool
) -> ObjectPlan:
    shading = obj.shading_mode(scene.shading)
    try:
        mesh = build_mesh(obj, shading)
    except SceneError as e:
        raise e.located(scene.source, f"objects[{i}]") from None
    key = ShaderKey.for_object(scene, obj, vertex_colors=mesh.colors is not None)
    switches: dict[str, int] = {}
    if uber:
        switches = key.uber_uniforms()
        key = ShaderKey.uber_key(shading, key.vertex_color)
    matrices = uniforms.object_matrices(obj, view, projection)
    blocks = {
        "Transform": uniforms.transform_block(obj, matrices),
        "Materials": uniforms.materials_block(obj),
        "Products": uniforms.products_block(scene, obj),
    }
    return ObjectPlan(
        i,
        obj,
        key,
        switches,
        mesh,
        blocks,
        matrices,
        model_matrix(obj),
        obj.front_face,
        obj.cull,
    )
