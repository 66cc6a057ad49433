"""Phong shading lit per fragment only where that changes the 8-bit image.

``shading = "phong"`` lights every fragment (fragment.glsl). Over most of a
smooth mesh the lit color is linear enough across each triangle that
interpolating the clamped vertex colors (Gouraud shading, the same equations
of shaders/lighting.glsl evaluated at the vertices) gives the same pixels to
within one step of 8 bits. This module bounds, per triangle and for the current
view and lights, how far the two can be apart, and the renderer draws the
triangles whose bound is below :data:`TOLERANCE_LSB` with the Gouraud program
and the rest with the Phong program (``output.phong = "split"``, the default;
``"per_fragment"`` lights every fragment as before). docs/ACCURACY.md derives
the bound; in short, with barycentric weights l_i over a triangle of vertex
normals n_i (lengths len_i, as the normalize mode leaves them) and positions V_i:

- Phong lights n = (sum l_i len_i) * normalize(m), m = sum l_i n_i, at
  V = sum l_i V_i (the varyings are interpolated with the same perspective-correct
  weights in both programs, so the comparison is over the weights alone);
  Gouraud interpolates the clamped colors c_i lit at the vertices.
- The scalars the equations read are d = n . VP (VP the unit vector to the
  light) and w = n . h (h the half vector). Their departure from the
  interpolated vertex values is bounded by three terms: the renormalization
  (len - |m| <= len (1 - rho), rho^2 >= 1 - 2/3 (1 - min_ij cos(n_i, n_j))),
  the curvature of the unit-vector maps VP(V), h(V) for positional lights and
  the local viewer (|u''| <= 2/sqrt(3) / r^2, so a linear interpolation is off
  by at most E^2 / (3 sqrt(3) r^2) over a triangle of longest edge E at
  distance >= r), and the product of two linear interpolations
  (sum l_i a_i.b_i - (sum l_i a_i).(sum l_i b_i) = sum_{i<j} l_i l_j
  (a_i - a_j).(b_i - b_j), within [min(0, x)/3, max(0, x)/3]).
- max(d, 0) is 1-Lipschitz and convex (a chord gap where d changes sign);
  (w)^s is convex for s >= 1: its error is the Lipschitz constant s w^(s-1)
  times w's departure, plus the chord gap of t^s over the vertices' range
  [min w_i, max w_i], in closed form. Where the light's side changes inside the
  triangle the whole specular term counts as error.
- Per color channel the terms are summed with the light-material products as
  intervals; the per-vertex clamp to [0, 1] adds nothing where the vertices
  are all inside, all above 1 or all below 0, else the farthest overshoot;
  texture environments scale the primary's error by what they multiply it by
  (``modulate``: at most 1), the secondary color adds its own, fog mixes
  (at most 1).

Everything is conservative: where an input is outside what the bound covers
(spotlights, distance attenuation, a current color per vertex that the
material tracks, a texture combiner with dot3, multisampling, blending or
other per-fragment state under which the draw order of triangles shows,
polygons drawn as lines or points) the object is lit per fragment as before
(:func:`ineligible` says why). The bound is in float64 on the CPU, vectorized
over vertices and triangles with numpy; its cost is part of planning a frame.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..geometry.triangles import VertexArrays
from ..model.scene import PHONG_MODES, Light, Object, Scene
from ..shading.shader_key import ShaderKey
from ..shading.uniforms import ObjectMatrices
from .fragment_ops import DEFAULT as DEFAULT_FRAGMENT_OPS
from .fragment_ops import FragmentOps
from .raster import DEFAULT as DEFAULT_RASTER
from .raster import RasterOps

TOLERANCE_LSB = 0.9
"""A triangle is drawn Gouraud where the bound on |Gouraud - Phong| is below this
many steps of 8 bits (1/255): then the two 8-bit images differ by at most 1 LSB
there. The 0.1 left is for the float32 arithmetic of the two programs."""

SLACK = 2e-5
"""Added to every bound (float32 evaluation of the same equations at the vertices
and at the fragments; llvmpipe's pow and inversesqrt)."""

SIGN_MARGIN = 1e-5
"""n . VP within this of 0 at a vertex counts as either side of the light (the GPU
computes it in float32)."""

_K_UNIT = 2.0 / math.sqrt(3.0)
"""The bound on |d^2/dt^2 (x / |x|)| at |x| = 1 along a unit direction."""

__all__ = [
    "PHONG_MODES",
    "TOLERANCE_LSB",
    "Split",
    "bound_lsb",
    "ineligible",
    "plan_split",
]


@dataclass(frozen=True, eq=False)
class Split:
    """One frame's split of an object drawn Phong: ``indices`` the triangles'
    indices reordered, the first ``gouraud`` triangles to draw with
    ``gouraud_key``, the rest with the object's Phong key."""

    gouraud_key: ShaderKey
    indices: np.ndarray  # uint32, (triangles * 3,)
    gouraud: int
    triangles: int


def _texture_gain(key: ShaderKey) -> float | None:
    """How much the texture units can multiply an error of the primary color
    (None: a combiner the bound does not cover)."""
    gain = 1.0
    for unit in key.textures:
        c = unit.combine
        if c.rgb.startswith("dot3"):
            return None
        n_rgb = c.arguments()[0]
        lit = sum(
            1
            for source, operand in c.rgb_args[:n_rgb]
            if source in ("primary_color", "previous") and operand.endswith("src_color")
        )
        primary = sum(
            1
            for source, operand in c.rgb_args[:n_rgb]
            if source == "primary_color" and operand.endswith("src_color")
        )
        # previous carries the running error (unit 0's previous is the primary)
        gain = c.rgb_scale * ((lit - primary) * gain + primary * 1.0)
        gain = max(gain, 0.0)
    return gain


def ineligible(
    scene: Scene,
    obj: Object,
    key: ShaderKey,
    mesh: VertexArrays,
    fragment: FragmentOps,
    raster: RasterOps,
) -> str | None:
    """Why the object cannot be split (None: it can)."""
    if key.shading != "phong" or not key.lighting:
        return "not lit Phong"
    if scene.output.phong != "split":
        return 'output.phong = "per_fragment"'
    if key.uber:
        return "the uber-shader"
    if scene.output.samples:
        return "multisampling (fragments are shaded at pixel centers outside the triangle)"
    if raster is not DEFAULT_RASTER or mesh.mode != "triangles":
        return "not filled triangles"
    if fragment is not DEFAULT_FRAGMENT_OPS:
        return "per-fragment state under which the order of triangles shows"
    if key.vertex_color and key.color_material != "none":
        return "a color per vertex tracked by the material"
    for shape in key.lights:
        if shape.spot:
            return "a spotlight"
        if shape.attenuated:
            return "distance attenuation"
    if _texture_gain(key) is None:
        return "a dot3 texture combiner"
    return None


# --------------------------------------------------------------------- statics


@dataclass(frozen=True, eq=False)
class _MeshStatics:
    """What a mesh's triangles keep while only a similarity (rotation, uniform
    scale, translation) moves them: in object space, per triangle (F,)."""

    normals: np.ndarray  # float64 (N, 3)
    positions: np.ndarray  # float64 (N, 3)
    faces_t: np.ndarray  # intp (3, F): each triangle's vertices, corner by corner
    cos_min: np.ndarray  # the smallest cosine between two of its normals
    len_min: np.ndarray  # its normals' shortest and longest lengths
    len_max: np.ndarray
    n_diff: np.ndarray  # the largest |n_i - n_j|
    edge: np.ndarray  # the longest edge
    order: np.ndarray  # uint32 (F, 3): the mesh's indices


_STATICS: weakref.WeakKeyDictionary[VertexArrays, _MeshStatics] = weakref.WeakKeyDictionary()


def _triangle_geometry(
    normals: np.ndarray, positions: np.ndarray, faces_t: np.ndarray
) -> tuple[np.ndarray, ...]:
    """cos_min, len_min, len_max, n_diff and edge per triangle (see _MeshStatics)."""
    n = [normals[faces_t[k]] for k in range(3)]
    p = [positions[faces_t[k]] for k in range(3)]
    lens = [np.sqrt(np.einsum("ij,ij->i", v, v)) for v in n]
    unit = [v / np.where(r > 0.0, r, 1.0)[:, None] for v, r in zip(n, lens)]
    cos = [np.einsum("ij,ij->i", unit[i], unit[(i + 1) % 3]) for i in range(3)]
    diff = [np.linalg.norm(n[i] - n[(i + 1) % 3], axis=1) for i in range(3)]
    edges = [np.linalg.norm(p[i] - p[(i + 1) % 3], axis=1) for i in range(3)]

    def low(x: list) -> np.ndarray:
        return np.minimum(np.minimum(x[0], x[1]), x[2])

    def high(x: list) -> np.ndarray:
        return np.maximum(np.maximum(x[0], x[1]), x[2])

    return low(cos), low(lens), high(lens), high(diff), high(edges)


def _statics(mesh: VertexArrays) -> _MeshStatics:
    hit = _STATICS.get(mesh)
    if hit is not None:
        return hit
    normals = np.asarray(mesh.normals, np.float64)
    positions = np.asarray(mesh.positions, np.float64)
    faces_t = np.ascontiguousarray(np.asarray(mesh.indices, np.intp).reshape(-1, 3).T)
    st = _MeshStatics(
        normals,
        positions,
        faces_t,
        *_triangle_geometry(normals, positions, faces_t),
        np.ascontiguousarray(mesh.indices, np.uint32).reshape(-1, 3),
    )
    _STATICS[mesh] = st
    return st


def _similarity(m: np.ndarray) -> float | None:
    """The scale of ``m`` (3x3) where it is a rotation (or reflection) times a
    uniform scale, else None."""
    g = m.T @ m
    s2 = float(np.trace(g)) / 3.0
    if s2 <= 0.0 or np.abs(g - s2 * np.eye(3)).max() > 1e-9 * s2:
        return None
    return math.sqrt(s2)


# ---------------------------------------------------------------- the bound


def _unit_rows(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r = np.sqrt(np.einsum("ij,ij->i", v, v))
    return v / np.where(r > 0.0, r, 1.0)[:, None], r


_BINS = 4096
"""Steps of the tables that bound powers from above (:func:`_power_above`)."""


def _power_above(x: np.ndarray, p: float) -> np.ndarray:
    """An upper bound of max(x, 0)^p (p >= 0): the power at x rounded up to a step
    of 1/_BINS, from a table (a power per triangle costs more than the rest of
    the bound); exact where some x > 1."""
    if x.size == 0 or not float(x.max()) <= 1.0:  # (or NaN: propagated)
        return np.maximum(x, 0.0) ** p
    table = (np.arange(_BINS + 1, dtype=np.float64) / _BINS) ** p
    index = np.ceil(np.maximum(x, 0.0) * _BINS).astype(np.intp)
    return table.take(index)


def _min3(t: np.ndarray) -> np.ndarray:
    return np.minimum(np.minimum(t[0], t[1]), t[2])


def _max3(t: np.ndarray) -> np.ndarray:
    return np.maximum(np.maximum(t[0], t[1]), t[2])


@dataclass
class _Field:
    """A unit vector field over the triangles (VP or h): per vertex its value
    ((3,) where constant), and per triangle how far it may move from a vertex's
    value inside the triangle (``spread``) and from the interpolation of the
    vertex values (``curve``), 0 where constant; ``near`` bounds the distance to
    its center from below (the light or the eye; positional fields)."""

    vertex: np.ndarray
    spread: np.ndarray | float = 0.0
    curve: np.ndarray | float = 0.0
    near: np.ndarray | None = None


def _departure(
    t: np.ndarray, field: _Field, geo: dict[str, Any]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For x = n . u (u the field), from its vertex values gathered per corner
    (3, F): their min and max per triangle, and the interval of (Phong's x) less
    the interpolation of the vertex values:
    x_P - sum l_i x_i = (len - |m|) (n^ . u(V)) + m . (u(V) - sum l_i u_i)
    - sum_{i<j} l_i l_j (n_i - n_j) . (u_i - u_j)."""
    lo_v, hi_v = _min3(t), _max3(t)
    renorm, inv_denom, ell_max = geo["renorm"], geo["inv_denom"], geo["ell_max"]
    if np.isscalar(field.spread) and field.spread == 0.0:
        m_lo, m_hi = lo_v, hi_v
        c = 0.0
    else:
        move = ell_max * field.spread  # n_i . u(V) within this of n_i . u_i
        m_lo, m_hi = lo_v - move, hi_v + move
        c = ell_max * field.curve + geo["n_diff"] * field.spread / 3.0
    hi = renorm * np.minimum(np.maximum(m_hi, 0.0) * inv_denom, 1.0) + c
    lo = -renorm * np.minimum(np.maximum(-m_lo, 0.0) * inv_denom, 1.0) - c
    return lo_v, hi_v, lo, hi


def _power(
    s: float,
    psi_t: np.ndarray,
    lo_v: np.ndarray,
    hi_v: np.ndarray,
    i_lo: np.ndarray,
    i_hi: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """max(w_P, 0)^s - sum l_i max(w_i, 0)^s as an interval, where w_P less the
    interpolated w_i is in [i_lo, i_hi], the w_i in [lo_v, hi_v] and psi_t their
    powers per corner; and the largest value the power can take there."""
    top = np.maximum(hi_v + np.maximum(i_hi, 0.0), 0.0)
    if s >= 1.0:
        top_pow = _power_above(top, s - 1.0)
        lip = s * top_pow  # the largest slope over the range (convex)
        whole = top * top_pow
    else:
        bottom = lo_v + np.minimum(i_lo, 0.0)
        with np.errstate(divide="ignore"):
            lip = np.where(bottom > 0.0, s * np.maximum(bottom, 1e-300) ** (s - 1.0), np.inf)
        whole = top**s
    first_lo = lip * np.minimum(i_lo, 0.0)
    first_hi = lip * np.maximum(i_hi, 0.0)
    # how far the chord of the power over [lo_v, hi_v] is from it (where the
    # interpolation of the vertex powers can be, against the power of the
    # interpolation): the second derivative's bound for s >= 2, else the exact gap
    width = hi_v - lo_v
    if s == 1.0:
        gap = 0.0
    elif s >= 2.0:
        gap = 0.125 * width * width * (s - 1.0) * s * _power_above(hi_v, s - 2.0)
    else:
        a = lo_v
        b = np.maximum(hi_v, 0.0)
        pa, pb = _min3(psi_t), _max3(psi_t)
        wide = width > 1e-7
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            k = (pb - pa) / np.where(wide, width, 1.0)
            t_star = np.clip((k / s) ** (1.0 / (s - 1.0)), np.maximum(a, 0.0), b)
            gap = np.abs(pa + k * (t_star - a) - np.maximum(t_star, 0.0) ** s)
            if s > 1.0:
                narrow = width * s * b ** (s - 1.0)
            else:  # concave where every w_i > 0, else unbounded
                narrow = width * s * np.maximum(a, 1e-300) ** (s - 1.0)
                gap = np.where(a > 0.0, gap, np.inf)
        gap = np.where(wide, np.where(np.isfinite(gap), gap, np.inf), narrow)
    if s >= 1.0:  # convex: the interpolation lies above the power
        return first_lo - gap, first_hi, whole
    return first_lo, first_hi + gap, whole


def _face_bound(
    scene: Scene,
    lights: list[tuple[Light, Any, tuple[_Field, _Field]]],
    key: ShaderKey,
    obj: Object,
    back: bool,
    n_eye: np.ndarray,
    geo: dict[str, Any],
    faces_t: np.ndarray,
) -> tuple[np.ndarray, Any]:
    """Per triangle the bound on |Phong - Gouraud| of the primary and the
    secondary color (the larger over the channels) for one face."""
    material = obj.in_force(obj.back if back else obj.material)
    n_v = -n_eye if back else n_eye
    count = faces_t.shape[1]
    m_amb = np.asarray(material.ambient[:3], np.float64)
    m_dif = np.asarray(material.diffuse[:3], np.float64)
    m_spe = np.asarray(material.specular[:3], np.float64)
    base = np.asarray(material.emission[:3], np.float64) + m_amb * np.asarray(
        scene.light_model.ambient[:3], np.float64
    )
    # the unclamped vertex colors, channel by channel (3, N)
    constant = base.copy()
    prim_v = np.zeros((3, n_eye.shape[0]))
    sec_v = np.zeros_like(prim_v) if key.separate_specular else prim_v
    # per term (a light's diffuse or specular) its interval and its products
    terms: dict[str, list] = {"prim": [], "sec": []}
    shininess = float(material.shininess)
    for light, shape, (vp, hv) in lights:
        constant += np.asarray(light.ambient[:3], np.float64) * m_amb
        dif = np.asarray(light.diffuse[:3], np.float64) * m_dif
        d = n_v @ vp.vertex if vp.vertex.ndim == 1 else np.einsum("ij,ij->i", n_v, vp.vertex)
        d_lo_v, d_hi_v, i_lo, i_hi = _departure(d.take(faces_t), vp, geo)
        on_v = d > 0.0
        prim_v += dif[:, None] * np.maximum(d, 0.0)
        off = (d_hi_v < -SIGN_MARGIN) & (d_hi_v + i_hi <= 0.0)
        lit = ~off
        on = (d_lo_v > SIGN_MARGIN) & (d_lo_v + i_lo > 0.0)
        # max(d, 0) is 1-Lipschitz; where d changes sign, the chord gap of the hinge
        gap = np.maximum(d_hi_v, 0.0) * np.maximum(-d_lo_v, 0.0)
        gap /= np.maximum(d_hi_v - d_lo_v, 1e-30)
        terms["prim"].append(
            (dif, (np.minimum(i_lo, 0.0) - gap) * lit, np.maximum(i_hi, 0.0) * lit)
        )
        if not shape.specular:
            continue
        spe = np.asarray(light.specular[:3], np.float64) * m_spe
        w = n_v @ hv.vertex if hv.vertex.ndim == 1 else np.einsum("ij,ij->i", n_v, hv.vertex)
        if shininess == 0.0:  # (GL's 0^0 = 1: the power is 1 wherever the light is)
            spec_v = np.ones_like(w)
            s_lo = s_hi = np.zeros(count)
            whole: Any = np.ones(count)
        else:
            spec_v = np.maximum(w, 0.0) ** shininess
            w_lo_v, w_hi_v, j_lo, j_hi = _departure(w.take(faces_t), hv, geo)
            psi_t = spec_v.take(faces_t) if 1.0 < shininess < 2.0 else None
            s_lo, s_hi, whole = _power(shininess, psi_t, w_lo_v, w_hi_v, j_lo, j_hi)
        # lit throughout: the power's error; unlit throughout: none; else all of it
        unsure = ~(on | off)
        whole = np.minimum(whole, 1e30)
        s_lo = np.maximum(s_lo, -1e30) * on - whole * unsure
        s_hi = np.minimum(s_hi, 1e30) * on + whole * unsure
        (sec_v if key.separate_specular else prim_v)[:] += spe[:, None] * (spec_v * on_v)
        terms["sec" if key.separate_specular else "prim"].append((spe, s_lo, s_hi))
    prim_v += constant[:, None]
    e_prim = _clamped(prim_v, terms["prim"], faces_t, count)
    e_sec = _clamped(sec_v, terms["sec"], faces_t, count) if key.separate_specular else 0.0
    return e_prim, e_sec


def _clamped(f_v: np.ndarray, terms: list, faces_t: np.ndarray, count: int) -> np.ndarray:
    """The bound on |clamp(Phong) - sum l_i clamp(f_i)|, the larger over the
    channels: f_v (3, N) the unclamped vertex colors, ``terms`` the (products,
    lo, hi) whose sum is the interval of Phong's unclamped color less the
    interpolation of the f_i. The clamp is 1-Lipschitz; the interpolation of the
    clamped f_i departs from the clamp of their interpolation only where a
    channel's vertices are not all inside [0, 1], all above or all below, and then
    by at most the farthest overshoot."""
    # per vertex and channel: 0 inside [0, 1], 1 above, 2 below; 3 channels in one code
    code = np.zeros(f_v.shape[1], np.int16)
    over = np.zeros(f_v.shape[1])
    for c, weight in zip(f_v, (1, 3, 9)):
        code += (c > 1.0) * weight + (c < 0.0) * (2 * weight)
        over = np.maximum(over, np.maximum(c - 1.0, -c))
    t = code.take(faces_t)
    mixed = (t[0] != t[1]) | (t[1] != t[2])
    overshoot = mixed * _max3(over.take(faces_t))
    out = np.zeros(count)
    for ch in range(3):
        lo = np.zeros(count)
        hi = np.zeros(count)
        for product, t_lo, t_hi in terms:
            p = float(product[ch])
            if p > 0.0:
                lo += p * t_lo
                hi += p * t_hi
            elif p < 0.0:
                lo += p * t_hi
                hi += p * t_lo
        out = np.maximum(out, np.maximum(overshoot - lo, hi + overshoot))
    return np.where(np.isnan(out), np.inf, out)


def _point_field(center: np.ndarray, v_eye: np.ndarray, geo: dict[str, Any]) -> _Field:
    """The unit vectors from the vertices to ``center``: positional light's VP, or
    the eye's direction for a local viewer (center 0). With r the least distance
    from the triangle to the center (>= the vertices' least less the longest
    edge), |u(V) - u_i| <= E / r (Dunkl-Williams) and the interpolation is off by
    at most (2 / sqrt(3)) / r^2 * E^2 / 6."""
    edge, faces_t = geo["edge"], geo["faces_t"]
    to, r = _unit_rows(center[None, :] - v_eye)
    r_min = _min3(r[faces_t]) - edge
    ok = r_min > 0.0
    near = np.where(ok, r_min, 1.0)
    return _Field(
        to,
        np.where(ok, edge / near, np.inf),
        np.where(ok, _K_UNIT * edge * edge / (6.0 * near * near), np.inf),
        near,
    )


def _light_fields(
    scene: Scene, key: ShaderKey, view: np.ndarray, v_eye: np.ndarray, geo: dict[str, Any]
) -> list[tuple[Light, Any, tuple[_Field, _Field]]]:
    """Per light of the key: its VP and h fields over the vertices, with the
    triangles' bounds of how they move."""
    edge, faces_t = geo["edge"], geo["faces_t"]
    out = []
    eye = _point_field(np.zeros(3), v_eye, geo) if key.local_viewer else None
    for shape in key.lights:
        light = scene.lights[shape.index]
        p = np.asarray(light.position, np.float64)
        if light.space == "world":
            p = np.asarray(view, np.float64) @ p
        if not shape.positional:
            n = np.linalg.norm(p[:3])
            vp = _Field(p[:3] / n if n > 0.0 else p[:3])
        else:
            vp = _point_field(p[:3] / p[3], v_eye, geo)
        # h = normalize(s), s = VP + E, E the unit vector to the eye or (0, 0, 1):
        # |h(V) - h_i| <= |s(V) - s_i| / |s|_min, and its curvature
        # |h''| <= |s''| / |s| + (2 / sqrt(3)) |s'|^2 / |s|^2
        if eye is None and not shape.positional:
            vh = vp.vertex + np.array([0.0, 0.0, 1.0])
            n = np.linalg.norm(vh)
            hv = _Field(vh / n if n > 0.0 else vh)
        else:
            s_vec = vp.vertex + (eye.vertex if eye is not None else np.array([0.0, 0.0, 1.0]))
            if s_vec.ndim == 1:
                s_vec = np.broadcast_to(s_vec, v_eye.shape)
            h_dir, s_len = _unit_rows(s_vec)
            move = vp.spread + (eye.spread if eye is not None else 0.0)
            s_min = _min3(s_len[faces_t]) - move
            ok = s_min > 0.0
            s_safe = np.where(ok, s_min, 1.0)
            slope: Any = 0.0
            k_s: Any = 0.0
            for f in (vp, eye):
                if f is not None and f.near is not None:
                    slope = slope + 1.0 / f.near
                    k_s = k_s + _K_UNIT / (f.near * f.near)
            k_h = k_s / s_safe + _K_UNIT * slope * slope / (s_safe * s_safe)
            hv = _Field(
                h_dir,
                np.where(ok, move / s_safe, np.inf),
                np.where(ok, k_h * edge * edge / 6.0, np.inf),
            )
        out.append((light, shape, (vp, hv)))
    return out


def bound_lsb(
    scene: Scene,
    obj: Object,
    key: ShaderKey,
    mesh: VertexArrays,
    matrices: ObjectMatrices,
    view: np.ndarray,
) -> np.ndarray:
    """Per triangle of ``mesh`` (drawn as ``obj`` with the Phong ``key``), the bound
    on how far Gouraud's color can be from Phong's, in steps of 8 bits (float64;
    ``inf`` where nothing is bounded). Call where :func:`ineligible` is None."""
    with np.errstate(all="ignore"):  # inf and NaN mark what is unbounded
        return _bound_lsb(scene, obj, key, mesh, matrices, view)


def _bound_lsb(
    scene: Scene,
    obj: Object,
    key: ShaderKey,
    mesh: VertexArrays,
    matrices: ObjectMatrices,
    view: np.ndarray,
) -> np.ndarray:
    st = _statics(mesh)
    faces_t = st.faces_t
    mv = np.asarray(matrices.modelview, np.float64)
    nm = np.asarray(matrices.normal, np.float64)
    n_eye = st.normals @ nm.T
    if key.normalize == "normalize":
        lens = np.sqrt(np.einsum("ij,ij->i", n_eye, n_eye))
        n_eye = n_eye / np.where(lens > 0.0, lens, 1.0)[:, None]
    elif key.normalize == "rescale":
        n_eye = n_eye * matrices.normal_scale
    v_eye = st.positions @ mv[:3, :3].T + mv[:3, 3]
    scale_n = _similarity(nm)
    scale_p = _similarity(mv[:3, :3])
    if scale_n is not None and scale_p is not None:  # the object-space statics hold
        cos_min, edge = st.cos_min, st.edge * scale_p
        if key.normalize == "normalize":
            ell_min = np.where(st.len_min > 0.0, 1.0, 0.0)
            ell_max = np.where(st.len_max > 0.0, 1.0, 0.0)
            n_diff = np.sqrt(np.maximum(2.0 - 2.0 * cos_min, 0.0))
        else:
            factor = scale_n * (matrices.normal_scale if key.normalize == "rescale" else 1.0)
            ell_min, ell_max, n_diff = st.len_min * factor, st.len_max * factor, st.n_diff * factor
    else:
        cos_min, ell_min, ell_max, n_diff, edge = _triangle_geometry(n_eye, v_eye, faces_t)
    # |m| >= rho * len, rho^2 >= 1 - 2/3 (1 - cos_min); len - |m| <= len_max (1 - rho)
    rho = np.sqrt(np.maximum(1.0 - (2.0 / 3.0) * (1.0 - np.minimum(cos_min, 1.0)), 0.0))
    denom = rho * ell_min
    geo = {
        "faces_t": faces_t,
        "ell_max": ell_max,
        "inv_denom": 1.0 / np.where(denom > 0.0, denom, 1e-300),
        "renorm": ell_max * (1.0 - rho),
        "n_diff": n_diff,
        "edge": edge,
    }
    lights = _light_fields(scene, key, view, v_eye, geo)
    e_prim, e_sec = _face_bound(scene, lights, key, obj, False, n_eye, geo, faces_t)
    if key.two_side:
        b_prim, b_sec = _face_bound(scene, lights, key, obj, True, n_eye, geo, faces_t)
        e_prim, e_sec = np.maximum(e_prim, b_prim), np.maximum(e_sec, b_sec)
    gain = _texture_gain(key)
    total = (gain if gain is not None else np.inf) * e_prim + e_sec + SLACK
    bad = (ell_min <= 1e-6) | ~(cos_min > 0.0) | ~np.isfinite(total)
    return np.where(bad, np.inf, total * 255.0)


def plan_split(
    scene: Scene,
    obj: Object,
    key: ShaderKey,
    mesh: VertexArrays,
    matrices: ObjectMatrices,
    view: np.ndarray,
) -> Split:
    """This frame's :class:`Split` of the object (see :func:`bound_lsb`)."""
    st = _statics(mesh)
    bound = bound_lsb(scene, obj, key, mesh, matrices, view)
    gouraud = bound < TOLERANCE_LSB
    count = int(np.count_nonzero(gouraud))
    if count == len(gouraud) or count == 0:
        indices = st.order.reshape(-1)
    else:
        indices = np.concatenate((st.order[gouraud], st.order[~gouraud])).reshape(-1)
    return Split(replace(key, shading="gouraud"), indices, count, len(gouraud))
