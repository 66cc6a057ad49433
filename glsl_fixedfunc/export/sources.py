"""Standalone shaders: the renderer's own assembled source for a variant,
preprocessed into one readable file per stage for a target GLSL dialect.

The text is ``shaders.assemble(key)``, the very source the renderer compiles,
run through :func:`~glsl_fixedfunc.export.preprocess.resolve`: no includes, no
``#define``s, the key's constants in place, ``shaders/*.glsl``'s comments
kept. Per target:

- ``glsl330``: ``#version 330 core`` (OpenGL 3.3 core profile);
- ``es300`` and ``webgl2``: ``#version 300 es`` (OpenGL ES 3.0, WebGL 2) with
  ``highp`` default precision for float and int in both stages, so that the
  lighting runs in 32-bit floats as on the desktop (GLSL ES 3.00 section 4.5:
  the fragment stage has no default float precision; ``mediump`` would be
  allowed 16 bits). GLSL ES 3.00 has no ``gl_ClipDistance``: a variant with user
  clip planes passes each plane's distance as a varying and discards the
  fragments where the interpolated distance is < 0
  (``assemble(key, emulate_clip_distance=True)``; see docs/EXPORT.md for what
  that changes at the clipped edges).
"""

from __future__ import annotations

import dataclasses
import hashlib
import textwrap
from dataclasses import dataclass

from ..shading.shader_key import ShaderKey, TextureUnitShape
from ..shading.shaders import GLSL_VERSION, assemble
from .preprocess import fold_constant_branches, resolve
from .textures import emulate_border

TARGETS = ("glsl330", "es300", "webgl2")
"""The export's targets: GLSL 3.30 core, GLSL ES 3.00, a WebGL 2 page."""

ES_HEADER = (
    "#version 300 es\nprecision highp float;\nprecision highp int;\nprecision highp sampler2D;\n"
    "precision highp samplerCube;\n"
)


@dataclass(frozen=True)
class Variant:
    """One exported program: its file stem and its two stages."""

    name: str
    key: ShaderKey
    vertex: str
    fragment: str
    border_units: frozenset[int] = frozenset()  # units whose GL_CLAMP_TO_BORDER it emulates


def version_header(target: str) -> str:
    if target not in TARGETS:
        raise ValueError(f"unknown target {target!r}: expected one of {', '.join(TARGETS)}")
    return GLSL_VERSION if target == "glsl330" else ES_HEADER


def emulates_clip_distance(target: str) -> bool:
    """Whether ``target``'s dialect lacks ``gl_ClipDistance`` (GLSL ES 3.00), so
    that user clip planes are tested per fragment."""
    return version_header(target) != GLSL_VERSION


def standalone(
    key: ShaderKey, target: str, name: str | None = None, border_units: frozenset[int] = frozenset()
) -> tuple[str, str]:
    """The (vertex, fragment) source of ``key``'s program for ``target``;
    ``border_units``: the 2D units whose GL_CLAMP_TO_BORDER the fragment stage
    emulates (OpenGL ES targets: export/textures.py)."""
    header = version_header(target)
    about = describe(key)
    out = []
    stages = assemble(key, emulate_clip_distance=emulates_clip_distance(target))
    for stage, text in zip(("vertex", "fragment"), stages):
        if not text.startswith(GLSL_VERSION):
            raise ValueError("assembled shaders start with the #version line")
        body = fold_constant_branches(resolve(text[len(GLSL_VERSION) :]))
        if stage == "fragment" and border_units:
            body = emulate_border(body, tuple(sorted(border_units)))
        title = f"glsl_fixedfunc {stage} shader, variant {name or variant_name(key)}: {about}."
        banner = "".join(f"// {line}\n" for line in textwrap.wrap(title, 92)) + (
            "// Generated from shaders/*.glsl with this variant's constants in place;\n"
            "// uniform blocks: std140, bindings in uniforms.json.\n"
        )
        out.append(header + banner + "\n" + body)
    return out[0], out[1]


