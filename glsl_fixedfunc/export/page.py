"""The WebGL 2 page: one self-contained ``index.html`` that draws an exported scene.

Everything is inline (shaders, the std140 bytes of every block, the vertex
data and each texture image's RGBA8 texels in upload order, base64), so the
page needs no network and no server. It draws exactly as the renderer does:
into an RGBA8 + DEPTH_COMPONENT24 framebuffer of the scene's output size
(multisampled where the scene asks for samples), depth test LESS, the scene's
clear color, each object with its variant, its blocks bound to their std140
bindings, each of its texture units on its own unit (2D levels or cube faces,
generateMipmap before the level limits, the unit's parameters; a border
emulated as export/textures.py says), its front face and culling, its depth
test, blending and color mask (the objects in the scene's order), points and lines in their passes
(:func:`~glsl_fixedfunc.export.values.raster`; WebGL 2 has no polygon modes,
no smooth lines and lines 1 pixel wide only: such objects are refused); then
blits the
result into the canvas. The canvas's context keeps its drawing buffer
(``preserveDrawingBuffer``) and stores straight alpha (``premultipliedAlpha:
false``), so ``toDataURL`` gives the framebuffer's bytes unchanged.

The canvas is the page's first element, at its origin, with no margin, border
or padding, at one CSS pixel per canvas pixel where the device pixel ratio is
1; the caption and ``#result`` come below it. A screenshot of the page at the
canvas's size (``chromium --headless --window-size=W,H --screenshot``) is
therefore the image itself where the image is opaque (where alpha is below 1
the page's background shows through). With ``#dump`` at the end of the URL the PNG data URL is
written into the element with id ``result`` once drawn (``chromium --headless
--dump-dom`` reads it); an error is written there as ``error: ...``.
"""

from __future__ import annotations

import base64
from dataclasses import replace

from ..errors import SceneError
from ..render.fragment_ops import DEFAULT as DEFAULT_FRAGMENT_OPS
from ..render.plan import ObjectPlan, ScenePlan
from ..shading import std140, uniforms
from . import values
from .escape import html_text, script_json
from .textures import images as texture_images

