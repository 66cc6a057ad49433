"""``uniforms.json``: what an exported scene is drawn with, from the renderer's
own plan (:func:`~glsl_fixedfunc.plan.plan_scene`).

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

from .. import __version__, std140, uniforms
from ..plan import ObjectPlan, ScenePlan, mesh_attributes, vertex_data
from .sources import Variant, describe

FORMAT = 1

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
    """Object ``i``'s uniform blocks in binding order."""
    out = []
    for name, data in plan.blocks(i).items():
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


def state(plan: ScenePlan) -> dict[str, Any]:
    out = plan.scene.output
    return {
        "viewport": [0, 0, *out.size],
        "clear_color": list(uniforms.clamped_color(out.background)),
        "clear_depth": 1.0,
        "depth_test": "LESS",
        "blend": False,
        "samples": out.samples,
        "color_buffer": "RGBA8, linear (no sRGB conversion)",
        "depth_buffer": "DEPTH_COMPONENT24",
    }


def document(plan: ScenePlan, target: str, variants: dict, mesh_files: list[dict]) -> dict:
    """The whole of ``uniforms.json``."""
    by_key: dict = variants
    objects = []
    for op in plan.objects:
        v: Variant = by_key[op.key]
        objects.append(
            {
                "index": op.index,
                "variant": v.name,
                "front_face": op.front_face.upper(),
                "cull": op.cull.upper(),
                "mesh": mesh_files[op.index],
                "attributes": attributes(op),
                "blocks": blocks(plan, op.index),
                "matrices": matrices(plan, op),
            }
        )
    return {
        "format": FORMAT,
        "generator": f"glsl_fixedfunc {__version__}",
        "target": target,
        "scene": plan.scene.source,
        "output": {"size": list(plan.scene.output.size), "samples": plan.scene.output.samples},
        "state": state(plan),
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
