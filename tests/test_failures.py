"""Failures outside the scene file: out of memory, libraries that lack functions.
One line and exit 3 (or a ContextError from the API), never a traceback."""

from __future__ import annotations

import ctypes
import ctypes.util
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from glsl_fixedfunc.errors import ContextError
from glsl_fixedfunc.gl import context

ROOT = Path(__file__).resolve().parent.parent
LIBM = ctypes.util.find_library("m") or "libm.so.6"

OOM = textwrap.dedent(
    """
    import resource, sys
    resource.setrlimit(resource.RLIMIT_AS, (1_500_000_000, 1_500_000_000))
    from glsl_fixedfunc.cli import main
    args = ["render", "scenes/gold_sphere.toml", "-o", sys.argv[1], "--size", "16384x16384"]
    sys.exit(main(args))
    """
)


def test_out_of_memory_is_one_line_and_exit_3(tmp_path):
    out = tmp_path / "big.png"
    proc = subprocess.run(
        [sys.executable, "-c", OOM, str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert proc.returncode == 3, proc.stderr[-2000:]
    err = proc.stderr.strip()
    assert "\n" not in err and err.startswith("glsl-fixedfunc: error: ")
    assert "16384x16384" in err or "out of memory" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_an_osmesa_library_without_its_functions(monkeypatch):
    monkeypatch.setattr(context, "_load_osmesa", lambda: ctypes.CDLL(LIBM))
    with pytest.raises(ContextError) as info:
        context.create_context("osmesa")
    text = str(info.value)
    assert text.startswith(f"cannot create an OSMesa context: {LIBM} lacks a function (")
    assert "OSMesaCreateContextAttribs" in text and "apt-get install libosmesa6" in text


def test_an_egl_library_without_its_functions(monkeypatch):
    from glsl_fixedfunc.gl import egl

    monkeypatch.setattr(egl, "_lib", None)  # libEGL is set up once per process
    monkeypatch.setattr(egl, "soname", lambda name: LIBM)  # the library loaded as libEGL
    with pytest.raises(ContextError) as info:
        context.create_surfaceless_context()
    assert str(info.value).startswith("libEGL lacks a function: ")
    assert "eglGetProcAddress" in str(info.value)
