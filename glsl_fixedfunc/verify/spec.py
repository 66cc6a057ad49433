"""OpenGL 2.1's lighting equations in float64 numpy, written from the specification
independently of the GLSL source.

Used by the reference rasterizer, the analytic ground truth and the tests as
the definition of what a pixel should be. Section numbers are those of the
OpenGL 2.1 specification.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.scene import Fog, Light, Material, Object, Scene
from ..model.transforms import unit


@dataclass(frozen=True)
class SpecLight:
    """A light with its position and spot direction in eye coordinates (float64)."""

    light: Light
    position: np.ndarray  # homogeneous, as transformed by the modelview (section 2.14.1)
    spot_direction: np.ndarray  # transformed by the modelview's upper-left 3x3

    @classmethod
    def from_light(cls, light: Light, view: np.ndarray) -> SpecLight:
        m = view if light.space == "world" else np.eye(4)
        p = m @ np.asarray(light.position, np.float64)
        s = m[:3, :3] @ np.asarray(light.spot_direction, np.float64)
        return cls(light, p, s)


def eye_lights(scene: Scene, view: np.ndarray) -> list[SpecLight]:
    return [SpecLight.from_light(l, view) for l in scene.lights]


_PROPERTIES = ("emission", "ambient", "diffuse", "specular")
# Section 2.14.3: the material properties each glColorMaterial mode tracks
# (written out here again, independently of the renderer's shader key).
_TRACKS: dict[str, tuple[str, ...]] = {
    "none": (),
    "ambient_and_diffuse": ("ambient", "diffuse"),
    "ambient": ("ambient",),
    "diffuse": ("diffuse",),
    "specular": ("specular",),
    "emission": ("emission",),
}


def _rgb(c: tuple[float, ...]) -> np.ndarray:
    return np.asarray(c[:3], np.float64)


def light_equation(
    scene: Scene,
    obj: Object,
    lights: list[SpecLight],
    material: Material,
    V: np.ndarray,
    n: np.ndarray,
    color: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Equation 2.2 at eye-space points ``V`` (N, 3) with normals ``n`` (N, 3):
    returns (primary RGBA, secondary RGBA), unclamped. Where the light model has
    no separate specular color, the specular term is in the primary color and
    the secondary is zero. ``color`` (N, 4): the current color at each point (a
    color array); with glColorMaterial the tracked properties are that color
    (section 2.14.3), else the object's one color stands in for them."""
    N = V.shape[0]
    m = obj.in_force(material)
    props = {k: np.tile(_rgb(getattr(m, k)), (N, 1)) for k in _PROPERTIES}
    alpha = np.full((N, 1), m.diffuse[3])
    if color is not None:
        c = np.asarray(color, np.float64)
        for k in _TRACKS[obj.color_material]:
            props[k] = c[:, :3]
        if "diffuse" in _TRACKS[obj.color_material]:
            alpha = c[:, 3:4]
    model = scene.light_model
    primary = props["emission"] + props["ambient"] * _rgb(model.ambient)
    secondary = np.zeros((N, 3))
    if model.local_viewer:
        eye_dir = unit(-V)
    else:
        eye_dir = np.tile([0.0, 0.0, 1.0], (N, 1))
    for i in scene.object_lights(obj):
        sl = lights[i]
        L = sl.light
        p = sl.position
        if p[3] != 0.0:
            to_light = p[:3] / p[3] - V
            d = np.linalg.norm(to_light, axis=1)
            VP = unit(to_light)
            att = 1.0 / (
                L.constant_attenuation + L.linear_attenuation * d + L.quadratic_attenuation * d * d
            )
        else:
            VP = np.tile(unit(p[:3]), (N, 1))
            att = np.ones(N)
        # 180 means no spotlight (table 2.10): the renderer's encoding.is_spot, written
        # again here on purpose, as every equation of this module is
        if L.spot_cutoff != 180.0:
            s = unit(sl.spot_direction)
            c = np.sum(-VP * s, axis=1)
            cos_cut = math.cos(math.radians(L.spot_cutoff))
            # The cone excludes its boundary (Mesa's comparison, documented in docs/ACCURACY.md)
            spot = np.where(c > cos_cut, np.abs(c) ** L.spot_exponent, 0.0)
        else:
            spot = np.ones(N)
        n_dot_vp = np.sum(n * VP, axis=1)
        diffuse = np.maximum(n_dot_vp, 0.0)
        h = unit(VP + eye_dir)
        n_dot_h = np.maximum(np.sum(n * h, axis=1), 0.0)
        if m.shininess == 0.0:
            power = np.ones(N)
        else:
            power = n_dot_h**m.shininess
        spec = np.where(n_dot_vp > 0.0, power, 0.0)
        k = (att * spot)[:, None]
        amb = _rgb(L.ambient) * props["ambient"]
        dif = _rgb(L.diffuse) * props["diffuse"]
        spc = _rgb(L.specular) * props["specular"]
        primary += k * (amb + diffuse[:, None] * dif)
        if model.separate_specular:
            secondary += k * spec[:, None] * spc
        else:
            primary += k * spec[:, None] * spc
    return np.hstack([primary, alpha]), np.hstack([secondary, np.zeros((N, 1))])


