"""Many scenes in one run: the CLI's --out-dir batches, worker processes, render_many."""

from __future__ import annotations

import json
import multiprocessing
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image as PILImage

from glsl_fixedfunc import Light, Material, Object, Primitive, Scene, load_scene
from glsl_fixedfunc.batch.jobs import Written, up_to_date
from glsl_fixedfunc.batch.pool import llvmpipe_threads
from glsl_fixedfunc.batch.progress import Progress
from glsl_fixedfunc.batch.run import render_many
from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import SceneError, SceneFileError

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
NAMES = ("gold_sphere", "spot", "shading_modes", "fog_linear", "two_sided", "eight_lights")
SIZE = "48x40"


@pytest.fixture()
def scene_dir(tmp_path):
    """A folder of scene files (one with a mesh beside it) and one bad scene."""
    d = tmp_path / "scenes"
    (d / "meshes").mkdir(parents=True)
    for name in NAMES:
        shutil.copy(SCENES / f"{name}.toml", d)
    shutil.copy(SCENES / "meshes" / "open_tube.obj", d / "meshes")
    (d / "zz_bad.toml").write_text("[[lights]]\nspot_cutoff = 95.0\n")
    (d / "notes.txt").write_text("not a scene")
    return d


def pixels(path) -> np.ndarray:
    return np.asarray(PILImage.open(path))


def expected(renderer, name: str, w: int = 48, h: int = 40) -> np.ndarray:
    """The image one Renderer draws for the scene by itself."""
    return renderer.render(load_scene(SCENES / f"{name}.toml").with_size(w, h)).color


def run_cli(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        **kw,
    )


def test_out_dir_renders_a_folder_reports_failures_and_exits_2(scene_dir, tmp_path, renderer):
    out, missing = tmp_path / "out", tmp_path / "missing.toml"
    res = run_cli("render", str(scene_dir), str(missing), "--out-dir", str(out), "--size", SIZE)
    assert res.returncode == 2
    assert res.stderr.splitlines() == [
        f"glsl-fixedfunc: error: {scene_dir / 'zz_bad.toml'}: lights[0].spot_cutoff: "
        "expected a number in [0, 90] or 180, got 95.0",
        f"glsl-fixedfunc: error: {missing}: cannot read the scene file: No such file or directory",
        "6 rendered, 2 failed",
    ]
    assert sorted(p.name for p in out.iterdir()) == sorted(f"{n}.png" for n in NAMES)
    for name in NAMES:
        assert np.array_equal(pixels(out / f"{name}.png"), expected(renderer, name)), name


def test_manifest_lines(scene_dir, tmp_path):
    out, manifest = tmp_path / "out", tmp_path / "run.jsonl"
    args = ["render", str(scene_dir / "spot.toml"), str(scene_dir / "zz_bad.toml")]
    assert main([*args, "--out-dir", str(out), "--size", SIZE, "--manifest", str(manifest)]) == 2
    lines = [json.loads(line) for line in manifest.read_text().splitlines()]
    assert [(x["scene"], x["status"], x["outputs"], x["worker"]) for x in lines] == [
        (str(scene_dir / "spot.toml"), "rendered", [str(out / "spot.png")], "main"),
        (str(scene_dir / "zz_bad.toml"), "failed", [], "main"),
    ]
    assert lines[0]["error"] is None and lines[0]["ms"] > 0
    assert lines[1]["error"].endswith(
        "lights[0].spot_cutoff: expected a number in [0, 90] or 180, got 95.0"
    )
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_depth_and_float_outputs_beside_the_png(tmp_path, renderer):
    out = tmp_path / "out"
    scene = str(SCENES / "gold_sphere.toml")
    assert main(["render", scene, "--out-dir", str(out), "--size", SIZE, "--depth", "--float"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "gold_sphere.depth.npy",
        "gold_sphere.float.npy",
        "gold_sphere.png",
    ]
    ref = renderer.render(load_scene(scene).with_size(48, 40), float_color=True)
    assert np.array_equal(np.load(out / "gold_sphere.depth.npy"), ref.depth)
    assert np.array_equal(np.load(out / "gold_sphere.float.npy"), ref.float_color)
    eye = ["render", scene, "--out-dir", str(out), "--size", SIZE, "--depth", "--depth-kind", "eye"]
    assert main(eye) == 0
    assert np.array_equal(np.load(out / "gold_sphere.depth.npy"), ref.eye_depth)


def _age(path: Path, seconds: float) -> None:
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns - int(seconds * 1e9)))


