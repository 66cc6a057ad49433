"""The OpenGL enum names of the scene format's choices, defined once for the two
places that speak GL's own vocabulary: the legacy calls the export prints
(``export/legacy_calls.py``) and Mesa's pipeline the references drive
(``verify/legacy.py``). The renderer itself never needs them: it compiles the
choices into its programs (``encoding.py``)."""

from __future__ import annotations

from ..encoding import MAX_TEXTURE_UNITS
from . import scene, texturing

FOG_MODES = {"linear": "GL_LINEAR", "exp": "GL_EXP", "exp2": "GL_EXP2"}
"""glFogi(GL_FOG_MODE)."""

COLOR_MATERIAL_MODES = {
    "emission": "GL_EMISSION",
    "ambient": "GL_AMBIENT",
    "diffuse": "GL_DIFFUSE",
    "specular": "GL_SPECULAR",
    "ambient_and_diffuse": "GL_AMBIENT_AND_DIFFUSE",
}
"""glColorMaterial's mode."""

TEXTURE_ENV_MODES = {
    "modulate": "GL_MODULATE",
    "replace": "GL_REPLACE",
    "decal": "GL_DECAL",
    "blend": "GL_BLEND",
    "add": "GL_ADD",
    "combine": "GL_COMBINE",
}
"""glTexEnvi(GL_TEXTURE_ENV_MODE)."""

TEXTURE_WRAP_MODES = {
    "repeat": "GL_REPEAT",
    "clamp_to_edge": "GL_CLAMP_TO_EDGE",
    "mirrored_repeat": "GL_MIRRORED_REPEAT",
    "clamp": "GL_CLAMP",
    "clamp_to_border": "GL_CLAMP_TO_BORDER",
}
"""glTexParameteri(GL_TEXTURE_WRAP_S / _T / _R); GL_CLAMP is the compatibility
profile's own (section 3.8.7), which a core profile has not."""

TEXTURE_FILTERS = {
    "nearest": ("GL_NEAREST", "GL_NEAREST"),
    "linear": ("GL_LINEAR", "GL_LINEAR"),
    "mipmap": ("GL_LINEAR_MIPMAP_LINEAR", "GL_LINEAR"),
}
"""(GL_TEXTURE_MIN_FILTER, GL_TEXTURE_MAG_FILTER) of each filter."""

MIN_FILTERS = {name: f"GL_{name.upper()}" for name in texturing.MIN_FILTERS}
"""glTexParameteri(GL_TEXTURE_MIN_FILTER) (section 3.8.8)."""

MAG_FILTERS = {name: f"GL_{name.upper()}" for name in texturing.MAG_FILTERS}
"""glTexParameteri(GL_TEXTURE_MAG_FILTER) (section 3.8.9)."""

TEXTURE_TARGETS = {"2d": "GL_TEXTURE_2D", "cube": "GL_TEXTURE_CUBE_MAP"}
"""glBindTexture's and glEnable's target of ``Texture.target``."""

CUBE_FACES = {
    "+x": "GL_TEXTURE_CUBE_MAP_POSITIVE_X",
    "-x": "GL_TEXTURE_CUBE_MAP_NEGATIVE_X",
    "+y": "GL_TEXTURE_CUBE_MAP_POSITIVE_Y",
    "-y": "GL_TEXTURE_CUBE_MAP_NEGATIVE_Y",
    "+z": "GL_TEXTURE_CUBE_MAP_POSITIVE_Z",
    "-z": "GL_TEXTURE_CUBE_MAP_NEGATIVE_Z",
}
"""glTexImage2D's target for each of ``Texture.cube``'s faces (texturing.CUBE_FACES
order)."""

INTERNAL_FORMATS = {
    "rgb": "GL_RGB8",
    "rgba": "GL_RGBA8",
    "luminance": "GL_LUMINANCE8",
    "luminance_alpha": "GL_LUMINANCE8_ALPHA8",
    "intensity": "GL_INTENSITY8",
    "alpha": "GL_ALPHA8",
}
"""glTexImage2D's internal format of each base internal format (table 3.16: the
sized format of 8 bits a component)."""

COMBINE_FUNCS = {name: f"GL_{name.upper()}" for name in texturing.COMBINE_RGB_FUNCS}
"""glTexEnvi(GL_COMBINE_RGB / GL_COMBINE_ALPHA) (tables 3.24 and 3.25)."""

COMBINE_SOURCES = {
    "texture": "GL_TEXTURE",
    **{f"texture{i}": f"GL_TEXTURE{i}" for i in range(MAX_TEXTURE_UNITS)},
    "constant": "GL_CONSTANT",
    "primary_color": "GL_PRIMARY_COLOR",
    "previous": "GL_PREVIOUS",
}
"""glTexEnvi(GL_SRCn_RGB / GL_SRCn_ALPHA) (section 3.8.13; GL_TEXTUREi is
ARB_texture_env_crossbar's)."""

COMBINE_OPERANDS = {name: f"GL_{name.upper()}" for name in texturing.RGB_OPERANDS}
"""glTexEnvi(GL_OPERANDn_RGB / GL_OPERANDn_ALPHA) (tables 3.26 and 3.27)."""

TEXGEN_MODES = {name: f"GL_{name.upper()}" for name in texturing.TEXGEN_MODES if name != "none"}
"""glTexGeni(GL_TEXTURE_GEN_MODE) (section 2.11.4); "none" is GL_TEXTURE_GEN_x off."""

TEXGEN_COORDS = {"s": "GL_S", "t": "GL_T", "r": "GL_R", "q": "GL_Q"}
"""glTexGen's coordinate and, with GL_TEXTURE_GEN_ prefixed, its enable."""

# Per-fragment operations (OpenGL 2.1 chapter 4)

COMPARE_FUNCS = {name: f"GL_{name.upper()}" for name in scene.COMPARE_FUNCS}
"""glAlphaFunc's and glDepthFunc's functions (sections 4.1.4, 4.1.5)."""

BLEND_FACTORS = {name: f"GL_{name.upper()}" for name in scene.BLEND_FACTORS}
"""glBlendFuncSeparate's factors (section 4.1.8, table 4.2)."""

BLEND_EQUATIONS = {
    "add": "GL_FUNC_ADD",
    "subtract": "GL_FUNC_SUBTRACT",
    "reverse_subtract": "GL_FUNC_REVERSE_SUBTRACT",
    "min": "GL_MIN",
    "max": "GL_MAX",
}
"""glBlendEquationSeparate's modes (section 4.1.8, table 4.1)."""

# Primitives and their rasterization (OpenGL 2.1 sections 2.6.1, 3.3-3.5)

DRAW_MODES = {
    "triangles": "GL_TRIANGLES",
    "points": "GL_POINTS",
    "lines": "GL_LINES",
    "line_strip": "GL_LINE_STRIP",
    "line_loop": "GL_LINE_LOOP",
}
"""glDrawElements' modes (section 2.6.1)."""

POLYGON_MODES = {"fill": "GL_FILL", "line": "GL_LINE", "point": "GL_POINT"}
"""glPolygonMode's modes (section 3.5.4)."""

POLYGON_OFFSET_ENABLES = {
    "fill": "GL_POLYGON_OFFSET_FILL",
    "line": "GL_POLYGON_OFFSET_LINE",
    "point": "GL_POLYGON_OFFSET_POINT",
}
"""The enable of glPolygonOffset for the polygons of each mode (section 3.5.5)."""
