"""Each texture unit of an exported object: its images, its sampler state and,
where a target lacks a state, how the exported shader stands in for it.

The state is what the renderer gives its own context
(:func:`~glsl_fixedfunc.render.texture_cache.sampling_state`, the
:mod:`~glsl_fixedfunc.render.texture_cache` conventions): unit i on
GL_TEXTUREi (``u_textureI``); the images RGBA8 as the unit's base format
leaves them (:func:`~glsl_fixedfunc.model.texels.as_base_format`: luminance
(L, L, L, 1), intensity (I, I, I, I), alpha (0, 0, 0, A), RGB (R, G, B, 1));
level 0 and the explicit levels with glTexImage2D per level, or
glGenerateMipmap from level 0 before the base and maximum levels are set;
GL_CLAMP as the renderer forms it (GL_CLAMP_TO_BORDER with the coordinate
clamped in the shader under a linear filter, GL_CLAMP_TO_EDGE under a nearest
one); the level-of-detail bias the lookup's ``bias`` argument; the texture
matrix, texgen planes and environment color in the TextureUnits block.

Cube maps are filtered each face alone, with its wrap modes, as in OpenGL 2.1:
the renderer disables GL_TEXTURE_CUBE_MAP_SEAMLESS (which moderngl enables), and
so does the glsl330 export (``state.disable``). OpenGL ES 3.0 and WebGL 2
always filter across faces (OpenGL ES 3.0 section 3.8.9).

OpenGL ES 3.0 and WebGL 2 have no GL_CLAMP_TO_BORDER and no
GL_TEXTURE_BORDER_COLOR (OpenGL ES 3.2 added them). For those targets:

- GL_CLAMP_TO_BORDER on s or t of a 2D texture under nearest filters is
  emulated exactly: the texture wraps with GL_CLAMP_TO_EDGE and the shader
  takes the border color where the coordinate is outside [0, 1) (a nearest
  lookup reads the border exactly there: i = floor(u w) outside [0, w - 1]),
  the border color a uniform (``u_border_colorI``, which coordinates in
  ``u_border_wrapI``);
- a border read by a linear filter (GL_CLAMP_TO_BORDER, or GL_CLAMP under a
  linear filter) blends the border into the edge texels with the filter's
  own weights, which a shader cannot repeat bit for bit: refused, naming the
  wrap key and the target;
- a cube map under a filter that reads more than one texel is refused (its
  texels differ at the faces' edges); under nearest filters a lookup reads
  the same texel of the same face, and GL_CLAMP_TO_BORDER of a cube map and
  GL_TEXTURE_WRAP_R (no 2D texture reads it) are given as GL_CLAMP_TO_EDGE.
"""

from __future__ import annotations

import io
import re
from typing import Any

import numpy as np

from ..errors import SceneError
from ..geometry.textures import UnitTexels
from ..model.texturing import CUBE_FACES, TEXGEN_COORDS, Texture
from ..render.plan import ObjectPlan
from ..render.texture_cache import GL_FILTER, GL_WRAP, sampling_state

GL_ENUMS = {
    "TEXTURE_2D": 0x0DE1,
    "TEXTURE_CUBE_MAP": 0x8513,
    **{
        f"TEXTURE_CUBE_MAP_{s}": 0x8515 + k
        for k, s in enumerate(
            ("POSITIVE_X", "NEGATIVE_X", "POSITIVE_Y", "NEGATIVE_Y", "POSITIVE_Z", "NEGATIVE_Z")
        )
    },  # fmt: skip
    "TEXTURE_WRAP_S": 0x2802,
    "TEXTURE_WRAP_T": 0x2803,
    "TEXTURE_WRAP_R": 0x8072,
    "TEXTURE_MIN_FILTER": 0x2801,
    "TEXTURE_MAG_FILTER": 0x2800,
    "TEXTURE_BORDER_COLOR": 0x1004,
    "TEXTURE_MIN_LOD": 0x813A,
    "TEXTURE_MAX_LOD": 0x813B,
    "TEXTURE_BASE_LEVEL": 0x813C,
    "TEXTURE_MAX_LEVEL": 0x813D,
    **{name.upper(): value for name, value in GL_WRAP.items()},
    **{name.upper(): value for name, value in GL_FILTER.items()},
}
"""The values of the GL names in an object's ``textures`` entries."""
_NAMES = {v: k for k, v in GL_ENUMS.items() if not k.startswith("TEXTURE_")}