def describe(key: ShaderKey) -> str:
    """The key in words: what the program has compiled in."""
    if not key.lighting:
        parts = ["unlit"]
    else:
        parts = [f"{key.shading} shading"]
        for s in key.lights:
            kind = "positional" if s.positional else "directional"
            extra = [w for w, on in (("spot", s.spot), ("attenuated", s.attenuated)) if on]
            if not s.specular:
                extra.append("no specular")
            parts.append(f"light {s.index} {kind}" + (f" ({', '.join(extra)})" if extra else ""))
        if not key.lights:
            parts.append("no lights")
    defaults = ShaderKey(shading=key.shading)
    for f in dataclasses.fields(key):
        if f.name in ("shading", "lighting", "lights"):
            continue
        value = getattr(key, f.name)
        if value != getattr(defaults, f.name):
            if f.name == "textures":
                parts.extend(_describe_unit(u) for u in value)
                continue
            if isinstance(value, tuple):  # indices: the clip planes
                value = " ".join(str(v) for v in value)
            parts.append(f.name.replace("_", " ") + ("" if value is True else f" {value}"))
    return ", ".join(parts)


def _describe_unit(u: TextureUnitShape) -> str:
    """One texture unit of a key in words: target, coordinates, combiner."""
    words = [u.target]
    if u.uv_set > 0:
        words.append(f"coordinate set {u.uv_set}")
    gen = [f"{c} {g}" for c, g in zip("strq", u.texgen) if g != "none"]
    if gen:
        words.append("texgen " + " ".join(gen))
    flags = (("texture matrix", u.matrix), ("projective", u.projective),
             ("GL_CLAMP", any(u.clamp)), ("lod bias", u.lod_bias))  # fmt: skip
    words += [w for w, on in flags if on]
    c = u.combine
    words.append(f"combine {c.rgb}/{c.alpha}")
    if (c.rgb_scale, c.alpha_scale) != (1.0, 1.0):
        words.append(f"scale {c.rgb_scale:g}/{c.alpha_scale:g}")
    return f"texture unit {u.index} ({', '.join(words)})"


def _unit_name(u: TextureUnitShape) -> str:
    """A texture unit in a file stem: ``tex<i>`` then its flags (cube, uv<k>, gen,
    mat, clamp, bias) and its RGB combiner function."""
    flags = [f for f, on in (("cube", u.target == "cube"), (f"uv{u.uv_set}", u.uv_set > 0),
                             ("gen", any(g != "none" for g in u.texgen)), ("mat", u.matrix),
                             ("clamp", any(u.clamp)), ("bias", u.lod_bias)) if on]  # fmt: skip
    return f"tex{u.index}{''.join(flags)}-{u.combine.rgb.replace('_', '')}"


def variant_name(key: ShaderKey) -> str:
    """A readable file stem for ``key``, generic over its fields: the shading
    mode, each light (``l<i>`` then p positional, s spot, a attenuated, n no
    specular) and every other field that differs from its default."""
    parts = [key.shading if key.lighting else "unlit"]
    for s in key.lights:
        flags = "".join(
            c
            for c, on in (
                ("p", s.positional),
                ("s", s.spot),
                ("a", s.attenuated),
                ("n", not s.specular),
            )
            if on
        )
        parts.append(f"l{s.index}{flags}")
    defaults = ShaderKey(shading=key.shading)
    for f in dataclasses.fields(key):
        if f.name in ("shading", "lighting", "lights"):
            continue
        value = getattr(key, f.name)
        if value != getattr(defaults, f.name):
            if f.name == "textures":
                parts.extend(_unit_name(u) for u in value)
                continue
            short = f.name.replace("_", "")
            if isinstance(value, tuple):  # indices: clipplanes-0-2
                value = "-".join(str(v) for v in value)
            parts.append(short if value is True else f"{short}-{value}")
    return "_".join(parts)


def variants(
    keys: list[ShaderKey], target: str, borders: dict[ShaderKey, frozenset[int]] | None = None
) -> dict[ShaderKey, Variant]:
    """One :class:`Variant` per distinct key, in first-use order, with unique names
    (a short hash of the key is added should two names collide); ``borders``: per
    key the units whose border its fragment stage emulates."""
    out: dict[ShaderKey, Variant] = {}
    names: set[str] = set()
    for key in keys:
        if key in out:
            continue
        name = variant_name(key)
        if name in names:
            name += "_" + hashlib.sha1(repr(key).encode()).hexdigest()[:6]
        names.add(name)
        units = (borders or {}).get(key, frozenset())
        vs, fs = standalone(key, target, name, units)
        out[key] = Variant(name, key, vs, fs, units)
    return out
