"""The ``README.md`` written into an export folder: how to draw with its files."""

from __future__ import annotations

from ..render.plan import ATTRIBUTES, ScenePlan
from ..shading import std140
from .escape import markdown_code, markdown_text
from .sources import describe
from .textures import image_name


def readme(plan: ScenePlan, variants: dict, target: str, title: str) -> str:
    """The README of an export for ``target``; ``title``: the scene's name, as
    text (escaped here, as the scene's path is)."""
    width, height = plan.scene.output.size
    source = markdown_code(plan.scene.source) if plan.scene.source else "a scene"
    lines = [f"# {markdown_text(title)}: OpenGL fixed-function lighting as {_DIALECT[target]}", ""]
    lines += [
        f"Exported by glsl_fixedfunc from {source}: the programs "
        "and uniform values that reproduce the scene's glLight / glMaterial / "
        "glLightModel / glShadeModel / glFog result. Output size "
        f"{width} x {height}, {len(plan.objects)} object(s), {len(variants)} variant(s):",
        "",
    ]
    for v in variants.values():
        lines.append(f"- `{v.name}`: {describe(v.key)}")
    lines.append("")
    if target == "webgl2":
        lines += _WEBGL.splitlines()
    else:
        lines += _NATIVE.format(
            version="#version 330 core" if target == "glsl330" else "#version 300 es"
        ).splitlines()
    lines += ["", "## Vertex attributes", "", "| name | location | type |"]
    lines.append("| --- | ---: | --- |")
    for a in ATTRIBUTES:
        lines.append(f"| `{a.name}` | {a.location} | vec{a.components}, float32 |")
    lines += [
        "",
        "Locations are fixed (`layout(location = ...)` in the vertex shader). A mesh's",
        "vertex buffer interleaves, in this order, the attributes it has; each",
        "object's `attributes` give their offsets and the stride.",
        "",
    ]
    lines += ["## Uniform blocks (std140)", "", "| block | binding | bytes |"]
    lines.append("| --- | ---: | ---: |")
    for b in std140.BLOCKS:
        lines.append(f"| `{b.name}` | {std140.BINDING[b.name]} | {b.size} |")
    lines += ["", _STATE.format(width=width, height=height)]
    clipped = [op for op in plan.objects if op.clip_planes]
    if clipped:
        lines += ["", "## User clip planes", ""]
        if target == "glsl330":
            lines += [
                f"- object {op.index}: "
                + ", ".join(f"`GL_CLIP_DISTANCE{i}`" for i in op.clip_planes)
                for op in clipped
            ]
            lines += [
                "",
                "Enable those (glEnable) before the object's draw and disable the other",
                "GL_CLIP_DISTANCEi (`objects[i].clip_planes` in `uniforms.json`): the vertex",
                "shader writes `gl_ClipDistance[i]`.",
            ]
        else:
            lines += [
                "GLSL ES 3.00 has no clip distances: the variants of the clipped objects",
                "discard the fragments outside their planes and nothing is enabled",
                "(`objects[i].clip_planes` in `uniforms.json`); with multisampling their",
                "clipped edges are not antialiased.",
            ]
        lines += [
            "The planes are in the `ClipPlanes` block, in clip coordinates (the",
            "eye-space equation times the inverse projection).",
        ]
    passes = [op.index for op in plan.objects if op.draws]
    if passes and target != "webgl2":
        lines += [
            "",
            "## Points, lines, polygon modes",
            "",
            *[f"- object {i}: `objects[{i}].raster` in `uniforms.json`" for i in passes],
            "",
            "Draw such an object in its `passes`, in order: each with its variant, its",
            "glPolygonMode (OpenGL only), its culling, its polygon offset enable and its",
            "uniforms, with glDrawElements(`mode`, ...), glLineWidth and glPolygonOffset",
            "as the entry gives them.",
        ]
    textured = [op for op in plan.objects if any(t is not None for t in op.textures)]
    if textured and target != "webgl2":
        lines += [
            "",
            "## Textures",
            "",
            *[
                f"- object {op.index}: "
                + ", ".join(
                    f"unit {u} (`u_texture{u}`, `{image_name(op, u)}`"
                    + (", a cube map" if t.target == "cube" else "")
                    + ")"
                    for u, t in enumerate(op.textures)
                    if t is not None
                )
                for op in textured
            ],
            "",
            "Each unit is `objects[i].textures[]` in `uniforms.json`: bind a texture to",
            "GL_TEXTURE0 + `unit`, upload its `images` with glTexImage2D (RGBA8 PNGs, top",
            "row first: where `flip_rows`, upload the rows bottom first, the first row",
            "being t = 0; GL_RGBA, GL_UNSIGNED_BYTE, GL_UNPACK_ALIGNMENT 1), call",
            "glGenerateMipmap where `generate_mipmap` is true, then glTexParameter for",
            "each of its `parameters` in order, and set the sampler uniform to the unit.",
            "The texture matrix, the texgen planes, the environment color and the",
            "level-of-detail bias are in the TextureUnits block.",
        ]
        if target != "glsl330":
            lines += [
                "",
                "OpenGL ES 3.0 has no GL_CLAMP_TO_BORDER: where a unit has a `border`",
                "entry its variant emulates it (nearest filters only), from the uniforms",
                "listed there. A border read by a linear filter, and a cube map under a",
                "linear filter, are refused for this target (export for glsl330).",
            ]
    return "\n".join(lines) + "\n"


