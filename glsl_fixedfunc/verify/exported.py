"""Drawing an exported scene from its files alone, as a porter's program would.

:func:`draw_export` reads an export folder (``glsl-fixedfunc export --target
glsl330|es300``): ``uniforms.json``, the ``.vert``/``.frag`` files and the
vertex data. It compiles every variant and draws every object through the raw
OpenGL entry points (ctypes, no moderngl, none of the renderer's code), in an
OpenGL 3.3 core context for glsl330 and an OpenGL ES 3.0 context
(``eglBindAPI(EGL_OPENGL_ES_API)``) for es300, both on Mesa's surfaceless
EGL platform. The image is then compared with ``Renderer.render``.

:func:`browser_images` loads WebGL 2 exports (``index.html``) in headless
Chromium, all in one browser launch, and decodes each page's ``#dump`` PNG.
"""

from __future__ import annotations

import base64
import ctypes
import io
import json
import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..errors import RenderError
from ..gl.context import surfaceless_egl

GL_FLOAT = 0x1406
GL_UNSIGNED_BYTE = 0x1401
GL_UNSIGNED_INT = 0x1405
GL_TRIANGLES = 0x0004
GL_VERTEX_SHADER = 0x8B31
GL_FRAGMENT_SHADER = 0x8B30
GL_COMPILE_STATUS = 0x8B81
GL_LINK_STATUS = 0x8B82
GL_ARRAY_BUFFER = 0x8892
GL_ELEMENT_ARRAY_BUFFER = 0x8893
GL_UNIFORM_BUFFER = 0x8A11
GL_STATIC_DRAW = 0x88E4
GL_FRAMEBUFFER = 0x8D40
GL_READ_FRAMEBUFFER = 0x8CA8
GL_DRAW_FRAMEBUFFER = 0x8CA9
GL_RENDERBUFFER = 0x8D41
GL_RGBA8 = 0x8058
GL_DEPTH_COMPONENT24 = 0x81A6
GL_COLOR_ATTACHMENT0 = 0x8CE0
GL_DEPTH_ATTACHMENT = 0x8D00
GL_FRAMEBUFFER_COMPLETE = 0x8CD5
GL_DEPTH_TEST = 0x0B71
GL_CULL_FACE = 0x0B44
GL_BLEND = 0x0BE2
GL_DITHER = 0x0BD0
GL_LESS = 0x0201
GL_CW = 0x0900
GL_CCW = 0x0901
GL_FRONT = 0x0404
GL_BACK = 0x0405
GL_COLOR_BUFFER_BIT = 0x4000
GL_DEPTH_BUFFER_BIT = 0x0100
GL_NEAREST = 0x2600
GL_RGBA = 0x1908
GL_PACK_ALIGNMENT = 0x0D05
GL_INVALID_INDEX = 0xFFFFFFFF
GL_TEXTURE0 = 0x84C0
GL_UNPACK_ALIGNMENT = 0x0CF5

