"""The port from another folder: a trace named by a relative path, and a replay
that fails leaving no output folder behind."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest


def _port(cwd, *args):
    return subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", "port", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_a_relative_trace_path_is_replayed_and_proven(tmp_path, legacy_trace):
    trace = legacy_trace("quadrics")
    shutil.copy(trace, tmp_path / "q.trace")
    done = _port(tmp_path, "q.trace", "--out", "out")
    assert done.returncode == 0, done.stderr
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["max_lsb"] <= 1 and report["share_over_1"] <= 0.001
    assert (tmp_path / "out" / "mesa.png").is_file()


def test_a_failed_replay_writes_nothing(tmp_path, legacy_trace, monkeypatch):
    from glsl_fixedfunc.errors import FixedFuncError
    from glsl_fixedfunc.port import command, mesa_replay

    def fail(*_args, **_kw):
        raise mesa_replay.MesaReplayError("the replay failed (as a test makes it)")

    monkeypatch.setattr(mesa_replay, "replay_frame", fail)
    trace = legacy_trace("quadrics")
    with pytest.raises(FixedFuncError, match="as a test makes it"):
        command.port(trace, tmp_path / "out")
    assert not (tmp_path / "out").exists()
