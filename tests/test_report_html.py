"""report.html is self-contained: moved away from its PNG files and opened in
headless Chromium (Debian's chromium-headless-shell, `--screenshot`), it shows the
three images where they belong, the heatmap's legend, labels with units and the
notes."""

from __future__ import annotations

import os
import re
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.verify.exported import find_browser

SHOWN = 192  # CSS pixels per image for a 64 x 64 scene (report.page)

SCENE = """format = 1
[output]
size = [64, 64]
background = [0.0, 0.0, 1.0, 1.0]
[[lights]]
position = [0.13, 0.57, 0.81, 0.0]
spot_direction = [-0.13, -0.57, -0.81]
spot_cutoff = 30.0
[materials.matte]
diffuse = [0.2, 0.2, 0.2, 1.0]
specular = [0.6, 0.6, 0.6, 1.0]
shininess = 0.0
[[objects]]
primitive = { kind = "icosphere", subdivisions = 2 }
material = "matte"
"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """The report of a scene where ours and Mesa differ (a known departure), with a
    pure blue background; report.html alone, moved into another folder."""
    folder = tmp_path_factory.mktemp("report")
    scene = folder / "blue.toml"
    scene.write_text(SCENE)
    assert main(["compare", str(scene), "--against", "legacy", "--out", str(folder / "out")]) == 1
    for name in ("ours.png", "reference.png", "diff.png", "report.html"):
        assert (folder / "out" / name).is_file(), name
    moved = folder / "moved"
    moved.mkdir()
    shutil.copy(folder / "out" / "report.html", moved / "report.html")
    return moved / "report.html"


def test_the_page_refers_to_no_file(report):
    page = report.read_text()
    sources = re.findall(r'<img[^>]*\ssrc="([^"]*)"', page)
    assert len(sources) == 3
    assert all(s.startswith("data:image/png;base64,") for s in sources)
    assert "href=" not in page and "url(" not in page


def test_the_page_speaks_plainly(report):
    text = re.sub(r"<[^>]+>", " ", report.read_text().split("<body>", 1)[1])
    for raw in ("None", "True", "False", "max_lsb", "share_over_1", "psnr_db", "coverage_diff"):
        assert raw not in text, raw
    for label in (
        "Largest difference",
        "Pixels more than 1 LSB off",
        "Pixels covered in one image only",
        "64 × 64 pixels",
        "Heatmap scale, LSB",
        "Mesa 22.3 departs from the specification: shininess 0 with a spot or attenuated light",
        "lights[0].spot_cutoff = 30",
        "Against Mesa with shininess 1e-06 for 0: largest difference 0 LSB",
    ):
        assert label in text, label
    assert re.search(r"Largest difference\s+\d+ LSB", text)
    assert re.search(r"PSNR \(RGB\)\s+[\d.]+ dB", text)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) of the runs of True in a 1-D mask, end exclusive."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def test_chromium_draws_the_three_images(report, tmp_path):
    browser = find_browser()
    if browser is None and os.environ.get("GLSL_FIXEDFUNC_REQUIRE_BROWSER"):
        pytest.fail("no headless Chromium, and GLSL_FIXEDFUNC_REQUIRE_BROWSER is set (CI)")
    if browser is None:
        pytest.skip(
            "no headless Chromium: scripts/system-deps.sh installs Debian's "
            "chromium-headless-shell (apt-get install chromium-headless-shell)"
        )
    shot = tmp_path / "shot.png"
    subprocess.run(
        [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--window-size=1200,900",
            f"--screenshot={shot}",
            report.as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    px = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    r, g, b = px[..., 0], px[..., 1], px[..., 2]

    # ours and Mesa's: the scene's blue background around a grey sphere, side by side
    blue = (r < 40) & (g < 40) & (b > 215)
    columns = _runs(blue.sum(axis=0) >= 3)
    assert len(columns) == 2, columns
    for start, end in columns:
        assert abs((end - start) - SHOWN) <= 3, columns
    rows = _runs(blue.sum(axis=1) >= 3)
    assert len(rows) == 1 and abs((rows[0][1] - rows[0][0]) - SHOWN) <= 3, rows
    top, bottom = rows[0]
    for start, end in columns:  # the sphere inside each: grey, not blue, not white
        inner = px[top + SHOWN // 3 : bottom - SHOWN // 3, start + SHOWN // 3 : end - SHOWN // 3]
        spread = inner.max(axis=2) - inner.min(axis=2)
        assert (spread < 12).mean() > 0.9 and 40 < inner.mean() < 240

    # the heatmap: right of them, in the same rows, black or red-to-yellow, never white
    band = px[top:bottom, columns[1][1] :]
    heat = band[..., 2] < 60  # black, red, orange, yellow; the page's white has b = 255
    diff_columns = _runs(heat.mean(axis=0) > 0.9)
    assert diff_columns, "no heatmap drawn"
    start, end = max(diff_columns, key=lambda c: c[1] - c[0])
    assert abs((end - start) - SHOWN) <= 3, diff_columns
    diff = band[:, start:end]
    yellow = (diff[..., 0] > 200) & (diff[..., 1] > 200) & (diff[..., 2] < 60)
    black = diff.max(axis=2) < 20
    assert yellow.mean() > 0.2 and black.mean() > 0.2  # differences inside, equal outside

    # the legend under the images: its magenta swatch (coverage) and yellow (>= 8 LSB)
    below = px[bottom:]
    magenta = (below[..., 0] > 230) & (below[..., 1] < 30) & (below[..., 2] > 230)
    assert magenta.sum() >= 100