_SCRIPT = r"""
"use strict";
(function () {
  const result = document.getElementById("result");
  const dump = window.location.hash === "#dump";
  function report(text) {
    if (dump) result.textContent = text;
    else if (text.startsWith("error")) result.textContent = text;
  }
  try {
    const data = JSON.parse(document.getElementById("scene-data").textContent);
    const bytes = (s) => Uint8Array.from(atob(s), (c) => c.charCodeAt(0));
    const [width, height] = data.size;
    const canvas = document.getElementById("canvas");
    const gl = canvas.getContext("webgl2", {
      alpha: true, antialias: false, depth: false, stencil: false,
      premultipliedAlpha: false, preserveDrawingBuffer: true,
    });
    if (!gl) throw new Error("this browser has no WebGL 2");

    // the framebuffer the renderer draws into: RGBA8 color, 24-bit depth
    const samples = Math.min(data.samples, gl.getParameter(gl.MAX_SAMPLES));
    const fbo = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    for (const [format, attachment] of [[gl.RGBA8, gl.COLOR_ATTACHMENT0],
                                        [gl.DEPTH_COMPONENT24, gl.DEPTH_ATTACHMENT]]) {
      const rb = gl.createRenderbuffer();
      gl.bindRenderbuffer(gl.RENDERBUFFER, rb);
      if (samples > 0) {
        gl.renderbufferStorageMultisample(gl.RENDERBUFFER, samples, format, width, height);
      } else {
        gl.renderbufferStorage(gl.RENDERBUFFER, format, width, height);
      }
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, attachment, gl.RENDERBUFFER, rb);
    }
    if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE) {
      throw new Error("the framebuffer is incomplete");
    }

    function compile(type, source, name) {
      const s = gl.createShader(type);
      gl.shaderSource(s, source);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) {
        throw new Error(name + ": " + gl.getShaderInfoLog(s));
      }
      return s;
    }
    const programs = {};
    for (const [name, v] of Object.entries(data.variants)) {
      const p = gl.createProgram();
      gl.attachShader(p, compile(gl.VERTEX_SHADER, v.vertex, name + ".vert"));
      gl.attachShader(p, compile(gl.FRAGMENT_SHADER, v.fragment, name + ".frag"));
      gl.linkProgram(p);
      if (!gl.getProgramParameter(p, gl.LINK_STATUS)) {
        throw new Error(name + ": " + gl.getProgramInfoLog(p));
      }
      for (const [block, binding] of Object.entries(data.bindings)) {
        const index = gl.getUniformBlockIndex(p, block);
        if (index !== gl.INVALID_INDEX) gl.uniformBlockBinding(p, index, binding);
      }
      programs[name] = p;
    }

    // a program's samplers (unit i's u_textureI on TEXTUREi) and, where its
    // variant emulates GL_CLAMP_TO_BORDER, the border uniforms
    function textureUniforms(p, units) {
      for (const t of units) {
        const loc = gl.getUniformLocation(p, t.sampler);
        if (loc !== null) gl.uniform1i(loc, t.unit);
        for (const [name, value] of Object.entries((t.border || {}).uniforms || {})) {
          const at = gl.getUniformLocation(p, name);
          if (at === null) continue;
          if (value.length === 4) gl.uniform4fv(at, value); else gl.uniform2iv(at, value);
        }
      }
    }

    gl.viewport(0, 0, width, height);
    gl.disable(gl.BLEND);
    gl.disable(gl.DITHER);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.clearColor(...data.background);
    gl.clearDepth(1.0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);

    for (const obj of data.objects) {
      gl.useProgram(programs[obj.variant]);
      // each texture unit (export/textures.py): its images (level 0 and explicit
      // levels, or the six cube faces), generateMipmap before the level limits,
      // then its parameters in order
      for (const t of obj.textures) {
        const target = gl[t.target];
        gl.activeTexture(gl.TEXTURE0 + t.unit);
        gl.bindTexture(target, gl.createTexture());
        gl.pixelStorei(gl.UNPACK_ALIGNMENT, t.unpack_alignment);
        gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
        gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
        gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
        for (const image of t.images) {
          gl.texImage2D(gl[image.target], image.level, gl.RGBA8, image.width, image.height, 0,
                        gl.RGBA, gl.UNSIGNED_BYTE, bytes(image.rgba_base64));
        }
        if (t.generate_mipmap) gl.generateMipmap(target);
        for (const [name, value] of Object.entries(t.parameters)) {
          if (name === "TEXTURE_MIN_LOD" || name === "TEXTURE_MAX_LOD") {
            gl.texParameterf(target, gl[name], value);
          } else {
            gl.texParameteri(target, gl[name], typeof value === "string" ? gl[value] : value);
          }
        }
      }
      gl.activeTexture(gl.TEXTURE0);
      textureUniforms(programs[obj.variant], obj.textures);
      for (const block of obj.blocks) {
        const ubo = gl.createBuffer();
        gl.bindBuffer(gl.UNIFORM_BUFFER, ubo);
        gl.bufferData(gl.UNIFORM_BUFFER, bytes(block.std140_base64), gl.STATIC_DRAW);
        gl.bindBufferBase(gl.UNIFORM_BUFFER, block.binding, ubo);
      }
      const vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
      gl.bufferData(gl.ARRAY_BUFFER, bytes(obj.vertices), gl.STATIC_DRAW);
      for (const a of obj.attributes) {
        gl.enableVertexAttribArray(a.location);
        gl.vertexAttribPointer(a.location, a.components, gl.FLOAT, false, a.stride, a.offset);
      }
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, bytes(obj.indices), gl.STATIC_DRAW);
      gl.frontFace(obj.front_face === "CW" ? gl.CW : gl.CCW);
      if (obj.cull === "NONE") {
        gl.disable(gl.CULL_FACE);
      } else {
        gl.enable(gl.CULL_FACE);
        gl.cullFace(obj.cull === "FRONT" ? gl.FRONT : gl.BACK);
      }
      // per-fragment operations (OpenGL 2.1 chapter 4): the object's own
      const f = obj.fragment;
      if (f.depth_test) gl.enable(gl.DEPTH_TEST); else gl.disable(gl.DEPTH_TEST);
      gl.depthFunc(gl[f.depth_func]);
      gl.depthMask(f.depth_mask);
      gl.colorMask(...f.color_mask);
      if (f.blend) gl.enable(gl.BLEND); else gl.disable(gl.BLEND);
      gl.blendFuncSeparate(gl[f.blend_func.src_rgb], gl[f.blend_func.dst_rgb],
                           gl[f.blend_func.src_alpha], gl[f.blend_func.dst_alpha]);
      gl.blendEquationSeparate(gl[f.blend_equation.rgb], gl[f.blend_equation.alpha]);
      gl.blendColor(...f.blend_color);
      const r = obj.raster;
      if (!r) {
        gl.drawElements(gl.TRIANGLES, obj.index_count, gl.UNSIGNED_INT, 0);
        continue;
      }
      // points, lines and polygon offset (render/raster.py): each pass with its
      // variant, its uniforms, its culling and its offset (polygon modes and wide
      // or smooth lines are refused for WebGL 2 when the page is made)
      gl.polygonOffset(...r.polygon_offset);
      for (const p of r.passes) {
        const prog = programs[p.variant];
        gl.useProgram(prog);
        textureUniforms(prog, obj.textures);
        for (const [name, value] of Object.entries(p.uniforms || {})) {
          const loc = gl.getUniformLocation(prog, name);
          if (loc === null) continue;
          if (Array.isArray(value)) gl.uniform4fv(loc, value); else gl.uniform1f(loc, value);
        }
        if (p.cull === "NONE") {
          gl.disable(gl.CULL_FACE);
        } else {
          gl.enable(gl.CULL_FACE);
          gl.cullFace(gl[p.cull]);
        }
        if (p.polygon_offset) gl.enable(gl.POLYGON_OFFSET_FILL);
        else gl.disable(gl.POLYGON_OFFSET_FILL);
        gl.drawElements(gl[r.mode], obj.index_count, gl.UNSIGNED_INT, 0);
      }
      gl.disable(gl.POLYGON_OFFSET_FILL);
      gl.polygonOffset(0.0, 0.0);
    }
    gl.colorMask(true, true, true, true);
    gl.depthMask(true);
    gl.disable(gl.BLEND);

    // resolve (where multisampled) straight into the canvas
    gl.bindFramebuffer(gl.READ_FRAMEBUFFER, fbo);
    gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
    gl.blitFramebuffer(0, 0, width, height, 0, 0, width, height,
                       gl.COLOR_BUFFER_BIT, gl.NEAREST);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    const error = gl.getError();
    if (error !== gl.NO_ERROR) throw new Error("GL error 0x" + error.toString(16));
    report(canvas.toDataURL("image/png"));
  } catch (e) {
    report("error: " + e.message);
  }
})();
"""


