"""The feature matrix: every lighting feature toggled one at a time and in
combinations, on one base scene. Used by the test suite (each configuration
against Mesa's fixed-function pipeline) and by ``glsl-fixedfunc agreement``,
which prints the table of measured agreement (docs/agreement.md).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace
from importlib import resources

import numpy as np

from ..model.materials import GOLD, JADE
from ..model.scene import (
    BLEND_DST_FACTORS,
    BLEND_EQUATIONS,
    BLEND_FACTORS,
    COMPARE_FUNCS,
    Camera,
    ClipPlane,
    Fog,
    Light,
    LightModel,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
    Texture,
)
from ..model.transforms import matrix_tuple, rotate, scale, translate

JADE_BACK = JADE


def base_scene(size: int = 96) -> Scene:
    """A gold sphere above a grey floor, one directional light, perspective camera."""
    sphere = Object(
        primitive=Primitive.make("icosphere", subdivisions=3, radius=0.8),
        material=GOLD,
        matrix=matrix_tuple(translate(0.0, 0.0, 0.3)),
    )
    floor = Object(
        primitive=Primitive.make("plane", size=4.0, subdivisions=12),
        material=Material(
            diffuse=(0.6, 0.6, 0.65, 1.0), specular=(0.3, 0.3, 0.3, 1.0), shininess=10
        ),
        matrix=matrix_tuple(translate(0.0, 0.0, -0.5)),
    )
    return Scene(
        objects=(sphere, floor),
        lights=(Light(position=(0.5, 0.8, 1.0, 0.0), specular=(1, 1, 1, 1)),),
        camera=Camera(eye=(0.4, -3.0, 2.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0)),
        output=Output(size=(size, size)),
    )


def _lights(s: Scene, *lights: Light) -> Scene:
    return replace(s, lights=lights)


def _objects(s: Scene, f: Callable[[Object], Object]) -> Scene:
    return replace(s, objects=tuple(f(o) for o in s.objects))


def data_file(name: str) -> str:
    """A file of ``glsl_fixedfunc/data`` (made by scripts/make_assets.py)."""
    return str(resources.files("glsl_fixedfunc") / "data" / name)


def _vertex_colors(mode: str, lighting: bool = True) -> Callable[[Scene], Scene]:
    """The sphere drawn from a PLY file with a color per vertex (glColorPointer),
    the colors tracked by ``mode``; the floor keeps its one color."""

    def make(s: Scene) -> Scene:
        sphere = replace(
            s.objects[0],
            primitive=None,
            mesh=data_file("colored_sphere.ply"),
            color_material=mode,
            lighting=lighting,
        )
        return replace(s, objects=(sphere, *s.objects[1:]))

    return make


def _textured(**texture: object) -> Callable[[Scene], Scene]:
    """The floor drawn from an OBJ whose texture coordinates run from -1 to 2, so
    that every wrap mode shows, with the checker texture and ``texture``'s keys."""

    def make(s: Scene) -> Scene:
        params = {"image": data_file("checker.png"), "env_color": (0.9, 0.1, 0.5, 0.7)}
        params.update(texture)
        floor = s.objects[1]
        floor = replace(
            floor,
            primitive=None,
            mesh=data_file("tiled_quad.obj"),
            matrix=matrix_tuple(_arr(floor.matrix) @ scale(2.0, 2.0, 1.0)),
            texture=Texture(**params),  # type: ignore[arg-type]
        )
        return replace(s, objects=(s.objects[0], floor, *s.objects[2:]))

    return make


def _textured_plane(s: Scene) -> Scene:
    """The floor plane primitive itself textured (its own texture coordinates)."""
    floor = replace(s.objects[1], texture=Texture(image=data_file("checker.png"), filter="nearest"))
    return replace(s, objects=(s.objects[0], floor, *s.objects[2:]))


def _color_material(mode: str) -> Callable[[Scene], Scene]:
    def make(s: Scene) -> Scene:
        return _objects(s, lambda o: replace(o, color=(0.2, 0.6, 0.9, 0.8), color_material=mode))

    return make


# ------------------------------------------------ per-fragment operations

TRANSLUCENT_TEXEL = 160 / 255
"""The alpha of checker.png's translucent texels (the others have 1)."""


def _alpha_test(func: str, ref: float = TRANSLUCENT_TEXEL, **texture: object):
    """The floor textured (nearest texels unless ``texture`` says otherwise), its
    texels' alpha tested against ``ref`` after texturing (section 4.1.4): the
    checker's translucent texels have alpha 160/255, the others 1. The sphere
    is not tested, so that every function leaves something drawn."""
    params = {"filter": "nearest", **texture}

    def make(s: Scene) -> Scene:
        s = _textured(**params)(s)
        floor = replace(s.objects[1], alpha_test=True, alpha_func=func, alpha_ref=ref)
        return replace(s, objects=(s.objects[0], floor, *s.objects[2:]))

    return make


def _over_floor(**ops: object) -> Callable[[Scene], Scene]:
    """The sphere drawn after the floor, with diffuse alpha 0.6 and ``ops``, on a
    background of alpha 0.3, so that source and destination alpha both show."""

    def make(s: Scene) -> Scene:
        sphere, floor = s.objects[0], s.objects[1]
        m = sphere.material
        sphere = replace(sphere, material=replace(m, diffuse=(*m.diffuse[:3], 0.6)), **ops)
        return replace(
            s,
            objects=(floor, sphere, *s.objects[2:]),
            output=replace(s.output, background=(0.1, 0.15, 0.2, 0.3)),
        )

    return make


def _blend(**ops: object) -> Callable[[Scene], Scene]:
    """:func:`_over_floor` blended (section 4.1.8), writing no depth, with a
    constant color for the constant factors."""
    params: dict[str, object] = {
        "blend": True,
        "depth_mask": False,
        "blend_color": (0.3, 0.9, 0.5, 0.25),
    }
    params.update(ops)
    return _over_floor(**params)


def _floor_ops(**ops: object) -> Callable[[Scene], Scene]:
    """The floor, drawn after the sphere, with ``ops`` (the depth state)."""

    def make(s: Scene) -> Scene:
        return replace(s, objects=(s.objects[0], replace(s.objects[1], **ops), *s.objects[2:]))

    return make