FACE_NAMES = ("px", "nx", "py", "ny", "pz", "nz")
"""File suffixes of the cube faces, in :data:`~glsl_fixedfunc.model.texturing.CUBE_FACES` order."""
FACE_TARGETS = tuple(k for k in GL_ENUMS if k.startswith("TEXTURE_CUBE_MAP_"))

FLOAT_PARAMETERS = ("TEXTURE_MIN_LOD", "TEXTURE_MAX_LOD")
"""The parameters set with glTexParameterf (the border color: glTexParameterfv;
the others glTexParameteri)."""


def where(op: ObjectPlan, unit: int) -> str:
    """The scene key of an object's unit: ``objects[i].texture`` for unit 0 (as the
    scene file names it), ``objects[i].textures[u]`` for the others."""
    return f"objects[{op.index}]." + ("texture" if unit == 0 else f"textures[{unit}]")


def units(op: ObjectPlan) -> list[tuple[int, Texture, UnitTexels]]:
    """(unit, its Texture, its texels) for each unit of the object with a texture."""
    out = []
    for unit, texels in enumerate(op.textures):
        tex = op.object.textures[unit] if unit < len(op.object.textures) else None
        if texels is not None and tex is not None:
            out.append((unit, tex, texels))
    return out


def _wrap_key(tex: Texture, coord: str) -> str:
    return f"wrap_{coord}" if getattr(tex, f"wrap_{coord}") is not None else "wrap"


def _filter_key(tex: Texture) -> str:
    if tex.min_filter is not None and not tex.min_filter.startswith("nearest"):
        return "min_filter"
    if tex.mag_filter == "linear":
        return "mag_filter"
    return "filter"


def border_emulated(op: ObjectPlan, target: str) -> dict[int, tuple[bool, bool]]:
    """For an OpenGL ES target, the units whose GL_CLAMP_TO_BORDER the shader
    emulates (s, t); a SceneError naming the key for what ``target`` cannot draw
    exactly (the module's rules). Nothing for glsl330."""
    out: dict[int, tuple[bool, bool]] = {}
    if target == "glsl330":
        return out
    for unit, tex, texels in units(op):
        key = where(op, unit)
        linear = tex.linear_filtering
        if texels.target == "cube":
            if linear:
                raise SceneError(
                    f"{key}.{_filter_key(tex)}",
                    f"nearest filters for a cube map for export --target {target} (OpenGL "
                    "ES 3.0 and WebGL 2 filter cube maps across faces, OpenGL 2.1 and the "
                    "renderer each face alone, with its wrap modes: they differ at the "
                    "edges of the faces; export for glsl330)",
                    tex.min_filter or tex.mag_filter or tex.filter,
                )
            continue  # (a nearest lookup reads one texel of one face: the same texel)
        bordered = []
        for c in ("s", "t"):  # (r: no 2D texture and no cube face reads it)
            wrap = tex.wraps[TEXGEN_COORDS.index(c)]
            if wrap in ("clamp_to_border", "clamp") and linear:
                what = "GL_CLAMP_TO_BORDER" if wrap == "clamp_to_border" else "GL_CLAMP"
                raise SceneError(
                    f"{key}.{_wrap_key(tex, c)}",
                    f"no border read by a linear filter for export --target {target} ({what} "
                    "under a linear filter blends GL_TEXTURE_BORDER_COLOR into the edge "
                    "texels; OpenGL ES 3.0 and WebGL 2 have neither GL_CLAMP_TO_BORDER nor a "
                    "border color, and a shader cannot repeat the filter's weights exactly: "
                    "use nearest filters, or export for glsl330)",
                    wrap,
                )
            bordered.append(wrap == "clamp_to_border")
        if any(bordered):
            out[unit] = (bordered[0], bordered[1])
    return out


def image_name(op: ObjectPlan, unit: int, part: str = "") -> str:
    """``object<i>.texture[<u>][.<part>].png``: unit 0 ``texture``, unit u
    ``texture<u>``; ``part`` ``level<k>`` for explicit level k, a face name
    (:data:`FACE_NAMES`) for a cube face."""
    stem = f"object{op.index}.texture" + ("" if unit == 0 else str(unit))
    return f"{stem}.{part}.png" if part else f"{stem}.png"