_u = ctypes.c_uint
_i = ctypes.c_int
_f = ctypes.c_float
_p = ctypes.c_void_p
_SIGNATURES: dict[str, tuple[object, tuple[object, ...]]] = {
    "glCreateShader": (_u, (_u,)),
    "glShaderSource": (None, (_u, _i, _p, _p)),
    "glCompileShader": (None, (_u,)),
    "glGetShaderiv": (None, (_u, _u, _p)),
    "glGetShaderInfoLog": (None, (_u, _i, _p, ctypes.c_char_p)),
    "glCreateProgram": (_u, ()),
    "glAttachShader": (None, (_u, _u)),
    "glLinkProgram": (None, (_u,)),
    "glGetProgramiv": (None, (_u, _u, _p)),
    "glGetProgramInfoLog": (None, (_u, _i, _p, ctypes.c_char_p)),
    "glGetUniformBlockIndex": (_u, (_u, ctypes.c_char_p)),
    "glUniformBlockBinding": (None, (_u, _u, _u)),
    "glUseProgram": (None, (_u,)),
    "glGenBuffers": (None, (_i, _p)),
    "glBindBuffer": (None, (_u, _u)),
    "glBufferData": (None, (_u, ctypes.c_ssize_t, _p, _u)),
    "glBindBufferBase": (None, (_u, _u, _u)),
    "glGenVertexArrays": (None, (_i, _p)),
    "glBindVertexArray": (None, (_u,)),
    "glEnableVertexAttribArray": (None, (_u,)),
    "glVertexAttribPointer": (None, (_u, _i, _u, ctypes.c_ubyte, _i, _p)),
    "glGenFramebuffers": (None, (_i, _p)),
    "glBindFramebuffer": (None, (_u, _u)),
    "glGenRenderbuffers": (None, (_i, _p)),
    "glBindRenderbuffer": (None, (_u, _u)),
    "glRenderbufferStorageMultisample": (None, (_u, _i, _u, _i, _i)),
    "glFramebufferRenderbuffer": (None, (_u, _u, _u, _u)),
    "glCheckFramebufferStatus": (_u, (_u,)),
    "glViewport": (None, (_i, _i, _i, _i)),
    "glEnable": (None, (_u,)),
    "glDisable": (None, (_u,)),
    "glDepthFunc": (None, (_u,)),
    "glClearColor": (None, (_f, _f, _f, _f)),
    "glClearDepthf": (None, (_f,)),
    "glClear": (None, (_u,)),
    "glFrontFace": (None, (_u,)),
    "glCullFace": (None, (_u,)),
    "glDrawElements": (None, (_u, _i, _u, _p)),
    "glBlitFramebuffer": (None, (_i, _i, _i, _i, _i, _i, _i, _i, _u, _u)),
    "glPixelStorei": (None, (_u, _i)),
    "glReadPixels": (None, (_i, _i, _i, _i, _u, _u, _p)),
    "glGenTextures": (None, (_i, _p)),
    "glActiveTexture": (None, (_u,)),
    "glBindTexture": (None, (_u, _u)),
    "glTexImage2D": (None, (_u, _i, _i, _i, _i, _i, _u, _u, _p)),
    "glTexParameteri": (None, (_u, _u, _i)),
    "glTexParameterf": (None, (_u, _u, _f)),
    "glTexParameterfv": (None, (_u, _u, _p)),
    "glUniform2i": (None, (_i, _i, _i)),
    "glGenerateMipmap": (None, (_u,)),
    "glGetUniformLocation": (_i, (_u, ctypes.c_char_p)),
    "glUniform1i": (None, (_i, _i)),
    "glUniform4f": (None, (_i, _f, _f, _f, _f)),
    "glDepthMask": (None, (ctypes.c_ubyte,)),
    "glColorMask": (None, (ctypes.c_ubyte,) * 4),
    "glBlendFuncSeparate": (None, (_u, _u, _u, _u)),
    "glBlendEquationSeparate": (None, (_u, _u)),
    "glBlendColor": (None, (_f, _f, _f, _f)),
    "glGetError": (_u, ()),
    "glLineWidth": (None, (_f,)),
    "glPolygonOffset": (None, (_f, _f)),
    "glUniform1f": (None, (_i, _f)),
    "glGetString": (ctypes.c_char_p, (_u,)),
}


class _GL:
    """The entry points above, from eglGetProcAddress of the current context."""

    def __init__(self, proc) -> None:
        self.proc = proc
        for name, (restype, argtypes) in _SIGNATURES.items():
            addr = proc(name)
            if not addr:
                raise RenderError(f"{name} is not available")
            setattr(self, name[2:], ctypes.CFUNCTYPE(restype, *argtypes)(addr))

    def gen(self, what: str) -> int:
        out = _u()
        getattr(self, f"Gen{what}")(1, ctypes.byref(out))
        return out.value


def _compile(gl: _GL, kind: int, source: str, name: str) -> int:
    shader = gl.CreateShader(kind)
    text = ctypes.c_char_p(source.encode())
    gl.ShaderSource(shader, 1, ctypes.byref(text), None)
    gl.CompileShader(shader)
    ok = _i()
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, ctypes.byref(ok))
    if not ok.value:
        log = ctypes.create_string_buffer(8192)
        gl.GetShaderInfoLog(shader, 8192, None, log)
        raise RenderError(f"{name} does not compile: {log.value.decode(errors='replace')}")
    return shader


