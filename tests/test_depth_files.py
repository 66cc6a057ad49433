"""Depth as datasets store it: 16-bit PNGs of millimetres, the distance along each
pixel's ray, from one render, the command line and batches, against closed forms."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from PIL import Image as PILImage

from glsl_fixedfunc import Camera, Object, Output, Primitive, Scene, render_many
from glsl_fixedfunc.batch.jobs import BatchOptions
from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import OutputError
from glsl_fixedfunc.output.image import depth_png_values

DIST, FOVY, NEAR, FAR = 2.5, 50.0, 0.5, 10.0
SIZE = (40, 30)

SCENE_TOML = f"""format = 1
[output]
size = [{SIZE[0]}, {SIZE[1]}]
[camera]
eye = [0.0, 0.0, {DIST}]
fovy = {FOVY}
near = {NEAR}
far = {FAR}
[[objects]]
primitive = {{ kind = "plane", size = 2.0 }}
lighting = false
"""


def plane_scene(camera: Camera) -> Scene:
    """A 2 x 2 plane in z = 0 facing the camera at distance DIST."""
    plane = Object(primitive=Primitive.make("plane", size=2.0), lighting=False)
    return Scene(objects=(plane,), camera=camera, output=Output(size=SIZE))


def perspective() -> Camera:
    return Camera(eye=(0, 0, DIST), fovy=FOVY, near=NEAR, far=FAR)


def ray_lengths() -> np.ndarray:
    """The closed form: through the pixel center (x, y) in NDC, gluPerspective's ray
    runs along (x tan(fovy/2) aspect, y tan(fovy/2), -1); it meets the plane at eye
    depth DIST, so its length there is DIST times that vector's norm."""
    w, h = SIZE
    t = math.tan(math.radians(FOVY) / 2)
    x = (2 * (np.arange(w) + 0.5) / w - 1)[None, :] * t * w / h
    y = (1 - 2 * (np.arange(h) + 0.5) / h)[:, None] * t
    return DIST * np.sqrt(x**2 + y**2 + 1)


@pytest.fixture
def scene_toml(tmp_path):
    path = tmp_path / "plane.toml"
    path.write_text(SCENE_TOML)
    return path


def read_png16(path) -> np.ndarray:
    with PILImage.open(path) as f:
        assert (f.format, f.mode, f.size) == ("PNG", "I;16", SIZE)
        return np.asarray(f).astype(np.int64)


def test_distance_along_the_ray_of_a_plane_perspective(renderer) -> None:
    image = renderer.render(plane_scene(perspective()))
    drawn = image.depth < 1.0
    assert 0 < drawn.sum() < drawn.size
    expected = ray_lengths()
    dist = image.depth_of("distance")
    assert dist.dtype == np.float32 and (dist[~drawn] == 0).all()
    np.testing.assert_allclose(dist[drawn], expected[drawn], rtol=2e-5)
    assert dist[drawn].max() > 1.1 * DIST  # the corners' rays are longer than the axis


def test_distance_of_a_sphere_perspective(renderer) -> None:
    """A unit sphere at the origin: the ray from the eye at (0, 0, DIST) along the unit
    direction u meets it at t = b - sqrt(b^2 - (DIST^2 - 1)), b = DIST * (-u_z)."""
    sphere = Object(primitive=Primitive.make("uv_sphere", radius=1.0, rings=64, segments=128))
    scene = Scene(objects=(sphere,), camera=perspective(), output=Output(size=SIZE))
    image = renderer.render(scene)
    w, h = SIZE
    t = math.tan(math.radians(FOVY) / 2)
    x = np.broadcast_to((2 * (np.arange(w) + 0.5) / w - 1)[None, :] * t * w / h, (h, w))
    y = np.broadcast_to((1 - 2 * (np.arange(h) + 0.5) / h)[:, None] * t, (h, w))
    u = np.stack([x, y, -np.ones((h, w))], -1)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    b = DIST * -u[..., 2]
    disc = b**2 - (DIST**2 - 1)
    inside = disc > 0.05  # away from the silhouette, where the tessellation decides
    exact = b - np.sqrt(np.where(inside, disc, 0))
    drawn = image.depth < 1.0
    assert inside.sum() > 100 and drawn[inside].all()
    # the tessellated sphere lies inside the exact one by at most 1 - cos(pi/64)
    err = image.ray_distance[inside] - exact[inside]
    assert err.min() > -1e-4 and err.max() < 2e-3


def test_distance_is_eye_depth_for_ortho(renderer) -> None:
    cam = Camera(eye=(0, 0, DIST), projection="ortho", ortho=(-1.5, 1.5, -1, 1), near=NEAR)
    image = renderer.render(plane_scene(cam))
    drawn = image.depth < 1.0
    np.testing.assert_allclose(image.ray_distance[drawn], DIST, rtol=1e-5)
    np.testing.assert_array_equal(image.ray_distance, image.eye_depth)


def test_depth_png_eye_millimetres_and_scale(scene_toml, tmp_path) -> None:
    out, a = tmp_path / "d.png", str(tmp_path / "a.png")
    assert main(["render", str(scene_toml), "-o", a, "--depth", str(out)]) == 0
    mm = read_png16(out)
    drawn = mm > 0
    assert 0 < drawn.sum() < drawn.size
    assert (mm[drawn] == 2500).all()  # eye depth 2.5 units = 2500 mm
    assert main(["render", str(scene_toml), "-o", a, "--depth", str(out),
                 "--depth-scale", "0.1"]) == 0  # fmt: skip
    tenths = read_png16(out)
    assert (tenths[drawn] == 25000).all() and (tenths[~drawn] == 0).all()


