"""``glsl-fixedfunc bench --llvmpipe``: micro-benchmarks of what the rasterizer
does, behind the frame targets that are not met (docs/bench/limits.md).

The first four run in plain moderngl, outside the renderer, on the frame
benchmark's sphere (its triangles and normals, the eye of frame 0), so that they
show the rasterizer's behaviour and not this renderer's:

- ``masked``: one fragment program with a directional and a point light lit per
  pixel, drawn with color writes on and with color writes off, and a program
  that writes a constant, with color writes off: what a depth-only pass costs.
- ``prepass``: the plain draw (depth test GL_LESS) against a depth pre-pass
  (with the constant program, or with the lit program and color writes off)
  followed by the lit program with GL_EQUAL and no depth writes, which shades
  each visible pixel once but draws the geometry twice.
- ``fetch``: a full-screen pass with 1, 5 and 9 ``texelFetch`` per pixel: the
  price of a post-process (screen-space) anti-aliasing filter.
- ``msaa``: an empty frame, single-sample (clear and readback) and with 4x MSAA:
  clear only, then with the color resolve, then color and depth resolved, as
  every frame with samples needs.

The last two use the renderer. ``cull``: the frame benchmark's orbit drawn with
cull = "none" and with cull = "back", counting the pixels whose color differs:
the accuracy cost of culling back faces to save fragment work. ``antialias``:
the orbit single-sampled, with the post filter (output.antialias = "post") and
with 4x MSAA: the filter's error against multisampling, next to no filter's.

Every group's cases are timed in turn, frame by frame, in one run; medians.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from .frames import _load, frame_scene, next_scene

FRAMES = 40
WARMUP = 3

_VERTEX = """#version 330 core
in vec3 in_position;
in vec3 in_normal;
uniform mat4 u_mvp;
out vec3 v_position;
out vec3 v_normal;
void main() {
    gl_Position = u_mvp * vec4(in_position, 1.0);
    v_position = in_position;
    v_normal = in_normal;
}
"""

# Two lights per pixel, as the frame benchmark's scene has them (a stand-in for
# the renderer's program: normalize, a directional light with its half vector
# given, a point light with its own, a power per light).
_LIT = """#version 330 core
in vec3 v_position;
in vec3 v_normal;
out vec4 frag_color;
void main() {
    vec3 n = normalize(v_normal);
    vec3 l0 = vec3(0.57735);
    vec3 h0 = normalize(l0 + vec3(0.0, 0.0, 1.0));
    vec3 l1 = normalize(vec3(2.0) - v_position);
    vec3 h1 = normalize(l1 + vec3(0.0, 0.0, 1.0));
    float d0 = max(dot(n, l0), 0.0);
    float d1 = max(dot(n, l1), 0.0);
    float s0 = d0 > 0.0 ? pow(max(dot(n, h0), 0.0), 30.0) : 0.0;
    float s1 = d1 > 0.0 ? pow(max(dot(n, h1), 0.0), 30.0) : 0.0;
    vec3 c = vec3(0.8, 0.3, 0.2) * (0.05 + 0.8 * d0 + 0.6 * d1) + vec3(0.3 * s0 + 0.2 * s1);
    frag_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
"""

_CONSTANT = """#version 330 core
out vec4 frag_color;
void main() { frag_color = vec4(1.0); }
"""

_FULLSCREEN = """#version 330 core
void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""


def _fetch_program(fetches: int) -> str:
    taps = [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1)]
    body = "\n".join(
        f"    c += texelFetch(u_image, p + ivec2({dx}, {dy}), 0);" for dx, dy in taps[:fetches]
    )
    return f"""#version 330 core
uniform sampler2D u_image;
out vec4 frag_color;
void main() {{
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 c = vec4(0.0);
{body}
    frag_color = c * {1.0 / fetches!r};
}}
"""


