"""What the CPU prepares to draw a scene: per object the variant key, the mesh
and the bytes of every uniform block; the vertex layout the shaders read.

One source for the renderer (:mod:`glsl_fixedfunc.render.renderer`), the API for
users' own contexts (:mod:`glsl_fixedfunc.render.fixed_function`) and the shader
export (:mod:`glsl_fixedfunc.export`): all three draw what this module plans.

A :class:`Planner` keeps what a new scene shares with earlier ones. Scenes are
frozen, and a scene made with ``dataclasses.replace`` holds the very objects
its predecessor held where nothing changed (the same lights, the same
objects, the same light model), so the planner caches by identity, which costs
no hashing of nested dataclasses:

- per object, what the camera does not change: the shader key, the mesh, the
  Materials and Products blocks (valid while the object, the scene's lights,
  light model, fog, clip planes and default shading are the same, and its mesh
  unchanged);
- per frame, the LightModel and FogParams blocks (while the light model and fog
  are the same objects) and the projection (by its parameters);
- per scene, the finished plan (while the scene is the same object and its
  mesh files have not changed on disk, nor its trimeshes in memory).

Scenes and objects are held weakly: an entry, and the vertex arrays it draws,
goes when its scene or object does. A moving camera therefore recomputes the
viewing matrix, the Lights and ClipPlanes blocks and each object's Transform
block; a moving light the Lights block; a new material that object's Materials
and Products.
"""

from __future__ import annotations

import os
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import SceneError
from ..geometry.textures import UnitTexels, unit_texels
from ..geometry.triangles import VertexArrays, build_mesh, load_mesh_file, mesh_inputs
from ..lru import LRU
from ..model.mesh import Mesh
from ..model.scene import Object, Scene
from ..model.transforms import model_matrix, projection_matrix, view_matrix
from ..shading import std140, uniforms
from ..shading.shader_key import ShaderKey
from ..shading.shaders import ATTRIBUTES, Attribute
from .auto import resolve as resolve_auto
from .fragment_ops import DEFAULT as DEFAULT_FRAGMENT_OPS
from .fragment_ops import FragmentOps
from .phong_split import Split, ineligible, plan_split
from .raster import DEFAULT as DEFAULT_RASTER
from .raster import Pass, RasterOps

FRAME_BLOCKS = ("Lights", "LightModel", "FogParams", "ClipPlanes")
"""The uniform blocks written once per frame."""

OBJECT_BLOCKS = ("Transform", "Materials", "Products", "TextureUnits")
"""The uniform blocks written per object."""

