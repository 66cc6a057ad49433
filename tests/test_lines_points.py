"""Points and lines (OpenGL 2.1 sections 2.6.1, 3.3, 3.4), polygon modes and
polygon offset (3.5.4, 3.5.5): the scene model and its exact messages, and the
renderer against Mesa's own fixed-function pipeline (the legacy oracle) pixel by
pixel and depth by depth, lit and unlit, flat and smooth, wide lines and large
points, at the pixel ties where the placement rules show, multisampled, with
each face's polygon mode and every offset enable."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from glsl_fixedfunc import Camera, Light, LightModel, Material, Mesh, Object, Output, Scene
from glsl_fixedfunc.encoding import drawn_point_size
from glsl_fixedfunc.errors import MeshError, SceneError
from glsl_fixedfunc.model.scene import Primitive

MATERIAL = Material(diffuse=(0.8, 0.6, 0.3, 1.0), specular=(0.5, 0.5, 0.5, 1.0), shininess=20.0)
BACK = Material(diffuse=(0.2, 0.6, 0.9, 1.0))
LIGHTS = (
    Light(position=(1.0, 2.0, 3.0, 0.0)),
    Light(position=(-1.0, 0.5, 2.0, 1.0), diffuse=(0.5, 0.8, 0.3, 1.0), specular=(1, 1, 1, 1)),
)
CAMERA = Camera(eye=(0.3, 0.2, 3.5))
W, H = 40, 32
PIXELS = Camera(
    projection="ortho", ortho=(0, W, 0, H), near=-1, far=1, eye=(0, 0, 0), target=(0, 0, -1)
)
"""An orthographic camera on which a vertex (x, y, 0) falls on window position (x, y)."""


def _random_mesh(seed: int = 0, *, colors: bool = False, normals: bool = False) -> Mesh:
    rng = np.random.default_rng(seed)
    v = rng.uniform(-1.0, 1.0, (30, 3))
    return Mesh(
        v,
        lines=np.arange(30),
        colors=rng.uniform(0.0, 1.0, (30, 3)) if colors else None,
        normals=rng.normal(size=(30, 3)) if normals else None,
    )


def _same_as_mesa(renderer, oracle, scene: Scene, lsb: int = 0, depth_steps: int = 0) -> int:
    """Assert the renderer draws ``scene`` as Mesa does: colors within ``lsb``, the
    same pixels covered and the same depth buffer (within ``depth_steps`` steps of
    its 24 bits); returns the pixels covered."""
    ours, mesa = renderer.render(scene), oracle.render(scene)
    diff = np.abs(ours.color.astype(int) - mesa.color.astype(int)).max(axis=-1)
    background = np.round(np.asarray(scene.output.background) * 255).astype(int)
    covered = np.any(mesa.color.astype(int) != background, axis=-1)
    assert np.array_equal(np.any(ours.color.astype(int) != background, axis=-1), covered)
    assert int(diff.max()) <= lsb, f"{int(diff.max())} LSB at {int((diff > lsb).sum())} pixels"
    steps = np.abs(ours.depth.astype(np.float64) - mesa.depth) * 2**24
    assert steps.max() <= depth_steps, f"depth {steps.max()} steps apart"
    return int(covered.sum())


# --------------------------------------------------------------------- the model


def test_defaults_are_gls():
    """Tables 6.11-6.15: width 1, size 1, no smoothing or stipple, both faces
    filled, no offset; the current normal (0, 0, 1) (table 6.5)."""
    o = Object(mesh=Mesh(np.zeros((1, 3))))
    assert o.draw is None and o.normal == (0.0, 0.0, 1.0)
    assert (o.line_width, o.line_smooth, o.line_stipple) == (1.0, False, False)
    assert (o.point_size, o.point_smooth) == (1.0, False)
    assert (o.polygon_mode_front, o.polygon_mode_back) == ("fill", "fill")
    assert (o.polygon_offset_factor, o.polygon_offset_units) == (0.0, 0.0)
    assert not (o.polygon_offset_fill or o.polygon_offset_line or o.polygon_offset_point)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"draw": "quads"},
            'draw: expected one of "triangles", "points", "lines", '
            '"line_strip", "line_loop", got \'quads\'',
        ),
        (
            {"line_width": 0},
            "line_width: expected a number > 0 and at most 255 (Mesa's widest line), got 0",
        ),
        (
            {"line_width": 255.5},
            "line_width: expected a number > 0 and at most 255 (Mesa's widest line), got 255.5",
        ),
        (
            {"point_size": -1.0},
            "point_size: expected a number > 0 and at most 254 (the "
            "largest point drawn exactly), got -1.0",
        ),
        (
            {"point_size": 254.5},
            "point_size: expected a number > 0 and at most 254 (the "
            "largest point drawn exactly), got 254.5",
        ),
        (
            {"line_stipple": True},
            "line_stipple: expected false, got true (GL_LINE_STIPPLE "
            "is not drawn: the core-profile pipeline has no line stipple, and no emulation "
            "of Mesa's stipple counter is exact)",
        ),
        (
            {"point_smooth": True},
            "point_smooth: expected false, got true (GL_POINT_SMOOTH "
            "is not drawn: the core-profile pipeline has no smooth points, and no emulation "
            "of Mesa's antialiased point coverage is exact)",
        ),
        (
            {"polygon_mode_back": "wire"},
            'polygon_mode_back: expected one of "fill", "line", "point", got \'wire\'',
        ),
        ({"polygon_offset_line": 1}, "polygon_offset_line: expected true or false, got 1"),
        ({"normal": (0, 1)}, "normal: expected a list of 3 numbers, got [0, 1]"),
    ],
)
def test_the_keys_are_checked(kwargs, message):
    with pytest.raises(SceneError) as e:
        Object(primitive=Primitive("box"), **kwargs)
    assert str(e.value) == message


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"lines": [[0, 1, 2]]},
            "lines: expected an array of shape (L, 2) or (N,), N >= 2 "
            "(got an array of shape (1, 3) (int64))",
        ),
        ({"lines": [1]}, "lines: expected an array of shape (L, 2) or (N,), N >= 2 (got 1 index)"),
        ({"lines": [0, 3]}, "lines: expected vertex indices in [0, 2] (got indices from 0 to 3)"),
        ({"points": []}, "points: expected an array of shape (P,), P >= 1 (got 0 indices)"),
        (
            {"points": [0.5]},
            "points: expected integer vertex indices (got an array of shape (1,) (float64))",
        ),
        (
            {"edge_flags": [True, False, True]},
            "edge_flags: expected faces with them (edge flags belong to polygons)",
        ),
    ],
)
def test_mesh_lines_and_points_are_checked(kwargs, message):
    with pytest.raises(MeshError) as e:
        Mesh(np.zeros((3, 3)), **kwargs)
    assert str(e.value) == message


def test_what_a_mesh_draws_without_draw(renderer):
    """Triangles where the mesh has faces, else its lines, else its points; a
    mesh of vertices alone is drawn as points, every vertex once."""
    from glsl_fixedfunc.geometry.triangles import build_mesh

    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    both = Mesh(v, faces=[[0, 1, 2]], lines=[0, 3], points=[3])
    assert build_mesh(Object(mesh=both), "gouraud").mode == "triangles"
    assert build_mesh(Object(mesh=both, draw="line_loop"), "gouraud").indices.tolist() == [0, 3]
    assert build_mesh(Object(mesh=both, draw="points"), "gouraud").indices.tolist() == [3]
    assert build_mesh(Object(mesh=Mesh(v, lines=[[0, 1], [2, 3]])), "flat").mode == "lines"
    cloud = build_mesh(Object(mesh=Mesh(v)), "flat")
    assert (cloud.mode, cloud.indices.tolist(), cloud.current_normal) == (
        "points",
        [0, 1, 2, 3],
        True,
    )
    with pytest.raises(SceneError) as e:
        renderer.render(Scene(objects=(Object(mesh=Mesh(v), draw="lines"),)))
    assert str(e.value) == (
        'objects[0].draw: expected a mesh with lines for draw = "lines" (Mesh(lines=...), '
        "OBJ l elements, PLY edges), got Mesh(4 vertices, 0 faces) (the mesh has none)"
    )
    with pytest.raises(SceneError) as e:
        Scene(objects=(Object(mesh=Mesh(v, lines=[0, 1]), draw="triangles"),))
        renderer.render(Scene(objects=(Object(mesh=Mesh(v, lines=[0, 1]), draw="triangles"),)))
    assert 'expected a mesh with faces for draw = "triangles"' in str(e.value)
    with pytest.raises(SceneError) as e:
        renderer.render(Scene(objects=(Object(mesh=Mesh(v), normals="faceted"),)))
    assert str(e.value) == (
        'objects[0].normals: expected "smooth" or "mesh" for an object drawn as points '
        "(faceted normals are per triangle), got 'faceted'"
    )


# ------------------------------------------------------------ against Mesa


def test_drawn_point_size_is_mesas_rounding(oracle):
    """A single point's square in Mesa's pipeline is drawn_point_size(size) pixels
    a side: to 1/256 pixel, then halves rounded down (1.5 draws 1, 3.502 draws 4)."""
    sizes = (0.1, 0.5, 1.0, 1.49, 1.5, 1.51, 2.5, 2.502, 3.5, 3.501, 3.502, 3.503, 4.5, 6.5, 9.0)
    for size in sizes:
        scene = Scene(
            objects=(
                Object(mesh=Mesh(np.array([[20.3, 16.7, 0.0]])), lighting=False, point_size=size),
            ),
            camera=PIXELS,
            output=Output(size=(W, H)),
        )
        ys, xs = np.nonzero(oracle.render(scene).color[..., 0])
        side = drawn_point_size(size)
        assert (xs.max() - xs.min() + 1, ys.max() - ys.min() + 1) == (side, side), size
    assert [drawn_point_size(s) for s in (1.5, 2.5, 2.502, 3.5, 3.502)] == [1, 2, 3, 3, 4]


@pytest.mark.parametrize("draw", ["lines", "line_strip", "line_loop", "points"])
def test_lines_and_points_against_mesa(renderer, oracle, draw):
    """Lit (two lights, one positional with a specular term) and unlit, flat and
    Gouraud, widths and sizes 1 to 4.55, the mesh's normals or the current normal,
    vertex colors tracked by glColorMaterial: Mesa's very pixels and depths."""
    covered = 0
    for lit, shading, width, normals, colors in itertools.product(
        (False, True), ("flat", "gouraud"), (1.0, 2.0, 3.5), (False, True), (False, True)
    ):
        obj = Object(
            mesh=_random_mesh(colors=colors, normals=normals),
            draw=draw,
            lighting=lit,
            shading=shading,
            line_width=width,
            point_size=width * 1.3,
            material=MATERIAL,
            color_material="ambient_and_diffuse" if colors else "none",
            normal=(0.3, 0.4, 0.866),
        )
        scene = Scene(objects=(obj,), lights=LIGHTS, camera=CAMERA, output=Output(size=(80, 60)))
        covered += _same_as_mesa(renderer, oracle, scene)
    assert covered > 24 * 60  # every image has something drawn


