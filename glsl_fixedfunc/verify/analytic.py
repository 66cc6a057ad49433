"""Ground truth from exact surfaces: the image every shading mode approaches as the
tessellation grows.

:class:`AnalyticRenderer` casts, through every pixel center, the eye ray of the
scene's own projection and viewing transform (the inverse of section 2.11's
transforms) and intersects it with the *exact* surface each primitive
tessellates, in object space:

- ``icosphere`` and ``uv_sphere``: the sphere of ``radius`` about the origin;
- ``plane``: the square of side ``size`` in z = 0, facing +z;
- ``torus``: the torus about the z axis with tube center radius ``major_radius``
  and tube radius ``minor_radius`` (what ``trimesh.creation.torus`` revolves);
- ``cylinder``: radius ``radius`` about the z axis from z = -height/2 to
  z = height/2, its two caps flat disks (``trimesh.creation.cylinder``).

The ray is the segment from the near plane to the far plane (window depth 0 to
1), so near and far clipping (section 2.12) hold for the hit points too. Every
intersection counts, not only the first, since culling may remove the nearer
ones; the nearest remaining hit of each object is depth-tested against the
objects before it (GL_LESS, depth cleared to 1, section 4.1.5), window depth
from the eye-space hit point as the projection maps it.

Each hit is lit like a vertex of an infinitely fine mesh: the exact unit
object-space normal (outward; +z for the plane) goes to eye space through
:func:`glsl_fixedfunc.verify.spec.eye_normals`, so GL_NORMALIZE, GL_RESCALE_NORMAL or
neither act on it exactly as on a vertex normal (a scaling modelview without
normalization leaves the same non-unit normals), and the color is
:func:`glsl_fixedfunc.verify.spec.light_equation` at the eye-space hit point (section
2.14.1), primary and secondary colors clamped (section 2.14.6) and summed
(section 3.9), fogged with the fog coordinate ``|z_eye|`` (section 3.10),
clamped and quantized. Unlit objects take ``obj.color``.

Facing follows section 2.14.1's rule for polygons (equation 2.6): a point faces
front when a tiny triangle of the surface there, counter-clockwise about the
outward normal, lands counter-clockwise in window coordinates (y up), swapped by
``front_face = "cw"``. That is the sign of ``(a x b) . n``, ``a`` and ``b`` the
gradients of window x and y at the point; so mirroring model matrices and
flipped ortho boxes swap facing exactly as they swap a mesh's winding. Two-sided
lighting lights back-facing points with the back material and ``-n``; culling
removes the points of the culled facing.

User clip planes (section 2.12) remove the hits outside them: a point is kept
where the plane's eye-space equation p M^-1 (M the viewing matrix for a
"world" plane, the identity for an "eye" plane), carried into the object's
space by its modelview, is >= 0 there; the ray then meets the next surviving
hit, the surface's inside where a plane cuts it open.

Objects without an exact surface (the box, mesh files) raise
:class:`~glsl_fixedfunc.errors.SceneError`. Sampling is one ray per pixel,
whatever ``output.samples`` says.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import SceneError
from ..model.scene import Object, Scene
from ..model.transforms import model_matrix, projection_matrix, unit, view_matrix
from ..output.image import Image
from ..render.auto import resolve as resolve_auto
from . import spec

EXACT_KINDS = ("icosphere", "uv_sphere", "plane", "torus", "cylinder")
"""Primitive kinds with an exact surface."""

NEWTON_STEPS = 4
"""Newton steps that polish each torus root the eigenvalue solver gives."""

TORUS_TOLERANCE = 1e-9
"""How close to the torus (relative to its outer radius) a polished root must
lie to count as a hit; a ray missing the torus by less counts as grazing it."""

CHUNK_RAYS = 1 << 16
"""How many rays are intersected with an object at once."""

GRAZING_IMAG = 1e-4
"""Complex eigenvalues with an imaginary part below this (relative to the outer
radius) are polished too: a ray grazing the torus has a nearly double root that
rounding may have split into a complex pair."""


@dataclass
class Hits:
    """Candidate intersections of P rays with one surface: ``t`` (P, K) distances
    along the unit object-space ray directions (NaN where there is none) and the
    function that gives the outward unit normals (P, K, 3) at the points."""

    t: np.ndarray
    normal: Callable[[np.ndarray], np.ndarray]


def _sqrt_or_nan(x: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return np.where(x >= 0.0, np.sqrt(np.maximum(x, 0.0)), np.nan)


# ----------------------------------------------------------- intersections
# Every intersector takes ray origins o (P, 3) and unit directions d (P, 3) in
# object space and returns Hits.


def sphere_hits(o: np.ndarray, d: np.ndarray, radius: float) -> Hits:
    """|o + t d| = radius, solved about the ray's point nearest the center (which
    keeps the roots accurate for distant eyes)."""
    t0 = -np.sum(o * d, axis=1)
    q = o + t0[:, None] * d
    h = _sqrt_or_nan(radius * radius - np.sum(q * q, axis=1))
    t = np.stack([t0 - h, t0 + h], axis=1)
    return Hits(t, unit)


def plane_hits(o: np.ndarray, d: np.ndarray, size: float) -> Hits:
    """z = 0 inside |x|, |y| <= size / 2."""
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(d[:, 2] != 0.0, -o[:, 2] / d[:, 2], np.nan)
    p = o + t[:, None] * d
    half = size / 2.0
    inside = (np.abs(p[:, 0]) <= half) & (np.abs(p[:, 1]) <= half)
    t = np.where(inside, t, np.nan)

    def normal(p: np.ndarray) -> np.ndarray:
        n = np.zeros_like(p)
        n[..., 2] = 1.0
        return n

    return Hits(t[:, None], normal)


def cylinder_hits(o: np.ndarray, d: np.ndarray, radius: float, height: float) -> Hits:
    """The side x^2 + y^2 = radius^2 for |z| <= height / 2, and the caps z = +-height / 2
    for x^2 + y^2 <= radius^2."""
    half = height / 2.0
    a = d[:, 0] ** 2 + d[:, 1] ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        t0 = np.where(a > 0.0, -(o[:, 0] * d[:, 0] + o[:, 1] * d[:, 1]) / a, np.nan)
        qx = o[:, 0] + t0 * d[:, 0]
        qy = o[:, 1] + t0 * d[:, 1]
        h = _sqrt_or_nan((radius * radius - qx * qx - qy * qy) / a)
        side = np.stack([t0 - h, t0 + h], axis=1)
        side_z = o[:, 2:3] + side * d[:, 2:3]
        side = np.where(np.abs(side_z) <= half, side, np.nan)
        caps = np.stack([(-half - o[:, 2]) / d[:, 2], (half - o[:, 2]) / d[:, 2]], axis=1)
        caps = np.where(np.isfinite(caps), caps, np.nan)
    cx = o[:, 0:1] + caps * d[:, 0:1]
    cy = o[:, 1:2] + caps * d[:, 1:2]
    caps = np.where(cx * cx + cy * cy <= radius * radius, caps, np.nan)
    t = np.concatenate([side, caps], axis=1)

    def normal(p: np.ndarray) -> np.ndarray:
        n = np.zeros_like(p)
        n[:, :2, :2] = p[:, :2, :2]  # the side hits: radial
        n[:, :2] = unit(n[:, :2])
        n[:, 2, 2] = -1.0  # bottom cap
        n[:, 3, 2] = 1.0  # top cap
        return n

    return Hits(t, normal)


def torus_hits(o: np.ndarray, d: np.ndarray, major: float, minor: float) -> Hits:
    """(|p|^2 + R^2 - r^2)^2 = 4 R^2 (x^2 + y^2), the torus about the z axis.

    With the ray parametrized about its point nearest the center, p = q + u d
    (q . d = 0), the quartic is depressed: u^4 + c2 u^2 + c1 u + c0 = 0. Its roots
    are the eigenvalues of the companion matrix (batched LAPACK), each polished
    by Newton steps to full double precision and kept where the point lies on
    the torus. Rays that miss the bounding sphere are not solved."""
    P = o.shape[0]
    t = np.full((P, 4), np.nan)
    t0 = -np.sum(o * d, axis=1)
    q = o + t0[:, None] * d
    q2 = np.sum(q * q, axis=1)
    outer = major + minor
    near = np.flatnonzero(q2 <= outer * outer)
    if near.size:
        qn, dn = q[near], d[near]
        R2 = major * major
        k = q2[near] + R2 - minor * minor
        c2 = 2.0 * k - 4.0 * R2 * (dn[:, 0] ** 2 + dn[:, 1] ** 2)
        c1 = -8.0 * R2 * (qn[:, 0] * dn[:, 0] + qn[:, 1] * dn[:, 1])
        c0 = k * k - 4.0 * R2 * (qn[:, 0] ** 2 + qn[:, 1] ** 2)
        comp = np.zeros((near.size, 4, 4))
        comp[:, 0, 1] = -c2
        comp[:, 0, 2] = -c1
        comp[:, 0, 3] = -c0
        comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
        ev = np.linalg.eigvals(comp)
        # a complex pair is a miss, unless it is nearly real: a ray grazing the torus
        u = np.where(np.abs(ev.imag) <= GRAZING_IMAG * outer, ev.real, np.nan)
        a2, a1, a0 = c2[:, None], c1[:, None], c0[:, None]
        for _ in range(NEWTON_STEPS):
            f = ((u * u + a2) * u + a1) * u + a0
            df = (4.0 * u * u + 2.0 * a2) * u + a1
            with np.errstate(invalid="ignore", divide="ignore"):
                step = np.where(df != 0.0, f / df, 0.0)
            u = u - step
        p = qn[:, None, :] + u[..., None] * dn[:, None, :]
        rho = np.hypot(p[..., 0], p[..., 1])
        dist = np.abs(np.hypot(rho - major, p[..., 2]) - minor)
        u = np.where(dist <= TORUS_TOLERANCE * outer, u, np.nan)
        # a grazing ray's pair polishes to one double root: keep it once
        u = np.sort(u, axis=1)
        u[:, 1:][np.abs(np.diff(u, axis=1)) <= 1e-12 * outer] = np.nan
        t[near] = t0[near, None] + u

    def normal(p: np.ndarray) -> np.ndarray:
        rho = np.hypot(p[..., 0], p[..., 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where(rho > 0.0, major / rho, 0.0)
        c = np.stack([p[..., 0] * s, p[..., 1] * s, np.zeros_like(rho)], axis=-1)
        return unit(p - c)

    return Hits(t, normal)


def surface_hits(obj: Object, o: np.ndarray, d: np.ndarray) -> Hits:
    """The exact surface of ``obj``'s primitive (which must be one of EXACT_KINDS)."""
    assert obj.primitive is not None
    kind = obj.primitive.kind
    p = dict(obj.primitive.params)
    if kind in ("icosphere", "uv_sphere"):
        return sphere_hits(o, d, p["radius"])
    if kind == "plane":
        return plane_hits(o, d, p["size"])
    if kind == "torus":
        return torus_hits(o, d, p["major_radius"], p["minor_radius"])
    if kind == "cylinder":
        return cylinder_hits(o, d, p["radius"], p["height"])
    raise AssertionError(kind)  # pragma: no cover - checked by check_exact