def _program(gl: _GL, folder: Path, variant: dict, bindings: dict[str, int]) -> int:
    prog = gl.CreateProgram()
    for kind, key in ((GL_VERTEX_SHADER, "vertex"), (GL_FRAGMENT_SHADER, "fragment")):
        name = variant[key]
        source = (folder / name).read_text(encoding="utf-8")
        gl.AttachShader(prog, _compile(gl, kind, source, name))
    gl.LinkProgram(prog)
    ok = _i()
    gl.GetProgramiv(prog, GL_LINK_STATUS, ctypes.byref(ok))
    if not ok.value:
        log = ctypes.create_string_buffer(8192)
        gl.GetProgramInfoLog(prog, 8192, None, log)
        raise RenderError(f"{variant['vertex']}: link failed: {log.value.decode()}")
    for block, binding in bindings.items():
        index = gl.GetUniformBlockIndex(prog, block.encode())
        if index != GL_INVALID_INDEX:
            gl.UniformBlockBinding(prog, index, binding)
    return prog


def _buffer(gl: _GL, target: int, data: bytes) -> int:
    buf = gl.gen("Buffers")
    gl.BindBuffer(target, buf)
    gl.BufferData(target, len(data), data, GL_STATIC_DRAW)
    return buf


def _textures(gl: _GL, folder: Path, units: list[dict]) -> None:
    """Upload and bind an object's texture units as ``uniforms.json`` describes
    them (``objects[i].textures``: each unit's images, glGenerateMipmap, then its
    parameters in order)."""
    from PIL import Image

    for t in units:
        enums = t["gl_enums"]
        target = enums[t["target"]]
        gl.ActiveTexture(GL_TEXTURE0 + t["unit"])
        gl.BindTexture(target, gl.gen("Textures"))
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, t["unpack_alignment"])
        for image in t["images"]:
            with Image.open(folder / image["file"]) as im:
                pixels = np.asarray(im.convert("RGBA"), dtype=np.uint8)
            if image["flip_rows"]:  # glTexImage2D's first row is t = 0
                pixels = pixels[::-1]
            pixels = np.ascontiguousarray(pixels)
            gl.TexImage2D(enums[image["target"]], image["level"], GL_RGBA8, image["width"],
                          image["height"], 0, GL_RGBA, GL_UNSIGNED_BYTE,
                          pixels.ctypes.data)  # fmt: skip
        if t["generate_mipmap"]:
            gl.GenerateMipmap(target)
        for name, value in t["parameters"].items():
            pname = enums[name]
            if isinstance(value, list):
                gl.TexParameterfv(target, pname, (ctypes.c_float * 4)(*value))
            elif name in ("TEXTURE_MIN_LOD", "TEXTURE_MAX_LOD"):
                gl.TexParameterf(target, pname, value)
            else:
                gl.TexParameteri(target, pname, enums[value] if isinstance(value, str) else value)
    gl.ActiveTexture(GL_TEXTURE0)


def _texture_uniforms(gl: _GL, prog: int, units: list[dict]) -> None:
    """The samplers of a program (unit i's ``u_textureI`` on GL_TEXTUREi) and, where
    its variant emulates a border, the border uniforms."""
    for t in units:
        loc = gl.GetUniformLocation(prog, t["sampler"].encode())
        if loc >= 0:
            gl.Uniform1i(loc, t["unit"])
        for name, value in t.get("border", {}).get("uniforms", {}).items():
            loc = gl.GetUniformLocation(prog, name.encode())
            if loc < 0:
                continue
            if len(value) == 4:
                gl.Uniform4f(loc, *value)
            else:
                gl.Uniform2i(loc, *value)


