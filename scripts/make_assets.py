"""Writes the small mesh and image files the scenes and the feature matrix use.

    python scripts/make_assets.py          # (re)writes them
    python scripts/make_assets.py --check  # exit 1 if a committed file differs

Everything is generated from numbers in this script (no randomness without a
fixed seed), so the files can be rebuilt byte for byte:

- ``glsl_fixedfunc/data/colored_sphere.ply``: an icosphere (3 subdivisions,
  radius 0.8) with an RGBA color per vertex (PLY ``red green blue alpha``);
- ``glsl_fixedfunc/data/checker.png``: an 8 x 8 RGBA checker with colored and
  translucent texels, and a marked bottom-left corner (texture (0, 0));
- ``glsl_fixedfunc/data/tiled_quad.obj``: a 2 x 2 square in z = 0 (4 x 4 cells)
  whose texture coordinates run from -1 to 2, so that every wrap mode shows;
- ``scenes/meshes/colored_torus.ply``: a torus colored by position;
- ``scenes/meshes/crate.obj`` + ``crate.mtl`` + ``crate.png``: a box with
  texture coordinates per face and an image of its own (``map_Kd``);
- ``scenes/meshes/dark_tiles.png``: a dark texture for the separate-specular scene;
- ``scenes/meshes/grille.png``: a 16 x 16 RGBA grille, opaque bars around
  transparent holes (alpha 0), with half-transparent rivets (alpha 100), for the
  alpha test scene.
- ``scenes/meshes/bricks.png``: a 64 x 64 brick wall, the base texture of the
  lightmap scene;
- ``scenes/meshes/lightmap.png``: a 64 x 64 gray (luminance) lightmap, two soft
  pools of light, for texture unit 1 of the lightmap scene;
- ``scenes/meshes/chrome.png``: a 64 x 64 sphere map of a sky over a checkered
  ground, for the chrome scene (GL_SPHERE_MAP);
- ``scenes/meshes/sky_px.png`` .. ``sky_nz.png``: the six 64 x 64 faces of a cube
  map (+x, -x, +y, -y, +z, -z) of the same kind of sky, for the reflection scene.
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "glsl_fixedfunc" / "data"
MESHES = ROOT / "scenes" / "meshes"


def _ply(mesh: trimesh.Trimesh, colors: np.ndarray) -> bytes:
    """A binary little-endian PLY with float vertices, uchar RGBA and int faces."""
    v = np.asarray(mesh.vertices, np.float32)
    f = np.asarray(mesh.faces, np.int32)
    head = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(v)}\n"
        "property float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
        f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n"
    ).encode()
    vdt = np.dtype([("p", "<f4", 3), ("c", "u1", 4)])
    vert = np.empty(len(v), vdt)
    vert["p"] = v
    vert["c"] = colors
    fdt = np.dtype([("n", "u1"), ("i", "<i4", 3)])
    face = np.empty(len(f), fdt)
    face["n"] = 3
    face["i"] = f
    return head + vert.tobytes() + face.tobytes()


def _png(pixels: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, format="PNG", optimize=False)
    return buf.getvalue()


def colored_sphere() -> bytes:
    m = trimesh.creation.icosphere(subdivisions=3, radius=0.8)
    u = np.asarray(m.vertices) / 0.8
    rgb = 0.5 + 0.5 * u
    rgb = np.stack([rgb[:, 0], rgb[:, 1] ** 2, 1.0 - rgb[:, 2] * 0.7], axis=1)
    alpha = 0.55 + 0.45 * (0.5 + 0.5 * np.sin(5.0 * u[:, 0] + 3.0 * u[:, 1]))
    c = np.clip(np.rint(np.hstack([rgb, alpha[:, None]]) * 255.0), 0, 255).astype(np.uint8)
    return _ply(m, c)


def colored_torus() -> bytes:
    m = trimesh.creation.torus(0.9, 0.35, 48, 24)
    v = np.asarray(m.vertices)
    angle = np.arctan2(v[:, 1], v[:, 0])
    rgb = np.stack(
        [
            0.5 + 0.5 * np.cos(angle),
            0.5 + 0.5 * np.cos(angle - 2.1),
            0.5 + 0.5 * np.cos(angle + 2.1),
        ],
        axis=1,
    )
    rgb = 0.15 + 0.85 * rgb * (0.6 + 0.4 * (v[:, 2:3] / 0.35 + 1.0) / 2.0)
    c = np.clip(np.rint(np.hstack([rgb, np.ones((len(v), 1))]) * 255.0), 0, 255)
    return _ply(m, c.astype(np.uint8))


def checker() -> bytes:
    n = 8
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")  # row i (top first), col j
    even = (i + j) % 2 == 0
    px = np.zeros((n, n, 4), np.uint8)
    px[even] = (230, 200, 60, 255)
    px[~even] = (40, 90, 200, 160)
    # a gradient along the columns, so that linear filtering has something to blend
    px[..., 0] = np.clip(px[..., 0].astype(int) + 3 * j, 0, 255)
    px[n - 1, 0] = (220, 30, 30, 255)  # bottom-left texel: texture coordinate (0, 0)
    px[0, n - 1] = (30, 200, 60, 255)  # top-right texel: (1, 1)
    return _png(px)


def _obj_text(v: np.ndarray, vt: np.ndarray, faces: np.ndarray, mtl: str | None) -> bytes:
    lines = []
    if mtl:
        lines += [f"mtllib {mtl}", "usemtl crate"]
    lines += [f"v {x:.6g} {y:.6g} {z:.6g}" for x, y, z in v]
    lines += [f"vt {s:.6g} {t:.6g}" for s, t in vt]
    lines += ["f " + " ".join(f"{a + 1}/{a + 1}" for a in tri) for tri in faces]
    return ("\n".join(lines) + "\n").encode()


def tiled_quad() -> bytes:
    n = 4
    c = np.linspace(-1.0, 1.0, n + 1)
    xs, ys = np.meshgrid(c, c, indexing="ij")
    v = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)], axis=1)
    vt = (v[:, :2] + 1.0) * 1.5 - 1.0  # -1 .. 2
    faces = []
    for i in range(n):
        for j in range(n):
            a, b, cc, d = i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1, None
            d = i * (n + 1) + j + 1
            faces += [(a, b, cc), (a, cc, d)]
    return _obj_text(v, vt, np.asarray(faces), None)


def crate() -> dict[str, bytes]:
    # a unit box, each face with its own four corners and the whole image
    v, vt, faces = [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            u_ax, v_ax = [a for a in range(3) if a != axis]
            if sign < 0:
                u_ax, v_ax = v_ax, u_ax
            if axis == 1:
                u_ax, v_ax = v_ax, u_ax
            base = len(v)
            for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0.0, 0.0, 0.0]
                p[axis] = 0.5 * sign
                p[u_ax] = 0.5 * su
                p[v_ax] = 0.5 * sv
                v.append(p)
                vt.append(((su + 1) / 2, (sv + 1) / 2))
            faces += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    v = np.asarray(v)
    faces = np.asarray(faces)
    # make every face counter-clockwise seen from outside
    n = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
    flip = np.sum(n * v[faces].mean(axis=1), axis=1) < 0
    faces[flip] = faces[flip][:, ::-1]
    s = 64
    y, x = np.mgrid[0:s, 0:s]
    wood = 0.55 + 0.25 * np.sin(x * 0.45 + 2.0 * np.sin(y * 0.08)) * np.cos(y * 0.05)
    board = ((y // 16) % 2 == 0) * 0.12
    edge = (np.minimum(np.minimum(x, s - 1 - x), np.minimum(y, s - 1 - y)) < 4) * -0.25
    k = np.clip(wood + board + edge, 0.1, 1.0)
    px = np.stack([k * 200, k * 140, k * 80], axis=-1).astype(np.uint8)
    mtl = b"newmtl crate\nKa 1 1 1\nKd 1 1 1\nmap_Kd crate.png\n"
    return {
        "crate.obj": _obj_text(v, np.asarray(vt), faces, "crate.mtl"),
        "crate.mtl": mtl,
        "crate.png": _png(px),
    }


def dark_tiles() -> bytes:
    s = 32
    y, x = np.mgrid[0:s, 0:s]
    grout = ((x % 8) == 0) | ((y % 8) == 0)
    px = np.where(grout[..., None], (10, 10, 12), (45, 25, 20)).astype(np.uint8)
    return _png(px)


def grille() -> bytes:
    n = 16
    y, x = np.mgrid[0:n, 0:n]
    bar = ((x % 4) == 0) | ((y % 4) == 0)
    px = np.zeros((n, n, 4), np.uint8)
    px[bar] = (170, 175, 185, 255)
    px[~bar] = (40, 40, 40, 0)
    rivet = ((x % 8) == 0) & ((y % 8) == 0)
    px[rivet] = (230, 120, 40, 100)
    return _png(px)


def bricks() -> bytes:
    s = 64
    y, x = np.mgrid[0:s, 0:s]
    row = y // 8
    shifted = (x + (row % 2) * 8) % 16
    mortar = ((y % 8) == 0) | (shifted == 0)
    k = 0.85 + 0.15 * np.sin(0.9 * x + 1.7 * row) * np.cos(0.6 * y)
    brick = np.stack([170 * k, 80 * k, 55 * k], axis=-1)
    px = np.where(mortar[..., None], (200, 195, 185), brick)
    return _png(np.clip(np.rint(px), 0, 255).astype(np.uint8))


def lightmap() -> bytes:
    s = 64
    y, x = (np.mgrid[0:s, 0:s] + 0.5) / s
    pools = 0.9 * np.exp(-((x - 0.3) ** 2 + (y - 0.35) ** 2) / 0.03)
    pools += 0.7 * np.exp(-((x - 0.72) ** 2 + (y - 0.7) ** 2) / 0.02)
    k = np.clip(0.2 + pools, 0.0, 1.0)  # 0.5 is "as lit" under GL_RGB_SCALE 2
    return _png(np.rint(k * 255).astype(np.uint8))  # mode L: a luminance texture


def _sky(d: np.ndarray) -> np.ndarray:
    """The color seen in unit directions ``d`` (..., 3), z up: a blue sky graded to
    the horizon, a sun, and a checkered ground, as 8-bit RGB."""
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    up = np.clip(z, 0.0, 1.0)[..., None]
    sky = (1 - up) * np.array([0.85, 0.9, 1.0]) + up * np.array([0.2, 0.4, 0.85])
    sun_dir = np.array([0.2, 0.15, 0.97]) / np.linalg.norm([0.2, 0.15, 0.97])
    sun = np.clip((d @ sun_dir - 0.97) * 25.0, 0.0, 1.0)[..., None]
    sky = sky + sun * np.array([1.0, 0.9, 0.6])
    t = -0.6 / np.minimum(z, -1e-3)  # the ground plane z = -0.6
    check = (np.floor(x * t * 1.5) + np.floor(y * t * 1.5)) % 2 == 0
    ground = np.where(check[..., None], (0.45, 0.35, 0.25), (0.15, 0.12, 0.1))
    far = np.clip(1.0 + 3.0 * z, 0.0, 1.0)[..., None]  # toward the horizon: its mean
    ground = (1 - far) * ground + far * np.array([0.3, 0.235, 0.175])
    color = np.where((z < 0)[..., None], ground, sky)
    return np.clip(np.rint(color * 255), 0, 255).astype(np.uint8)


def chrome() -> bytes:
    """A sphere map (section 2.11.4): texel (s, t) shows the direction a mirror
    sphere reflects there toward a viewer on +z; the sky's up is +y here."""
    s = 64
    t, u = (np.mgrid[s - 1 : -1 : -1, 0:s] + 0.5) / s  # row 0 at the top: t = 1
    nx, ny = 2 * u - 1, 2 * t - 1
    r2 = nx**2 + ny**2
    nz = np.sqrt(np.clip(1 - r2, 0, 1))
    n = np.stack([nx, ny, nz], axis=-1)
    r = 2 * nz[..., None] * n - np.array([0.0, 0.0, 1.0])  # reflect (0, 0, -1)
    world = np.stack([r[..., 0], -r[..., 2], r[..., 1]], axis=-1)  # eye y up -> z up
    px = _sky(world)
    px[r2 > 1] = (0, 0, 0)
    return _png(px)


