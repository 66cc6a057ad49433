"""``glsl-fixedfunc bench --startup``: the first image from outside, process start
to exit, as a user meets it.

Timed in turn, ``runs`` times each (median and fastest reported): the command
``glsl-fixedfunc render gold_sphere.toml -o out.png`` (the demo scene, 512 x
512); as the reference, a minimal Python program that draws the same sphere
with Mesa's own fixed-function pipeline and saves it the same way
(:data:`MESA_PROGRAM`: ctypes EGL on Mesa's surfaceless display, client arrays,
glReadPixels, Pillow's PNG); ``python -c "import glsl_fixedfunc"``; ``python -c
"import numpy"`` and ``python -c pass``, what every such program pays. Byte
code is written to a private cache folder (``PYTHONPYCACHEPREFIX``, filled by
one untimed run of each), as an installed package has its ``.pyc`` files,
even where ``PYTHONDONTWRITEBYTECODE`` is set. The report
(``startup.md``) ends with ``python -X importtime`` of the import and of the
command: the modules each imports, slowest first.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from .batch import _load

GOLD_SPHERE = Path(__file__).resolve().parents[3] / "scenes" / "gold_sphere.toml"
"""The demo scene, from the source tree's ``scenes/``."""

MESA_PROGRAM = """# Mesa's fixed-function pipeline, minimal: a lit sphere, read back, saved.
import ctypes
import sys

import numpy as np
from PIL import Image

egl = ctypes.CDLL("libEGL.so.1")
gl = ctypes.CDLL("libGL.so.1")
vp, i32 = ctypes.c_void_p, ctypes.c_int
egl.eglGetProcAddress.restype = vp
egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
def proc(name, res, *args):
    return ctypes.CFUNCTYPE(res, *args)(egl.eglGetProcAddress(name.encode()))
get_display = proc("eglGetPlatformDisplayEXT", vp, i32, vp, vp)
for f, res, args in [
    ("eglInitialize", i32, [vp, vp, vp]), ("eglBindAPI", i32, [i32]),
    ("eglChooseConfig", i32, [vp, vp, vp, i32, vp]),
    ("eglCreateContext", vp, [vp, vp, vp, vp]), ("eglMakeCurrent", i32, [vp, vp, vp, vp]),
]:
    getattr(egl, f).restype, getattr(egl, f).argtypes = res, args
dpy = get_display(0x31DD, None, None)  # EGL_PLATFORM_SURFACELESS_MESA
egl.eglInitialize(dpy, None, None)
egl.eglBindAPI(0x30A2)  # EGL_OPENGL_API
attrs = (i32 * 3)(0x3040, 0x0008, 0x3038)  # EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT
config, n = vp(), i32()
egl.eglChooseConfig(dpy, attrs, ctypes.byref(config), 1, ctypes.byref(n))
ctx = egl.eglCreateContext(dpy, config, None, None)
assert egl.eglMakeCurrent(dpy, None, None, ctx)

W = H = 512
u = ctypes.c_uint
gen_fb = proc("glGenFramebuffers", None, i32, vp)
bind_fb = proc("glBindFramebuffer", None, u, u)
gen_rb = proc("glGenRenderbuffers", None, i32, vp)
bind_rb = proc("glBindRenderbuffer", None, u, u)
rb_storage = proc("glRenderbufferStorage", None, u, u, i32, i32)
fb_rb = proc("glFramebufferRenderbuffer", None, u, u, u, u)
fb, rbs = u(), (u * 2)()
gen_fb(1, ctypes.byref(fb)); bind_fb(0x8D40, fb.value)
gen_rb(2, rbs)
for rb, fmt, att in ((rbs[0], 0x8058, 0x8CE0), (rbs[1], 0x81A6, 0x8D00)):  # RGBA8, DEPTH24
    bind_rb(0x8D41, rb); rb_storage(0x8D41, fmt, W, H); fb_rb(0x8D40, att, 0x8D41, rb)

# a UV sphere of 5,120 triangles (the demo's icosphere has as many)
rings, segs = 41, 64
th, ph = np.meshgrid(
    np.linspace(0, np.pi, rings), np.linspace(0, 2 * np.pi, segs + 1), indexing="ij"
)
v = np.stack([np.sin(th) * np.cos(ph), np.cos(th), np.sin(th) * np.sin(ph)], -1).reshape(-1, 3)
v = np.ascontiguousarray(v, np.float32)
i, j = np.meshgrid(np.arange(rings - 1), np.arange(segs), indexing="ij")
a, b = i * (segs + 1) + j, (i + 1) * (segs + 1) + j
idx = np.ascontiguousarray(np.stack([a, b, b + 1, a, b + 1, a + 1], -1).reshape(-1), np.uint32)

F = ctypes.c_float
def fv(*x):
    return (F * len(x))(*x)
gl.glFrustum.argtypes = [ctypes.c_double] * 6
gl.glTranslatef.argtypes = [F] * 3
gl.glMaterialf.argtypes = [u, u, F]
gl.glClearColor.argtypes = [F] * 4
gl.glViewport(0, 0, W, H)
gl.glClearColor(0.1, 0.1, 0.15, 1.0)
gl.glClear(0x4100)
gl.glEnable(0x0B71)  # depth test
gl.glMatrixMode(0x1701); gl.glLoadIdentity(); gl.glFrustum(-0.414, 0.414, -0.414, 0.414, 1.0, 100.0)
gl.glMatrixMode(0x1700); gl.glLoadIdentity()
gl.glEnable(0x0B50); gl.glEnable(0x4000)  # lighting, light 0
gl.glLightfv(0x4000, 0x1203, fv(0.0, -0.5, 0.5, 1.0))
gl.glLightfv(0x4000, 0x1202, fv(1, 1, 1, 1))
gl.glTranslatef(0.0, 0.0, -3.0)
gl.glMaterialfv(0x0408, 0x1200, fv(0.25, 0.20, 0.07, 1.0))
gl.glMaterialfv(0x0408, 0x1201, fv(0.75, 0.61, 0.23, 1.0))
gl.glMaterialfv(0x0408, 0x1202, fv(0.63, 0.56, 0.37, 1.0))
gl.glMaterialf(0x0408, 0x1601, 51.0)
gl.glEnableClientState(0x8074); gl.glEnableClientState(0x8075)  # vertex, normal arrays
gl.glVertexPointer(3, 0x1406, 0, v.ctypes.data_as(vp))
gl.glNormalPointer(0x1406, 0, v.ctypes.data_as(vp))
gl.glDrawElements(0x0004, idx.size, 0x1405, idx.ctypes.data_as(vp))
rgba = np.empty((H, W, 4), np.uint8)
gl.glReadPixels(0, 0, W, H, 0x1908, 0x1401, rgba.ctypes.data_as(vp))
Image.fromarray(rgba[::-1]).save(sys.argv[1])
"""


