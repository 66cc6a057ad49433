"""Frames measured from outside: this renderer and a minimal Mesa program, each
in a process of its own, drawing the frame benchmark's scene frame by frame in
turn.

Mesa's side is :file:`mesa_frames.c`, a small C program compiled with ``gcc``
into a cache folder the first time it is needed (``-lEGL -lGL``): an EGL
context on Mesa's surfaceless platform and a framebuffer object, client arrays
and ``glDrawElements``, the two lights fixed in the world, color (RGBA8) and
depth (float) read back with ``glReadPixels`` every frame, as a minimal
application draws with the fixed-function pipeline. It reads the mesh the
renderer draws (positions, normals, indices) from a binary file written here.

The renderer's side is this module run as a program (``python -m
glsl_fixedfunc.tools.bench.outside worker ...``): a :class:`Renderer`, a new
Scene per frame (``dataclasses.replace``, the camera orbiting), color and depth
read back into the :class:`Image` it returns.

Both answer one line per frame on their standard input, ``FRAME CONFIG``, with
the frame's time measured inside the process (the Mesa program from its first
GL call to the end of the depth readback; the renderer from making the frame's
Scene to the Image), so that the pipe between the processes is not timed. A
process holds any number of configurations (:class:`Config`: shading, the
light model's local viewer and two-sided lighting, GL_NORMALIZE or
GL_RESCALE_NORMAL, a uniform scale of the modelview); :func:`lockstep` sends
each frame to every (process, configuration) in turn, the order reversed every
other frame, so that all see the same load.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

SOURCE = Path(__file__).with_name("mesa_frames.c")
"""The minimal Mesa program's source."""


class OutsideError(RuntimeError):
    """The Mesa program cannot be built or run, or a process failed."""


@dataclass(frozen=True)
class Config:
    """One configuration of the frame benchmark's scene.

    ``shading``: "flat", "gouraud" or "phong" (the Mesa program draws "phong" as
    smooth shading: it has no per-fragment lighting); ``local_viewer`` and
    ``two_side``: the light model's; ``normalize``: "none", "normalize"
    (GL_NORMALIZE) or "rescale" (GL_RESCALE_NORMAL); ``scale``: a uniform scale
    in the object's matrix (the sphere's radius is 1 / scale, so that it looks
    the same size)."""

    shading: str = "gouraud"
    local_viewer: bool = False
    two_side: bool = False
    normalize: str = "none"
    scale: float = 1.0

    def mesa_arg(self) -> str:
        shade = "flat" if self.shading == "flat" else "smooth"
        return (
            f"{shade},{int(self.local_viewer)},{int(self.two_side)},{self.normalize},{self.scale!r}"
        )


def scene_for(config: Config, subdivisions: int, size: int) -> Any:
    """Frame 0 of the frame benchmark's scene in ``config``."""
    from ...model.scene import Primitive
    from .frame_scenes import frame_scene

    scene = frame_scene(subdivisions, size, config.shading)
    obj = scene.objects[0]
    s = config.scale
    obj = replace(
        obj,
        primitive=Primitive.make("icosphere", subdivisions=subdivisions, radius=1.0 / s),
        normalize=config.normalize,
        matrix=((s, 0, 0, 0), (0, s, 0, 0), (0, 0, s, 0), (0, 0, 0, 1)) if s != 1.0 else obj.matrix,
    )
    light_model = replace(
        scene.light_model, local_viewer=config.local_viewer, two_side=config.two_side
    )
    return replace(scene, objects=(obj,), light_model=light_model)


# ------------------------------------------------------------------ Mesa's side