def test_depth_png_distance(scene_toml, tmp_path) -> None:
    out = tmp_path / "d.png"
    assert main(["render", str(scene_toml), "-o", str(tmp_path / "a.png"), "--depth", str(out),
                 "--depth-kind", "distance"]) == 0  # fmt: skip
    mm = read_png16(out)
    drawn = mm > 0
    expected = np.rint(ray_lengths() * 1000)
    assert np.abs(mm[drawn] - expected[drawn]).max() <= 1
    assert len(np.unique(mm[drawn])) > 20  # not one value: the rays differ


def test_depth_png_clipped_with_one_warning(scene_toml, tmp_path, capsys) -> None:
    out = tmp_path / "d.png"
    assert main(["render", str(scene_toml), "-o", str(tmp_path / "a.png"), "--depth", str(out),
                 "--depth-scale", "0.01"]) == 0  # fmt: skip
    mm = read_png16(out)
    drawn = mm > 0
    assert (mm[drawn] == 65535).all()  # 250000 units of 0.01 mm do not fit
    err = capsys.readouterr().err
    assert err == (
        f"glsl-fixedfunc: warning: {out}: {drawn.sum()} pixels deeper than 0.65535 scene "
        "units (65535 x 0.01 mm) clipped to 65535; a larger --depth-scale keeps them\n"
    )


def test_depth_png_refuses_window_depth_and_writes_nothing(scene_toml, tmp_path, capsys) -> None:
    out, a = tmp_path / "d.png", tmp_path / "a.png"
    out.write_bytes(b"old")
    code = main(["render", str(scene_toml), "-o", str(a), "--depth", str(out),
                 "--depth-kind", "window"])  # fmt: skip
    assert code == 2 and out.read_bytes() == b"old" and not a.exists()
    assert capsys.readouterr().err == (
        f"glsl-fixedfunc: error: --depth-kind window: a 16-bit depth PNG (--depth {out}) "
        "holds eye or distance in millimetres; write window depth to .npy\n"
    )
    with pytest.raises(SystemExit) as e:
        main(["render", str(scene_toml), "-o", str(a), "--depth-scale", "0"])
    assert e.value.code == 2
    assert "--depth-scale: expected millimetres per unit > 0, got '0'" in capsys.readouterr().err


def test_npy_depth_stays_float_scene_units(scene_toml, tmp_path) -> None:
    out = tmp_path / "d.npy"
    assert main(["render", str(scene_toml), "-o", str(tmp_path / "a.png"), "--depth", str(out),
                 "--depth-kind", "distance"]) == 0  # fmt: skip
    d = np.load(out)
    drawn = d > 0
    assert d.dtype == np.float32
    np.testing.assert_allclose(d[drawn], ray_lengths()[drawn], rtol=2e-5)


def test_batch_depth_png(scene_toml, tmp_path) -> None:
    out_dir = tmp_path / "out"
    assert main(["render", str(scene_toml), "--out-dir", str(out_dir), "--depth", "png",
                 "--depth-scale", "0.1", "--quiet"]) == 0  # fmt: skip
    mm = read_png16(out_dir / "plane.depth.png")
    assert set(np.unique(mm)) == {0, 25000}
    code = main(["render", str(scene_toml), "--out-dir", str(out_dir), "--depth", "x.png"])
    assert code == 2


def test_render_many_depth_png(renderer, tmp_path) -> None:
    scene = plane_scene(perspective())
    image = renderer.render(scene)
    ((_, written),) = render_many([scene], tmp_path, depth="png", depth_kind="distance")
    (path,) = [p for p in written.outputs if p.name.endswith(".depth.png")]
    assert path.name == "scene_0000.depth.png"
    expected, clipped = depth_png_values(image.ray_distance)
    assert clipped == 0
    np.testing.assert_array_equal(read_png16(path), expected)


def test_save_depth_png_warns_once(renderer, tmp_path) -> None:
    image = renderer.render(plane_scene(perspective()))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        image.save_depth(tmp_path / "d.png", scale=0.01)
    assert [str(w.message).split(": ")[1] for w in caught] == [
        f"{(image.depth < 1).sum()} pixels deeper than 0.65535 scene units (65535 x 0.01 mm) "
        "clipped to 65535; a larger --depth-scale keeps them"
    ]
    assert (read_png16(tmp_path / "d.png")[image.depth < 1] == 65535).all()


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"depth": "exr"}, "depth: expected True, \"npy\" or \"png\", got 'exr'"),
        ({"depth": "png", "depth_kind": "window"},
         'depth_kind: a 16-bit depth PNG holds "eye" or "distance", got "window"'),
        ({"depth_kind": "z"}, "depth_kind: expected one of window, eye, distance, got 'z'"),
        ({"depth_scale": -1.0}, "depth_scale: expected a number of millimetres > 0, got -1.0"),
    ],
)  # fmt: skip
def test_batch_options_refuse_bad_depth(options, message) -> None:
    with pytest.raises(OutputError) as e:
        BatchOptions(**options)
    assert str(e.value) == message