def _sphere_ops(**ops: object) -> Callable[[Scene], Scene]:
    """The sphere, drawn before the floor, with ``ops``."""

    def make(s: Scene) -> Scene:
        return replace(s, objects=(replace(s.objects[0], **ops), *s.objects[1:]))

    return make


FRAGMENT_OPS: dict[str, Callable[[Scene], Scene]] = {
    **{f"alpha test {f}": _alpha_test(f) for f in COMPARE_FUNCS},
    "alpha test greater, linear filter": _alpha_test("greater", 0.8, filter="linear"),
    "alpha test, reference clamped": _alpha_test("gequal", 1.5),
    "alpha test, unlit": lambda s: _objects(
        _alpha_test("lequal", 0.7)(s),
        lambda o: replace(o, lighting=False, color=(0.3, 0.7, 0.2, 1)),
    ),
    "blend src_alpha, one_minus_src_alpha": _blend(
        blend_src="src_alpha", blend_dst="one_minus_src_alpha"
    ),
    **{
        f"blend source {f}": _blend(
            blend_src_rgb=f, blend_src_alpha=f, blend_dst="one_minus_src_alpha"
        )
        for f in BLEND_FACTORS
    },
    **{
        f"blend destination {f}": _blend(blend_src="src_alpha", blend_dst_rgb=f, blend_dst_alpha=f)
        for f in BLEND_DST_FACTORS
    },
    **{
        f"blend equation {e}": _blend(blend_src="src_alpha", blend_dst="one", blend_equation=e)
        for e in BLEND_EQUATIONS
    },
    "blend separate factors and equations": _blend(
        blend_src_rgb="src_alpha",
        blend_dst_rgb="one_minus_src_alpha",
        blend_src_alpha="one_minus_dst_alpha",
        blend_dst_alpha="constant_alpha",
        blend_equation_rgb="add",
        blend_equation_alpha="reverse_subtract",
    ),
    "blend color clamped": _blend(
        blend_src="constant_color",
        blend_dst="one_minus_constant_color",
        blend_color=(1.4, -0.3, 0.5, 2.0),
    ),
    "blend, depth written": _blend(
        blend_src="src_alpha", blend_dst="one_minus_src_alpha", depth_mask=True
    ),
    **{f"depth func {f}": _floor_ops(depth_func=f) for f in COMPARE_FUNCS},
    "depth test off": _floor_ops(depth_test=False),
    "depth mask off": _sphere_ops(depth_mask=False),
    "color mask red and blue": _over_floor(color_mask=(True, False, True, False)),
    "color mask none (depth only)": _sphere_ops(color_mask=(False, False, False, False)),
    "blend with color mask": _blend(
        blend_src="src_alpha", blend_dst="one", color_mask=(False, True, True, True)
    ),
}
"""The per-fragment operations (OpenGL 2.1 chapter 4), each alone on the base scene."""


POINT = Light(position=(1.0, -1.0, 1.5, 1.0), specular=(1, 1, 1, 1))
ATTENUATED = replace(
    POINT, constant_attenuation=0.3, linear_attenuation=0.4, quadratic_attenuation=0.2
)
SPOT = Light(
    position=(0.0, -0.5, 2.5, 1.0),
    spot_direction=(0.0, 0.2, -1.0),
    spot_cutoff=30.0,
    spot_exponent=10.0,
    specular=(1, 1, 1, 1),
)
DIRECTIONAL_SPOT = Light(
    position=(0.0, 0.0, 1.0, 0.0), spot_direction=(0.0, 0.0, -1.0), spot_cutoff=45.0
)


def _eight(s: Scene) -> Scene:
    colors = [
        (1, 0, 0),
        (0, 1, 0),
        (0, 0, 1),
        (1, 1, 0),
        (0, 1, 1),
        (1, 0, 1),
        (1, 1, 1),
        (0.5, 0.5, 0.5),
    ]
    lights = []
    for i, c in enumerate(colors):
        rgba = (*(0.35 * x for x in c), 1.0)
        kind = i % 4
        if kind == 0:
            l = Light(position=(i - 3.5, 1.0, 1.5, 0.0), diffuse=rgba, specular=rgba)
        elif kind == 1:
            l = Light(position=(i - 3.5, -1.5, 1.0, 1.0), diffuse=rgba, specular=rgba)
        elif kind == 2:
            l = Light(position=(0.5 * i - 2, -1.0, 1.2, 1.0), diffuse=rgba, linear_attenuation=0.5)
        else:
            l = Light(
                position=(0.0, -1.0, 2.0, 1.0),
                spot_direction=(0.1 * i - 0.4, 0.5, -1.0),
                spot_cutoff=35.0,
                spot_exponent=2.0,
                diffuse=rgba,
                specular=rgba,
            )
        lights.append(l)
    return replace(s, lights=tuple(lights))


