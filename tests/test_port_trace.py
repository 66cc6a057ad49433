"""Reading apitrace traces of the legacy programs of tests/legacy_programs/
(port/trace.py) and replaying their frames on Mesa (port/mesa_replay.py)."""

from __future__ import annotations

import io
import math
import os
import pickle
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from glsl_fixedfunc.port import trace as trace_module
from glsl_fixedfunc.port.mesa_replay import MesaReplayError, replay_frame
from glsl_fixedfunc.port.trace import (
    APITRACE_MISSING,
    Call,
    Pointer,
    PortInputError,
    frame_call,
    frame_ends,
    read_calls,
    surface_size,
)

PROGRAMS = ("primitives", "textures", "quadrics", "lists", "arrays", "moving_light", "stencil")
"""The small programs of tests/legacy_programs/ (long_trace is for the streaming test)."""

CLEAR = {
    "primitives": (0.1, 0.2, 0.3),
    "textures": (0.0, 0.0, 0.0),
    "quadrics": (0.5, 0.5, 0.55),
    "lists": (0.05, 0.05, 0.05),
    "arrays": (0.0, 0.1, 0.0),
    "moving_light": (0.0, 0.0, 0.0),
    "stencil": (0.2, 0.2, 0.2),
}
"""Each program's glClearColor: its image's top-left pixel (nothing is drawn there)."""


def f32(x: float) -> float:
    """The float32 nearest ``x``, as a C program's ``1.5f`` literal is stored."""
    return float(np.float32(x))


def dump_calls(trace) -> list[tuple[int, str]]:
    """(number, name) of every call as ``apitrace dump -v`` lists it."""
    out = subprocess.run(["apitrace", "dump", "-v", "--color=never", str(trace)],
                         capture_output=True, text=True, check=True).stdout  # fmt: skip
    return [(int(m[1]), m[2]) for m in re.finditer(r"^(\d+) (\w+)\(", out, re.M)]


@pytest.mark.parametrize("name", PROGRAMS)
def test_calls_and_frames_match_apitrace_dump(legacy_trace, name):
    trace = legacy_trace(name)
    calls = list(read_calls(trace))
    dumped = dump_calls(trace)
    assert [(c.number, c.name) for c in calls] == dumped
    assert all(isinstance(c, Call) for c in calls)
    assert [c.number for c in calls] == list(range(len(calls)))
    swaps = [n for n, fn in dumped if fn == "eglSwapBuffers"]
    assert frame_ends(trace) == swaps == [c.number for c in calls if c.ends_frame]
    assert len(swaps) == (3 if name == "moving_light" else 1)
    assert frame_ends(trace, calls=calls) == swaps
    assert surface_size(calls) == (96, 72)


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
    sub = next(c for c in calls if c.name == "glTexSubImage2D")
    assert sub.values[:6] == (0x0DE1, 0, 2, 5, 3, 3)
    assert sub.arg("pixels") == bytes(v for i in range(9) for v in (255, i * 25, 0))
    store = [c.values for c in calls if c.name == "glPixelStorei" and not c.fake]
    assert (0x0CF5, 1) in store  # GL_UNPACK_ALIGNMENT 1, set by the program
    multi = next(c for c in calls if c.name == "glMultiTexCoord2f")
    assert multi.values == (0x84C0, 0.0, 0.0)  # GL_TEXTURE0


def test_client_arrays_and_buffers_are_exact(legacy_trace):
    calls = list(read_calls(legacy_trace("arrays")))
    # apitrace records client-array data as (fake) pointer calls just before each draw
    first_draw = next(i for i, c in enumerate(calls) if c.name == "glDrawElements")
    vertex = calls[first_draw - 1]
    assert vertex.name == "glVertexPointer" and vertex.fake
    assert vertex.arg("size") == 3 and vertex.arg("type") == 0x1406  # GL_FLOAT
    positions = [-0.5, -0.5, 0.0, 0.5, -0.5, 0.0, 0.5, 0.5, 0.0, -0.5, 0.5, 0.0]
    assert np.frombuffer(vertex.arg("pointer"), "<f4").tolist() == positions
    color = calls[first_draw - 2]
    assert color.name == "glColorPointer" and color.arg("pointer")[:8] == bytes(
        (255, 0, 0, 255, 0, 255, 0, 255)
    )
    assert np.frombuffer(calls[first_draw].arg("indices"), "<u2").tolist() == [0, 1, 2, 0, 2, 3]
    data = next(c for c in calls if c.name == "glBufferData")
    strip = [-0.5, -0.3, -0.5, 0.3, 0.0, -0.3, 0.0, 0.3, 0.5, -0.3, 0.5, 0.3]
    assert np.frombuffer(data.arg("data"), "<f4").tolist() == [f32(v) for v in strip]
    sub = next(c for c in calls if c.name == "glBufferSubData")
    assert (sub.arg("offset"), sub.arg("size")) == (16, 8)
    assert np.frombuffer(sub.arg("data"), "<f4").tolist() == [f32(0.6), f32(0.6)]
    # an offset into a bound buffer arrives as NULL / a plain number
    assert next(c for c in calls if c.name == "glVertexPointer" and not c.fake).arg("pointer") == 0
    ranged = next(c for c in calls if c.name == "glDrawRangeElements")
    assert ranged.values[:5] == (0x0004, 0, 2, 3, 0x1403)


