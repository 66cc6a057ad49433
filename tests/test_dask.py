"""Batches on a Dask cluster: a distributed.LocalCluster of 2 worker processes."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image as PILImage

distributed = pytest.importorskip("distributed")

from glsl_fixedfunc import Light, Material, Object, Primitive, Scene, load_scene  # noqa: E402
from glsl_fixedfunc.batch.cluster import PLUGIN_NAME  # noqa: E402
from glsl_fixedfunc.batch.jobs import Written  # noqa: E402
from glsl_fixedfunc.batch.run import render_many  # noqa: E402
from glsl_fixedfunc.errors import SceneError  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"


def _cluster():
    return distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.CRITICAL,
        env={"LP_NUM_THREADS": "0"},
    )


@pytest.fixture(scope="module")
def client():
    with _cluster() as cluster, distributed.Client(cluster) as c:
        yield c


def _scene(i: int, size: int = 48) -> Scene:
    mat = Material(diffuse=(0.3 + 0.02 * i, 0.6, 0.2, 1.0), specular=(1, 1, 1, 1), shininess=30)
    shading = ("flat", "gouraud", "phong")[i % 3]
    return Scene(
        objects=(
            Object(
                primitive=Primitive.make("icosphere", subdivisions=3), material=mat, shading=shading
            ),
        ),
        lights=(Light(position=(1, 1 - 0.1 * i, 1, 0)),),
    ).with_size(size, size)


def test_images_identical_to_one_process(client, renderer, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[[lights]]\nspot_cutoff = 95.0\n")
    items = [_scene(0), str(SCENES / "two_sided.toml"), str(bad), _scene(1), _scene(2)]
    results = list(render_many(items, client=client, size=(48, 48)))
    assert [s for s, _ in results] == items
    err = results[2][1]
    assert isinstance(err, SceneError)
    assert (
        str(err) == f"{bad}: lights[0].spot_cutoff: expected a number in [0, 90] or 180, got 95.0"
    )
    two_sided = load_scene(SCENES / "two_sided.toml").with_size(48, 48)  # a mesh file
    for k, scene in [(0, _scene(0)), (1, two_sided), (3, _scene(1)), (4, _scene(2))]:
        ref = renderer.render(scene)
        assert np.array_equal(results[k][1].color, ref.color), k
        assert np.array_equal(results[k][1].depth, ref.depth), k


def test_one_renderer_per_worker_for_its_lifetime(client):
    def renderers(dask_worker):
        (name,) = [n for n in dask_worker.plugins if n.startswith(PLUGIN_NAME)]
        r = dask_worker.plugins[name]._thread.renderer
        return id(r), r.compile_count, set(r.programs)

    from glsl_fixedfunc.shading.shader_key import ShaderKey

    scenes = [_scene(i) for i in range(6)]
    keys = {ShaderKey.for_object(s, o) for s in scenes for o in s.objects}
    list(render_many(scenes, client=client))
    first = client.run(renderers)
    list(render_many(scenes, client=client))
    again = client.run(renderers)
    assert len(first) == 2 and set(again) == set(first)
    for w, (rid, count, programs) in first.items():
        assert again[w][0] == rid  # the same Renderer in the second batch
        assert again[w][1] - count <= len(keys - programs)  # what it had, it kept


def test_plugin_closes_its_renderer_at_teardown(renderer):
    from glsl_fixedfunc.batch.cluster import RendererPlugin
    from glsl_fixedfunc.batch.jobs import BatchOptions, Job

    plugin = RendererPlugin()
    plugin.setup(worker=None)
    outcome = plugin.run(Job(0, _scene(4), "x"), BatchOptions(), "w")
    assert np.array_equal(outcome.image.color, renderer.render(_scene(4)).color)
    thread = plugin._thread
    plugin.teardown(worker=None)
    assert thread.renderer._closed and not thread._thread.is_alive()


def test_cli_scheduler_writes_outputs_and_reports_a_failure(client, tmp_path, renderer):
    out, manifest = tmp_path / "out", tmp_path / "m.jsonl"
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    scenes = [str(SCENES / n) for n in ("spot.toml", "fog_exp.toml")] + [str(bad)]
    res = subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", "render", *scenes, "--out-dir", str(out),
         "--size", "40x32", "--scheduler", client.scheduler.address, "--manifest", str(manifest)],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
    )  # fmt: skip
    assert res.returncode == 2, res.stderr
    assert res.stderr.splitlines() == [
        f"glsl-fixedfunc: error: {bad}: invalid JSON: Expecting property name enclosed in "
        "double quotes (at line 1, column 2)",
        "2 rendered, 1 failed",
    ]
    for name in ("spot", "fog_exp"):
        ref = renderer.render(load_scene(SCENES / f"{name}.toml").with_size(40, 32)).color
        assert np.array_equal(np.asarray(PILImage.open(out / f"{name}.png")), ref)
    lines = [json.loads(x) for x in manifest.read_text().splitlines()]
    workers = set(client.scheduler_info()["workers"])
    assert {x["worker"] for x in lines[:2]} <= workers
    assert [x["status"] for x in lines] == ["rendered", "rendered", "failed"]


def test_a_killed_worker_loses_nothing(client, tmp_path, renderer):
    """A worker killed mid-batch: Dask retries its scenes elsewhere, every output complete.
    (A kill -9 in the middle of a write may leave that write's temporary file.)"""
    scenes = [_scene(i, 192) for i in range(30)]
    pids = client.run(os.getpid)
    killed: list[tuple[str, tuple]] = []
    results = []
    for k, item in enumerate(render_many(scenes, client=client, out_dir=tmp_path)):
        results.append(item)
        if k == 1:
            # the scenes a worker holds: being rendered, or done and not yet fetched
            held = {w: set(ks) for w, ks in client.processing().items()}
            for w, ks in client.has_what().items():
                held.setdefault(w, set()).update(ks)
            victim = max(held, key=lambda w: len(held[w]))
            killed.append((victim, held[victim]))
            os.kill(pids[victim], signal.SIGKILL)
    assert killed and killed[0][1]  # it held scenes when it died
    assert [type(r) for _, r in results] == [Written] * 30
    for scene, written in results:
        (png,) = written.outputs
        assert np.array_equal(np.asarray(PILImage.open(png)), renderer.render(scene).color)
    client.wait_for_workers(2, timeout=60)  # the nanny's new worker, for any test after this
