"""From the scene model to the bytes of the uniform blocks.

Light positions and spot directions are transformed here, once per frame, by
the modelview in force when they are given (OpenGL 2.1 section 2.14.1,
"GL_POSITION ... transformed by the model-view matrix"): the camera's viewing
matrix for lights in "world" space, the identity for lights in "eye" space.
User clip planes likewise, by the inverse of that modelview (section 2.12),
and then carried into clip coordinates, where Mesa's fixed-function pipeline
clips by them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..encoding import FACES, product_index, spot_cos
from ..model.scene import ClipPlane, Fog, Light, LightModel, Material, Object, Scene
from ..model.transforms import model_matrix, mul_f32, normal_matrix, rescale_factor
from . import std140

LN2 = math.log(2.0)


def _field_offsets(layout: std140.BlockLayout, prefix: str, names: tuple[str, ...]) -> tuple:
    """The float offsets of ``names`` in element 0 of an array of structs and the
    array's stride in floats (std140 keeps the stride constant)."""
    base = [layout.offset(f"{prefix}[0].{n}") // 4 for n in names]
    stride = layout.offset(f"{prefix}[1].{names[0]}") // 4 - base[0]
    return base, stride


_LIGHT_FIELDS = (
    "ambient",
    "diffuse",
    "specular",
    "position",
    "half_vector",
    "spot_direction",
    "attenuation",
)
_LIGHT_OFFSETS, _LIGHT_STRIDE = _field_offsets(std140.LIGHTS, "u_light", _LIGHT_FIELDS)
_CONSECUTIVE = _LIGHT_OFFSETS == [_LIGHT_OFFSETS[0] + 4 * k for k in range(len(_LIGHT_FIELDS))]
assert _CONSECUTIVE and _LIGHT_OFFSETS[0] == 0, "LightSource is seven vec4s from offset 0"


def _unit3(x: float, y: float, z: float) -> tuple[float, float, float]:
    n = math.sqrt(x * x + y * y + z * z)
    return (x / n, y / n, z / n) if n > 0.0 else (x, y, z)


def _light_rows(light: Light, mv: list[list[float]] | None) -> list[tuple[float, ...]]:
    """The seven vec4s of one LightSource: ``light`` under the modelview ``mv``
    (row-major, None for the identity). Plain floats: a handful of numbers, and
    a moving camera recomputes them every frame."""
    px, py, pz, pw = light.position
    sx, sy, sz = light.spot_direction
    if mv is not None:
        r0, r1, r2, r3 = mv
        px, py, pz, pw = (r[0] * px + r[1] * py + r[2] * pz + r[3] * pw for r in (r0, r1, r2, r3))
        # the spot direction is transformed by the upper-left 3x3 of the modelview
        sx, sy, sz = (r[0] * sx + r[1] * sy + r[2] * sz for r in (r0, r1, r2))
    if pw == 0.0:
        position = (*_unit3(px, py, pz), 0.0)
    else:
        position = (px / pw, py / pw, pz / pw, 1.0)
    half = (*_unit3(position[0], position[1], position[2] + 1.0), 0.0)
    return [
        light.ambient,
        light.diffuse,
        light.specular,
        position,
        half,
        (*_unit3(sx, sy, sz), spot_cos(light.spot_cutoff)),
        (
            light.constant_attenuation,
            light.linear_attenuation,
            light.quadratic_attenuation,
            light.spot_exponent,
        ),
    ]


def lights_block(scene: Scene, view: np.ndarray) -> bytes:
    """The Lights block: every light's colors, its eye-space position (divided by
    w, or the unit direction for w = 0), the half vector of a directional light
    for an infinite viewer, the unit eye-space spot direction with cos(cutoff)
    (-1 for no spotlight) and the attenuation factors with the spot exponent.
    Lights in "world" space are given under the camera's viewing matrix, lights
    in "eye" space under the identity."""
    buf = np.zeros((std140.LIGHTS.size // 4 // _LIGHT_STRIDE, _LIGHT_STRIDE), np.float32)
    if scene.lights:
        mv = np.asarray(view, dtype=np.float64).tolist()
        rows = [
            _light_rows(light, mv if light.space == "world" else None) for light in scene.lights
        ]
        n = len(rows)
        buf[:n].reshape(n, len(_LIGHT_FIELDS), 4)[:] = rows
    return buf.tobytes()


NO_CLIP_PLANES = bytes(std140.CLIP_PLANES.size)
"""The ClipPlanes block of a scene without user clip planes (GL's initial
equations, all 0)."""


def _inverse(m: np.ndarray) -> np.ndarray:
    """``m``'s inverse in float64; the identity where ``m`` is singular, as Mesa
    keeps it for a matrix it cannot invert (GL leaves the result undefined)."""
    try:
        return np.linalg.inv(np.asarray(m, dtype=np.float64))
    except np.linalg.LinAlgError:
        return np.eye(4)


def eye_plane(plane: ClipPlane, view: np.ndarray) -> np.ndarray:
    """The plane's equation in eye coordinates, float64: (p1 p2 p3 p4) M^-1 with M
    the modelview current at glClipPlane (section 2.12), the viewing matrix for a
    plane in "world" space, the identity for one in "eye" space. A point is kept
    where this dotted with its eye coordinates is >= 0."""
    p = np.asarray(plane.equation, dtype=np.float64)
    return p if plane.space == "eye" else p @ _inverse(view)


def clip_planes_block(scene: Scene, view: np.ndarray, projection: np.ndarray) -> bytes:
    """The ClipPlanes block: each plane of ``scene.clip_planes`` in clip coordinates,
    :func:`eye_plane` times P^-1 in float64 and rounded to float32, at its index;
    zeros beyond them. Since clip = P eye, its dot product with a vertex's clip
    coordinates is the eye-space distance of section 2.12; it is taken with the
    clip coordinates because Mesa's fixed-function pipeline clips so (the plane
    carried by the inverse projection on the CPU, the distance formed from the
    clipped position), and so do the vertices the clipper makes of it."""
    if not scene.clip_planes:
        return NO_CLIP_PLANES
    buf = np.zeros((std140.CLIP_PLANES.size // 16, 4), np.float32)
    inverse_projection = _inverse(projection)
    for i, plane in enumerate(scene.clip_planes):
        buf[i] = eye_plane(plane, view) @ inverse_projection
    return buf.tobytes()


_MATERIAL_FIELDS = ("emission", "ambient", "diffuse", "specular", "shininess")
_FRONT = [std140.MATERIALS.offset(f"u_front.{n}") // 4 for n in _MATERIAL_FIELDS]
_BACK = [std140.MATERIALS.offset(f"u_back.{n}") // 4 for n in _MATERIAL_FIELDS]


def _put_material(buf: np.ndarray, offsets: list[int], m: Material) -> None:
    for off, name in zip(offsets[:4], _MATERIAL_FIELDS[:4]):
        buf[off : off + 4] = getattr(m, name)
    buf[offsets[4]] = m.shininess


def materials_block(obj: Object) -> bytes:
    """The front and back materials in force (after glColorMaterial)."""
    buf = np.zeros(std140.MATERIALS.size // 4, np.float32)
    _put_material(buf, _FRONT, obj.in_force(obj.material))
    _put_material(buf, _BACK, obj.in_force(obj.back))
    return buf.tobytes()


_PRODUCT_NAMES = ("ambient", "diffuse", "specular")
_PRODUCT_BASE = [std140.PRODUCTS.offset(f"u_{n}_product[0]") // 4 for n in _PRODUCT_NAMES]
_PRODUCT_COUNT = std140.PRODUCTS.size // 4 // len(_PRODUCT_NAMES) // 4
assert _PRODUCT_BASE == [k * _PRODUCT_COUNT * 4 for k in range(3)], "three vec4 arrays"


def products_block(scene: Scene, obj: Object) -> bytes:
    """Acli*Acm, Dcli*Dcm and Scli*Scm for every light and face, multiplied in float32
    as GL's implementations form them on the CPU (OpenGL 2.1 equation 2.2's
    light-material products), at :func:`~glsl_fixedfunc.encoding.product_index`."""
    buf = np.zeros((len(_PRODUCT_NAMES), _PRODUCT_COUNT, 4), np.float32)
    lights = scene.lights
    if lights:
        n = len(lights)
        # (light, product, rgba) times (face, product, rgba), one float32 multiply each
        lc = np.array(
            [(light.ambient, light.diffuse, light.specular) for light in lights], np.float32
        )
        faces = [obj.in_force(m) for m in (obj.material, obj.back)]
        mc = np.array([(m.ambient, m.diffuse, m.specular) for m in faces], np.float32)
        products = lc[None, :, :, :] * mc[:, None, :, :]  # (face, light, product, rgba)
        for face in range(len(FACES)):
            k = product_index(face, 0)  # the face's lights are consecutive
            buf[:, k : k + n] = products[face].transpose(1, 0, 2)
    return buf.tobytes()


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
    """A color as glFog(GL_FOG_COLOR), glClearColor and glTexEnv(GL_TEXTURE_ENV_COLOR)
    store it: each component clamped to [0, 1] when it is specified (OpenGL 2.1
    sections 3.10, 4.2.3 and 3.8.13).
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
        if (modelview[3] == (0.0, 0.0, 0.0, 1.0)).all():
            # affine: the 4x4 inverse's upper-left 3x3 is the 3x3's inverse, so one
            # inverse gives both the normal matrix and GL_RESCALE_NORMAL's factor
            inv = np.linalg.inv(modelview[:3, :3])
            nm = inv.T
            s = float(inv[2, 0] ** 2 + inv[2, 1] ** 2 + inv[2, 2] ** 2)
            scale = 1.0 / math.sqrt(s) if s > 0.0 else 1.0
        else:
            nm = normal_matrix(modelview)
            scale = rescale_factor(modelview)
    except np.linalg.LinAlgError:
        # a singular modelview (a zero scale) has no inverse: its normals are zero
        nm = np.zeros((3, 3))
        scale = 1.0
    return ObjectMatrices(modelview, mul_f32(projection, modelview.astype(np.float32)), nm, scale)


_TRANSFORM = {
    name: std140.TRANSFORM.offset(name) // 4
    for name in (
        "u_mvp",
        "u_modelview",
        "u_normal_matrix",
        "u_color",
        "u_normal_scale",
        "u_alpha_ref",
    )
}


def transform_block(obj: Object, m: ObjectMatrices) -> bytes:
    """The matrices column-major (std140 mat4s), the current color, the
    GL_RESCALE_NORMAL factor and the alpha test's reference, clamped to [0, 1] as
    glAlphaFunc clamps it (section 4.1.4); the normal matrix's 3x3 in a mat4 with
    0 0 0 1."""
    buf = np.zeros(std140.TRANSFORM.size // 4, np.float32)
    t = _TRANSFORM
    buf[t["u_mvp"] : t["u_mvp"] + 16] = m.mvp.T.ravel()
    buf[t["u_modelview"] : t["u_modelview"] + 16] = m.modelview.T.ravel()
    n4 = np.eye(4)
    n4[:3, :3] = m.normal
    buf[t["u_normal_matrix"] : t["u_normal_matrix"] + 16] = n4.T.ravel()
    buf[t["u_color"] : t["u_color"] + 4] = obj.color
    buf[t["u_normal_scale"]] = m.normal_scale
    buf[t["u_alpha_ref"]] = min(max(obj.alpha_ref, 0.0), 1.0)
    return buf.tobytes()


_UNIT_STRIDE = std140.TEXTURE_UNITS.offset("u_unit[1].matrix") // 4
_UNIT_FIELDS = {
    name: std140.TEXTURE_UNITS.offset(f"u_unit[0].{name}") // 4
    for name in ("matrix", "object_plane[0]", "eye_plane[0]", "env_color", "lod")
}


def texture_unit_plane(plane: tuple[float, ...], space: str, view: np.ndarray) -> np.ndarray:
    """A texgen eye plane in eye coordinates, float64: (p1 p2 p3 p4) M^-1 with M the
    modelview current at glTexGen (section 2.11.4), the viewing matrix for a plane
    in "world" space, the identity for one in "eye" space (as for clip planes)."""
    p = np.asarray(plane, dtype=np.float64)
    return p if space == "eye" else p @ _inverse(view)


def texture_units_block(obj: Object, view: np.ndarray) -> bytes:
    """The TextureUnits block of ``obj``'s units (sections 2.11.2, 2.11.4, 3.8.8,
    3.8.13): each unit's texture matrix (column-major), object and eye planes,
    environment color clamped to [0, 1] as glTexEnv clamps it, and its bias;
    zeros for units without a texture."""
    buf = np.zeros(std140.TEXTURE_UNITS.size // 4, np.float32)
    for unit, tex in obj.units():
        base = unit * _UNIT_STRIDE
        at = {k: base + v for k, v in _UNIT_FIELDS.items()}
        buf[at["matrix"] : at["matrix"] + 16] = np.asarray(tex.matrix, np.float64).T.ravel()
        planes = np.asarray(tex.object_planes, np.float64)
        buf[at["object_plane[0]"] : at["object_plane[0]"] + 16] = planes.ravel()
        eye = [texture_unit_plane(p, tex.eye_plane_space, view) for p in tex.eye_planes]
        buf[at["eye_plane[0]"] : at["eye_plane[0]"] + 16] = np.concatenate(eye)
        buf[at["env_color"] : at["env_color"] + 4] = clamped_color(tex.env_color)
        buf[at["lod"]] = tex.lod_bias
    return buf.tobytes()
