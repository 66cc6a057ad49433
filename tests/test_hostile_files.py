"""Hostile scene files: deep nesting, huge numbers, huge strings, devices, FIFOs,
files too large, a byte order mark, too many lights or objects, values beyond
float32. Each gives one line naming the file and the key, exit 2, quickly."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
from pathlib import Path

import pytest

from glsl_fixedfunc.cli import main
from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.loader import MAX_SCENE_BYTES, load_scene
from glsl_fixedfunc.model.scene import (
    MAX_OBJECTS,
    Camera,
    LightModel,
    Object,
    Output,
    Primitive,
    Scene,
    Texture,
)

ROOT = Path(__file__).resolve().parent.parent
ERR = "glsl-fixedfunc: error: "
SPHERE = '[[objects]]\nprimitive = { kind = "icosphere", subdivisions = 0 }\n'


def _cli(tmp_path: Path, name: str, content: str | bytes, capsys) -> tuple[int, str, Path]:
    path = tmp_path / name
    if isinstance(content, str):
        content = content.encode()
    path.write_bytes(content)
    code = main(["render", str(path), "-o", str(tmp_path / "out.png"), "--size", "8x8"])
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err[:500]  # one line
    assert not (tmp_path / "out.png").exists()
    return code, err.strip(), path


def test_json_nested_400_deep(tmp_path, capsys):
    code, err, path = _cli(
        tmp_path, "deep.json", '{"objects": ' + "[" * 400 + "]" * 400 + "}", capsys
    )
    assert code == 2
    assert err.startswith(f"{ERR}{path}: objects[0][0]")
    assert err.endswith(": expected at most 32 levels of nested tables and lists")


def test_toml_nested_500_deep(tmp_path, capsys):
    code, err, path = _cli(tmp_path, "deep.toml", "x = " + "[" * 500 + "]" * 500 + "\n", capsys)
    assert (code, err) == (2, f"{ERR}{path}: invalid TOML: nested more than 32 levels deep")


def test_a_400_digit_integer(tmp_path, capsys):
    text = "[[lights]]\nspot_exponent = " + "9" * 400 + "\n"
    code, err, path = _cli(tmp_path, "big.toml", text, capsys)
    assert (code, err) == (
        2,
        f"{ERR}{path}: lights[0].spot_exponent: expected a finite number, "
        "got an integer of about 401 digits",
    )


def test_a_huge_string_value_is_cut_in_the_message(tmp_path, capsys):
    text = SPHERE + 'shading = "' + "x" * 1_000_000 + '"\n'
    code, err, path = _cli(tmp_path, "long.toml", text, capsys)
    assert code == 2
    assert err == (
        f"{ERR}{path}: objects[0].shading: expected one of "
        f'"flat", "gouraud", "phong", "auto", got {"x" * 56!r}... (1,000,000 characters)'
    )


def test_a_huge_unknown_key_is_cut_in_the_message(tmp_path, capsys):
    code, err, path = _cli(tmp_path, "key.toml", '"' + "k" * 100_000 + '" = 1\n', capsys)
    assert code == 2 and len(err) < 800
    assert err.startswith(f"{ERR}{path}: kkkk") and err.endswith("... (100,000 characters)")


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_a_device_as_the_scene_file(device, capsys):
    if not os.path.exists(device):
        pytest.skip(f"no {device}")
    assert main(["render", device, "-o", "/nonexistent/out.png"]) == 2
    assert capsys.readouterr().err.strip() == (
        f"{ERR}{device}: cannot read the scene file: not a regular file"
    )


def test_a_fifo_as_the_scene_file_does_not_block(tmp_path):
    fifo = tmp_path / "scene.toml"
    os.mkfifo(fifo)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "glsl_fixedfunc",
            "render",
            str(fifo),
            "-o",
            str(tmp_path / "o.png"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,  # before the fix this blocked for ever
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"{ERR}{fifo}: cannot read the scene file: not a regular file"


FIFO_RENDER = """
import sys
from glsl_fixedfunc import Object, Primitive, Renderer, Scene, SceneError, Texture
kind, path = sys.argv[1:]
if kind == "texture":
    obj = Object(primitive=Primitive.make("plane"), texture=Texture(path))
elif kind == "mesh image":
    obj = Object(mesh=path, texture=Texture("mesh"))
else:
    obj = Object(mesh=path)
