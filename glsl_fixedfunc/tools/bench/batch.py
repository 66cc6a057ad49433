"""``glsl-fixedfunc bench --batch``: images per second for many scenes, four ways.

For each image size (256x256 and 512x512) the bench writes ``--scenes`` scene
files (200 by default) of mixed shading (flat, Gouraud and Phong in turn) over
four primitives (icospheres, a torus, a UV sphere, a box), one to three lights
and varied materials, and renders them:

- (a) one CLI process per scene (``glsl-fixedfunc render S -o S.png``), each
  paying interpreter start, imports and context creation; timed on the first
  ``--per-process`` scenes (all of them where that is the count), one after
  the other;
- (b) one ``glsl-fixedfunc render DIR --out-dir OUT --jobs 1`` command;
- (c) the same with ``--jobs 2``;
- (d) the same with ``--scheduler`` on a ``distributed.LocalCluster`` of 2
  worker processes (one thread each, ``LP_NUM_THREADS=0``), started before
  the timing (its start is reported apart); skipped without the dask extra.

Every figure is the wall time of the whole command, process start included,
divided into the number of images. Before timing, one scene per shading mode is
rendered once so that Mesa's on-disk shader cache holds the programs in every
case alike. The images of (b), (c) and (d) are compared with each other and
(a)'s with (b)'s: the bench fails if any differ. The load average of the
machine before and after is recorded: the figures are only as quiet as it was.

Writes ``batch.md`` (the table), ``batch.csv`` and ``batch.json`` into the
output folder.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

SIZES = (256, 512)
MODES = ("flat", "gouraud", "phong")
PRIMITIVES = (
    '{ kind = "icosphere", subdivisions = 3 }',
    '{ kind = "torus", major_segments = 48, minor_segments = 24 }',
    '{ kind = "uv_sphere", rings = 24, segments = 32 }',
    '{ kind = "icosphere", subdivisions = 4 }',
    '{ kind = "box" }',
)
WAYS = {
    "a": "one CLI process per scene",
    "b": "one --out-dir command, --jobs 1",
    "c": "one --out-dir command, --jobs 2",
    "d": "--scheduler, 2-worker LocalCluster",
}


def scene_text(i: int, size: int) -> str:
    """Scene ``i`` of the bench: shading, primitive, lights and colors vary with ``i``."""
    mode = MODES[i % 3]
    prim = PRIMITIVES[(i // 3) % len(PRIMITIVES)]
    r, g, b = 0.3 + 0.6 * ((i * 37) % 100) / 100, 0.3 + 0.5 * ((i * 53) % 100) / 100, 0.2
    lights = [
        f"[[lights]]\nposition = [{1 + 0.01 * i:.3f}, 1.0, 1.0, 0.0]\n",
        "[[lights]]\nposition = [-2.0, 1.0, 2.0, 1.0]\ndiffuse = [0.4, 0.4, 0.6, 1.0]\n"
        "linear_attenuation = 0.1\n",
        "[[lights]]\nposition = [0.0, 3.0, 1.0, 1.0]\nspot_direction = [0.0, -1.0, -0.3]\n"
        "spot_cutoff = 40.0\nspot_exponent = 4.0\n",
    ][: 1 + i % 3]
    return (
        "format = 1\n"
        f"[output]\nsize = [{size}, {size}]\n"
        f"[camera]\neye = [0.0, {0.5 + 0.01 * (i % 50):.3f}, 3.2]\n"
        + "".join(lights)
        + f'[[objects]]\nprimitive = {prim}\nshading = "{mode}"\n'
        f"material = {{ diffuse = [{r:.3f}, {g:.3f}, {b:.3f}, 1.0], "
        "specular = [0.6, 0.6, 0.6, 1.0], shininess = 40.0 }\n"
        f"transform = [{{ rotate = [{(i * 7) % 360}, 0.3, 1.0, 0.2] }}]\n"
    )


def make_scenes(folder: Path, count: int, size: int) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(count):
        p = folder / f"s{i:04d}.toml"
        p.write_text(scene_text(i, size), encoding="utf-8")
        paths.append(p)
    return paths


def _cli() -> list[str]:
    return [sys.executable, "-m", "glsl_fixedfunc"]


def _run(args: list[str], env: dict[str, str] | None = None) -> float:
    start = time.perf_counter()
    res = subprocess.run(
        [*_cli(), *args], capture_output=True, text=True, env={**os.environ, **(env or {})}
    )
    wall = time.perf_counter() - start
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(args[:3])}... exited {res.returncode}: {res.stderr[-500:]}")
    return wall


def _pngs(folder: Path) -> dict[str, np.ndarray]:
    from PIL import Image

    return {p.stem: np.asarray(Image.open(p)) for p in sorted(folder.glob("*.png"))}


def _same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    keys = set(a) & set(b)
    return bool(keys) and all(np.array_equal(a[k], b[k]) for k in keys)


def _load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover
        return "?"


def _cluster() -> Any:
    try:
        import distributed
    except ModuleNotFoundError:
        return None
    import logging

    return distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.CRITICAL,
        env={"LP_NUM_THREADS": "0"},
    )


def run_batch_bench(
    out: str | os.PathLike[str],
    *,
    scenes: int = 200,
    per_process: int = 50,
    sizes: tuple[int, ...] = SIZES,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Measure every way at every size; write the report into ``out``; the rows."""
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="gff-batch-bench-"))
    rows: list[dict[str, Any]] = []
    load_before = _load()
    cluster = client_address = None
    cluster_start_s = None
    try:
        t = time.perf_counter()
        cluster = _cluster()
        if cluster is not None:
            cluster_start_s = time.perf_counter() - t
            client_address = cluster.scheduler_address
        for size in sizes:
            rows += _bench_size(
                work / str(size), size, scenes, per_process, client_address, progress
            )
    finally:
        if cluster is not None:
            cluster.close()
        shutil.rmtree(work, ignore_errors=True)
    meta = {
        "machine": _machine(),
        "load average before": load_before,
        "load average after": _load(),
        "LocalCluster start s": None if cluster_start_s is None else round(cluster_start_s, 2),
        "worker start s (--jobs 2: 2 spawned workers until each has its Renderer, "
        "median of 3)": round(worker_start_s(2), 2),
        "scenes per size": scenes,
        "scenes timed for (a)": min(per_process, scenes),
    }
    write_report(rows, meta, out_dir)
    return rows


