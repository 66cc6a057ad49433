"""``python -m glsl_fixedfunc.tools.bench.peers``: the frame benchmark's scene drawn by
pyrender and PyVista at their defaults, frame by frame in turn with this
renderer, so that all three see the same load.

Neither is a dependency of this project: run this with an interpreter that has
them (``pip install pyrender pyvista`` in a separate environment, plus this
package's own requirements), and ``PYOPENGL_PLATFORM=egl`` for pyrender.

The scene is :func:`glsl_fixedfunc.tools.bench.frames.frame_scene`'s: the same
icosphere (the same trimesh triangles and smooth normals), material, a
directional and a point light, the camera orbiting 1 degree a frame; each
frame is rendered and its color and depth read back. pyrender renders with its
default 4x multisampling and per-pixel Phong lighting of its PBR shader;
PyVista (VTK) with its default multisampling and ``smooth_shading`` (per-pixel
Phong). This renderer is timed with 4x MSAA, Gouraud and Phong.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import statistics
import sys
import time
from typing import Any

import numpy as np

from .frame_scenes import _orbit_eye, frame_scene, next_scene
from .frames import FRAMES, WARMUP


def _look_at_pose(eye: tuple[float, float, float]) -> np.ndarray:
    """A camera-to-world pose looking at the origin with +y up (OpenGL axes)."""
    e = np.asarray(eye, np.float64)
    f = -e / np.linalg.norm(e)
    s = np.cross(f, (0.0, 1.0, 0.0))
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = s, u, -f, e
    return pose


class _Pyrender:
    name = "pyrender (EGL, its default 4x MSAA)"

    def __init__(self, subdivisions: int, size: int) -> None:
        import pyrender
        import trimesh

        sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
        material = pyrender.MetallicRoughnessMaterial(baseColorFactor=(0.8, 0.3, 0.2, 1.0))
        self.scene = pyrender.Scene(ambient_light=(0.05, 0.05, 0.05), bg_color=(0.1, 0.1, 0.15, 1))
        self.scene.add(pyrender.Mesh.from_trimesh(sphere, material=material, smooth=True))
        self.camera = self.scene.add(
            pyrender.PerspectiveCamera(yfov=math.radians(45.0), znear=0.5, zfar=10.0),
            pose=_look_at_pose(_orbit_eye(0)),
        )
        self.scene.add(pyrender.DirectionalLight(intensity=2.0), pose=_look_at_pose((1, 1, 1)))
        point = np.eye(4)
        point[:3, 3] = (2.0, 2.0, 2.0)
        self.scene.add(pyrender.PointLight(intensity=10.0), pose=point)
        self.renderer = pyrender.OffscreenRenderer(size, size)

    def frame(self, i: int) -> None:
        self.scene.set_pose(self.camera, _look_at_pose(_orbit_eye(i)))
        self.renderer.render(self.scene)  # color and depth

    def close(self) -> None:
        self.renderer.delete()


class _PyVista:
    name = "PyVista (VTK, EGL, Phong, its default multisampling)"

    def __init__(self, subdivisions: int, size: int) -> None:
        import pyvista as pv
        import trimesh

        sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
        self.plotter = pv.Plotter(off_screen=True, window_size=(size, size))
        self.plotter.background_color = (0.1, 0.1, 0.15)
        self.plotter.add_mesh(
            pv.wrap(sphere),
            color=(0.8, 0.3, 0.2),
            smooth_shading=True,
            specular=0.5,
            specular_power=30.0,
        )
        self.plotter.remove_all_lights()
        self.plotter.add_light(pv.Light(position=(1, 1, 1), light_type="scene light"))
        point = pv.Light(position=(2, 2, 2), light_type="scene light", positional=True)
        point.cone_angle = 180.0
        self.plotter.add_light(point)
        self.plotter.camera.focal_point = (0.0, 0.0, 0.0)
        self.plotter.camera.up = (0.0, 1.0, 0.0)
        self.plotter.camera.view_angle = 45.0
        self.plotter.camera.clipping_range = (0.5, 10.0)
        self.plotter.show(auto_close=False)

    def frame(self, i: int) -> None:
        self.plotter.camera.position = _orbit_eye(i)
        self.plotter.camera.clipping_range = (0.5, 10.0)
        self.plotter.render()
        self.plotter.screenshot(return_img=True)
        self.plotter.get_image_depth()

    def close(self) -> None:
        self.plotter.close()


class _Ours:
    def __init__(self, subdivisions: int, size: int, shading: str) -> None:
        from ...render.renderer import Renderer

        self.name = f"glsl_fixedfunc, {shading}, 4x MSAA"
        self.renderer = Renderer()
        self.scene = frame_scene(subdivisions, size, shading, samples=4)

    def frame(self, i: int) -> None:
        self.scene = next_scene(self.scene, "camera", i)
        self.renderer.render(self.scene)

    def close(self) -> None:
        self.renderer.close()


def _make(kind: str, subdivisions: int, size: int) -> Any:
    if kind == "pyrender":
        return _Pyrender(subdivisions, size)
    if kind == "pyvista":
        return _PyVista(subdivisions, size)
    return _Ours(subdivisions, size, kind)


def _worker(conn: Any, kind: str, subdivisions: int, size: int) -> None:
    """Own process, own OpenGL context: answer each frame number with its seconds."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    try:
        contender = _make(kind, subdivisions, size)
    except Exception as e:  # a peer that is not installed or cannot start
        conn.send(("error", f"{type(e).__name__}: {e}"))
        return
    conn.send(("ok", contender.name))
    try:
        while (i := conn.recv()) is not None:
            t = time.perf_counter()
            contender.frame(i)
            conn.send(time.perf_counter() - t)
    finally:
        contender.close()


KINDS = ("gouraud", "phong", "pyrender", "pyvista")


def measure(subdivisions: int, size: int, frames: int = FRAMES) -> dict[str, float]:
    """Median ms per frame of each renderer that can run, frame by frame in turn
    (each in a process of its own, so that no OpenGL context disturbs another)."""
    ctx = multiprocessing.get_context("spawn")
    workers = []
    for kind in KINDS:
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_worker, args=(child, kind, subdivisions, size), daemon=True)
        proc.start()
        status, name = parent.recv()
        if status == "ok":
            workers.append((name, parent, proc))
        else:
            print(f"skipped {kind}: {name}", file=sys.stderr)
            proc.join()
    times: dict[str, list[float]] = {name: [] for name, _, _ in workers}
    try:
        for i in range(WARMUP + frames):
            k = i % len(workers)
            for name, conn, _ in workers[k:] + workers[:k]:
                conn.send(i)
                dt = conn.recv()
                if i >= WARMUP:
                    times[name].append(dt)
    finally:
        for _, conn, proc in workers:
            conn.send(None)
            proc.join(timeout=30)
    return {name: statistics.median(v) * 1e3 for name, v in times.items()}


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    args = sys.argv[1:] if argv is None else argv
    sizes = [int(a) for a in args[:1]] or [512]
    print("| renderer | triangles | size | ms per frame |")
    print("| --- | ---: | ---: | ---: |")
    for size in sizes:
        for sub in (3, 5, 7):
            for name, ms in measure(sub, size).items():
                print(f"| {name} | {20 * 4**sub:,} | {size} | {ms:.2f} |", flush=True)
    print(f"load: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
