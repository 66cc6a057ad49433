"""What a change costs scenes with one texture or none: the frame time of three demo
scenes at 512^2 (Gouraud and Phong) drawn by two checkouts of the project, each in
a process of its own per round, the order swapped every round; the median over the
rounds of each round's median of 31 frames, and their ratio.

    .venv/bin/python scripts/bench_texture_units.py OLD_CHECKOUT NEW_CHECKOUT [--rounds N]

(for example two ``git archive`` exports: before and after a change).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

SCENES = ("textured_crate", "separate_specular_texture", "gold_sphere")

ONE_ROUND = r"""
import json, sys, time
from dataclasses import replace
from glsl_fixedfunc import Renderer, load_scene

root, names = sys.argv[1], sys.argv[2:]
out = {}
with Renderer() as r:
    for name in names:
        scene = load_scene(f"{root}/scenes/{name}.toml").with_size(512, 512)
        for mode in ("gouraud", "phong"):
            s = scene.with_shading(mode)
            for _ in range(5):
                r.render(s)
            times = []
            for _ in range(31):
                t = time.perf_counter()
                r.render(s)
                times.append(time.perf_counter() - t)
            out[f"{name} {mode}"] = sorted(times)[15] * 1e3
print(json.dumps(out))
"""


def one_round(root: str) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": root}
    done = subprocess.run(
        [sys.executable, "-c", ONE_ROUND, root, *SCENES],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--rounds", type=int, default=6)
    args = parser.parse_args()
    runs: dict[str, list[dict[str, float]]] = {"old": [], "new": []}
    for k in range(args.rounds):
        order = [("old", args.old), ("new", args.new)]
        for tag, root in order if k % 2 == 0 else order[::-1]:
            runs[tag].append(one_round(root))
    print("| scene, shading | old (ms) | new (ms) | new / old |")
    print("| --- | --- | --- | --- |")
    for key in runs["old"][0]:
        old = statistics.median(r[key] for r in runs["old"])
        new = statistics.median(r[key] for r in runs["new"])
        print(f"| {key} | {old:.2f} | {new:.2f} | {new / old:.3f} |")


if __name__ == "__main__":
    main()
