"""The benchmark point for real assets: what textures and vertex colors cost.

Two spheres (icosphere, 5 subdivisions: 20,480 triangles each), Gouraud shading,
one directional light, side by side in one frame:

- ``plain``: both in one color each, no texture (the one-color-per-object path);
- ``assets``: the left one textured (an OBJ with texture coordinates, the 8 x 8
  checker, GL_MODULATE, GL_LINEAR, GL_REPEAT), the right one with a color per
  vertex (a PLY, glColorMaterial(GL_AMBIENT_AND_DIFFUSE)).

A mesh carries either vertex colors or texture coordinates (the scene format),
so the two features are on two objects of one frame. Both scenes are timed
through the GLSL renderer and through Mesa's fixed-function pipeline in the same
run, frame by frame in turn (warm medians of render and read back); the target is
``assets`` (ours) <= 1.2 x ``plain`` (Mesa's pipeline).
"""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ...model.materials import GOLD
from ...model.scene import Camera, Light, Object, Output, Scene, Texture

TARGET = 1.2


def _write_meshes(folder: Path, subdivisions: int) -> tuple[str, str]:
    """An icosphere as an OBJ with spherical texture coordinates and as a PLY with
    a color per vertex."""
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    v = np.asarray(m.vertices)
    uv = np.stack(
        [
            (np.arctan2(v[:, 1], v[:, 0]) / (2 * np.pi) + 0.5) * 4.0,
            np.arccos(np.clip(v[:, 2], -1.0, 1.0)) / np.pi * 2.0,
        ],
        axis=1,
    )
    lines = [f"v {x:.7g} {y:.7g} {z:.7g}" for x, y, z in v]
    lines += [f"vt {s:.7g} {t:.7g}" for s, t in uv]
    lines += ["f " + " ".join(f"{a + 1}/{a + 1}" for a in f) for f in m.faces]
    obj = folder / "textured_sphere.obj"
    obj.write_text("\n".join(lines) + "\n")
    colors = np.clip(np.rint((0.5 + 0.5 * v) * 255.0), 0, 255).astype(np.uint8)
    colored = trimesh.Trimesh(v, m.faces, process=False)
    colored.visual = trimesh.visual.ColorVisuals(colored, vertex_colors=colors)
    ply = folder / "colored_sphere.ply"
    colored.export(ply)
    return str(obj), str(ply)


def asset_scenes(folder: Path, size: int = 512, subdivisions: int = 5) -> dict[str, Scene]:
    """The ``plain`` and ``assets`` scenes, their meshes written into ``folder``."""
    from ...verify.feature_matrix import data_file

    obj, ply = _write_meshes(folder, subdivisions)
    left = ((1, 0, 0, -1.1), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
    right = ((1, 0, 0, 1.1), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
    base = Scene(
        lights=(Light(position=(0.4, 0.6, 1.0, 0.0)),),
        camera=Camera(eye=(0.0, 0.0, 5.0), fovy=40.0),
        output=Output(size=(size, size)),
        shading="gouraud",
    )
    plain = replace(
        base,
        objects=(
            Object(mesh=obj, material=GOLD, matrix=left),
            Object(mesh=ply, material=GOLD, matrix=right, vertex_colors="none"),
        ),
    )
    assets = replace(
        base,
        objects=(
            Object(
                mesh=obj,
                material=GOLD,
                matrix=left,
                texture=Texture(image=data_file("checker.png")),
            ),
            Object(mesh=ply, material=GOLD, matrix=right, color_material="ambient_and_diffuse"),
        ),
    )
    return {"plain": plain, "assets": assets}


def measure_assets(
    size: int = 512, subdivisions: int = 5, warmup: int = 2, frames: int = 15
) -> dict[str, Any]:
    """Warm median frame times (ms) of both scenes through both pipelines."""
    import statistics
    import time

    from ...render.renderer import Renderer
    from ...verify.legacy import LegacyRenderer

    with tempfile.TemporaryDirectory() as tmp:
        scenes = asset_scenes(Path(tmp), size, subdivisions)
        out: dict[str, Any] = {"size": size, "triangles": 2 * 20 * 4**subdivisions}
        with Renderer() as ours, LegacyRenderer() as mesa:
            runs = [
                (f"{who} {name}", r.render, scene)
                for name, scene in scenes.items()
                for who, r in (("ours", ours), ("legacy", mesa))
            ]
            for _, render, scene in runs:
                for _ in range(warmup):
                    render(scene)
            times: dict[str, list[float]] = {label: [] for label, _, _ in runs}
            # round robin, frame by frame: every case sees the same machine load
            for _ in range(frames):
                for label, render, scene in runs:
                    t0 = time.perf_counter()
                    render(scene)
                    times[label].append((time.perf_counter() - t0) * 1e3)
        out.update({label: statistics.median(t) for label, t in times.items()})
    return out


def assets_markdown(m: dict[str, Any]) -> str:
    ratio = m["ours assets"] / m["legacy plain"]
    lines = [
        f"Textures and vertex colors, Gouraud, {m['size']} x {m['size']}, "
        f"{m['triangles']:,} triangles (warm medians):",
        "",
        "| scene | GLSL renderer ms | Mesa's pipeline ms |",
        "| --- | ---: | ---: |",
        f"| plain (one color per object) | {m['ours plain']:.2f} | {m['legacy plain']:.2f} |",
        f"| assets (textured + vertex-colored) | {m['ours assets']:.2f} "
        f"| {m['legacy assets']:.2f} |",
        "",
        f"assets (ours) / plain (Mesa): {ratio:.2f}x (target <= {TARGET}x); "
        f"assets / plain, ours: {m['ours assets'] / m['ours plain']:.2f}x, "
        f"Mesa's: {m['legacy assets'] / m['legacy plain']:.2f}x",
    ]
    return "\n".join(lines)


def main() -> int:
    import os

    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    print(assets_markdown(measure_assets()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