SINGLE: dict[str, Callable[[Scene], Scene]] = {
    "base (directional)": lambda s: s,
    "point light": lambda s: _lights(s, POINT),
    "point light w=2": lambda s: _lights(s, replace(POINT, position=(2.0, -2.0, 3.0, 2.0))),
    "attenuation": lambda s: _lights(s, ATTENUATED),
    "spot": lambda s: _lights(s, SPOT),
    "spot exponent 0": lambda s: _lights(s, replace(SPOT, spot_exponent=0.0)),
    "spot cutoff 90": lambda s: _lights(s, replace(SPOT, spot_cutoff=90.0)),
    "directional spot": lambda s: _lights(s, DIRECTIONAL_SPOT),
    "eye-space light": lambda s: _lights(s, Light(space="eye", position=(0.3, 0.5, 1.0, 0.0))),
    "eye-space point light": lambda s: _lights(
        s, Light(space="eye", position=(0.0, 0.0, 0.0, 1.0), specular=(1, 1, 1, 1))
    ),
    "light ambient": lambda s: _lights(
        s, Light(position=(0.5, 0.8, 1.0, 0.0), ambient=(0.3, 0.2, 0.1, 1.0))
    ),
    "global ambient": lambda s: replace(s, light_model=LightModel(ambient=(0.5, 0.4, 0.6, 1))),
    "local viewer": lambda s: replace(s, light_model=LightModel(local_viewer=True)),
    "two-sided": lambda s: _objects(
        replace(s, light_model=LightModel(two_side=True)),
        lambda o: replace(o, back_material=JADE_BACK),
    ),
    "separate specular": lambda s: replace(
        s, light_model=LightModel(color_control="separate_specular_color")
    ),
    "eight lights": _eight,
    "no lights": lambda s: replace(s, lights=()),
    "disabled light": lambda s: _lights(s, replace(POINT, enabled=False)),
    "light subset": lambda s: replace(
        _lights(s, POINT, SPOT),
        objects=(replace(s.objects[0], lights=(0,)), replace(s.objects[1], lights=(1,))),
    ),
    "emission": lambda s: _objects(
        s, lambda o: replace(o, material=replace(o.material, emission=(0.2, 0.05, 0.1, 1)))
    ),
    "shininess 0": lambda s: _objects(
        s, lambda o: replace(o, material=replace(o.material, shininess=0.0))
    ),
    "shininess 128": lambda s: _objects(
        s, lambda o: replace(o, material=replace(o.material, shininess=128.0))
    ),
    "material alpha": lambda s: _objects(
        s, lambda o: replace(o, material=replace(o.material, diffuse=(0.7, 0.5, 0.3, 0.5)))
    ),
    **{
        f"color material {mode}": _color_material(mode)
        for mode in ("ambient_and_diffuse", "ambient", "diffuse", "specular", "emission")
    },
    "unlit": lambda s: _objects(s, lambda o: replace(o, lighting=False, color=(0.3, 0.7, 0.2, 1))),
    "uniform scale, no normalize": lambda s: _scaled(s, (0.6, 0.6, 0.6), "none"),
    "uniform scale, normalize": lambda s: _scaled(s, (0.6, 0.6, 0.6), "normalize"),
    "uniform scale, rescale": lambda s: _scaled(s, (0.6, 0.6, 0.6), "rescale"),
    "non-uniform scale, no normalize": lambda s: _scaled(s, (1.2, 0.7, 0.5), "none"),
    "non-uniform scale, normalize": lambda s: _scaled(s, (1.2, 0.7, 0.5), "normalize"),
    "non-uniform scale, rescale": lambda s: _scaled(s, (1.2, 0.7, 0.5), "rescale"),
    "rotated objects": lambda s: _objects(
        s, lambda o: replace(o, matrix=matrix_tuple(rotate(40.0, 1.0, 1.0, 0.0) @ _arr(o.matrix)))
    ),
    "fog linear": lambda s: replace(
        s, fog=Fog(mode="linear", color=(0.5, 0.6, 0.7, 1), start=2, end=5)
    ),
    "fog exp": lambda s: replace(s, fog=Fog(mode="exp", color=(0.5, 0.6, 0.7, 1), density=0.3)),
    "fog exp2": lambda s: replace(s, fog=Fog(mode="exp2", color=(0.5, 0.6, 0.7, 1), density=0.3)),
    "cull back": lambda s: _objects(s, lambda o: replace(o, cull="back")),
    "cull front": lambda s: _objects(s, lambda o: replace(o, cull="front")),
    "front face cw": lambda s: _objects(
        replace(s, light_model=LightModel(two_side=True)),
        lambda o: replace(o, front_face="cw", back_material=JADE_BACK),
    ),
    "ortho camera": lambda s: replace(
        s,
        camera=replace(
            s.camera, projection="ortho", ortho=(-2.0, 2.0, -2.0, 2.0), near=0.5, far=10
        ),
    ),
    "msaa 4": lambda s: replace(s, output=replace(s.output, samples=4)),
    "smooth normals on flat": lambda s: _objects(s, lambda o: replace(o, normals="smooth")),
    "vertex colors, no color material": _vertex_colors("none"),
    **{
        f"vertex colors, color material {mode}": _vertex_colors(mode)
        for mode in ("ambient_and_diffuse", "ambient", "diffuse", "specular", "emission")
    },
    "vertex colors, unlit": _vertex_colors("none", lighting=False),
    **{
        f"texture env {env}": _textured(env=env)
        for env in ("modulate", "replace", "decal", "blend", "add")
    },
    **{
        f"texture wrap {wrap}": _textured(wrap=wrap, filter="nearest")
        for wrap in ("repeat", "clamp_to_edge", "mirrored_repeat")
    },
    **{
        f"texture filter {f}": _textured(wrap="mirrored_repeat", filter=f)
        for f in ("nearest", "linear", "mipmap")
    },
    "texture on the plane primitive": _textured_plane,
    "texture, unlit": lambda s: _objects(
        _textured(env="decal")(s), lambda o: replace(o, lighting=False, color=(0.3, 0.7, 0.2, 1))
    ),
    **FRAGMENT_OPS,
}