def _per_fragment(gl: _GL, f: dict) -> None:
    """An object's depth test, blending and color mask as ``uniforms.json`` gives
    them (OpenGL 2.1 sections 4.1.5, 4.1.8, 4.2.2; the values from its gl_enums)."""
    enums = f["gl_enums"]
    (gl.Enable if f["depth_test"] else gl.Disable)(GL_DEPTH_TEST)
    gl.DepthFunc(enums[f["depth_func"]])
    gl.DepthMask(int(f["depth_mask"]))
    gl.ColorMask(*(int(m) for m in f["color_mask"]))
    (gl.Enable if f["blend"] else gl.Disable)(GL_BLEND)
    b = f["blend_func"]
    gl.BlendFuncSeparate(*(enums[b[k]] for k in ("src_rgb", "dst_rgb", "src_alpha", "dst_alpha")))
    e = f["blend_equation"]
    gl.BlendEquationSeparate(enums[e["rgb"]], enums[e["alpha"]])
    gl.BlendColor(*f["blend_color"])


def _draw_passes(gl: _GL, folder: Path, obj: dict, programs: dict, count: int) -> None:
    """An object's ``raster`` entry (points, lines, polygon modes, polygon offset):
    each pass with its variant, polygon mode, culling, offset enable and uniforms,
    then GL's initial rasterization state again."""
    r = obj["raster"]
    enums = r["gl_enums"]
    fill, both = GL_POLYGON_MODES["FILL"], enums.get("FRONT_AND_BACK")
    polygon_mode = _optional(gl, "glPolygonMode", (_u, _u)) if both is not None else None
    gl.LineWidth(r["line_width"])
    if "LINE_SMOOTH" in enums:
        (gl.Enable if r["line_smooth"] else gl.Disable)(enums["LINE_SMOOTH"])
    gl.PolygonOffset(*r["polygon_offset"])
    for p in r["passes"]:
        prog = programs[p["variant"]]
        gl.UseProgram(prog)
        _texture_uniforms(gl, prog, obj.get("textures", []))  # this program's samplers
        for name, value in p.get("uniforms", {}).items():
            loc = gl.GetUniformLocation(prog, name.encode())
            if loc >= 0:
                (gl.Uniform4f if isinstance(value, list) else gl.Uniform1f)(
                    loc, *(value if isinstance(value, list) else [value])
                )
        for cap in p.get("enable", []):
            gl.Enable(enums[cap])
        if polygon_mode is not None:
            polygon_mode(both, enums[p["polygon_mode"]])
        if p["cull"] == "NONE":
            gl.Disable(GL_CULL_FACE)
        else:
            gl.Enable(GL_CULL_FACE)
            gl.CullFace(enums[p["cull"]])
        offset = p["polygon_offset"]
        for name, cap in GL_POLYGON_OFFSET.items():
            if name in enums or name == "POLYGON_OFFSET_FILL":
                (gl.Enable if name == offset else gl.Disable)(cap)
        gl.DrawElements(enums[r["mode"]], count, GL_UNSIGNED_INT, None)
        for cap in p.get("enable", []):
            gl.Disable(enums[cap])
    if polygon_mode is not None:
        polygon_mode(both, fill)
    gl.PolygonOffset(0.0, 0.0)
    for name, cap in GL_POLYGON_OFFSET.items():
        if name in enums or name == "POLYGON_OFFSET_FILL":
            gl.Disable(cap)
    gl.LineWidth(1.0)
    if "LINE_SMOOTH" in enums:
        gl.Disable(enums["LINE_SMOOTH"])


GL_POLYGON_MODES = {"POINT": 0x1B00, "LINE": 0x1B01, "FILL": 0x1B02}
GL_POLYGON_OFFSET = {
    "POLYGON_OFFSET_FILL": 0x8037,
    "POLYGON_OFFSET_LINE": 0x2A02,
    "POLYGON_OFFSET_POINT": 0x2A01,
}


def _optional(gl: _GL, name: str, argtypes: tuple) -> Callable[..., None]:
    """A GL function the core profile has and OpenGL ES not (glPolygonMode)."""
    addr = gl.proc(name)
    if not addr:
        raise RenderError(f"{name} is not available")
    return ctypes.CFUNCTYPE(None, *argtypes)(addr)