def _interleaved(cases: dict[str, Callable[[], None]], frames: int) -> dict[str, float]:
    """Median ms of each case, the cases run in turn frame by frame."""
    for f in cases.values():
        for _ in range(WARMUP):
            f()
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(frames):
        for name, f in cases.items():
            t = time.perf_counter()
            f()
            times[name].append(time.perf_counter() - t)
    return {name: statistics.median(v) * 1e3 for name, v in times.items()}


def measure_raw(size: int = 512, frames: int = FRAMES) -> list[tuple[str, str, float]]:
    """(group, case, median ms) of the masked, prepass, fetch and msaa groups."""
    import moderngl

    from ...geometry.triangles import build_mesh
    from ...passes.resolve import Resolver
    from ...render.plan import Planner

    scene = frame_scene(3, size, "phong")
    mesh = build_mesh(scene.objects[0], "phong")
    plan = Planner().plan(scene)
    mvp = np.ascontiguousarray(plan.objects[0].matrices.mvp.T, np.float32)

    ctx = moderngl.create_standalone_context(backend="egl")
    try:
        lit = ctx.program(vertex_shader=_VERTEX, fragment_shader=_LIT)
        constant = ctx.program(vertex_shader=_VERTEX, fragment_shader=_CONSTANT)
        for prog in (lit, constant):
            prog["u_mvp"].write(mvp.tobytes())
        data = np.hstack([mesh.positions, mesh.normals]).astype(np.float32)
        vbo = ctx.buffer(data.tobytes())
        ibo = ctx.buffer(np.ascontiguousarray(mesh.indices, np.uint32).tobytes())
        lit_vao = ctx.vertex_array(
            lit, [(vbo, "3f 3f", "in_position", "in_normal")], ibo, index_element_size=4
        )
        constant_vao = ctx.vertex_array(
            constant, [(vbo, "3f 12x", "in_position")], ibo, index_element_size=4
        )
        fbo = ctx.framebuffer([ctx.renderbuffer((size, size), 4)], ctx.depth_texture((size, size)))
        color = np.empty((size, size, 4), np.uint8)
        depth = np.empty((size, size), np.float32)

        # moderngl applies a framebuffer's color and depth masks when it is bound:
        # each change below is followed by use()
        def masks(color: bool, depth: bool) -> None:
            fbo.color_mask = (color,) * 4
            fbo.depth_mask = depth
            fbo.use()

        def begin() -> None:
            masks(True, True)
            ctx.enable_only(moderngl.DEPTH_TEST)
            ctx.depth_func = "<"
            fbo.clear(0.1, 0.1, 0.15, 1.0, depth=1.0)

        def read(target: Any = fbo) -> None:
            target.read_into(color, components=4)
            target.read_into(depth, components=1, attachment=-1, dtype="f4")

        def draw(vao: Any, writes: bool = True) -> Callable[[], None]:
            def run() -> None:
                begin()
                masks(writes, True)
                vao.render()
                masks(True, True)
                read()

            return run

        def prepass(vao: Any) -> Callable[[], None]:
            def run() -> None:
                begin()
                masks(False, True)
                vao.render()
                masks(True, False)
                ctx.depth_func = "=="
                lit_vao.render()
                masks(True, True)
                read()

            return run

        rows = []
        masked = _interleaved(
            {
                "lit program, color writes on": draw(lit_vao),
                "lit program, color writes off": draw(lit_vao, writes=False),
                "constant program, color writes off": draw(constant_vao, writes=False),
            },
            frames,
        )
        rows += [("masked", k, v) for k, v in masked.items()]
        pre = _interleaved(
            {
                "lit program, GL_LESS": draw(lit_vao),
                "constant pre-pass, then lit with GL_EQUAL": prepass(constant_vao),
                "lit pre-pass (color writes off), then lit with GL_EQUAL": prepass(lit_vao),
            },
            frames,
        )
        rows += [("prepass", k, v) for k, v in pre.items()]

        image = ctx.texture((size, size), 4)
        image.filter = (moderngl.NEAREST, moderngl.NEAREST)
        post = ctx.framebuffer([ctx.renderbuffer((size, size), 4)])
        fetch_cases = {}
        for n in (1, 5, 9):
            prog = ctx.program(vertex_shader=_FULLSCREEN, fragment_shader=_fetch_program(n))
            vao = ctx.vertex_array(prog, [])

            def full_screen(vao: Any = vao) -> None:
                post.use()
                ctx.disable(moderngl.DEPTH_TEST)
                image.use(0)
                vao.render(moderngl.TRIANGLES, vertices=3)
                post.read_into(color, components=4)

            fetch_cases[f"full-screen pass, {n} texelFetch per pixel"] = full_screen
        rows += [("fetch", k, v) for k, v in _interleaved(fetch_cases, frames).items()]

        ms = ctx.framebuffer(
            [ctx.texture((size, size), 4, samples=4)],
            ctx.depth_texture((size, size), samples=4),
        )
        resolve = ctx.framebuffer(
            [ctx.renderbuffer((size, size), 4)], ctx.depth_texture((size, size))
        )
        ms_color = ctx.framebuffer([ms.color_attachments[0]])
        resolve_color = ctx.framebuffer([resolve.color_attachments[0]])

        def single() -> None:
            begin()
            read()

        def ms_clear() -> None:
            ms.use()
            ms.clear(0.1, 0.1, 0.15, 1.0, depth=1.0)
            ctx.finish()

        def ms_color_only() -> None:
            ms.use()
            ms.clear(0.1, 0.1, 0.15, 1.0, depth=1.0)
            ctx.copy_framebuffer(resolve_color, ms_color)
            resolve.read_into(color, components=4)

        def ms_both() -> None:
            ms.use()
            ms.clear(0.1, 0.1, 0.15, 1.0, depth=1.0)
            ctx.copy_framebuffer(resolve, ms)
            read(resolve)

        resolver = Resolver(ctx)

        def ms_pass() -> None:
            ms.use()
            ms.clear(0.1, 0.1, 0.15, 1.0, depth=1.0)
            resolver.apply(ms.color_attachments[0], ms.depth_attachment, ms, resolve)
            read(resolve)

        msaa = _interleaved(
            {
                "empty frame, no samples: clear, color and depth read back": single,
                "empty frame, 4x: clear": ms_clear,
                "empty frame, 4x: clear, color resolved and read back": ms_color_only,
                "empty frame, 4x: clear, color and depth resolved and read back": ms_both,
                "empty frame, 4x: the same, resolved in one pass (resolve.py)": ms_pass,
            },
            frames,
        )
        rows += [("msaa", k, v) for k, v in msaa.items()]
        return rows
    finally:
        ctx.release()