@pytest.mark.parametrize("samples", [0, 4])
def test_points_on_pixel_ties_against_mesa(renderer, oracle, samples):
    """Points every quarter pixel (on pixel centers, edges and between): GL 2.1's
    placement of points that are not sprites single-sampled (section 3.3.1, Mesa
    snapping to 1/256 pixel first), squares of the exact size multisampled."""
    g = np.stack(np.meshgrid(np.arange(2, 38, 0.25), np.arange(2, 30, 3.0)), -1).reshape(-1, 2)
    mesh = Mesh(np.c_[g, np.zeros(len(g))])
    for size in (1.0, 2.0, 3.0, 4.0, 5.0, 1.5, 2.5):
        scene = Scene(
            objects=(Object(mesh=mesh, lighting=False, point_size=size, color=(1, 0.5, 0.2, 1)),),
            camera=PIXELS,
            output=Output(size=(W, H), samples=samples),
        )
        _same_as_mesa(renderer, oracle, scene)


@pytest.mark.parametrize("samples", [0, 4])
def test_lines_on_pixel_ties_against_mesa(renderer, oracle, samples):
    """Lines between pixel centers and corners, widths 1 to 3, smooth (blended by
    their coverage) and not."""
    rng = np.random.default_rng(3)
    for width, smooth in itertools.product((1.0, 1.5, 2.0, 3.0), (False, True)):
        pts = np.round(rng.uniform(0, W, (40, 2)) * 2) / 2
        mesh = Mesh(
            np.c_[pts, np.zeros(40)], lines=np.arange(40), colors=rng.uniform(0, 1, (40, 3))
        )
        obj = Object(
            mesh=mesh,
            lighting=False,
            line_width=width,
            line_smooth=smooth,
            blend=smooth,
            blend_src="src_alpha",
            blend_dst="one_minus_src_alpha",
        )
        _same_as_mesa(
            renderer,
            oracle,
            Scene(objects=(obj,), camera=PIXELS, output=Output(size=(W, H), samples=samples)),
        )