def worker_start_s(workers: int = 2, runs: int = 3) -> float:
    """How long ``workers`` spawned batch workers take from the start until every
    one has made its Renderer and said so (what ``--jobs N`` pays before its first
    scene), the median of ``runs`` starts."""
    from ...batch.jobs import BatchOptions
    from ...batch.pool import _Pool

    times = []
    for _ in range(runs):
        start = time.perf_counter()
        pool = _Pool(BatchOptions(), workers, None)
        times.append(time.perf_counter() - start)
        pool.close()
    return statistics.median(times)


def _bench_size(
    folder: Path,
    size: int,
    count: int,
    per_process: int,
    scheduler: str | None,
    progress: bool,
) -> list[dict[str, Any]]:
    def say(text: str) -> None:
        if progress:
            print(f"[{size}x{size}] {text}", file=sys.stderr, flush=True)

    paths = make_scenes(folder / "scenes", count, size)
    warm = folder / "warm"
    _run(["render", *map(str, paths[:3]), "--out-dir", str(warm), "--quiet"])  # shader cache
    results: dict[str, tuple[float, int, Path]] = {}
    sample = paths[: min(per_process, count)]
    say(f"(a) {len(sample)} CLI processes")
    a_out = folder / "a"
    a_out.mkdir()
    start = time.perf_counter()
    for p in sample:
        _run(["render", str(p), "-o", str(a_out / f"{p.stem}.png")])
    results["a"] = (time.perf_counter() - start, len(sample), a_out)
    batch = ["render", str(folder / "scenes"), "--quiet"]
    for way, extra in (("b", ["--jobs", "1"]), ("c", ["--jobs", "2"])):
        say(f"({way}) {' '.join(extra)}")
        o = folder / way
        results[way] = (_run([*batch, "--out-dir", str(o), *extra]), count, o)
    if scheduler is not None:
        say("(d) --scheduler")
        o = folder / "d"
        results["d"] = (_run([*batch, "--out-dir", str(o), "--scheduler", scheduler]), count, o)
    images = {way: _pngs(o) for way, (_, _, o) in results.items()}
    for way, got in images.items():
        if not _same(got, images["b"]):
            raise RuntimeError(f"({way}) wrote images that differ from (b)'s at {size}x{size}")
    rate = {way: n / wall for way, (wall, n, _) in results.items()}
    rows = []
    for way, (wall, n, _) in results.items():
        rows.append(
            {
                "size": f"{size}x{size}",
                "way": way,
                "what": WAYS[way],
                "images": n,
                "wall_s": round(wall, 3),
                "images_per_s": round(rate[way], 2),
                "vs_a": round(rate[way] / rate["a"], 2),
                "vs_b": round(rate[way] / rate["b"], 2),
            }
        )
    return rows


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:  # pragma: no cover
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover
        usable = os.cpu_count() or 0
    renderer = "?"
    try:
        from ...render.renderer import Renderer

        with Renderer() as r:
            renderer = r.info["GL_RENDERER"] + ", " + r.info["GL_VERSION"]
    except Exception:  # pragma: no cover - reported as unknown
        pass
    return f"{cpu}, {usable} cores; {renderer}; Python {platform.python_version()}"


COLUMNS = ("size", "way", "what", "images", "wall_s", "images_per_s", "vs_a", "vs_b")


def write_report(rows: list[dict[str, Any]], meta: dict[str, Any], out: Path) -> None:
    with open(out / "batch.csv", "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    (out / "batch.json").write_text(
        json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n", encoding="utf-8"
    )
    (out / "batch.md").write_text(render_table(rows, meta), encoding="utf-8")


def render_table(rows: list[dict[str, Any]], meta: dict[str, Any]) -> str:
    lines = [
        "| size | way | images | wall s | images/s | vs (a) | vs (b) |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        lines.append(
            f"| {r['size']} | ({r['way']}) {r['what']} | {r['images']} | {r['wall_s']:.2f} "
            f"| {r['images_per_s']:.1f} | {r['vs_a']:.1f}x | {r['vs_b']:.2f}x |"
        )
    notes = [f"- {k}: {v}" for k, v in meta.items()]
    return "\n".join(lines) + "\n\n" + "\n".join(notes) + "\n"


def cmd_batch_bench(args: Any) -> int:
    rows = run_batch_bench(
        args.out, scenes=args.scenes, per_process=args.per_process, progress=True
    )
    print((Path(args.out) / "batch.md").read_text(encoding="utf-8"))
    print(f"Wrote batch.md, batch.csv, batch.json in {args.out} ({len(rows)} rows)")
    return 0
