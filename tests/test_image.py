"""The rendered Image: eye depth, notebooks, PIL and numpy, image formats by suffix."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image as PILImage

import glsl_fixedfunc
from glsl_fixedfunc import Camera, Light, Object, Output, Primitive, Scene
from glsl_fixedfunc.errors import OutputError
from glsl_fixedfunc.output.image import Image

DIST, NEAR, FAR = 3.0, 0.5, 20.0
SIZE = (48, 32)


def plane_scene(camera: Camera) -> Scene:
    """A 2 x 2 plane in z = 0 facing the camera at distance DIST: the eye depth of
    every pixel it covers is DIST, whatever the projection."""
    return Scene(
        objects=(Object(primitive=Primitive.make("plane", size=2.0), lighting=False),),
        camera=camera,
        output=Output(size=SIZE),
    )


def stored_depth_step(d: float, kind: str) -> float:
    """How far the eye distance moves for one float32 step of the stored window depth
    d, from the projection's depth equation (perspective: d = (f + n - 2fn/Z) / (2(f -
    n)) + 1/2, so dZ/dd = (f - n) Z^2 / (f n); ortho: d = (Z - n) / (f - n))."""
    slope = (FAR - NEAR) * DIST**2 / (FAR * NEAR) if kind == "perspective" else FAR - NEAR
    return slope * float(np.spacing(np.float32(d)))


CAMERAS = {
    "perspective": Camera(eye=(0, 0, DIST), near=NEAR, far=FAR),
    "ortho": Camera(
        eye=(0, 0, DIST), projection="ortho", ortho=(-1.5, 1.5, -1, 1), near=NEAR, far=FAR
    ),
    # a given matrix: an off-center pinhole projection
    "matrix": Camera(
        eye=(0, 0, DIST),
        projection_matrix=Camera.from_intrinsics(
            40, 40, 30, 12, *SIZE, NEAR, FAR
        ).projection_matrix,
    ),
}


@pytest.mark.parametrize("name", list(CAMERAS))
def test_eye_depth_of_a_plane_at_a_known_distance(renderer, name) -> None:
    image = renderer.render(plane_scene(CAMERAS[name]))
    drawn = image.depth < 1.0
    assert 0 < drawn.sum() < drawn.size  # the plane and the background
    eye = image.eye_depth
    assert eye.dtype == np.float32 and eye.shape == image.depth.shape
    assert (eye[~drawn] == 0.0).all()  # nothing drawn: 0
    kind = "ortho" if name == "ortho" else "perspective"
    d = float(image.depth[drawn].max())
    tolerance = 2 * stored_depth_step(d, kind) + float(np.spacing(np.float32(DIST)))
    assert np.abs(eye[drawn].astype(np.float64) - DIST).max() <= tolerance
    assert tolerance < 3e-6  # about 10 float32 steps at 3.0 (2.4e-7 each)


def test_notebook_pil_and_numpy(renderer) -> None:
    scene = Scene(
        objects=(Object(primitive=Primitive.make("icosphere")),),
        lights=(Light(),),
        output=Output(size=(24, 16)),
    )
    image = renderer.render(scene)
    png = image._repr_png_()
    assert png.startswith(b"\x89PNG")
    np.testing.assert_array_equal(np.asarray(PILImage.open(io.BytesIO(png))), image.color)
    pil = image.to_pil()
    assert pil.mode == "RGBA" and pil.size == (24, 16)
    np.testing.assert_array_equal(np.asarray(pil), image.color)
    assert np.asarray(image) is image.color
    assert np.asarray(image, dtype=np.float32).dtype == np.float32
    assert glsl_fixedfunc.RenderResult is Image


def test_formats_by_suffix(renderer, tmp_path) -> None:
    scene = Scene(
        objects=(Object(primitive=Primitive.make("icosphere", subdivisions=4)),),
        lights=(Light(),),
        output=Output(size=(32, 32), background=(0.2, 0.3, 0.4, 1.0)),
    )
    image = renderer.render(scene)
    for name, fmt in (("a.jpg", "JPEG"), ("a.JPEG", "JPEG"), ("a.png", "PNG"), ("a.webp", "WEBP")):
        image.save(tmp_path / name)
        with PILImage.open(tmp_path / name) as f:
            assert f.format == fmt and f.size == (32, 32)
            rgb = np.asarray(f.convert("RGB")).astype(int)
        if fmt == "JPEG":  # lossy: close
            assert np.abs(rgb - image.color[..., :3]).mean() < 4
        else:  # lossless: exact
            np.testing.assert_array_equal(rgb, image.color[..., :3])
    assert (tmp_path / "a.jpg").read_bytes()[:2] == b"\xff\xd8"
    with pytest.raises(OutputError, match=r"a\.xyz: expected an image file name Pillow can write"):
        image.save(tmp_path / "a.xyz")
    assert not (tmp_path / "a.xyz").exists()


def test_eye_depth_needs_a_camera() -> None:
    image = Image(np.zeros((2, 2, 4), np.uint8), np.ones((2, 2), np.float32))
    with pytest.raises(ValueError, match="no camera"):
        image.eye_depth  # noqa: B018