COMBINED: dict[str, tuple[str, ...]] = {
    "spot + attenuation": ("spot",),  # built below: a spot with attenuation
    "two-sided + separate specular + local viewer": (
        "two-sided",
        "separate specular",
        "local viewer",
    ),
    "eight lights + fog exp2": ("eight lights", "fog exp2"),
    "color material + rescale + fog linear": (
        "color material ambient_and_diffuse",
        "uniform scale, rescale",
        "fog linear",
    ),
    "eye light + local viewer + shininess 128": (
        "eye-space point light",
        "local viewer",
        "shininess 128",
    ),
    "eight lights + two-sided + separate specular": (
        "eight lights",
        "two-sided",
        "separate specular",
    ),
    "non-uniform normalize + spot + fog exp": (
        "non-uniform scale, normalize",
        "spot",
        "fog exp",
    ),
    "ortho + cull back + msaa": ("ortho camera", "cull back", "msaa 4"),
    "vertex colors + two-sided": ("vertex colors, color material ambient_and_diffuse", "two-sided"),
    "vertex colors + separate specular": (
        "vertex colors, color material specular",
        "separate specular",
    ),
    "vertex colors + fog exp": ("vertex colors, color material diffuse", "fog exp"),
    "vertex colors + eight lights + two-sided": (
        "vertex colors, color material ambient_and_diffuse",
        "eight lights",
        "two-sided",
    ),
    "vertex colors + msaa": ("vertex colors, color material emission", "msaa 4"),
    "unlit vertex colors + fog linear": ("vertex colors, unlit", "fog linear"),
    "texture + fog exp": ("texture env modulate", "fog exp"),
    "texture + separate specular": ("texture env modulate", "separate specular"),
    "texture add + separate specular + fog linear": (
        "texture env add",
        "separate specular",
        "fog linear",
    ),
    "texture + two-sided (back faces)": ("texture env blend", "front face cw"),
    "texture + msaa": ("texture filter linear", "msaa 4"),
    "texture + vertex colors": (
        "vertex colors, color material ambient_and_diffuse",
        "texture env modulate",
    ),
    "texture mipmap + eight lights + separate specular": (
        "texture filter mipmap",
        "eight lights",
        "separate specular",
    ),
    # the per-fragment operations with the lighting (each last: it may reorder objects)
    "alpha test + two-sided + separate specular": (
        "front face cw",
        "separate specular",
        "alpha test gequal",
    ),
    "alpha test + fog exp + spot": ("spot", "fog exp", "alpha test greater, linear filter"),
    "alpha test + msaa": ("msaa 4", "alpha test notequal"),
    "blend + point light + local viewer": (
        "point light",
        "local viewer",
        "blend src_alpha, one_minus_src_alpha",
    ),
    "blend + eight lights + fog linear": (
        "eight lights",
        "fog linear",
        "blend source constant_color",
    ),
    "blend + two-sided": ("two-sided", "blend destination one_minus_dst_alpha"),
    "blend + texture + separate specular": (
        "texture env modulate",
        "separate specular",
        "blend source src_alpha_saturate",
    ),
    "blend + vertex colors": (
        "vertex colors, color material ambient_and_diffuse",
        "blend equation reverse_subtract",
    ),
    "blend + msaa": ("msaa 4", "blend src_alpha, one_minus_src_alpha"),
    "depth func greater + spot + attenuation": ("attenuation", "depth func greater"),
    "depth test off + fog exp2": ("fog exp2", "depth test off"),
    "color mask + blend + separate specular": ("separate specular", "blend with color mask"),
}


def _arr(m):  # noqa: ANN001, ANN202
    import numpy as np

    return np.asarray(m, dtype=np.float64)


def _scaled(s: Scene, k: tuple[float, float, float], normalize: str) -> Scene:
    return _objects(
        s,
        lambda o: replace(o, normalize=normalize, matrix=matrix_tuple(_arr(o.matrix) @ scale(*k))),
    )


# ---------------------------------------------------- user clip planes (2.12)

CUT_TOP = ClipPlane((0.3, -0.2, -1.0, 0.55))
"""A world-space plane slanted through the sphere's upper half: its inside shows."""
EYE_LEFT = ClipPlane((1.0, 0.0, 0.0, 0.15), space="eye")
"""An eye-space plane: everything left of x_e = -0.15 goes, sphere and floor."""
BOX_PLANES = (
    ClipPlane((1.0, 0.0, 0.0, 1.2)),
    ClipPlane((-1.0, 0.0, 0.0, 0.6)),
    ClipPlane((0.0, 1.0, 0.0, 0.5)),
    ClipPlane((0.0, -1.0, 0.0, 1.5)),
    ClipPlane((0.0, 0.0, 1.0, 0.6)),
    ClipPlane((0.2, 0.1, -1.0, 0.7)),
)
"""GL_MAX_CLIP_PLANES world-space planes around a box, the last one slanted."""


def _clip(*planes: ClipPlane, **per_object: tuple[int, ...]) -> Callable[[Scene], Scene]:
    """The scene's clip planes ``planes``; ``sphere`` and ``floor``: the planes that
    clip each (every plane where not given)."""

    def make(s: Scene) -> Scene:
        objects = list(s.objects)
        for name, index in (("sphere", 0), ("floor", 1)):
            if name in per_object:
                objects[index] = replace(objects[index], clip_planes=per_object[name])
        return replace(s, clip_planes=planes, objects=tuple(objects))

    return make


CLIP_PLANES: dict[str, Callable[[Scene], Scene]] = {
    "clip plane, world space": _clip(CUT_TOP),
    "clip plane, eye space": _clip(EYE_LEFT),
    "clip planes, six": _clip(*BOX_PLANES),
    "clip planes per object": _clip(CUT_TOP, EYE_LEFT, sphere=(0,), floor=(1,)),
    "clip plane disabled": _clip(replace(CUT_TOP, enabled=False)),
    "clip plane (0, 0, 0, 0)": _clip(ClipPlane((0.0, 0.0, 0.0, 0.0))),
}
"""User clip planes (section 2.12), each alone on the base scene."""

CLIP_COMBINED: dict[str, tuple[str, ...]] = {
    "clip plane + two-sided": ("two-sided", "clip plane, world space"),
    "clip plane + spot + fog exp": ("spot", "fog exp", "clip plane, eye space"),
    "clip planes + point light + local viewer": (
        "point light",
        "local viewer",
        "clip planes, six",
    ),
    "clip planes + msaa": ("msaa 4", "clip planes, six"),
    "clip plane + texture + vertex colors": (
        "vertex colors, color material ambient_and_diffuse",
        "texture env modulate",
        "clip plane, world space",
    ),
    "clip planes + eight lights + separate specular": (
        "eight lights",
        "separate specular",
        "clip planes per object",
    ),
}
"""User clip planes with the lighting."""

SINGLE.update(CLIP_PLANES)
COMBINED.update(CLIP_COMBINED)


# ------------------------------- points, lines, polygon modes and offset (3.3-3.5)


def _sphere(**state: object) -> Callable[[Scene], Scene]:
    """The sphere with ``state`` (draw, widths, polygon modes, offset, ...)."""

    def make(s: Scene) -> Scene:
        return replace(s, objects=(replace(s.objects[0], **state), *s.objects[1:]))

    return make


def _flagged_sphere(s: Scene) -> Scene:
    """The sphere as a Mesh with edge flags (every third vertex's off), its faces
    drawn as lines: the edges from unflagged vertices left out."""
    from ..geometry.triangles import primitive_triangles
    from ..model.mesh import Mesh

    sphere = s.objects[0]
    assert sphere.primitive is not None
    tri = primitive_triangles(sphere.primitive)
    flags = np.arange(len(tri.vertices)) % 3 != 0
    mesh = Mesh(tri.vertices, tri.faces, edge_flags=flags)
    lined = replace(sphere, mesh=mesh, primitive=None, polygon_mode_front="line",
                    polygon_mode_back="line", line_width=2.0)  # fmt: skip
    return replace(s, objects=(lined, *s.objects[1:]))