def draw_export(folder: str | os.PathLike, api: str | None = None) -> np.ndarray:
    """The (H, W, 4) uint8 image, row 0 at the top, that the export in
    ``folder`` draws; ``api`` "opengl" or "gles" (default: from the target)."""
    folder = Path(folder)
    doc = json.loads((folder / "uniforms.json").read_text(encoding="utf-8"))
    api = api or ("opengl" if doc["target"] == "glsl330" else "gles")
    egl = surfaceless_egl(api)
    try:
        return _draw(_GL(egl.proc), folder, doc)
    finally:
        egl.destroy()


def _draw(gl: _GL, folder: Path, doc: dict) -> np.ndarray:
    width, height = doc["output"]["size"]
    samples = doc["output"]["samples"]

    def framebuffer(n: int) -> int:
        fbo = gl.gen("Framebuffers")
        gl.BindFramebuffer(GL_FRAMEBUFFER, fbo)
        for fmt, attachment in ((GL_RGBA8, GL_COLOR_ATTACHMENT0),
                                (GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT)):  # fmt: skip
            rb = gl.gen("Renderbuffers")
            gl.BindRenderbuffer(GL_RENDERBUFFER, rb)
            gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, n, fmt, width, height)
            gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb)
        if gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE:
            raise RenderError("the framebuffer is incomplete")
        return fbo

    resolve = framebuffer(0) if samples else None
    fbo = framebuffer(samples)
    bindings = (
        {b["name"]: b["binding"] for b in doc["objects"][0]["blocks"]} if doc["objects"] else {}
    )
    programs = {name: _program(gl, folder, v, bindings) for name, v in doc["variants"].items()}
    gl.Viewport(0, 0, width, height)
    for cap in doc["state"].get("disable", {}).values():
        gl.Disable(cap)  # GL_TEXTURE_CUBE_MAP_SEAMLESS (glsl330)
    gl.Disable(GL_BLEND)
    gl.Disable(GL_DITHER)
    gl.Enable(GL_DEPTH_TEST)
    gl.DepthFunc(GL_LESS)
    gl.ClearColor(*doc["state"]["clear_color"])
    gl.ClearDepthf(doc["state"]["clear_depth"])
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    for obj in doc["objects"]:
        gl.UseProgram(programs[obj["variant"]])
        _textures(gl, folder, obj.get("textures", []))
        _texture_uniforms(gl, programs[obj["variant"]], obj.get("textures", []))
        for block in obj["blocks"]:
            ubo = _buffer(gl, GL_UNIFORM_BUFFER, bytes.fromhex(block["std140"]))
            gl.BindBufferBase(GL_UNIFORM_BUFFER, block["binding"], ubo)
        gl.BindVertexArray(gl.gen("VertexArrays"))
        mesh = obj["mesh"]
        _buffer(gl, GL_ARRAY_BUFFER, (folder / mesh["vertices"]).read_bytes())
        for a in obj["attributes"]:
            gl.EnableVertexAttribArray(a["location"])
            gl.VertexAttribPointer(
                a["location"], a["components"], GL_FLOAT, 0, a["stride"], a["offset"]
            )
        _buffer(gl, GL_ELEMENT_ARRAY_BUFFER, (folder / mesh["indices"]).read_bytes())
        gl.FrontFace(GL_CW if obj["front_face"] == "CW" else GL_CCW)
        if obj["cull"] == "NONE":
            gl.Disable(GL_CULL_FACE)
        else:
            gl.Enable(GL_CULL_FACE)
            gl.CullFace(GL_FRONT if obj["cull"] == "FRONT" else GL_BACK)
        # user clip planes (section 2.12): GL_CLIP_DISTANCEi where the dialect clips
        # by gl_ClipDistance; GLSL ES variants test them themselves and list none
        clip = obj.get("clip_planes", {}).get("gl_enums", {})
        for cap in clip.values():
            gl.Enable(cap)
        _per_fragment(gl, obj["per_fragment"])
        if "raster" in obj:
            _draw_passes(gl, folder, obj, programs, mesh["index_count"])
        else:
            gl.DrawElements(GL_TRIANGLES, mesh["index_count"], GL_UNSIGNED_INT, None)
        for cap in clip.values():
            gl.Disable(cap)
    gl.ColorMask(1, 1, 1, 1)
    gl.DepthMask(1)
    gl.Disable(GL_BLEND)
    if resolve is not None:
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo)
        gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve)
        gl.BlitFramebuffer(
            0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST
        )
        fbo = resolve
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo)
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1)
    color = np.empty((height, width, 4), dtype=np.uint8)
    gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, color.ctypes.data)
    error = gl.GetError()
    if error:
        raise RenderError(f"GL error 0x{error:04X} drawing {folder}")
    return np.ascontiguousarray(color[::-1])


