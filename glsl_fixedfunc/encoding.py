"""Every limit and encoding the Python side and the GLSL share, defined once.

The numbers here size the std140 blocks (:mod:`glsl_fixedfunc.shading.std140`), index
the uniforms the CPU packs (:mod:`glsl_fixedfunc.shading.uniforms`) and select the
shader variants (:mod:`glsl_fixedfunc.shading.shader_key`); :func:`glsl_defines` emits
the same numbers into every assembled shader as ``#define`` lines, so
``shaders/*.glsl`` never spells one of them out.

The light predicates exist twice by necessity, once over the scene model (the
state key is built from it) and once over the packed uniforms (the
uber-shader decides at run time); both are written here, next to the
encoding that ties them together: a light that is not a spotlight has the
cutoff 180 degrees (OpenGL 2.1 table 2.10) and is packed with the cosine
:data:`NO_SPOT_COS`; an unattenuated light has the factors
:data:`UNATTENUATED` (1, 0, 0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

MAX_LIGHTS = 8
"""GL_MAX_LIGHTS as every OpenGL implementation of this model reports it."""

MAX_CLIP_PLANES = 6
"""The user clip planes a scene may have, GL_CLIP_PLANE0 .. 5 (OpenGL 2.1 section
2.12), gl_ClipDistance[0 .. 5] in the programs: the GL_MAX_CLIP_PLANES every
OpenGL 2.1 implementation has (its minimum, section 6.2), so that a scene's
legacy calls run on any of them. Mesa's llvmpipe has 8 (GL_MAX_CLIP_PLANES and
GL_MAX_CLIP_DISTANCES); the block layout and the shaders follow this number."""

MAX_TEXTURE_UNITS = 8
"""The texture units an object may use, GL_TEXTURE0 .. 7: GL_MAX_TEXTURE_UNITS as
Mesa's fixed-function pipeline reports it on llvmpipe (OpenGL 2.1 section
3.8.13 applies them in unit order). The uniform block of the units
(blocks.glsl's TextureUnits) and the shaders follow this number."""

TEXTURE_COORDS = 4
"""A texture coordinate's components s, t, r and q (section 2.11.4: one texgen
mode and plane each)."""

FACES = ("front", "back")
"""The faces a material is given for (glMaterial's GL_FRONT and GL_BACK), by index."""

PRODUCTS = len(FACES) * MAX_LIGHTS
"""The light-material products per kind: one per face and light."""

SHADING_IDS = {"flat": 0, "gouraud": 1, "phong": 2}
NORMALIZE_IDS = {"none": 0, "normalize": 1, "rescale": 2}
FOG_IDS = {"none": 0, "linear": 1, "exp": 2, "exp2": 3}
TEXENV_IDS = {"none": 0, "modulate": 1, "replace": 2, "decal": 3, "blend": 4, "add": 5}
"""GL_TEXTURE_ENV_MODE as the shaders number it; "none": no texture."""
COMBINE_IDS = {
    "replace": 0,
    "modulate": 1,
    "add": 2,
    "add_signed": 3,
    "interpolate": 4,
    "subtract": 5,
    "dot3_rgb": 6,
    "dot3_rgba": 7,
}
"""GL_COMBINE_RGB and GL_COMBINE_ALPHA's functions (OpenGL 2.1 section 3.8.13,
tables 3.24 and 3.25) as the shaders number them."""
SOURCE_IDS = {
    **{f"texture{i}": i for i in range(MAX_TEXTURE_UNITS)},
    "constant": MAX_TEXTURE_UNITS,
    "primary_color": MAX_TEXTURE_UNITS + 1,
    "previous": MAX_TEXTURE_UNITS + 2,
}
"""A combiner argument's source (GL_SOURCEn_RGB / _ALPHA): the texel of unit i
(GL_TEXTUREi, ARB_texture_env_crossbar; GL_TEXTURE is the unit's own, resolved
to its number before it is encoded), GL_CONSTANT, GL_PRIMARY_COLOR, GL_PREVIOUS."""
OPERAND_IDS = {
    "src_color": 0,
    "one_minus_src_color": 1,
    "src_alpha": 2,
    "one_minus_src_alpha": 3,
}
"""GL_OPERANDn_RGB / _ALPHA (table 3.26 and 3.27) as the shaders number them."""
TEXGEN_IDS = {
    "none": 0,
    "object_linear": 1,
    "eye_linear": 2,
    "sphere_map": 3,
    "normal_map": 4,
    "reflection_map": 5,
}
"""glTexGen's GL_TEXTURE_GEN_MODE per coordinate (section 2.11.4); "none": the
coordinate is not generated (GL_TEXTURE_GEN_S .. Q off)."""
COMPARE_IDS = {
    "never": 0,
    "less": 1,
    "equal": 2,
    "lequal": 3,
    "greater": 4,
    "notequal": 5,
    "gequal": 6,
    "always": 7,
}
"""glAlphaFunc's functions as the shaders number them (GL's own order: GL_NEVER + id);
"always" leaves the alpha test out (section 4.1.4)."""
NORMALIZE_RUNTIME = len(NORMALIZE_IDS)
"""The uber-shader's normalize mode: read from the uniform ``u_normalize``."""
FOG_RUNTIME = len(FOG_IDS)
"""The uber-shader's fog mode: read from the uniform ``u_fog_mode``."""

FEATURE_BITS = {"local_viewer": 1, "separate_specular": 2, "two_side": 4, "lighting": 8}
"""The uber-shader's ``u_features`` bits."""
COLOR_MATERIAL_BITS = {"emission": 1, "ambient": 2, "diffuse": 4, "specular": 8}
"""The uber-shader's ``u_color_material`` bits: the material properties that track
the current color per vertex."""

NO_SPOT_CUTOFF = 180.0
"""GL_SPOT_CUTOFF of a light that is not a spotlight (the only value above 90)."""
NO_SPOT_COS = -1.0
"""The packed cosine of a light that is not a spotlight: cos(180 degrees)."""
UNATTENUATED = (1.0, 0.0, 0.0)
"""The constant, linear and quadratic attenuation that leave a light unattenuated."""


# Points and lines (OpenGL 2.1 sections 3.3 and 3.4): the sizes drawn exactly.

SUBPIXEL_STEPS = 256
"""Steps per pixel to which the rasterizer snaps window x and y (llvmpipe's 8
fractional bits), the grid on which a point's square is placed."""
MAX_LINE_WIDTH = 255.0
"""The widest line drawn: the top of GL_ALIASED_LINE_WIDTH_RANGE and
GL_SMOOTH_LINE_WIDTH_RANGE as Mesa's llvmpipe reports them."""
MAX_POINT_SIZE = 254.0
"""The largest point drawn. Mesa's GL_POINT_SIZE_RANGE ends at 255; a point is
drawn as a sprite one pixel larger than its square (the square kept by the
fragment stage), so one pixel is kept in hand."""


def drawn_point_size(size: float) -> int:
    """The side in pixels of the square a point of glPointSize ``size`` covers.

    OpenGL 2.1 section 3.3.1 rounds the size of a point that is not antialiased to
    an integer, at least 1. Mesa (llvmpipe, ``lp_setup_point.c``) rounds the
    float32 size to 1/256 pixel (to nearest, ties to even) and then to a whole
    pixel with halves rounded down: 1.5 draws 1 pixel, 2.5 draws 2, 2.502 draws 3
    (measured against Mesa's fixed-function pipeline, tests/test_lines_points.py)."""
    import numpy as np  # here: the package's import does not import numpy

    fixed = int(round(float(np.float32(size)) * SUBPIXEL_STEPS))  # round(): ties to even
    return max(1, (fixed + SUBPIXEL_STEPS // 2 - 1) // SUBPIXEL_STEPS)


def product_index(face: int, light: int) -> int:
    """Where the products of ``light`` with material ``face`` stand in the Products block."""
    return face * MAX_LIGHTS + light


def is_spot(spot_cutoff: float) -> bool:
    """A cutoff other than 180 degrees makes a spotlight (OpenGL 2.1 section 2.14.1)."""
    return spot_cutoff != NO_SPOT_CUTOFF


def spot_cos(spot_cutoff: float) -> float:
    """The cosine packed for a light's cutoff; :data:`NO_SPOT_COS` for no spotlight."""
    return math.cos(math.radians(spot_cutoff)) if is_spot(spot_cutoff) else NO_SPOT_COS


def is_attenuated(position_w: float, factors: Sequence[float]) -> bool:
    """Distance attenuation changes anything only for a positional light (w != 0)
    whose factors differ from :data:`UNATTENUATED`."""
    return position_w != 0.0 and tuple(factors) != UNATTENUATED


def _vec3(v: Sequence[float]) -> str:
    return "vec3(" + ", ".join(repr(float(x)) for x in v) + ")"


def glsl_defines(max_lights: int = MAX_LIGHTS) -> str:
    """The ``#define`` lines of this module's limits, ids and light predicates
    (over a ``LightSource`` of blocks.glsl), for every assembled shader.
    ``max_lights`` is there for the test that the layout follows the limit."""
    lines = [
        f"#define MAX_LIGHTS {max_lights}",
        f"#define PRODUCTS {len(FACES) * max_lights}",
        f"#define MAX_CLIP_PLANES {MAX_CLIP_PLANES}",
        f"#define MAX_TEXTURE_UNITS {MAX_TEXTURE_UNITS}",
        f"#define TEXTURE_COORDS {TEXTURE_COORDS}",
        "#define PRODUCT_INDEX(face, light) ((face) * MAX_LIGHTS + (light))",
    ]
    lines += [f"#define FACE_{name.upper()} {i}" for i, name in enumerate(FACES)]
    for prefix, ids in (
        ("SHADING", SHADING_IDS),
        ("NORMALIZE", NORMALIZE_IDS),
        ("FOG", FOG_IDS),
        ("TEXENV", TEXENV_IDS),
        ("COMPARE", COMPARE_IDS),
        ("COMBINE", COMBINE_IDS),
        ("SOURCE", SOURCE_IDS),
        ("OPERAND", OPERAND_IDS),
        ("TEXGEN", TEXGEN_IDS),
    ):
        lines += [f"#define {prefix}_{name.upper()} {i}" for name, i in ids.items()]
    lines += [
        f"#define NORMALIZE_RUNTIME {NORMALIZE_RUNTIME}",
        f"#define FOG_RUNTIME {FOG_RUNTIME}",
        f"#define SUBPIXEL_STEPS {float(SUBPIXEL_STEPS)!r}",
    ]
    lines += [f"#define FEATURE_{name.upper()} {bit}" for name, bit in FEATURE_BITS.items()]
    lines += [f"#define CM_BIT_{name.upper()} {bit}" for name, bit in COLOR_MATERIAL_BITS.items()]
    lines += [
        f"#define NO_SPOT_COS {NO_SPOT_COS!r}",
        "#define LIGHT_POSITIONAL(L) ((L).position.w != 0.0)",
        "#define LIGHT_SPOT(L) ((L).spot_direction.w > NO_SPOT_COS)",
        "#define LIGHT_ATTENUATED(L) "
        f"(LIGHT_POSITIONAL(L) && (L).attenuation.xyz != {_vec3(UNATTENUATED)})",
    ]
    return "\n".join(lines) + "\n"
