"""The OpenGL enum names of the scene format's choices, defined once for the two
places that speak GL's own vocabulary: the legacy calls the export prints
(``export/legacy_calls.py``) and Mesa's pipeline the references drive
(``verify/legacy.py``). The renderer itself never needs them: it compiles the
choices into its programs (``encoding.py``)."""

from __future__ import annotations

from . import scene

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
}
"""glTexEnvi(GL_TEXTURE_ENV_MODE)."""

TEXTURE_WRAP_MODES = {
    "repeat": "GL_REPEAT",
    "clamp_to_edge": "GL_CLAMP_TO_EDGE",
    "mirrored_repeat": "GL_MIRRORED_REPEAT",
}
"""glTexParameteri(GL_TEXTURE_WRAP_S / _T)."""

TEXTURE_FILTERS = {
    "nearest": ("GL_NEAREST", "GL_NEAREST"),
    "linear": ("GL_LINEAR", "GL_LINEAR"),
    "mipmap": ("GL_LINEAR_MIPMAP_LINEAR", "GL_LINEAR"),
}
"""(GL_TEXTURE_MIN_FILTER, GL_TEXTURE_MAG_FILTER) of each filter."""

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
