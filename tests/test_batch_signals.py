"""Signals to a batch's whole process group (a closed terminal, ``kill -TERM -PGID``,
Ctrl-C): one line on stderr, the usual exit status, no temporary files, and every
image on disk has its manifest row."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CLI = str(Path(sys.executable).parent / "glsl-fixedfunc")


def _scenes(folder: Path, count: int, size: int) -> Path:
    text = (ROOT / "scenes" / "gold_sphere.toml").read_text()
    assert "size = [512, 512]" in text
    folder.mkdir()
    for i in range(count):
        (folder / f"g{i:02d}.toml").write_text(
            text.replace("size = [512, 512]", f"size = [{size}, {size}]")
        )
    return folder


def _processes_tagged(tag: str) -> list[int]:
    """The processes whose environment holds ``tag`` (the batch and its workers)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environ = (entry / "environ").read_bytes()
        except OSError:
            continue
        if tag.encode() in environ.split(b"\0"):
            found.append(int(entry.name))
    return found


def _interrupted_batch(tmp_path: Path, signals: list[int], jobs: int, size: int = 768):
    """Run a batch in a session of its own, send ``signals`` to its process group
    once the first image is there; (returncode, stderr, out-dir, manifest rows)."""
    scenes = _scenes(tmp_path / "s", 30, size)
    out, manifest = tmp_path / "o", tmp_path / "m.jsonl"
    tag = f"GFF_SIGNAL_TEST={uuid.uuid4().hex}"
    env = {**os.environ, tag.split("=")[0]: tag.split("=")[1]}
    proc = subprocess.Popen(
        [CLI, "render", str(scenes), "--out-dir", str(out), "--jobs", str(jobs),
         "--manifest", str(manifest)],
        stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, cwd=ROOT, env=env,
        start_new_session=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while not (out.is_dir() and any(p.suffix == ".png" for p in out.iterdir())):
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() < deadline, "no image in 120 s"
            time.sleep(0.01)
        for sig in signals:
            os.killpg(proc.pid, sig)
            time.sleep(0.2)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
    deadline = time.monotonic() + 20
    while _processes_tagged(tag) and time.monotonic() < deadline:
        time.sleep(0.05)  # workers still unwinding
    assert _processes_tagged(tag) == [], "a worker outlived the batch"
    rows = [json.loads(x) for x in manifest.read_text().splitlines()]
    return proc.returncode, err, out, rows


def _temporary_files(tmp_path: Path) -> list[str]:
    return sorted(str(p) for p in tmp_path.rglob("*.tmp"))


@pytest.mark.parametrize(
    "sig, jobs, code, line",
    [
        (signal.SIGTERM, 2, 128 + signal.SIGTERM, "glsl-fixedfunc: SIGTERM: stopped"),
        (signal.SIGHUP, 2, 128 + signal.SIGHUP, "glsl-fixedfunc: SIGHUP: stopped"),
        (signal.SIGINT, 2, 130, "glsl-fixedfunc: interrupted"),
        (signal.SIGTERM, 1, 128 + signal.SIGTERM, "glsl-fixedfunc: SIGTERM: stopped"),
    ],
    ids=["TERM-jobs2", "HUP-jobs2", "INT-jobs2", "TERM-jobs1"],
)
def test_a_signal_to_the_group_stops_the_batch_cleanly(tmp_path, sig, jobs, code, line):
    returncode, err, out, rows = _interrupted_batch(tmp_path, [sig], jobs)
    assert (returncode, err.splitlines()) == (code, [line])
    assert _temporary_files(tmp_path) == []
    images = sorted(str(p) for p in out.iterdir())
    assert images and all(p.endswith(".png") for p in images)
    assert [r["status"] for r in rows] == ["rendered"] * len(rows)
    assert sorted(o for r in rows for o in r["outputs"]) == images  # each image has its row
    assert len(rows) < 30  # it did stop


def test_a_second_signal_stops_at_once_and_still_cleans_up(tmp_path):
    """The scenes in progress are abandoned (large ones here), their temporary files go."""
    returncode, err, out, rows = _interrupted_batch(
        tmp_path, [signal.SIGINT, signal.SIGINT], jobs=2, size=3072
    )
    assert (returncode, err.splitlines()) == (130, ["glsl-fixedfunc: interrupted"])
    assert _temporary_files(tmp_path) == []
    rowed = {o for r in rows for o in r["outputs"]}
    assert rowed <= {str(p) for p in out.iterdir()}