def _env(cache: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = cache
    return env


def _commands(folder: Path) -> dict[str, list[str]]:
    py = sys.executable
    mesa = folder / "mesa_minimal.py"
    mesa.write_text(MESA_PROGRAM, encoding="utf-8")
    scene = folder / "gold_sphere.toml"
    scene.write_text(GOLD_SPHERE.read_text(encoding="utf-8"), encoding="utf-8")
    return {
        "glsl-fixedfunc render gold_sphere.toml -o out.png": [
            py, "-m", "glsl_fixedfunc", "render", str(scene), "-o", str(folder / "out.png"),
        ],
        "minimal Mesa fixed-function program (reference)": [
            py, str(mesa), str(folder / "mesa.png"),
        ],
        "python -c 'import glsl_fixedfunc'": [py, "-c", "import glsl_fixedfunc"],
        "python -c 'import numpy'": [py, "-c", "import numpy"],
        "python -c pass": [py, "-c", "pass"],
    }  # fmt: skip


def _run(cmd: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[:4])} exited {res.returncode}: {res.stderr[-800:]}")
    return wall


def importtime(cmd: list[str], env: dict[str, str], top: int = 15) -> list[tuple[str, int, int]]:
    """``python -X importtime`` of ``cmd``: (module, self us, cumulative us) of the
    modules imported at the top level of the program (not those under them),
    slowest first."""
    res = subprocess.run(
        [cmd[0], "-X", "importtime", *cmd[1:]], capture_output=True, text=True, env=env
    )
    rows = []
    for line in res.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        self_us, cum_us, name = line[len("import time:") :].split("|")
        if not self_us.strip().isdigit():
            continue
        if len(name) - len(name.lstrip(" ")) == 1:  # one space: imported by the program
            rows.append((name.strip(), int(self_us), int(cum_us)))
    rows.sort(key=lambda r: -r[2])
    return rows[:top]


def measure(runs: int = 10) -> dict[str, Any]:
    """Each command of :func:`_commands` ``runs`` times, in turn; the wall times in
    seconds per command, the load average before and after, and the importtime
    listings."""
    with tempfile.TemporaryDirectory(prefix="startup-") as tmp:
        folder = Path(tmp)
        env = _env(str(folder / "pycache"))
        cmds = _commands(folder)
        load_before = _load()
        for cmd in cmds.values():  # fills the byte-code cache; not timed
            _run(cmd, env)
        times: dict[str, list[float]] = {k: [] for k in cmds}
        for _ in range(runs):
            for name, cmd in cmds.items():
                times[name].append(_run(cmd, env))
        load_after = _load()
        names = list(cmds)
        return {
            "times": times,
            "load": (load_before, load_after),
            "import": importtime(cmds[names[2]], env),
            "render": importtime(cmds[names[0]], env),
        }


def markdown(result: dict[str, Any]) -> str:
    times = result["times"]
    names = list(times)
    ref = statistics.median(times[names[1]])
    lines = [
        "| program | median s | fastest s | vs the Mesa program |",
        "| --- | ---: | ---: | ---: |",
    ]
    for name, t in times.items():
        med = statistics.median(t)
        lines.append(f"| {name} | {med:.3f} | {min(t):.3f} | {med / ref:.2f}x |")
    lines += [
        "",
        f"{len(times[names[0]])} runs each, in turn; load average (1, 5, 15 min) "
        f"{result['load'][0]} before, {result['load'][1]} after.",
    ]
    for key, title in (("import", "import glsl_fixedfunc"), ("render", "the render command")):
        lines += [
            "",
            f"`python -X importtime` of {title}, top-level imports by cumulative time:",
            "",
            "| module | self ms | cumulative ms |",
            "| --- | ---: | ---: |",
        ]
        lines += [f"| {n} | {s / 1000:.1f} | {c / 1000:.1f} |" for n, s, c in result[key]]
    return "\n".join(lines) + "\n"


def run(out_dir: str | os.PathLike, runs: int = 10) -> Path:
    """Measure and write ``startup.md`` into ``out_dir``; returns its path."""
    from ...output.files import make_folder, save_text

    out = make_folder(out_dir)
    path = out / "startup.md"
    save_text(path, markdown(measure(runs)))
    return path


if __name__ == "__main__":  # pragma: no cover
    print(markdown(measure(int(sys.argv[1]) if len(sys.argv) > 1 else 10)))