WEBGL_CONSTANT_COLOR = ("constant_color", "one_minus_constant_color")
WEBGL_CONSTANT_ALPHA = ("constant_alpha", "one_minus_constant_alpha")


def fragment_state(op: ObjectPlan) -> dict:
    """The object's depth test, blending and color mask for the page. WebGL refuses
    a constant color factor with a constant alpha factor as the RGB source and
    destination of blendFuncSeparate (INVALID_OPERATION; the WebGL
    specification's "Blending With Constant Color"): such an object is a
    SceneError naming it. Where blending is off, its factors are GL's initial
    ones (they change nothing, and WebGL checks them all the same)."""
    ops = op.fragment
    src, dst = ops.blend_func[0], ops.blend_func[1]
    pair = {src, dst}
    if ops.blend and pair & set(WEBGL_CONSTANT_COLOR) and pair & set(WEBGL_CONSTANT_ALPHA):
        raise SceneError(
            f"objects[{op.index}].blend_src_rgb",
            "RGB blend factors WebGL accepts (not a constant color factor with a "
            "constant alpha factor; export for glsl330 or es300)",
            f"{src} with {dst}",
        )
    if not ops.blend:
        ops = replace(
            ops,
            blend_func=DEFAULT_FRAGMENT_OPS.blend_func,
            blend_equation=DEFAULT_FRAGMENT_OPS.blend_equation,
            blend_color=DEFAULT_FRAGMENT_OPS.blend_color,
        )
    out = ops.describe()
    del out["gl_enums"]  # the page reads them from its own gl object
    return out


def page_data(plan: ScenePlan, variants: dict) -> dict:
    """What the page's script draws, as one JSON object."""
    objects = []
    for op in plan.objects:
        vertices, indices = values.mesh_arrays(op)
        units = values.textures(op, "webgl2", variants[op.key])
        uploads = {(i["unit"], i["target"], i["level"]): i["upload"] for i in texture_images(op)}
        for t in units:
            t["rows"] = "each image's rows in upload order (texImage2D's first row)"
            t["format"] = "RGBA8 (RGBA, UNSIGNED_BYTE), raw, base64"
            for image in t["images"]:
                del image["file"], image["flip_rows"]
                pixels = uploads[t["unit"], image["target"], image["level"]]
                image["rgba_base64"] = base64.b64encode(pixels.tobytes()).decode("ascii")
        objects.append(
            {
                "textures": units,
                "variant": variants[op.key].name,
                "front_face": op.front_face.upper(),
                "cull": op.cull.upper(),
                "blocks": values.blocks(plan, op.index, encoding="base64"),
                "vertices": base64.b64encode(vertices).decode("ascii"),
                "indices": base64.b64encode(indices).decode("ascii"),
                "index_count": int(op.mesh.indices.size),
                "attributes": values.attributes(op),
                "fragment": fragment_state(op),
                "raster": values.raster(plan, op, "webgl2", variants),
            }
        )
    return {
        "size": list(plan.scene.output.size),
        "samples": plan.scene.output.samples,
        "background": list(uniforms.clamped_color(plan.scene.output.background)),
        "bindings": dict(std140.BINDING),
        "variants": {
            var.name: {"vertex": var.vertex, "fragment": var.fragment} for var in variants.values()
        },
        "objects": objects,
    }


def page(plan: ScenePlan, variants: dict, title: str) -> str:
    """The page's HTML; ``title``: the scene's name, as text (escaped here)."""
    width, height = plan.scene.output.size
    data = script_json(page_data(plan, variants))
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{html_text(title)}</title>
<style>html, body {{ margin: 0; padding: 0; }}
body {{ background: #444; color: #ddd; font: 14px sans-serif; }}
canvas {{ display: block; margin: 0; border: 0; }}
p, pre {{ margin: 0; padding: 0.5em 1em; }}
#result {{ white-space: pre-wrap; word-break: break-all; }}</style>
</head>
<body>
<canvas id="canvas" width="{width}" height="{height}"></canvas>
<p>{html_text(title)}: OpenGL fixed-function lighting in WebGL 2 (glsl_fixedfunc).
Append <code>#dump</code> to the URL to get the image as a PNG data URL below.</p>
<pre id="result"></pre>
<script type="application/json" id="scene-data">{data}</script>
<script>{_SCRIPT}</script>
</body>
</html>
"""