def test_lights_lists_and_moving_light_are_exact(legacy_trace):
    calls = list(read_calls(legacy_trace("quadrics")))
    light = [(c.arg("pname"), c.values[2]) for c in calls if c.name.startswith("glLight")]
    assert (0x1204, tuple(map(f32, (0.3, -0.6, -1.0)))) in light  # GL_SPOT_DIRECTION
    assert (0x1206, 30.0) in light and (0x1208, f32(0.2)) in light  # cutoff, linear attenuation
    shininess = next(c for c in calls if c.name == "glMaterialf")
    assert shininess.values == (0x0404, 0x1601, 40.0)
    assert next(c for c in calls if c.name == "glFrustum").values == (
        -0.6,
        0.6,
        -0.45,
        0.45,
        1.0,
        30.0,
    )
    assert next(c for c in calls if c.name == "glFogf").values == (0x0B63, 4.0)  # GL_FOG_START
    lists = list(read_calls(legacy_trace("lists")))
    call_lists = next(c for c in lists if c.name == "glCallLists")
    assert call_lists.values == (3, 0x1401, b"\x00\x02\x01")  # GL_UNSIGNED_BYTE offsets
    assert [c.arg("list") for c in lists if c.name == "glCallList"] == [2, 2, 1, 2, 3]
    moving = list(read_calls(legacy_trace("moving_light")))
    positions = [c.arg("params") for c in moving if c.name == "glLightfv"]
    expected = [
        tuple(
            map(
                f32,
                (3.0 * math.cos(k * math.pi / 2.0), 1.0, 3.0 * math.sin(k * math.pi / 2.0), 1.0),
            )
        )
        for k in range(3)
    ]
    assert positions == expected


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


@pytest.fixture
def apitrace_here():
    """Skips without apitrace (fails where GLSL_FIXEDFUNC_REQUIRE_APITRACE is set)."""
    if shutil.which("apitrace") is None:
        if os.environ.get("GLSL_FIXEDFUNC_REQUIRE_APITRACE"):
            pytest.fail("no apitrace, and GLSL_FIXEDFUNC_REQUIRE_APITRACE is set (CI)")
        pytest.skip("apitrace is not installed (Debian packages apitrace and apitrace-tracers)")


def test_not_a_trace(tmp_path, apitrace_here):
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
    with pytest.raises(PortInputError, match="got a directory"):
        list(read_calls(tmp_path))


def test_frame_out_of_range(legacy_trace):
    trace = legacy_trace("moving_light")
    ends = frame_ends(trace)
    assert [frame_call(trace, n, ends) for n in (0, 1, 2, None)] == [*ends, ends[-1]]
    for bad in (5, 3, -1):
        with pytest.raises(PortInputError) as e:
            frame_call(trace, bad)
        assert str(e.value) == (
            f"{trace}: --frame {bad}: expected a frame number from 0 to 2 "
            f"(the trace has 3 frames), got {bad}"
        )
    with pytest.raises(PortInputError, match="at least one frame"):
        frame_call(trace, 0, [])


def test_surface_size_from_a_viewport():
    calls = [
        Call(0, "glXMakeCurrent", (("dpy", Pointer(1)),), 1),
        Call(1, "glViewport", (("x", 0), ("y", 0), ("width", 320), ("height", 200)), None, 1),
    ]
    assert surface_size(calls) == (320, 200)
    with pytest.raises(PortInputError) as e:
        surface_size(calls[:1], path="x.trace")
    assert str(e.value).startswith("x.trace: expected an eglCreatePbufferSurface")


