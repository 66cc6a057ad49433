"""A float64 software rasterizer: what the GLSL renderer should draw, computed without GL.

:class:`ReferenceRenderer` draws a :class:`~glsl_fixedfunc.model.scene.Scene` from the
same vertex arrays as the GPU path (:func:`~glsl_fixedfunc.geometry.triangles.build_mesh`)
but shares none of its code below the scene model: the vertex transform,
clipping, rasterization, interpolation, depth test and fragment arithmetic are
numpy float64 here, and the lighting is :mod:`glsl_fixedfunc.verify.spec`. Section
numbers are those of the OpenGL 2.1 specification.

The pipeline, per object in scene order:

1. Vertex transform (section 2.11): ``eye = MV v``, ``clip = P eye``.
2. Clipping (section 2.12): Sutherland-Hodgman in homogeneous clip space against
   the near and far planes and the four frustum sides, the sides widened by a
   guard band (:data:`GUARD_BAND`) as rasterizers with a guard band do; pixels
   outside the viewport are never sampled, so this changes no pixel. Each new
   vertex is a linear blend in clip space of the triangle's vertices, and its
   attributes are the same blend (the spec's rule); the blend is carried as
   barycentric weights on the original triangle. An edge is always cut from its
   inside vertex towards its outside one, so two triangles sharing an edge get
   bit-identical new vertices. Polygons are fanned back into triangles. The user
   clip planes enabled for the object are clipped against the same way, each
   carried into clip space (:func:`user_clip_planes`).
3. Perspective division and the viewport transform (section 2.11.1) to window
   coordinates, origin at the bottom-left, pixel (i, j)'s center at
   (i + 0.5, j + 0.5), depth ``(z_ndc + 1) / 2``.
4. Rasterization (section 3.5.1) as llvmpipe does it: window x and y are snapped
   to :data:`SUBPIXEL_BITS` fractional bits (rounded to the nearest 1/256 pixel),
   each pixel is sampled once at its center, and the edge functions are evaluated
   exactly in integers. A sample exactly on an edge belongs to the triangle when
   the edge is a *left* edge or a *bottom* edge (in window coordinates, y up):
   :func:`edge_includes_ties`. This is the convention llvmpipe applies when it
   draws into a framebuffer object (gallium's top-left rule seen through the
   unflipped FBO's y axis); it was found by rendering squares whose edges run
   exactly through pixel centers (see ``tests/test_reference.py``), and it draws
   every pixel on an edge shared by two triangles exactly once.
5. Facing (section 2.14.1, equation 2.6) from the sign of the snapped window-space
   area and the object's ``front_face``; culling per ``cull``; triangles of zero
   snapped area produce no fragments.
6. Depth test GL_LESS against a depth buffer cleared to 1 (section 4.1.5), window
   depth interpolated linearly in window space (equation 3.7); objects and
   triangles in draw order, so of equal depths the first drawn wins.
7. Attributes interpolated perspective-correctly (equation 3.6), with barycentric
   weights from the unsnapped window coordinates (snapping decides coverage
   only, as in llvmpipe): Gouraud colors
   (per-vertex primary and secondary colors clamped to [0, 1], section 2.14.6),
   Phong eye positions, normals and normal lengths, and the fog coordinate
   ``|z_eye|``. Flat shading takes every color from the triangle's last vertex
   (table 2.12). Colors are lit by :func:`glsl_fixedfunc.verify.spec.light_equation`,
   per vertex (flat, Gouraud) or per fragment (Phong); unlit objects are drawn in
   ``obj.color``. Then the color sum (section 3.9), fog (section 3.10,
   :func:`~glsl_fixedfunc.verify.spec.apply_fog`), the final clamp and
   :func:`~glsl_fixedfunc.verify.spec.to_unorm8`.
8. Per-fragment operations (sections 4.1.4-4.1.8, 4.2.2). Where every object has
   GL's initial state, steps 6 and 7 shade only the fragment that wins each pixel.
   Where any object has an alpha test, blending, another depth function, a write
   mask or the depth test off, every fragment of every object is shaded instead
   and put through them one at a time in draw order (:func:`_draw_in_order`):
   the alpha test (:func:`alpha_passes`, on 8-bit values as the specification
   says), the depth test against the depth buffer as it stands and its write,
   blending with the 8-bit color buffer as earlier fragments left it
   (:func:`blend`, modelled on a fixed-point blending unit and exact against
   llvmpipe), and the color mask.

Multisampling is not simulated: every scene is rasterized with one sample per
pixel at the pixel center, whatever ``output.samples`` says, so a comparison
with an MSAA render is meaningful only away from edges (callers compare coverage
only where ``samples == 0``).

Everything is vectorized over triangles and pixels: each triangle's bounding box
is expanded into (triangle, pixel) candidate pairs in chunks, the edge functions
are evaluated for all pairs at once, and each chunk's nearest fragment per pixel
is found with one sort.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, replace

import numpy as np

from ..errors import RenderError
from ..geometry.triangles import VertexArrays, build_mesh
from ..model.scene import Object, Scene
from ..model.transforms import model_matrix, projection_matrix, view_matrix
from ..output.image import Image
from ..render.auto import resolve as resolve_auto
from . import spec
from .texture_units import apply_units, sample_level

SUBPIXEL_BITS = 8
"""Fractional bits window x and y are snapped to (llvmpipe's FIXED_ORDER)."""

SUBPIXEL = 1 << SUBPIXEL_BITS

GUARD_BAND = 8.0
"""Clip-space half-width of the side clip planes: ``|x| <= GUARD_BAND * w`` (and y).
A pixel is sampled only inside the viewport, so any value >= 1 gives the same
pixels up to the rounding of the vertices clipping creates; a guard band keeps
those vertices (and their rounding) away from the viewport."""

MAX_SCREEN = float(1 << 20)
"""Window coordinates are kept within +-MAX_SCREEN pixels (the side planes are
pulled in for very large viewports) so that the integer edge functions fit in
int64 with room to spare."""

CHUNK_PAIRS = 1 << 19
"""How many (triangle, pixel) candidate pairs are tested at once."""


def edge_includes_ties(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """Whether a sample exactly on the edge with direction (dx, dy) is inside.

    For a triangle ordered counter-clockwise in window coordinates (y up, so the
    interior lies to the left of every edge): left edges (the interior to their
    right, so they run downwards, dy < 0) and bottom edges (horizontal, the
    interior above, so they run in +x) include their samples; right and top
    edges do not. The result: a sample on an edge shared by two triangles is
    drawn by exactly one of them.
    """
    return (dy < 0) | ((dy == 0) & (dx > 0))


# --------------------------------------------------------------------- clipping


def _clip_planes(width: int, height: int) -> np.ndarray:
    """The clip planes as rows (a, b, c, d): inside where a x + b y + c z + d w >= 0
    (section 2.12: -w <= x, y, z <= w, the sides widened by the guard band)."""
    gx = min(GUARD_BAND, 2.0 * MAX_SCREEN / width)
    gy = min(GUARD_BAND, 2.0 * MAX_SCREEN / height)
    return np.array(
        [
            [0.0, 0.0, 1.0, 1.0],  # near: z >= -w
            [0.0, 0.0, -1.0, 1.0],  # far: z <= w
            [1.0, 0.0, 0.0, gx],
            [-1.0, 0.0, 0.0, gx],
            [0.0, 1.0, 0.0, gy],
            [0.0, -1.0, 0.0, gy],
        ]
    )


def _clip_polygons(
    verts: np.ndarray, count: np.ndarray, plane: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One Sutherland-Hodgman pass over a batch of convex polygons.

    ``verts`` (K, M, D) holds each polygon's vertices, clip coordinates in the first
    four columns and the barycentric weights after them; ``count`` (K,) how many
    are used. Returns the clipped batch (K, M + 1, D) and its counts."""
    K, M, D = verts.shape
    slot = np.arange(M)
    used = slot[None, :] < count[:, None]
    nxt = np.where(slot[None, :] + 1 < count[:, None], slot[None, :] + 1, 0)
    rows = np.arange(K)[:, None]
    a = verts
    b = verts[rows, nxt]
    da = a[..., :4] @ plane
    db = b[..., :4] @ plane
    a_in = da >= 0.0
    b_in = db >= 0.0
    keep = used & a_in
    cross = used & (a_in != b_in)
    # cut from the inside vertex towards the outside one: same bits for both
    # triangles that share the edge
    p_in = np.where(a_in[..., None], a, b)
    p_out = np.where(a_in[..., None], b, a)
    d_in = np.where(a_in, da, db)
    d_out = np.where(a_in, db, da)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(cross, d_in / (d_in - d_out), 0.0)
    cut = p_in + t[..., None] * (p_out - p_in)
    # each edge emits [a if inside] [cut if crossing], in order
    cand = np.stack([a, cut], axis=2).reshape(K, 2 * M, D)
    valid = np.stack([keep, cross], axis=2).reshape(K, 2 * M)
    order = np.argsort(~valid, axis=1, kind="stable")
    out = np.take_along_axis(cand, order[..., None], axis=1)[:, : M + 1]
    return out, valid.sum(axis=1)


def user_clip_planes(
    scene: Scene, obj: Object, view: np.ndarray, projection: np.ndarray
) -> np.ndarray:
    """The user clip planes enabled for ``obj`` as rows (a, b, c, d) in clip space,
    float64: inside where (a b c d) . (x_c y_c z_c w_c) >= 0. Section 2.12 keeps a
    point where p' . (x_e y_e z_e w_e) >= 0, p' = p M^-1 with M the modelview at
    glClipPlane (the viewing matrix for "world" planes, the identity for "eye"
    planes; the renderer forms the same product on its own, in
    shading/uniforms.py); since clip = P eye, the plane in clip space is p' P^-1."""
    chosen = scene.object_clip_planes(obj)
    if not chosen:
        return np.zeros((0, 4))
    view_inv = np.linalg.inv(np.asarray(view, np.float64))
    proj_inv = np.linalg.inv(np.asarray(projection, np.float64))
    rows = []
    for i in chosen:
        plane = scene.clip_planes[i]
        p = np.asarray(plane.equation, np.float64)
        rows.append((p @ view_inv if plane.space == "world" else p) @ proj_inv)
    return np.array(rows)


def clip_triangles(
    clip: np.ndarray, width: int, height: int, user_planes: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clip triangles (F, 3, 4) in homogeneous clip space (section 2.12), against
    the view volume and ``user_planes`` (K, 4), user clip planes in clip space
    (:func:`user_clip_planes`).

    Returns the triangles that remain, as (S, 3, 4) clip coordinates, (S, 3, 3)
    barycentric weights of each vertex on its original triangle, and (S,) the
    index of that original triangle; ordered by original triangle (the draw
    order), a clipped triangle's fan in polygon order."""
    F = clip.shape[0]
    planes = _clip_planes(width, height)
    if user_planes is not None and len(user_planes):
        planes = np.vstack([planes, user_planes])
    d = clip @ planes.T  # (F, 3, P)
    inside = d >= 0.0
    outside_all = (~inside).all(axis=1).any(axis=1)
    whole = inside.all(axis=(1, 2))
    eye3 = np.broadcast_to(np.eye(3), (F, 3, 3))
    keep_idx = np.flatnonzero(whole)
    parts_clip = [clip[keep_idx]]
    parts_bary = [eye3[keep_idx]]
    parts_src = [keep_idx]
    cut_idx = np.flatnonzero(~whole & ~outside_all)
    if cut_idx.size:
        M = 3 + planes.shape[0]
        poly = np.zeros((cut_idx.size, M, 7))
        poly[:, :3, :4] = clip[cut_idx]
        poly[:, :3, 4:] = np.eye(3)
        count = np.full(cut_idx.size, 3)
        for plane in planes:
            poly, count = _clip_polygons(poly, count, plane)
            poly = poly[:, :M]
        # fan: (v0, vk, vk+1) for k = 1 .. count - 2
        ks = np.arange(1, M - 1)
        poly_i, k = np.nonzero(ks[None, :] < (count[:, None] - 1))
        k = ks[k]
        tri = np.stack([poly[poly_i, 0], poly[poly_i, k], poly[poly_i, k + 1]], axis=1)
        parts_clip.append(tri[..., :4])
        parts_bary.append(tri[..., 4:])
        parts_src.append(cut_idx[poly_i])
    out_clip = np.concatenate(parts_clip)
    out_bary = np.concatenate(parts_bary)
    src = np.concatenate(parts_src)
    order = np.argsort(src, kind="stable")
    return out_clip[order], out_bary[order], src[order]


# ---------------------------------------------------------------- rasterization


@dataclass
class _Fragments:
    """The nearest fragment found so far at every pixel (flattened, row 0 at the
    bottom): depth, the drawing triangle's global index (-1: none), the
    barycentric weights on that triangle's original vertices, their derivatives
    with respect to window x and y (for the textures' level of detail), and its
    facing."""

    depth: np.ndarray
    tri: np.ndarray
    bary: np.ndarray
    dbary: np.ndarray
    front: np.ndarray

    @classmethod
    def empty(cls, n: int) -> _Fragments:
        return cls(
            np.ones(n),
            np.full(n, -1, np.int64),
            np.zeros((n, 3)),
            np.zeros((n, 2, 3)),
            np.zeros(n, bool),
        )


@dataclass
class _Setup:
    """Triangles ready to rasterize (S of them): snapped window x, y (integers in
    1/SUBPIXEL pixel units, relative to the first pixel center) and the same
    unsnapped (floats in pixels), ordered
    counter-clockwise; window depth and clip w per vertex; barycentric weights of
    each vertex on its original triangle; facing; global draw index."""

    X: np.ndarray  # (S, 3) int64
    Y: np.ndarray  # (S, 3) int64
    xf: np.ndarray  # (S, 3) float64: window x, y unsnapped, in pixels from the first center
    yf: np.ndarray  # (S, 3) float64
    z: np.ndarray  # (S, 3)
    w: np.ndarray  # (S, 3)
    bary: np.ndarray  # (S, 3, 3)
    front: np.ndarray  # (S,) bool
    key: np.ndarray  # (S,) int64


def _setup(
    clip: np.ndarray,
    bary: np.ndarray,
    obj: Object,
    width: int,
    height: int,
    key0: int,
) -> _Setup:
    """Window coordinates, snapping, facing and culling (sections 2.11.1, 2.14.1, 3.5.1)."""
    w = clip[..., 3]
    ndc = clip[..., :3] / w[..., None]
    xw = (ndc[..., 0] + 1.0) * (width / 2.0)
    yw = (ndc[..., 1] + 1.0) * (height / 2.0)
    zw = (ndc[..., 2] + 1.0) / 2.0
    # relative to the first pixel center: sample (i, j) sits at (i, j) * SUBPIXEL
    X = np.rint((xw - 0.5) * SUBPIXEL).astype(np.int64)
    Y = np.rint((yw - 0.5) * SUBPIXEL).astype(np.int64)
    area = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
    ccw = area > 0
    front = ccw if obj.front_face == "ccw" else ~ccw
    keep = area != 0
    if obj.cull == "back":
        keep &= front
    elif obj.cull == "front":
        keep &= ~front
    key = key0 + np.arange(clip.shape[0], dtype=np.int64)
    # order every triangle counter-clockwise: swap vertices 1 and 2 of the others
    perm = np.where(ccw[:, None], [0, 1, 2], [0, 2, 1])
    rows = np.arange(clip.shape[0])[:, None]

    def sel(a: np.ndarray) -> np.ndarray:
        return a[rows, perm][keep]

    return _Setup(
        sel(X),
        sel(Y),
        sel(xw - 0.5),
        sel(yw - 0.5),
        sel(zw),
        sel(w),
        sel(bary),
        front[keep],
        key[keep],
    )


def _covered(
    st: _Setup, width: int, height: int
) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Every sample a triangle covers, in chunks of at most about CHUNK_PAIRS
    candidates: per covered sample its triangle ``t`` (an index into ``st``),
    pixel ``px``, ``py``, flat pixel index ``pix``, snapped screen-space
    barycentrics ``lam`` and window depth ``z``; triangles in draw order."""
    S = st.X.shape[0]
    if S == 0:
        return
    # pixels whose centers lie in the bounding box (centers at multiples of SUBPIXEL)
    x0 = np.maximum(-((-st.X.min(axis=1)) // SUBPIXEL), 0)
    x1 = np.minimum(st.X.max(axis=1) // SUBPIXEL, width - 1)
    y0 = np.maximum(-((-st.Y.min(axis=1)) // SUBPIXEL), 0)
    y1 = np.minimum(st.Y.max(axis=1) // SUBPIXEL, height - 1)
    bw = np.maximum(x1 - x0 + 1, 0)
    bh = np.maximum(y1 - y0 + 1, 0)
    n = bw * bh
    # edges (v0->v1, v1->v2, v2->v0) and whether each includes its samples
    ax = st.X
    ay = st.Y
    bx = np.roll(st.X, -1, axis=1)
    by = np.roll(st.Y, -1, axis=1)
    ex = bx - ax
    ey = by - ay
    bias = np.where(edge_includes_ties(ex, ey), 0, 1)
    area = ex[:, 0] * (st.Y[:, 2] - st.Y[:, 0]) - ey[:, 0] * (st.X[:, 2] - st.X[:, 0])

    ends = np.cumsum(n)
    start = 0
    while start < S:
        # as many triangles as fit in CHUNK_PAIRS pairs (at least one)
        base = ends[start - 1] if start else 0
        stop = int(np.searchsorted(ends, base + CHUNK_PAIRS, side="right"))
        stop = max(stop, start + 1)
        idx = np.arange(start, stop)
        counts = n[idx]
        total = int(counts.sum())
        start = stop
        if total == 0:
            continue
        t = np.repeat(idx, counts)
        local = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
        px = x0[t] + local % bw[t]
        py = y0[t] + local // bw[t]
        sx = px * SUBPIXEL
        sy = py * SUBPIXEL
        # E_k = (b - a) x (p - a) for each edge; inside: E_k > 0, or = 0 on an
        # edge that includes its samples
        e = ex[t] * (sy[:, None] - ay[t]) - ey[t] * (sx[:, None] - ax[t])
        inside = (e >= bias[t]).all(axis=1)
        if not inside.any():
            continue
        t = t[inside]
        e = e[inside].astype(np.float64)
        px, py = px[inside], py[inside]
        # screen-space barycentrics: the edge opposite vertex k is edge (k + 1) % 3
        lam = np.roll(e, -1, axis=1) / area[t].astype(np.float64)[:, None]
        z = (lam * st.z[t]).sum(axis=1)
        yield t, px, py, py * width + px, lam, z


def _original_barycentrics(
    st: _Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray, lam: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Perspective-correct weights of triangles ``t``'s vertices at the samples
    (equation 3.6), from the unsnapped window coordinates, as barycentric weights
    on the original (unclipped) triangle (n, 3); and their derivatives with
    respect to window x and y at the samples (n, 2, 3), exact: with the
    screen-space weights a_k linear in x and y, m_k = a_k / w_k and b_k = m_k / M,
    M = sum m_k, db_k = (dm_k M - m_k dM) / M^2."""
    a, da = _unsnapped_barycentrics(st, t, px, py, lam)
    w = st.w[t]
    m = a / w
    dm = da / w[:, None, :]
    M = m.sum(axis=1, keepdims=True)
    dM = dm.sum(axis=2, keepdims=True)
    b = m / M
    db = (dm * M[:, None, :] - m[:, None, :] * dM) / (M * M)[:, None, :]
    return np.einsum("nk,nkj->nj", b, st.bary[t]), np.einsum("nak,nkj->naj", db, st.bary[t])


def _rasterize(st: _Setup, width: int, height: int, frags: _Fragments) -> None:
    """Sample every triangle at the pixel centers in its bounding box and keep, per
    pixel, the nearest fragment (GL_LESS; of equal depths the first drawn)."""
    for t, px, py, pix, lam, z in _covered(st, width, height):
        key = st.key[t]
        # nearest per pixel, then the first drawn
        order = np.lexsort((key, z, pix))
        pix_s = pix[order]
        first = np.ones(pix_s.size, bool)
        first[1:] = pix_s[1:] != pix_s[:-1]
        sel = order[first]
        p = pix[sel]
        win = z[sel] < frags.depth[p]
        sel = sel[win]
        p = p[win]
        ts = t[sel]
        frags.depth[p] = z[sel]
        frags.tri[p] = st.key[ts]
        frags.bary[p], frags.dbary[p] = _original_barycentrics(st, ts, px[sel], py[sel], lam[sel])
        frags.front[p] = st.front[ts]


def _unsnapped_barycentrics(
    st: _Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray, snapped: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Screen-space barycentrics of pixel centers (px, py) in triangles ``t``,
    from the vertices' window coordinates as computed, not snapped.

    Snapping to the subpixel grid decides coverage only: llvmpipe sets up the
    attributes' plane equations from the vertices' float window coordinates
    (its fixed-point positions serve the edge functions alone), and equation 3.6
    takes the barycentric coordinates of the fragment's center with respect to
    the window coordinates of the vertices. Interpolating from snapped positions
    shifts every attribute by up to half a subpixel's worth of its gradient: a
    GL_NEAREST lookup then lands in the next texel wherever a texel boundary
    passes that close to a pixel center. Where the unsnapped triangle has no
    area (the snapped one has), ``snapped`` is kept (its derivatives taken as 0).
    Returns the weights (n, 3) and their derivatives with respect to window x
    and y (n, 2, 3), constant over the triangle."""
    x = st.xf[t]
    y = st.yf[t]
    ex = np.roll(x, -1, axis=1) - x
    ey = np.roll(y, -1, axis=1) - y
    e = ex * (py.astype(np.float64)[:, None] - y) - ey * (px.astype(np.float64)[:, None] - x)
    area = ex[:, 0] * (y[:, 2] - y[:, 0]) - ey[:, 0] * (x[:, 2] - x[:, 0])
    flat = area == 0.0
    safe = np.where(flat, 1.0, area)[:, None]
    lam = np.roll(e, -1, axis=1) / safe
    # de_j/dx = -ey_j, de_j/dy = ex_j; weight k is edge (k + 1) % 3's
    grad = np.stack([-np.roll(ey, -1, axis=1), np.roll(ex, -1, axis=1)], axis=1) / safe[:, None]
    grad = np.where(flat[:, None, None], 0.0, grad)
    return np.where(flat[:, None], snapped, lam), grad


# -------------------------------------------------------------------- shading


def _clamp(c: np.ndarray) -> np.ndarray:
    return np.clip(c, 0.0, 1.0)


def _unit(v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to unit length; zero rows stay zero."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _lit(
    scene: Scene,
    obj: Object,
    lights: list[spec.SpecLight],
    V: np.ndarray,
    n: np.ndarray,
    front: np.ndarray,
    current: np.ndarray | None = None,
) -> np.ndarray:
    """Equation 2.2 at points ``V`` with normals ``n``: primary and secondary colors
    each clamped (section 2.14.6), back faces with the back material and -n where
    two-sided lighting is on; returns both, (N, 8): primary RGBA then secondary
    RGBA, summed after texturing (section 3.9).
    ``current``: the current color per point (a color array), or None."""
    primary = np.zeros((V.shape[0], 4))
    secondary = np.zeros((V.shape[0], 4))
    two_side = scene.light_model.two_side
    for is_front, material, sign in ((True, obj.material, 1.0), (False, obj.back, -1.0)):
        sel = front == is_front if two_side else np.full(V.shape[0], is_front)
        if not sel.any():
            continue
        c = current[sel] if current is not None else None
        p, s = spec.light_equation(scene, obj, lights, material, V[sel], sign * n[sel], c)
        primary[sel] = _clamp(p)
        secondary[sel] = _clamp(s)
    return np.hstack([primary, secondary])


def _shade(
    scene: Scene,
    obj: Object,
    mesh: VertexArrays,
    modelview: np.ndarray,
    lights: list[spec.SpecLight],
    tri: np.ndarray,
    bary: np.ndarray,
    front: np.ndarray,
    dbary: np.ndarray | None = None,
) -> np.ndarray:
    """The fragment colors (RGBA, clamped) of one object's winning fragments:
    triangle ``tri`` (original index), barycentric weights ``bary`` (perspective
    corrected), facing ``front``, ``dbary`` the weights' derivatives with respect
    to window x and y (n, 2, 3; None: 0, every texture magnified)."""
    idx = mesh.indices[tri].astype(np.int64)  # (n, 3)
    positions = mesh.positions.astype(np.float64)
    eye = positions @ modelview[:3, :3].T + modelview[:3, 3]

    def interp(values: np.ndarray) -> np.ndarray:
        return np.einsum("nk,nk...->n...", bary, values[idx])

    shading = obj.shading_mode(scene.shading)
    colors = None if mesh.colors is None else mesh.colors.astype(np.float64)
    if not obj.lighting:
        if colors is None:
            color = np.tile(_clamp(np.asarray(obj.color, np.float64)), (tri.size, 1))
        elif shading == "flat":
            color = _clamp(colors[idx[:, 2]])  # the provoking vertex's (table 2.12)
        else:
            color = interp(_clamp(colors))  # perspective-correct (equation 3.6)
        color = np.hstack([color, np.zeros_like(color)])  # no secondary color
    else:
        normals = spec.eye_normals(obj, modelview, mesh.normals.astype(np.float64))
        if shading == "phong":
            V = interp(eye)
            n = _unit(interp(normals))
            if obj.normalize != "normalize":
                n = n * interp(np.linalg.norm(normals, axis=1))[:, None]
            current = None if colors is None else interp(colors)
            color = _lit(scene, obj, lights, V, n, front, current)
        elif shading == "flat":
            # the provoking vertex: the triangle's last (table 2.12)
            prov = idx[:, 2]
            current = None if colors is None else colors[prov]
            color = _lit(scene, obj, lights, eye[prov], normals[prov], front, current)
        else:
            nv = eye.shape[0]
            color = np.zeros((tri.size, 8))
            sides = (True, False) if scene.light_model.two_side else (True,)
            for is_front in sides:
                vc = _lit(scene, obj, lights, eye, normals, np.full(nv, is_front), colors)
                # clamped per vertex (done in _lit), then interpolated
                sel = front == is_front if len(sides) == 2 else slice(None)
                color[sel] = interp(vc)[sel]
    primary, secondary = color[:, :4], color[:, 4:]
    if obj.units():  # the texture units in order (section 3.8, texture_units.py)
        if dbary is None:
            dbary = np.zeros((tri.size, 2, 3))
        view = view_matrix(scene.camera)
        primary = apply_units(obj, mesh, modelview, view, idx, bary, dbary, primary)
    color = primary.copy()
    color[:, :3] += secondary[:, :3]  # the color sum, after texturing (section 3.9)
    if scene.fog is not None:
        z = interp(np.abs(eye[:, 2]))
        color = spec.apply_fog(scene.fog, color, z)
    return _clamp(color)


# -------------------------------------------------------------------- texturing
# The texture units are verify/texture_units.py (OpenGL 2.1 sections 2.11.2,
# 2.11.4, 3.8 and 3.8.13, written independently of the renderer).


def sample_texture(texels: np.ndarray, uv: np.ndarray, wrap: str, filter: str) -> np.ndarray:
    """One level's texture value at coordinates ``uv`` (n, 2) (section 3.8.8) with
    the wrap mode ``wrap`` on s and t: GL_NEAREST takes the texel containing
    u = s W, v = t H; GL_LINEAR weights the four texels whose centers (at
    half-integers) surround (u, v); "mipmap" is GL_LINEAR here (one level). Border
    texels are (0, 0, 0, 0), the initial border color
    (:func:`~glsl_fixedfunc.verify.texture_units.sample_level` for the rest)."""
    f = "linear" if filter == "mipmap" else filter
    return sample_level(texels, uv[:, 0], uv[:, 1], f, (wrap, wrap), np.zeros(4))


# ------------------------------------------------- per-fragment operations
# Written from OpenGL 2.1 sections 4.1.4-4.1.8 and 4.2.2, independently of the
# renderer (which leaves them to GL but for the alpha test, in its GLSL).


def unorm8(x: np.ndarray | float) -> np.ndarray:
    """Section 2.14.9: a color component (clamped to [0, 1]) converted to an 8-bit
    fixed-point value, r = f * 255 rounded to nearest, as the integer-valued float.
    GL's fragment colors are float32, and so is this product; ties go to even.
    Both are llvmpipe's choices, where the specification leaves them open: a
    float32 0.3 (0.300000012) gives 76.5 there, and 76."""
    f = np.clip(np.asarray(x, np.float64), 0.0, 1.0).astype(np.float32)
    return np.rint(f * np.float32(255.0)).astype(np.float64)


def alpha_passes(func: str, alpha: np.ndarray, ref: float) -> np.ndarray:
    """Section 4.1.4: the alpha test, the reference clamped to [0, 1] and both it
    and the fragment's alpha converted to the color buffer's 8 bits
    (:func:`unorm8`), then compared."""
    return compare(func, unorm8(alpha), unorm8(ref))


def compare(func: str, a: np.ndarray, b: np.ndarray | float) -> np.ndarray:
    """``a FUNC b`` for glAlphaFunc's and glDepthFunc's functions (4.1.4, 4.1.5)."""
    a = np.asarray(a)
    if func == "never":
        return np.zeros(a.shape, bool)
    if func == "always":
        return np.ones(a.shape, bool)
    ops = {
        "less": np.less,
        "equal": np.equal,
        "lequal": np.less_equal,
        "greater": np.greater,
        "notequal": np.not_equal,
        "gequal": np.greater_equal,
    }
    return ops[func](a, b)  # type: ignore[no-any-return]


def _blend_factor(name: str, s: np.ndarray, d: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Table 4.2: the factor ``name`` for source ``s``, destination ``d`` (both
    (n, 4)) and constant color ``c`` (4,), as (n, 4) weights (R, G, B, A)."""
    n = s.shape[0]
    ones = np.ones((n, 4))
    if name == "zero":
        return np.zeros((n, 4))
    if name == "one":
        return ones
    if name == "src_alpha_saturate":
        f = np.minimum(s[:, 3], 1.0 - d[:, 3])
        return np.stack([f, f, f, np.ones(n)], axis=1)
    base, minus = (
        (name[len("one_minus_") :], True) if name.startswith("one_minus_") else (name, False)
    )
    value = {
        "src_color": s,
        "dst_color": d,
        "src_alpha": s[:, 3:4] * ones,
        "dst_alpha": d[:, 3:4] * ones,
        "constant_color": c * ones,
        "constant_alpha": c[3] * ones,
    }[base]
    return 1.0 - value if minus else value


def _unorm_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a * b / 255 rounded to the nearest integer, for 8-bit values a and b."""
    p = np.rint(a).astype(np.int64) * np.rint(b).astype(np.int64) + 128
    return ((p + (p >> 8)) >> 8).astype(np.float64)


def blend(obj: Object, s: np.ndarray, d: np.ndarray, *, fixed_point: bool = True) -> np.ndarray:
    """Section 4.1.8: the source colors ``s`` blended with the destination colors
    ``d`` (both (n, 4), the destination as the 8-bit buffer holds it) by
    ``obj``'s factors, equations and constant color (glBlendColor clamps it to
    [0, 1]); the RGB and alpha halves each have their own factors and equation,
    GL_MIN and GL_MAX take none (table 4.1); the result clamped to [0, 1].

    The source is converted to the buffer's 8 bits first ("source (fragment)
    components are taken to be fixed-point values", :func:`unorm8`). With
    ``fixed_point`` (the default) the rest is computed as a fixed-point blending
    unit computes it, llvmpipe's: the constant color
    converted to 8 bits too, each product of a value and a factor rounded to the
    nearest 8-bit value, sums and differences saturated. Without, as the
    specification words it: the constant color in floating point and the whole
    computation "as if carried out in floating point", rounded once; the two
    differ by up to 1 LSB a product (up to 2 LSB where the constant color
    enters; see :mod:`.departures`)."""
    c = np.clip(np.asarray(obj.blend_color, np.float64), 0.0, 1.0)
    s = unorm8(s) / 255.0
    if fixed_point:
        c = unorm8(c) / 255.0
    out = np.empty_like(s)
    halves = (
        (slice(0, 3), obj.blend_src_rgb, obj.blend_dst_rgb, obj.blend_equation_rgb),
        (slice(3, 4), obj.blend_src_alpha, obj.blend_dst_alpha, obj.blend_equation_alpha),
    )
    for cols, src, dst, equation in halves:
        sc, dc = s[:, cols], d[:, cols]
        if equation in ("min", "max"):
            out[:, cols] = np.minimum(sc, dc) if equation == "min" else np.maximum(sc, dc)
            continue
        sf = _blend_factor(src, s, d, c)[:, cols]
        df = _blend_factor(dst, s, d, c)[:, cols]
        if fixed_point:
            a = _unorm_product(sc * 255.0, sf * 255.0) / 255.0
            b = _unorm_product(dc * 255.0, df * 255.0) / 255.0
        else:
            a, b = sc * sf, dc * df
        if equation == "add":
            out[:, cols] = a + b
        elif equation == "subtract":
            out[:, cols] = a - b
        else:  # reverse_subtract
            out[:, cols] = b - a
    return np.clip(out, 0.0, 1.0)


def _draw_in_order(
    scene: Scene,
    view: np.ndarray,
    projection: np.ndarray,
    lights: list[spec.SpecLight],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every fragment of every object shaded and put through the per-fragment
    operations one at a time, in draw order (objects in scene order, triangles in
    index order): the alpha test, the depth test against the depth buffer and its
    write, blending with the color buffer as it stands, the color mask. The color
    buffer is 8-bit: blending reads back what an earlier fragment left there.
    Returns the final float colors (before the last conversion), the buffer's
    8-bit colors (:func:`unorm8`, the clear color's too) and the depth buffer."""
    width, height = scene.output.size
    clear = spec.clear_color(scene.output.background)
    color = np.tile(clear, (width * height, 1))  # as last computed
    stored = unorm8(color)  # as the buffer holds it
    depth = np.ones(width * height)
    for obj in scene.objects:
        mesh = build_mesh(obj, obj.shading_mode(scene.shading))
        modelview = view @ model_matrix(obj)
        positions = mesh.positions.astype(np.float64)
        ph = np.hstack([positions, np.ones((positions.shape[0], 1))])
        clip_v = ph @ (projection @ modelview).T
        clip, bary, src = clip_triangles(
            clip_v[mesh.indices.astype(np.int64)],
            width,
            height,
            user_clip_planes(scene, obj, view, projection),
        )
        st = _setup(clip, bary, obj, width, height, 0)
        chunks = list(_covered(st, width, height))
        if not chunks:
            continue
        t, px, py, pix, lam, z = (np.concatenate(part) for part in zip(*chunks))
        weights, dweights = _original_barycentrics(st, t, px, py, lam)
        rgba = _shade(
            scene, obj, mesh, modelview, lights, src[st.key[t]], weights, st.front[t], dweights
        )
        if obj.alpha_test:
            keep = alpha_passes(obj.alpha_func, rgba[:, 3], obj.alpha_ref)
            t, pix, z, rgba = t[keep], pix[keep], z[keep], rgba[keep]
        # per pixel in draw order: the k-th fragment of every pixel at once
        order = np.lexsort((st.key[t], pix))
        pix, z, rgba = pix[order], z[order], rgba[order]
        starts = np.ones(pix.size, bool)
        starts[1:] = pix[1:] != pix[:-1]
        group = np.cumsum(starts) - 1
        rank = np.arange(pix.size) - np.flatnonzero(starts)[group]
        mask = np.asarray(obj.color_mask)
        for k in range(int(rank.max()) + 1 if rank.size else 0):
            sel = np.flatnonzero(rank == k)
            p = pix[sel]
            if obj.depth_test:  # off: no test and no depth write (section 4.1.5)
                won = compare(obj.depth_func, z[sel], depth[p])
                sel, p = sel[won], p[won]
                if obj.depth_mask:
                    depth[p] = z[sel]
            out = blend(obj, rgba[sel], stored[p] / 255.0) if obj.blend else rgba[sel]
            color[p] = np.where(mask, out, color[p])
            stored[p] = np.where(mask, unorm8(out), stored[p])
    return color, stored, depth


# ------------------------------------------------------------------- renderer


def _check_filled_triangles(scene: Scene) -> None:
    """Refuse, naming the object, what this rasterizer does not draw: points, lines,
    polygon modes other than fill and polygon offset (OpenGL 2.1 sections 3.3-3.5).
    Their exactness is measured against Mesa itself (legacy), whose rasterization
    rules for them (its point placement and rounding, its lines' end rules and its
    offset's depth slopes) this rasterizer would have to copy rather than derive
    from the specification, which leaves them to the implementation."""
    for i, obj in enumerate(scene.objects):
        mesh = build_mesh(obj, obj.shading_mode(scene.shading))
        if mesh.mode != "triangles" or not obj.raster_default:
            raise RenderError(
                f"objects[{i}]: the float64 reference draws filled triangles only, without "
                "polygon offset; compare points, lines, polygon modes and polygon offset "
                "against legacy"
            )


class ReferenceRenderer:
    """Renders scenes in float64 numpy, independently of GL (see the module docstring).

    ``render(scene)`` returns a :class:`~glsl_fixedfunc.output.image.Image` with
    ``float_color`` filled in. Single-sampled: ``output.samples`` is ignored.
    Usable as a context manager; :meth:`close` releases nothing.
    """

    last_notes: tuple[str, ...] = ()

    def render(self, scene: Scene) -> Image:
        scene = resolve_auto(scene)
        _check_filled_triangles(scene)
        width, height = scene.output.size
        view = view_matrix(scene.camera)
        projection = projection_matrix(scene.camera, width, height)
        lights = spec.eye_lights(scene, view)
        if not all(o.fragment_ops_default for o in scene.objects):
            # alpha test, blending, depth state or masks: every fragment in order
            color, stored, depth = _draw_in_order(scene, view, projection, lights)
            self.last_notes = self._notes(scene)
            image = spec.window_image(color, depth, width, height)
            flip = stored.reshape(height, width, 4)[::-1]
            return replace(image, color=np.ascontiguousarray(flip.astype(np.uint8)))
        frags = _Fragments.empty(width * height)

        draws = []
        key0 = 0
        for obj in scene.objects:
            mesh = build_mesh(obj, obj.shading_mode(scene.shading))
            modelview = view @ model_matrix(obj)
            positions = mesh.positions.astype(np.float64)
            ph = np.hstack([positions, np.ones((positions.shape[0], 1))])
            clip_v = ph @ (projection @ modelview).T
            idx = mesh.indices.astype(np.int64)
            user = user_clip_planes(scene, obj, view, projection)
            clip, bary, src = clip_triangles(clip_v[idx], width, height, user)
            st = _setup(clip, bary, obj, width, height, key0)
            _rasterize(st, width, height, frags)
            draws.append((obj, mesh, modelview, key0, src))
            key0 += clip.shape[0]

        color = np.tile(spec.clear_color(scene.output.background), (width * height, 1))
        for obj, mesh, modelview, k0, src in draws:
            sel = np.flatnonzero((frags.tri >= k0) & (frags.tri < k0 + src.size))
            if sel.size == 0:
                continue
            tri = src[frags.tri[sel] - k0]
            color[sel] = _shade(
                scene,
                obj,
                mesh,
                modelview,
                lights,
                tri,
                frags.bary[sel],
                frags.front[sel],
                frags.dbary[sel],
            )
        self.last_notes = self._notes(scene)
        return spec.window_image(color, frags.depth, width, height)

    @staticmethod
    def _notes(scene: Scene) -> tuple[str, ...]:
        notes = []
        if scene.output.samples:
            notes.append("the reference renderer samples once per pixel (no MSAA)")
        return tuple(notes)

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> ReferenceRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
