"""Long runs: many renders in one process, many Renderer lifetimes, renders in
worker processes. ``python -m glsl_fixedfunc.tools.soak`` runs the full version
(10,000 renders of a few scenes, then 2,000 at random sizes with ever new
meshes); the test suite runs a short one.

The rule for threads: a Renderer belongs to the thread that created it (its
OpenGL context is current there). Create one Renderer per thread, or one per
worker process, made with the ``spawn`` or ``forkserver`` start method: a
process forked from one that had a context gets a RenderError that says so.
Rendering from another thread raises a RenderError that says so.
"""

from __future__ import annotations

import argparse
import gc
import multiprocessing as mp
import random
import time
from dataclasses import dataclass, replace

from ..model.scene import Fog, Light, LightModel, Material, Object, Output, Primitive, Scene


def rss_bytes() -> int:
    """This process's resident set size (Linux /proc; 0 elsewhere)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def mixed_scenes() -> list[Scene]:
    """A handful of scenes of different shapes and sizes, cycled through."""
    sphere = Object(primitive=Primitive.make("icosphere", subdivisions=2))
    torus = Object(
        primitive=Primitive.make("torus", major_segments=24, minor_segments=12),
        material=Material(specular=(1, 1, 1, 1), shininess=30),
        shading="phong",
    )
    plane = Object(primitive=Primitive.make("plane", subdivisions=8), shading="flat")
    base = Scene(objects=(sphere,), output=Output(size=(64, 64)))
    return [
        base,
        replace(base, objects=(torus,), output=Output(size=(96, 48))),
        replace(
            base,
            objects=(plane, sphere),
            lights=(Light(position=(0, 1, 2, 1), spot_cutoff=40, spot_exponent=4),),
            output=Output(size=(32, 80)),
        ),
        replace(
            base,
            fog=Fog(mode="exp2", density=0.3),
            light_model=LightModel(two_side=True, local_viewer=True),
            output=Output(size=(128, 128), samples=4),
        ),
    ]


def random_scene(rng: random.Random, base: list[Scene]) -> Scene:
    """One of ``base`` at a random size between 16 and 384 pixels a side, and
    every other time with a mesh no earlier scene had (a new tessellation)."""
    scene = base[rng.randrange(len(base))]
    size = (rng.randint(16, 384), rng.randint(16, 384))
    if rng.random() < 0.5:
        radius = round(rng.uniform(0.5, 1.5), 6)
        obj = Object(
            primitive=Primitive.make(
                "uv_sphere", rings=rng.randint(4, 24), segments=rng.randint(4, 24), radius=radius
            ),
            shading=rng.choice(("flat", "gouraud", "phong")),
        )
        scene = replace(scene, objects=(obj,))
    return replace(scene, output=replace(scene.output, size=size))


@dataclass(frozen=True)
class LoopReport:
    renders: int
    seconds: float
    rss_after_warmup: int
    rss_end: int

    @property
    def growth(self) -> float:
        return (self.rss_end - self.rss_after_warmup) / max(self.rss_after_warmup, 1)


def render_loop(
    renders: int, warmup: int = 200, backend: str = "egl", *, seed: int | None = None
) -> LoopReport:
    """``renders`` renders of mixed scenes and sizes in one Renderer; RSS after the
    warm-up and at the end. With ``seed``, every render is a :func:`random_scene`
    (random sizes, new meshes), the pattern that fills unbounded caches."""
    from ..render.renderer import Renderer

    scenes = mixed_scenes()
    rng = random.Random(seed)

    def scene(i: int) -> Scene:
        return scenes[i % len(scenes)] if seed is None else random_scene(rng, scenes)

    with Renderer(backend) as r:
        for i in range(warmup):
            r.render(scene(i))
        gc.collect()
        start_rss = rss_bytes()
        t0 = time.perf_counter()
        for i in range(renders):
            img = r.render(scene(i))
            if img.color.shape[2] != 4:  # pragma: no cover - a sanity check that reads the result
                raise AssertionError("bad image")
        seconds = time.perf_counter() - t0
        gc.collect()
        return LoopReport(renders, seconds, start_rss, rss_bytes())


def create_close_cycles(cycles: int, backend: str = "egl") -> tuple[int, int]:
    """Create, render with and close a Renderer ``cycles`` times; (RSS after the
    first few, RSS at the end)."""
    from ..render.renderer import Renderer

    scene = mixed_scenes()[0]
    first = 0
    for i in range(cycles):
        with Renderer(backend) as r:
            r.render(scene)
        if i == min(4, cycles - 1):
            gc.collect()
            first = rss_bytes()
    gc.collect()
    return first, rss_bytes()


def _worker(job: tuple[int, int]) -> tuple[int, int, int]:
    """In a spawned process: its own Renderer, a few renders; returns a checksum."""
    import os

    from ..render.renderer import Renderer

    index, renders = job
    scenes = mixed_scenes()
    total = 0
    with Renderer() as r:
        for i in range(renders):
            total += int(r.render(scenes[(index + i) % len(scenes)]).color.sum())
    return index, os.getpid(), total


def worker_renders(workers: int = 2, jobs: int = 4, renders: int = 5) -> list[tuple[int, int, int]]:
    """Renders from ``workers`` spawned processes; results in job order."""
    ctx = mp.get_context("spawn")
    with ctx.Pool(workers) as pool:
        return sorted(pool.map(_worker, [(j, renders) for j in range(jobs)]))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m glsl_fixedfunc.tools.soak", description=__doc__)
    p.add_argument("--renders", type=int, default=10_000)
    p.add_argument("--random-renders", type=int, default=2_000)
    p.add_argument("--cycles", type=int, default=100)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    rep = render_loop(args.renders)
    print(
        f"{rep.renders} renders in {rep.seconds:.1f} s; RSS after warm-up "
        f"{rep.rss_after_warmup / 2**20:.1f} MiB, at the end {rep.rss_end / 2**20:.1f} MiB "
        f"({rep.growth:+.2%})"
    )
    rnd = render_loop(args.random_renders, warmup=1000, seed=1)
    print(
        f"{rnd.renders} renders at random sizes (16-384) with new meshes in {rnd.seconds:.1f} s; "
        f"RSS after warm-up {rnd.rss_after_warmup / 2**20:.1f} MiB, at the end "
        f"{rnd.rss_end / 2**20:.1f} MiB ({rnd.growth:+.2%})"
    )
    first, last = create_close_cycles(args.cycles)
    print(
        f"{args.cycles} Renderer create/close cycles: RSS {first / 2**20:.1f} MiB after 5, "
        f"{last / 2**20:.1f} MiB at the end ({(last - first) / max(first, 1):+.2%})"
    )
    res = worker_renders(args.workers, jobs=2 * args.workers)
    pids = {pid for _, pid, _ in res}
    print(f"{len(res)} jobs rendered in {len(pids)} spawned worker processes")
    ok = rep.growth < 0.05 and rnd.growth < 0.05
    print("RSS growth under 5%: " + ("yes" if ok else "NO"))
    return 0 if ok else 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