def _fake_apitrace(tmp_path, monkeypatch, payload: bytes):
    """An ``apitrace`` on PATH whose ``pickle`` writes ``payload``."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (tmp_path / "payload").write_bytes(payload)
    script = bin_dir / "apitrace"
    script.write_text(
        f"#!{sys.executable}\nimport sys\n"
        f"sys.stdout.buffer.write(open({str(tmp_path / 'payload')!r}, 'rb').read())\n"
    )
    script.chmod(0o755)
    monkeypatch.setenv("PATH", str(bin_dir))
    trace = tmp_path / "x.trace"
    trace.write_bytes(b"at")
    return trace


def test_the_unpickler_refuses_every_other_global(tmp_path, monkeypatch):
    ok = pickle.dumps((0, "glFlush", [], None, 0), protocol=2)
    hostile = b"\x80\x02cos\nsystem\nX\x08\x00\x00\x00touch xx\x85R."
    trace = _fake_apitrace(tmp_path, monkeypatch, ok + hostile)
    seen = []
    with pytest.raises(PortInputError) as e:
        seen.extend(read_calls(trace))
    assert [c.name for c in seen] == ["glFlush"]
    assert str(e.value) == (
        f"{trace}: expected apitrace's pickled calls after call 0, got something else "
        "(refused global os.system)"
    )
    assert not (tmp_path / "xx").exists()
    with pytest.raises(pickle.UnpicklingError, match="refused global builtins.eval"):
        trace_module._TraceUnpickler(io.BytesIO(b"\x80\x02cbuiltins\neval\n.")).load()


def test_the_unpickler_checks_the_shape(tmp_path, monkeypatch):
    trace = _fake_apitrace(tmp_path, monkeypatch, pickle.dumps((1, 2, 3), protocol=2))
    with pytest.raises(PortInputError) as e:
        list(read_calls(trace))
    assert str(e.value) == (
        f"{trace}: expected apitrace's calls (number, name, arguments, return value, flags) "
        "after call -1, got (1, 2, 3)"
    )


def test_apitrace_missing(tmp_path, monkeypatch):
    trace = tmp_path / "x.trace"
    trace.write_bytes(b"at")
    monkeypatch.setenv("PATH", str(tmp_path))
    for attempt in (lambda: list(read_calls(trace)), lambda: replay_frame(trace, 1)):
        with pytest.raises(PortInputError) as e:
            attempt()
        assert str(e.value) == APITRACE_MISSING
    assert APITRACE_MISSING == (
        "apitrace is not installed: install the Debian packages apitrace and apitrace-tracers"
    )


@pytest.mark.parametrize("name", PROGRAMS)
def test_replay_frame(legacy_trace, name, tmp_path):
    trace = legacy_trace(name)
    out = tmp_path / "mesa.png"
    image = replay_frame(trace, frame_ends(trace)[-1], out)
    assert image.shape == (72, 96, 3) and image.dtype == np.uint8
    clear = np.round(np.array(CLEAR[name]) * 255).astype(np.uint8)
    assert (image[0, 0] == clear).all()
    assert (image != clear).any(axis=-1).mean() > 0.03, "something is drawn"
    from PIL import Image

    with Image.open(out) as png:
        assert np.array_equal(np.asarray(png.convert("RGB")), image)


def test_replay_each_frame_and_errors(legacy_trace):
    trace = legacy_trace("moving_light")
    frames = [replay_frame(trace, n) for n in frame_ends(trace)]
    assert all(not np.array_equal(a, b) for a, b in zip(frames, frames[1:])), "the light moves"
    with pytest.raises(MesaReplayError) as e:
        replay_frame(trace, 10**7)
    assert str(e.value).startswith(
        f"{trace}: expected apitrace replay to write a snapshot at call 10000000, but it wrote 0"
    )
    with pytest.raises(MesaReplayError, match="did not reach call .* within 0.001 s"):
        replay_frame(trace, frame_ends(trace)[-1], timeout_s=0.001)


def test_streaming_stops_early(legacy_trace, monkeypatch):
    trace = legacy_trace("long_trace")
    started = []
    popen = subprocess.Popen

    def spy(*args, **kwargs):
        started.append(popen(*args, **kwargs))
        return started[-1]

    monkeypatch.setattr(trace_module.subprocess, "Popen", spy)
    t0 = time.perf_counter()
    early = list(read_calls(trace, until=1000))
    t_early = time.perf_counter() - t0
    assert [c.number for c in early] == list(range(1001))
    assert started[-1].returncode == -signal.SIGKILL, "apitrace was still writing: killed"
    gen = read_calls(trace)
    assert next(gen).number == 0
    gen.close()
    assert started[-1].returncode == -signal.SIGKILL
    t0 = time.perf_counter()
    ends = frame_ends(trace)
    t_all = time.perf_counter() - t0
    assert started[-1].returncode == 0
    assert len(ends) == 100 and ends[-1] > 500_000
    assert t_early < 0.25 * t_all, (t_early, t_all)
