"""Bad input through the CLI and the API: one clear message naming the file, the
key path, what was expected and what was found; exit status 2; a typed
exception from the API; nothing on disk harmed."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from glsl_fixedfunc import FixedFuncError, MeshError, SceneError
from glsl_fixedfunc.model.loader import load_scene

ROOT = Path(__file__).resolve().parent.parent

CASES = {
    "nan-vertex": (
        {"nan.obj": "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"},
        '[[objects]]\nmesh = "nan.obj"\n',
        "objects[0].mesh: expected finite vertex coordinates, got '{dir}/nan.obj' "
        "(vertex 1 is NaN or infinite)",
    ),
    "inf-vertex": (
        {"inf.obj": "v 0 0 0\nv 1 0 inf\nv 0 1 0\nf 1 2 3\n"},
        '[[objects]]\nmesh = "inf.obj"\n',
        "objects[0].mesh: expected finite vertex coordinates, got '{dir}/inf.obj' "
        "(vertex 1 is NaN or infinite)",
    ),
    "no-triangles": (
        {"empty.obj": "# no vertices\n"},
        '[[objects]]\nmesh = "empty.obj"\n',
        "objects[0].mesh: expected a mesh with at least one triangle, line or point, "
        "got '{dir}/empty.obj'",
    ),
    "not-a-ply": (
        {"bad.ply": "v 0 0 0\n"},
        '[[objects]]\nmesh = "bad.ply"\n',
        "objects[0].mesh: expected a mesh file trimesh can read, got '{dir}/bad.ply' "
        "(ValueError: Not a ply file!)",
    ),
    "mesh-is-a-folder": (
        {"folder.obj/keep": ""},
        '[[objects]]\nmesh = "folder.obj"\n',
        "objects[0].mesh: expected a readable mesh file, got 'folder.obj' "
        "({dir}/folder.obj: not a regular file)",
    ),
    "size-zero": (
        {},
        "[output]\nsize = [0, 10]\n",
        "output.size[0]: expected an integer >= 1, got 0",
    ),
    "nan-in-toml": (
        {},
        "[[lights]]\nposition = [0.0, nan, 1.0, 0.0]\n",
        "lights[0].position[1]: expected a finite number, got nan",
    ),
    "inf-in-toml": (
        {},
        "[camera]\nfovy = inf\n",
        "camera.fovy: expected a finite number, got inf",
    ),
}


def _write(tmp_path: Path, files: dict[str, str], scene: str) -> Path:
    for name, text in files.items():
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    path = tmp_path / "scene.toml"
    path.write_text(scene)
    return path


@pytest.mark.parametrize("case", sorted(CASES))
def test_cli_bad_input(tmp_path, case):
    files, scene, message = CASES[case]
    path = _write(tmp_path, files, scene)
    out = tmp_path / "out.png"
    out.write_bytes(b"keep me")
    res = subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", "render", str(path), "-o", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ},
    )
    assert res.returncode == 2, res.stderr
    want = f"glsl-fixedfunc: error: {path}: " + message.format(dir=tmp_path)
    assert res.stderr.strip() == want
    assert out.read_bytes() == b"keep me"


@pytest.mark.parametrize("case", sorted(CASES))
def test_api_bad_input_raises_typed_errors(tmp_path, case, renderer):
    files, scene, message = CASES[case]
    path = _write(tmp_path, files, scene)
    with pytest.raises(SceneError) as info:
        renderer.render(load_scene(path))
    assert isinstance(info.value, FixedFuncError)
    if "mesh" in scene and "folder" not in case:
        assert isinstance(info.value, MeshError)
    assert str(info.value) == f"{path}: " + message.format(dir=tmp_path)


def test_unwritable_output_from_the_api(tmp_path, renderer):
    from glsl_fixedfunc.errors import OutputError

    image = renderer.render(load_scene(ROOT / "scenes" / "gold_sphere.toml").with_size(8, 8))
    with pytest.raises(OutputError, match="does not exist"):
        image.save(tmp_path / "missing" / "x.png")
    with pytest.raises(OutputError, match="expected a file path, got a directory"):
        image.save(tmp_path)


def test_report_folder_errors(tmp_path):
    from glsl_fixedfunc.errors import OutputError
    from glsl_fixedfunc.output.files import make_folder

    assert make_folder(tmp_path / "a" / "b").is_dir()  # parents made
    blocker = tmp_path / "file"
    blocker.write_text("keep")
    with pytest.raises(OutputError, match="expected a folder, got a file"):
        make_folder(blocker)
    res = subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", "bench", "--quick", "--out", str(blocker)],
        capture_output=True, text=True, cwd=ROOT,
    )  # fmt: skip
    assert res.returncode == 2
    assert res.stderr.strip() == f"glsl-fixedfunc: error: {blocker}: expected a folder, got a file"
    assert blocker.read_text() == "keep"