def eye_normals(obj: Object, modelview: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Object normals to eye space by the inverse transpose of the modelview, then
    GL_NORMALIZE or GL_RESCALE_NORMAL (section 2.11.3)."""
    mv3 = np.asarray(modelview, np.float64)[:3, :3]
    try:
        inv = np.linalg.inv(mv3)
    except np.linalg.LinAlgError:
        return np.zeros_like(normals, dtype=np.float64)
    n = np.asarray(normals, np.float64) @ inv  # (inv^T n)^T = n^T inv
    if obj.normalize == "normalize":
        n = unit(n)
    elif obj.normalize == "rescale":
        inv4 = np.linalg.inv(np.asarray(modelview, np.float64))
        f = 1.0 / math.sqrt(inv4[2, 0] ** 2 + inv4[2, 1] ** 2 + inv4[2, 2] ** 2)
        n = n * f
    return n


def fog_factor(fog: Fog, z: np.ndarray) -> np.ndarray:
    """Section 3.10's f for fog coordinate z = |z_eye|, clamped to [0, 1]."""
    z = np.asarray(z, np.float64)
    if fog.mode == "linear":
        if fog.end == fog.start:
            f = z - fog.end  # the division is undefined; Mesa's value (see uniforms.fog_params)
        else:
            f = (fog.end - z) / (fog.end - fog.start)
    elif fog.mode == "exp":
        f = np.exp(-fog.density * z)
    else:
        f = np.exp(-((fog.density * z) ** 2))
    return np.clip(f, 0.0, 1.0)


def apply_fog(fog: Fog | None, rgba: np.ndarray, z: np.ndarray) -> np.ndarray:
    """C = f C_r + (1 - f) C_f on RGB; alpha unchanged (section 3.10). C_f is
    GL_FOG_COLOR as glFog stores it: clamped to [0, 1] when it is specified."""
    if fog is None:
        return rgba
    f = fog_factor(fog, z)[:, None]
    out = rgba.copy()
    fog_color = np.clip(np.asarray(fog.color[:3], np.float64), 0.0, 1.0)
    out[:, :3] = f * rgba[:, :3] + (1.0 - f) * fog_color
    return out


def clear_color(color: tuple[float, ...]) -> np.ndarray:
    """The clear color as glClearColor stores it: clamped to [0, 1] (section 4.2.3)."""
    return np.clip(np.asarray(color, np.float64), 0.0, 1.0)


def to_unorm8(rgba: np.ndarray) -> np.ndarray:
    """Float color to 8-bit as GL converts to a fixed-point buffer (section 2.14.9)."""
    return np.floor(np.clip(rgba, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def window_image(color: np.ndarray, depth: np.ndarray, width: int, height: int):  # noqa: ANN201
    """A software renderer's result as a :class:`~glsl_fixedfunc.output.image.Image`:
    ``color`` (width * height, 4) float RGBA and ``depth`` (width * height,) in
    window order (row 0 at the bottom), quantized as GL writes an 8-bit buffer and
    flipped so that row 0 is the top."""
    from ..output.image import Image

    color_img = np.asarray(color).reshape(height, width, 4)[::-1]
    depth_img = np.asarray(depth).reshape(height, width)[::-1]
    return Image(
        to_unorm8(color_img),
        np.ascontiguousarray(depth_img, dtype=np.float32),
        np.ascontiguousarray(color_img, dtype=np.float32),
    )