SKY_FACES = ("px", "nx", "py", "ny", "pz", "nz")


def sky_faces() -> dict[str, bytes]:
    """The six faces of a cube map, each as glTexImage2D's cube face (table 3.21:
    the face's s and t axes), row 0 at the top as the files are read."""
    s = 64
    a = (np.arange(s) + 0.5) / s * 2 - 1
    sc, tc = np.meshgrid(a, a)  # sc along columns, tc along rows (row 0: tc = -1)
    one = np.ones_like(sc)
    # table 3.21: major axis and the sc, tc of each face
    dirs = {
        "px": (one, -tc, -sc),
        "nx": (-one, -tc, sc),
        "py": (sc, one, tc),
        "ny": (sc, -one, -tc),
        "pz": (sc, -tc, one),
        "nz": (-sc, -tc, -one),
    }
    out = {}
    for name in SKY_FACES:
        d = np.stack(dirs[name], axis=-1)
        d = d / np.linalg.norm(d, axis=-1, keepdims=True)
        world = np.stack([d[..., 0], -d[..., 2], d[..., 1]], axis=-1)  # GL y up -> z up
        out[f"sky_{name}.png"] = _png(_sky(world))
    return out


def files() -> dict[Path, bytes]:
    out = {
        DATA / "colored_sphere.ply": colored_sphere(),
        DATA / "checker.png": checker(),
        DATA / "tiled_quad.obj": tiled_quad(),
        MESHES / "colored_torus.ply": colored_torus(),
        MESHES / "dark_tiles.png": dark_tiles(),
        MESHES / "grille.png": grille(),
        MESHES / "bricks.png": bricks(),
        MESHES / "lightmap.png": lightmap(),
        MESHES / "chrome.png": chrome(),
    }
    out.update({MESHES / name: data for name, data in sky_faces().items()})
    out.update({MESHES / name: data for name, data in crate().items()})
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="compare instead of writing")
    args = p.parse_args()
    stale = []
    for path, data in files().items():
        if args.check:
            if not path.exists() or path.read_bytes() != data:
                stale.append(str(path.relative_to(ROOT)))
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
    if stale:
        print("out of date: " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