def test_skip_existing_follows_scene_and_mesh_times(scene_dir, tmp_path):
    out, manifest = tmp_path / "out", tmp_path / "m.jsonl"
    scenes = [str(scene_dir / f"{n}.toml") for n in ("spot", "two_sided")]
    base = ["render", *scenes, "--out-dir", str(out), "--size", SIZE, "--quiet"]
    assert main(base) == 0
    for p in [*scene_dir.rglob("*.toml"), *scene_dir.rglob("*.obj")]:
        _age(p, 100)  # the inputs older than the outputs

    def statuses() -> list[str]:
        assert main([*base, "--skip-existing", "--manifest", str(manifest)]) == 0
        return [json.loads(x)["status"] for x in manifest.read_text().splitlines()]

    assert statuses() == ["skipped", "skipped"]
    os.utime(scene_dir / "spot.toml")  # the scene file changed
    assert statuses() == ["rendered", "skipped"]
    os.utime(scene_dir / "meshes" / "open_tube.obj")  # two_sided's mesh changed
    assert statuses() == ["skipped", "rendered"]
    (out / "spot.png").unlink()
    assert statuses() == ["rendered", "skipped"]


def test_up_to_date_needs_every_output():
    assert not up_to_date([], ["x"])
    assert not up_to_date(["/nonexistent/a.png"], [str(SCENES / "spot.toml")])