def test_a_multisampled_frame_does_not_depend_on_the_frames_before(renderer, oracle):
    """After a single-sampled frame of smooth lines Mesa 22.3 antialiases lines
    into multisampled framebuffers, GL_LINE_SMOOTH on or off, until it draws an
    unsmoothed line single-sampled; both renderers make it forget, so a
    multisampled frame is what a fresh context draws (GL 2.1 section 3.2.1)."""
    from glsl_fixedfunc import Renderer
    from glsl_fixedfunc.verify.legacy import LegacyRenderer

    rng = np.random.default_rng(3)
    pts = np.round(rng.uniform(0, W, (40, 2)) * 2) / 2
    mesh = Mesh(np.c_[pts, np.zeros(40)], lines=np.arange(40))

    def scene(samples: int, smooth: bool) -> Scene:
        obj = Object(mesh=mesh, lighting=False, line_smooth=smooth)
        return Scene(objects=(obj,), camera=PIXELS, output=Output(size=(W, H), samples=samples))

    with Renderer() as fresh_renderer, LegacyRenderer() as fresh_oracle:
        first = fresh_renderer.render(scene(4, False)).color
        assert np.array_equal(fresh_oracle.render(scene(4, False)).color, first)
        for drawer in (renderer, oracle):
            drawer.render(scene(0, True))
            assert np.array_equal(drawer.render(scene(4, False)).color, first)
            assert np.array_equal(drawer.render(scene(4, True)).color, first)


def test_the_current_normal_lights_a_mesh_without_normals(renderer, oracle):
    """A mesh of lines without normals is lit with Object.normal, which Mesa is
    given as glNormal3f with the normal array off (section 2.7)."""
    for normal in ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.6, -0.8, 0.0)):
        obj = Object(mesh=_random_mesh(), line_width=2.0, material=MATERIAL, normal=normal)
        scene = Scene(objects=(obj,), lights=LIGHTS, camera=CAMERA, output=Output(size=(80, 60)))
        _same_as_mesa(renderer, oracle, scene)
    lit = [
        renderer.render(replace(scene, objects=(replace(obj, normal=n),))).color
        for n in ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0))
    ]
    assert not np.array_equal(*lit)


def test_phong_lines_light_each_fragment(renderer, oracle):
    """Phong shading interpolates the normal along a line and lights each
    fragment; where the lighting is the same along a line (one normal, a
    directional light, an infinite viewer) that is Mesa's Gouraud line."""
    obj = Object(
        mesh=_random_mesh(),
        line_width=3.0,
        material=MATERIAL,
        shading="phong",
        normal=(0.3, 0.4, 0.866),
    )
    scene = Scene(objects=(obj,), lights=LIGHTS[:1], camera=CAMERA, output=Output(size=(80, 60)))
    _same_as_mesa(renderer, oracle, scene, lsb=1)
    # with normals that differ per vertex, per fragment lighting is not per vertex
    varied = replace(scene, objects=(replace(obj, mesh=_random_mesh(normals=True)),))
    gouraud = renderer.render(varied.with_shading("gouraud")).color.astype(int)
    assert np.abs(renderer.render(varied).color.astype(int) - gouraud).max() > 8


PRIMITIVES = (
    Primitive.make("icosphere", subdivisions=1),
    Primitive.make("torus", major_segments=8, minor_segments=6),
)
OFFSETS = (None, (1.0, 1.0, (True, True, True)), (-2.0, -3.0, (False, True, True)))


