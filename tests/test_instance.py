"""output.instance: the 1-based index of the object drawn at each pixel, exact
(never blended), single-sampled, with MSAA (sample 0's, as the depth) and with the
post filter, checked against closed forms of squares drawn with an orthographic
camera and against the depth each object alone gives."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image as PILImage

from glsl_fixedfunc import Camera, Object, Output, Primitive, Scene
from glsl_fixedfunc.cli import main
from glsl_fixedfunc.model.loader import load_scene

SIZE = (48, 40)
HALF = 1.0  # the orthographic view: x in [-HALF * aspect, ..], y in [-HALF, HALF]


def _matrix(angle: float, dx: float, dy: float, z: float) -> tuple:
    """Rotation by ``angle`` degrees about z, then translation (row-major)."""
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    return ((c, -s, 0.0, dx), (s, c, 0.0, dy), (0.0, 0.0, 1.0, z), (0.0, 0.0, 0.0, 1.0))


SQUARES = (  # (side, angle, dx, dy, z): the second in front of the first where they overlap
    (1.0, 20.0, -0.25, 0.1, 0.0),
    (0.8, -35.0, 0.3, -0.15, 0.5),
)


def squares_scene(**output) -> Scene:
    objects = tuple(
        Object(
            primitive=Primitive.make("plane", size=side),
            lighting=False,
            color=(1.0, 0.2 * i, 0.5, 1.0),
            matrix=_matrix(angle, dx, dy, z),
        )
        for i, (side, angle, dx, dy, z) in enumerate(SQUARES)
    )
    aspect = SIZE[0] / SIZE[1]
    camera = Camera(
        eye=(0.0, 0.0, 3.0),
        projection="ortho",
        ortho=(-HALF * aspect, HALF * aspect, -HALF, HALF),
        near=1.0,
        far=5.0,
    )
    return Scene(objects=objects, camera=camera, output=Output(size=SIZE, **output))


def inside(side: float, angle: float, dx: float, dy: float, margin: float) -> np.ndarray:
    """Closed form: whether each pixel center lies inside the square by more
    than ``margin`` (negative: within -margin of it), row 0 at the top."""
    w, h = SIZE
    aspect = w / h
    x = ((2 * (np.arange(w) + 0.5) / w - 1) * HALF * aspect)[None, :] - dx
    y = ((1 - 2 * (np.arange(h) + 0.5) / h) * HALF)[:, None] - dy
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    u, v = c * x + s * y, -s * x + c * y  # into the square's own axes
    return np.maximum(abs(u), abs(v)) < side / 2 - margin


def expected(margin: float) -> tuple[np.ndarray, np.ndarray]:
    """The index where every pixel is sure (``margin`` from each edge), and the
    mask of those sure pixels."""
    ids = np.zeros(SIZE[::-1], np.uint16)
    sure = np.ones(SIZE[::-1], bool)
    for k, (side, angle, dx, dy, _) in enumerate(SQUARES, start=1):
        inner = inside(side, angle, dx, dy, margin)
        outer = inside(side, angle, dx, dy, -margin)
        ids[inner] = k  # later squares are in front
        sure &= inner | ~outer | (ids == len(SQUARES))
    # a pixel near an edge of the back square but inside the front one is sure
    front = SQUARES[-1]
    sure |= inside(front[0], front[1], front[2], front[3], margin)
    return ids, sure


PIXEL = 2 * HALF / SIZE[1]


def test_not_asked_for_gives_none_and_the_same_color(renderer):
    plain = renderer.render(squares_scene())
    asked = renderer.render(squares_scene(instance=True))
    assert plain.instance is None
    assert asked.instance is not None and asked.instance.dtype == np.uint16
    assert asked.instance.shape == SIZE[::-1]
    np.testing.assert_array_equal(plain.color, asked.color)
    np.testing.assert_array_equal(plain.depth, asked.depth)


def test_single_sampled_against_the_closed_form_and_the_colors(renderer):
    image = renderer.render(squares_scene(instance=True))
    ids, sure = expected(PIXEL)
    np.testing.assert_array_equal(image.instance[sure], ids[sure])
    assert sure.mean() > 0.8
    # every pixel: the object whose color it has (each square's color is its own)
    for k, obj in enumerate(squares_scene().objects, start=1):
        rgba = np.round(np.array(obj.color) * 255).astype(np.uint8)
        np.testing.assert_array_equal(image.instance == k, (image.color == rgba).all(axis=2))
    assert set(np.unique(image.instance)) == {0, 1, 2}


def test_blending_never_blends_the_index(renderer):
    scene = squares_scene(instance=True)
    front = replace(
        scene.objects[1],
        color=(0.0, 1.0, 0.0, 0.5),
        blend=True,
        blend_src_rgb="src_alpha",
        blend_dst_rgb="one_minus_src_alpha",
    )
    image = renderer.render(replace(scene, objects=(scene.objects[0], front)))
    ids, sure = expected(PIXEL)
    np.testing.assert_array_equal(image.instance[sure], ids[sure])
    assert set(np.unique(image.instance)) == {0, 1, 2}


@pytest.mark.parametrize("samples", [2, 4])
def test_msaa_takes_sample_0_as_the_depth_does(renderer, samples):
    """Each square alone at its own constant depth: a pixel's resolved depth is
    sample 0's, so it names the object covering sample 0, which the index must be."""
    image = renderer.render(squares_scene(instance=True, samples=samples))
    depths = []
    for obj in squares_scene().objects:
        alone = renderer.render(replace(squares_scene(), objects=(obj,)))
        depths.append(alone.depth[alone.depth < 1.0][0])
    assert depths[0] != depths[1]
    want = np.zeros(SIZE[::-1], np.uint16)
    for k, d in enumerate(depths, start=1):
        want[image.depth == d] = k
    assert set(np.unique(image.depth)) <= {1.0, *depths}
    np.testing.assert_array_equal(image.instance, want)
    # the color at edges is a mean of samples; the index is still only 0, 1 or 2
    edges = (image.color[..., :3] != np.round(np.array([1.0, 0.0, 0.5]) * 255)).any(axis=2)
    assert edges.any()
    ids, sure = expected(PIXEL)
    np.testing.assert_array_equal(image.instance[sure], ids[sure])