def _spiral(s: Scene) -> Scene:
    """A lit line strip with per-vertex colors and normals above the floor (a
    Mesh of lines), tracked by glColorMaterial."""
    from ..model.mesh import Mesh

    t = np.linspace(0.0, 6.0 * np.pi, 90)
    v = np.stack([0.9 * np.cos(t), 0.9 * np.sin(t), 0.12 * t - 0.4], axis=1)
    n = np.stack([np.cos(t), np.sin(t), 0.3 * np.ones_like(t)], axis=1)
    colors = np.stack([0.5 + 0.5 * np.cos(t), 0.5 + 0.5 * np.sin(t), 0.3 * np.ones_like(t)], 1)
    spiral = Object(mesh=Mesh(v, lines=np.arange(90), normals=n, colors=colors),
                    draw="line_strip", line_width=3.0, material=GOLD,
                    color_material="ambient_and_diffuse")  # fmt: skip
    return replace(s, objects=(spiral, *s.objects[1:]))


RASTER: dict[str, Callable[[Scene], Scene]] = {
    "sphere as points": _sphere(draw="points", point_size=3.0),
    "sphere as points, size 1.5": _sphere(draw="points", point_size=1.5),
    "sphere as lines": _sphere(polygon_mode_front="line", polygon_mode_back="line"),
    "sphere as wide lines": _sphere(
        polygon_mode_front="line", polygon_mode_back="line", line_width=3.0
    ),
    "sphere as smooth lines, blended": _sphere(
        polygon_mode_front="line",
        polygon_mode_back="line",
        line_width=2.0,
        line_smooth=True,
        blend=True,
        blend_src="src_alpha",
        blend_dst="one_minus_src_alpha",
    ),
    "sphere polygon mode point": _sphere(
        polygon_mode_front="point", polygon_mode_back="point", point_size=2.0
    ),
    "sphere front lines, back points": _sphere(
        polygon_mode_front="line", polygon_mode_back="point", point_size=3.0
    ),
    "sphere front fill, back lines, culled back": _sphere(polygon_mode_back="line", cull="back"),
    "sphere polygon offset": _sphere(
        polygon_offset_fill=True, polygon_offset_factor=2.0, polygon_offset_units=4.0
    ),
    "sphere lines offset": _sphere(
        polygon_mode_front="line",
        polygon_mode_back="line",
        polygon_offset_line=True,
        polygon_offset_factor=-1.0,
        polygon_offset_units=-2.0,
    ),
    "sphere edge flags": _flagged_sphere,
    "lit line strip": _spiral,
}
"""Points, lines, polygon modes and polygon offset (sections 3.3-3.5), each alone
on the base scene: the floor stays a lit filled plane behind."""

RASTER_COMBINED: dict[str, tuple[str, ...]] = {
    "points + point light + local viewer": ("point light", "local viewer", "sphere as points"),
    "lines + two-sided": ("two-sided", "sphere front lines, back points"),
    "points + spot + fog exp": ("spot", "fog exp", "sphere polygon mode point"),
    "wide lines + msaa": ("msaa 4", "sphere as wide lines"),
    "points + msaa": ("msaa 4", "sphere as points, size 1.5"),
    "line strip + eight lights + separate specular": (
        "eight lights",
        "separate specular",
        "lit line strip",
    ),
    "edge flags + two-sided + fog linear": ("two-sided", "fog linear", "sphere edge flags"),
}
"""Points, lines and polygon modes with the lighting."""

SINGLE.update(RASTER)
COMBINED.update(RASTER_COMBINED)


def configurations(size: int = 96) -> Iterator[tuple[str, Scene]]:
    """(name, scene) for every single feature and every combination."""
    base = base_scene(size)
    for name, make in SINGLE.items():
        yield name, make(base)
    for name, parts in COMBINED.items():
        s = base
        for part in parts:
            s = SINGLE[part](s)
        if name == "spot + attenuation":
            s = _lights(s, replace(SPOT, linear_attenuation=0.3, quadratic_attenuation=0.2))
        yield name, s


# ------------------------------------------- texture units (sections 2.11.4, 3.8)

UNIT_ASSETS = "units"
"""The folder of ``glsl_fixedfunc/data`` holding the texture-unit images
(:func:`write_unit_assets` makes them)."""