@pytest.mark.parametrize("primitive", PRIMITIVES, ids=lambda p: p.kind)
@pytest.mark.parametrize("shading", ["flat", "gouraud"])
def test_polygon_modes_and_offset_against_mesa(renderer, oracle, primitive, shading):
    """Every front and back polygon mode (section 3.5.4), culling either face or
    none, one- and two-sided lighting, polygon offset off, on for every mode, and
    on for lines and points only (3.5.5), over a filled box: Mesa's pixels within
    1 LSB (two-sided Gouraud back faces, as filled objects have them), coverage
    identical, depth identical but for the offset filled faces of an object whose
    other faces are drawn as lines or points (one step of the 24-bit buffer at
    some of their pixels: Mesa offsets them in its draw module with the other
    face, the renderer's pass of filled faces in its rasterizer). The objects
    whose offset would depend on Mesa's first polygon are refused
    (test_an_offset_mesa_decides_by_its_first_polygon)."""
    box = Object(
        primitive=Primitive("box"),
        material=MATERIAL,
        matrix=((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, -0.5), (0, 0, 0, 1)),
    )
    drawn = refused = 0
    for front, back, cull, two_side, offset in itertools.product(
        ("fill", "line", "point"),
        ("fill", "line", "point"),
        ("none", "back", "front"),
        (False, True),
        OFFSETS,
    ):
        kw: dict = {}
        if offset is not None:
            kw = dict(
                polygon_offset_factor=offset[0],
                polygon_offset_units=offset[1],
                polygon_offset_fill=offset[2][0],
                polygon_offset_line=offset[2][1],
                polygon_offset_point=offset[2][2],
            )
        obj = Object(
            primitive=primitive,
            polygon_mode_front=front,
            polygon_mode_back=back,
            cull=cull,
            shading=shading,
            material=MATERIAL,
            back_material=BACK,
            line_width=2.0,
            point_size=3.0,
            **kw,
        )
        scene = Scene(
            objects=(box, obj),
            lights=LIGHTS,
            camera=Camera(eye=(0.5, 0.8, 3.2)),
            light_model=LightModel(two_side=two_side),
            output=Output(size=(72, 64)),
        )
        try:
            renderer.prepare(scene)
        except SceneError:
            refused += 1
            continue
        mixed = front != back and cull == "none" and "fill" in (front, back)
        _same_as_mesa(renderer, oracle, scene, lsb=1, depth_steps=int(mixed and bool(kw)))
        drawn += 1
    assert (drawn, refused) == (3 * 3 * 3 * 2 * 3 - 8, 8)


def test_an_offset_mesa_decides_by_its_first_polygon(renderer, oracle):
    """Mesa offsets the polygons of a draw whose faces have different modes by the
    enable of the first polygon's mode, for every polygon of the draw (its
    draw module's offset stage decides once), where section 3.5.5 offsets each
    polygon by its own: the same object is offset or not as the camera turns it.
    Such objects are refused; with the enables of both modes alike, or a face
    culled, they are drawn as Mesa draws them."""
    obj = Object(
        primitive=Primitive("box"),
        polygon_mode_front="fill",
        polygon_mode_back="line",
        polygon_offset_units=-1000.0,
        polygon_offset_line=True,
    )
    scenes = [
        Scene(
            objects=(replace(obj, polygon_offset_line=False, polygon_offset_fill=False),),
            camera=Camera(eye=eye),
        )
        for eye in ((-3.2, 0.7, 0.9), (3.2, 0.7, 0.9))
    ]
    # Mesa: the first of the box's triangles (its -x face) decides, which faces the
    # first camera and turns its back to the second
    first = [oracle.render(replace(s, objects=(obj,))).depth for s in scenes]
    plain = [oracle.render(s).depth for s in scenes]
    offset = [bool((f < p).any()) for f, p in zip(first, plain)]
    assert offset[0] != offset[1]
    with pytest.raises(SceneError) as e:
        renderer.render(replace(scenes[0], objects=(obj,)))
    assert str(e.value).startswith(
        "objects[0].polygon_offset_fill: expected the value of polygon_offset_line where "
        'polygon_mode_front is "fill", polygon_mode_back "line" and no face is culled, '
        "got false (Mesa offsets every polygon of such a draw or none"
    )
    for fixed in (replace(obj, polygon_offset_fill=True), replace(obj, cull="back")):
        for s in scenes:
            _same_as_mesa(renderer, oracle, replace(s, objects=(fixed,)))


def _icosphere_mesh(flags: np.ndarray | None) -> Mesh:
    import trimesh

    t = trimesh.creation.icosphere(subdivisions=1)
    return Mesh(t.vertices, t.faces, edge_flags=flags)


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
def test_edge_flags_against_mesa(renderer, oracle, shading):
    """glEdgeFlagPointer (section 2.6.2): in line mode an edge whose first vertex's
    flag is false is not drawn, in point mode such a vertex; fill ignores them.
    Mesa's pixels within 1 LSB, its coverage and depth, and the flags change the
    image wherever a face is outlined."""
    rng = np.random.default_rng(5)
    for front, back, cull, two_side in itertools.product(
        ("fill", "line", "point"), ("fill", "line", "point"), ("none", "back"), (False, True)
    ):
        flags = rng.uniform(size=42) < 0.6
        obj = Object(
            mesh=_icosphere_mesh(flags),
            polygon_mode_front=front,
            polygon_mode_back=back,
            cull=cull,
            shading=shading,
            material=MATERIAL,
            back_material=BACK,
            line_width=2.0,
            point_size=3.0,
        )
        scene = Scene(
            objects=(obj,),
            lights=LIGHTS,
            camera=Camera(eye=(0.5, 0.8, 3.2)),
            light_model=LightModel(two_side=two_side),
            output=Output(size=(72, 64)),
        )
        _same_as_mesa(renderer, oracle, scene, lsb=1)
        unflagged = replace(scene, objects=(replace(obj, mesh=_icosphere_mesh(None)),))
        changed = not np.array_equal(renderer.render(scene).color, renderer.render(unflagged).color)
        assert changed == (front != "fill" or (back != "fill" and cull == "none"))


# ------------------------------------------------------------- mesh files

SQUARE = np.array([[-0.8, -0.6, 0.0], [0.7, -0.7, 0.2], [0.6, 0.8, -0.1], [-0.7, 0.5, 0.1]])
SQUARE_COLORS = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 0]], np.uint8)


def _obj_text(faces: bool) -> str:
    rows = [
        "v " + " ".join(repr(float(c)) for c in (*v, *(col / 255.0)))
        for v, col in zip(SQUARE, SQUARE_COLORS)
    ]
    if faces:
        rows.append("f 1 2 3")
    rows += ["l 1 2 3/1 4", "l -1 1", "p 2 3"]
    return "\n".join(rows) + "\n"


