"""Cameras from the scene's geometry: bounds to frame (:func:`fit`) and orbits
(:func:`orbit` turns the camera, :func:`orbit_light` a light).

Everything here builds a :class:`~glsl_fixedfunc.model.camera.Camera` (a view
matrix where the description is not gluLookAt's), so the renderer and the
references need nothing new. A pinhole camera from calibration intrinsics needs
no geometry: :meth:`Camera.from_intrinsics <glsl_fixedfunc.model.camera.Camera.from_intrinsics>`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import replace
from typing import Any

import numpy as np

from ..errors import SceneError
from ..model.camera import Camera
from ..model.checks import check_choice, check_float, check_int
from ..model.scene import Object, Scene
from ..model.transforms import rotate, translate
from .triangles import object_triangles


def bounds_of(what: Any) -> np.ndarray:
    """World-space points whose extent is ``what``'s: an Object, a Scene, a sequence
    of Objects, a Mesh or trimesh.Trimesh, or (2, 3) bounds [[min], [max]]."""
    if isinstance(what, Scene):
        what = what.objects
    if isinstance(what, Object):
        what = (what,)
    if isinstance(what, (list, tuple)) and what and all(isinstance(o, Object) for o in what):
        return np.vstack([_world_vertices(o) for o in what])
    vertices = getattr(what, "vertices", None)
    if vertices is not None:
        return np.asarray(vertices, np.float64)
    a = np.asarray(what, dtype=np.float64) if not isinstance(what, (str, bytes)) else None
    if a is None or a.ndim != 2 or a.shape[1] != 3 or len(a) < 1 or not np.isfinite(a).all():
        raise SceneError(
            "fit",
            "objects, a scene, a mesh or bounds [[xmin, ymin, zmin], [xmax, ymax, zmax]]",
            what if isinstance(what, (str, int, float)) else None,
        )
    return a


def _world_vertices(obj: Object) -> np.ndarray:
    v = object_triangles(obj).vertices
    m = np.asarray(obj.matrix, np.float64)
    h = np.hstack([v, np.ones((len(v), 1))]) @ m.T
    return h[:, :3] / h[:, 3:4]


def fit(
    what: Any,
    *,
    direction: Iterable[float] = (0.0, 0.0, 1.0),
    up: Iterable[float] = (0.0, 1.0, 0.0),
    margin: float = 1.1,
    fovy: float = 45.0,
    aspect: float = 1.0,
    projection: str = "perspective",
) -> Camera:
    """A look-at camera on ``direction`` (from the center towards the eye) that
    shows all of ``what`` (see :func:`bounds_of`) with room to spare.

    The points' bounding sphere (center of their box, radius to the farthest
    point) times ``margin`` fits the narrower of the vertical field ``fovy`` and
    the horizontal one for ``aspect`` = width / height; near and far enclose the
    sphere. ``projection = "ortho"`` fits the glOrtho box to the sphere instead.
    """
    points = bounds_of(what)
    lo, hi = points.min(axis=0), points.max(axis=0)
    center = (lo + hi) / 2.0
    radius = float(np.sqrt(((points - center) ** 2).sum(axis=1)).max())
    radius = max(radius, 1e-9)
    margin_ = check_float("margin", margin)
    if margin_ <= 0:
        raise SceneError("margin", "a number > 0", margin)
    aspect_ = check_float("aspect", aspect)
    if aspect_ <= 0:
        raise SceneError("aspect", "a number > 0", aspect)
    d = np.asarray(list(direction), np.float64)
    if d.shape != (3,) or not np.isfinite(d).all() or np.linalg.norm(d) == 0:
        raise SceneError("direction", "a non-zero vector of 3 numbers", list(d.ravel()))
    d = d / np.linalg.norm(d)
    u = np.asarray(list(up), np.float64)
    if np.linalg.norm(np.cross(d, u)) < 1e-9 * max(np.linalg.norm(u), 1e-300):
        u = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    r = radius * margin_
    if check_choice("projection", projection, ("perspective", "ortho")) == "ortho":
        dist = 3.0 * r
        half_h = r if aspect_ >= 1.0 else r / aspect_
        half_w = half_h * aspect_
        return Camera(
            eye=tuple(center + d * dist),
            target=tuple(center),
            up=tuple(u),
            projection="ortho",
            ortho=(-half_w, half_w, -half_h, half_h),
            near=dist - 1.5 * r,
            far=dist + 1.5 * r,
        )
    half_v = math.radians(check_float("fovy", fovy)) / 2.0
    half = min(half_v, math.atan(aspect_ * math.tan(half_v)))
    dist = r / math.sin(half)
    near = max(dist - 1.5 * radius, dist * 1e-3)
    return Camera(
        eye=tuple(center + d * dist),
        target=tuple(center),
        up=tuple(u),
        fovy=fovy,
        near=near,
        far=dist + 1.5 * radius,
    )


def orbit(
    scene: Scene,
    frames: int = 36,
    axis: Iterable[float] = (0.0, 1.0, 0.0),
    *,
    center: Iterable[float] | None = None,
    degrees: float = 360.0,
) -> Iterator[Scene]:
    """``frames`` copies of ``scene`` with the camera turned about ``axis`` through
    ``center`` (default: the camera's target, or the world origin for a camera
    given by a view matrix) by ``degrees * k / frames`` for k = 0 .. frames - 1,
    counter-clockwise seen from the tip of the axis, as glRotate turns.

    Everything else stays: lights with ``space = "world"`` stay put in the
    world, lights with ``space = "eye"`` go round with the camera.
    """
    n = check_int("frames", frames, 1)
    a = np.asarray(list(axis), np.float64)
    if a.shape != (3,) or not np.isfinite(a).all() or not a.any():
        raise SceneError("axis", "a non-zero vector of 3 numbers", list(a.ravel()))
    total = check_float("degrees", degrees)
    cam = scene.camera
    if center is None:
        c = np.zeros(3) if cam.view is not None else np.asarray(cam.target, np.float64)
    else:
        c = np.asarray(list(center), np.float64)
    for k in range(n):
        angle = total * k / n
        r = rotate(angle, *a)
        if cam.view is not None:
            move = translate(*c) @ r @ translate(*(-c))
            camera = replace(cam, view=np.asarray(cam.view) @ np.linalg.inv(move))
        else:
            r3 = r[:3, :3]
            eye = c + r3 @ (np.asarray(cam.eye) - c)
            target = c + r3 @ (np.asarray(cam.target) - c)
            camera = replace(cam, eye=tuple(eye), target=tuple(target), up=tuple(r3 @ cam.up))
        yield replace(scene, camera=camera)


def orbit_light(
    scene: Scene,
    frames: int = 36,
    light: int = 0,
    axis: Iterable[float] = (0.0, 1.0, 0.0),
    *,
    center: Iterable[float] | None = None,
    degrees: float = 360.0,
) -> Iterator[Scene]:
    """``frames`` copies of ``scene`` with light ``light`` turned about ``axis``
    through ``center`` by ``degrees * k / frames`` for k = 0 .. frames - 1,
    counter-clockwise seen from the tip of the axis, as :func:`orbit` turns the
    camera: a positional light's position goes round ``center`` (default the
    origin of the light's space, world or eye coordinates); a directional
    light's direction and a spotlight's direction turn with it. The axis and
    the center are in the light's space. Everything else stays.
    """
    n = check_int("frames", frames, 1)
    index = check_int("light", light, 0)
    if index >= len(scene.lights):
        raise SceneError("light", f"an index of the scene's {len(scene.lights)} lights", light)
    a = np.asarray(list(axis), np.float64)
    if a.shape != (3,) or not np.isfinite(a).all() or not a.any():
        raise SceneError("axis", "a non-zero vector of 3 numbers", list(a.ravel()))
    total = check_float("degrees", degrees)
    c = np.zeros(3) if center is None else np.asarray(list(center), np.float64)
    lamp = scene.lights[index]
    p = np.asarray(lamp.position, np.float64)
    for k in range(n):
        r3 = rotate(total * k / n, *a)[:3, :3]
        if p[3] != 0:
            xyz = c + r3 @ (p[:3] / p[3] - c)
            position = (*(xyz * p[3]), p[3])
        else:
            position = (*(r3 @ p[:3]), 0.0)
        turned = replace(
            lamp,
            position=tuple(float(x) for x in position),
            spot_direction=tuple(float(x) for x in r3 @ np.asarray(lamp.spot_direction)),
        )
        lights = scene.lights[:index] + (turned,) + scene.lights[index + 1 :]
        yield replace(scene, lights=lights)
