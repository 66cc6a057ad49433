"""glTF texture coordinate sets beyond TEXCOORD_0: trimesh reads set 0 alone, the
others are read from the file's accessors in the vertex order trimesh gives."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

from glsl_fixedfunc import Mesh, Object, Output, Scene, Texture
from glsl_fixedfunc.errors import MeshError
from glsl_fixedfunc.geometry.triangles import build_mesh, load_mesh_file

POSITIONS = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
INDICES = np.array([0, 1, 2, 0, 2, 3], np.uint16)
SET0 = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)  # glTF: origin top-left
SET1 = np.array([[0.25, 0.75], [2.0, 0.5], [0.125, -1.0], [0.5, 0.0]], np.float32)
SET2 = np.array([[0, 65535], [65535, 32768], [1000, 0], [12345, 54321]], np.uint16)


def _glb(attributes: dict[str, np.ndarray], *, normalized: bool = True, count=None) -> bytes:
    """A GLB of one quad: POSITION, indices and the given TEXCOORD_n arrays, one
    bufferView each in the BIN chunk, with a material (trimesh reads the texture
    coordinates of primitives with a material only)."""
    arrays = {"POSITION": POSITIONS, **attributes}
    blob, views, accessors, attrs = b"", [], [], {}
    for name, a in [*arrays.items(), ("indices", INDICES)]:
        data = np.ascontiguousarray(a).tobytes()
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        blob += data + b"\0" * (-len(data) % 4)
        acc = {
            "bufferView": len(views) - 1,
            "componentType": {np.float32: 5126, np.uint16: 5123, np.uint8: 5121}[a.dtype.type],
            "count": len(a) if count is None or name != "TEXCOORD_1" else count,
            "type": {1: "SCALAR", 2: "VEC2", 3: "VEC3"}[a.shape[1] if a.ndim == 2 else 1],
        }
        if name == "POSITION":
            acc["min"], acc["max"] = a.min(axis=0).tolist(), a.max(axis=0).tolist()
        if a.dtype != np.float32 and name != "indices" and normalized:
            acc["normalized"] = True
        accessors.append(acc)
        if name != "indices":
            attrs[name] = len(accessors) - 1
    gltf = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [
            {"primitives": [{"attributes": attrs, "indices": len(accessors) - 1, "material": 0}]}
        ],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1]}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    doc = json.dumps(gltf).encode()
    doc += b" " * (-len(doc) % 4)
    chunks = struct.pack("<II", len(doc), 0x4E4F534A) + doc
    chunks += struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def _flipped(a: np.ndarray) -> np.ndarray:
    out = np.asarray(a, np.float64).copy()
    out[:, 1] = 1.0 - out[:, 1]
    return out


def test_the_second_set_is_the_one_written(tmp_path):
    path = tmp_path / "quad.glb"
    path.write_bytes(_glb({"TEXCOORD_0": SET0, "TEXCOORD_1": SET1, "TEXCOORD_2": SET2}))
    tri = load_mesh_file(str(path))
    assert len(tri.vertices) == 4
    np.testing.assert_array_equal(tri.uv, _flipped(SET0))  # trimesh's own set 0
    assert tri.uv_sets_problem is None and len(tri.uv_sets) == 2
    np.testing.assert_array_equal(tri.uv_sets[0], _flipped(SET1))
    np.testing.assert_array_equal(tri.uv_sets[1], _flipped(SET2 / 65535.0))
    obj = Object(mesh=str(path), textures=[Texture("t.png", uv_set=1), Texture("t.png", uv_set=2)])
    arrays = build_mesh(obj, "gouraud")
    order = np.asarray(arrays.positions, np.float64)
    # each drawn vertex carries its own vertex's sets, whatever the drawn order
    for k, want in ((1, SET1), (2, SET2 / 65535.0)):
        drawn = getattr(arrays, f"uv{k}")
        for p, uv in zip(order, drawn, strict=True):
            v = int(np.argmin(np.abs(POSITIONS - p).sum(axis=1)))
            np.testing.assert_allclose(uv, _flipped(want)[v], atol=1e-7)


def test_a_file_with_set_0_alone_has_no_more_sets(tmp_path):
    path = tmp_path / "one.glb"
    path.write_bytes(_glb({"TEXCOORD_0": SET0}))
    tri = load_mesh_file(str(path))
    assert tri.uv_sets == () and tri.uv_sets_problem is None


def test_a_set_that_cannot_be_read_is_an_error_naming_the_file_and_key(tmp_path):
    path = tmp_path / "short.glb"
    path.write_bytes(_glb({"TEXCOORD_0": SET0, "TEXCOORD_1": SET1}, count=3))
    tri = load_mesh_file(str(path))  # set 0 draws as before
    assert tri.uv_sets == () and "TEXCOORD_1 has 3 entries for 4 vertices" in tri.uv_sets_problem
    build_mesh(Object(mesh=str(path), texture=Texture("t.png")), "gouraud")
    obj = Object(mesh=str(path), textures=[None, Texture("t.png", uv_set=1)])
    with pytest.raises(MeshError) as e:
        build_mesh(obj, "gouraud")
    message = str(e.value)
    assert "textures[1].uv_set" in message and "short.glb" in message
    assert "TEXCOORD_1 has 3 entries for 4 vertices" in message


def test_component_types_outside_the_specification_are_named(tmp_path):
    path = tmp_path / "raw.glb"
    path.write_bytes(_glb({"TEXCOORD_0": SET0, "TEXCOORD_1": SET2}, normalized=False))
    tri = load_mesh_file(str(path))
    assert tri.uv_sets == ()
    assert "TEXCOORD_1 of component type 5123 is not normalized" in tri.uv_sets_problem


def test_drawn_as_the_same_mesh_in_memory(tmp_path, renderer):
    """The GLB's set 1 draws what Mesh(uv=[set 0, set 1]) with the same arrays draws."""
    from PIL import Image

    y, x = np.mgrid[0:8, 0:8]
    px = np.stack([x * 32, y * 32, (x + y) % 2 * 255, np.full_like(x, 255)], -1).astype(np.uint8)
    Image.fromarray(px).save(tmp_path / "t.png")
    path = tmp_path / "quad.glb"
    path.write_bytes(_glb({"TEXCOORD_0": SET0, "TEXCOORD_1": SET1}))
    tex = Texture(str(tmp_path / "t.png"), uv_set=1, filter="nearest")
    memory = Mesh(
        POSITIONS.astype(np.float64),
        INDICES.reshape(-1, 3),
        uv=[_flipped(SET0), _flipped(SET1)],
    )

    def draw(mesh):
        obj = Object(mesh=mesh, lighting=False, textures=[tex])
        return renderer.render(Scene(objects=(obj,), output=Output(size=(32, 32)))).color

    from_file, from_memory = draw(str(path)), draw(memory)
    assert len(np.unique(from_file.reshape(-1, 4), axis=0)) > 4  # the texture shows
    np.testing.assert_array_equal(from_file, from_memory)


@pytest.mark.parametrize("where", ["data_uri", "bin_file"])
def test_gltf_text_files_with_their_buffers(tmp_path, where):
    import base64

    glb = _glb({"TEXCOORD_0": SET0, "TEXCOORD_1": SET1})
    size = struct.unpack_from("<I", glb, 12)[0]
    gltf = json.loads(glb[20 : 20 + size])
    blob = glb[20 + size + 8 :]
    if where == "data_uri":
        uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    else:
        (tmp_path / "quad.bin").write_bytes(blob)
        uri = "quad.bin"
    gltf["buffers"] = [{"byteLength": len(blob), "uri": uri}]
    path = tmp_path / "quad.gltf"
    path.write_text(json.dumps(gltf))
    tri = load_mesh_file(str(path))
    assert tri.uv_sets_problem is None
    np.testing.assert_array_equal(tri.uv_sets[0], _flipped(SET1))