__all__ = [
    "ATTRIBUTES",
    "FRAME_BLOCKS",
    "OBJECT_BLOCKS",
    "Attribute",
    "ObjectPlan",
    "Planner",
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
    :data:`OBJECT_BLOCKS`; ``switches`` the uber-shader's switch uniforms;
    ``fragment`` its depth test, blending and color mask (the very
    :data:`~glsl_fixedfunc.render.fragment_ops.DEFAULT` where GL's initial state)."""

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
    textures: tuple[UnitTexels | None, ...] = ()  # the texels of each unit of ``object.textures``
    fragment: FragmentOps = DEFAULT_FRAGMENT_OPS
    raster: RasterOps = DEFAULT_RASTER  # what it draws and how it is rasterized
    draws: tuple[tuple[Pass, ShaderKey], ...] = ()  # its passes and their programs
    clip_planes: tuple[int, ...] = ()  # GL_CLIP_DISTANCEi enabled for the draw (2.12)
    # Phong drawn split (phong_split.py): this frame's triangles for each program
    split: Split | None = None


def object_draws(raster: RasterOps, key: ShaderKey, cull: str, edge_flags: bool) -> tuple:
    """The passes of an object that is not filled triangles in GL's initial state
    (:meth:`RasterOps.passes`), each with its program: ``key`` placing points in a
    pass that rasterizes points, testing the edge flags in a pass that draws
    polygons as lines or points (``edge_flags``: the geometry has them)."""
    out = []
    for draw in raster.passes(cull):
        outline = edge_flags and raster.mode == "triangles" and draw.polygon_mode != "fill"
        out.append((draw, replace(key, points=draw.points, edge_flags=outline)))
    return tuple(out)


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
        return {b.name: both[b.name] for b in std140.BLOCKS if b.name in both}


def plan_scene(scene: Scene, *, uber: bool = False) -> ScenePlan:
    """Plan ``scene``; with ``uber`` every key is the uber-shader's and the
    specialized key's choices go to the switch uniforms."""
    return Planner(uber).plan(scene)


MAX_STATICS = 256
"""Objects whose camera-independent parts are kept (entries also go when their
object does)."""


@dataclass(frozen=True, eq=False)
class _Static:
    """What an object's plan keeps while only the camera (or the object's matrix
    or color) changes."""

    depends: tuple[Any, ...]  # the objects this was made from, compared by identity
    values: tuple[Any, ...]  # and the values, compared by equality
    key: ShaderKey
    switches: dict[str, int]
    mesh: VertexArrays
    materials: bytes
    products: bytes
    textures: tuple[UnitTexels | None, ...] = ()
    fragment: FragmentOps = DEFAULT_FRAGMENT_OPS
    raster: RasterOps = DEFAULT_RASTER
    draws: tuple[tuple[Pass, ShaderKey], ...] = ()
    clip_planes: tuple[int, ...] = ()
    splits: bool = False  # Phong drawn split (phong_split.ineligible found nothing)


def mesh_files(objects: Sequence[Object]) -> tuple[tuple[Any, ...], ...]:
    """What says whether the meshes of ``objects`` changed: (path, mtime, size) of
    each mesh file, (id, content hash) of each trimesh given in memory (trimesh
    tracks changes made to its arrays in place); a :class:`Mesh` cannot change."""
    out: list[tuple[Any, ...]] = []
    for obj in objects:
        mesh = obj.mesh
        if isinstance(mesh, str):  # with the MTL and images it refers to
            try:
                load_mesh_file(mesh)  # learns (or checks) the files it refers to
            except SceneError:
                pass  # reported, with its place, when the object is built
            out.extend(mesh_inputs(mesh))
        elif mesh is not None and not isinstance(mesh, Mesh):
            out.append((id(mesh), hash(mesh)))
        for _, tex in obj.units():
            for image in tex.images():
                try:
                    st = os.stat(image)
                    out.append((image, st.st_mtime_ns, st.st_size))
                except OSError:
                    out.append((image, -1, -1))
    return tuple(out)


class _ByIdentity:
    """A bounded cache keyed by an object's identity, holding the object weakly:
    an entry goes when its owner is collected, and no lookup hashes the owner
    (a frozen dataclass hashes all its nested fields on every call)."""

    def __init__(self, size: int) -> None:
        self.lru: LRU[int, tuple[weakref.ref, Any]] = LRU(size)

    def get(self, owner: Any) -> Any:
        hit = self.lru.get(id(owner))
        return hit[1] if hit is not None and hit[0]() is owner else None

    def put(self, owner: Any, value: Any) -> None:
        key, lru = id(owner), self.lru

        def forget(ref: weakref.ref) -> None:
            hit = lru.data.get(key)
            if hit is not None and hit[0] is ref:
                lru.pop(key)

        lru.put(key, (weakref.ref(owner, forget), value))

    def clear(self) -> None:
        self.lru.clear()

    def __len__(self) -> int:
        return len(self.lru)


def _same(a: Sequence[Any], b: Sequence[Any]) -> bool:
    return len(a) == len(b) and all(x is y for x, y in zip(a, b))


class Planner:
    """Builds :class:`ScenePlan` objects, reusing what earlier scenes share with a
    new one (see the module docstring). ``uber``: plan for the uber-shader (one
    program per shading mode, the features as runtime switches); ``max_plans``:
    scenes whose plans are kept (the most recently used)."""

    def __init__(self, uber: bool = False, max_plans: int = 64) -> None:
        self.uber = uber
        self._plans = _ByIdentity(max_plans)
        self._statics = _ByIdentity(MAX_STATICS)
        self._frame_blocks: dict[str, tuple[Any, bytes]] = {}
        self._projections: dict[tuple, np.ndarray] = {}

    def clear(self) -> None:
        self._plans.clear()
        self._statics.clear()
        self._frame_blocks.clear()
        self._projections.clear()

    def __len__(self) -> int:
        """How many scenes' plans are kept."""
        return len(self._plans)

    def plan(self, scene: Scene) -> ScenePlan:
        """The plan of ``scene``: kept while the same scene object is planned
        again and its meshes are unchanged (:func:`mesh_files`)."""
        hit = self._plans.get(scene)
        if hit is not None and hit[0] == mesh_files(scene.objects):
            kept = hit[1]
            return kept if kept.scene is not None else replace(kept, scene=scene)
        plan = self._build(resolve_auto(scene))
        # the cache holds its scene weakly: the kept plan does not refer to it
        kept = replace(plan, scene=None) if plan.scene is scene else plan
        self._plans.put(scene, (mesh_files(scene.objects), kept))
        return plan

    # ------------------------------------------------------------- internals

    def _build(self, scene: Scene) -> ScenePlan:
        width, height = scene.output.size
        view = view_matrix(scene.camera)
        projection = self._projection(scene, width, height)
        frame = {
            "Lights": uniforms.lights_block(scene, view),
            "LightModel": self._frame_block(
                "LightModel", scene.light_model, uniforms.light_model_block
            ),
            "FogParams": self._frame_block("FogParams", scene.fog, uniforms.fog_block),
            "ClipPlanes": uniforms.clip_planes_block(scene, view, projection),
        }
        objects = []
        for i, obj in enumerate(scene.objects):
            static = self._static(scene, i, obj)
            matrices = uniforms.object_matrices(obj, view, projection)
            blocks = {
                "Transform": uniforms.transform_block(obj, matrices),
                "Materials": static.materials,
                "Products": static.products,
            }
            if obj.textures:  # (eye planes move with the camera)
                blocks["TextureUnits"] = uniforms.texture_units_block(obj, view)
            split = None
            if static.splits:  # which triangles need Phong depends on the view and lights
                split = plan_split(scene, obj, static.key, static.mesh, matrices, view)
            objects.append(
                ObjectPlan(
                    i,
                    obj,
                    static.key,
                    static.switches,
                    static.mesh,
                    blocks,
                    matrices,
                    model_matrix(obj),
                    obj.front_face,
                    obj.cull,
                    static.textures,
                    static.fragment,
                    raster=static.raster,
                    draws=static.draws,
                    clip_planes=static.clip_planes,
                    split=split,
                )
            )
        return ScenePlan(scene, view, projection, frame, tuple(objects))

    def _projection(self, scene: Scene, width: int, height: int) -> np.ndarray:
        c = scene.camera
        key = (c.projection_matrix, c.projection, c.fovy, c.near, c.far, c.ortho, width, height)
        m = self._projections.get(key)
        if m is None:
            if len(self._projections) >= MAX_STATICS:
                self._projections.clear()
            m = self._projections[key] = projection_matrix(c, width, height)
        return m

    def _frame_block(self, name: str, value: Any, pack: Any) -> bytes:
        hit = self._frame_blocks.get(name)
        if hit is not None and hit[0] is value:
            return hit[1]
        data = pack(value)
        self._frame_blocks[name] = (value, data)
        return data

    def _static(self, scene: Scene, i: int, obj: Object) -> _Static:
        # the key holds which clip planes are enabled for the object
        depends = (*scene.lights, scene.light_model, scene.fog, *scene.clip_planes)
        values = (scene.shading, mesh_files((obj,)), scene.output.phong, scene.output.samples)
        hit = self._statics.get(obj)
        if hit is not None and _same(hit.depends, depends) and hit.values == values:
            return hit
        shading = obj.shading_mode(scene.shading)
        try:
            mesh = build_mesh(obj, shading)
        except SceneError as e:
            raise e.located(scene.source, f"objects[{i}]") from None
        textures: list[UnitTexels | None] = [None] * len(obj.textures)
        for unit, _ in obj.units():
            try:
                textures[unit] = unit_texels(obj, unit)
            except SceneError as e:
                raise e.located(scene.source, f"objects[{i}]") from None
        formats = {u: t.base_format for u, t in enumerate(textures) if t is not None}
        key = ShaderKey.for_object(scene, obj, mesh.colors is not None, formats)
        switches: dict[str, int] = {}
        clip_planes = key.clip_planes
        if self.uber and (not key.textures or key.uber_textures):
            switches = key.uber_uniforms()
            key = ShaderKey.uber_key(
                shading,
                key.vertex_color,
                bool(key.textures),
                key.alpha_func != "always",
                clip_planes=bool(key.clip_planes),
            )
        # what it draws and how (raster.py): its passes' programs (which place
        # points, test edge flags), the object's own key that of its first pass
        try:
            raster = RasterOps.of(obj, mesh.mode)
        except SceneError as e:
            raise e.located(scene.source, f"objects[{i}]") from None
        draws: tuple = ()
        if raster is not DEFAULT_RASTER:
            draws = object_draws(raster, key, obj.cull, mesh.edge_corner is not None)
            key = draws[0][1] if draws else key
        fragment = FragmentOps.of(obj)
        splits = ineligible(scene, obj, key, mesh, fragment, raster) is None
        static = _Static(
            depends,
            values,
            key,
            switches,
            mesh,
            uniforms.materials_block(obj),
            uniforms.products_block(scene, obj),
            tuple(textures),
            fragment,
            raster=raster,
            draws=draws,
            clip_planes=clip_planes,
            splits=splits,
        )
        self._statics.put(obj, static)
        return static
