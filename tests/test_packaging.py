"""The wheel carries the GLSL sources, and the installed package finds them there."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# the wheel is built without build isolation (no network): the backend must be here
pytest.importorskip(
    "hatchling", reason="the build backend hatchling is not installed (pip install hatchling)"
)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(out), str(ROOT)],
        check=True,
        capture_output=True,
    )  # fmt: skip
    (whl,) = out.glob("glsl_fixedfunc-*.whl")
    return whl


def test_wheel_contains_the_shaders(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for shader in sorted(p.name for p in (ROOT / "shaders").glob("*.glsl")):
        assert f"glsl_fixedfunc/shaders/{shader}" in names
    assert "glsl_fixedfunc/render/renderer.py" in names
    assert "glsl_fixedfunc/data/error_curves.json" in names
    entry = [n for n in names if n.endswith("entry_points.txt")]
    text = zipfile.ZipFile(wheel).read(entry[0]).decode()
    assert "glsl-fixedfunc = glsl_fixedfunc.cli:main" in text


def test_installed_wheel_reads_shaders_from_inside_the_package(wheel, tmp_path):
    target = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(target)
    code = (
        "import glsl_fixedfunc.shading.shaders as s, pathlib; d = s.shader_dir(); "
        "print(d); assert (d / 'lighting.glsl').is_file()"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env={"PYTHONPATH": str(target)},
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert str(target / "glsl_fixedfunc" / "shaders") in res.stdout
