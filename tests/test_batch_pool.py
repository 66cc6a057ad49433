"""Kept workers (``render_many(..., keep_workers=True)``, the default): reused
by the next batch, stopped on request, at exit and after an idle timeout."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from glsl_fixedfunc import Light, Material, Object, Primitive, Scene
from glsl_fixedfunc.batch import pool
from glsl_fixedfunc.batch.run import render_many


def _scene(i: int) -> Scene:
    mat = Material(diffuse=(0.8, 0.5 + 0.02 * i, 0.2, 1.0))
    return Scene(
        objects=(Object(primitive=Primitive.make("icosphere", subdivisions=2), material=mat),),
        lights=(Light(position=(1, 1, 1, 0)),),
    ).with_size(32, 32)


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, its exit not yet collected, does not)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.fixture(autouse=True)
def _no_kept_workers():
    pool.close_workers()
    yield
    pool.close_workers()


def test_the_next_batch_takes_the_same_workers_and_the_images_match_jobs_1():
    scenes = [_scene(i) for i in range(6)]
    first = list(render_many(scenes, jobs=2))
    pids = pool.worker_pids()
    assert len(pids) == 2 and all(_alive(p) for p in pids)
    second = list(render_many(scenes[::-1], jobs=2, size=(24, 24)))  # other options, same workers
    assert pool.worker_pids() == pids
    here = list(render_many(scenes, jobs=1))
    for (_, a), (_, b) in zip(first, here, strict=True):
        assert np.array_equal(a.color, b.color) and np.array_equal(a.depth, b.depth)
    assert [r.color.shape[:2] for _, r in second] == [(24, 24)] * 6
    pool.close_workers()
    assert pool.worker_pids() == []
    deadline = time.monotonic() + 10
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(p) for p in pids)


def test_keep_workers_false_and_other_counts_leave_none():
    list(render_many([_scene(0), _scene(1)], jobs=2, keep_workers=False))
    assert pool.worker_pids() == []
    list(render_many([_scene(0), _scene(1)], jobs=2))
    pids = pool.worker_pids()
    with pytest.warns(RuntimeWarning):  # one scene: one worker, not the kept two
        list(render_many([_scene(0)], jobs=2))
    assert len(pool.worker_pids()) == 1 and not set(pool.worker_pids()) & set(pids)


def test_a_kept_worker_that_dies_names_its_scene_and_one_that_died_idle_is_replaced():
    scenes = [_scene(i).with_size(256, 256) for i in range(24)]
    list(render_many(scenes[:2], jobs=2))
    pids = pool.worker_pids()
    os.kill(pids[0], signal.SIGKILL)  # while idle: the next batch starts another
    time.sleep(0.2)
    results = []
    for k, item in enumerate(render_many(scenes, jobs=2)):
        results.append(item)
        if k == 2:
            os.kill(pool.worker_pids()[1], signal.SIGKILL)
    failed = [str(r) for _, r in results if not hasattr(r, "color")]
    assert len(results) == 24 and len(failed) <= 1
    for err in failed:
        assert err.endswith(
            ": the worker process died while rendering it (exit code -9: killed by SIGKILL)"
        )
    assert len(pool.worker_pids()) == 2 and not set(pool.worker_pids()) & set(pids)


def test_idle_timeout_stops_them(monkeypatch):
    monkeypatch.setattr(pool, "IDLE_TIMEOUT_S", 0.2)
    list(render_many([_scene(0), _scene(1)], jobs=2))
    pids = pool.worker_pids()
    deadline = time.monotonic() + 15
    while (pool.worker_pids() or any(_alive(p) for p in pids)) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert pool.worker_pids() == [] and not any(_alive(p) for p in pids)


def test_they_stop_at_exit(tmp_path):
    script = tmp_path / "kept.py"
    script.write_text(
        textwrap.dedent(
            """
            from glsl_fixedfunc import Light, Object, Primitive, Scene
            from glsl_fixedfunc.batch import pool
            from glsl_fixedfunc.batch.run import render_many

            if __name__ == "__main__":
                s = Scene(objects=(Object(primitive=Primitive.make("box")),),
                          lights=(Light(),)).with_size(16, 16)
                list(render_many([s, s], jobs=2))
                print(*pool.worker_pids())
            """
        )
    )
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stderr == ""
    pids = [int(p) for p in res.stdout.split()]
    assert len(pids) == 2
    deadline = time.monotonic() + 10
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(p) for p in pids)
