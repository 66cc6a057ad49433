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


@cache
def source(name: str) -> str:
    return (shader_dir() / name).read_text(encoding="utf-8")


def assemble(key: ShaderKey) -> tuple[str, str]:
    """The (vertex, fragment) source of the program for ``key``."""
    common = (
        GLSL_VERSION
        + key.defines()
        + attribute_defines()
        + "#line 1 1\n"
        + source("blocks.glsl")
        + "#line 1 2\n"
        + source("lighting.glsl")
    )
    varyings = "#line 1 5\n" + source("varyings.glsl")
    vertex = common + "#define VARYING_IO out\n" + varyings + "#line 1 3\n" + source("vertex.glsl")
    fragment = (
        common + "#define VARYING_IO in\n" + varyings + "#line 1 4\n" + source("fragment.glsl")
    )
    return vertex, fragment


SOURCE_NUMBERS = {
    1: "blocks.glsl",
    2: "lighting.glsl",
    3: "vertex.glsl",
    4: "fragment.glsl",
    5: "varyings.glsl",
    6: "screen_vertex.glsl",
    7: "post_fragment.glsl",
    8: "resolve_fragment.glsl",
}
"""The #line source numbers in assembled shaders, for compiler messages."""
