"""Animations that keep every frame: GIF and MP4 from --orbit and from a list of
frames, identical frames kept, the highlight's gradient kept by the palette."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image as PILImage
from PIL import ImageSequence

import glsl_fixedfunc
from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import OutputError
from glsl_fixedfunc.model.loader import load_scene
from glsl_fixedfunc.output import animation

SPHERE_TOML = """format = 1
[output]
size = [64, 48]
[camera]
eye = [0.0, 0.0, 3.0]
[[lights]]
position = [0.6, 0.8, 1.0, 0.0]
[[objects]]
primitive = { kind = "uv_sphere", radius = 1.0, rings = 16, segments = 32 }
material = { diffuse = [0.8, 0.5, 0.2, 1.0], specular = [1.0, 1.0, 1.0, 1.0], shininess = 40.0 }
shading = "phong"
"""


def read_gif(path) -> tuple[list[np.ndarray], list[int]]:
    with PILImage.open(path) as f:
        frames = [np.asarray(fr.convert("RGB")) for fr in ImageSequence.Iterator(f)]
    with PILImage.open(path) as f:
        durations = []
        for k in range(f.n_frames):
            f.seek(k)
            durations.append(f.info["duration"])
    return frames, durations


def frames_of(n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.integers(0, 256, (20, 30, 3), dtype=np.uint8) for _ in range(n)]


def test_identical_consecutive_frames_are_kept(tmp_path) -> None:
    a, b = frames_of(2)
    frames = [a, a, b, b, b, a]
    out = tmp_path / "a.gif"
    glsl_fixedfunc.save_animation(out, frames, fps=20)
    got, durations = read_gif(out)
    assert len(got) == 6 and durations == [50] * 6
    small = [np.asarray(PILImage.fromarray(f).quantize(4).convert("RGB")) for f in (a, b)]
    for frame in (small[0], small[1]):  # two colors are exact in 256
        out2 = tmp_path / "b.gif"
        glsl_fixedfunc.save_animation(out2, [frame] * 5, fps=10)
        got2, _ = read_gif(out2)
        assert len(got2) == 5 and all((g == frame).all() for g in got2)


def test_random_frames_within_the_palette(tmp_path) -> None:
    frames = frames_of(3, seed=1)
    out = tmp_path / "r.gif"
    animation.save_gif(out, frames, 100.0)
    got, durations = read_gif(out)
    assert len(got) == 3 and durations == [100] * 3
    for g, f in zip(got, frames, strict=True):
        assert g.shape == f.shape and np.abs(g.astype(int) - f).mean() < 12


def test_orbit_of_a_sphere_keeps_every_frame(tmp_path) -> None:
    """A sphere turning about its axis under a world light: every frame the same,
    the case where Pillow's own writer keeps one frame."""
    scene = tmp_path / "s.toml"
    scene.write_text(SPHERE_TOML)
    out = tmp_path / "turn.gif"
    assert main(["render", str(scene), "--orbit", "8", "-o", str(out), "--fps", "25"]) == 0
    got, durations = read_gif(out)
    assert len(got) == 8 and durations == [40] * 8


def test_the_highlight_is_not_banded(renderer) -> None:
    """The brightest 3 % of a Phong gold sphere: the GIF keeps most of the levels of
    the 8-bit frame and errs by at most 2 there (Pillow's default median cut: 14
    colors, 7 off)."""
    scene = load_scene("scenes/gold_sphere.toml").with_size(256, 256)
    img = renderer.render(scene).color[..., :3]
    lum = img.astype(float) @ [0.299, 0.587, 0.114]
    highlight = lum >= np.percentile(lum[img.any(-1)], 97)
    gif = np.asarray(animation.quantized(img).convert("RGB")).astype(int)
    levels = len(np.unique(gif[highlight], axis=0))
    assert levels >= 40, levels
    assert np.abs(gif - img)[highlight].max() <= 2
    median_cut = np.asarray(
        PILImage.fromarray(img).convert("P", palette=PILImage.Palette.ADAPTIVE).convert("RGB")
    )
    assert len(np.unique(median_cut[highlight], axis=0)) < levels / 2  # what it replaces


needs_ffmpeg = pytest.mark.skipif(
    animation.ffmpeg_exe() is None, reason="no ffmpeg: pip install 'glsl-fixedfunc[video]'"
)


@needs_ffmpeg
def test_mp4_keeps_every_frame(tmp_path) -> None:
    import imageio_ffmpeg

    base = np.zeros((31, 45, 3), np.uint8)  # odd sizes: padded to 46 x 32
    base[:, :, 0] = np.linspace(0, 255, 45, dtype=np.uint8)[None, :]
    other = base[:, ::-1].copy()
    frames = [base, base, base, other, other, base, base]
    out = tmp_path / "a.mp4"
    glsl_fixedfunc.save_animation(out, frames, fps=7)
    n, secs = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert n == 7 and secs == pytest.approx(1.0, abs=0.01)
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert tuple(meta["size"]) == (46, 32)
    decoded = [np.frombuffer(f, np.uint8).reshape(32, 46, 3)[:31, :45] for f in reader]
    assert len(decoded) == 7
    for d, f in zip(decoded, frames, strict=True):
        assert np.abs(d.astype(int) - f)[2:-2, 2:-2].mean() < 3


@needs_ffmpeg
def test_orbit_mp4(tmp_path) -> None:
    import imageio_ffmpeg

    scene = tmp_path / "s.toml"
    scene.write_text(SPHERE_TOML)
    out = tmp_path / "turn.mp4"
    assert main(["render", str(scene), "--orbit", "6", "-o", str(out)]) == 0
    assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == 6


def test_mp4_without_ffmpeg_says_what_to_install(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr(animation, "ffmpeg_exe", lambda: None)
    scene = tmp_path / "s.toml"
    scene.write_text(SPHERE_TOML)
    out = tmp_path / "turn.mp4"
    assert main(["render", str(scene), "--orbit", "3", "-o", str(out)]) == 2
    assert capsys.readouterr().err == (
        f"glsl-fixedfunc: error: {out}: writing MP4 needs an ffmpeg: pip install "
        "'glsl-fixedfunc[video]' (imageio-ffmpeg, which carries an ffmpeg) or install an "
        "ffmpeg on PATH\n"
    )
    assert not out.exists()
    with pytest.raises(OutputError):
        glsl_fixedfunc.save_animation(out, frames_of(2))


def test_bad_animations(tmp_path) -> None:
    a, b = frames_of(2)
    cases = [
        (
            (tmp_path / "a.png", [a]),
            f"{tmp_path / 'a.png'}: expected an animation file name (.gif or .mp4)",
        ),
        ((tmp_path / "a.gif", []), "frames: expected at least one frame, got none"),
        (
            (tmp_path / "a.gif", [a, a[:5]]),
            "frames[1]: expected frames of one size, 30x20 as frames[0], got 30x5",
        ),
    ]
    for args, message in cases:
        with pytest.raises(OutputError) as e:
            glsl_fixedfunc.save_animation(*args)
        assert str(e.value) == message
    with pytest.raises(OutputError) as e:
        glsl_fixedfunc.save_animation(tmp_path / "a.gif", [a], fps=0)
    assert str(e.value) == "fps: expected a number > 0, got 0"
    assert not any(tmp_path.iterdir())
