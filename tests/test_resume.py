"""Resuming a batch from its manifest (``--skip-existing --manifest FILE``,
batch/resume.py): scenes whose recorded inputs and outputs are unchanged are
skipped without being parsed; a changed scene file, mesh, texture image,
material file or output is rendered again; a missing or corrupt manifest falls
back to the check by modification times."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from glsl_fixedfunc.batch import jobs, resume
from glsl_fixedfunc.cli import main

SCENES = Path(__file__).resolve().parent.parent / "scenes"
SIZE = "24x20"


@pytest.fixture
def batch(tmp_path):
    """Two scene files, one primitive and one with a mesh (its MTL and material
    image) and a texture image; rendered once, the inputs aged behind the outputs."""
    folder = tmp_path / "scenes"
    (folder / "meshes").mkdir(parents=True)
    shutil.copy(SCENES / "gold_sphere.toml", folder)
    shutil.copy(SCENES / "textured_crate.toml", folder)
    for name in ("crate.obj", "crate.mtl", "crate.png", "dark_tiles.png"):
        shutil.copy(SCENES / "meshes" / name, folder / "meshes")
    for p in folder.rglob("*"):
        if p.is_file():
            st = p.stat()
            os.utime(p, ns=(st.st_atime_ns, st.st_mtime_ns - 100 * 10**9))
    out, manifest = tmp_path / "out", tmp_path / "m.jsonl"
    args = ["render", str(folder), "--out-dir", str(out), "--size", SIZE, "--quiet"]
    assert main([*args, "--manifest", str(manifest)]) == 0
    return folder, out, manifest, args


def _statuses(args, manifest) -> dict[str, str]:
    assert main([*args, "--skip-existing", "--manifest", str(manifest)]) == 0
    lines = [json.loads(x) for x in manifest.read_text().splitlines()]
    return {Path(x["scene"]).stem: x["status"] for x in lines}


@pytest.fixture
def parses(monkeypatch):
    """How many scenes the batch parsed (jobs.prepare counted)."""
    count = [0]
    real = jobs.prepare

    def counted(scene):
        count[0] += 1
        return real(scene)

    monkeypatch.setattr(jobs, "prepare", counted)
    return count


def test_the_manifest_records_the_stamps_of_inputs_and_outputs(batch):
    folder, out, manifest, _ = batch
    lines = {Path(x["scene"]).stem: x for x in map(json.loads, manifest.read_text().splitlines())}
    crate = lines["textured_crate"]
    names = [os.path.basename(p) for p, _, _ in crate["inputs"]]
    assert names == ["textured_crate.toml", "crate.obj", "crate.mtl", "crate.png", "dark_tiles.png"]
    for path, size, mtime in crate["inputs"] + crate["output_stamps"]:
        st = os.stat(path)
        assert (size, mtime) == (st.st_size, st.st_mtime_ns)
    assert [p for p, _, _ in crate["output_stamps"]] == crate["outputs"]
    assert [p for p, _, _ in lines["gold_sphere"]["inputs"]] == [str(folder / "gold_sphere.toml")]


def test_an_unchanged_batch_is_skipped_without_parsing(batch, parses):
    _, _, manifest, args = batch
    assert _statuses(args, manifest) == {"gold_sphere": "skipped", "textured_crate": "skipped"}
    assert parses[0] == 0
    assert _statuses(args, manifest) == {"gold_sphere": "skipped", "textured_crate": "skipped"}
    assert parses[0] == 0  # the skipped lines keep their stamps for the next run


@pytest.mark.parametrize(
    "changed",
    ["textured_crate.toml", "meshes/crate.obj", "meshes/crate.mtl", "meshes/crate.png",
     "meshes/dark_tiles.png"],
)  # fmt: skip
def test_a_changed_input_is_rendered_again(batch, parses, changed):
    folder, _, manifest, args = batch
    os.utime(folder / changed)  # newer than the outputs
    assert _statuses(args, manifest) == {"gold_sphere": "skipped", "textured_crate": "rendered"}
    assert parses[0] == 1
    assert _statuses(args, manifest) == {"gold_sphere": "skipped", "textured_crate": "skipped"}
    assert parses[0] == 1


def test_a_change_of_size_alone_is_seen(batch, parses):
    folder, _, manifest, args = batch
    scene = folder / "gold_sphere.toml"
    st = scene.stat()
    scene.write_text(scene.read_text() + "\n# edited\n")
    os.utime(scene, ns=(st.st_atime_ns, st.st_mtime_ns))  # the old time put back
    statuses = _statuses(args, manifest)
    assert parses[0] == 1  # parsed again; by time alone it is still older than its image
    assert statuses == {"gold_sphere": "skipped", "textured_crate": "skipped"}


def test_a_changed_or_missing_output_is_rendered_again(batch, parses):
    _, out, manifest, args = batch
    (out / "gold_sphere.png").unlink()
    os.utime(out / "textured_crate.png", ns=(0, 10**9))  # older than its inputs
    assert _statuses(args, manifest) == {"gold_sphere": "rendered", "textured_crate": "rendered"}
    assert parses[0] == 2
    assert (out / "gold_sphere.png").is_file()


@pytest.mark.parametrize("manifest_text", [None, "not json\n", '{"scene": 1}\n', "[1, 2]\n"])
def test_a_missing_or_corrupt_manifest_falls_back_to_the_usual_check(batch, parses, manifest_text):
    folder, _, manifest, args = batch
    if manifest_text is None:
        manifest.unlink()
    else:
        manifest.write_text(manifest_text)
    assert resume.read_previous(manifest) is None
    os.utime(folder / "meshes" / "crate.obj")
    assert _statuses(args, manifest) == {"gold_sphere": "skipped", "textured_crate": "rendered"}
    assert parses[0] == 2  # both parsed: the check by modification times


def test_other_options_or_a_scene_not_in_the_manifest_take_the_usual_path(batch, parses):
    folder, _, manifest, args = batch
    shutil.copy(SCENES / "spot.toml", folder)
    statuses = _statuses(args, manifest)
    assert statuses["spot"] == "rendered" and parses[0] == 1
    depth = [*args, "--depth", "--skip-existing", "--manifest", str(manifest)]
    assert main(depth) == 0  # other outputs than recorded: parsed, the depth files written
    assert parses[0] == 4
    lines = [json.loads(x) for x in manifest.read_text().splitlines()]
    assert {x["status"] for x in lines} == {"rendered"}


def test_a_failed_scene_is_tried_again(batch, parses):
    folder, _, manifest, args = batch
    (folder / "bad.toml").write_text("format = 1\n[[lights]]\nspot_cutoff = 95.0\n")
    assert main([*args, "--skip-existing", "--manifest", str(manifest)]) == 2
    assert main([*args, "--skip-existing", "--manifest", str(manifest)]) == 2
    assert parses[0] == 2  # bad.toml both times; the others from the manifest