def _ply_text(binary: bool) -> bytes:
    import struct

    header = [
        "ply",
        "format binary_little_endian 1.0" if binary else "format ascii 1.0",
        "element vertex 4",
        *(f"property float {k}" for k in "xyz"),
        *(f"property uchar {k}" for k in ("red", "green", "blue")),
        "element edge 4",
        "property int vertex1",
        "property int vertex2",
        "end_header",
    ]
    edges = [(0, 1), (1, 2), (2, 3), (3, 0)]
    if not binary:
        rows = [
            " ".join([*(repr(float(np.float32(c))) for c in v), *(str(int(c)) for c in col)])
            for v, col in zip(SQUARE, SQUARE_COLORS)
        ]
        rows += [f"{a} {b}" for a, b in edges]
        return ("\n".join(header + rows) + "\n").encode()
    body = b"".join(struct.pack("<fffBBB", *v, *col) for v, col in zip(SQUARE, SQUARE_COLORS))
    body += b"".join(struct.pack("<ii", a, b) for a, b in edges)
    return ("\n".join(header) + "\n").encode() + body


def _square_mesh() -> Mesh:
    return Mesh(
        SQUARE,
        lines=[[0, 1], [1, 2], [2, 3], [3, 0]],
        points=[1, 2],
        colors=SQUARE_COLORS,
    )


@pytest.mark.parametrize("name", ["lines.obj", "mixed.obj", "ascii.ply", "binary.ply"])
def test_lines_of_mesh_files(renderer, oracle, tmp_path, name):
    """OBJ l and p elements (polylines as segments, a/t and negative indices), PLY
    edge elements in ASCII and binary, with their vertex colors: drawn as the
    same Mesh in memory is, and as Mesa draws them; a file with faces draws them
    unless the object asks for lines."""
    path = tmp_path / name
    if name.endswith(".obj"):
        path.write_text(_obj_text(faces=name == "mixed.obj"))
    else:
        path.write_bytes(_ply_text(binary=name == "binary.ply"))
    draws = ["lines", "line_loop", None] + (["points"] if name == "lines.obj" else [])
    for draw in draws:
        kw = dict(draw=draw, lighting=False, line_width=3.0, point_size=5.0)
        from_file = Scene(objects=(Object(mesh=str(path), **kw),), output=Output(size=(64, 48)))
        in_memory = replace(from_file, objects=(Object(mesh=_square_mesh(), **kw),))
        if name == "mixed.obj" and draw is None:
            triangle = Mesh(SQUARE[:3], [[0, 1, 2]], colors=SQUARE_COLORS[:3])
            in_memory = replace(from_file, objects=(Object(mesh=triangle, **kw),))
        image = renderer.render(from_file).color
        assert np.array_equal(image, renderer.render(in_memory).color), draw
        assert (image[..., :3] > 0).any()
        _same_as_mesa(renderer, oracle, from_file)


def test_point_clouds_of_mesh_files(renderer, oracle, tmp_path):
    """An OBJ or PLY file of vertices alone is a point cloud, drawn as points."""
    ply = tmp_path / "cloud.ply"
    ply.write_bytes(_ply_text(binary=False).split(b"element edge")[0] + b"end_header\n"
                    + b"\n".join(_ply_text(binary=False).split(b"end_header\n")[1].split(b"\n")[:4])
                    + b"\n")  # fmt: skip
    obj = tmp_path / "cloud.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in SQUARE))
    for path in (ply, obj):
        scene = Scene(objects=(Object(mesh=str(path), lighting=False, point_size=4.0),),
                      output=Output(size=(64, 48)))  # fmt: skip
        image = renderer.render(scene).color
        assert (image[..., :3].max(axis=-1) > 0).sum() == 4 * 16
        _same_as_mesa(renderer, oracle, scene)


def test_mesh_file_line_errors(renderer, tmp_path):
    path = tmp_path / "bad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nl 1 3\n")
    with pytest.raises(SceneError) as e:
        renderer.render(Scene(objects=(Object(mesh=str(path)),)))
    assert str(e.value) == (
        f"objects[0].mesh: expected a mesh file whose lines and points can be read, got "
        f"'{path}' (lines name a vertex beyond the 2 the file has)"
    )
    path.write_text("v 0 0 0\nv 1 0 0\nl 1 x\n")
    with pytest.raises(SceneError) as e:
        renderer.render(Scene(objects=(Object(mesh=str(path)),)))
    assert str(e.value).endswith("(line 3: 'x' is no vertex index)")


def test_scene_files_draw_lines(renderer, tmp_path):
    """The keys in a scene file, with the file and key path in every message."""
    from glsl_fixedfunc.model.loader import load_scene

    (tmp_path / "square.ply").write_bytes(_ply_text(binary=False))
    scene_file = tmp_path / "lines.toml"
    scene_file.write_text(
        '[output]\nsize = [64, 48]\n[[objects]]\nmesh = "square.ply"\ndraw = "line_loop"\n'
        "line_width = 3.0\nlighting = false\n"
    )
    scene = load_scene(scene_file)
    assert scene.objects[0].draw == "line_loop" and scene.objects[0].line_width == 3.0
    memory = replace(scene, objects=(replace(scene.objects[0], mesh=_square_mesh()),))
    assert np.array_equal(renderer.render(scene).color, renderer.render(memory).color)
    scene_file.write_text('[[objects]]\nprimitive = { kind = "box" }\npoint_size = 300\n')
    with pytest.raises(SceneError) as e:
        load_scene(scene_file)
    assert str(e.value) == (
        f"{scene_file}: objects[0].point_size: expected a number > 0 and at most 254 (the "
        "largest point drawn exactly), got 300"
    )


