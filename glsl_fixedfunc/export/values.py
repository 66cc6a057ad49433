"""``uniforms.json``: what an exported scene is drawn with, from the renderer's
own plan (:func:`~glsl_fixedfunc.render.plan.plan_scene`).

Every uniform block appears with its name, binding, size, its std140 bytes (the
bytes the renderer uploads, in hex) and the member values decoded from those
bytes by the same layout that packed them (:meth:`std140.BlockLayout.unpack`).
Matrices are listed row-major, as written in the specification; in the std140
bytes they are column-major, as GLSL reads them.
"""

from __future__ import annotations

import base64
from typing import Any

import numpy as np

from ..errors import SceneError
from ..render.fragment_ops import GL_ENUMS as FRAGMENT_ENUMS
from ..render.fragment_ops import GL_NAMES as FRAGMENT_NAMES
from ..render.plan import ObjectPlan, ScenePlan, mesh_attributes, vertex_data
from ..render.raster import GL_ENUMS as RASTER_GL_ENUMS
from ..render.raster import point_values
from ..shading import std140, uniforms
from ..version import __version__
from .sources import Variant, describe, emulates_clip_distance
from .textures import border_emulated
from .textures import entries as texture_entries

FORMAT = 2
"""2: texture units (``objects[i].textures``, issue 24) instead of one ``texture``."""

_GLSL_TYPES = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}


def _matrix(m: np.ndarray) -> list[list[float]]:
    return np.asarray(m, dtype=np.float64).tolist()


def attributes(op: ObjectPlan) -> list[dict[str, Any]]:
    """The attributes of the object's interleaved float32 vertex buffer."""
    present = mesh_attributes(op.mesh)
    stride = sum(4 * a.components for a, _ in present)
    return [
        {
            "name": a.name,
            "location": a.location,
            "type": _GLSL_TYPES[a.components],
            "format": "float32",
            "components": a.components,
            "offset": offset,
            "stride": stride,
        }
        for a, offset in present
    ]


def blocks(plan: ScenePlan, i: int, *, encoding: str = "hex") -> list[dict[str, Any]]:
    """Object ``i``'s uniform blocks in binding order: every block a variant
    declares, TextureUnits (zeros) for an untextured object too (a std140 block is
    active even where unused, GLSL ES 3.00 section 4.3.7, and WebGL refuses a draw
    whose active block has no buffer)."""
    out = []
    found = dict(plan.blocks(i))
    for name in std140.BINDING:
        if name == std140.TEXTURE_UNITS.name and name not in found:
            found[name] = bytes(std140.TEXTURE_UNITS.size)
    for name, data in sorted(found.items(), key=lambda item: std140.BINDING[item[0]]):
        layout = std140.BLOCKS[std140.BINDING[name]]
        entry: dict[str, Any] = {
            "name": name,
            "binding": std140.BINDING[name],
            "size": layout.size,
        }
        if encoding == "hex":
            entry["std140"] = data.hex()
            entry["members"] = layout.unpack(data)
        else:
            entry["std140_base64"] = base64.b64encode(data).decode("ascii")
        out.append(entry)
    return out


def textures(op: ObjectPlan, target: str, variant: Variant) -> list[dict[str, Any]]:
    """The object's texture units (OpenGL 2.1 sections 2.11.2, 2.11.4, 3.8,
    3.8.13): per unit its sampler, images and sampler state (export/textures.py);
    the texture matrix, texgen planes, environment color and bias are in the
    TextureUnits block. Empty for an untextured object."""
    return texture_entries(op, target, border_emulated(op, target), variant.border_units)


GL_CLIP_DISTANCE0 = 0x3000
"""glEnable(GL_CLIP_DISTANCE0 + i) (the value of fixed-function GL_CLIP_PLANE0)."""


def clip_planes(op: ObjectPlan, target: str) -> dict[str, Any]:
    """The user clip planes that clip the object (OpenGL 2.1 section 2.12): their
    indices (``u_clip_plane[i]`` in the ClipPlanes block, eye space) and what the
    application enables for its draw. GLSL 3.30 clips by ``gl_ClipDistance[i]``:
    glEnable(GL_CLIP_DISTANCEi) for each of them (and the others disabled). GLSL
    ES 3.00 has no clip distances: the variant tests them per fragment, nothing
    is enabled."""
    indices = list(op.clip_planes)
    out: dict[str, Any] = {"planes": indices, "block": "ClipPlanes.u_clip_plane[i]"}
    if emulates_clip_distance(target):
        out["enable"] = []
        out["in"] = "the variant's fragment shader: discard where the interpolated distance < 0"
    else:
        names = [f"CLIP_DISTANCE{i}" for i in indices]
        out["enable"] = names
        out["gl_enums"] = {n: GL_CLIP_DISTANCE0 + i for n, i in zip(names, indices)}
    return out


