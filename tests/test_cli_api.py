"""The command line for new users: --version, help everywhere, depth kinds, image
formats, turntables."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest
from PIL import Image as PILImage

import glsl_fixedfunc
from glsl_fixedfunc import orbit
from glsl_fixedfunc.cli import build_parser, main
from glsl_fixedfunc.model.loader import load_scene

SCENE = """
[output]
size = [40, 32]
[camera]
eye = [0.0, 0.8, 3.0]
[[lights]]
position = [1.0, 1.0, 1.0, 0.0]
[[objects]]
primitive = { kind = "box", extents = [1.0, 0.6, 0.3] }
material = { diffuse = [0.8, 0.5, 0.2, 1.0] }
"""


@pytest.fixture
def scene_file(tmp_path: Path) -> Path:
    f = tmp_path / "box.toml"
    f.write_text(SCENE)
    return f


def test_version(capsys) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"glsl-fixedfunc {glsl_fixedfunc.__version__}\n"


def test_every_option_has_help() -> None:
    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    missing = []
    for name, command in {"": parser, **sub.choices}.items():
        for action in command._actions:
            if action.help == argparse.SUPPRESS or isinstance(action, argparse._HelpAction):
                continue
            if not action.help:
                missing.append(f"{name} {'/'.join(action.option_strings) or action.dest}")
    assert missing == []
    assert {"render", "compare", "stability", "bench", "info", "agreement"} <= set(sub.choices)


def test_depth_kinds(renderer, scene_file, tmp_path) -> None:
    image = renderer.render(load_scene(scene_file))
    for kind, expected in (("window", image.depth), ("eye", image.eye_depth)):
        out = tmp_path / f"{kind}.npy"
        assert main(["render", str(scene_file), "-o", str(tmp_path / "a.png"), "--depth",
                     str(out), "--depth-kind", kind]) == 0  # fmt: skip
        np.testing.assert_array_equal(np.load(out), expected)
    eye = np.load(tmp_path / "eye.npy")
    assert eye.max() > 2.0 and (eye[image.depth == 1.0] == 0).all()


def test_jpeg_by_suffix_and_a_refused_suffix(scene_file, tmp_path, capsys) -> None:
    assert main(["render", str(scene_file), "-o", str(tmp_path / "a.jpg")]) == 0
    with PILImage.open(tmp_path / "a.jpg") as f:
        assert f.format == "JPEG" and f.size == (40, 32)
    kept = tmp_path / "a.tga2"
    kept.write_bytes(b"old")
    assert main(["render", str(scene_file), "-o", str(kept)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"glsl-fixedfunc: error: {kept}: expected an image file name Pillow")
    assert kept.read_bytes() == b"old"


def test_orbit_writes_numbered_frames_and_a_gif(renderer, scene_file, tmp_path) -> None:
    pattern = tmp_path / "frames" / "%03d.png"  # the folder is made
    assert main(["render", str(scene_file), "--orbit", "4", "-o", str(pattern)]) == 0
    names = sorted(p.name for p in (tmp_path / "frames").iterdir())
    assert names == ["000.png", "001.png", "002.png", "003.png"]
    views = list(orbit(load_scene(scene_file), 4, (0, 1, 0)))
    for k, view in enumerate(views):
        with PILImage.open(tmp_path / "frames" / f"{k:03d}.png") as f:
            np.testing.assert_array_equal(np.asarray(f), renderer.render(view).color)
    first, second = (renderer.render(v).color for v in views[:2])
    assert not np.array_equal(first, second)  # the camera moved

    gif = tmp_path / "turntable.gif"
    assert main(["render", str(scene_file), "--orbit", "4", "--fps", "10", "-o", str(gif)]) == 0
    with PILImage.open(gif) as f:
        assert f.format == "GIF" and f.n_frames == 4 and f.info["duration"] == 100
        f.seek(1)
        rgb = np.asarray(f.convert("RGB")).astype(int)
    assert np.abs(rgb - second[..., :3]).mean() < 4  # a palette of the same picture


def test_orbit_refuses_a_single_image(scene_file, tmp_path, capsys) -> None:
    assert main(["render", str(scene_file), "--orbit", "4", "-o", str(tmp_path / "a.png")]) == 2
    assert (
        "with --orbit, expected an animated .gif or a numbered pattern" in capsys.readouterr().err
    )
    assert not (tmp_path / "a.png").exists()