def images(op: ObjectPlan) -> list[dict[str, Any]]:
    """Every image of every unit: unit, file name, glTexImage2D target, level,
    size and the RGBA8 rows in upload order (``upload``: bottom row first for a 2D
    level, whose first row is t = 0; a cube face top row first, as the renderer
    uploads the faces of their files), and ``flip``: whether the PNG's rows
    (top row first) are reversed for the upload."""
    out = []
    for unit, _, texels in units(op):
        if texels.target == "cube":
            for k, face in enumerate(texels.images):
                out.append(
                    {
                        "unit": unit,
                        "file": image_name(op, unit, FACE_NAMES[k]),
                        "target": FACE_TARGETS[k],
                        "level": 0,
                        "upload": np.ascontiguousarray(face[::-1]),
                        "flip": False,
                    }
                )
            continue
        for level, pixels in enumerate(texels.images):
            out.append(
                {
                    "unit": unit,
                    "file": image_name(op, unit, f"level{level}" if level else ""),
                    "target": "TEXTURE_2D",
                    "level": level,
                    "upload": np.ascontiguousarray(pixels),
                    "flip": True,
                }
            )
    return out


def png(image: dict[str, Any]) -> bytes:
    """An image of :func:`images` as an RGBA8 PNG, top row first as PNG stores it."""
    from PIL import Image

    rows = image["upload"][::-1] if image["flip"] else image["upload"]
    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rows), "RGBA").save(out, "PNG")
    return out.getvalue()


def parameters(tex: Texture, target: str, fmt: str | None = None) -> dict[str, Any]:
    """glTexParameter per name (without ``GL_``), in the order to set them, as the
    renderer sets them (texture_cache.sampling_state): the wraps (GL_CLAMP as the
    renderer forms it; for OpenGL ES GL_CLAMP_TO_BORDER, emulated on s and t, as
    GL_CLAMP_TO_EDGE: GL_TEXTURE_WRAP_R no 2D texture reads), the filters, the
    border color (not for OpenGL ES: it has none; expanded as the base format ``fmt``
    expands texels), the level-of-detail limits."""
    wraps, min_filter, mag_filter, border, min_lod, max_lod, base, top = sampling_state(tex, fmt)
    out: dict[str, Any] = {}
    for name, mode in zip(("S", "T", "R"), wraps):
        if target != "glsl330" and mode == GL_WRAP["clamp_to_border"]:
            # emulated on s and t (border_emulated refuses the rest); r unread
            mode = GL_WRAP["clamp_to_edge"]
        out[f"TEXTURE_WRAP_{name}"] = _NAMES[mode]
    out["TEXTURE_MIN_FILTER"] = _NAMES[min_filter]
    out["TEXTURE_MAG_FILTER"] = _NAMES[mag_filter]
    if target == "glsl330":
        out["TEXTURE_BORDER_COLOR"] = [float(c) for c in border]
    out["TEXTURE_MIN_LOD"] = float(min_lod)
    out["TEXTURE_MAX_LOD"] = float(max_lod)
    out["TEXTURE_BASE_LEVEL"] = int(base)
    out["TEXTURE_MAX_LEVEL"] = int(top)
    return out


