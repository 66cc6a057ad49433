"""Fuzzing, bounded in time: random scene files into the loader give a valid
scene or a SceneError (never another exception); random valid scenes render
without exceptions and without NaN or Inf in the float target. Hostile input
(integers beyond int64 and float64, nesting 700 deep, strings of thousands of
characters, keys in any script) gives a scene or a one-line SceneError."""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glsl_fixedfunc.errors import SceneError
from glsl_fixedfunc.model.loader import load_scene, parse_scene
from glsl_fixedfunc.model.scene import Scene

# derandomize: CI sees the same examples every run (a clean clone has no
# example database); run with --hypothesis-seed=random to explore further
FAST = settings(
    max_examples=150,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

# ---------------------------------------------------------------- anything at all

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-10, 300),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=12,
)
KEYS = ["format", "output", "camera", "light_model", "fog", "lights", "materials", "objects"]
OBJECT_KEYS = [
    "primitive", "mesh", "material", "shading", "normals", "normalize", "lights", "lighting",
    "color", "color_material", "front_face", "cull", "transform", "matrix", "back_material",
]  # fmt: skip
near_scenes = st.fixed_dictionaries(
    {},
    optional={
        **{k: values for k in KEYS},
        "objects": st.lists(
            st.dictionaries(st.sampled_from(OBJECT_KEYS), values, max_size=5), max_size=3
        ),
    },
)


@FAST
@given(data=near_scenes)
def test_loader_gives_a_scene_or_a_scene_error(data, tmp_path_factory):
    try:
        scene = parse_scene(data, source="fuzz.toml")
    except SceneError as e:
        text = str(e)
        # what was expected, or for a misspelt key the key it is close to
        close = type(e).__name__ == "UnknownKeyError" and "unknown key; did you mean" in text
        assert text.startswith("fuzz.toml: ") and ("expected" in text or close)
        return
    assert isinstance(scene, Scene)


