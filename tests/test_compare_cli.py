"""`glsl-fixedfunc compare`: figures, files, JSON, exit status."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from PIL import Image

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.output.image import Image as RImage
from glsl_fixedfunc.verify.compare import figures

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
    assert f.coverage_diff == 1 and f.pixels == 4
    mse = (9 + 1) / 12
    assert abs(f.psnr_db - 10 * np.log10(255**2 / mse)) < 1e-9
