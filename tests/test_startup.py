"""What the command line's start was made faster with keeps its meaning: the
projection matrices written out against pyrr's, the temporary output files
against tempfile.mkstemp's, the lazily imported numpy, the faster library
lookup, and the startup benchmark's report (its timings are the benchmark's,
never asserted here)."""

from __future__ import annotations

import os
import random
import stat
import sys

import numpy as np
import pyrr
import pytest

from glsl_fixedfunc.gl import egl
from glsl_fixedfunc.model import transforms
from glsl_fixedfunc.model.lazynp import np as lazy_np
from glsl_fixedfunc.output import files
from glsl_fixedfunc.tools.bench import startup


def test_perspective_and_ortho_are_pyrrs_bit_for_bit():
    rng = random.Random(27)
    for _ in range(3000):
        fovy, aspect = rng.uniform(0.5, 179.5), rng.uniform(0.05, 20.0)
        near = rng.uniform(1e-4, 10.0)
        far = near + rng.uniform(1e-4, 1e4)
        ours = transforms.perspective(fovy, aspect, near, far)
        theirs = pyrr.matrix44.create_perspective_projection(
            fovy, aspect, near, far, dtype=np.float64
        ).T
        assert ours.dtype == np.float64 and np.array_equal(ours, theirs)
        left, right, bottom, top, n, f = (rng.uniform(-50, 50) for _ in range(6))
        assert np.array_equal(
            transforms.ortho(left, right, bottom, top, n, f),
            pyrr.matrix44.create_orthogonal_projection(
                left, right, bottom, top, n, f, dtype=np.float64
            ).T,
        )
    # integers, as a scene file may give them
    assert np.array_equal(
        transforms.perspective(45, 2, 1, 10),
        pyrr.matrix44.create_perspective_projection(45, 2, 1, 10, dtype=np.float64).T,
    )


def test_rotate_still_is_pyrrs():
    ours = transforms.rotate(30.0, 1.0, 2.0, 3.0)
    axis = np.array([1.0, 2.0, 3.0]) / np.linalg.norm([1.0, 2.0, 3.0])
    assert np.array_equal(ours, pyrr.matrix44.create_from_axis_rotation(axis, np.radians(30.0)).T)


def test_temporary_files_are_new_private_and_named_like_mkstemps(tmp_path):
    made = set()
    for _ in range(50):
        fd, path = files._mkstemp(tmp_path, ".out.png.", ".tmp")
        os.close(fd)
        name = os.path.basename(path)
        assert os.path.isabs(path) and os.path.dirname(path) == str(tmp_path)
        assert name.startswith(".out.png.") and name.endswith(".tmp")
        assert len(name) == len(".out.png.") + 8 + len(".tmp")
        assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
        made.add(path)
    assert len(made) == 50


def test_a_temporary_file_never_reuses_an_existing_name(tmp_path, monkeypatch):
    taken = tmp_path / ".a.aaaaaaaa.tmp"
    taken.write_text("keep")
    draws = iter([b"\xaa" * 5, b"\xaa" * 5, b"\xbb" * 5])
    monkeypatch.setattr(files.os, "urandom", lambda n: next(draws))
    fd, path = files._mkstemp(tmp_path, ".a.", ".tmp")
    os.close(fd)
    assert os.path.basename(path) == ".a.bbbbbbbb.tmp"
    assert taken.read_text() == "keep"


def test_lazy_numpy_is_numpy():
    assert lazy_np.float32 is np.float32 and lazy_np.asarray([1, 2]).dtype == np.int64
    assert "numpy" in sys.modules
    with pytest.raises(AttributeError):
        lazy_np.no_such_function  # noqa: B018


def test_the_usual_library_names_load():
    assert egl.soname("EGL") == "libEGL.so.1"
    assert egl.soname("NoSuchLibraryAnywhere") == "libNoSuchLibraryAnywhere.so.1"  # unfound


def test_importtime_lists_the_programs_own_imports(tmp_path):
    rows = startup.importtime(
        [sys.executable, "-c", "import json, glsl_fixedfunc"], dict(os.environ), top=50
    )
    names = [r[0] for r in rows]
    assert "json" in names and "glsl_fixedfunc" in names
    assert "json.decoder" not in names  # imported by json, not by the program
    assert all(cum >= own >= 0 for _, own, cum in rows)
    assert [r[2] for r in rows] == sorted((r[2] for r in rows), reverse=True)


def test_the_startup_report_names_each_program_and_the_ratio():
    result = {
        "times": {
            "render": [0.4, 0.3, 0.5],
            "mesa": [0.2, 0.25, 0.3],
            "import": [0.05, 0.06, 0.07],
        },
        "load": ("1.00 1.00 1.00", "2.00 2.00 2.00"),
        "import": [("glsl_fixedfunc", 300, 40000)],
        "render": [("numpy", 1500, 90000)],
    }
    md = startup.markdown(result)
    assert "| render | 0.400 | 0.300 | 1.60x |" in md
    assert "| mesa | 0.250 | 0.200 | 1.00x |" in md
    assert "| numpy | 1.5 | 90.0 |" in md
    assert "1.00 1.00 1.00 before, 2.00 2.00 2.00 after" in md
    assert startup.GOLD_SPHERE.is_file()


def test_the_startup_benchmark_runs_every_program(tmp_path):
    path = startup.run(tmp_path, runs=1)
    text = path.read_text(encoding="utf-8")
    assert "minimal Mesa fixed-function program (reference)" in text
    assert "glsl-fixedfunc render gold_sphere.toml -o out.png" in text
    assert "`python -X importtime` of the render command" in text


@pytest.mark.parametrize("shape", [(1, 1, 4), (3, 5, 3), (64, 48, 4), (7, 1, 4), (1, 9, 3)])
def test_pngs_decode_to_the_same_pixels(tmp_path, shape):
    from PIL import Image

    rng = np.random.default_rng(sum(shape))
    a = rng.integers(0, 256, shape, dtype=np.uint8)
    a[: shape[0] // 2] = 7  # flat rows too
    path = tmp_path / "a.png"
    files.save_png(path, a)
    with Image.open(path) as im:
        im.load()  # Pillow checks every chunk's CRC
        assert im.format == "PNG" and im.mode == ("RGBA" if shape[2] == 4 else "RGB")
        assert np.array_equal(np.asarray(im), a)


def test_a_png_of_a_wrong_shape_is_refused():
    with pytest.raises(ValueError, match="expected an"):
        files.png_writer(np.zeros((4, 4), np.uint8))
