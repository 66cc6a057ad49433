"""output.phong = "split" against Gouraud and per-fragment Phong: the frames of
bench --frames (camera orbiting, 512 x 512, a directional and a point light),
the three drawn in turn frame by frame (alternating order); medians of
Renderer.prepare (the plan, with the split's classification) and of render of
the prepared scene (uploads, draws, readback). docs/SPEED.md has the figures."""

import statistics
import time
from dataclasses import replace

from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.tools.bench.frames import frame_scene, next_scene

r = Renderer()
N = 30
for sub in (3, 5):
    g = frame_scene(sub, 512, "gouraud")
    p = frame_scene(sub, 512, "phong")
    sc = {
        "gouraud": g,
        "split": replace(p, output=replace(p.output, phong="split")),
        "per_fragment": p,
    }
    t = {m: [] for m in sc}
    pr = {m: [] for m in sc}
    for i in range(N):
        for m in sc if i % 2 else list(sc)[::-1]:
            sc[m] = next_scene(sc[m], "camera", i)
            a = time.perf_counter()
            r.prepare(sc[m])
            b = time.perf_counter()
            r.render(sc[m])
            c = time.perf_counter()
            pr[m].append(b - a)
            t[m].append(c - b)
    med = {
        m: (round(statistics.median(pr[m][3:]) * 1e3, 2), round(statistics.median(v[3:]) * 1e3, 2))
        for m, v in t.items()
    }
    print(sub, "prepare, draw ms:", med)
