"""No output replaces an input of the same run: every output path (image, depth,
float, orbit frames, the batch's outputs and manifest, an export's and a
report's files) is checked against the run's inputs (scene files, mesh files
and the files trimesh resolved for them, texture images) and against the other
outputs, by real path and by inode, before anything is written; exit 2 naming
both, every file as it was."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import OutputError
from glsl_fixedfunc.output.collisions import Input, Output, check_separate, file_identity

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
SMALL = ["--size", "24x16"]
ERR = "glsl-fixedfunc: error: "


@pytest.fixture()
def crate(tmp_path: Path) -> Path:
    """A copy of the textured crate scene (OBJ + MTL + image, a texture image) as s.toml."""
    (tmp_path / "meshes").mkdir()
    for name in ("crate.obj", "crate.mtl", "crate.png", "dark_tiles.png"):
        shutil.copy(SCENES / "meshes" / name, tmp_path / "meshes" / name)
    shutil.copy(SCENES / "textured_crate.toml", tmp_path / "s.toml")
    return tmp_path


def _snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (links as where they point), by relative path."""
    return {
        str(p.relative_to(folder)): (b"-> " + os.fsencode(os.readlink(p)))
        if p.is_symlink()
        else p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() or p.is_symlink()
    }


def _fails(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert main(argv) == 2
    return capsys.readouterr().err.strip()


def _textured(folder: Path, name: str, image: str) -> Path:
    """A scene file ``name`` in ``folder`` drawing a plane textured with ``image``."""
    path = folder / name
    path.write_text(
        "format = 1\n"
        "[camera]\neye = [0.0, 0.0, 3.0]\n"
        "[[lights]]\nposition = [0.0, 0.0, 1.0, 0.0]\n"
        "[[objects]]\n"
        'primitive = { kind = "plane", size = 2.0, subdivisions = 1 }\n'
        f'texture = {{ image = "{image}" }}\n'
    )
    return path


# --------------------------------------------------------------------------
# render SCENE -o OUT
# --------------------------------------------------------------------------


@pytest.mark.parametrize("flag", ["--depth", "--float"])
def test_an_output_that_is_the_scene_file(crate, capsys, flag):
    before = _snapshot(crate)
    scene = str(crate / "s.toml")
    err = _fails(["render", scene, *SMALL, "-o", str(crate / "o.png"), flag, scene], capsys)
    assert err == (
        f"{ERR}{scene}: the output {flag} is the input scene file {scene}: "
        "give the output another path"
    )
    assert _snapshot(crate) == before  # the scene file as it was, no o.png, no temporary


def test_an_output_that_is_a_mesh_file(crate, capsys):
    before = _snapshot(crate)
    scene, mesh = str(crate / "s.toml"), str(crate / "meshes" / "crate.obj")
    err = _fails(["render", scene, *SMALL, "-o", str(crate / "o.png"), "--depth", mesh], capsys)
    assert err == (
        f"{ERR}{mesh}: the output --depth is the input mesh file {mesh} of {scene}: "
        "give the output another path"
    )
    assert _snapshot(crate) == before


def test_the_image_that_is_a_texture_image(crate, capsys):
    before = _snapshot(crate)
    scene, image = str(crate / "s.toml"), str(crate / "meshes" / "dark_tiles.png")
    err = _fails(["render", scene, *SMALL, "-o", image], capsys)
    assert err == (
        f"{ERR}{image}: the output -o is the input texture image {image} of {scene}: "
        "give the output another path"
    )
    assert _snapshot(crate) == before


@pytest.mark.parametrize("name", ["crate.mtl", "crate.png"])
def test_an_output_that_is_a_file_trimesh_resolved_for_the_mesh(crate, capsys, name):
    before = _snapshot(crate)
    scene, mesh = str(crate / "s.toml"), str(crate / "meshes" / "crate.obj")
    resolved = str(crate / "meshes" / name)
    err = _fails(["render", scene, *SMALL, "-o", str(crate / "o.png"), "--float", resolved], capsys)
    assert err == (
        f"{ERR}{resolved}: the output --float is the input file {resolved} of the mesh "
        f"{mesh}: give the output another path"
    )
    assert _snapshot(crate) == before


def test_a_symbolic_link_to_the_scene_file(crate, capsys):
    (crate / "link.npy").symlink_to("s.toml")
    before = _snapshot(crate)
    scene, link = str(crate / "s.toml"), str(crate / "link.npy")
    err = _fails(["render", scene, *SMALL, "-o", str(crate / "o.png"), "--depth", link], capsys)
    assert err == (
        f"{ERR}{link}: the output --depth is the input scene file {scene}: "
        "give the output another path"
    )
    assert _snapshot(crate) == before
    assert (crate / "link.npy").is_symlink()


def test_a_symbolic_link_to_the_folder_of_the_mesh(crate, capsys):
    (crate / "linked").symlink_to("meshes", target_is_directory=True)
    before = _snapshot(crate)
    scene, mesh = str(crate / "s.toml"), str(crate / "meshes" / "crate.obj")
    through = str(crate / "linked" / "crate.obj")
    err = _fails(["render", scene, *SMALL, "-o", str(crate / "o.png"), "--depth", through], capsys)
    assert err == (
        f"{ERR}{through}: the output --depth is the input mesh file {mesh} of {scene}: "
        "give the output another path"
    )
    assert _snapshot(crate) == before


def test_a_hard_link_to_a_texture_image(crate, capsys):
    image = crate / "meshes" / "dark_tiles.png"
    os.link(image, crate / "other.png")
    before = _snapshot(crate)
    scene = str(crate / "s.toml")
    err = _fails(["render", scene, *SMALL, "-o", str(crate / "other.png")], capsys)
    assert err == (
        f"{ERR}{crate / 'other.png'}: the output -o is the input texture image {image} of "
        f"{scene}: give the output another path"
    )
    assert _snapshot(crate) == before


def test_two_outputs_one_file_through_a_link(crate, capsys):
    (crate / "o.png").write_bytes(b"the old picture")
    (crate / "link.npy").symlink_to("o.png")
    before = _snapshot(crate)
    out, link = str(crate / "o.png"), str(crate / "link.npy")
    err = _fails(["render", str(crate / "s.toml"), *SMALL, "-o", out, "--float", link], capsys)
    assert err == (
        f"{ERR}{link}: the output --float is the same file as the output -o {out}: "
        "give each output its own path"
    )
    assert _snapshot(crate) == before


def test_separate_outputs_are_written(crate):
    outs = [crate / "o.png", crate / "o.depth.npy", crate / "o.float.npy"]
    argv = ["render", str(crate / "s.toml"), *SMALL, "-o", str(outs[0])]
    assert main([*argv, "--depth", str(outs[1]), "--float", str(outs[2])]) == 0
    assert all(p.is_file() for p in outs)


# --------------------------------------------------------------------------
# render SCENE --orbit N
# --------------------------------------------------------------------------


def test_an_orbit_frame_that_is_a_texture_image(tmp_path, capsys):
    shutil.copy(SCENES / "meshes" / "dark_tiles.png", tmp_path / "frame1.png")
    scene = str(_textured(tmp_path, "s.toml", "frame1.png"))
    before = _snapshot(tmp_path)
    pattern, frame = str(tmp_path / "frame%d.png"), str(tmp_path / "frame1.png")
    err = _fails(["render", scene, *SMALL, "--orbit", "3", "-o", pattern], capsys)
    assert err == (
        f"{ERR}{frame}: the output -o (frame 1) is the input texture image {frame} of {scene}: "
        "give the output another path"
    )
    assert _snapshot(tmp_path) == before  # neither frame0.png nor frame2.png


def test_a_refused_orbit_makes_no_folder(tmp_path, capsys):
    shutil.copy(SCENES / "meshes" / "dark_tiles.png", tmp_path / "t1.png")
    scene = str(_textured(tmp_path, "s.toml", "t1.png"))
    before = _snapshot(tmp_path)
    pattern = str(tmp_path / "new" / ".." / "t%d.png")  # frame 1 is t1.png
    frame = pattern % 1
    err = _fails(["render", scene, *SMALL, "--orbit", "2", "-o", pattern], capsys)
    assert err == (
        f"{ERR}{frame}: the output -o (frame 1) is the input texture image "
        f"{tmp_path / 't1.png'} of {scene}: give the output another path"
    )
    assert _snapshot(tmp_path) == before
    assert not (tmp_path / "new").exists()  # the frames' folder is made only after the check


def test_an_orbit_gif_that_is_the_scene_file(tmp_path, capsys):
    scene = str(_textured(tmp_path, "s.gif", "t.png"))
    shutil.copy(SCENES / "meshes" / "dark_tiles.png", tmp_path / "t.png")
    before = _snapshot(tmp_path)
    err = _fails(["render", scene, *SMALL, "--orbit", "2", "-o", scene], capsys)
    assert err == (
        f"{ERR}{scene}: the output -o is the input scene file {scene}: give the output another path"
    )
    assert _snapshot(tmp_path) == before


# --------------------------------------------------------------------------
# render SCENES --out-dir DIR
# --------------------------------------------------------------------------


def _two_scenes(folder: Path) -> tuple[str, str]:
    a = folder / "a.toml"
    shutil.copy(SCENES / "gold_sphere.toml", a)
    b = folder / "b.toml"
    shutil.copy(SCENES / "gold_sphere.toml", b)
    return str(a), str(b)


def test_a_manifest_that_is_a_scene_of_the_batch(tmp_path, capsys):
    a, b = _two_scenes(tmp_path)
    before = _snapshot(tmp_path)
    out = str(tmp_path / "O")
    err = _fails(["render", a, b, *SMALL, "--out-dir", out, "--manifest", a, "--quiet"], capsys)
    assert err == (
        f"{ERR}{a}: the output --manifest is the input scene file {a}: give the output another path"
    )
    assert _snapshot(tmp_path) == before
    assert not (tmp_path / "O").exists()  # not even the output folder was made


def test_a_manifest_that_is_an_output_of_the_batch(tmp_path, capsys):
    a, b = _two_scenes(tmp_path)
    before = _snapshot(tmp_path)
    out = str(tmp_path / "O")
    manifest = os.path.join(out, "b.png")
    argv = ["render", a, b, *SMALL, "--out-dir", out, "--manifest", manifest, "--quiet"]
    err = _fails(argv, capsys)
    assert err == (
        f"{ERR}{manifest}: the output --manifest is the same file as the output image "
        f"{manifest} of {b}: give each output its own path"
    )
    assert _snapshot(tmp_path) == before
    assert not (tmp_path / "O").exists()


def test_a_manifest_that_is_a_depth_output_of_the_batch(tmp_path, capsys):
    a, b = _two_scenes(tmp_path)
    (tmp_path / "O").mkdir()
    manifest = os.path.join(str(tmp_path / "O"), "a.depth.npy")
    argv = [
        "render", a, b, *SMALL, "--out-dir", str(tmp_path / "O"), "--depth",
        "--manifest", manifest, "--quiet",
    ]  # fmt: skip
    err = _fails(argv, capsys)
    assert err == (
        f"{ERR}{manifest}: the output --manifest is the same file as the output depth "
        f"{manifest} of {a}: give each output its own path"
    )
    assert list((tmp_path / "O").iterdir()) == []


def test_a_manifest_that_is_a_mesh_file_of_a_scene(crate, capsys):
    a, _ = _two_scenes(crate)
    scene, mesh = str(crate / "s.toml"), str(crate / "meshes" / "crate.obj")
    before = _snapshot(crate)
    argv = ["render", a, scene, *SMALL, "--out-dir", str(crate / "O"), "--manifest", mesh]
    err = _fails([*argv, "--quiet"], capsys)
    assert err == (
        f"{ERR}{mesh}: the output --manifest is the input mesh file {mesh} of {scene}: "
        "give the output another path"
    )
    assert _snapshot(crate) == before


def test_an_output_of_one_scene_that_is_the_texture_of_another(tmp_path, capsys):
    (tmp_path / "O").mkdir()
    shutil.copy(SCENES / "meshes" / "dark_tiles.png", tmp_path / "O" / "b.png")
    a = str(_textured(tmp_path, "a.toml", "O/b.png"))
    b = str(tmp_path / "b.toml")
    shutil.copy(SCENES / "gold_sphere.toml", b)
    before = _snapshot(tmp_path)
    out = str(tmp_path / "O")
    err = _fails(["render", a, b, *SMALL, "--out-dir", out, "--quiet"], capsys)
    image = os.path.join(out, "b.png")
    assert err == (
        f"{ERR}{image}: the output image of {b} is the input texture image {image} of {a}: "
        "give the output another path"
    )
    assert _snapshot(tmp_path) == before  # no O/a.png either


def test_a_batch_output_that_trimesh_resolved_fails_that_scene_only(crate, capsys):
    # crate.toml's outputs are meshes/crate.png: the image its MTL names, known
    # once the mesh is loaded; that scene fails, the other is rendered
    shutil.copy(crate / "s.toml", crate / "crate.toml")
    a, _ = _two_scenes(crate)
    before = _snapshot(crate / "meshes")
    meshes = str(crate / "meshes")
    argv = ["render", a, str(crate / "crate.toml"), *SMALL, "--out-dir", meshes, "--quiet"]
    assert main(argv) == 2
    image, mesh = os.path.join(meshes, "crate.png"), os.path.join(meshes, "crate.obj")
    assert capsys.readouterr().err.splitlines() == [
        f"{ERR}{image}: the output image of {crate / 'crate.toml'} is the input file {image} "
        f"of the mesh {mesh}: give the output another path",
        "1 rendered, 1 failed",
    ]
    after = _snapshot(crate / "meshes")
    assert after.pop("a.png")[:8] == b"\x89PNG\r\n\x1a\n"
    assert after == before


# --------------------------------------------------------------------------
# export and compare --out
# --------------------------------------------------------------------------


def test_an_export_file_that_is_a_texture_image(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    texture = tmp_path / "out" / "object0.texture.png"
    shutil.copy(SCENES / "meshes" / "dark_tiles.png", texture)
    scene = str(_textured(tmp_path, "s.toml", "out/object0.texture.png"))
    before = _snapshot(tmp_path)
    out = str(tmp_path / "out")
    err = _fails(["export", scene, "--target", "glsl330", "--out", out], capsys)
    shown = os.path.join(out, "object0.texture.png")
    assert err == (
        f"{ERR}{shown}: the output --out is the input texture image {texture} of {scene}: "
        "give the output another path"
    )
    assert _snapshot(tmp_path) == before


def test_an_export_file_that_is_the_scene_file(tmp_path, capsys):
    shutil.copy(SCENES / "meshes" / "dark_tiles.png", tmp_path / "t.png")
    scene = str(_textured(tmp_path, "README.md", "t.png"))
    before = _snapshot(tmp_path)
    err = _fails(["export", scene, "--target", "webgl2", "--out", str(tmp_path)], capsys)
    assert err == (
        f"{ERR}{scene}: the output --out is the input scene file {scene}: "
        "give the output another path"
    )
    assert _snapshot(tmp_path) == before


def test_a_report_file_that_is_a_texture_image(tmp_path, capsys):
    texture = tmp_path / "diff.png"
    shutil.copy(SCENES / "meshes" / "dark_tiles.png", texture)
    scene = str(_textured(tmp_path, "s.toml", "diff.png"))
    before = _snapshot(tmp_path)
    argv = ["compare", scene, "--against", "reference", *SMALL, "--out", str(tmp_path)]
    err = _fails(argv, capsys)
    assert err == (
        f"{ERR}{texture}: the output --out is the input texture image {texture} of {scene}: "
        "give the output another path"
    )
    assert _snapshot(tmp_path) == before


def test_a_report_file_that_trimesh_resolved_is_refused_before_writing(crate, capsys):
    # the crate's MTL names diff.png: known once compare has loaded the mesh,
    # refused by write_report before the report's first file
    meshes = crate / "meshes"
    (meshes / "crate.png").rename(meshes / "diff.png")
    mtl = (meshes / "crate.mtl").read_text()
    assert "crate.png" in mtl
    (meshes / "crate.mtl").write_text(mtl.replace("crate.png", "diff.png"))
    before = _snapshot(crate)
    scene = str(crate / "s.toml")
    argv = ["compare", scene, "--against", "reference", *SMALL, "--out", str(meshes)]
    err = _fails(argv, capsys)
    diff, mesh = os.path.join(str(meshes), "diff.png"), str(meshes / "crate.obj")
    assert err == (
        f"{ERR}{diff}: the output --out is the input file {diff} of the mesh {mesh}: "
        "give the output another path"
    )
    assert _snapshot(crate) == before  # no ours.png, no reference.png


# --------------------------------------------------------------------------
# The check itself
# --------------------------------------------------------------------------


def test_file_identity_folds_dot_dot_links_and_hard_links(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "a").write_bytes(b"a")
    os.link(tmp_path / "a", tmp_path / "hard")
    (tmp_path / "soft").symlink_to("a")
    same = [tmp_path / "a", tmp_path / "sub" / ".." / "a", tmp_path / "hard", tmp_path / "soft"]
    assert len({file_identity(p) for p in same}) == 1
    assert file_identity(tmp_path / "missing") == file_identity(tmp_path / "sub" / ".." / "missing")
    assert file_identity(tmp_path / "missing") != file_identity(tmp_path / "a")


def test_check_separate_names_the_first_collision_only_and_writes_nothing(tmp_path):
    (tmp_path / "in.png").write_bytes(b"input")
    inputs = [Input(str(tmp_path / "in.png"), "texture image", "s.toml")]
    outputs = [
        Output(str(tmp_path / "x.png"), "-o"),
        Output(str(tmp_path / "in.png"), "--depth"),
        Output(str(tmp_path / "x.png"), "--float"),
    ]
    with pytest.raises(OutputError) as e:
        check_separate(outputs, inputs)
    assert str(e.value) == (
        f"{tmp_path / 'in.png'}: the output --depth is the input texture image "
        f"{tmp_path / 'in.png'} of s.toml: give the output another path"
    )
    check_separate(outputs[:1], inputs)  # no collision: no error
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.png"]
