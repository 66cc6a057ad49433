"""The WebGL 2 page shows its image at the page's origin: a headless Chromium
screenshot of ``index.html`` at the canvas's size (``--window-size=W,H``) is the
image the page itself reads back for ``#dump``."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glsl_fixedfunc.export import export_scene
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.verify.exported import (
    BROWSER_FLAGS,
    agreement,
    browser_images,
    find_browser,
)

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def browser() -> str:
    found = find_browser()
    if found is None and os.environ.get("GLSL_FIXEDFUNC_REQUIRE_BROWSER"):
        pytest.fail("no headless Chromium, and GLSL_FIXEDFUNC_REQUIRE_BROWSER is set (CI)")
    if found is None:
        pytest.skip("no headless Chromium (scripts/system-deps.sh installs it)")
    return found


def _screenshot(browser: str, page: Path, size: tuple[int, int], folder: Path) -> np.ndarray:
    """The page as Chromium shows it in a window of ``size`` (width, height) CSS
    pixels at one device pixel per CSS pixel, as an (H, W, 4) uint8 array.

    The browser comparison's flags but for ``--disable-gpu-compositing``: with
    Chromium's software compositor the screenshot of a WebGL canvas is up to
    5 LSB darker in some rows at some sizes (measured: gold_sphere at 97 x 61
    and 97 x 55, rows 48 and below; not at 97 x 60, 97 x 62 or 512 x 512), while
    ``toDataURL`` is the same in every window; the compositor on SwiftShader
    shows the canvas's bytes."""
    shot = folder / "shot.png"
    width, height = size
    flags = [f for f in BROWSER_FLAGS if f != "--disable-gpu-compositing"]
    subprocess.run(
        [
            browser,
            *flags,
            f"--user-data-dir={folder / 'profile'}",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            f"--window-size={width},{height}",
            f"--screenshot={shot}",
            page.as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    with Image.open(shot) as im:
        return np.asarray(im.convert("RGBA"))


CASES = (
    ("spot", None),  # square, 512 x 512
    ("textured_crate", None),  # 512 x 384, textured
    ("gold_sphere", (97, 61)),  # odd, small
)


def test_a_screenshot_at_the_canvas_size_is_the_dump_image(browser, tmp_path):
    """Measured with Debian's chromium-headless-shell on SwiftShader: bit for bit in
    all three. Before the page set its margins to 0 the body's 1em margin moved
    the canvas by 14 pixels: spot's screenshot was up to 102 LSB off on 26% of
    its pixels. Asserted with the browser comparison's tolerance
    (test_export.py: at most 0.17% of pixels more than 2 LSB off)."""
    scenes, pages = [], []
    for name, size in CASES:
        scene = load_scene(ROOT / "scenes" / f"{name}.toml")
        if size is not None:
            scene = scene.with_size(*size)
        assert scene.output.background[3] == 1.0  # opaque: the page's color cannot show
        written = export_scene(scene, "webgl2", tmp_path / name)
        scenes.append(scene)
        pages.append(next(p for p in written if p.name == "index.html"))
    dumps = browser_images(pages)
    for (name, _), scene, page, dump in zip(CASES, scenes, pages, dumps, strict=True):
        width, height = scene.output.size
        assert dump.shape == (height, width, 4), name
        assert dump[..., :3].std() > 10, name  # something was drawn
        folder = tmp_path / f"{name}-shot"
        folder.mkdir()
        shot = _screenshot(browser, page, (width, height), folder)
        assert shot.shape == dump.shape, (name, shot.shape)
        f = agreement(dump, shot, scene.output.background)
        assert f["coverage_differs"] == 0, (name, f)
        assert f["over_2"] <= 0.0017, (name, f)