with Renderer() as r:
    try:
        r.render(Scene(objects=(obj,)).with_size(8, 8))
    except SceneError as e:
        print(e)
"""


def _fifo_files(tmp_path: Path, kind: str) -> tuple[Path, Path]:
    """(the path given, the FIFO) for each way a FIFO can be named from Python."""
    quad = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\n"
    if kind == "texture":
        fifo = given = tmp_path / "fifo.png"
    elif kind == "mesh":
        fifo = given = tmp_path / "fifo.obj"
    elif kind == "mtl":
        given, fifo = tmp_path / "quad.obj", tmp_path / "quad.mtl"
        given.write_text("mtllib quad.mtl\nusemtl m\n" + quad)
    else:  # the MTL's image
        given, fifo = tmp_path / "quad.obj", tmp_path / "fifo.png"
        given.write_text("mtllib quad.mtl\nusemtl m\n" + quad)
        (tmp_path / "quad.mtl").write_text("newmtl m\nKd 1 1 1\nmap_Kd fifo.png\n")
    os.mkfifo(fifo)
    return given, fifo


@pytest.mark.parametrize("kind", ["texture", "mesh", "mtl", "mesh image"])
def test_a_fifo_named_from_python_does_not_block(tmp_path, kind):
    """``Texture("fifo.png")`` blocked ``render`` for ever (scene files refused
    FIFOs, the Python API did not); a FIFO as the mesh, its MTL or the MTL's image
    likewise, each refused before anything opens it."""
    given, fifo = _fifo_files(tmp_path, kind)
    proc = subprocess.run(
        [sys.executable, "-c", FIFO_RENDER, "texture" if kind == "texture" else
         "mesh image" if kind == "mesh image" else "mesh", str(given)],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    if kind == "texture":
        want = f"texture.image: expected a readable image file, got '{fifo}' (not a regular file)"
    elif kind == "mesh":
        want = f"mesh: expected a mesh file, got '{fifo}' (not a regular file)"
    else:
        want = (
            "mesh: expected a mesh file whose material and image files are regular files, "
            f"got '{given}' ({fifo}: not a regular file)"
        )
    assert proc.stdout.strip() == f"objects[0].{want}"


def test_a_fifo_as_the_mtl_of_a_scene_files_mesh(tmp_path):
    given, fifo = _fifo_files(tmp_path, "mtl")
    (tmp_path / "s.toml").write_text('[[objects]]\nmesh = "quad.obj"\n')
    proc = subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", "render", str(tmp_path / "s.toml"),
         "-o", str(tmp_path / "o.png"), "--size", "8x8"],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip() == (
        f"{ERR}{tmp_path / 's.toml'}: objects[0].mesh: expected a mesh file whose material "
        f"and image files are regular files, got '{given}' ({fifo}: not a regular file)"
    )


def test_an_image_swapped_for_a_fifo_after_the_check_does_not_block(tmp_path, monkeypatch):
    """The image is opened without blocking and refused unless the open file is a
    regular one, so a FIFO put in its place after the path was checked is refused
    too (the check is made to pass here to stand for that swap). SIGALRM ends the
    test, failed, where the open blocks."""
    import signal

    from glsl_fixedfunc.geometry import textures

    fifo = tmp_path / "late.png"
    os.mkfifo(fifo)
    monkeypatch.setattr(textures, "input_file_problem", lambda path: None)
    obj = Object(primitive=Primitive.make("plane"), texture=Texture(str(fifo)))

    def blocked(*_: object) -> None:
        raise TimeoutError("the texture's open blocked on the FIFO")

    previous = signal.signal(signal.SIGALRM, blocked)
    signal.alarm(20)
    try:
        with pytest.raises(SceneError) as info:
            textures.texture_image(obj)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert str(info.value) == (
        f"texture.image: expected a readable image file, got '{fifo}' (not a regular file)"
    )


def _claimed_png(width: int, height: int) -> bytes:
    """A PNG whose header (IHDR, with a valid CRC) claims ``width`` x ``height`` 8-bit
    gray pixels, followed by an IDAT of one compressed byte."""
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = struct.pack(">I", zlib.crc32(kind + data))
        return struct.pack(">I", len(data)) + kind + data + crc

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(b"\0"))
        + chunk(b"IEND", b"")
    )


BOMB = (
    "texture.image: expected an image of at most 178,956,970 pixels (Pillow's "
    "decompression-bomb limit, twice PIL.Image.MAX_IMAGE_PIXELS), got '{path}' "
    "(DecompressionBombError: Image size (3600000000 pixels) exceeds limit of 178956970 "
    "pixels, could be decompression bomb DOS attack.)"
)
TEXTURED = '[[objects]]\nprimitive = {{ kind = "plane" }}\ntexture = {{ image = "{image}" }}\n'


def test_a_png_claiming_60000_x_60000_pixels(tmp_path, capsys, renderer):
    """Pillow's DecompressionBombError went out as a traceback with exit 1 (the
    comparison-over-tolerance code): exit 2, naming texture.image and the limit."""
    from PIL import Image as PILImage

    assert PILImage.MAX_IMAGE_PIXELS == 89_478_485  # the limit the message states
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(_claimed_png(60000, 60000))
    assert bomb.stat().st_size < 100
    code, err, path = _cli(tmp_path, "bomb.toml", TEXTURED.format(image="bomb.png"), capsys)
    assert (code, err) == (2, f"{ERR}{path}: objects[0].{BOMB.format(path=bomb)}")
    scene = Scene(objects=(Object(primitive=Primitive.make("plane"), texture=Texture(str(bomb))),))
    with pytest.raises(SceneError) as info:
        renderer.render(scene.with_size(8, 8))
    assert str(info.value) == f"objects[0].{BOMB.format(path=bomb)}"
    assert info.value.key == "objects[0].texture.image"


def test_a_png_claiming_60000_x_60000_pixels_in_a_batch(tmp_path):
    """The batch reports the scene and renders the others, exit 2."""
    (tmp_path / "bomb.png").write_bytes(_claimed_png(60000, 60000))
    (tmp_path / "a.toml").write_text(TEXTURED.format(image="bomb.png"))
    (tmp_path / "b.toml").write_text(SPHERE)
    out = tmp_path / "D"
    proc = subprocess.run(
        [sys.executable, "-m", "glsl_fixedfunc", "render", str(tmp_path / "a.toml"),
         str(tmp_path / "b.toml"), "--out-dir", str(out), "--size", "8x8"],
        capture_output=True, text=True, cwd=ROOT, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == [
        f"{ERR}{tmp_path / 'a.toml'}: objects[0].{BOMB.format(path=tmp_path / 'bomb.png')}",
        "1 rendered, 1 failed",
    ]
    assert sorted(p.name for p in out.iterdir()) == ["b.png"]


def test_a_scene_file_beyond_16_mib(tmp_path, capsys):
    path = tmp_path / "huge.toml"
    with open(path, "wb") as f:
        f.truncate(MAX_SCENE_BYTES + 1)  # sparse: no disk used
    assert main(["render", str(path), "-o", str(tmp_path / "o.png")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"{ERR}{path}: cannot read the scene file: 16,777,217 bytes; "
        "scene files may have at most 16,777,216"
    )


@pytest.mark.parametrize("name", ["bom.toml", "bom.json"])
def test_a_byte_order_mark_is_accepted(tmp_path, name):
    text = (
        SPHERE
        if name.endswith(".toml")
        else json.dumps({"objects": [{"primitive": {"kind": "box"}}]})
    )
    plain, bom = tmp_path / f"plain-{name}", tmp_path / name
    plain.write_text(text, encoding="utf-8")
    bom.write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert load_scene(bom) == load_scene(plain)


def test_too_many_lights_are_refused_before_any_is_built(tmp_path, capsys):
    text = json.dumps({"lights": [{}] * 100_000})
    code, err, path = _cli(tmp_path, "lights.json", text, capsys)
    assert (code, err) == (
        2,
        f"{ERR}{path}: lights: expected at most 8 lights (GL_MAX_LIGHTS), got 100000",
    )


def test_too_many_objects_are_refused(tmp_path, capsys):
    text = json.dumps({"objects": [{}] * (MAX_OBJECTS + 1)})
    code, err, path = _cli(tmp_path, "objects.json", text, capsys)
    assert (code, err) == (2, f"{ERR}{path}: objects: expected at most 10,000 objects, got 10001")
    sphere = Object(primitive=Primitive.make("icosphere", subdivisions=0))
    with pytest.raises(SceneError, match=r"^objects: expected at most 10,000 objects, got 10001$"):
        Scene(objects=(sphere,) * (MAX_OBJECTS + 1))


@pytest.mark.parametrize(
    "text,key",
    [
        ("[camera]\nfar = 1e308\n" + SPHERE, "camera.far"),
        (SPHERE + "matrix = [[1e308, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n",
         "objects[0].matrix[0][0]"),
        ("[[lights]]\ndiffuse = [1e39, 1, 1, 1]\n", "lights[0].diffuse[0]"),
    ],
)  # fmt: skip
def test_values_beyond_float32_are_refused(tmp_path, capsys, text, key):
    code, err, path = _cli(tmp_path, "f32.toml", text, capsys)
    got = "1e+39" if "1e39" in text else "1e+308"
    assert (code, err) == (
        2,
        f"{ERR}{path}: {key}: expected a number of magnitude at most "
        f"3.4028235e+38 (float32), got {got}",
    )


def test_the_largest_float32_as_printed_is_accepted(tmp_path):
    """3.4028235e38 rounds to FLOAT32_MAX: the limit the messages print is a value
    the format takes (it was refused, being a little above FLOAT32_MAX in float64)."""
    path = tmp_path / "max.toml"
    path.write_text("[[lights]]\ndiffuse = [3.4028235e38, 1, 1, 1]\n")
    assert load_scene(path).lights[0].diffuse[0] == 3.4028235e38


def test_an_obj_vertex_beyond_float32(tmp_path, capsys):
    """It drew a blank image with exit 0."""
    (tmp_path / "far.obj").write_text("v -1e39 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n")
    code, err, path = _cli(tmp_path, "far.toml", '[[objects]]\nmesh = "far.obj"\n', capsys)
    assert (code, err) == (
        2,
        f"{ERR}{path}: objects[0].mesh: expected vertex coordinates of magnitude at most "
        f"3.4028235e+38 (float32), got '{tmp_path / 'far.obj'}' (vertex 0 has -1e+39)",
    )


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"camera": "x"}, "camera: expected a Camera, got 'x'"),
        ({"output": None}, "output: expected an Output, got None"),
        ({"light_model": 1}, "light_model: expected a LightModel, got 1"),
    ],
)
def test_scene_parts_of_the_wrong_type_are_refused_at_once(kwargs, message):
    with pytest.raises(SceneError) as info:
        Scene(**kwargs)
    assert str(info.value) == message
    # and the right types are accepted
    Scene(camera=Camera(), output=Output(), light_model=LightModel())


def _binary_stl(count: int, records: int) -> bytes:
    record = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    return b"binary".ljust(80, b"\0") + struct.pack("<I", count) + record * records


@pytest.mark.parametrize(
    "data,detail",
    [
        (
            _binary_stl(10, 2),
            "a truncated binary STL: its header counts 10 triangles (584 bytes), "
            "the file has 184 bytes",
        ),
        (b"solid " + _binary_stl(10, 2)[6:], "not a valid STL file"),
    ],
)
def test_a_truncated_binary_stl(tmp_path, capsys, data, detail):
    (tmp_path / "part.stl").write_bytes(data)
    text = '[[objects]]\nmesh = "part.stl"\n'
    code, err, path = _cli(tmp_path, "stl.toml", text, capsys)
    expected = "a valid STL file" if "truncated" in detail else "a mesh file trimesh can read"
    assert (code, err) == (
        2,
        f"{ERR}{path}: objects[0].mesh: expected {expected}, got '{tmp_path / 'part.stl'}' "
        f"({detail})",
    )


TOLERANCE = "argument --tolerance: expected an integer in [0, 255] (LSB), got "
SHARE = "argument --max-share: expected a fraction of the pixels in [0, 1], got "


@pytest.mark.parametrize(
    "option,message",
    [
        (["--tolerance", "-1"], f"{TOLERANCE}'-1'"),
        (["--max-share", "nan"], f"{SHARE}'nan'"),
        (["--max-share", "1.5"], f"{SHARE}'1.5'"),
    ],
)
def test_bad_compare_options_exit_2(option, message, capsys):
    scene = str(ROOT / "scenes" / "gold_sphere.toml")
    with pytest.raises(SystemExit) as info:
        main(["compare", scene, "--against", "reference", "--size", "8x8", *option])
    assert info.value.code == 2
    assert capsys.readouterr().err.strip().endswith(f"glsl-fixedfunc compare: error: {message}")
