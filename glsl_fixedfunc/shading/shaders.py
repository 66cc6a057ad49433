"""Shader assembly: the GLSL sources of ``shaders/`` plus a variant's #defines.

Each stage is ``#version``, the key's defines, the uniform blocks, the one
lighting source and the stage's own main(). The sources ship inside the wheel
as ``glsl_fixedfunc/shaders``; in a source checkout they are read from the
top-level ``shaders/`` folder.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

from ..encoding import MAX_TEXTURE_UNITS
from .shader_key import ShaderKey

GLSL_VERSION = "#version 330 core\n"


@dataclass(frozen=True)
class Attribute:
    """One vertex attribute of ``shaders/vertex.glsl``: its name, the location
    the shader declares (``layout(location = NAME_LOCATION)``, emitted by
    :func:`attribute_defines`), its float count and the field of
    :class:`~glsl_fixedfunc.geometry.triangles.VertexArrays` it comes from."""

    name: str
    location: int
    components: int
    field: str

    @property
    def format(self) -> str:
        """moderngl's format string for it (``"3f"``)."""
        return f"{self.components}f"


ATTRIBUTES = (
    Attribute("in_position", 0, 3, "positions"),
    Attribute("in_normal", 1, 3, "normals"),
    Attribute("in_color", 2, 4, "colors"),
    Attribute("in_uv", 3, 2, "uv"),
    Attribute("in_edge_corner", 4, 3, "edge_corner"),
    Attribute("in_edge_flags", 5, 3, "edge_flags"),
    # texture coordinate sets 1 .. MAX_TEXTURE_UNITS - 1 (set 0 is in_uv)
    *(Attribute(f"in_uv{k}", 5 + k, 2, f"uv{k}") for k in range(1, MAX_TEXTURE_UNITS)),
)
"""Every vertex attribute a program may read, with its fixed location. A mesh's
buffer interleaves, as float32 and in this order, those it has."""


def attribute_defines() -> str:
    """The #defines that give vertex.glsl its attribute locations."""
    return "".join(f"#define {a.name.upper()}_LOCATION {a.location}\n" for a in ATTRIBUTES)


def shader_dir() -> Path:
    """Where the GLSL sources are: inside the installed package, else the checkout."""
    packaged = resources.files("glsl_fixedfunc") / "shaders"
    if packaged.is_dir():
        return Path(str(packaged))
    return Path(__file__).resolve().parents[2] / "shaders"


SOURCE_FILES = (
    "blocks.glsl",
    "lighting.glsl",
    "vertex.glsl",
    "fragment.glsl",
    "varyings.glsl",
    "screen_vertex.glsl",
    "post_fragment.glsl",
    "resolve_fragment.glsl",
    "texturing.glsl",
)
"""The GLSL files of ``shaders/`` that go into programs; a file's ``#line`` source
string number (GLSL 3.30 section 3.3) is its place here, from 1."""

SOURCE_NUMBERS = {i: name for i, name in enumerate(SOURCE_FILES, start=1)}
"""The ``#line`` source numbers in assembled shaders, for compiler messages."""


@cache
def source(name: str) -> str:
    """The text of ``shaders/NAME``."""
    return (shader_dir() / name).read_text(encoding="utf-8")


def numbered(name: str) -> str:
    """``shaders/NAME`` after the ``#line 1 N`` that makes compiler messages count
    its lines from 1 under its source number N (:data:`SOURCE_FILES`)."""
    return f"#line 1 {SOURCE_FILES.index(name) + 1}\n" + source(name)


CLIP_DISTANCE_DEFINES = {
    False: "#define CLIP_EMULATED false\n#define CLIP_DISTANCE(i) gl_ClipDistance[i]\n",
    True: "#define CLIP_EMULATED true\n#define CLIP_DISTANCE_VARYING 1\n"
    "#define CLIP_DISTANCE(i) v_clip_distance[i]\n",
}
"""Where the user clip planes' distances go: GLSL 3.30's ``gl_ClipDistance``, which
the rasterizer clips by (GL_CLIP_DISTANCEi enabled), or, emulated for a dialect
that has none (GLSL ES 3.00), a varying tested per fragment (``discard`` where
the interpolated distance is < 0)."""


def assemble(key: ShaderKey, emulate_clip_distance: bool = False) -> tuple[str, str]:
    """The (vertex, fragment) source of the program for ``key``;
    ``emulate_clip_distance``: the user clip planes as a varying and a per-fragment
    test instead of ``gl_ClipDistance`` (:data:`CLIP_DISTANCE_DEFINES`)."""
    common = (
        GLSL_VERSION
        + key.defines()
        + CLIP_DISTANCE_DEFINES[emulate_clip_distance]
        + attribute_defines()
        + numbered("blocks.glsl")
        + numbered("lighting.glsl")
    )
    varyings = numbered("varyings.glsl")
    vertex = common + "#define VARYING_IO out\n" + varyings + numbered("vertex.glsl")
    fragment = common + "#define VARYING_IO in\n" + varyings
    if key.textures:
        fragment += numbered("texturing.glsl")
    fragment += numbered("fragment.glsl")
    return vertex, fragment
