"""The code is formatted and linted with ruff (pyproject.toml's settings), and the
GLSL of the lighting programs keeps the rule shaders/lighting.glsl states for the
preprocessor."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
RUFF = shutil.which("ruff") or str(Path(sys.executable).parent / "ruff")


@pytest.mark.skipif(not Path(RUFF).exists(), reason="ruff is not installed")
@pytest.mark.parametrize("args", [["check", "."], ["format", "--check", "."]])
def test_ruff(args):
    res = subprocess.run([RUFF, *args], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


LIGHTING_PROGRAM_FILES = (
    "blocks.glsl",
    "lighting.glsl",
    "varyings.glsl",
    "vertex.glsl",
    "fragment.glsl",
)
"""The files of the lighting programs (shading/shaders.py assembles them)."""

ALLOWED_CONDITIONS = {
    "#ifdef TEXTURE",  # the uv attribute and varying, the sampler
    "#ifdef VERTEX_COLOR",  # the color attribute and varying
    "#ifdef CLIP_DISTANCE_VARYING",  # emulated clip distances' varying (GLSL ES 3.00)
    "#ifdef EDGE_FLAGS",  # the edge-flag attributes and varyings (polygons as outlines)
    "#ifdef UBER",  # the uber-shader's switch uniforms
    # output.instance: the second fragment output and its uniform, declared and
    # written only where the scene asks (a fragment output cannot be a folded if)
    "#ifdef INSTANCE_OUTPUT",
    "#ifdef NORMAL_OUTPUT",  # output.normal: its fragment output, varying and uniform
    "#ifdef EXTRA_OUTPUTS",  # either: the color's output given location 0
    "#if SHADING == SHADING_FLAT",  # which stage lights, and its varyings
    "#if SHADING == SHADING_PHONG",
}


def _conditionals(name: str) -> list[str]:
    text = (ROOT / "shaders" / name).read_text()
    return [
        " ".join(line.split())
        for line in text.splitlines()
        if re.match(r"\s*#\s*(if|ifdef|ifndef|elif)\b", line)
    ]


def test_lighting_equations_have_no_preprocessor_conditional():
    assert _conditionals("lighting.glsl") == []


@pytest.mark.parametrize("name", LIGHTING_PROGRAM_FILES)
def test_preprocessor_only_decides_declarations_and_the_lit_stage(name):
    assert set(_conditionals(name)) <= ALLOWED_CONDITIONS
