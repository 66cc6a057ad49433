"""One frame of a trace as Mesa draws it: ``apitrace replay`` on surfaceless EGL.

``WAFFLE_PLATFORM=surfaceless_egl apitrace replay --headless -s PREFIX -S CALL
TRACE`` replays the trace on Mesa's own fixed-function pipeline (llvmpipe here)
and writes one snapshot, at call ``CALL`` (the swap that ends the frame), as
``PREFIX`` + the call number on 10 digits + ``.png``: RGB, top row first. With
``-S`` apitrace stops after the last call it must snapshot, so the calls after
the frame are not replayed.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ..errors import RenderError, shorten
from .trace import APITRACE_MISSING, PortInputError, apitrace_command, check_trace_file

REPLAY_TIMEOUT_S = 300.0
"""How long one replay may take before it is stopped (a 100 MB trace replays in well under)."""

_SHOWN = 600


class MesaReplayError(RenderError):
    """``apitrace replay`` failed, timed out or wrote no snapshot of the frame."""


def replay_command(trace: Path, frame_call: int, prefix: str) -> list[str]:
    """The command line that snapshots call ``frame_call`` of ``trace`` into ``prefix``."""
    return [
        apitrace_command(), "replay", "--headless", "--call-nos=yes",
        f"--snapshot-prefix={prefix}", f"--snapshot={frame_call}",
        os.path.abspath(trace),  # (the replay runs in a folder of its own)
    ]  # fmt: skip


def replay_env() -> dict[str, str]:
    """The environment of the replay: surfaceless EGL, whatever the session has."""
    env = dict(os.environ)
    env["WAFFLE_PLATFORM"] = "surfaceless_egl"
    env["EGL_PLATFORM"] = "surfaceless"
    return env


def replay_frame(
    path: str | os.PathLike[str],
    frame_call: int,
    out_png: str | os.PathLike[str] | None = None,
    *,
    timeout_s: float = REPLAY_TIMEOUT_S,
) -> np.ndarray:
    """The frame that ends at call ``frame_call`` (a swap; any call number works) as
    ``apitrace replay`` draws it on Mesa: a ``(height, width, 3)`` uint8 RGB array,
    top row first. With ``out_png``, apitrace's PNG is also copied there.

    PortInputError when apitrace is missing or the file is not there;
    MesaReplayError when the replay fails, runs past ``timeout_s`` or writes no
    snapshot (a call number past the trace's end).
    """
    from PIL import Image

    trace = check_trace_file(path)
    if frame_call < 0:
        raise PortInputError(f"{trace}: expected a call number >= 0 to replay to, got {frame_call}")
    with tempfile.TemporaryDirectory(prefix="glsl-fixedfunc-replay-") as tmp:
        prefix = os.path.join(tmp, "frame-")
        cmd = replay_command(trace, frame_call, prefix)
        try:
            returncode, stdout, stderr = _run(cmd, timeout_s, cwd=tmp)
        except FileNotFoundError:
            raise PortInputError(APITRACE_MISSING) from None
        except subprocess.TimeoutExpired:
            raise MesaReplayError(
                f"{trace}: apitrace replay did not reach call {frame_call} within "
                f"{timeout_s:g} s: stopped"
            ) from None
        said = _said(stdout, stderr)
        if returncode != 0:
            raise MesaReplayError(
                f"{trace}: apitrace replay to call {frame_call} failed "
                f"({_status(returncode)}){said}"
            )
        snapshot = Path(f"{prefix}{frame_call:010d}.png")
        if not snapshot.is_file():
            found = sorted(Path(tmp).glob("frame-*.png"))
            if len(found) != 1:
                raise MesaReplayError(
                    f"{trace}: expected apitrace replay to write a snapshot at call "
                    f"{frame_call}, but it wrote {len(found)} (is the call in the trace?){said}"
                )
            snapshot = found[0]
        with Image.open(snapshot) as im:
            image = np.array(im.convert("RGB"), dtype=np.uint8)
        if out_png is not None:
            shutil.copyfile(snapshot, out_png)
    return image


def _run(cmd: list[str], timeout_s: float, cwd: str) -> tuple[int, bytes, bytes]:
    """Run ``cmd`` in its own process group (``apitrace replay`` starts eglretrace or
    glretrace as a child): on timeout the whole group is killed, then re-raised."""
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=replay_env(), cwd=cwd,
                            start_new_session=True)  # fmt: skip
    try:
        stdout, stderr = proc.communicate(timeout=timeout_s)
    except BaseException:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.communicate()
        raise
    return proc.returncode, stdout, stderr


def _status(returncode: int) -> str:
    if returncode < 0:
        try:
            return f"stopped by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"stopped by signal {-returncode}"
    return f"exit status {returncode}"


def _said(stdout: bytes, stderr: bytes) -> str:
    """apitrace's own error and warning lines, shortened: ``: error: ...``."""
    lines = (stdout + b"\n" + stderr).decode("utf-8", "replace").splitlines()
    keep = [ln.strip() for ln in lines if ln.lstrip().startswith(("error", "warning", "Error"))]
    if not keep:
        return ""
    return ": " + shorten("; ".join(keep), _SHOWN)