RASTER_ENUMS = {
    **{mode.upper(): value for mode, value in RASTER_GL_ENUMS.items()},
    "FRONT": 0x0404,
    "BACK": 0x0405,
    "FRONT_AND_BACK": 0x0408,
    "LINE_SMOOTH": 0x0B20,
    "PROGRAM_POINT_SIZE": 0x8642,
    "POLYGON_OFFSET_FILL": 0x8037,
    "POLYGON_OFFSET_LINE": 0x2A02,
    "POLYGON_OFFSET_POINT": 0x2A01,
}
"""The values of the names in an object's ``raster`` entry."""


def check_raster(op: ObjectPlan, target: str) -> None:
    """Refuse, naming the key, what ``target`` cannot draw: OpenGL ES 3.0 and WebGL 2
    have neither glPolygonMode nor GL_LINE_SMOOTH, and WebGL 2 draws lines one
    pixel wide (ALIASED_LINE_WIDTH_RANGE is [1, 1] in Chromium)."""
    if target == "glsl330" or not op.draws:
        return
    obj, where = op.object, f"objects[{op.index}]"
    for draw, _ in op.draws:
        if draw.polygon_mode != "fill":
            face = "front" if obj.polygon_mode_front == draw.polygon_mode else "back"
            raise SceneError(
                f"{where}.polygon_mode_{face}",
                f'"fill" for export --target {target} (OpenGL ES 3.0 and WebGL 2 have no '
                "glPolygonMode; export for glsl330)",
                draw.polygon_mode,
            )
    lines = op.raster.mode in ("lines", "line_strip", "line_loop")
    if lines and op.raster.line_smooth:
        raise SceneError(
            f"{where}.line_smooth",
            f"false for export --target {target} (OpenGL ES 3.0 and WebGL 2 have no "
            "GL_LINE_SMOOTH; export for glsl330)",
            True,
        )
    if lines and target == "webgl2" and op.raster.line_width != 1.0:
        raise SceneError(
            f"{where}.line_width",
            "1 for export --target webgl2 (WebGL 2 draws lines 1 pixel wide: Chromium's "
            "ALIASED_LINE_WIDTH_RANGE is [1, 1]; export for glsl330 or es300)",
            op.raster.line_width,
        )


def raster(plan: ScenePlan, op: ObjectPlan, target: str, variants: dict) -> dict[str, Any] | None:
    """How an object that is not filled triangles in GL's initial rasterization state
    is drawn (render/raster.py): its primitive, line width and smoothing, polygon
    offset, and its passes, each with its variant, glPolygonMode for both faces,
    the face culled (instead of the object's ``cull``), the polygon offset enable
    and, where it draws points, the point uniforms (and GL_PROGRAM_POINT_SIZE,
    OpenGL only: ES always takes gl_PointSize). None for other objects."""
    if not op.draws:
        return None
    check_raster(op, target)
    ops, samples = op.raster, plan.scene.output.samples
    width, height = plan.scene.output.size
    passes = []
    names = {ops.mode.upper()}
    for draw, key in op.draws:
        mode = draw.polygon_mode.upper()
        entry: dict[str, Any] = {
            "variant": variants[key].name,
            "polygon_mode": mode,
            "cull": (draw.cull or "none").upper(),
            "polygon_offset": f"POLYGON_OFFSET_{mode}" if draw.offset else None,
        }
        if draw.points:
            size, square = point_values(ops, samples)
            entry["uniforms"] = {
                "u_point_size": size,
                "u_point_square": square,
                "u_viewport": [0.0, 0.0, float(width), float(height)],
            }
            entry["enable"] = ["PROGRAM_POINT_SIZE"] if target == "glsl330" else []
            names.update(entry["enable"])
        names.update(n for n in (mode, entry["polygon_offset"]) if n)
        if entry["cull"] != "NONE":
            names.add(entry["cull"])
        passes.append(entry)
    out = {
        "mode": ops.mode.upper(),
        "line_width": ops.line_width,
        "line_smooth": ops.line_smooth,
        "polygon_offset": list(ops.polygon_offset),
        "passes": passes,
        "about": "draw each pass in order: its variant, glPolygonMode(GL_FRONT_AND_BACK, "
        "polygon_mode) (OpenGL only), its culling, glPolygonOffset and the pass's offset "
        "enable (the others disabled), glLineWidth, GL_LINE_SMOOTH, the uniforms",
    }
    names.update(["FRONT_AND_BACK", "LINE_SMOOTH"] if target == "glsl330" else [])
    out["gl_enums"] = {n: RASTER_ENUMS[n] for n in sorted(names)}
    return out


def matrices(plan: ScenePlan, op: ObjectPlan) -> dict[str, Any]:
    m = op.matrices
    return {
        "layout": "row-major (as written in the specification); std140 stores columns",
        "model": _matrix(op.model),
        "view": _matrix(plan.view),
        "projection": _matrix(plan.projection),
        "modelview": _matrix(m.modelview),
        "mvp": _matrix(m.mvp),
        "normal_matrix": _matrix(m.normal),
        "normal_scale": float(m.normal_scale),
    }


