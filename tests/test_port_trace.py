"""Reading apitrace traces of the legacy programs of tests/legacy_programs/
(port/trace.py) and replaying their frames on Mesa (port/mesa_replay.py)."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from glsl_fixedfunc.port.trace import (
    Call,
    Pointer,
    PortInputError,
    frame_call,
    frame_ends,
    read_calls,
    surface_size,
)


def f32(x: float) -> float:
    """The float32 nearest ``x``, as a C program's ``1.5f`` literal is stored."""
    return float(np.float32(x))


def dump_calls(trace) -> list[tuple[int, str]]:
    """(number, name) of every call as ``apitrace dump -v`` lists it."""
    out = subprocess.run(["apitrace", "dump", "-v", "--color=never", str(trace)],
                         capture_output=True, text=True, check=True).stdout  # fmt: skip
    return [(int(m[1]), m[2]) for m in re.finditer(r"^(\d+) (\w+)\(", out, re.M)]


def test_calls_match_apitrace_dump(legacy_trace):
    trace = legacy_trace("primitives")
    calls = list(read_calls(trace))
    assert [(c.number, c.name) for c in calls] == dump_calls(trace)
    assert all(isinstance(c, Call) for c in calls)
    assert [c.number for c in calls] == list(range(len(calls)))


def test_exact_values(legacy_trace):
    calls = list(read_calls(legacy_trace("primitives")))
    clear = next(c for c in calls if c.name == "glClearColor")
    assert clear.values == (f32(0.1), f32(0.2), f32(0.3), 1.0)
    assert clear.arg("green") == f32(0.2) and clear["blue"] == f32(0.3)
    ortho = next(c for c in calls if c.name == "glOrtho")
    assert ortho.values == (-3.0, 3.0, -2.25, 2.25, -5.0, 5.0)
    material = next(c for c in calls if c.name == "glMaterialfv")
    assert material.arg("face") == 0x0408  # GL_FRONT_AND_BACK, a raw int
    assert material.arg("pname") == 0x1602  # GL_AMBIENT_AND_DIFFUSE
    assert material.arg("params") == tuple(map(f32, (0.8, 0.1, 0.1, 1.0)))
    ub = next(c for c in calls if c.name == "glColor3ub")
    assert ub.values == (255, 128, 0)
    display = calls[0]
    assert display.name == "eglGetDisplay" and isinstance(display.ret, Pointer)
    assert display.arg("display_id") == 0  # apitrace writes NULL as a plain 0
    with pytest.raises(KeyError, match="call 0 eglGetDisplay has no argument 'nope'"):
        display.arg("nope")
    assert display.arg("nope", None) is None


def test_blobs_are_bytes(legacy_trace):
    calls = list(read_calls(legacy_trace("textures")))
    images = [c for c in calls if c.name == "glTexImage2D" and c.arg("target") == 0x0DE1]
    # gluBuild2DMipmaps: 16x16 RGBA down to 1x1; by hand: 8x8 RGB down to 1x1
    assert [(c.arg("level"), c.arg("width")) for c in images] == [
        (0, 16), (1, 8), (2, 4), (3, 2), (4, 1), (0, 8), (1, 4), (2, 2), (3, 1)
    ]  # fmt: skip
    assert all(isinstance(c.arg("pixels"), bytes) for c in images)
    assert [len(c.arg("pixels")) for c in images[5:]] == [192, 48, 12, 3]
    level0 = images[0].arg("pixels")
    # the C program's checker: texel (row 0, column 0) = (40, 0, 215, 255)
    assert level0[:4] == bytes((40, 0, 215, 255))
    assert level0[4 * 4 : 4 * 4 + 4] == bytes((255, 0, 0, 255))


def test_surface_size_and_frames(legacy_trace):
    trace = legacy_trace("primitives")
    assert surface_size(read_calls(trace)) == (96, 72)
    ends = frame_ends(trace)
    assert [(n, name) for n, name in dump_calls(trace) if name == "eglSwapBuffers"] == [
        (e, "eglSwapBuffers") for e in ends
    ]
    assert frame_call(trace, None) == ends[-1] == frame_call(trace, 0)
    with pytest.raises(PortInputError) as e:
        frame_call(trace, 5)
    assert str(e.value) == (
        f"{trace}: --frame 5: expected a frame number from 0 to 0 (the trace has 1 frame), got 5"
    )


def test_truncated_trace(legacy_trace, tmp_path):
    trace = legacy_trace("textures")
    data = trace.read_bytes()
    half = tmp_path / "half.trace"
    half.write_bytes(data[: len(data) // 2])
    read = []
    with pytest.raises(PortInputError) as e:
        read.extend(read_calls(half))
    assert read, "the calls before the cut are read"
    assert str(e.value) == (
        f"{half}: expected a complete apitrace trace, but it is truncated: apitrace reached "
        f"the end of the file after call {read[-1].number} ({len(read)} calls read)"
    )


def test_not_a_trace(tmp_path):
    bad = tmp_path / "notes.trace"
    bad.write_text("hello, not a trace\n")
    with pytest.raises(PortInputError) as e:
        list(read_calls(bad))
    assert str(e.value) == (
        f"{bad}: expected an apitrace trace (as `apitrace trace` writes), but apitrace "
        "read no calls from it (apitrace: stopped by SIGABRT)"
    )  # apitrace takes a file without a known header for brotli, whose decoder asserts
    empty = tmp_path / "empty.trace"
    empty.write_bytes(b"")
    with pytest.raises(PortInputError) as e:
        list(read_calls(empty))
    assert str(e.value) == (
        f"{empty}: expected an apitrace trace (as `apitrace trace` writes), but apitrace "
        "read no calls from it"
    )
    with pytest.raises(PortInputError, match="no such file"):
        list(read_calls(tmp_path / "missing.trace"))
