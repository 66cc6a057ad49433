"""What the extra per-pixel outputs cost: color and depth alone against color,
depth and the outputs named (instance, normal; default both), two icospheres of 4
subdivisions under one directional light at 512^2 and 1024^2, Gouraud and Phong;
the median of alternating runs, as the table of docs/SPEED.md.

    .venv/bin/python scripts/bench_outputs.py [instance] [normal] [--runs N]
"""

from __future__ import annotations

import argparse
import statistics
import time

from glsl_fixedfunc import Light, Object, Output, Primitive, Renderer, Scene


def scene(size: int, shading: str, **outputs: bool) -> Scene:
    spheres = tuple(
        Object(
            primitive=Primitive.make("icosphere", subdivisions=4, radius=0.45),
            matrix=((1, 0, 0, dx), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)),
            shading=shading,
        )
        for dx in (-0.5, 0.5)
    )
    return Scene(
        objects=spheres,
        lights=(Light(position=(1, 1, 1, 0)),),
        output=Output(size=(size, size), **outputs),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("outputs", nargs="*", choices=("instance", "normal"))
    parser.add_argument("--runs", type=int, default=31)
    args = parser.parse_args()
    outputs = args.outputs or ["instance", "normal"]
    print(f"| size | shading | color + depth (ms) | + {' + '.join(outputs)} (ms) | ratio |")
    print("| --- | --- | --- | --- | --- |")
    with Renderer() as r:
        for size in (512, 1024):
            for shading in ("gouraud", "phong"):
                alone = scene(size, shading)
                more = scene(size, shading, **dict.fromkeys(outputs, True))
                times: dict[int, list[float]] = {0: [], 1: []}
                for s in (alone, more):  # compiled, targets made
                    r.render(s)
                    r.render(s)
                for _ in range(args.runs):
                    for k, s in enumerate((alone, more)):
                        t = time.perf_counter()
                        r.render(s)
                        times[k].append(time.perf_counter() - t)
                a, b = (statistics.median(times[k]) * 1e3 for k in (0, 1))
                print(f"| {size}^2 | {shading} | {a:.1f} | {b:.1f} | {b / a:.2f}x |")


if __name__ == "__main__":
    main()
