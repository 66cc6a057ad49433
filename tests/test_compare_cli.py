"""`glsl-fixedfunc compare`: figures, files, JSON, exit status."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.output.image import Image as RImage
from glsl_fixedfunc.verify.compare import compare, figures, passes

ROOT = Path(__file__).resolve().parent.parent


def test_compare_against_legacy_writes_the_report(tmp_path, capsys):
    out = tmp_path / "report"
    code = main(
        ["compare", str(ROOT / "scenes" / "spot.toml"), "--against", "legacy",
         "--out", str(out), "--size", "96x96", "--json"]
    )  # fmt: skip
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["against"] == "legacy" and data["passed"] is True
    assert data["max_lsb"] <= 1 and data["coverage_diff"] == 0
    for key in ("share_over_1", "share_over_2", "mean_lsb", "psnr_db", "pixels"):
        assert key in data
    for name in ("ours.png", "reference.png", "diff.png", "report.html"):
        assert (out / name).is_file()
    assert Image.open(out / "diff.png").size == (96, 96)
    page = (out / "report.html").read_text()
    assert "PASS" in page and "ours.png" in page and "reference.png" in page


def test_compare_exits_1_over_tolerance_and_notes_phong(tmp_path, capsys):
    scene = ROOT / "scenes" / "shading_modes.toml"
    code = main(["compare", str(scene), "--against", "legacy", "--size", "180x64"])
    text = capsys.readouterr().out
    assert code == 1
    assert "FAIL" in text and "phong has no fixed-function equivalent" in text


def test_figures_by_hand():
    a = np.zeros((2, 2, 4), np.uint8)
    b = a.copy()
    b[0, 0, 0] = 3  # one pixel 3 LSB off
    b[0, 1, 1] = 1  # one pixel 1 LSB off
    da = np.full((2, 2), 0.5, np.float32)
    db = da.copy()
    db[1, 1] = 1.0  # one pixel covered only in the first image
    f = figures(RImage(a, da), RImage(b, db))
    assert f.max_lsb == 3
    assert f.share_over_1 == 0.25 and f.share_over_2 == 0.25
    assert f.mean_lsb == (3 + 1) / 16
    assert f.coverage_diff == 1 and f.pixels == 4 and f.covered == 4
    mse = (9 + 1) / 12
    assert abs(f.psnr_db - 10 * np.log10(255**2 / mse)) < 1e-9


def test_shares_are_taken_over_the_covered_pixels():
    """Ten pixels, two covered (one in each image); one of those 3 LSB off, and
    a background pixel 5 LSB off, which counts in the largest difference only."""
    a = np.zeros((2, 5, 4), np.uint8)
    b = a.copy()
    da = np.ones((2, 5), np.float32)
    db = da.copy()
    da[0, 0] = 0.5
    db[0, 1] = 0.5
    b[0, 0, 2] = 3
    b[1, 4, 0] = 5
    f = figures(RImage(a, da), RImage(b, db))
    assert f.pixels == 10 and f.covered == 2 and f.coverage_diff == 2
    assert f.share_over_1 == 0.5 and f.share_over_2 == 0.5
    assert f.max_lsb == 5


def test_two_empty_images_are_no_agreement():
    """Identical images with nothing covered: no share, and no pass."""
    a = np.zeros((3, 3, 4), np.uint8)
    depth = np.ones((3, 3), np.float32)
    f = figures(RImage(a, depth), RImage(a.copy(), depth.copy()))
    assert f.covered == 0 and f.max_lsb == 0 and f.coverage_diff == 0
    assert math.isnan(f.share_over_1) and math.isnan(f.share_over_2)
    assert f.as_dict()["share_over_1"] is None
    assert not passes(np.zeros((3, 3), np.int16), covered=depth < 1.0)
    assert passes(np.zeros((3, 3), np.int16), covered=depth <= 1.0)


AWAY = """format = 1
[output]
size = [48, 48]
[camera]
eye = [0.0, 0.0, 3.0]
target = [0.0, 0.0, 6.0]
[[lights]]
position = [1.0, 1.0, 1.0, 0.0]
[[objects]]
primitive = { kind = "icosphere", subdivisions = 2 }
"""


@pytest.mark.parametrize("against", ["legacy", "reference"])
def test_a_scene_behind_the_camera_fails(tmp_path, capsys, against):
    """The camera looks away from the sphere: both sides draw the background
    alone, bit for bit alike, and the comparison fails."""
    path = tmp_path / "away.toml"
    path.write_text(AWAY)
    cmp = compare(load_scene(path), against)
    assert not (cmp.ours.depth < 1.0).any() and not (cmp.reference.depth < 1.0).any()
    assert np.array_equal(cmp.ours.color, cmp.reference.color)
    assert cmp.figures.covered == 0 and not cmp.passed
    code = main(["compare", str(path), "--against", against])
    text = capsys.readouterr().out
    assert code == 1
    assert "FAIL" in text and "neither image covers a pixel: nothing to compare" in text


@pytest.mark.parametrize("command", ["render", "compare"])
@pytest.mark.parametrize(
    ("size", "message"),
    [
        ("12by3", "expected WIDTHxHEIGHT (e.g. 512x512), got '12by3'"),
        ("0x4", "expected a width and height >= 1, got '0x4'"),
    ],
)
def test_both_commands_read_size_with_the_one_parser(capsys, command, size, message):
    """render and compare take --size through glsl_fixedfunc.model.sizes (compare
    imported the command line's own parser before)."""
    with pytest.raises(SystemExit) as e:
        main([command, str(ROOT / "scenes" / "gold_sphere.toml"), "--size", size])
    assert e.value.code == 2
    assert f"argument --size: {message}" in capsys.readouterr().err