# ------------------------------------------------------------------ the browser

BROWSERS = ("chromium-headless-shell", "chromium", "chrome-headless-shell", "chromium-browser")
BROWSER_PATHS = ("/usr/lib/chromium/chromium-headless-shell", "/usr/lib/chromium/chromium")
"""Where Debian puts the binaries when no name above is on PATH."""
BROWSER_FLAGS = (
    "--headless",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-sandbox",
    "--allow-file-access-from-files",
    "--disable-gpu-compositing",
)


def find_browser() -> str | None:
    """A headless Chromium: a name of :data:`BROWSERS` on PATH, else Debian's paths."""
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    for path in BROWSER_PATHS:
        if os.access(path, os.X_OK):
            return path
    return None


def browser_images(
    pages: Sequence[str | os.PathLike], browser: str | None = None, timeout: float = 300
) -> list[np.ndarray]:
    """The images the WebGL 2 pages draw, decoded from their ``#dump`` PNGs, in
    one headless browser launch: a frame page holds every page in an iframe,
    and copies each page's ``#result`` into its own DOM once all have loaded."""
    browser = browser or find_browser()
    if browser is None:
        raise RenderError(f"no headless Chromium found ({', '.join(BROWSERS)})")
    urls = [Path(p).resolve().as_uri() + "#dump" for p in pages]
    frames = "\n".join(
        f'<iframe id="f{i}" src="{u}" width="8" height="8"></iframe>' for i, u in enumerate(urls)
    )
    harness = f"""<!DOCTYPE html><html><body>{frames}
<script>
window.addEventListener("load", () => {{
  for (let i = 0; i < {len(urls)}; ++i) {{
    const out = document.createElement("pre");
    out.id = "out" + i;
    try {{
      out.textContent = document.getElementById("f" + i).contentDocument
        .getElementById("result").textContent;
    }} catch (e) {{ out.textContent = "error: " + e.message; }}
    document.body.appendChild(out);
  }}
}});
</script></body></html>"""
    with tempfile.TemporaryDirectory(prefix="gff-browser-") as tmp:
        frame_page = Path(tmp) / "frames.html"
        frame_page.write_text(harness, encoding="utf-8")
        run = subprocess.run(
            [browser, *BROWSER_FLAGS, f"--user-data-dir={tmp}/profile", "--dump-dom",
             frame_page.as_uri()],
            capture_output=True, text=True, timeout=timeout,
        )  # fmt: skip
    out = []
    for i, page in enumerate(pages):
        m = re.search(rf'<pre id="out{i}">(.*?)</pre>', run.stdout, re.S)
        if m is None:
            raise RenderError(f"{page}: the browser gave no result ({run.stderr.strip()[-300:]})")
        out.append(decode_data_url(m.group(1).strip(), str(page)))
    return out


def decode_data_url(text: str, what: str) -> np.ndarray:
    from PIL import Image

    prefix = "data:image/png;base64,"
    if not text.startswith(prefix):
        raise RenderError(f"{what}: {text[:300] or 'an empty result'}")
    img = Image.open(io.BytesIO(base64.b64decode(text[len(prefix) :])))
    return np.asarray(img.convert("RGBA"))


# ------------------------------------------------------------- the comparison


def marked_background(scene):
    """``scene`` with the clear color's alpha set to 0: uncovered pixels are then
    told apart from drawn ones by alpha alone (no object here is drawn with
    alpha 0), while RGB, and so every drawn pixel, stays as it was."""
    from dataclasses import replace

    r, g, b, _ = scene.output.background
    return replace(scene, output=replace(scene.output, background=(r, g, b, 0.0)))