def test_post_filter_gives_the_unfiltered_index(renderer):
    plain = renderer.render(squares_scene(instance=True))
    post = renderer.render(squares_scene(instance=True, antialias="post"))
    assert not np.array_equal(plain.color, post.color)  # the filter changed edges
    np.testing.assert_array_equal(post.instance, plain.instance)


def test_outlines_and_points_write_their_index(renderer):
    scene = squares_scene(instance=True)
    outline = replace(scene.objects[0], polygon_mode_front="line", polygon_mode_back="line")
    image = renderer.render(replace(scene, objects=(outline, scene.objects[1])))
    drawn = (image.color[..., :3] != 0).any(axis=2)
    np.testing.assert_array_equal(image.instance != 0, drawn)
    assert 0 < (image.instance == 1).sum() < inside(*SQUARES[0][:4], 0.0).sum() / 2


def test_scene_file_and_command_line(tmp_path, renderer):
    path = tmp_path / "two.toml"
    path.write_text(
        """format = 1
[output]
size = [24, 20]
instance = true
[camera]
eye = [0.0, 0.0, 3.0]
[[objects]]
primitive = { kind = "plane", size = 1.0 }
lighting = false
[[objects]]
primitive = { kind = "icosphere", radius = 0.3 }
lighting = false
"""
    )
    scene = load_scene(path)
    assert scene.output.instance
    image = renderer.render(scene)
    assert set(np.unique(image.instance)) == {0, 1, 2}
    out = tmp_path / "ids.png"
    assert main(["render", str(path), "-o", str(tmp_path / "c.png"), "--instance", str(out)]) == 0
    with PILImage.open(out) as png:
        assert png.mode in ("I;16", "I;16B", "I")
        np.testing.assert_array_equal(np.asarray(png).astype(np.uint16), image.instance)
    # the flag alone asks for it, the file need not
    path.write_text(path.read_text().replace("instance = true\n", ""))
    assert not load_scene(path).output.instance
    again = tmp_path / "ids2.png"
    assert main(["render", str(path), "-o", str(tmp_path / "d.png"), "--instance", str(again)]) == 0
    with PILImage.open(again) as png:
        np.testing.assert_array_equal(np.asarray(png).astype(np.uint16), image.instance)