def test_nothing_of_an_objects_rasterization_reaches_the_next(renderer, oracle):
    """A filled box offset back (GL_POLYGON_OFFSET_FILL), then the same box unlit in
    GL's initial state, which wins the depth test wherever it is drawn; and lines,
    points and outlines before filled objects."""
    offset = Object(primitive=Primitive("box"), material=MATERIAL, polygon_offset_fill=True,
                    polygon_offset_factor=1.0, polygon_offset_units=1.0)  # fmt: skip
    plain = Object(primitive=Primitive("box"), lighting=False, color=(1.0, 1.0, 0.0, 1.0))
    scene = Scene(objects=(offset, plain), lights=LIGHTS, camera=Camera(eye=(1.5, 1.2, 2.5)),
                  output=Output(size=(80, 60)))  # fmt: skip
    covered = _same_as_mesa(renderer, oracle, scene)
    yellow = np.all(renderer.render(scene).color == (255, 255, 0, 255), axis=-1)
    assert yellow.sum() == covered
    before = (
        Object(mesh=_random_mesh(), line_width=5.0, line_smooth=True, lighting=False),
        Object(mesh=_random_mesh(), draw="points", point_size=7.0, lighting=False),
        Object(primitive=Primitive("box"), polygon_mode_front="line", polygon_mode_back="point"),
    )
    for first in before:
        _same_as_mesa(renderer, oracle, replace(scene, objects=(first, plain)))


# ------------------------------------------------ export, replay, FixedFunction


def _raster_scenes() -> dict[str, Scene]:
    """Points, lines, polygon modes, edge flags and offset, lit, for the export."""
    import trimesh

    t = trimesh.creation.icosphere(subdivisions=1)
    offset_box = Object(primitive=Primitive("box"), material=MATERIAL, polygon_offset_fill=True,
                        polygon_offset_factor=1.0, polygon_offset_units=1.0)  # fmt: skip
    box_cam = Camera(eye=(1.5, 1.2, 2.5))
    return {
        "strip": Scene(
            objects=(
                Object(
                    mesh=_random_mesh(colors=True),
                    draw="line_strip",
                    line_width=3.0,
                    material=MATERIAL,
                    color_material="diffuse",
                ),
            ),  # fmt: skip
            lights=LIGHTS,
            camera=CAMERA,
            output=Output(size=(80, 60)),
        ),  # fmt: skip
        "points": Scene(
            objects=(
                Object(
                    mesh=_random_mesh(normals=True),
                    draw="points",
                    point_size=4.0,
                    material=MATERIAL,
                ),
            ),  # fmt: skip
            lights=LIGHTS,
            camera=CAMERA,
            output=Output(size=(80, 60)),
        ),  # fmt: skip
        "points_msaa": Scene(
            objects=(
                Object(
                    mesh=_random_mesh(normals=True),
                    draw="points",
                    point_size=3.5,
                    material=MATERIAL,
                ),
            ),  # fmt: skip
            lights=LIGHTS,
            camera=CAMERA,
            output=Output(size=(80, 60), samples=4),
        ),  # fmt: skip
        "offset": Scene(
            objects=(
                offset_box,
                Object(primitive=Primitive("box"), lighting=False, color=(1, 1, 0, 1)),
            ),  # fmt: skip
            lights=LIGHTS,
            camera=box_cam,
            output=Output(size=(80, 60)),
        ),  # fmt: skip
        "wire": Scene(
            objects=(
                offset_box,
                Object(
                    primitive=Primitive("box"),
                    polygon_mode_front="line",
                    polygon_mode_back="line",
                    lighting=False,
                    color=(0, 0, 0, 1),
                    line_width=2.0,
                ),
            ),  # fmt: skip
            lights=LIGHTS,
            camera=box_cam,
            output=Output(size=(80, 60)),
        ),  # fmt: skip
        "flags": Scene(
            objects=(
                Object(
                    mesh=Mesh(t.vertices, t.faces, edge_flags=np.arange(42) % 3 > 0),
                    polygon_mode_front="line",
                    polygon_mode_back="point",
                    point_size=3.0,
                    material=MATERIAL,
                    back_material=BACK,
                ),
            ),  # fmt: skip
            lights=LIGHTS,
            light_model=LightModel(two_side=True),
            camera=CAMERA,
            output=Output(size=(80, 60)),
        ),  # fmt: skip
    }


NOT_ES = {"wire", "flags"}
"""The scenes of _raster_scenes with polygon modes: OpenGL ES and WebGL 2 have none."""


def test_legacy_calls_replay_as_mesa_draws(renderer, oracle):
    """export --legacy-calls prints glLineWidth, glPointSize, glPolygonMode (per face
    where they differ), glPolygonOffset and its enables, GL_LINE_SMOOTH,
    glNormal3f, glEdgeFlagPointer and the primitive; replayed on Mesa's pipeline
    they draw Mesa's image, which is the renderer's."""
    from glsl_fixedfunc.export import legacy_calls
    from glsl_fixedfunc.render.plan import plan_scene

    scenes = _raster_scenes()
    for name, scene in scenes.items():
        text = legacy_calls(plan_scene(scene))
        replayed = oracle.replay(text, scene)
        assert np.array_equal(replayed.color, oracle.render(scene).color), name
        assert np.array_equal(replayed.color, renderer.render(scene).color), name
    text = legacy_calls(plan_scene(scenes["flags"]))
    for call in (
        "glPolygonMode(GL_FRONT, GL_LINE);",
        "glPolygonMode(GL_BACK, GL_POINT);",
        "glPointSize(3.0f);",
        "glEnableClientState(GL_EDGE_FLAG_ARRAY); glEdgeFlagPointer(0, edgeflags);",
    ):
        assert call in text, call
    text = legacy_calls(plan_scene(scenes["wire"]))
    assert "glPolygonOffset(1.0f, 1.0f);" in text and "glEnable(GL_POLYGON_OFFSET_FILL);" in text
    assert "glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);" in text
    text = legacy_calls(plan_scene(Scene(objects=(Object(mesh=_random_mesh()),))))
    assert "glNormal3f(0.0f, 0.0f, 1.0f);" in text and "glDrawElements(GL_LINES, 30," in text


