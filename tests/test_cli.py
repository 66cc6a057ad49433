"""The command line: files on disk, exit codes, one-line errors, nothing lost."""

from __future__ import annotations

import ctypes.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.cli import main

ROOT = Path(__file__).resolve().parent.parent
DEMO = ROOT / "scenes" / "gold_sphere.toml"


def run_cli(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, **(env or {})},
    )


def test_render_demo_writes_png(tmp_path):
    out = tmp_path / "gold.png"
    assert main(["render", str(DEMO), "-o", str(out), "--size", "96x64"]) == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (64, 96, 4)
    r, g, b, a = img[20, 48]
    assert r > g > b and a == 255  # gold above the highlight
    assert tuple(img[0, 0]) == (26, 26, 38, 255)  # background 0.1, 0.1, 0.15


def test_render_depth_and_float(tmp_path):
    out, depth, flt = tmp_path / "o.png", tmp_path / "d.npy", tmp_path / "f.npy"
    args = ["render", str(DEMO), "-o", str(out), "--size", "40x30"]
    assert main([*args, "--depth", str(depth), "--float", str(flt)]) == 0
    d, f = np.load(depth), np.load(flt)
    assert d.shape == (30, 40) and d.dtype == np.float32
    assert f.shape == (30, 40, 4) and f.dtype == np.float32
    assert d[0, 0] == 1.0 and 0.0 < d[15, 20] < 1.0
    png = np.asarray(Image.open(out)).astype(int)
    assert np.abs(np.floor(f * 255 + 0.5) - png).max() <= 1


def test_shading_override_changes_the_picture(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["render", str(DEMO), "-o", str(a), "--size", "64x64", "--shading", "flat"]) == 0
    assert main(["render", str(DEMO), "-o", str(b), "--size", "64x64", "--shading", "phong"]) == 0
    assert not np.array_equal(np.asarray(Image.open(a)), np.asarray(Image.open(b)))


def test_bad_scene_exits_2_with_one_line_and_keeps_existing_output(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text("[[lights]]\nspot_cutoff = 95.0\n")
    out = tmp_path / "out.png"
    out.write_bytes(b"precious")
    res = run_cli("render", str(scene), "-o", str(out))
    assert res.returncode == 2
    assert res.stderr.strip() == (
        f"glsl-fixedfunc: error: {scene}: lights[0].spot_cutoff: "
        "expected a number in [0, 90] or 180, got 95.0"
    )
    assert "Traceback" not in res.stderr
    assert out.read_bytes() == b"precious"


def test_debug_shows_traceback(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text("format = 2\n")
    res = run_cli("--debug", "render", str(scene), "-o", str(tmp_path / "x.png"))
    assert res.returncode == 2 and "Traceback" in res.stderr


def test_missing_scene_file(tmp_path):
    res = run_cli("render", str(tmp_path / "nope.toml"), "-o", str(tmp_path / "x.png"))
    assert res.returncode == 2
    assert "nope.toml: cannot read the scene file" in res.stderr
    assert not (tmp_path / "x.png").exists()


def test_unwritable_output_fails_before_rendering(tmp_path):
    res = run_cli("render", str(DEMO), "-o", str(tmp_path / "no" / "such" / "dir.png"))
    assert res.returncode == 2
    assert res.stderr.strip() == (
        f"glsl-fixedfunc: error: {tmp_path}/no/such/dir.png: "
        f"the folder {tmp_path}/no/such does not exist"
    )


def test_output_is_replaced_atomically(tmp_path):
    out = tmp_path / "o.png"
    out.write_bytes(b"old")
    assert main(["render", str(DEMO), "-o", str(out), "--size", "16x16"]) == 0
    assert Image.open(out).size == (16, 16)
    assert [p.name for p in tmp_path.iterdir()] == ["o.png"]  # no temporary left behind


def test_bad_size_option():
    res = run_cli("render", str(DEMO), "-o", "x.png", "--size", "12by3")
    assert res.returncode == 2
    assert "argument --size: expected WIDTHxHEIGHT (e.g. 512x512), got '12by3'" in res.stderr


def test_size_beyond_the_context_maximum(tmp_path):
    res = run_cli("render", str(DEMO), "-o", str(tmp_path / "x.png"), "--size", "100000x10")
    assert res.returncode == 2
    assert "output.size: expected a width and height of at most 16384" in res.stderr
    assert not (tmp_path / "x.png").exists()


def test_info_prints_backend_renderer_version():
    res = run_cli("info")
    assert res.returncode == 0
    lines = res.stdout.splitlines()
    assert lines[0] == "backend: egl"
    assert lines[1].startswith("GL_RENDERER: ") and lines[2].startswith("GL_VERSION: ")


def test_egl_failure_names_the_error_and_the_packages():
    res = run_cli("info", env={"__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent.json"})
    assert res.returncode == 3
    assert "cannot create an EGL context" in res.stderr
    assert "EGL_" in res.stderr and "0x30" not in res.stderr
    assert "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri" in res.stderr
    assert "Traceback" not in res.stderr


osmesa = pytest.mark.skipif(
    ctypes.util.find_library("OSMesa") is None, reason="libOSMesa is not installed"
)


@osmesa
def test_osmesa_backend_renders_the_same_image(tmp_path):
    a, b = tmp_path / "egl.png", tmp_path / "osmesa.png"
    res = run_cli("render", str(DEMO), "-o", str(a), "--size", "64x64")
    assert res.returncode == 0, res.stderr
    res = run_cli("render", str(DEMO), "-o", str(b), "--size", "64x64", "--backend", "osmesa")
    assert res.returncode == 0, res.stderr
    ia, ib = np.asarray(Image.open(a)).astype(int), np.asarray(Image.open(b)).astype(int)
    assert np.abs(ia - ib).max() <= 1


@osmesa
def test_osmesa_info():
    res = run_cli("info", "--backend", "osmesa")
    assert res.returncode == 0 and res.stdout.startswith("backend: osmesa\n")