def test_jobs_2_gives_the_same_images_as_jobs_1(scene_dir, tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    m2 = tmp_path / "two.jsonl"
    args = ["render", str(scene_dir), "--size", "64x64", "--quiet", "--depth"]
    assert main([*args, "--out-dir", str(one)]) == 2
    assert main([*args, "--out-dir", str(two), "--jobs", "2", "--manifest", str(m2)]) == 2
    for name in NAMES:
        assert np.array_equal(pixels(one / f"{name}.png"), pixels(two / f"{name}.png")), name
        d1, d2 = np.load(one / f"{name}.depth.npy"), np.load(two / f"{name}.depth.npy")
        assert np.array_equal(d1, d2), name
    lines = [json.loads(x) for x in m2.read_text().splitlines()]
    assert [x["scene"] for x in lines] == sorted(str(p) for p in scene_dir.glob("*.toml"))
    assert {x["worker"] for x in lines} <= {"local-0", "local-1"}
    assert [x["status"] for x in lines].count("failed") == 1


def test_llvmpipe_threads_share_the_cores(monkeypatch):
    monkeypatch.delenv("LP_NUM_THREADS", raising=False)
    monkeypatch.setattr("glsl_fixedfunc.batch.pool.cpu_count", lambda: 8)
    assert llvmpipe_threads(1) is None
    assert llvmpipe_threads(2) == 4
    assert llvmpipe_threads(8) == 0  # a core each: drawn in the worker's own thread
    assert llvmpipe_threads(16) == 0
    monkeypatch.setenv("LP_NUM_THREADS", "3")
    assert llvmpipe_threads(2) is None  # the user's choice stands


def test_workers_are_spawned_never_forked():
    from glsl_fixedfunc.batch import pool

    assert pool.START_METHOD in ("spawn", "forkserver")


def _gold(i: int) -> Scene:
    mat = Material(diffuse=(0.8, 0.5 + 0.02 * i, 0.2, 1.0))
    return Scene(
        objects=(Object(primitive=Primitive.make("icosphere", subdivisions=2), material=mat),),
        lights=(Light(position=(1, 1, 1, 0)),),
    ).with_size(32, 32)


def test_render_many_keeps_order_and_reports_errors(renderer, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("format = 2\n")
    items = [_gold(0), str(SCENES / "spot.toml"), str(bad), _gold(1)]
    results = list(render_many(items, size=(32, 32)))
    assert [s for s, _ in results] == items
    assert np.array_equal(results[0][1].color, renderer.render(_gold(0)).color)
    spot = load_scene(SCENES / "spot.toml").with_size(32, 32)
    assert np.array_equal(results[1][1].color, renderer.render(spot).color)
    assert isinstance(results[2][1], SceneError)
    assert str(results[2][1]) == f"{bad}: format: expected 1 (the only format version), got 2"
    assert np.array_equal(results[3][1].color, renderer.render(_gold(1)).color)


def test_render_many_takes_a_generator_on_workers_and_writes_files(tmp_path, renderer):
    def orbit():
        for i in range(5):
            yield _gold(i)

    results = list(render_many(orbit(), out_dir=tmp_path / "o", jobs=2))
    assert [type(r) for _, r in results] == [Written] * 5
    for i, (scene, written) in enumerate(results):
        assert written.outputs == (tmp_path / "o" / f"scene_{i:04d}.png",)
        assert np.array_equal(pixels(written.outputs[0]), renderer.render(scene).color)


def test_render_many_errors_survive_the_trip_from_a_worker(tmp_path):
    (tmp_path / "a.json").write_text('{"lights": [{"diffuse": [1, 2]}]}')
    with pytest.warns(RuntimeWarning, match="^jobs=2: 1 worker process, one per scene$") as w:
        [(_, err)] = list(render_many([str(tmp_path / "a.json")], jobs=2))
    assert w[0].filename == __file__  # the warning points at the caller's line
    assert isinstance(err, SceneError) and err.key == "lights[0].diffuse"
    assert err.file == str(tmp_path / "a.json")


def test_two_scenes_with_one_stem_do_not_overwrite(tmp_path, scene_dir):
    (tmp_path / "other").mkdir()
    twin = tmp_path / "other" / "spot.toml"
    shutil.copy(SCENES / "gold_sphere.toml", twin)
    res = run_cli(
        "render", str(scene_dir / "spot.toml"), str(twin), "--out-dir", str(tmp_path / "o")
    )
    assert res.returncode == 2
    assert res.stderr.splitlines() == [
        f"glsl-fixedfunc: error: {twin}: its outputs (spot.*) would replace those of "
        f"{scene_dir / 'spot.toml'}",
        "1 rendered, 1 failed",
    ]


def test_a_worker_that_dies_fails_its_scene_only(tmp_path):
    """A worker killed mid-batch: its scene is reported, a new worker takes over."""
    scenes = [_gold(i).with_size(256, 256) for i in range(24)]
    results = []
    for k, item in enumerate(render_many(scenes, jobs=2, keep_workers=False)):
        results.append(item)
        if k == 2:
            victim = multiprocessing.active_children()[0]
            os.kill(victim.pid, signal.SIGKILL)
    failed = [r for _, r in results if not hasattr(r, "color")]
    assert len(results) == 24 and len(failed) <= 1
    for err in failed:
        assert re.fullmatch(
            r"scene_00\d\d: the worker process died while rendering it "
            r"\(exit code -9: killed by SIGKILL\)",
            str(err),
        ), str(err)
    assert multiprocessing.active_children() == []


@pytest.mark.parametrize(
    "args, message",
    [
        (["a.toml", "b.toml"], "2 scenes need --out-dir DIR (-o takes one scene)"),
        (["a.toml", "-o", "x.png", "--out-dir", "d"], "-o and --out-dir do not go together"),
        (["a.toml", "--out-dir", "d", "--depth", "x.npy"], "--depth takes no file name"),
        (["a.toml", "-o", "x.png", "--depth"], "--depth needs a file name with -o (OUT.npy)"),
        (["a.toml", "-o", "x.png", "--jobs", "2"], "--jobs applies to --out-dir batches"),
        (["a.toml", "--out-dir", "d", "--jobs", "0"], "expected a whole number >= 1, got '0'"),
        (["a.toml", "--out-dir", "d", "--devices", "0,x"], "expected EGL device numbers"),
    ],
)
def test_options_that_do_not_go_together(args, message, capsys):
    with pytest.raises(SystemExit) if "expected" in message else _no_raise():
        code = main(["render", *args])
        assert code == 2
    assert message in capsys.readouterr().err


class _no_raise:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_empty_folder_is_an_error(tmp_path, capsys):
    assert main(["render", str(tmp_path), "--out-dir", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err == (
        f"glsl-fixedfunc: error: {tmp_path}: no *.toml or *.json scene files in this folder\n"
    )


def test_progress_bar_only_on_a_terminal(tmp_path):
    import io

    quiet = io.StringIO()
    bar = Progress(4, stream=quiet)  # a StringIO is not a terminal
    bar.update(None)
    bar.close()
    assert quiet.getvalue() == ""
    shown = io.StringIO()
    bar = Progress(4, stream=shown, enabled=True)
    for _ in range(4):
        bar.update(None)
    bar.close()
    assert shown.getvalue().startswith("\r[") and "4/4" in shown.getvalue()
    res = run_cli("render", str(SCENES / "spot.toml"), "--out-dir", str(tmp_path), "--size", SIZE)
    assert res.returncode == 0 and res.stderr == "1 rendered, 0 failed\n"


def test_progress_bar_on_a_pseudo_terminal(tmp_path):
    import pty

    leader, follower = pty.openpty()
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "glsl_fixedfunc", "render", str(SCENES / "spot.toml"),
             "--out-dir", str(tmp_path), "--size", SIZE],
            stderr=follower, stdout=subprocess.DEVNULL, cwd=ROOT, timeout=120,
        )  # fmt: skip
        os.close(follower)
        follower = -1
        text = b""
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:
                break
            if not chunk:
                break
            text += chunk
    finally:
        os.close(leader)
        if follower >= 0:
            os.close(follower)
    assert proc.returncode == 0
    assert b"[########################]  1/1" in text and b"1 rendered, 0 failed" in text


def test_device_selection(tmp_path, capsys):
    from glsl_fixedfunc.gl.devices import list_devices

    devices = list_devices()
    assert devices and devices[0].index == 0 and devices[0].renderer
    assert main(["info", "--devices"]) == 0
    assert capsys.readouterr().out.splitlines()[0] == devices[0].describe()
    n = len(devices)
    out = tmp_path / "x.png"
    assert main(["render", str(SCENES / "spot.toml"), "-o", str(out), "--device", str(n)]) == 3
    err = capsys.readouterr().err
    assert err.startswith(f"glsl-fixedfunc: error: cannot create an EGL context on device {n}:")
    assert not out.exists()


def test_devices_spread_over_workers(tmp_path, renderer):
    manifest = tmp_path / "m.jsonl"
    scenes = [str(SCENES / f"{n}.toml") for n in ("spot", "gold_sphere", "fog_linear")]
    args = ["render", *scenes, "--out-dir", str(tmp_path / "o"), "--size", SIZE, "--quiet"]
    assert main([*args, "--jobs", "2", "--devices", "0,0", "--manifest", str(manifest)]) == 0
    workers = {json.loads(x)["worker"] for x in manifest.read_text().splitlines()}
    assert workers <= {"local-0@device0", "local-1@device0"} and workers
    for s in scenes:
        name = Path(s).stem
        assert np.array_equal(pixels(tmp_path / "o" / f"{name}.png"), expected(renderer, name))


def test_scene_errors_pickle_with_their_fields():
    import pickle

    err = SceneFileError("", "cannot read the scene file", file="s.toml", detail="nope")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is SceneFileError and str(back) == str(err) and back.file == "s.toml"


def test_renderer_device_argument(renderer):
    from glsl_fixedfunc.render.renderer import Renderer

    with Renderer(device=0) as r:
        img = r.render(_gold(3))
    assert np.array_equal(img.color, renderer.render(_gold(3)).color)
    assert replace(_gold(3)) == _gold(3)


def test_skip_existing_sees_the_material_image_of_image_mesh():
    """image = "mesh": the MTL and map_Kd image trimesh resolved are inputs too."""
    from glsl_fixedfunc.batch.jobs import scene_inputs
    from glsl_fixedfunc.model.scene import Texture

    meshes = Path(__file__).resolve().parent.parent / "scenes" / "meshes"
    crate = str(meshes / "crate.obj")
    files = scene_inputs(Scene(objects=(Object(mesh=crate, texture=Texture(image="mesh")),)))
    assert files[0] == crate
    assert {os.path.basename(f) for f in files} == {"crate.obj", "crate.mtl", "crate.png"}
    assert scene_inputs(Scene(objects=(Object(mesh=crate),))) == [crate]


def test_plan_workers_caps_at_scenes_cores_and_memory(monkeypatch):
    from glsl_fixedfunc.batch import pool

    monkeypatch.setattr(pool, "cpu_count", lambda: 8)
    monkeypatch.setattr(pool, "available_memory", lambda: 2**30)
    assert pool.plan_workers(24, 2) == (2, "one per scene")
    assert pool.plan_workers(2, 10) == (2, None)
    assert pool.plan_workers(3, None) == (3, None)  # a generator: the count is not known
    assert pool.plan_workers(24, None) == (
        4, "what 1.0 GiB of available memory holds at 256 MiB a worker"
    )  # fmt: skip
    monkeypatch.setattr(pool, "available_memory", lambda: None)  # not readable: no limit
    assert pool.plan_workers(10000, None) == (8, "one per core (8 cores)")
    assert pool.plan_workers(24, 0) == (1, "one per scene")
    monkeypatch.setattr(pool, "available_memory", lambda: 2**20)  # less than one worker's
    assert pool.plan_workers(2, None)[0] == 1


def test_available_memory_reads_the_system():
    from glsl_fixedfunc.batch.pool import available_memory

    with open("/proc/meminfo") as f:
        line = next(x for x in f if x.startswith("MemAvailable:"))
    free = int(line.split()[1]) * 1024
    assert 0 < available_memory() <= free * 1.5


def test_jobs_24_for_two_scenes_starts_two_workers(monkeypatch, tmp_path, capsys):
    from glsl_fixedfunc.batch import pool

    monkeypatch.setattr(pool, "cpu_count", lambda: 8)
    started: list[int] = []
    start = pool._Pool._start

    def counted(self, slot):
        started.append(slot)
        return start(self, slot)

    monkeypatch.setattr(pool._Pool, "_start", counted)
    scenes = [str(SCENES / f"{n}.toml") for n in ("spot", "gold_sphere")]
    args = ["render", *scenes, "--out-dir", str(tmp_path), "--size", SIZE, "--jobs", "24"]
    assert main(args) == 0
    assert started == [0, 1]
    assert capsys.readouterr().err.splitlines() == [
        "glsl-fixedfunc: --jobs 24: 2 worker processes, one per scene",
        "2 rendered, 0 failed",
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gold_sphere.png", "spot.png"]


def test_render_many_warns_once_when_it_starts_fewer_workers(monkeypatch):
    from glsl_fixedfunc.batch import pool

    monkeypatch.setattr(pool, "cpu_count", lambda: 8)
    with pytest.warns(RuntimeWarning) as caught:
        results = list(render_many([_gold(0), _gold(1)], jobs=5))
    assert [str(w.message) for w in caught] == ["jobs=5: 2 worker processes, one per scene"]
    assert [type(r).__name__ for _, r in results] == ["Image", "Image"]


def _sized(folder: Path, name: str, size: int) -> str:
    """gold_sphere.toml as ``folder/name.toml``, drawn at size x size."""
    text = (SCENES / "gold_sphere.toml").read_text()
    assert "size = [512, 512]" in text
    (folder / f"{name}.toml").write_text(
        text.replace("size = [512, 512]", f"size = [{size}, {size}]")
    )
    return str(folder / f"{name}.toml")


def test_a_worker_killed_mid_scene_names_the_scene(tmp_path, capsys):
    """The worker rendering a large scene is killed: stderr names that scene."""
    (tmp_path / "s").mkdir()
    out, manifest = tmp_path / "o", tmp_path / "m.jsonl"
    scenes = [_sized(tmp_path / "s", "a", 32), _sized(tmp_path / "s", "big", 4096)]
    scenes += [_sized(tmp_path / "s", n, 32) for n in ("c", "d")]
    killed: list[str] = []

    def kill_the_second_worker() -> None:  # it holds big.toml (job 1) while a.png appears
        deadline = time.monotonic() + 120
        while not (out / "a.png").exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        for child in multiprocessing.active_children():
            if child.name == "glsl-fixedfunc local-1":
                os.kill(child.pid, signal.SIGKILL)
                killed.append(child.name)

    thread = threading.Thread(target=kill_the_second_worker)
    thread.start()
    try:
        code = main(["render", *scenes, "--out-dir", str(out), "--jobs", "2",
                     "--manifest", str(manifest)])  # fmt: skip
    finally:
        thread.join(timeout=130)
    assert killed == ["glsl-fixedfunc local-1"]
    message = (
        f"{scenes[1]}: the worker process died while rendering it (exit code -9: killed by SIGKILL)"
    )
    assert code == 2
    assert capsys.readouterr().err.splitlines() == [
        f"glsl-fixedfunc: error: {message}",
        "3 rendered, 1 failed",
    ]
    rows = [json.loads(x) for x in manifest.read_text().splitlines()]
    assert [(r["status"], r["error"]) for r in rows] == [
        ("rendered", None), ("failed", message), ("rendered", None), ("rendered", None)
    ]  # fmt: skip
    assert sorted(p.name for p in out.iterdir()) == ["a.png", "c.png", "d.png"]


SCRIPT_WITHOUT_GUARD = """\
from glsl_fixedfunc import Light, Object, Primitive, Scene, render_many

scene = Scene(objects=(Object(primitive=Primitive.make("icosphere")),), lights=(Light(),))
for _, image in render_many([scene.with_size(16, 16)] * 2, jobs=2):
    print(type(image).__name__)
"""


def test_a_script_without_the_main_guard_is_told_what_to_add(tmp_path):
    script = tmp_path / "batch.py"
    script.write_text(SCRIPT_WITHOUT_GUARD)
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         cwd=ROOT, timeout=120)  # fmt: skip
    assert res.returncode == 1 and res.stdout == ""
    assert res.stderr.splitlines()[-1] == (
        "glsl_fixedfunc.batch.pool.WorkerStartError: the worker processes cannot start: each "
        f"one imports {script}, which starts the batch again (worker processes are spawned, "
        'not forked): put the code that starts it under if __name__ == "__main__":'
    )
    assert res.stderr.count("Traceback") == 1  # the script's own; the workers print nothing
    assert "bootstrapping" not in res.stderr
    guarded = "def run():\n" + "".join(f"    {x}\n" for x in SCRIPT_WITHOUT_GUARD.splitlines())
    script.write_text(guarded + 'if __name__ == "__main__":\n    run()\n')
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         cwd=ROOT, timeout=120)  # fmt: skip
    assert (res.returncode, res.stdout) == (0, "Image\nImage\n"), res.stderr
