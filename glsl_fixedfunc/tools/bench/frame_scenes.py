"""The scene the frame benchmark draws and how it changes from frame to frame: an
icosphere under a directional and a point light, the camera orbiting (or the
point light, or the material changing), shared by the in-process measurement
(:mod:`.frames`) and the one from outside (:mod:`.outside`)."""

from __future__ import annotations

import math
from dataclasses import replace

from ...model.scene import Camera, Light, LightModel, Material, Object, Output, Primitive, Scene

CHANGES = ("camera", "light", "material")
DISTANCE = 3.0
ELEVATION = 0.35  # radians


def frame_scene(
    subdivisions: int,
    size: int,
    shading: str = "gouraud",
    samples: int = 0,
    antialias: str = "none",
) -> Scene:
    """Frame 0: the sphere, a directional and a point light, the orbiting camera."""
    red = Material(
        ambient=(0.8, 0.3, 0.2, 1.0),
        diffuse=(0.8, 0.3, 0.2, 1.0),
        specular=(0.5, 0.5, 0.5, 1.0),
        shininess=30.0,
    )
    s = 1.0 / math.sqrt(3.0)
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=subdivisions, radius=1.0),
                material=red,
                shading=shading,
            ),
        ),
        lights=(
            Light(position=(s, s, s, 0.0), diffuse=(0.8, 0.8, 0.8, 1), specular=(0.6, 0.6, 0.6, 1)),
            Light(
                position=(2.0, 2.0, 2.0, 1.0), diffuse=(0.6,) * 3 + (1,), specular=(0.4,) * 3 + (1,)
            ),
        ),
        light_model=LightModel(ambient=(0.05, 0.05, 0.05, 1.0)),
        camera=Camera(eye=_orbit_eye(0), target=(0.0, 0.0, 0.0), fovy=45.0, near=0.5, far=10.0),
        output=Output(
            size=(size, size),
            background=(0.1, 0.1, 0.15, 1.0),
            samples=samples,
            antialias=antialias,
        ),
        shading=shading,
    )


def _orbit_eye(frame: int) -> tuple[float, float, float]:
    a = math.radians(frame)
    r = DISTANCE * math.cos(ELEVATION)
    return (r * math.sin(a), DISTANCE * math.sin(ELEVATION), r * math.cos(a))


def next_scene(scene: Scene, change: str, frame: int) -> Scene:
    """Frame ``frame`` of ``change``, made from ``scene`` with ``dataclasses.replace``."""
    if change == "camera":
        return replace(scene, camera=replace(scene.camera, eye=_orbit_eye(frame)))
    if change == "light":
        point = scene.lights[1]
        a = math.radians(frame)
        x, y, z = 2.0 * math.cos(a) + 2.0 * math.sin(a), 2.0, 2.0 * math.cos(a) - 2.0 * math.sin(a)
        return replace(scene, lights=(scene.lights[0], replace(point, position=(x, y, z, 1.0))))
    if change == "material":
        objects = tuple(
            replace(
                o,
                material=replace(o.material, diffuse=(0.8, 0.3 + 0.002 * (frame % 100), 0.2, 1.0)),
            )
            for o in scene.objects
        )
        return replace(scene, objects=objects)
    raise ValueError(f"unknown change {change!r}; expected one of {CHANGES}")
