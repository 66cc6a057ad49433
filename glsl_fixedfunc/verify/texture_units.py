"""Texture units for the float64 reference rasterizer, written from the OpenGL 2.1
specification independently of the renderer.

What :mod:`glsl_fixedfunc.verify.reference` applies to each fragment of an
object with textures, unit by unit in unit order (section 3.8.13's chain: a
unit's result is the next unit's "previous" color, unit 0's previous is the
fragment's primary color):

- texture coordinates per vertex (section 2.11.4, glTexGen; section 2.11.2, the
  texture matrix): (s, t) from the unit's set of the mesh's coordinates, r = 0,
  q = 1, each coordinate with a texgen mode generated instead, then the texture
  matrix; interpolated perspective-correctly per fragment like any attribute,
  with their window-space derivatives (from the derivatives of the
  barycentric weights, exact at the pixel center: this reference does not form
  them from 2 x 2 quads as rasterizers do);
- the lookup: s / q, t / q (and r / q) per fragment; cube maps (section
  3.8.6, table 3.20) pick the face of the major axis and its (s, t); the level
  of detail lambda from the derivatives (section 3.8.8, equations 3.18-3.20),
  with GL_TEXTURE_LOD_BIAS, GL_TEXTURE_MIN_LOD and _MAX_LOD; the switch
  between magnification and minification at c (section 3.8.9); the six
  minification filters and the two magnification filters on the levels
  between GL_TEXTURE_BASE_LEVEL and GL_TEXTURE_MAX_LEVEL (section 3.8.8,
  "Mipmapping"), explicit levels or levels generated with a 2 x 2 box filter
  (section 3.8.9, "Automatic Mipmap Generation"); the wrap modes (section
  3.8.7) with GL_CLAMP's and GL_CLAMP_TO_BORDER's border texels taken from
  GL_TEXTURE_BORDER_COLOR (the images have no border of their own: section
  3.8.8's "border texels" of a texture of border width 0);
- the texture environment (section 3.8.13): the classic modes per base
  internal format from tables 3.22 and 3.23 as the specification words them
  (not as combiners, as the renderer restates them), GL_COMBINE from tables
  3.24-3.27 with ARB_texture_env_crossbar's sources (a unit without a
  texture gives (0, 0, 0, 0), as Mesa gives it; the specification leaves it
  undefined).

Where the specification leaves a choice to the implementation the project's
choice is taken, and said so where it is made: GL_DECAL on formats other than
RGB and RGBA (undefined) keeps the previous color; generated mip levels are made
from level 0, whatever GL_TEXTURE_BASE_LEVEL says.

Nothing here comes from the renderer: not ``model.texturing.derived_combine``,
the shaders, the texture cache or the uniform packing. The scene model
(:class:`~glsl_fixedfunc.model.texturing.Texture`, ``Object.units()``) is read,
and the texels come from :func:`~glsl_fixedfunc.geometry.textures.unit_texels`
(the images as GL stores them per base format).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.textures import unit_texels
from ..geometry.triangles import VertexArrays
from ..model.scene import Object
from ..model.texturing import Texture
from . import spec

MAX_TEXTURE_LOD_BIAS = 16.0
"""GL_MAX_TEXTURE_LOD_BIAS (section 3.8.8 clamps the bias to +-this): llvmpipe's
value; the specification asks for at least 2."""


def _clamp01(c: tuple[float, ...]) -> np.ndarray:
    """A color as glTexEnv / glTexParameter store it: clamped to [0, 1] (section
    3.8.13 for GL_TEXTURE_ENV_COLOR; the renderer clamps the border color the
    same way, which llvmpipe's own clamp makes no difference to for 8-bit textures)."""
    return np.clip(np.asarray(c, np.float64), 0.0, 1.0)


# ------------------------------------------------------------ coordinates


def vertex_coordinates(
    obj: Object,
    tex: Texture,
    mesh: VertexArrays,
    modelview: np.ndarray,
    view: np.ndarray,
) -> np.ndarray:
    """Unit ``tex``'s texture coordinates (s, t, r, q) per vertex, (V, 4) float64:
    the mesh's set ``tex.uv_set`` with r = 0 and q = 1 (GL's current texture
    coordinate), each generated coordinate replaced (section 2.11.4), then the
    texture matrix (section 2.11.2). The renderer forms the same equations on
    its own in vertex.glsl's texture_coords (the project's rule: repeated here
    from the specification, not shared)."""
    V = mesh.positions.shape[0]
    tc = np.zeros((V, 4))
    tc[:, 3] = 1.0
    if tex.reads_coordinates:
        uv = mesh.uv if tex.uv_set == 0 else getattr(mesh, f"uv{tex.uv_set}")
        assert uv is not None
        tc[:, :2] = np.asarray(uv, np.float64)
    modes = tex.texgens
    if any(m != "none" for m in modes):
        obj_pos = np.hstack([mesh.positions.astype(np.float64), np.ones((V, 1))])
        eye = obj_pos @ np.asarray(modelview, np.float64).T
        # the eye normal as the normalize mode leaves it (as for lighting)
        n = spec.eye_normals(obj, modelview, mesh.normals.astype(np.float64))
        u = eye[:, :3] / np.linalg.norm(eye[:, :3], axis=1, keepdims=True)
        r = u - 2.0 * n * (n * u).sum(axis=1, keepdims=True)
        m = 2.0 * np.sqrt(r[:, 0] ** 2 + r[:, 1] ** 2 + (r[:, 2] + 1.0) ** 2)
        # eye planes: p' = p M^-1, M the modelview when glTexGen was called (the
        # viewing matrix for "world" planes, the identity for "eye" planes)
        carry = np.linalg.inv(view) if tex.eye_plane_space == "world" else np.eye(4)
        for c, mode in enumerate(modes):
            if mode == "object_linear":
                tc[:, c] = obj_pos @ np.asarray(tex.object_planes[c], np.float64)
            elif mode == "eye_linear":
                tc[:, c] = eye @ (np.asarray(tex.eye_planes[c], np.float64) @ carry)
            elif mode == "sphere_map":  # s and t alone (TEXGEN_ALLOWED)
                tc[:, c] = r[:, c] / m + 0.5
            elif mode == "normal_map":
                tc[:, c] = n[:, c]
            elif mode == "reflection_map":
                tc[:, c] = r[:, c]
    return tc @ np.asarray(tex.matrix, np.float64).T


# ------------------------------------------------------------ mip levels


def box_level(image: np.ndarray) -> np.ndarray:
    """The next mip level of ``image`` (H, W, 4) uint8: each texel the mean of the
    2 x 2 texels it covers (section 3.8.9: "a 2 x 2 box filter" is the
    recommended one), rounded to 8 bits; a dimension of 1 stays 1 and the
    other is averaged in pairs (1 x 2 boxes). An odd dimension > 1 drops its last
    row or column (the specification leaves odd sizes to the implementation)."""
    a = image.astype(np.float64)
    h, w = a.shape[:2]
    if h > 1:
        a = 0.5 * (a[0 : h // 2 * 2 : 2] + a[1 : h // 2 * 2 : 2])
    if w > 1:
        a = 0.5 * (a[:, 0 : w // 2 * 2 : 2] + a[:, 1 : w // 2 * 2 : 2])
    return np.floor(a + 0.5).astype(np.uint8)


def mip_chain(level0: np.ndarray) -> list[np.ndarray]:
    """Level 0 and every level generated from it down to 1 x 1."""
    levels = [level0]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        levels.append(box_level(levels[-1]))
    return levels


@dataclass(frozen=True)
class UnitImages:
    """A unit's texels as floats in [0, 1], row 0 at t = 0: ``levels[k]`` is the
    list of mip levels (level 0 first) of face k (one face for a 2D texture,
    six in CUBE_FACES order for a cube map)."""

    target: str
    base_format: str
    faces: tuple[tuple[np.ndarray, ...], ...]


def unit_images(obj: Object, unit: int) -> UnitImages:
    """What unit ``unit`` samples: its explicit levels, or where its minification
    filter reads mip levels and none are given, the levels generated from level
    0 (the renderer's order: glGenerateMipmap before GL_TEXTURE_BASE_LEVEL is
    set, so from level 0)."""
    tex = obj.textures[unit]
    assert tex is not None
    texels = unit_texels(obj, unit)
    if texels.target == "cube":
        # the faces are given to GL top row first (texels hold them bottom row
        # first): GL's row 0, t = 0, is the file's top row
        images = [img[::-1] for img in texels.images]
        faces = [mip_chain(img) if tex.mipmapped else [img] for img in images]
    else:
        given = list(texels.images)
        faces = [given if texels.explicit_levels or not tex.mipmapped else mip_chain(given[0])]
    return UnitImages(
        texels.target,
        texels.base_format,
        tuple(tuple(level.astype(np.float64) / 255.0 for level in f) for f in faces),
    )


# ------------------------------------------------------------ sampling


def wrap_coordinate(s: np.ndarray, size: int, wrap: str) -> np.ndarray:
    """Section 3.8.7: s after TEXTURE_WRAP: repeat takes the fraction; mirrored
    repeat the fraction, reflected where the integer part is odd, then clamped as
    clamp to edge; clamp to [0, 1]; clamp to edge to [1 / 2N, 1 - 1 / 2N]; clamp to
    border to [-1 / 2N, 1 + 1 / 2N]."""
    half = 0.5 / size
    if wrap == "repeat":
        return s - np.floor(s)
    if wrap == "mirrored_repeat":
        f = s - np.floor(s)
        return np.clip(np.where(np.floor(s) % 2 == 1, 1.0 - f, f), half, 1.0 - half)
    if wrap == "clamp":
        return np.clip(s, 0.0, 1.0)
    if wrap == "clamp_to_border":
        return np.clip(s, -half, 1.0 + half)
    return np.clip(s, half, 1.0 - half)  # clamp_to_edge


def _index(i: np.ndarray, size: int, wrap: str) -> tuple[np.ndarray, np.ndarray]:
    """A texel index in range, and whether it is a border texel (section 3.8.8:
    indices outside the image under GL_CLAMP and GL_CLAMP_TO_BORDER read the
    border color; repeat takes them modulo the size; the other modes' coordinates
    keep them in range, clamped against rounding)."""
    if wrap == "repeat":
        return np.mod(i, size), np.zeros(i.shape, bool)
    border = (
        (i < 0) | (i >= size) if wrap in ("clamp", "clamp_to_border") else np.zeros(i.shape, bool)
    )
    return np.clip(i, 0, size - 1), border


def _fetch(
    image: np.ndarray, i: np.ndarray, j: np.ndarray, wraps: tuple[str, str], border: np.ndarray
) -> np.ndarray:
    H, W = image.shape[:2]
    ii, bi = _index(i, W, wraps[0])
    jj, bj = _index(j, H, wraps[1])
    out = image[jj, ii]
    outside = bi | bj
    if outside.any():
        out = np.where(outside[:, None], border, out)
    return out


def sample_level(
    image: np.ndarray,
    s: np.ndarray,
    t: np.ndarray,
    filter: str,
    wraps: tuple[str, str],
    border: np.ndarray,
) -> np.ndarray:
    """One level's texel at (s, t) (section 3.8.8): GL_NEAREST the texel that
    contains u = s' W, v = t' H (s', t' wrapped; under GL_CLAMP s' = 1 takes the
    last texel, equation 3.21's special case); GL_LINEAR the four texels whose
    centers (at half-integers) surround (u, v), weighted by the fractions of
    u - 1/2 and v - 1/2."""
    H, W = image.shape[:2]
    u = wrap_coordinate(s, W, wraps[0]) * W
    v = wrap_coordinate(t, H, wraps[1]) * H
    if filter == "nearest":
        i = np.floor(u).astype(np.int64)
        j = np.floor(v).astype(np.int64)
        if wraps[0] == "clamp":
            i = np.minimum(i, W - 1)
        if wraps[1] == "clamp":
            j = np.minimum(j, H - 1)
        return _fetch(image, i, j, wraps, border)
    u0 = np.floor(u - 0.5)
    v0 = np.floor(v - 0.5)
    a = (u - 0.5 - u0)[:, None]
    b = (v - 0.5 - v0)[:, None]
    i0 = u0.astype(np.int64)
    j0 = v0.astype(np.int64)
    return (
        (1 - a) * (1 - b) * _fetch(image, i0, j0, wraps, border)
        + a * (1 - b) * _fetch(image, i0 + 1, j0, wraps, border)
        + (1 - a) * b * _fetch(image, i0, j0 + 1, wraps, border)
        + a * b * _fetch(image, i0 + 1, j0 + 1, wraps, border)
    )


def switch_point(tex: Texture) -> float:
    """Section 3.8.9's c, the level of detail at which minification begins: 0.5
    where the magnification filter is GL_LINEAR and the minification filter
    GL_NEAREST_MIPMAP_NEAREST or GL_NEAREST_MIPMAP_LINEAR ("to ensure that a
    minified texture does not appear sharper than a magnified texture"), else 0."""
    min_filter, mag_filter = tex.filters
    nearest_mip = min_filter in ("nearest_mipmap_nearest", "nearest_mipmap_linear")
    return 0.5 if mag_filter == "linear" and nearest_mip else 0.0


def level_of_detail(tex: Texture, rho: np.ndarray) -> np.ndarray:
    """Lambda (section 3.8.8): log2 of the scale factor rho, plus the bias (clamped
    to +-MAX_TEXTURE_LOD_BIAS), clamped to [GL_TEXTURE_MIN_LOD, _MAX_LOD].
    rho = 0 (no change of the coordinates across the pixel) is -inf: magnified."""
    bias = min(max(tex.lod_bias, -MAX_TEXTURE_LOD_BIAS), MAX_TEXTURE_LOD_BIAS)
    with np.errstate(divide="ignore"):
        lam = np.log2(rho) + bias
    return np.clip(lam, tex.min_lod, tex.max_lod)


def sample_face(
    tex: Texture,
    levels: tuple[np.ndarray, ...],
    s: np.ndarray,
    t: np.ndarray,
    ds: np.ndarray,
    dt: np.ndarray,
) -> np.ndarray:
    """The texture value at (s, t) of a 2D image (or one cube face) with mip levels
    ``levels`` (level 0 first), ``ds``, ``dt`` (n, 2) the derivatives of s and t
    with respect to window x and y (section 3.8.8).

    rho = max over x and y of the length of (du/dx, dv/dx) (equation 3.20, the
    exact length, not one of the approximations it allows), u = s w_b and
    v = t h_b on the base level; lambda <= c magnifies (GL_TEXTURE_MAG_FILTER on
    the base level), else GL_TEXTURE_MIN_FILTER: GL_NEAREST and GL_LINEAR on the
    base level, the mipmap filters on level d (or levels d1 and d2 blended by
    frac(lambda)) between the base level and q = min(p, GL_TEXTURE_MAX_LEVEL),
    p = floor(log2(max(w_b, h_b))) + base (and no further than the levels there
    are)."""
    min_filter, mag_filter = tex.filters
    wraps = tex.wraps[:2]
    border = _clamp01(tex.border_color)
    base = min(tex.base_level, len(levels) - 1)
    hb, wb = levels[base].shape[:2]
    rho = np.maximum(np.hypot(ds[:, 0] * wb, dt[:, 0] * hb), np.hypot(ds[:, 1] * wb, dt[:, 1] * hb))
    lam = level_of_detail(tex, rho)
    out = np.empty((s.size, 4))
    mag = lam <= switch_point(tex)
    if mag.any():
        out[mag] = sample_level(levels[base], s[mag], t[mag], mag_filter, wraps, border)
    mi = ~mag
    if not mi.any():
        return out
    if min_filter in ("nearest", "linear"):
        out[mi] = sample_level(levels[base], s[mi], t[mi], min_filter, wraps, border)
        return out
    p = int(math.floor(math.log2(max(wb, hb)))) + base
    q = min(p, tex.max_level, len(levels) - 1)
    within = min_filter.split("_mipmap_")[0]
    lm = lam[mi]
    sm, tm = s[mi], t[mi]
    if min_filter.endswith("_mipmap_nearest"):
        d = np.where(
            lm <= 0.5,
            base,
            np.where(base + lm <= q + 0.5, base + np.ceil(lm + 0.5) - 1, q),
        ).astype(np.int64)
        res = np.empty((lm.size, 4))
        for level in np.unique(d):
            k = d == level
            res[k] = sample_level(levels[level], sm[k], tm[k], within, wraps, border)
        out[mi] = res
        return out
    top = base + lm >= q
    d1 = np.where(top, q, np.floor(base + lm)).astype(np.int64)
    d2 = np.where(top, q, d1 + 1)
    f = np.where(top, 0.0, lm - np.floor(lm))[:, None]
    t1 = np.empty((lm.size, 4))
    t2 = np.empty((lm.size, 4))
    for level in np.unique(np.concatenate([d1, d2])):
        for d, tau in ((d1, t1), (d2, t2)):
            k = d == level
            if k.any():
                tau[k] = sample_level(levels[level], sm[k], tm[k], within, wraps, border)
    out[mi] = (1.0 - f) * t1 + f * t2
    return out


CUBE_AXES = (
    # face (CUBE_FACES order), major axis, its sign, sc = sign_s * axis_s, tc = sign_t * axis_t
    (0, 0, 1.0, (2, -1.0), (1, -1.0)),  # +x: sc = -rz, tc = -ry
    (1, 0, -1.0, (2, 1.0), (1, -1.0)),  # -x: sc = +rz, tc = -ry
    (2, 1, 1.0, (0, 1.0), (2, 1.0)),  # +y: sc = +rx, tc = +rz
    (3, 1, -1.0, (0, 1.0), (2, -1.0)),  # -y: sc = +rx, tc = -rz
    (4, 2, 1.0, (0, 1.0), (1, -1.0)),  # +z: sc = +rx, tc = -ry
    (5, 2, -1.0, (0, -1.0), (1, -1.0)),  # -z: sc = -rx, tc = -ry
)
"""Table 3.20 (section 3.8.6): the face of each major axis direction and its sc, tc."""


def cube_faces(d: np.ndarray, dd: np.ndarray) -> tuple[np.ndarray, ...]:
    """Face selection (section 3.8.6) for directions ``d`` (n, 3) with window-space
    derivatives ``dd`` (n, 2, 3): the face index (CUBE_FACES order), s and t
    ((sc / |ma| + 1) / 2, (tc / |ma| + 1) / 2) and their derivatives (n, 2) (the
    derivative of the face's own coordinates, the face held). Of equal magnitudes
    x goes before y before z (the specification leaves ties open)."""
    a = np.abs(d)
    axis = np.where(
        (a[:, 0] >= a[:, 1]) & (a[:, 0] >= a[:, 2]), 0, np.where(a[:, 1] >= a[:, 2], 1, 2)
    )
    rows = np.arange(d.shape[0])
    ma = d[rows, axis]
    face = 2 * axis + (ma < 0)
    s = np.empty(d.shape[0])
    t = np.empty(d.shape[0])
    ds = np.empty((d.shape[0], 2))
    dt = np.empty((d.shape[0], 2))
    for f, ax, _sign, (si, ss), (ti, ts) in CUBE_AXES:
        k = face == f
        if not k.any():
            continue
        m = np.abs(d[k, ax])
        dm = np.sign(d[k, ax])[:, None] * dd[k, :, ax]
        sc, tc = ss * d[k, si], ts * d[k, ti]
        dsc, dtc = ss * dd[k, :, si], ts * dd[k, :, ti]
        s[k] = 0.5 * (sc / m + 1.0)
        t[k] = 0.5 * (tc / m + 1.0)
        ds[k] = 0.5 * (dsc * m[:, None] - sc[:, None] * dm) / (m * m)[:, None]
        dt[k] = 0.5 * (dtc * m[:, None] - tc[:, None] * dm) / (m * m)[:, None]
    return face, s, t, ds, dt


def sample_unit(tex: Texture, images: UnitImages, tc: np.ndarray, dtc: np.ndarray) -> np.ndarray:
    """The unit's texel (n, 4) at fragment coordinates ``tc`` (n, 4) (s, t, r, q
    interpolated) with their derivatives ``dtc`` (n, 2, 4): s / q and t / q for a
    2D texture, (s, t, r) / q the direction into a cube map (section 3.8; the
    derivatives of the quotients by the quotient rule)."""
    q = tc[:, 3:4]
    coords = tc[:, :3] / q
    dcoords = (dtc[:, :, :3] * q[:, None] - tc[:, None, :3] * dtc[:, :, 3:4]) / (q * q)[:, None]
    if images.target == "2d":
        return sample_face(
            tex, images.faces[0], coords[:, 0], coords[:, 1], dcoords[:, :, 0], dcoords[:, :, 1]
        )
    face, s, t, ds, dt = cube_faces(coords, dcoords)
    out = np.empty((tc.shape[0], 4))
    for f in np.unique(face):
        k = face == f
        out[k] = sample_face(tex, images.faces[f], s[k], t[k], ds[k], dt[k])
    return out


# ------------------------------------------------------------ environments


def classic_env(
    env: str, base_format: str, cp: np.ndarray, texel: np.ndarray, env_color: tuple
) -> np.ndarray:
    """Tables 3.22 (GL_REPLACE, GL_MODULATE, GL_DECAL) and 3.23 (GL_BLEND, GL_ADD):
    the previous color Cp, Ap with the texture's components per base format
    (Lt and It its red, At its alpha, Ct its RGB) and the environment color Cc,
    Ac (clamped, as glTexEnv stores it). GL_ADD's sums are clamped (section
    3.8.13). GL_DECAL on alpha, luminance, luminance-alpha and intensity
    textures is undefined; the project keeps the previous color there (as Mesa
    does)."""
    cc = _clamp01(env_color)
    Cp, Ap = cp[:, :3], cp[:, 3]
    L = texel[:, 0:1]  # Lt and It: a luminance or intensity texel's (L, L, L, .)
    At = texel[:, 3]
    Ct = texel[:, :3]
    fmt = base_format
    C = Cp.copy()
    A = Ap.copy()
    color_of = {"luminance": L, "luminance_alpha": L, "intensity": L, "rgb": Ct, "rgba": Ct}
    has_alpha = fmt in ("alpha", "luminance_alpha", "rgba")
    Tc = color_of.get(fmt)
    if env == "replace":
        if Tc is not None:
            C = np.broadcast_to(Tc, Cp.shape).copy()
        if has_alpha:
            A = At.copy()
        elif fmt == "intensity":
            A = L[:, 0].copy()
    elif env == "modulate":
        if Tc is not None:
            C = Cp * Tc
        if has_alpha:
            A = Ap * At
        elif fmt == "intensity":
            A = Ap * L[:, 0]
    elif env == "decal":
        if fmt == "rgb":
            C = Ct.copy()
        elif fmt == "rgba":
            C = Cp * (1.0 - At[:, None]) + Ct * At[:, None]
    elif env == "blend":
        if Tc is not None:
            C = Cp * (1.0 - Tc) + cc[:3] * Tc
        if has_alpha:
            A = Ap * At
        elif fmt == "intensity":
            A = Ap * (1.0 - L[:, 0]) + cc[3] * L[:, 0]
    else:  # add
        if Tc is not None:
            C = np.minimum(Cp + Tc, 1.0)
        if has_alpha:
            A = Ap * At
        elif fmt == "intensity":
            A = np.minimum(Ap + L[:, 0], 1.0)
    return np.hstack([C, A[:, None]])


def _rgb_operand(c: np.ndarray, operand: str) -> np.ndarray:
    """Table 3.26."""
    if operand == "src_color":
        return c[:, :3]
    if operand == "one_minus_src_color":
        return 1.0 - c[:, :3]
    a = c[:, 3:4] * np.ones((1, 3))
    return a if operand == "src_alpha" else 1.0 - a


def _alpha_operand(c: np.ndarray, operand: str) -> np.ndarray:
    """Table 3.27."""
    return c[:, 3] if operand == "src_alpha" else 1.0 - c[:, 3]


def _combine(function: str, a0: np.ndarray, a1: np.ndarray, a2: np.ndarray) -> np.ndarray:
    """Tables 3.24 and 3.25 (the dot products of table 3.24 as
    4 ((a0r - 1/2)(a1r - 1/2) + ...), the renderer's combiner writes the same
    equations on its own in texturing.glsl)."""
    if function == "replace":
        return a0
    if function == "modulate":
        return a0 * a1
    if function == "add":
        return a0 + a1
    if function == "add_signed":
        return a0 + a1 - 0.5
    if function == "interpolate":
        return a0 * a2 + a1 * (1.0 - a2)
    if function == "subtract":
        return a0 - a1
    d = 4.0 * ((a0 - 0.5) * (a1 - 0.5)).sum(axis=1, keepdims=True)  # dot3_rgb(a)
    return d * np.ones((1, 3))


def combine_env(
    tex: Texture,
    unit: int,
    texels: dict[int, np.ndarray],
    primary: np.ndarray,
    previous: np.ndarray,
) -> np.ndarray:
    """GL_COMBINE (section 3.8.13, tables 3.24-3.27): the RGB and alpha functions of
    three arguments each (a source, then its operand), the results multiplied by
    GL_RGB_SCALE and GL_ALPHA_SCALE and clamped to [0, 1]; GL_DOT3_RGBA puts the
    dot product in alpha too (scaled by GL_ALPHA_SCALE) and the alpha function is
    not used. Sources: "texture" the unit's own texel, "texture<i>" unit i's
    ((0, 0, 0, 0) where unit i has no texture), "constant" the environment color
    (clamped), "primary_color" the fragment's primary color, "previous" the
    previous unit's result."""
    n = previous.shape[0]
    constant = np.tile(_clamp01(tex.env_color), (n, 1))
    zero = np.zeros((n, 4))

    def source(name: str) -> np.ndarray:
        if name == "texture":
            return texels[unit]
        if name == "constant":
            return constant
        if name == "primary_color":
            return primary
        if name == "previous":
            return previous
        return texels.get(int(name[len("texture") :]), zero)

    rgb_args = [
        _rgb_operand(source(getattr(tex, f"source{i}_rgb")), getattr(tex, f"operand{i}_rgb"))
        for i in range(3)
    ]
    rgb = _combine(tex.combine_rgb, *rgb_args)
    if tex.combine_rgb == "dot3_rgba":
        alpha = rgb[:, 0]
    else:
        alpha_args = [
            _alpha_operand(
                source(getattr(tex, f"source{i}_alpha")), getattr(tex, f"operand{i}_alpha")
            )
            for i in range(3)
        ]
        alpha = _combine(tex.combine_alpha, *alpha_args)
    out = np.hstack([rgb * tex.rgb_scale, (alpha * tex.alpha_scale)[:, None]])
    return np.clip(out, 0.0, 1.0)


# ------------------------------------------------------------ the chain


def apply_units(
    obj: Object,
    mesh: VertexArrays,
    modelview: np.ndarray,
    view: np.ndarray,
    idx: np.ndarray,
    bary: np.ndarray,
    dbary: np.ndarray,
    primary: np.ndarray,
) -> np.ndarray:
    """The fragments' color after every texture unit of ``obj`` in unit order
    (section 3.8.13), from their primary color ``primary`` (n, 4). ``idx`` (n, 3)
    the vertices of each fragment's triangle, ``bary`` (n, 3) its perspective-
    correct weights on them and ``dbary`` (n, 2, 3) their derivatives with
    respect to window x and y."""
    units = obj.units()
    values: dict[int, np.ndarray] = {}
    formats: dict[int, str] = {}
    for unit, tex in units:
        images = unit_images(obj, unit)
        tcv = vertex_coordinates(obj, tex, mesh, modelview, view)[idx]  # (n, 3, 4)
        tc = np.einsum("nk,nkc->nc", bary, tcv)  # perspective-correct (equation 3.6)
        dtc = np.einsum("nak,nkc->nac", dbary, tcv)
        values[unit] = sample_unit(tex, images, tc, dtc)
        formats[unit] = images.base_format
    color = primary
    for unit, tex in units:
        if tex.env == "combine":
            color = combine_env(tex, unit, values, primary, color)
        else:
            color = classic_env(tex.env, formats[unit], color, values[unit], tex.env_color)
    return color