def entries(
    op: ObjectPlan,
    target: str,
    emulated: dict[int, tuple[bool, bool]],
    variant_units: frozenset[int] = frozenset(),
) -> list[dict[str, Any]]:
    """The ``textures`` entry of an object: one per unit with a texture.
    ``emulated``: the object's own emulated borders (:func:`border_emulated`);
    ``variant_units``: the units whose border its variant emulates (objects that
    share a program share its uniforms: each sets them, false where it has no
    border)."""
    files: dict[int, list[dict[str, Any]]] = {}
    for image in images(op):
        files.setdefault(image["unit"], []).append(
            {
                "file": image["file"],
                "target": image["target"],
                "level": image["level"],
                "width": int(image["upload"].shape[1]),
                "height": int(image["upload"].shape[0]),
                "flip_rows": image["flip"],
            }
        )
    out = []
    for unit, tex, texels in units(op):
        params = parameters(tex, target, texels.base_format)
        generate = tex.mipmapped and not texels.explicit_levels
        target_name = "TEXTURE_CUBE_MAP" if texels.target == "cube" else "TEXTURE_2D"
        entry: dict[str, Any] = {
            "unit": unit,
            "sampler": f"u_texture{unit}",
            "target": target_name,
            "base_format": texels.base_format,
            "images": files[unit],
            "format": "RGBA8 (GL_RGBA, GL_UNSIGNED_BYTE), PNG: the base format's texels as GL "
            "reads them back (luminance L, L, L, 1; luminance_alpha L, L, L, A; intensity "
            "I, I, I, I; alpha 0, 0, 0, A; rgb R, G, B, 1)",
            "rows": "a PNG's first row is its top; where flip_rows, upload its rows bottom "
            "first (a 2D level: glTexImage2D's first row is t = 0), else as stored (a cube "
            "face, as its file stores it)",
            "unpack_alignment": 1,
            "generate_mipmap": generate,
            "parameters": params,
            "order": "glActiveTexture(GL_TEXTURE0 + unit), glBindTexture(target), "
            "glTexImage2D per image, glGenerateMipmap(target) where generate_mipmap (from "
            "level 0, before the base and maximum levels are set), then the parameters in "
            "order; glUniform1i(sampler, unit)",
            "lod_bias": {
                "value": float(tex.lod_bias),
                "in": f"TextureUnits.u_unit[{unit}].lod.x: the lookup's bias argument",
            },
            "env": {
                "mode": tex.env.upper(),
                "in": "the variant (its combiner); the color: "
                f"TextureUnits.u_unit[{unit}].env_color",
            },
            "coordinates": {
                "uv_set": tex.uv_set if tex.reads_coordinates else None,
                "texgen": [g.upper() for g in tex.texgens],
                "in": f"the variant; planes and matrix: TextureUnits.u_unit[{unit}]",
            },
        }
        if unit in variant_units:
            s, t = emulated.get(unit, (False, False))
            entry["border"] = {
                "uniforms": {
                    f"u_border_color{unit}": [
                        float(c) for c in sampling_state(tex, texels.base_format)[3]
                    ],
                    f"u_border_wrap{unit}": [int(s), int(t)],
                },
                "in": "the variant's fragment shader: GL_CLAMP_TO_BORDER under nearest "
                "filters (OpenGL ES 3.0 and WebGL 2 have none): the border color where a "
                "bordered coordinate is outside [0, 1), the texture wrapping with "
                "GL_CLAMP_TO_EDGE (glUniform4fv, glUniform2i)",
            }
        names = [target_name, *(i["target"] for i in files[unit]), *params]
        names += [v for v in params.values() if isinstance(v, str)]
        entry["gl_enums"] = {n: GL_ENUMS[n] for n in dict.fromkeys(names)}
        out.append(entry)
    return out


# ------------------------------------------------ the shader's border emulation

BORDER_FUNCTION = """
// GL_CLAMP_TO_BORDER under nearest filters, which OpenGL ES 3.0 and WebGL 2 lack
// (export/textures.py): the texture wraps with GL_CLAMP_TO_EDGE, and where a
// bordered coordinate is outside [0, 1) (where a nearest lookup reads the
// border: floor(u * size) outside [0, size - 1]) the border color is the texel.
vec4 border_texel(vec4 texel, vec4 tc, bool projective, bvec2 bordered, vec4 border) {
    vec2 c = projective ? tc.xy / tc.w : tc.xy;
    bool s = bordered.x && (c.x < 0.0 || c.x >= 1.0);
    bool t = bordered.y && (c.y < 0.0 || c.y >= 1.0);
    return s || t ? border : texel;
}
"""

_SAMPLE = re.compile(
    r"^(\s*)texel\[(\d+)\] = (sample_unit\(u_texture\2, (v_texcoord\2), (true|false), .*\));$",
    re.M,
)
_SAMPLER = re.compile(r"^uniform sampler2D u_texture(\d+);$", re.M)


def emulate_border(fragment: str, units: tuple[int, ...]) -> str:
    """``fragment`` (an exported stage) with :data:`BORDER_FUNCTION` applied to the
    lookups of ``units``: their uniforms declared after their samplers."""
    if not units:
        return fragment
    found = set()

    def lookup(m: re.Match[str]) -> str:
        unit = int(m.group(2))
        if unit not in units:
            return m.group(0)
        found.add(unit)
        return (
            f"{m.group(1)}texel[{unit}] = border_texel({m.group(3)}, {m.group(4)}, "
            f"{m.group(5)}, u_border_wrap{unit}, u_border_color{unit});"
        )

    text = _SAMPLE.sub(lookup, fragment)
    samplers = list(_SAMPLER.finditer(text))
    if found != set(units) or not samplers:
        raise ValueError(f"no 2D lookup of units {sorted(set(units) - found)} to emulate")
    decls = "".join(
        f"uniform vec4 u_border_color{u};  // GL_TEXTURE_BORDER_COLOR of unit {u}\n"
        f"uniform bvec2 u_border_wrap{u};  // s, t wrap with GL_CLAMP_TO_BORDER\n"
        for u in sorted(units)
    )
    end = samplers[-1].end()
    return text[: end + 1] + decls + BORDER_FUNCTION + text[end + 1 :]


__all__ = [
    "CUBE_FACES",
    "GL_ENUMS",
    "border_emulated",
    "emulate_border",
    "entries",
    "images",
    "png",
]