@pytest.mark.parametrize(
    ("mask", "seen"), [((False,) * 4, False), ((False, True, False, False), True)]
)
def test_an_object_that_writes_no_color_writes_no_index(renderer, mask, seen):
    scene = squares_scene(instance=True)
    front = replace(scene.objects[1], color_mask=mask)
    image = renderer.render(replace(scene, objects=(scene.objects[0], front)))
    ids, sure = expected(PIXEL)
    if not seen:  # the back square keeps its index where the front one covers it
        ids[ids == 2] = 0
        ids[inside(*SQUARES[0][:4], PIXEL) & (ids == 0)] = 1
        sure &= inside(*SQUARES[0][:4], PIXEL) | ~inside(*SQUARES[0][:4], -PIXEL)
    np.testing.assert_array_equal(image.instance[sure], ids[sure])
    assert (2 in image.instance) == seen


def test_several_modes_refuse_the_flag_and_a_batch_names_the_file(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text('format = 1\n[[objects]]\nprimitive = { kind = "plane" }\n')
    ids = str(tmp_path / "ids.png")
    out = str(tmp_path / "o.png")
    assert main(["render", str(path), "--out-dir", str(tmp_path / "d"), "--instance", ids]) == 2
    assert (
        capsys.readouterr()
        .err.strip()
        .endswith(
            "--instance takes no file name with --out-dir: the outputs are named "
            "DIR/<stem>.instance.png"
        )
    )
    assert main(["render", str(path), "-o", out, "--shading", "flat,phong", "--instance", ids]) == 2
    assert main(["render", str(path), "-o", out, "--instance", str(tmp_path / "ids.npy")]) != 0
    assert main(["render", str(path), "-o", out, "--instance"]) == 2
    assert (
        capsys.readouterr()
        .err.strip()
        .endswith(
            "--instance: give the file to write (a batch, with --out-dir, names it "
            "DIR/<stem>.instance.png)"
        )
    )
    assert not (tmp_path / "ids.png").exists() and not (tmp_path / "d").exists()


def _two_objects(tmp_path, name):
    path = tmp_path / name
    path.write_text(
        """format = 1
[output]
size = [32, 24]
[camera]
eye = [0.0, 0.4, 3.0]
[[lights]]
position = [1.0, 1.0, 1.0, 0.0]
[[objects]]
primitive = { kind = "plane", size = 1.5 }
[[objects]]
primitive = { kind = "icosphere", radius = 0.4 }
"""
    )
    return path


def test_a_batch_writes_every_scenes_index_and_normals(tmp_path, renderer):
    """--out-dir with --instance and --normals: <stem>.instance.png (16-bit) and
    <stem>.normal.npy / .normal.png, the same arrays the scene gives rendered alone."""
    from glsl_fixedfunc.output.image import normal_map_values

    a, b = _two_objects(tmp_path, "a.toml"), _two_objects(tmp_path, "b.toml")
    out = tmp_path / "out"
    assert main(["render", str(a), str(b), "--out-dir", str(out), "--instance", "--quiet"]) == 0
    scene = load_scene(a)
    alone = renderer.render(
        replace(scene, output=replace(scene.output, instance=True, normal=True))
    )
    for stem in ("a", "b"):
        with PILImage.open(out / f"{stem}.instance.png") as png:
            np.testing.assert_array_equal(np.asarray(png).astype(np.uint16), alone.instance)
        assert not (out / f"{stem}.normal.npy").exists()
    npy = tmp_path / "npy"
    assert main(["render", str(a), "--out-dir", str(npy), "--normals", "--quiet"]) == 0
    np.testing.assert_array_equal(np.load(npy / "a.normal.npy"), alone.normal)
    png_dir = tmp_path / "png"
    assert main(["render", str(a), "--out-dir", str(png_dir), "--normals", "png", "--quiet"]) == 0
    with PILImage.open(png_dir / "a.normal.png") as png:
        np.testing.assert_array_equal(np.asarray(png), normal_map_values(alone.normal))


def test_an_orbit_writes_each_views_index_normals_and_depth(tmp_path, renderer):
    """--orbit with numbered patterns for --instance, --normals and --depth: frame k
    holds what the k-th view of glsl_fixedfunc.orbit gives rendered alone."""
    from glsl_fixedfunc import orbit

    path = _two_objects(tmp_path, "s.toml")
    args = ["render", str(path), "--orbit", "3", "-o", str(tmp_path / "f" / "%02d.png")]
    args += ["--instance", str(tmp_path / "m" / "%02d.png")]
    args += ["--normals", str(tmp_path / "n" / "%02d.npy")]
    args += ["--depth", str(tmp_path / "d" / "%02d.npy")]
    assert main(args) == 0
    scene = load_scene(path)
    scene = replace(scene, output=replace(scene.output, instance=True, normal=True))
    for k, view in enumerate(orbit(scene, 3)):
        image = renderer.render(view)
        with PILImage.open(tmp_path / "m" / f"{k:02d}.png") as png:
            np.testing.assert_array_equal(np.asarray(png).astype(np.uint16), image.instance)
        np.testing.assert_array_equal(np.load(tmp_path / "n" / f"{k:02d}.npy"), image.normal)
        np.testing.assert_array_equal(np.load(tmp_path / "d" / f"{k:02d}.npy"), image.depth)
        with PILImage.open(tmp_path / "f" / f"{k:02d}.png") as png:
            np.testing.assert_array_equal(np.asarray(png.convert("RGBA")), image.color)
    bad = ["render", str(path), "--orbit", "3", "-o", str(tmp_path / "x.gif")]
    assert main([*bad, "--instance", str(tmp_path / "one.png")]) == 2
    assert not (tmp_path / "x.gif").exists()


def test_the_manifest_records_each_objects_pixels_and_box(tmp_path, renderer):
    import json

    path = tmp_path / "squares.toml"
    path.write_text(
        f"""format = 1
[output]
size = [{SIZE[0]}, {SIZE[1]}]
instance = true
[camera]
eye = [0.0, 0.0, 3.0]
[[objects]]
primitive = {{ kind = "plane", size = 1.0 }}
lighting = false
[[objects]]
primitive = {{ kind = "icosphere", radius = 0.3 }}
lighting = false
[[objects]]
primitive = {{ kind = "plane", size = 1.0 }}
lighting = false
matrix = [[1, 0, 0, 9], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
"""
    )
    ids = renderer.render(load_scene(path)).instance
    manifest = tmp_path / "m.jsonl"
    out = tmp_path / "out"
    assert main(["render", str(path), "--out-dir", str(out), "--manifest", str(manifest)]) == 0
    (line,) = [json.loads(t) for t in manifest.read_text().splitlines()]
    objects = line["objects"]
    assert [o["index"] for o in objects] == [1, 2, 3]
    for o in objects[:2]:
        ys, xs = np.nonzero(ids == o["index"])
        assert o["pixels"] == len(xs) > 0
        assert o["bbox"] == [xs.min(), ys.min(), xs.max(), ys.max()]
    assert objects[2] == {"index": 3, "pixels": 0, "bbox": None}  # out of view
    assert sum(o["pixels"] for o in objects) == (ids != 0).sum()