@pytest.mark.parametrize("target", ["glsl330", "es300"])
def test_exported_files_draw_the_renderers_pixels(renderer, tmp_path, target):
    """From the files alone (verify/exported.py, ctypes), each pass of uniforms.json's
    raster entry: the renderer's pixels exactly, wide lines in OpenGL ES too."""
    from glsl_fixedfunc.export import export_scene
    from glsl_fixedfunc.verify.exported import draw_export

    for name, scene in _raster_scenes().items():
        if target == "es300" and name in NOT_ES:
            continue
        export_scene(scene, target, tmp_path / name)
        assert np.array_equal(draw_export(tmp_path / name), renderer.render(scene).color), name


def test_uniforms_json_describes_the_passes(tmp_path):
    import json

    from glsl_fixedfunc.export import export_scene

    scenes = _raster_scenes()
    export_scene(scenes["flags"], "glsl330", tmp_path / "flags")
    doc = json.loads((tmp_path / "flags" / "uniforms.json").read_text())
    raster = doc["objects"][0]["raster"]
    assert raster["mode"] == "TRIANGLES" and raster["line_width"] == 1.0
    (front, back) = raster["passes"]
    assert (front["polygon_mode"], front["cull"]) == ("LINE", "BACK")
    assert (back["polygon_mode"], back["cull"]) == ("POINT", "FRONT")
    assert back["uniforms"] == {
        "u_point_size": 4.0,
        "u_point_square": 3.0,
        "u_viewport": [0.0, 0.0, 80.0, 60.0],
    }
    assert back["enable"] == ["PROGRAM_POINT_SIZE"]
    assert set(doc["variants"]) == {front["variant"], back["variant"]}
    assert raster["gl_enums"]["PROGRAM_POINT_SIZE"] == 0x8642
    names = {a["name"]: a["location"] for a in doc["objects"][0]["attributes"]}
    assert names["in_edge_corner"] == 4 and names["in_edge_flags"] == 5
    export_scene(scenes["points_msaa"], "es300", tmp_path / "msaa")
    doc = json.loads((tmp_path / "msaa" / "uniforms.json").read_text())
    (only,) = doc["objects"][0]["raster"]["passes"]
    assert only["uniforms"]["u_point_square"] == 0.0 and only["uniforms"]["u_point_size"] == 3.5
    assert only["enable"] == []  # OpenGL ES takes gl_PointSize always
    export_scene(Scene(objects=(Object(primitive=Primitive("box")),)), "glsl330", tmp_path / "b")
    doc = json.loads((tmp_path / "b" / "uniforms.json").read_text())
    assert "raster" not in doc["objects"][0]  # filled triangles in GL's initial state


@pytest.mark.parametrize(
    ("change", "target", "message"),
    [
        ({"polygon_mode_back": "line"}, "es300", 'objects[0].polygon_mode_back: expected "fill" '
         "for export --target es300 (OpenGL ES 3.0 and WebGL 2 have no glPolygonMode; export "
         "for glsl330), got 'line'"),
        ({"draw": "lines", "line_smooth": True}, "webgl2", "objects[0].line_smooth: expected "
         "false for export --target webgl2 (OpenGL ES 3.0 and WebGL 2 have no GL_LINE_SMOOTH; "
         "export for glsl330), got true"),
        ({"draw": "line_loop", "line_width": 2.0}, "webgl2", "objects[0].line_width: expected 1 "
         "for export --target webgl2 (WebGL 2 draws lines 1 pixel wide: Chromium's "
         "ALIASED_LINE_WIDTH_RANGE is [1, 1]; export for glsl330 or es300), got 2.0"),
    ],
)  # fmt: skip
def test_what_es_and_webgl_cannot_draw_is_refused(change, target, message):
    from glsl_fixedfunc.export import export_files

    scene = Scene(objects=(replace(Object(mesh=_random_mesh()), **change),))
    if "polygon_mode_back" in change:
        scene = Scene(objects=(Object(primitive=Primitive("box"), **change),))
    with pytest.raises(SceneError) as e:
        export_files(scene, target)
    assert str(e.value) == message
    export_files(scene, "glsl330")  # what OpenGL 3.3 draws


def test_fixed_function_draws_the_passes(renderer):
    """FixedFunction.draw in an application's own context: each pass as the
    renderer draws it, bit for bit."""
    import moderngl

    from glsl_fixedfunc.render.fixed_function import FixedFunction
    from glsl_fixedfunc.shading.uniforms import clamped_color

    ctx = moderngl.create_standalone_context(backend="egl", require=330)
    try:
        with ctx:
            ff = FixedFunction(ctx)
            for name, scene in _raster_scenes().items():
                if scene.output.samples:
                    continue
                width, height = scene.output.size
                fbo = ctx.framebuffer([ctx.renderbuffer((width, height))],
                                      ctx.depth_renderbuffer((width, height)))  # fmt: skip
                fbo.use()
                ctx.enable_only(moderngl.DEPTH_TEST)
                fbo.clear(*clamped_color(scene.output.background), depth=1.0)
                for i, obj in enumerate(scene.objects):
                    vbo = ctx.buffer(ff.vertex_data(scene, i))
                    ibo = ctx.buffer(ff.index_data(scene, i))
                    ff.bind(scene, i)
                    ctx.front_face = obj.front_face
                    ff.draw(scene, i, vbo, ibo)
                    vbo.release()
                    ibo.release()
                image = np.frombuffer(fbo.read(components=4), np.uint8).reshape(height, width, 4)
                assert np.array_equal(image[::-1], renderer.render(scene).color), name
                fbo.release()
            ff.release()
    finally:
        ctx.release()