def agreement(ours: np.ndarray, theirs: np.ndarray, background) -> dict:
    """Figures of ``theirs`` against ``ours`` (both drawn on a background of alpha
    0, :func:`marked_background`): the largest difference on the scene's own
    background, the pixels covered in either image and the share of them more
    than 1 and 2 LSB off (1.0 where neither image covers a pixel: two empty
    frames are no agreement), the pixels whose coverage differs, and how many
    of the other pixels more than 2 LSB off lie
    beside an edge: on a silhouette (a neighbour in ``ours`` is uncovered: the
    colour is interpolated at a sample near or beyond the triangle's edge) or
    taking a value that ``ours`` has within one pixel (a sample that fell to the
    other side of an edge between triangles); and how many lie elsewhere."""
    covered_a, covered_b = ours[..., 3] > 0, theirs[..., 3] > 0
    bg = np.round(np.asarray(background, dtype=np.float64) * 255).astype(int)
    a = np.where(covered_a[..., None], ours.astype(int), bg)
    b = np.where(covered_b[..., None], theirs.astype(int), bg)
    d = np.abs(a - b).max(axis=2)
    same_coverage = covered_a == covered_b
    covered = covered_a | covered_b
    ys, xs = np.nonzero((d > 2) & same_coverage)
    at_edge = 0
    for y, x in zip(ys, xs):
        window = np.s_[max(y - 1, 0) : y + 2, max(x - 1, 0) : x + 2]
        silhouette = not covered_a[window].all()
        values = a[window].reshape(-1, 4)
        if silhouette or (np.abs(values - b[y, x]).max(axis=1) <= 2).any():
            at_edge += 1
    return {
        "pixels": int(d.size),
        "covered": int(covered.sum()),
        "max_lsb": int(d.max()),
        "over_1": float((d[covered] > 1).mean()) if covered.any() else 1.0,
        "over_2": float((d[covered] > 2).mean()) if covered.any() else 1.0,
        "coverage_differs": int((covered_a != covered_b).sum()),
        "over_2_coverage": int(((d > 2) & ~same_coverage).sum()),
        "over_2_at_edges": at_edge,
        "over_2_elsewhere": int(len(ys)) - at_edge,
    }


def measure_browser(scene_files: Sequence[str | os.PathLike], folder: str | os.PathLike) -> list:
    """Export every scene for webgl2 into ``folder``, draw all pages in one
    browser launch and compare each with ``Renderer.render``: a list of
    (scene name, figures)."""
    from ..export import export_scene
    from ..model.loader import load_scene
    from ..render.renderer import Renderer

    folder = Path(folder)
    scenes = [marked_background(load_scene(p)) for p in scene_files]
    pages = []
    for path, scene in zip(scene_files, scenes):
        out = folder / Path(path).stem
        export_scene(scene, "webgl2", out)
        pages.append(out / "index.html")
    images = browser_images(pages)
    rows = []
    with Renderer() as r:
        for path, scene, img in zip(scene_files, scenes, images):
            ours = r.render(scene).color
            rows.append((Path(path).stem, agreement(ours, img, load_scene(path).output.background)))
    return rows


def markdown_table(rows: list) -> str:
    lines = [
        "| scene | max LSB | covered > 1 LSB | covered > 2 LSB | coverage differs (pixels) "
        "| > 2 LSB: coverage / beside an edge / elsewhere |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for name, f in rows:
        lines.append(
            f"| {name} | {f['max_lsb']} | {100 * f['over_1']:.3f}% | {100 * f['over_2']:.3f}% "
            f"| {f['coverage_differs']} | {f['over_2_coverage']} / {f['over_2_at_edges']} "
            f"/ {f['over_2_elsewhere']} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m glsl_fixedfunc.verify.exported [SCENE...]``: the WebGL 2 page of
    every scene in headless Chromium against the renderer, as a Markdown table."""
    import sys

    args = list(sys.argv[1:] if argv is None else argv)
    files = args or sorted(str(p) for p in Path("scenes").glob("*.toml"))
    with tempfile.TemporaryDirectory(prefix="gff-webgl-") as tmp:
        rows = measure_browser(files, tmp)
    print(markdown_table(rows), end="")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
