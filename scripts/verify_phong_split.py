"""output.phong = "split" against per-fragment Phong, 8-bit images compared:
every scene of scenes/ (and 6 camera and 6 light orbit frames of each), every
configuration of the feature matrix, and, where it is present, the peers' scene
(icosphere of 1.3k and 20k triangles, 12 camera and 12 light orbit frames).
Prints the largest difference (LSB) and share of pixels that differ.
docs/ACCURACY.md has the figures."""

import glob
import os
from dataclasses import replace

import numpy as np

from glsl_fixedfunc import orbit, orbit_light
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.render.renderer import Renderer
from glsl_fixedfunc.verify.feature_matrix import configurations

r = Renderer()


def both(scene):
    s = scene.with_shading("phong")
    a = r.render(replace(s, output=replace(s.output, phong="split")))
    b = r.render(replace(s, output=replace(s.output, phong="per_fragment")))
    d = np.abs(a.color.astype(int) - b.color.astype(int)).max(axis=2)
    plan = r._planner.plan(replace(s, output=replace(s.output, phong="split")))
    g = sum(o.split.gouraud for o in plan.objects if o.split is not None)
    t = sum(o.split.triangles for o in plan.objects if o.split is not None)
    return int(d.max()), float((d > 0).mean()), g, t


rows = []


def report(name, scene):
    try:
        m, sh, g, t = both(scene)
    except Exception as e:
        print("ERR", name, type(e).__name__, e)
        return
    rows.append((name, m, sh, g, t))
    if m > 1:
        print("FAIL", name, m, sh)


for path in sorted(glob.glob("scenes/*.toml")):
    sc = load_scene(path)
    report(path, sc)
    for k, o in enumerate(orbit(sc, 6)):
        report(f"{path} orbit {k}", o)
    if sc.lights:
        for k, o in enumerate(orbit_light(sc, 6)):
            report(f"{path} light orbit {k}", o)
n = 0
for name, sc in configurations():
    report("fm " + name, sc)
    n += 1
peer = "../shared/bench/peer_scene.toml"
if os.path.exists(peer):
    sc = load_scene(peer)
    for sub in (3, 5):
        from glsl_fixedfunc.model.scene import Primitive

        s2 = replace(
            sc,
            objects=tuple(
                replace(o, primitive=Primitive.make("icosphere", subdivisions=sub, radius=1.0))
                for o in sc.objects
            ),
        )
        for k, o in enumerate(orbit(s2, 12)):
            report(f"peer s{sub} orbit {k}", o)
        for k, o in enumerate(orbit_light(s2, 12, light=1)):
            report(f"peer s{sub} light orbit {k}", o)
worst = max(r_[1] for r_ in rows)
print(
    "cases",
    len(rows),
    "feature matrix",
    n,
    "max LSB",
    worst,
    f"max share differing {max(r_[2] for r_ in rows):.4f}",
)
split = [r_ for r_ in rows if r_[4]]
print(
    "cases with a split",
    len(split),
    "gouraud share of their triangles %.3f"
    % (sum(r_[3] for r_ in split) / max(1, sum(r_[4] for r_ in split))),
)
