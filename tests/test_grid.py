"""Pictures side by side: grid() and render --shading flat,gouraud,phong, cell for
cell equal to the renders on their own, the labels in their bands."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image as PILImage

import glsl_fixedfunc
from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import UsageError
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.output.grid import BACKGROUND, GAP, label_height
from glsl_fixedfunc.output.image import Image

SCENE_TOML = """format = 1
[output]
size = [48, 36]
[camera]
eye = [0.0, 0.0, 3.0]
[[lights]]
position = [0.6, 0.8, 1.0, 0.0]
[[objects]]
primitive = { kind = "icosphere", subdivisions = 1 }
material = { diffuse = [0.8, 0.5, 0.2, 1.0], specular = [1.0, 1.0, 1.0, 1.0], shininess = 40.0 }
"""
MODES = ("flat", "gouraud", "phong")


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENE_TOML)
    return path


@pytest.fixture
def renders(renderer, scene_file):
    scene = load_scene(scene_file)
    return [renderer.render(scene.with_shading(m)) for m in MODES]


def cell(color: np.ndarray, k: int, cols: int, w: int, h: int, cell_h: int, top: int = 0):
    x0, y0 = (k % cols) * (w + GAP), (k // cols) * (cell_h + GAP)
    return color[y0 + top : y0 + top + h, x0 : x0 + w]


def test_cells_are_the_renders_and_labels_are_drawn(renders) -> None:
    g = glsl_fixedfunc.grid(renders, labels=MODES, columns=2)
    w, h = renders[0].size
    band = label_height()
    assert isinstance(g, Image)
    assert g.size == (2 * w + GAP, 2 * (h + band) + GAP)
    assert len({r.color.tobytes() for r in renders}) == 3  # the modes differ
    for k, r in enumerate(renders):
        np.testing.assert_array_equal(cell(g.color, k, 2, w, h, h + band), r.color)
        np.testing.assert_array_equal(cell(g.depth, k, 2, w, h, h + band), r.depth)
        label = cell(g.color, k, 2, w, band, h + band, top=h)
        ink = (label[..., :3] < 128).all(axis=-1)
        assert 10 < ink.sum() < ink.size // 2  # dark text on the white band
    empty = cell(g.color, 3, 2, w, h + band, h + band)  # the fourth place: background
    assert (empty == BACKGROUND).all() and g.camera is None
    png = PILImage.open(__import__("io").BytesIO(g._repr_png_()))
    assert png.size == g.size


def test_labels_above_and_over(renders) -> None:
    w, h = renders[0].size
    band = label_height()
    above = glsl_fixedfunc.grid(renders, labels=MODES, label_position="above")
    assert above.size == (3 * w + 2 * GAP, h + band)
    for k, r in enumerate(renders):
        np.testing.assert_array_equal(cell(above.color, k, 3, w, h, h + band, top=band), r.color)
    over = glsl_fixedfunc.grid(renders, labels=MODES, label_position="over")
    assert over.size == (3 * w + 2 * GAP, h)
    for k, r in enumerate(renders):
        c = cell(over.color, k, 3, w, h, h)
        changed = (c != r.color).any(axis=-1)
        assert changed[:band].sum() > 10  # the label, on the cell's top rows
        assert not changed[band:].any()  # the rest as rendered
    plain = glsl_fixedfunc.grid(renders)
    for k, r in enumerate(renders):
        np.testing.assert_array_equal(cell(plain.color, k, 3, w, h, h), r.color)


def test_command_line_one_cell_per_mode(renders, scene_file, tmp_path) -> None:
    out = tmp_path / "grid.png"
    assert main(["render", str(scene_file), "--shading", "flat,gouraud,phong", "-o", str(out)]) == 0
    with PILImage.open(out) as f:
        got = np.asarray(f.convert("RGBA"))
    np.testing.assert_array_equal(got, glsl_fixedfunc.grid(renders, labels=MODES).color)


@pytest.mark.parametrize("value", ["flat,goraud", "flat,,phong", "phong,phong"])
def test_a_bad_shading_list(scene_file, tmp_path, capsys, value) -> None:
    out = tmp_path / "grid.png"
    with pytest.raises(SystemExit) as e:
        main(["render", str(scene_file), "--shading", value, "-o", str(out)])
    assert e.value.code == 2 and not out.exists()
    assert capsys.readouterr().err.splitlines()[-1] == (
        "glsl-fixedfunc render: error: argument --shading: expected flat, gouraud, phong or "
        "auto, or several of them once each separated by commas (flat,gouraud,phong), "
        f"got {value!r}"
    )


def test_several_modes_refused_with_batches_and_depth(scene_file, tmp_path, capsys) -> None:
    args = ["render", str(scene_file), "--shading", "flat,phong"]
    assert main([*args, "--out-dir", str(tmp_path / "d")]) == 2
    assert capsys.readouterr().err == (
        "glsl-fixedfunc: error: --shading with several modes draws one scene side by side: "
        "give it -o, not --out-dir\n"
    )
    assert main([*args, "-o", str(tmp_path / "g.png"), "--depth", str(tmp_path / "d.npy")]) == 2
    assert "do not go with several --shading modes" in capsys.readouterr().err
    assert not (tmp_path / "g.png").exists() and not (tmp_path / "d").exists()


def test_bad_grids(renders) -> None:
    small = np.zeros((4, 4, 4), np.uint8)
    cases = [
        (lambda: glsl_fixedfunc.grid([]), "images: expected at least one image, got none"),
        (
            lambda: glsl_fixedfunc.grid([renders[0], small]),
            "images[1]: expected images of one size, 48x36 as images[0], got 4x4",
        ),
        (
            lambda: glsl_fixedfunc.grid(renders, labels=["a"]),
            "labels: expected one label per image (3), got 1",
        ),
        (
            lambda: glsl_fixedfunc.grid(renders, columns=0),
            "columns: expected a whole number >= 1, got 0",
        ),
        (
            lambda: glsl_fixedfunc.grid(renders, labels=MODES, label_position="left"),
            "label_position: expected one of below, above, over, got 'left'",
        ),
    ]
    for make, message in cases:
        with pytest.raises(UsageError) as e:
            make()
        assert str(e.value) == message


def test_arrays_rgb_and_rgba(renders) -> None:
    rgb = renders[0].color[..., :3].copy()
    g = glsl_fixedfunc.grid([rgb, renders[1].color], labels=["a", "b"])
    w, h = renders[0].size
    np.testing.assert_array_equal(g.color[:h, :w, :3], rgb)
    assert (g.color[:h, :w, 3] == 255).all()
    np.testing.assert_array_equal(g.color[:h, w + GAP :], renders[1].color)
    assert (g.depth == 1).all()  # arrays carry no depth