def per_fragment(op: ObjectPlan) -> dict[str, Any]:
    """The object's per-fragment operations (OpenGL 2.1 chapter 4) as an application
    sets them before its draw: the depth test, blending and the color mask
    (glDepthFunc, glDepthMask, glBlendFuncSeparate, glBlendEquationSeparate,
    glBlendColor, glColorMask; GL names without ``GL_``, their values in
    ``gl_enums``). The alpha test is no state to set: it is compiled into the
    variant (section 4.1.4), its reference in ``Transform.u_alpha_ref``."""
    obj = op.object
    func = op.key.alpha_func
    out: dict[str, Any] = {
        "alpha_test": {
            "enabled": func != "always",
            "func": FRAGMENT_NAMES[func],
            "ref": min(max(obj.alpha_ref, 0.0), 1.0),
            "in": "the variant's fragment shader; the reference: Transform.u_alpha_ref",
            "gl_enums": {FRAGMENT_NAMES[func]: FRAGMENT_ENUMS[func]},
        }
    }
    out.update(op.fragment.describe())
    return out


GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F


def state(plan: ScenePlan, target: str = "glsl330") -> dict[str, Any]:
    """The context's state for every draw. ``disable``: the capabilities to
    disable (GL names without ``GL_``: their values): for glsl330
    GL_TEXTURE_CUBE_MAP_SEAMLESS, GL's initial state, which a context may have
    changed (moderngl enables it): cube maps filtered each face alone, as in
    OpenGL 2.1 and the renderer (OpenGL ES 3.0 has no such switch)."""
    out = plan.scene.output
    disable = {"TEXTURE_CUBE_MAP_SEAMLESS": GL_TEXTURE_CUBE_MAP_SEAMLESS}
    return {
        "disable": disable if target == "glsl330" else {},
        "viewport": [0, 0, *out.size],
        "clear_color": list(uniforms.clamped_color(out.background)),
        "clear_depth": 1.0,
        "depth_test": "LESS",
        "blend": False,
        "per_object": "each object's per_fragment: set before its draw",
        "samples": out.samples,
        "color_buffer": "RGBA8, linear (no sRGB conversion)",
        "depth_buffer": "DEPTH_COMPONENT24",
    }


def document(
    plan: ScenePlan,
    target: str,
    variants: dict,
    mesh_files: list[dict],
) -> dict:
    """The whole of ``uniforms.json``."""
    by_key: dict = variants
    objects = []
    for op in plan.objects:
        v: Variant = by_key[op.key]
        entry = {
            "index": op.index,
            "variant": v.name,
            "front_face": op.front_face.upper(),
            "cull": op.cull.upper(),
            "mesh": mesh_files[op.index],
            "attributes": attributes(op),
            "blocks": blocks(plan, op.index),
            "matrices": matrices(plan, op),
            "per_fragment": per_fragment(op),
        }
        units = textures(op, target, v)
        if units:
            entry["textures"] = units
        if op.clip_planes:
            entry["clip_planes"] = clip_planes(op, target)
        drawn = raster(plan, op, target, by_key)
        if drawn is not None:
            entry["raster"] = drawn
        objects.append(entry)
    return {
        "format": FORMAT,
        "generator": f"glsl_fixedfunc {__version__}",
        "target": target,
        "scene": plan.scene.source,
        "output": {"size": list(plan.scene.output.size), "samples": plan.scene.output.samples},
        "state": state(plan, target),
        "variants": {
            v.name: {
                "vertex": f"{v.name}.vert",
                "fragment": f"{v.name}.frag",
                "description": describe(v.key),
            }
            for v in by_key.values()
        },
        "objects": objects,
    }


def dumps(value: Any, indent: str = "") -> str:
    """JSON with one line per list of numbers (a vector, a matrix row), indented
    objects and lists of objects: readable and still plain JSON."""
    import json

    inner = indent + "  "
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {dumps(v, inner)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    if isinstance(value, list) and value and any(isinstance(v, (dict, list)) for v in value):
        if all(
            isinstance(v, list) and not any(isinstance(x, (dict, list)) for x in v) for v in value
        ):
            return "[" + ", ".join(json.dumps(v) for v in value) + "]"  # a matrix: one line
        items = [inner + dumps(v, inner) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + indent + "]"
    return json.dumps(value)


def mesh_arrays(op: ObjectPlan) -> tuple[bytes, bytes]:
    """Object's interleaved float32 vertices and uint32 triangle indices, little-endian."""
    vertices = vertex_data(op.mesh).astype("<f4").tobytes()
    indices = np.ascontiguousarray(op.mesh.indices, dtype="<u4").tobytes()
    return vertices, indices