def _unit_images() -> dict[str, np.ndarray]:
    """The texture-unit images, top row first, by file name: ``pattern.png`` (64x64
    RGBA: red along x, green along y, a blue checker, alpha in rings),
    ``gray.png`` (32x32 gray, a lightmap's soft spot), ``bumps.png`` (32x32 RGB, a
    normal map of bumps), ``mip0.png`` .. ``mip5.png`` (32x32 down to 1x1, each
    level a checker of its own two colors) and the six faces of a cube map,
    ``cube_px.png`` .. ``cube_nz.png`` (16x16 RGB, a hue each with gradients and
    a grid)."""
    out: dict[str, np.ndarray] = {}
    y, x = np.mgrid[0:64, 0:64]
    checker = ((x // 4 + y // 4) % 2).astype(np.float64)
    rings = 0.5 + 0.5 * np.cos(np.hypot(x - 31.5, y - 31.5) / 4.0)
    out["pattern.png"] = (
        np.stack([x * 4 + 2, y * 4 + 2, 40 + 200 * checker, 60 + 195 * rings], axis=-1)
        .round()
        .astype(np.uint8)
    )
    y, x = np.mgrid[0:32, 0:32]
    spot = np.exp(-((x - 12.0) ** 2 + (y - 18.0) ** 2) / 90.0)
    out["gray.png"] = (50 + 205 * spot).round().astype(np.uint8)
    bump = 0.8 * np.sin(x * np.pi / 8.0) * np.sin(y * np.pi / 8.0)
    dx = np.gradient(bump, axis=1)
    dy = np.gradient(bump, axis=0)
    n = np.stack([-dx, -dy, np.full_like(dx, 0.35)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    out["bumps.png"] = (127.5 + 127.5 * n).round().clip(0, 255).astype(np.uint8)
    colors = [
        ((230, 60, 40, 255), (120, 30, 20, 200)),
        ((40, 200, 60, 255), (20, 100, 30, 180)),
        ((50, 80, 230, 255), (25, 40, 120, 160)),
        ((230, 220, 40, 255), (120, 110, 20, 140)),
        ((40, 220, 220, 255), (20, 110, 110, 120)),
        ((220, 40, 220, 255), (110, 20, 110, 100)),
    ]
    for level, (a, b) in enumerate(colors):
        size = 32 >> level
        y, x = np.mgrid[0:size, 0:size]
        odd = ((x // 2 + y // 2) % 2)[..., None].astype(bool)
        out[f"mip{level}.png"] = np.where(odd, np.array(b), np.array(a)).astype(np.uint8)
    hues = [
        (220, 60, 60),
        (60, 220, 60),
        (60, 60, 220),
        (220, 220, 60),
        (60, 220, 220),
        (220, 60, 220),
    ]
    y, x = np.mgrid[0:16, 0:16]
    for name, hue in zip(("px", "nx", "py", "ny", "pz", "nz"), hues):
        shade = (0.45 + 0.55 * (x / 15.0))[..., None] * (0.6 + 0.4 * (y / 15.0))[..., None]
        face = np.asarray(hue, np.float64) * shade
        face[(x % 5 == 0) | (y % 5 == 0)] = 250.0
        out[f"cube_{name}.png"] = face.round().clip(0, 255).astype(np.uint8)
    return out


def write_unit_assets(folder: str) -> list[str]:
    """Write :func:`_unit_images` as PNG files into ``folder``; their paths."""
    import os

    from PIL import Image

    os.makedirs(folder, exist_ok=True)
    paths = []
    for name, pixels in _unit_images().items():
        path = os.path.join(folder, name)
        Image.fromarray(pixels).save(path, optimize=True)
        paths.append(path)
    return paths


def unit_asset(name: str) -> str:
    """A texture-unit image of ``glsl_fixedfunc/data/units``."""
    return data_file(f"{UNIT_ASSETS}/{name}")


CUBE_FILES = tuple(unit_asset(f"cube_{f}.png") for f in ("px", "nx", "py", "ny", "pz", "nz"))
MIP_FILES = tuple(unit_asset(f"mip{k}.png") for k in range(1, 6))


def _unit_floor_mesh() -> object:
    """The floor as a Mesh with two sets of texture coordinates: set 0 running from
    -1 to 2 (every wrap mode shows, as tiled_quad.obj's), set 1 from 0 to 1 (a
    lightmap's)."""
    from ..model.mesh import Mesh

    n = 9
    g = np.linspace(-1.0, 1.0, n)
    xs, ys = np.meshgrid(g, g)
    vertices = np.stack([xs.ravel(), ys.ravel(), np.zeros(n * n)], axis=1)
    faces = []
    for j in range(n - 1):
        for i in range(n - 1):
            a = j * n + i
            faces += [(a, a + 1, a + n + 1), (a, a + n + 1, a + n)]
    normals = np.tile((0.0, 0.0, 1.0), (n * n, 1))
    unit01 = (vertices[:, :2] + 1.0) / 2.0
    return Mesh(vertices, np.array(faces), normals=normals, uv=[unit01 * 3.0 - 1.0, unit01])


_UNIT_FLOOR = None


def _units(*floor: Texture | None, sphere: tuple[Texture | None, ...] = ()):
    """The floor drawn as :func:`_unit_floor_mesh` with the texture units ``floor``
    (the sphere with ``sphere``), both lit as the base scene lights them."""
    global _UNIT_FLOOR

    def make(s: Scene) -> Scene:
        global _UNIT_FLOOR
        if _UNIT_FLOOR is None:
            _UNIT_FLOOR = _unit_floor_mesh()
        f = s.objects[1]
        objects = list(s.objects)
        if floor:
            objects[1] = replace(
                f,
                primitive=None,
                mesh=_UNIT_FLOOR,
                normals="mesh",
                matrix=matrix_tuple(_arr(f.matrix) @ scale(2.0, 2.0, 1.0)),
                textures=tuple(floor),
            )
        if sphere:
            objects[0] = replace(objects[0], textures=tuple(sphere))
        return replace(s, objects=tuple(objects))

    return make


def _tex(image: str = "pattern.png", **keys: object) -> Texture:
    return Texture(image=unit_asset(image), **keys)  # type: ignore[arg-type]


def _matrix(sx: float = 1.0, sy: float = 1.0, tx: float = 0.0, ty: float = 0.0) -> tuple:
    return matrix_tuple(translate(tx, ty, 0.0) @ scale(sx, sy, 1.0))


ENV = (0.9, 0.3, 0.5, 0.6)
"""The environment color of the texture-unit configurations."""

_COMBINE_UNITS: dict[str, Texture] = {
    "replace": _tex(
        env="combine", combine_rgb="replace", source0_rgb="texture0",
        operand0_rgb="one_minus_src_color", combine_alpha="replace",
        source0_alpha="primary_color",
    ),
    "modulate": _tex(
        "gray.png", env="combine", combine_rgb="modulate", source0_rgb="texture",
        source1_rgb="primary_color", rgb_scale=2.0, combine_alpha="modulate",
        source0_alpha="previous", source1_alpha="constant", env_color=ENV,
    ),
    "add": _tex(
        "gray.png", env="combine", combine_rgb="add", source0_rgb="previous",
        source1_rgb="constant", operand1_rgb="src_alpha", combine_alpha="add",
        source0_alpha="texture", source1_alpha="constant", operand1_alpha="one_minus_src_alpha",
        env_color=(0.2, 0.1, 0.3, 0.8),
    ),
    "add_signed": _tex(
        "gray.png", env="combine", combine_rgb="add_signed", source0_rgb="previous",
        source1_rgb="texture", rgb_scale=2.0, combine_alpha="add_signed",
        source0_alpha="previous", source1_alpha="texture", alpha_scale=2.0,
    ),
    "interpolate": _tex(
        "gray.png", env="combine", combine_rgb="interpolate", source0_rgb="constant",
        source1_rgb="previous", source2_rgb="texture", operand2_rgb="src_color",
        combine_alpha="interpolate", source0_alpha="constant", source1_alpha="previous",
        source2_alpha="texture", operand2_alpha="one_minus_src_alpha", env_color=ENV,
    ),
    "subtract": _tex(
        "gray.png", env="combine", combine_rgb="subtract", source0_rgb="previous",
        source1_rgb="texture", operand1_rgb="one_minus_src_color", rgb_scale=4.0,
        combine_alpha="subtract", source0_alpha="primary_color", source1_alpha="texture",
        operand1_alpha="one_minus_src_alpha",
    ),
    "dot3_rgb": _tex(
        "bumps.png", env="combine", combine_rgb="dot3_rgb", source0_rgb="texture",
        source1_rgb="constant", env_color=(0.75, 0.65, 0.9, 0.5), combine_alpha="replace",
        source0_alpha="previous",
    ),
    "dot3_rgba": _tex(
        "bumps.png", env="combine", combine_rgb="dot3_rgba", source0_rgb="texture",
        source1_rgb="constant", env_color=(0.7, 0.6, 0.85, 0.5), rgb_scale=2.0,
        alpha_scale=4.0,
    ),
}  # fmt: skip
"""Unit 1 of each GL_COMBINE_RGB configuration, over unit 0's modulated pattern
(``replace`` reads unit 0's texel by the crossbar, GL_TEXTURE0)."""

_BASE = _tex(wrap="mirrored_repeat")
"""Unit 0 of the two-unit configurations: the pattern, modulated."""

TEXTURE_UNITS: dict[str, Callable[[Scene], Scene]] = {
    "units: modulate + add": _units(_BASE, _tex("gray.png", env="add", uv_set=1)),
    "units: lightmap modulate, sets shared": _units(
        _tex(uv_set=1, matrix=_matrix(3.0, 3.0), filter="mipmap"),
        _tex("gray.png", uv_set=1),
        _tex("bumps.png", env="blend", env_color=ENV, uv_set=0, wrap="repeat"),
    ),
    **{f"units: combine {f}": _units(_BASE, t) for f, t in _COMBINE_UNITS.items()},
    "units: combine crossbar texture1 on unit 0": _units(
        _tex(
            env="combine",
            combine_rgb="interpolate",
            source0_rgb="texture",
            source1_rgb="texture1",
            source2_rgb="primary_color",
            operand2_rgb="src_alpha",
            combine_alpha="modulate",
            source0_alpha="texture1",
            source1_alpha="primary_color",
        ),
        _tex("gray.png", env="replace", uv_set=1),
    ),  # fmt: skip
    "units: combine, crossbar to a unit without texture": _units(
        _tex(
            env="combine",
            combine_rgb="add",
            source0_rgb="texture",
            source1_rgb="texture3",
            source1_alpha="texture3",
            combine_alpha="add",
        ),  # fmt: skip
    ),
    **{
        f"units: {env} {fmt}": _units(_tex(env=env, format=fmt, env_color=ENV))
        for env in ("modulate", "replace", "decal", "blend", "add")
        for fmt in ("luminance", "luminance_alpha", "intensity", "alpha", "rgb", "rgba")
    },
    "units: natural luminance": _units(_tex("gray.png", env="blend", env_color=ENV)),
    "units: wrap clamp / clamp_to_border, linear": _units(
        _tex(
            wrap_s="clamp",
            wrap_t="clamp_to_border",
            border_color=(0.2, 0.9, 0.4, 0.5),
            matrix=_matrix(1.6, 1.4, -0.1, 0.2),
        )  # fmt: skip
    ),
    "units: wrap clamp / clamp_to_border, nearest": _units(
        _tex(
            wrap_s="clamp_to_border",
            wrap_t="clamp",
            border_color=(1.2, -0.3, 0.6, 0.7),
            filter="nearest",
            matrix=_matrix(1.6, 1.4, -0.1, 0.2),
        )  # fmt: skip
    ),
    "units: wrap mirrored_repeat / clamp": _units(
        _tex(
            wrap_s="mirrored_repeat",
            wrap_t="clamp",
            border_color=(0.9, 0.8, 0.1, 1.0),
            matrix=_matrix(1.5, 1.2, 0.3, -0.1),
        )  # fmt: skip
    ),
    "units: wrap clamp, both filters linear, minified": _units(
        _tex(wrap="clamp", border_color=(0.1, 0.2, 0.9, 1.0), matrix=_matrix(0.6, 0.5, 0.3))
    ),
    **{
        f"units: wrap clamp, min {mn} / mag {mg}": _units(
            _tex(
                wrap="clamp",
                border_color=(0.9, 0.2, 0.1, 0.8),
                min_filter=mn,
                mag_filter=mg,
                matrix=_matrix(1.3, 1.2, -0.1, -0.05),
            )  # fmt: skip
        )
        for mn, mg in (
            ("nearest_mipmap_linear", "nearest"),
            ("linear_mipmap_linear", "linear"),
        )
    },
    "units: wrap clamp, mipmap, lod bias 1": _units(
        _tex(
            wrap="clamp",
            border_color=(0.9, 0.2, 0.1, 0.8),
            filter="mipmap",
            lod_bias=1.0,
            matrix=_matrix(1.3, 1.2, -0.1, -0.05),
        )  # fmt: skip
    ),
    **{
        f"units: min filter {f}": _units(
            _tex("mip0.png", min_filter=f, mag_filter="nearest", matrix=_matrix(6.0, 6.0))
        )
        for f in (
            "nearest",
            "linear",
            "nearest_mipmap_nearest",
            "linear_mipmap_nearest",
            "nearest_mipmap_linear",
            "linear_mipmap_linear",
        )
    },
    **{
        f"units: mag filter {f}": _units(
            _tex(mag_filter=f, min_filter="linear_mipmap_linear", matrix=_matrix(0.15, 0.15))
        )
        for f in ("nearest", "linear")
    },
    **{
        f"units: explicit levels, {f}": _units(
            _tex("mip0.png", levels=MIP_FILES, min_filter=f, matrix=_matrix(5.0, 5.0))
        )
        for f in ("linear_mipmap_linear", "nearest_mipmap_nearest")
    },
    "units: lod bias 1.5": _units(
        _tex("mip0.png", levels=MIP_FILES, filter="mipmap", lod_bias=1.5, matrix=_matrix(2.0, 2.0))
    ),
    "units: lod bias -1": _units(
        _tex("mip0.png", levels=MIP_FILES, filter="mipmap", lod_bias=-1.0, matrix=_matrix(6.0, 6.0))
    ),
    "units: min_lod 1.5, max_lod 2.5": _units(
        _tex(
            "mip0.png",
            levels=MIP_FILES,
            filter="mipmap",
            min_lod=1.5,
            max_lod=2.5,
            matrix=_matrix(3.0, 3.0),
        )  # fmt: skip
    ),
    "units: base_level 1, max_level 3": _units(
        _tex(
            "mip0.png",
            levels=MIP_FILES,
            filter="mipmap",
            base_level=1,
            max_level=3,
            matrix=_matrix(4.0, 4.0),
        )  # fmt: skip
    ),
    "units: base_level 2, generated levels": _units(
        _tex(filter="mipmap", base_level=2, max_level=4, matrix=_matrix(3.0, 3.0))
    ),
    "units: texgen object_linear": _units(
        _tex(
            texgen="object_linear",
            object_plane_s=(0.6, 0.1, 0.0, 0.5),
            object_plane_t=(-0.1, 0.7, 0.2, 0.4),
        ),  # fmt: skip
        sphere=(
            _tex(
                texgen="object_linear",
                object_plane_s=(1.0, 0.0, 0.5, 0.5),
                object_plane_t=(0.0, 1.0, 0.3, 0.5),
            ),
        ),  # fmt: skip
    ),
    "units: texgen eye_linear, world planes": _units(
        _tex(
            texgen="eye_linear", eye_plane_s=(0.5, 0.0, 0.1, 0.5), eye_plane_t=(0.0, 0.5, 0.3, 0.5)
        ),  # fmt: skip
        sphere=(
            _tex(
                texgen="eye_linear",
                eye_plane_s=(1.0, 0.2, 0.0, 0.5),
                eye_plane_t=(0.0, 0.3, 1.0, 0.2),
            ),
        ),  # fmt: skip
    ),
    "units: texgen eye_linear, eye planes": _units(
        _tex(
            texgen="eye_linear",
            eye_plane_space="eye",
            eye_plane_s=(0.4, 0.0, 0.0, 0.5),
            eye_plane_t=(0.0, 0.4, 0.1, 0.5),
        ),  # fmt: skip
        sphere=(
            _tex(
                texgen="eye_linear",
                eye_plane_space="eye",
                eye_plane_s=(0.7, 0.0, 0.2, 0.5),
                eye_plane_t=(0.0, 0.7, 0.0, 0.5),
            ),
        ),  # fmt: skip
    ),
    "units: texgen s object_linear, t from the mesh": _units(
        _tex(texgen_s="object_linear", object_plane_s=(0.3, 0.3, 0.0, 0.5))
    ),
    "units: texgen sphere_map": _units(_BASE, sphere=(_tex(texgen="sphere_map", filter="mipmap"),)),
    "units: texgen reflection_map, cube": _units(
        _BASE, sphere=(Texture(cube=CUBE_FILES, texgen="reflection_map"),)
    ),
    "units: cube wrap clamp / clamp_to_border": _units(
        _BASE,
        sphere=(
            Texture(
                cube=CUBE_FILES,
                texgen="reflection_map",
                wrap="clamp",
                wrap_t="clamp_to_border",
                border_color=(1.0, 0.1, 0.1, 1.0),
            ),
        ),
    ),  # fmt: skip
    "units: texgen normal_map, cube, mipmap": _units(
        _BASE, sphere=(Texture(cube=CUBE_FILES, texgen="normal_map", filter="mipmap"),)
    ),
    "units: cube normal_map + 2d reflection add": _units(
        _BASE,
        sphere=(
            Texture(cube=CUBE_FILES, texgen="normal_map", env="replace"),
            Texture(cube=CUBE_FILES, texgen="reflection_map", env="add"),
        ),
    ),
    "units: texgen q object_linear (projective)": _units(
        _tex(texgen_q="object_linear", object_plane_q=(0.4, 0.3, 0.0, 1.0), wrap="repeat")
    ),
    "units: matrix with a projective row": _units(
        _tex(
            matrix=(
                (1.2, 0.1, 0.0, 0.0),
                (0.0, 1.1, 0.0, 0.1),
                (0.0, 0.0, 1.0, 0.0),
                (0.35, -0.25, 0.0, 1.0),
            )
        )  # fmt: skip
    ),
    "units: eight units": _units(
        *(
            _tex(
                "gray.png" if k % 2 else "pattern.png",
                env=("modulate", "add", "blend", "modulate")[k % 4],
                env_color=ENV,
                uv_set=k % 2,
                matrix=_matrix(1.0 + 0.25 * k, 1.0),
            )
            for k in range(8)
        )
    ),
    "units: gap (unit 1 empty)": _units(_BASE, None, _tex("gray.png", env="add", uv_set=1)),
}
"""Texture units (issue 24): several units, GL_COMBINE, base formats, wrap,
filters, mip levels, LOD, texgen, texture matrices and cube maps, on the lit
base scene (the floor with two coordinate sets; the sphere for texgen)."""

TEXTURE_UNITS_COMBINED: dict[str, tuple[str, ...]] = {
    "units + fog exp": ("fog exp", "units: modulate + add"),
    "units + separate specular": ("separate specular", "units: combine interpolate"),
    "units + two-sided (back faces)": ("front face cw", "units: combine dot3_rgb"),
    "units + msaa": ("msaa 4", "units: lightmap modulate, sets shared"),
    "units + eight lights + separate specular": (
        "eight lights",
        "separate specular",
        "units: texgen reflection_map, cube",
    ),
    "units + vertex-colored sphere + spot": (
        "spot",
        "vertex colors, color material ambient_and_diffuse",
        "units: combine modulate",
    ),
}
"""Texture units with the lighting."""

SINGLE.update(TEXTURE_UNITS)
COMBINED.update(TEXTURE_UNITS_COMBINED)
