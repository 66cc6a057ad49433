"""Lights you can see: :func:`with_light_markers` adds an unlit marker for each
enabled light of a scene, as ordinary objects drawn after the scene's own.

A positional light (w != 0) gets a small sphere at its position, a directional
light (w = 0) an arrow outside the scene's bounds on the side the light comes
from, pointing the way its light travels. The markers are objects with
``lighting = False`` in :data:`MARKER_COLOR`, clipped by no clip plane and
drawn last: depth-tested and depth-writing like any object, so the scene
hides a marker behind it and a marker hides what lies behind it (the depth
outputs include them); fog, where the scene has it, fogs them too. Pixels
they do not cover are the scene's own, unchanged: nothing else of the scene
is touched, so no shader or draw changes.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..model.mesh import Mesh
from ..model.scene import Light, Object, Primitive, Scene
from ..model.transforms import translate, view_matrix

MARKER_COLOR = (1.0, 0.85, 0.2, 1.0)
"""The markers' color (unlit: every pixel of a marker is this color, in 8 bits
(255, 217, 51))."""

MARKER_SIZE = 0.04
"""A sphere marker's radius, as a share of the radius of the scene's bounds."""

ARROW_LENGTH = 0.4
"""A direction arrow's length, as a share of the radius of the scene's bounds."""

ARROW_DISTANCE = 1.3
"""How far from the bounds' center an arrow's tail lies, in bounds radii."""


def scene_extent(scene: Scene) -> tuple[np.ndarray, float]:
    """The center and radius of the bounding sphere of the scene's objects' bounds
    (the origin and 1 for a scene without objects)."""
    from .framing import bounds_of

    if not scene.objects:
        return np.zeros(3), 1.0
    points = bounds_of(scene)
    low, high = points.min(axis=0), points.max(axis=0)
    radius = float(np.linalg.norm(high - low) / 2.0)
    return (low + high) / 2.0, radius if radius > 0 else 1.0


def light_world_position(light: Light, scene: Scene) -> np.ndarray:
    """The light's position (x, y, z, w) in world coordinates: as given for
    ``space = "world"``, taken back through the view matrix for ``"eye"``."""
    p = np.asarray(light.position, np.float64)
    if light.space == "eye":
        p = np.linalg.inv(view_matrix(scene.camera)) @ p
    return p


def arrow_mesh(tail: np.ndarray, direction: np.ndarray, length: float) -> Mesh:
    """An arrow from ``tail`` along the unit ``direction``: a square shaft of
    width ``length / 10`` and a pyramid head of a third of its length."""
    d = direction / np.linalg.norm(direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(d, helper)
    u /= np.linalg.norm(u)
    v = np.cross(d, u)
    shaft, head, half = length * 2 / 3, length / 3, length / 20
    square = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    verts = []
    for along, width in ((0.0, half), (shaft, half), (shaft, 3 * half)):
        verts += [tail + along * d + width * (a * u + b * v) for a, b in square]
    verts.append(tail + (shaft + head) * d)  # the tip: 12
    faces = [(0, 2, 1), (0, 3, 2)]  # the tail's end
    for k in range(4):  # the shaft's sides, then the head's
        a, b = k, (k + 1) % 4
        faces += [(a, b, 4 + b), (a, 4 + b, 4 + a)]
        faces += [(8 + a, 8 + b, 12)]
    faces += [(8, 9, 10), (8, 10, 11)]  # under the head
    return Mesh(np.array(verts), np.array(faces))


def light_markers(scene: Scene) -> tuple[Object, ...]:
    """The marker objects of the scene's enabled lights, in the lights' order."""
    center, radius = scene_extent(scene)
    markers = []
    for light in scene.lights:
        if not light.enabled:
            continue
        p = light_world_position(light, scene)
        common = {"lighting": False, "color": MARKER_COLOR, "shading": "flat", "clip_planes": ()}
        if p[3] != 0:
            sphere = Primitive.make("icosphere", subdivisions=2, radius=MARKER_SIZE * radius)
            at = translate(*(p[:3] / p[3]))
            markers.append(Object(primitive=sphere, matrix=at, **common))
        else:
            toward = p[:3] / np.linalg.norm(p[:3])  # where the light comes from
            tail = center + ARROW_DISTANCE * radius * toward
            length = ARROW_LENGTH * radius
            arrow = arrow_mesh(tail + length * toward, -toward, length)
            markers.append(Object(mesh=arrow, **common))
    return tuple(markers)


def with_light_markers(scene: Scene) -> Scene:
    """A new scene: ``scene`` with :func:`light_markers` drawn after its objects
    (``output.show_lights`` switched off in it, so it is not done twice)."""
    output = replace(scene.output, show_lights=False)
    return replace(scene, objects=scene.objects + light_markers(scene), output=output)