def check_exact(scene: Scene) -> None:
    """Raise SceneError naming the first object without an exact surface."""
    expected = "an exact surface (" + ", ".join(EXACT_KINDS) + ")"
    for i, obj in enumerate(scene.objects):
        key = f"objects[{i}].primitive"
        if obj.primitive is None:
            raise SceneError(
                key,
                expected,
                file=scene.source,
                detail=f"a mesh file ({obj.mesh}) has none"
                if isinstance(obj.mesh, str)
                else "a mesh has none",
            )
        if obj.primitive.kind not in EXACT_KINDS:
            raise SceneError(key, expected, obj.primitive.kind, file=scene.source)


# -------------------------------------------------------------------- renderer


def _rays(
    inverse_mvp: np.ndarray, width: int, height: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Object-space rays through the pixel centers (window rows bottom to top):
    origins on the near plane, unit directions, and the length of the segment to
    the far plane (window depth 0 to 1)."""
    xs = (np.arange(width) + 0.5) / width * 2.0 - 1.0
    ys = (np.arange(height) + 0.5) / height * 2.0 - 1.0
    x, y = np.meshgrid(xs, ys)
    n = x.size
    near = np.stack([x.ravel(), y.ravel(), -np.ones(n), np.ones(n)], axis=1) @ inverse_mvp.T
    far = np.stack([x.ravel(), y.ravel(), np.ones(n), np.ones(n)], axis=1) @ inverse_mvp.T
    near = near[:, :3] / near[:, 3:]
    far = far[:, :3] / far[:, 3:]
    seg = far - near
    length = np.linalg.norm(seg, axis=1)
    return near, seg / length[:, None], length


@dataclass
class _Best:
    """The nearest hit so far per pixel: depth, object index (-1: none), object-space
    point and unit normal, facing."""

    depth: np.ndarray
    obj: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    front: np.ndarray


def _front_facing(mvp: np.ndarray, p: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Whether a surface element at object-space points ``p`` with outward normals
    ``n`` lands counter-clockwise in window coordinates: the sign of (a x b) . n
    with a, b the gradients of x_clip / w_clip and y_clip / w_clip (scaled by w^2;
    the viewport scales are positive)."""
    c = p @ mvp[:3, :3].T + mvp[:3, 3]
    cw = p @ mvp[3, :3] + mvp[3, 3]
    a = mvp[0, :3] * cw[..., None] - c[..., 0:1] * mvp[3, :3]
    b = mvp[1, :3] * cw[..., None] - c[..., 1:2] * mvp[3, :3]
    return np.sum(np.cross(a, b) * n, axis=-1) > 0.0


def _nearest_hits(
    obj: Object,
    index: int,
    mvp: np.ndarray,
    o: np.ndarray,
    d: np.ndarray,
    length: np.ndarray,
    best: _Best,
    part: slice,
    planes: np.ndarray | None = None,
) -> None:
    """Depth-test object ``index``'s nearest surviving hit along rays ``o + t d``
    (0 <= t <= length) against ``best[part]`` (GL_LESS) and keep the winners;
    ``planes`` (K, 4): the user clip planes in object space, a hit survives where
    each is >= 0."""
    hits = surface_hits(obj, o, d)
    t = hits.t
    with np.errstate(invalid="ignore"):
        valid = (t >= 0.0) & (t <= length[:, None])
    t = np.where(valid, t, 0.0)
    p = o[:, None, :] + t[..., None] * d[:, None, :]
    for plane in planes if planes is not None else ():
        valid &= p @ plane[:3] + plane[3] >= 0.0
    n = hits.normal(p)
    ccw = _front_facing(mvp, p, n)
    front = ccw if obj.front_face == "ccw" else ~ccw
    if obj.cull == "back":
        valid &= front
    elif obj.cull == "front":
        valid &= ~front
    clip_z = p @ mvp[2, :3] + mvp[2, 3]
    clip_w = p @ mvp[3, :3] + mvp[3, 3]
    with np.errstate(invalid="ignore", divide="ignore"):
        depth = np.where(valid, (clip_z / clip_w + 1.0) / 2.0, np.inf)
    k = np.argmin(depth, axis=1)
    rows = np.arange(o.shape[0])
    z = depth[rows, k]
    win = np.flatnonzero(z < best.depth[part])
    dst = win + part.start
    best.depth[dst] = z[win]
    best.obj[dst] = index
    best.point[dst] = p[win, k[win]]
    best.normal[dst] = n[win, k[win]]
    best.front[dst] = front[win, k[win]]


def _object_planes(
    scene: Scene, obj: Object, view: np.ndarray, modelview: np.ndarray
) -> np.ndarray:
    """The user clip planes enabled for ``obj`` (section 2.12) in its object space,
    rows (a, b, c, d), float64: the eye-space equation p M^-1 (M the viewing
    matrix for "world" planes, the identity for "eye" planes; written here from
    the specification, apart from the renderer's shading/uniforms.py) times the
    modelview, since eye = MV x."""
    rows = []
    for i in scene.object_clip_planes(obj):
        plane = scene.clip_planes[i]
        p = np.asarray(plane.equation, np.float64)
        if plane.space == "world":
            p = p @ np.linalg.inv(np.asarray(view, np.float64))
        rows.append(p @ modelview)
    return np.array(rows).reshape(-1, 4)


class AnalyticRenderer:
    """Ray-casts the exact surfaces of a scene's primitives (see the module docstring).

    ``render(scene)`` returns a :class:`~glsl_fixedfunc.output.image.Image` with
    ``float_color`` filled in; it raises SceneError for an object without an exact
    surface. Usable as a context manager; :meth:`close` releases nothing.
    """

    last_notes: tuple[str, ...] = ()

    def render(self, scene: Scene) -> Image:
        scene = resolve_auto(scene)
        check_exact(scene)
        width, height = scene.output.size
        view = view_matrix(scene.camera)
        projection = projection_matrix(scene.camera, width, height)
        lights = spec.eye_lights(scene, view)
        n_pix = width * height
        best = _Best(
            np.ones(n_pix),
            np.full(n_pix, -1),
            np.zeros((n_pix, 3)),
            np.zeros((n_pix, 3)),
            np.zeros(n_pix, bool),
        )
        modelviews = []
        for i, obj in enumerate(scene.objects):
            modelview = view @ model_matrix(obj)
            modelviews.append(modelview)
            mvp = projection @ modelview
            try:
                inverse = np.linalg.inv(mvp)
            except np.linalg.LinAlgError:
                continue  # a singular transform flattens the object: nothing is drawn
            o, d, length = _rays(inverse, width, height)
            planes = _object_planes(scene, obj, view, modelview)
            for start in range(0, n_pix, CHUNK_RAYS):
                part = slice(start, min(start + CHUNK_RAYS, n_pix))
                _nearest_hits(obj, i, mvp, o[part], d[part], length[part], best, part, planes)

        color = np.tile(spec.clear_color(scene.output.background), (n_pix, 1))
        for i, obj in enumerate(scene.objects):
            sel = np.flatnonzero(best.obj == i)
            if sel.size:
                color[sel] = self._shade(
                    scene,
                    obj,
                    modelviews[i],
                    lights,
                    best.point[sel],
                    best.normal[sel],
                    best.front[sel],
                )
        self.last_notes = (
            ("the analytic renderer casts one ray per pixel (no MSAA)",)
            if scene.output.samples
            else ()
        )
        return spec.window_image(color, best.depth, width, height)

    @staticmethod
    def _shade(
        scene: Scene,
        obj: Object,
        modelview: np.ndarray,
        lights: list[spec.SpecLight],
        point: np.ndarray,
        normal: np.ndarray,
        front: np.ndarray,
    ) -> np.ndarray:
        """Colors (RGBA, clamped) at object-space points with exact unit normals."""
        V = point @ modelview[:3, :3].T + modelview[:3, 3]
        if not obj.lighting:
            color = np.tile(np.clip(np.asarray(obj.color, np.float64), 0.0, 1.0), (len(V), 1))
        else:
            n = spec.eye_normals(obj, modelview, normal)
            color = np.zeros((len(V), 4))
            two_side = scene.light_model.two_side
            for is_front, material, sign in ((True, obj.material, 1.0), (False, obj.back, -1.0)):
                sel = (front == is_front) if two_side else np.full(len(V), is_front)
                if not sel.any():
                    continue
                primary, secondary = spec.light_equation(
                    scene, obj, lights, material, V[sel], sign * n[sel]
                )
                c = np.clip(primary, 0.0, 1.0)
                c[:, :3] += np.clip(secondary[:, :3], 0.0, 1.0)
                color[sel] = c
        if scene.fog is not None:
            color = spec.apply_fog(scene.fog, color, np.abs(V[:, 2]))
        return np.clip(color, 0.0, 1.0)

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> AnalyticRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