_DIALECT = {"glsl330": "GLSL 3.30 core", "es300": "GLSL ES 3.00", "webgl2": "WebGL 2"}

_NATIVE = """## Files

- `<variant>.vert`, `<variant>.frag`: one program per variant (`{version}`, no
  includes, the variant's constants in place). Compile, link, then for every
  block name in the table below call `glGetUniformBlockIndex` and
  `glUniformBlockBinding(program, index, binding)` (blocks a variant does not use
  are absent from it).
- `uniforms.json`: per object (`objects[i]`) the variant, the draw state
  (`front_face`, `cull`), the mesh files and every uniform block: `binding`,
  `std140` (the exact bytes, hex) and `members` (the same values by name,
  matrices row-major), and the matrices that went into them (`matrices`).
  Upload each block's bytes to a uniform buffer (`glBufferData`) and bind it
  with `glBindBufferBase(GL_UNIFORM_BUFFER, binding, buffer)`.
- `object<i>.vertices.f32`, `object<i>.indices.u32`: the vertex data the
  renderer draws, little-endian float32 (interleaved as below) and uint32
  triangle indices; draw with `glDrawElements(GL_TRIANGLES, index_count,
  GL_UNSIGNED_INT, 0)`.

Where your application has its own matrices or light values, keep the
variant and replace the values: the block layouts are in `members`, and a
block's bytes are those values at the offsets std140 gives them."""

_WEBGL = """## Files

- `index.html`: a self-contained WebGL 2 page (shaders, uniform blocks and
  vertex data inline, base64 where binary; no network). Open it in a browser.
  With `#dump` at the end of its URL it writes the canvas as a PNG data URL
  into the element `#result`, e.g.
  `chromium-headless-shell --headless --use-angle=swiftshader
  --enable-unsafe-swiftshader --dump-dom 'file:///.../index.html#dump'`.
  The canvas sits at the page's origin with nothing over it, so a screenshot
  at the canvas's size (`--window-size=W,H --screenshot`) is the image too.

The page shows the porting steps in about 100 lines of JavaScript: compile each
variant, `uniformBlockBinding` per block, one uniform buffer per block with
its std140 bytes, a vertex array with the attributes below, then
`drawElements`."""

_STATE = """## Draw state

Viewport 0, 0, {width}, {height}; an RGBA8 color buffer (no sRGB conversion)
and a 24-bit depth buffer cleared to the scene's background and 1.0; depth
test `LESS`; no blending; per object its front face and culling."""