def cache_folder() -> Path:
    """Where the compiled Mesa program is kept: ``$GLSL_FIXEDFUNC_CACHE`` or
    ``$XDG_CACHE_HOME/glsl_fixedfunc`` (``~/.cache/glsl_fixedfunc``)."""
    env = os.environ.get("GLSL_FIXEDFUNC_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "glsl_fixedfunc"


def build_mesa_program(folder: str | os.PathLike | None = None) -> Path:
    """The Mesa program's executable, compiled (gcc -O2, -lEGL -lGL -lm) into
    ``folder`` (default :func:`cache_folder`) unless a build of this source is
    there already."""
    source = SOURCE.read_bytes()
    digest = hashlib.sha256(source).hexdigest()[:16]
    out = Path(folder) if folder is not None else cache_folder()
    exe = out / f"mesa_frames-{digest}"
    if exe.is_file() and os.access(exe, os.X_OK):
        return exe
    cc = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        raise OutsideError("no C compiler (gcc) to build the minimal Mesa program")
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / f".{exe.name}.{os.getpid()}"
    cmd = [cc, "-O2", "-o", str(tmp), str(SOURCE), "-lEGL", "-lGL", "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        tmp.unlink(missing_ok=True)
        raise OutsideError(f"{' '.join(cmd)} failed: {res.stderr.strip()[-800:]}")
    os.replace(tmp, exe)
    return exe


def write_mesh(path: str | os.PathLike, mesh: Any) -> Path:
    """The mesh file the Mesa program reads: b"GFFM", uint32 vertex and index
    counts, float32 positions and normals, uint32 indices (little-endian)."""
    pos = np.ascontiguousarray(mesh.positions, "<f4")
    nrm = np.ascontiguousarray(mesh.normals, "<f4")
    idx = np.ascontiguousarray(mesh.indices, "<u4").reshape(-1)
    head = np.array([len(pos), idx.size], "<u4")
    with open(path, "wb") as f:
        f.write(b"GFFM" + head.tobytes() + pos.tobytes() + nrm.tobytes() + idx.tobytes())
    return Path(path)


# ----------------------------------------------------------------- the processes


class Process:
    """A drawing process answering ``FRAME CONFIG`` lines with its frame time."""

    def __init__(self, name: str, cmd: Sequence[str], env: dict[str, str] | None = None) -> None:
        self.name = name
        self.proc = subprocess.Popen(
            list(cmd),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            bufsize=1,
            env=env,
        )
        first = self._line()
        if not first.startswith("ready"):
            raise OutsideError(f"{name}: {first!r}")
        self.renderer = first[len("ready") :].strip()

    def _line(self) -> str:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            self.proc.wait(timeout=10)
            err = self.proc.stderr.read() if self.proc.stderr else ""
            raise OutsideError(f"{self.name} exited {self.proc.returncode}: {err[-800:]}")
        return line

    def frame(self, frame: int, config: int) -> float:
        """Draw ``frame`` in configuration ``config``; its milliseconds."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(f"{frame} {config}\n")
        self.proc.stdin.flush()
        return float(self._line().split()[0])

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                assert self.proc.stdin is not None
                self.proc.stdin.write("q\n")
                self.proc.stdin.close()
                self.proc.wait(timeout=10)
            except (OSError, subprocess.TimeoutExpired):
                self.proc.kill()
                self.proc.wait()
        for f in (self.proc.stdout, self.proc.stderr):
            if f is not None:
                f.close()


def mesa_process(
    configs: Sequence[Config], subdivisions: int, size: int, folder: Path, exe: Path
) -> Process:
    """The Mesa program holding ``configs``, which must share one mesh (flat or
    smooth shading, one scale), drawing at ``size`` x ``size``."""
    from ...geometry.triangles import build_mesh

    first = scene_for(configs[0], subdivisions, size)
    mesh = build_mesh(first.objects[0], "flat" if configs[0].shading == "flat" else "gouraud")
    digest = hashlib.sha256(mesh.positions.tobytes() + mesh.indices.tobytes()).hexdigest()[:12]
    path = folder / f"mesh-{digest}.bin"
    if not path.exists():
        write_mesh(path, mesh)
    cmd = [str(exe), str(path), str(size), str(size), *(c.mesa_arg() for c in configs)]
    return Process("the Mesa program", cmd)


def renderer_process(configs: Sequence[Config], subdivisions: int, size: int) -> Process:
    """This renderer in a Python process of its own, holding ``configs``."""
    payload = json.dumps([dataclasses.asdict(c) for c in configs])
    cmd = [
        sys.executable,
        "-m",
        "glsl_fixedfunc.tools.bench.outside",
        "worker",
        str(subdivisions),
        str(size),
        payload,
    ]
    return Process("the renderer's process", cmd)


def lockstep(series: Sequence[tuple[Process, int]], frames: int, warmup: int) -> list[list[float]]:
    """Each frame drawn by every (process, configuration) of ``series`` in turn
    (reversed every other frame); the times of the frames after ``warmup``, per
    series."""
    times: list[list[float]] = [[] for _ in series]
    order = list(range(len(series)))
    for i in range(warmup + frames):
        for k in order if i % 2 == 0 else order[::-1]:
            proc, config = series[k]
            ms = proc.frame(i, config)
            if i >= warmup:
                times[k].append(ms)
    return times


def measure_gouraud_against_mesa(
    subdivisions: int,
    size: int,
    shading: str = "gouraud",
    frames: int = 50,
    warmup: int = 3,
    folder: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """The renderer in ``shading`` and the Mesa program (smooth shading), each in
    its own process, frame by frame in turn on the camera orbit: median ms of
    each and their ratio."""
    exe = build_mesa_program(folder)
    with tempfile.TemporaryDirectory(prefix="outside-") as tmp:
        ours = renderer_process([Config(shading)], subdivisions, size)
        try:
            mesa = mesa_process([Config("gouraud")], subdivisions, size, Path(tmp), exe)
            try:
                t_ours, t_mesa = lockstep([(ours, 0), (mesa, 0)], frames, warmup)
            finally:
                mesa.close()
        finally:
            ours.close()
    o, m = statistics.median(t_ours), statistics.median(t_mesa)
    return {"ours_ms": o, "mesa_ms": m, "ratio": o / m, "mesa_renderer": mesa.renderer}


# ------------------------------------------------------------ the renderer's side


def _worker(subdivisions: int, size: int, payload: str) -> int:
    from ...render.renderer import Renderer
    from .frame_scenes import next_scene

    configs = [Config(**c) for c in json.loads(payload)]
    scenes = [scene_for(c, subdivisions, size) for c in configs]
    renderer = Renderer()
    out = sys.stdout
    try:
        out.write(f"ready {renderer.info['GL_RENDERER']}\n")
        out.flush()
        for line in sys.stdin:
            parts = line.split()
            if len(parts) != 2:
                break
            frame, which = int(parts[0]), int(parts[1])
            t0 = time.perf_counter()
            scene = scenes[which] = next_scene(scenes[which], "camera", frame)
            image = renderer.render(scene)
            color, depth = image.color, image.depth
            ms = (time.perf_counter() - t0) * 1e3
            out.write(f"{ms:.4f} {int(color[::64, ::64, 0].sum())} {float(depth[0, 0]):.3f}\n")
            out.flush()
    finally:
        renderer.close()
    return 0


if __name__ == "__main__":  # pragma: no cover - run as the renderer's process
    if len(sys.argv) == 5 and sys.argv[1] == "worker":
        sys.exit(_worker(int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]))
    for sub in (3, 5, 7):
        r = measure_gouraud_against_mesa(sub, int(sys.argv[1]) if len(sys.argv) > 1 else 512)
        print(sub, f"{r['ours_ms']:.2f} / {r['mesa_ms']:.2f} ms = {r['ratio']:.2f}x")
