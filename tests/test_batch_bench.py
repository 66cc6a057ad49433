"""bench --batch: its scenes load and vary as described, and its table says what it measured.
(The timing itself is run by hand: speed is never asserted in tests.)"""

from __future__ import annotations

import csv
import json
import tomllib

import pytest

from glsl_fixedfunc.model.loader import parse_scene
from glsl_fixedfunc.tools.bench import batch as batch_bench


def test_scenes_mix_shading_primitives_and_lights():
    scenes = [parse_scene(tomllib.loads(batch_bench.scene_text(i, 256))) for i in range(30)]
    assert {s.objects[0].shading for s in scenes} == {"flat", "gouraud", "phong"}
    assert {s.objects[0].primitive.kind for s in scenes} == {
        "icosphere",
        "torus",
        "uv_sphere",
        "box",
    }
    assert {len(s.lights) for s in scenes} == {1, 2, 3}
    assert {s.output.size for s in scenes} == {(256, 256)}
    assert len(set(scenes)) == 30  # every scene its own


def test_report_files(tmp_path):
    rows = [
        {"size": "256x256", "way": w, "what": batch_bench.WAYS[w], "images": 10,
         "wall_s": t, "images_per_s": 10 / t, "vs_a": 4.0 / t, "vs_b": 1.0 / t}
        for w, t in (("a", 4.0), ("b", 1.0))
    ]  # fmt: skip
    batch_bench.write_report(rows, {"load average before": "0.10 0.20 0.30"}, tmp_path)
    md = (tmp_path / "batch.md").read_text()
    assert (
        "| 256x256 | (b) one --out-dir command, --jobs 1 | 10 | 1.00 | 10.0 | 4.0x | 1.00x |" in md
    )
    assert "- load average before: 0.10 0.20 0.30" in md
    # the CSV and the JSON hold the rows given, every field of them
    with open(tmp_path / "batch.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert len(table) == len(rows)
    for r, written in zip(rows, table):
        assert set(written) == set(r)
        assert written["way"] == r["way"] and written["what"] == r["what"]
        assert float(written["wall_s"]) == r["wall_s"] and int(written["images"]) == 10
    doc = json.loads((tmp_path / "batch.json").read_text())
    assert doc["rows"] == rows and doc["meta"] == {"load average before": "0.10 0.20 0.30"}


def test_worker_start_is_the_median_of_pool_starts(monkeypatch):
    from glsl_fixedfunc.batch import pool

    made: list[tuple[int, bool]] = []

    class FakePool:
        def __init__(self, options, size, devices):
            made.append((size, False))

        def close(self):
            made[-1] = (made[-1][0], True)

    clock = iter([0.0, 0.5, 10.0, 10.9, 20.0, 20.7])  # starts of 0.5, 0.9 and 0.7 s
    monkeypatch.setattr(pool, "_Pool", FakePool)
    monkeypatch.setattr(batch_bench.time, "perf_counter", lambda: next(clock))
    assert batch_bench.worker_start_s(2, runs=3) == pytest.approx(0.7)
    assert made == [(2, True)] * 3  # each pool of 2 workers closed before the next


def test_worker_start_starts_real_workers():
    assert batch_bench.worker_start_s(1, runs=1) > 0