def measure_cull(
    size: int = 256, step: int = 3, subdivisions: int = 3
) -> list[tuple[str, int, int, int, int]]:
    """(shading, samples, frames, pixels whose color differs, largest difference in
    LSB) between cull = "none" and cull = "back" over the orbit, one frame every
    ``step`` degrees."""
    from ...render.renderer import Renderer

    out = []
    with Renderer() as renderer:
        for shading in ("gouraud", "phong"):
            for samples in (0, 4):
                scene = frame_scene(subdivisions, size, shading, samples=samples)
                differing = largest = frames = 0
                for i in range(0, 360, step):
                    scene = next_scene(scene, "camera", i)
                    culled = replace(
                        scene, objects=tuple(replace(o, cull="back") for o in scene.objects)
                    )
                    a = renderer.render(scene).color.astype(np.int16)
                    b = renderer.render(culled).color.astype(np.int16)
                    d = np.abs(a - b).max(axis=2)
                    differing += int((d > 0).sum())
                    largest = max(largest, int(d.max()))
                    frames += 1
                out.append((shading, samples, frames, differing, largest))
    return out


def measure_antialias(
    size: int = 512, step: int = 30, subdivisions: int = 3
) -> list[tuple[str, str, int, int, float, float, int]]:
    """The post filter's error against 4x MSAA over the orbit, one frame every
    ``step`` degrees: (shading, antialias, frames, edge pixels, their mean and the
    image's mean difference from the 4x MSAA image in LSB, the largest). Edge
    pixels: those where the single-sampled image differs from the 4x MSAA one."""
    from ...render.renderer import Renderer

    out = []
    with Renderer() as renderer:
        for shading in ("gouraud", "phong"):
            errors: dict[str, list[np.ndarray]] = {"none": [], "post": []}
            edges = []
            scene = frame_scene(subdivisions, size, shading)
            for i in range(0, 360, step):
                scene = next_scene(scene, "camera", i)
                msaa = renderer.render(replace(scene, output=replace(scene.output, samples=4)))
                ref = msaa.color[..., :3].astype(np.int16)
                plain = renderer.render(scene).color[..., :3].astype(np.int16)
                post = (
                    renderer.render(replace(scene, output=replace(scene.output, antialias="post")))
                    .color[..., :3]
                    .astype(np.int16)
                )
                edges.append(np.abs(plain - ref).max(axis=2) > 0)
                for name, img in (("none", plain), ("post", post)):
                    errors[name].append(np.abs(img - ref).max(axis=2))
            edge = np.stack(edges)
            for name, d in errors.items():
                a = np.stack(d)
                out.append(
                    (
                        shading,
                        name,
                        len(d),
                        int(edge.sum()),
                        float(a[edge].mean()),
                        float(a.mean()),
                        int(a.max()),
                    )
                )
    return out


