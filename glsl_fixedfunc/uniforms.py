"""From the scene model to the bytes of the uniform blocks.

Light positions and spot directions are transformed here, once per frame, by
the modelview in force when they are given (OpenGL 2.1 section 2.14.1,
"GL_POSITION ... transformed by the model-view matrix"): the camera's viewing
matrix for lights in "world" space, the identity for lights in "eye" space.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import std140
from .encoding import product_index, spot_cos
from .scene import Fog, Light, LightModel, Material, Object, Scene
from .transforms import model_matrix, mul_f32, normal_matrix, rescale_factor

LN2 = math.log(2.0)


@dataclass(frozen=True)
class EyeLight:
    """A light's position and spot direction in eye coordinates (float64).

    ``position`` is divided by w for a positional light and is the unit
    direction for a directional one; ``spot_direction`` is a unit vector."""

    position: np.ndarray
    spot_direction: np.ndarray
    directional: bool


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0.0 else v


def eye_light(light: Light, view: np.ndarray) -> EyeLight:
    """``light``'s position and spot direction under the modelview it is given with."""
    mv = view if light.space == "world" else np.eye(4)
    p = mv @ np.asarray(light.position, dtype=np.float64)
    # the spot direction is transformed by the upper-left 3x3 of the modelview
    s = mv[:3, :3] @ np.asarray(light.spot_direction, dtype=np.float64)
    if light.directional:
        pos = _unit(p[:3])
    else:
        pos = p[:3] / p[3]
    return EyeLight(pos, _unit(s), light.directional)


def lights_block(scene: Scene, view: np.ndarray) -> bytes:
    values: dict[str, object] = {}
    for i, light in enumerate(scene.lights):
        e = eye_light(light, view)
        pre = f"u_light[{i}]."
        values[pre + "ambient"] = light.ambient
        values[pre + "diffuse"] = light.diffuse
        values[pre + "specular"] = light.specular
        values[pre + "position"] = (*e.position, 0.0 if e.directional else 1.0)
        values[pre + "half_vector"] = (*_unit(e.position + (0.0, 0.0, 1.0)), 0.0)
        values[pre + "spot_direction"] = (*e.spot_direction, spot_cos(light.spot_cutoff))
        values[pre + "attenuation"] = (
            light.constant_attenuation,
            light.linear_attenuation,
            light.quadratic_attenuation,
            light.spot_exponent,
        )
    return std140.LIGHTS.pack(values)


def _material_values(prefix: str, m: Material) -> dict[str, object]:
    return {
        prefix + "emission": m.emission,
        prefix + "ambient": m.ambient,
        prefix + "diffuse": m.diffuse,
        prefix + "specular": m.specular,
        prefix + "shininess": m.shininess,
    }


def materials_block(obj: Object) -> bytes:
    """The front and back materials in force (after glColorMaterial)."""
    values = _material_values("u_front.", obj.in_force(obj.material))
    values.update(_material_values("u_back.", obj.in_force(obj.back)))
    return std140.MATERIALS.pack(values)


def products_block(scene: Scene, obj: Object) -> bytes:
    """Acli*Acm, Dcli*Dcm and Scli*Scm for every light and face, multiplied in float32
    as GL's implementations form them on the CPU (OpenGL 2.1 equation 2.2's
    light-material products)."""
    values: dict[str, object] = {}
    for face, material in enumerate((obj.material, obj.back)):
        m = obj.in_force(material)
        for i, light in enumerate(scene.lights):
            k = product_index(face, i)
            for name, lc, mc in (
                ("ambient", light.ambient, m.ambient),
                ("diffuse", light.diffuse, m.diffuse),
                ("specular", light.specular, m.specular),
            ):
                values[f"u_{name}_product[{k}]"] = np.float32(lc) * np.float32(mc)
    return std140.PRODUCTS.pack(values)


def light_model_block(model: LightModel) -> bytes:
    return std140.LIGHT_MODEL.pack({"u_scene_ambient": model.ambient})


def fog_params(fog: Fog) -> tuple[float, float, float, float]:
    """(x, y, z, w) with linear fog f = z_fog * x + y, exp fog f = 2^-(z_fog * z),
    exp2 fog f = 2^-((z_fog * w)^2): equations 3.16-3.18 rewritten for exp2.

    start = end makes linear fog's division undefined; the factor is then
    clamp(z - end, 0, 1), as Mesa computes it."""
    if fog.end != fog.start:
        x = -1.0 / (fog.end - fog.start)
    else:
        x = 1.0
    y = -fog.end * x
    # start and end a hair apart: keep the step finite in float32
    big = float(np.finfo(np.float32).max) / 4.0
    x, y = (min(max(v, -big), big) for v in (x, y))
    return (x, y, fog.density / LN2, fog.density / math.sqrt(LN2))


def clamped_color(color: tuple[float, ...]) -> tuple[float, ...]:
    """A color as glFog(GL_FOG_COLOR) and glClearColor store it: each component
    clamped to [0, 1] when it is specified (OpenGL 2.1 sections 3.10 and 4.2.3).
    Light, material and current colors are not clamped when they are specified
    (sections 2.7 and 2.14.1); the lit colors are clamped after lighting instead."""
    return tuple(min(max(float(c), 0.0), 1.0) for c in color)


def fog_block(fog: Fog | None) -> bytes:
    if fog is None:
        return std140.FOG.pack({})
    return std140.FOG.pack({"u_fog_color": clamped_color(fog.color), "u_fog": fog_params(fog)})


@dataclass(frozen=True)
class ObjectMatrices:
    modelview: np.ndarray  # float64
    mvp: np.ndarray  # float32, formed as GL forms it
    normal: np.ndarray  # float64 3x3
    normal_scale: float


def object_matrices(obj: Object, view: np.ndarray, projection: np.ndarray) -> ObjectMatrices:
    modelview = view @ model_matrix(obj)
    try:
        nm = normal_matrix(modelview)
        scale = rescale_factor(modelview)
    except np.linalg.LinAlgError:
        # a singular modelview (a zero scale) has no inverse: its normals are zero
        nm = np.zeros((3, 3))
        scale = 1.0
    return ObjectMatrices(modelview, mul_f32(projection, modelview.astype(np.float32)), nm, scale)


def transform_block(obj: Object, m: ObjectMatrices) -> bytes:
    n4 = np.eye(4)
    n4[:3, :3] = m.normal
    return std140.TRANSFORM.pack(
        {
            "u_mvp": m.mvp,
            "u_modelview": m.modelview,
            "u_normal_matrix": n4,
            "u_color": obj.color,
            "u_normal_scale": m.normal_scale,
        }
    )