def test_the_webgl2_page_draws_points_and_lines(renderer, tmp_path):
    """In headless Chromium (SwiftShader's WebGL 2): points, single-sampled, on
    pixel ties and lit, are the renderer's pixels exactly (the square placed by
    the program); lines are SwiftShader's, not Mesa's rasterization: measured,
    11 of 443 covered pixels differ in coverage and 41 by more than 2 LSB on the
    lit strip; multisampled points 12 of 470 (its sample positions); the offset
    box 2 edge pixels."""
    from glsl_fixedfunc.export import export_scene
    from glsl_fixedfunc.verify.exported import browser_images, find_browser

    if find_browser() is None:
        pytest.skip("no headless Chromium (scripts/system-deps.sh installs it)")
    g = np.stack(np.meshgrid(np.arange(2, 38, 0.25), np.arange(2, 30, 3.0)), -1).reshape(-1, 2)
    scenes = {name: s for name, s in _raster_scenes().items() if name not in NOT_ES}
    scenes["strip"] = replace(
        scenes["strip"], objects=(replace(scenes["strip"].objects[0], line_width=1.0),)
    )
    scenes["ties"] = Scene(
        objects=(Object(mesh=Mesh(np.c_[g, np.zeros(len(g))]), lighting=False, point_size=3.0),),
        camera=PIXELS,
        output=Output(size=(W, H)),
    )
    pages = []
    for name, scene in scenes.items():
        export_scene(scene, "webgl2", tmp_path / name)
        pages.append(tmp_path / name / "index.html")
    bounds = {"points": 0, "ties": 0, "strip": 15, "points_msaa": 16, "offset": 3}
    for (name, scene), image in zip(scenes.items(), browser_images(pages)):
        ours = renderer.render(scene).color
        covered = ours[..., :3].max(axis=-1) > 0
        differs = covered != (image[..., :3].max(axis=-1) > 0)
        assert covered.sum() > 400, name
        assert differs.sum() <= bounds[name], (name, int(differs.sum()))
        if bounds[name] == 0:
            assert np.array_equal(image, ours), name


@pytest.mark.parametrize("name", ["sphere as points", "points + point light + local viewer",
                                  "sphere polygon mode point", "points + msaa"])  # fmt: skip
def test_phong_points_of_the_feature_matrix_against_mesa(renderer, oracle, name):
    """The feature matrix's point rows with the sphere in Phong shading (the floor
    in Gouraud, which Mesa has): a point is lit at its vertex, so Phong points are
    Mesa's within 1 LSB, coverage identical. (Flat and Gouraud: every row of
    feature_matrix.RASTER in test_against_legacy.py; Phong lines and outlines have
    no oracle, Mesa drawing them Gouraud and the float64 reference drawing no
    lines: their coverage is Mesa's, test_phong_lines_cover_what_mesa_covers.)"""
    from glsl_fixedfunc.verify.feature_matrix import configurations

    scene = dict(configurations())[name].with_shading("gouraud")
    sphere = replace(scene.objects[0], shading="phong")
    _same_as_mesa(renderer, oracle, replace(scene, objects=(sphere, *scene.objects[1:])), lsb=1,
                  depth_steps=0)  # fmt: skip


def test_phong_lines_cover_what_mesa_covers(renderer, oracle):
    from glsl_fixedfunc.verify.feature_matrix import RASTER, RASTER_COMBINED, configurations

    for name, scene in configurations():
        if name in RASTER or name in RASTER_COMBINED:
            s = scene.with_shading("phong")
            ours, mesa = renderer.render(s), oracle.render(s)
            assert np.array_equal(ours.depth, mesa.depth), name


def test_the_float64_reference_refuses_points_lines_and_offset():
    from glsl_fixedfunc.errors import RenderError
    from glsl_fixedfunc.verify.reference import ReferenceRenderer

    message = (
        "objects[0]: the float64 reference draws filled triangles only, without polygon "
        "offset; compare points, lines, polygon modes and polygon offset against legacy"
    )
    for obj in (
        Object(mesh=_random_mesh()),
        Object(primitive=Primitive("box"), draw="points"),
        Object(primitive=Primitive("box"), polygon_mode_back="line"),
        Object(primitive=Primitive("box"), polygon_offset_point=True),
    ):
        with pytest.raises(RenderError) as e:
            ReferenceRenderer().render(Scene(objects=(obj,), output=Output(size=(8, 8))))
        assert str(e.value) == message


def test_the_fill_offset_departure_is_noted(renderer, oracle):
    """Filled polygons offset by GL_POLYGON_OFFSET_LINE (against section 3.5.5): Mesa
    offsets them, the renderer too, and compare's notes say so."""
    from glsl_fixedfunc.verify.departures import find_departures

    offset = Object(primitive=Primitive("box"), material=MATERIAL, polygon_offset_line=True,
                    polygon_offset_factor=1.0, polygon_offset_units=1.0)  # fmt: skip
    plain = Object(primitive=Primitive("box"), lighting=False, color=(1.0, 1.0, 0.0, 1.0))
    scene = Scene(objects=(offset, plain), lights=LIGHTS, camera=Camera(eye=(1.5, 1.2, 2.5)),
                  output=Output(size=(80, 60)))  # fmt: skip
    covered = _same_as_mesa(renderer, oracle, scene)
    assert np.all(renderer.render(scene).color == (255, 255, 0, 255), axis=-1).sum() == covered
    (note,) = find_departures(scene)
    assert note.keys == ("objects[0].polygon_offset_line = true",)
    assert note.note().startswith(
        "Mesa 22.3 departs from the specification (filled polygons offset by the line or "
        "point enable): objects[0].polygon_offset_line = true; Mesa offsets filled polygons"
    )
    assert find_departures(replace(scene, objects=(replace(offset, cull="back",
                           polygon_mode_front="line"), plain))) == ()  # fmt: skip