def markdown(
    raw: list[tuple[str, str, float]],
    cull: list[tuple[str, int, int, int, int]],
    notes: dict[str, str],
    antialias: list[tuple[str, str, int, int, float, float, int]] | None = None,
) -> str:
    lines = [
        "# glsl-fixedfunc bench --llvmpipe",
        "",
        "Micro-benchmarks behind [limits.md](limits.md): the cases of each group timed "
        "in turn, frame by frame, in one run; medians.",
        "",
    ]
    lines += [f"- {k}: {v}" for k, v in notes.items()]
    lines += ["", "| group | case | ms |", "| --- | --- | ---: |"]
    lines += [f"| {g} | {c} | {ms:.2f} |" for g, c, ms in raw]
    lines += [
        "",
        'Culling back faces against drawing them (cull = "back" against "none"), '
        "the frame benchmark's orbit:",
        "",
        "| shading | samples | frames | pixels differing | largest difference (LSB) |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]
    lines += [f"| {s} | {n} | {f} | {p:,} | {m} |" for s, n, f, p, m in cull]
    if antialias:
        lines += [
            "",
            'The post filter (output.antialias = "post") against 4x MSAA, the frame '
            "benchmark's orbit (edge pixels: where the single-sampled image differs from "
            "the 4x MSAA one), in LSB:",
            "",
            "| shading | antialias | frames | edge pixels | mean on edge pixels | mean "
            "over the image | largest |",
            "| --- | --- | ---: | ---: | ---: | ---: | ---: |",
        ]
        lines += [
            f"| {s} | {a} | {f} | {e:,} | {me:.2f} | {mi:.3f} | {mx} |"
            for s, a, f, e, me, mi, mx in antialias
        ]
    return "\n".join(lines) + "\n"


def run(
    out: str | Path,
    size: int = 512,
    frames: int = FRAMES,
    cull_size: int = 256,
    cull_step: int = 3,
    antialias_step: int = 30,
) -> Path:
    """Measure, write ``llvmpipe.md`` in ``out`` and return its path."""
    notes = {"load before": _load()}
    raw = measure_raw(size, frames)
    cull = measure_cull(cull_size, cull_step)
    antialias = measure_antialias(size, antialias_step)
    notes["load after"] = _load()
    notes["sizes"] = f"{size} x {size} (the cull rows: {cull_size} x {cull_size})"
    from ...output.files import make_folder, save_text

    path = make_folder(out) / "llvmpipe.md"
    save_text(path, markdown(raw, cull, notes, antialias))
    return path