@FAST
@given(text=st.text(max_size=200))
def test_loader_survives_any_text(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "scene.toml"
    path.write_text(text, encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        assert str(e).startswith(str(path))


@FAST
@given(data=near_scenes)
def test_json_loader_gives_a_scene_or_a_scene_error(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "scene.json"
    path.write_text(json.dumps(data, allow_nan=True), encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        assert str(e).startswith(str(path))


# ---------------------------------------------------------------- valid scenes

unit = st.floats(0.0, 1.0)
color = st.tuples(unit, unit, unit, unit).map(list)
coord = st.floats(-4.0, 4.0)


@st.composite
def lights(draw):
    kind = draw(st.sampled_from(["directional", "point", "spot"]))
    w = 0.0 if kind == "directional" else draw(st.sampled_from([1.0, 0.5, 2.0]))
    light = {
        "position": [draw(coord), draw(coord), draw(coord), w],
        "diffuse": draw(color),
        "specular": draw(color),
        "ambient": draw(color),
        "space": draw(st.sampled_from(["world", "eye"])),
    }
    if kind == "spot":
        light["spot_direction"] = [draw(coord), draw(coord), draw(coord)]
        light["spot_cutoff"] = draw(st.one_of(st.floats(0.0, 90.0), st.just(180.0)))
        light["spot_exponent"] = draw(st.floats(0.0, 128.0))
    if kind != "directional" and draw(st.booleans()):
        light["constant_attenuation"] = draw(st.floats(0.01, 2.0))
        light["linear_attenuation"] = draw(st.floats(0.0, 2.0))
        light["quadratic_attenuation"] = draw(st.floats(0.0, 2.0))
    return light


primitives = st.one_of(
    st.builds(lambda s: {"kind": "icosphere", "subdivisions": s}, st.integers(0, 2)),
    st.builds(lambda s: {"kind": "plane", "subdivisions": s, "size": 2.0}, st.integers(1, 4)),
    st.just({"kind": "box"}),
    st.just({"kind": "torus", "major_segments": 12, "minor_segments": 8}),
    st.just({"kind": "cylinder", "segments": 10}),
)


@st.composite
def valid_scenes(draw):
    objects = []
    for _ in range(draw(st.integers(1, 3))):
        obj = {
            "primitive": draw(primitives),
            "material": {
                "emission": draw(color),
                "ambient": draw(color),
                "diffuse": draw(color),
                "specular": draw(color),
                "shininess": draw(st.floats(0.0, 128.0)),
            },
            "shading": draw(st.sampled_from(["flat", "gouraud", "phong"])),
            "normalize": draw(st.sampled_from(["none", "normalize", "rescale"])),
            "color_material": draw(
                st.sampled_from(
                    ["none", "ambient_and_diffuse", "ambient", "diffuse", "specular", "emission"]
                )
            ),
            "lighting": draw(st.booleans()),
            "cull": draw(st.sampled_from(["none", "back", "front"])),
            "transform": [
                {"translate": [draw(coord), draw(coord), draw(coord)]},
                {"rotate": [draw(st.floats(-180, 180)), 0.3, 1.0, 0.2]},
                {"scale": [draw(st.floats(0.05, 3.0)) for _ in range(3)]},
            ],
        }
        objects.append(obj)
    scene = {
        "output": {"size": [24, 20]},
        "light_model": {
            "ambient": draw(color),
            "local_viewer": draw(st.booleans()),
            "two_side": draw(st.booleans()),
            "color_control": draw(st.sampled_from(["single_color", "separate_specular_color"])),
        },
        "lights": draw(st.lists(lights(), max_size=8)),
        "objects": objects,
        "camera": {"eye": [0.0, 0.5, 6.0]},
    }
    if draw(st.booleans()):
        mode = draw(st.sampled_from(["linear", "exp", "exp2"]))
        start = draw(st.floats(0.0, 10.0))
        scene["fog"] = {
            "mode": mode,
            "density": draw(st.floats(0.0, 2.0)),
            "start": start,
            "end": start + draw(st.floats(0.0, 10.0)),
            "color": draw(color),
        }
    return scene


@settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=valid_scenes())
def test_valid_scenes_render_without_nan(data, renderer):
    scene = parse_scene(data, source="fuzz.toml")
    image = renderer.render(scene, float_color=True)
    assert image.color.shape == (20, 24, 4)
    assert np.isfinite(image.float_color).all()
    assert np.isfinite(image.depth).all()
    assert ((0.0 <= image.float_color) & (image.float_color <= 1.0)).all()
    assert not math.isnan(float(image.depth.min()))


# ---------------------------------------------------------------- hostile input

HOSTILE = settings(
    max_examples=80,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

# beyond int64 and float64, strings far longer than any value, keys in any script
huge_ints = st.integers(min_value=-(10**450), max_value=10**450)
long_strings = st.text(min_size=100, max_size=5_000)
unicode_keys = st.text(st.characters(codec="utf-8"), max_size=30)
hostile_scalars = st.one_of(
    scalars,
    huge_ints,
    long_strings,
    st.sampled_from([1e308, -1e308, 3.5e38, -3.5e38, 2**64, -(2**63) - 1, 5e-324]),
)
hostile_values = st.recursive(
    hostile_scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5),
        st.dictionaries(
            st.one_of(st.sampled_from(KEYS + OBJECT_KEYS), unicode_keys), inner, max_size=4
        ),
    ),
    max_leaves=16,
)
hostile_scenes = st.fixed_dictionaries(
    {},
    optional={
        **{k: hostile_values for k in KEYS},
        "objects": st.lists(
            st.dictionaries(
                st.one_of(st.sampled_from(OBJECT_KEYS), unicode_keys), hostile_values, max_size=5
            ),
            max_size=3,
        ),
    },
)


def _one_line(e: SceneError, source: str) -> None:
    text = str(e)
    assert text.startswith(f"{source}: ")
    assert "\n" not in text and len(text) < 2_000, text[:300]


@HOSTILE
@given(data=hostile_scenes)
def test_hostile_values_give_a_scene_or_a_one_line_scene_error(data):
    try:
        scene = parse_scene(data, source="fuzz.toml")
    except SceneError as e:
        _one_line(e, "fuzz.toml")
        return
    assert isinstance(scene, Scene)


@HOSTILE
@given(data=hostile_scenes)
def test_hostile_json_files(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzz") / "scene.json"
    path.write_text(json.dumps(data, allow_nan=True), encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        _one_line(e, str(path))


@st.composite
def deep_nesting(draw):
    """A list or table nested up to 700 deep, at a key where any value may go."""
    depth = draw(st.integers(1, 700))
    where = draw(st.sampled_from(["x", "objects", "lights", "camera", "materials"]))
    opener, closer = draw(st.sampled_from([("[", "]"), ("{", "}")]))
    return where, depth, opener, closer


@HOSTILE
@given(spec=deep_nesting(), fmt=st.sampled_from(["json", "toml"]))
def test_deep_nesting_in_files(spec, fmt, tmp_path_factory):
    where, depth, opener, closer = spec
    path = tmp_path_factory.mktemp("fuzz") / f"scene.{fmt}"
    if fmt == "json":
        inner = '{"a": ' * depth + "1" + "}" * depth if opener == "{" else "[" * depth + "]" * depth
        path.write_text(f'{{"{where}": {inner}}}', encoding="utf-8")
    else:
        inner = (
            "{ a = " * depth + "1" + " }" * depth if opener == "{" else "[" * depth + "]" * depth
        )
        path.write_text(f"{where} = {inner}\n", encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        _one_line(e, str(path))


NUMBER_KEYS = [
    ("camera", "far"), ("camera", "near"), ("camera", "fovy"), ("output", "samples"),
    ("fog", "density"), ("fog", "start"), ("light_model", "ambient"),
]  # fmt: skip


@HOSTILE
@given(key=st.sampled_from(NUMBER_KEYS), n=huge_ints, as_list=st.booleans())
def test_huge_integers_in_toml(key, n, as_list, tmp_path_factory):
    section, name = key
    value = f"[{n}, 0, 0, 1]" if as_list or name == "ambient" else str(n)
    path = tmp_path_factory.mktemp("fuzz") / "scene.toml"
    path.write_text(f"[{section}]\n{name} = {value}\n", encoding="utf-8")
    try:
        load_scene(path)
    except SceneError as e:
        _one_line(e, str(path))


# ---------------------------------------------------------------- texture modes and sizes

PIL_MODES = [
    "1", "CMYK", "F", "HSV", "I", "I;16", "I;16B", "I;16L", "I;16N", "L", "LA", "LAB", "La",
    "P", "PA", "RGB", "RGBA", "RGBX", "RGBa", "YCbCr",
]  # fmt: skip
"""Every mode of Pillow's Image.MODES."""


@st.composite
def pil_images(draw):
    """An image of any PIL mode, 0 to 6 pixels wide and tall, of any bytes (NaN and
    infinite floats included for mode F)."""
    from PIL import Image

    mode = draw(st.sampled_from(PIL_MODES))
    size = (draw(st.integers(0, 6)), draw(st.integers(0, 6)))
    count = len(Image.new(mode, size).tobytes())
    return Image.frombytes(mode, size, draw(st.binary(min_size=count, max_size=count)))


def _texels_as_expected(im, texels: np.ndarray) -> None:
    """What each mode's texels must be, from the image's own values: Pillow's RGBA
    for 8-bit modes, c / 65535 to the nearest 8-bit value for 16-bit ones, a float
    clamped to [0, 1] within half a step of f x 255 for F (R = G = B, A = 255)."""
    from PIL import Image

    w, h = im.size
    assert texels.shape == (h, w, 4) and texels.dtype == np.uint8
    if im.mode in ("I;16", "I;16B", "I;16L", "I;16N"):
        c = np.asarray(im).astype(np.float64)
        want = np.floor(c * 255.0 / 65535.0 + 0.5)
        assert (texels[..., :3] == want[..., None]).all() and (texels[..., 3] == 255).all()
    elif im.mode == "F":
        f = np.clip(np.asarray(im).astype(np.float64), 0.0, 1.0) * 255.0
        assert (np.abs(texels[..., 0] - f) <= 0.5).all()
        assert (texels[..., 1] == texels[..., 0]).all() and (texels[..., 3] == 255).all()
    else:
        base = im.convert("LA") if im.mode == "La" else im
        assert np.array_equal(texels, np.asarray(base.convert("RGBA")))
    assert Image.fromarray(texels, "RGBA").size == im.size


@FAST
@given(im=pil_images())
def test_texture_images_of_any_mode_and_size(im):
    """A PIL image of any mode and size as ``Mesh(texture=...)``: its texels as
    glTexImage2D would store them, or a one-line MeshError naming ``texture`` (no
    pixels, mode I or LAB, a NaN float), never another exception."""
    from glsl_fixedfunc.model.mesh import Mesh

    try:
        m = Mesh(np.eye(3), [[0, 1, 2]], uv=np.zeros((3, 2)), texture=im)
    except SceneError as e:
        text = str(e)
        assert text.startswith("texture: expected ") and "\n" not in text, text
        w, h = im.size
        f = np.asarray(im).astype(np.float64) if im.mode == "F" else None
        assert (
            w == 0 or h == 0 or im.mode in ("I", "LAB") or (f is not None and np.isnan(f).any())
        ), text
        return
    _texels_as_expected(im, np.asarray(m.texture))


@HOSTILE
@given(im=pil_images(), fmt=st.sampled_from(["PNG", "TIFF"]))
def test_texture_files_of_any_mode_and_size(im, fmt, tmp_path_factory):
    """The same images saved as PNG or TIFF where Pillow can save them: the file's
    texels are the image's (bottom row first) or a one-line SceneError naming
    ``texture.image``."""
    from hypothesis import assume
    from PIL import Image

    from glsl_fixedfunc.geometry.textures import texture_image
    from glsl_fixedfunc.model.scene import Object, Primitive, Texture

    path = tmp_path_factory.mktemp("fuzz") / f"image.{fmt.lower()}"
    try:
        im.save(path, fmt)
    except (OSError, ValueError, KeyError, SystemError):  # a mode or size the format lacks
        assume(False)
    obj = Object(primitive=Primitive.make("plane"), texture=Texture(str(path)))
    try:
        got = texture_image(obj)
    except SceneError as e:
        text = str(e)
        assert text.startswith("texture.image: expected ") and "\n" not in text, text
        return
    with Image.open(path) as back:  # as Pillow reads it back (PNG keeps I;16, not I;16B)
        back.load()
        _texels_as_expected(back, np.ascontiguousarray(got.pixels[::-1]))


def _claimed_png(width: int, height: int, depth: int, color_type: int) -> bytes:
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = struct.pack(">I", zlib.crc32(kind + data))
        return struct.pack(">I", len(data)) + kind + data + crc

    ihdr = struct.pack(">IIBBBBB", width, height, depth, color_type, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(b"\0"))
        + chunk(b"IEND", b"")
    )


@HOSTILE
@given(
    width=st.one_of(st.integers(0, 8), st.integers(13_400, 2**31 - 1)),
    height=st.one_of(st.integers(0, 8), st.integers(13_400, 2**31 - 1)),
    kind=st.sampled_from([(8, 0), (16, 0), (8, 2), (16, 2), (8, 4), (16, 4), (8, 6), (16, 6)]),
)
def test_png_headers_claiming_any_size(width, height, kind, tmp_path_factory):
    """A PNG claiming any size up to 2**31 - 1 a side, of every color type at 8 and
    16 bits, with one byte of pixel data: a one-line SceneError naming
    ``texture.image`` (truncated, not a PNG, beyond Pillow's decompression-bomb
    limit), never a traceback or a long allocation. Sizes between 9 and 13,399 a
    side are left out: a few of them pass the limit and Pillow allocates them."""
    import warnings

    from hypothesis import assume

    from glsl_fixedfunc.geometry.textures import texture_image
    from glsl_fixedfunc.model.scene import Object, Primitive, Texture

    assume(width * height <= 64 or width * height > 2 * 89_478_485)
    path = tmp_path_factory.mktemp("fuzz") / "claimed.png"
    path.write_bytes(_claimed_png(width, height, *kind))
    obj = Object(primitive=Primitive.make("plane"), texture=Texture(str(path)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            texture_image(obj)
        except SceneError as e:
            text = str(e)
            assert text.startswith("texture.image: expected ") and "\n" not in text, text
            if width * height > 2 * 89_478_485:
                assert "decompression-bomb limit" in text, text
            return
    raise AssertionError(f"a {width} x {height} PNG of one byte was read")


# ---------------------------------------------------------------- arrays at the float32 limits

FLOAT32_EDGE = [
    3.4028235e38, float(np.finfo(np.float32).max), float(np.nextafter(2.0**128 - 2.0**103, 0)),
    2.0**128 - 2.0**103, 3.5e38, 1e39, 1e308, math.inf, math.nan, 1.0, 0.5, 0.0, -0.0, 5e-324,
]  # fmt: skip
"""Values about the float32 limit: the largest float32 as printed and as it is, the
largest float64 that rounds to it, the smallest that rounds to infinity, beyond."""


QUAD_VERTICES = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]


@st.composite
def edge_arrays(draw):
    """(field, array) for a Mesh of 4 vertices: an ordinary array with one value
    about the float32 limit (either sign) at a random place."""
    field = draw(st.sampled_from(["vertices", "normals", "uv", "colors"]))
    columns = {"vertices": 3, "normals": 3, "uv": 2, "colors": draw(st.sampled_from([3, 4]))}
    base = {
        "vertices": QUAD_VERTICES,
        "normals": [[0, 0, 1]] * 4,
        "uv": [[0, 0], [1, 0], [1, 1], [0, 1]],
        "colors": [[0.2, 0.4, 0.6, 1.0]] * 4,
    }[field]
    a = np.array([row[: columns[field]] for row in base], np.float64)
    value = draw(st.sampled_from(FLOAT32_EDGE)) * draw(st.sampled_from([1.0, -1.0]))
    a[draw(st.integers(0, 3)), draw(st.integers(0, columns[field] - 1))] = value
    return field, a, value


def _fits(value: float) -> bool:
    return math.isfinite(value) and abs(value) < 2.0**128 - 2.0**103


@HOSTILE
@given(case=edge_arrays())
def test_mesh_arrays_at_the_float32_limits(case, renderer):
    """Vertices, normals and texture coordinates: accepted exactly where every
    value is finite and rounds to a finite float32 (3.4028235e38 and FLOAT32_MAX
    are, 3.5e38 is not), refused naming the field and the row otherwise; colors
    are floats in [0, 1]. The same arrays as a Trimesh are accepted and refused
    alike, and what is accepted draws without an exception."""
    import trimesh

    from glsl_fixedfunc.geometry.triangles import memory_triangles
    from glsl_fixedfunc.model.mesh import Mesh
    from glsl_fixedfunc.model.scene import Camera, Object, Output, Scene

    field, a, value = case
    faces = [[0, 1, 2], [0, 2, 3]]
    vertices = a if field == "vertices" else np.array(QUAD_VERTICES, np.float64)
    kwargs = {} if field == "vertices" else {field: a}
    ok = _fits(value) if field != "colors" else 0.0 <= value <= 1.0
    try:
        m = Mesh(vertices, faces, **kwargs)
    except SceneError as e:
        assert not ok, str(e)
        text = str(e)
        assert text.startswith(f"{field}: expected ") and "\n" not in text, text
        assert "row " in text or field == "colors", text
    else:
        assert ok, f"{field} with {value!r} was accepted"
        s = Scene(
            objects=(Object(mesh=m, normals="mesh" if field == "normals" else None),),
            camera=Camera(projection="ortho", ortho=(-2, 2, -2, 2)),
            output=Output(size=(8, 8)),
        )
        assert np.isfinite(renderer.render(s, float_color=True).float_color).all()
    if field in ("vertices", "uv"):  # a Trimesh of the same arrays
        tm = trimesh.Trimesh(vertices, faces, process=False)
        if field == "uv":
            tm.visual = trimesh.visual.TextureVisuals(uv=a)
        try:
            memory_triangles(tm)
        except SceneError as e:
            assert not ok, str(e)
            assert str(e).startswith("mesh: expected ") and "\n" not in str(e)
        else:
            assert ok, f"a Trimesh's {field} with {value!r} was accepted"


@HOSTILE
@given(value=st.sampled_from(FLOAT32_EDGE), sign=st.sampled_from([1.0, -1.0]))
def test_numpy_matrices_at_the_float32_limits(value, sign):
    """An Object's matrix given as a numpy array is checked as a list is (the fast
    path for arrays took 1e39)."""
    from glsl_fixedfunc.model.scene import Object, Primitive

    m = np.eye(4)
    m[1, 3] = value * sign
    try:
        Object(primitive=Primitive.make("plane"), matrix=m)
    except SceneError as e:
        assert not _fits(value), str(e)
        assert str(e).startswith("matrix[1][3]: expected a")
    else:
        assert _fits(value)
