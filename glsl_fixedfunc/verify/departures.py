"""Where Mesa 22.3's fixed-function pipeline departs from the specification, and
which keys of a scene make it do so.

The renderer follows OpenGL 2.1 where Mesa's result is a defect (docs/ACCURACY.md,
"Where Mesa departs"); a comparison against Mesa then differs for a reason that is not
the renderer's. :func:`find_departures` names each such case a scene hits, the
keys that trigger it and, where there is one, a scene "at the limit" that Mesa
draws as the specification says (shininess 1e-6 for 0), so that
``compare --against legacy`` can show the figures both ways.

The cases, each seen in Mesa 22.3.6 (llvmpipe) and pinned down by the tests:

- shininess 0 with a spot or attenuated light: Mesa's program evaluates
  (n.L)^(n.L) instead of the specification's factor 1 (section 2.14.1, "if
  srm = 0 the factor is 1");
- an attenuated light exactly at a vertex: Mesa's distance there is 0 * rsq(0),
  a NaN, and its color is undefined; here the vertex-to-light vector is 0;
- a singular modelview: Mesa inverts it for the normal matrix; here its normals
  are 0 (emission and ambient remain).

And two of the per-fragment operations (chapter 4) and polygon offset, where the renderer, drawn by
the same llvmpipe, does as Mesa:

- blending into the 8-bit buffer: llvmpipe converts the constant color to 8 bits
  and rounds each product of a value and a factor to 8 bits, where section
  4.1.8 takes the constant color as floating point and computes "as if carried
  out in floating point"; up to 1 LSB a product, 2 where the constant color
  enters (the float64 reference models the fixed-point unit:
  ``reference.blend``, whose ``fixed_point=False`` is the specification's
  arithmetic);
- polygon offset (section 3.5.5): Mesa offsets filled polygons where the line or
  the point enable is on and the fill enable off (render/raster.mesa_offset; the
  objects whose two faces have different modes and different enables, where
  Mesa's first polygon decides for all, are refused);
- a knife edge, not a departure: the alpha test compares 8-bit values (section
  4.1.4), so an alpha exactly halfway between two of them (0.5 is 127.5) is
  rounded up or down as the last bit of its interpolation decides, in either
  pipeline.

And one of texturing, where the renderer, sampling on the same llvmpipe, does as
Mesa:

- the switch between magnification and minification (section 3.8.9): c = 0.5
  where the magnification filter is GL_LINEAR and the minification filter
  GL_NEAREST_MIPMAP_NEAREST or GL_NEAREST_MIPMAP_LINEAR, else 0; llvmpipe
  switches at 0, so for 0 < lambda <= 0.5 it minifies where the specification
  magnifies (the float64 reference follows the specification:
  ``texture_units.switch_point``).

For other lights Mesa 22.3 gives the factor 1 at shininess 0, also where
n.h <= 0 < n.L (measured on a plane where that holds on every pixel), so that is
not a departure. What does differ there is a knife edge of the specification:
at shininess 0 the specular term jumps from 0 to its full value where n.L
passes 0, so a vertex with n.L = 0 exactly (a light along a symmetry of the
mesh) gets it or not as float32 rounding decides, in either pipeline; that is
noted too, as not a departure.

The vertex tests use the vertex arrays every renderer draws and the float64
eye-space positions and normals; only the sign of n.L matters, so the normalize
mode does not.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..geometry.triangles import build_mesh
from ..model.scene import Light, Material, Object, Scene
from ..model.transforms import model_matrix, unit, view_matrix
from ..render.auto import resolve as resolve_auto
from . import spec

CLAMP_REFUSED = (
    "GL_CLAMP (a compatibility-profile wrap mode; a core profile has none) is drawn by "
    "the renderer as GL_CLAMP_TO_BORDER with the coordinate clamped to [0, 1] (its "
    "level of detail kept from the unclamped coordinates by textureGrad) under a linear "
    "filter and as GL_CLAMP_TO_EDGE under a nearest one, one choice per object; "
    "llvmpipe filters GL_CLAMP per fragment with the filter in force there "
    "(minification or magnification). Refused by model/texturing.py (Texture, "
    "_check_clamp), measured against Mesa 22.3 at 96 x 96: a minification filter "
    "that filters within a level otherwise than the magnification filter (up to 144 "
    "LSB on 40% of the covered pixels) and GL_LINEAR_MIPMAP_NEAREST (up to 48 LSB, "
    "a row of level switches along the clamped edge). Allowed and within 1 LSB: "
    "nearest / nearest, linear / linear, nearest_mipmap_nearest and "
    "nearest_mipmap_linear with nearest, linear_mipmap_linear with linear, any "
    "lod_bias, cube maps (GL_CLAMP wraps their face coordinates, which need no "
    "clamping)."
)
"""Not a departure of Mesa's but a state the renderer refuses, as it cannot be drawn
as Mesa's fixed-function pipeline draws it (tests/test_texture_units.py)."""

LIMIT_SHININESS = 1e-6
"""The shininess the limit comparison gives Mesa in place of 0."""


@dataclass(frozen=True)
class Departure:
    """One case of Mesa departing from the specification in a scene (or, with
    ``mesa_departs`` False, of a result that float rounding decides).

    ``name``: the case; ``keys``: the scene keys that trigger it (``objects[0]``,
    ``lights[1].linear_attenuation = 0.3``, ...); ``what``: what Mesa does
    instead, in words; ``limit``: the change that makes Mesa follow the
    specification ("shininess 1e-6 for 0"), or "" where there is none;
    ``limit_scene``: the scene with that change."""

    name: str
    keys: tuple[str, ...]
    what: str
    limit: str = ""
    limit_scene: Scene | None = None
    mesa_departs: bool = True  # False: a knife edge of the specification itself

    @property
    def heading(self) -> str:
        if self.mesa_departs:
            return "Mesa 22.3 departs from the specification"
        return "A knife edge of the specification, not an error of either pipeline"

    def note(self) -> str:
        keys = ", ".join(self.keys)
        return f"{self.heading} ({self.name}): {keys}; {self.what}"


def _num(x: float) -> str:
    return f"{x:g}"


def _light_keys(j: int, light: Light) -> list[str]:
    keys = []
    if light.spot:
        keys.append(f"lights[{j}].spot_cutoff = {_num(light.spot_cutoff)}")
    if light.attenuated:
        for name in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
            v = getattr(light, name)
            if v != (1.0 if name == "constant_attenuation" else 0.0):
                keys.append(f"lights[{j}].{name} = {_num(v)}")
    return keys


def _faces(scene: Scene, obj: Object) -> list[tuple[str, Material, float]]:
    """(label, material in force, normal sign) of the faces GL lights for ``obj``."""
    faces = [("material", obj.in_force(obj.material), 1.0)]
    if scene.light_model.two_side:
        faces.append(("back_material", obj.in_force(obj.back), -1.0))
    return faces


def _has_specular(light: Light, m: Material) -> bool:
    return any(a * b != 0.0 for a, b in zip(light.specular[:3], m.specular[:3], strict=True))


@dataclass(frozen=True)
class _EyeGeometry:
    positions: np.ndarray  # (N, 3) float64 eye-space vertices
    normals: np.ndarray  # (N, 3) float64 eye-space normals (unnormalized)
    singular: bool


def _eye_geometry(scene: Scene, obj: Object, view: np.ndarray) -> _EyeGeometry:
    mesh = build_mesh(obj, obj.shading_mode(scene.shading))
    modelview = view @ model_matrix(obj)
    p = mesh.positions.astype(np.float64)
    eye = p @ modelview[:3, :3].T + modelview[:3, 3]
    m3 = modelview[:3, :3]
    singular = abs(float(np.linalg.det(m3))) <= 1e-300
    nm = np.zeros((3, 3)) if singular else np.linalg.inv(m3).T
    return _EyeGeometry(eye, mesh.normals.astype(np.float64) @ nm.T, singular)


def _directions(scene: Scene, sl: spec.SpecLight, eye: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per vertex: the unit vector to the light (VP) and the half vector h."""
    p = sl.position
    if p[3] != 0.0:
        vp = p[:3] / p[3] - eye
    else:
        vp = np.broadcast_to(p[:3], eye.shape)
    vp = unit(np.asarray(vp, np.float64))
    if scene.light_model.local_viewer:
        to_eye = unit(-eye)
    else:
        to_eye = np.broadcast_to([0.0, 0.0, 1.0], eye.shape)
    return vp, unit(vp + to_eye)


def _with_shininess(obj: Object, shininess: float) -> Object:
    def fix(m: Material | None) -> Material | None:
        return replace(m, shininess=shininess) if m is not None and m.shininess == 0.0 else m

    return replace(obj, material=fix(obj.material), back_material=fix(obj.back_material))


_PRODUCTS_EXACT = ("zero", "one")
"""Blend factors whose products need no rounding in 8-bit fixed point."""
_CONSTANT = ("constant_color", "one_minus_constant_color", "constant_alpha",
             "one_minus_constant_alpha")  # fmt: skip


def _blend_keys(i: int, obj: Object) -> list[str]:
    """The keys of ``obj`` (object ``i``) whose blending llvmpipe rounds in 8-bit
    fixed point: a factor other than zero and one in an equation that takes
    factors (GL_MIN and GL_MAX take none)."""
    if not obj.blend:
        return []
    keys = []
    for half in ("rgb", "alpha"):
        if getattr(obj, f"blend_equation_{half}") in ("min", "max"):
            continue
        for side in ("src", "dst"):
            name = f"blend_{side}_{half}"
            factor = getattr(obj, name)
            if factor not in _PRODUCTS_EXACT:
                keys.append(f'objects[{i}].{name} = "{factor}"')
    return keys


def _halfway_alpha(obj: Object) -> float | None:
    """The alpha of an alpha-tested object whose alpha is one value (lit: the
    diffuse alpha in force; unlit: its color's; no texture, no vertex colors) when
    that value is halfway between two 8-bit values in float32, else None."""
    if not obj.alpha_test or obj.alpha_func in ("never", "always") or obj.texture is not None:
        return None
    if obj.vertex_colors == "mesh" and obj.mesh is not None:
        return None  # a mesh's colors may vary per vertex
    a = obj.in_force(obj.material).diffuse[3] if obj.lighting else obj.color[3]
    a = min(max(a, 0.0), 1.0)
    scaled = float(np.float32(np.float32(a) * np.float32(255.0)))
    return a if scaled - np.floor(scaled) == 0.5 else None


def find_departures(scene: Scene) -> tuple[Departure, ...]:
    """The cases of Mesa's departures that ``scene`` hits, in a fixed order."""
    scene = resolve_auto(scene)
    view = view_matrix(scene.camera)
    lights = spec.eye_lights(scene, view)
    zero_faces: list[str] = []  # objects[i].material.shininess = 0, ...
    zero_lights: list[str] = []  # the spot and attenuated lights lighting them
    zero_objects: set[int] = set()
    grazing: list[str] = []
    at_vertex: list[str] = []
    singular: list[str] = []
    for i, obj in enumerate(scene.objects):
        geometry = _eye_geometry(scene, obj, view)
        if geometry.singular:
            singular.append(f"objects[{i}].matrix (singular)")
        if not obj.lighting:
            continue
        chosen = scene.object_lights(obj)
        for label, m, sign in _faces(scene, obj):
            if m.shininess != 0.0:
                continue
            for j in chosen:
                light = scene.lights[j]
                if not _has_specular(light, m):
                    continue
                vp, _ = _directions(scene, lights[j], geometry.positions)
                n = sign * geometry.normals
                n_l = np.einsum("ij,ij->i", n, vp)
                edge = int((np.abs(n_l) <= 1e-6 * np.linalg.norm(n, axis=1)).sum())
                if edge:
                    grazing.append(
                        f"objects[{i}].{label}.shininess = 0 with lights[{j}] "
                        f"(n.L = 0 at {edge} of {len(n_l)} vertices)"
                    )
                if not (light.spot or light.attenuated):
                    continue
                if not (n_l > 0.0).any():
                    continue  # no vertex faces the light: no specular term anywhere
                _add(zero_faces, f"objects[{i}].{label}.shininess = 0")
                for key in _light_keys(j, light):
                    _add(zero_lights, key)
                zero_objects.add(i)
        for j in chosen:
            light = scene.lights[j]
            if not light.attenuated:
                continue
            p = lights[j].position
            d = np.linalg.norm(geometry.positions - p[:3] / p[3], axis=1)
            scale = max(float(np.abs(geometry.positions).max()), 1.0)
            if (d <= 1e-6 * scale).any():
                at_vertex.append(f"lights[{j}].position at a vertex of objects[{i}]")

    blended = [k for i, o in enumerate(scene.objects) for k in _blend_keys(i, o)]
    halfway = [
        f'objects[{i}].alpha_func = "{o.alpha_func}" with alpha {a:g} ({255 * a:g} of 255)'
        for i, o in enumerate(scene.objects)
        if (a := _halfway_alpha(o)) is not None
    ]

    out: list[Departure] = []
    if zero_faces:
        objs = tuple(
            _with_shininess(o, LIMIT_SHININESS) if k in zero_objects else o
            for k, o in enumerate(scene.objects)
        )
        out.append(
            Departure(
                "shininess 0 with a spot or attenuated light",
                tuple(zero_faces + zero_lights),
                "Mesa evaluates (n.L)^(n.L) where the specification's factor (n.h)^0 is 1",
                f"Mesa with shininess {LIMIT_SHININESS:g} for 0",
                replace(scene, objects=objs),
            )
        )
    if grazing:
        out.append(
            Departure(
                "shininess 0 with the light grazing the surface",
                tuple(grazing),
                "at shininess 0 the specular factor steps from 0 to 1 where n.L passes 0 "
                "(section 2.14.1), so float32 rounding of n.L = 0 decides whether those "
                "vertices get the whole specular term, in either pipeline",
                mesa_departs=False,
            )
        )
    if at_vertex:
        out.append(
            Departure(
                "an attenuated light exactly at a vertex",
                tuple(at_vertex),
                "Mesa's distance there is 0 * rsq(0), a NaN, and the colors around the "
                "vertex are undefined; the renderer takes the vertex-to-light vector as 0",
            )
        )
    if blended:
        constant = any(any(c in k for c in _CONSTANT) for k in blended)
        out.append(
            Departure(
                "blending in 8-bit fixed point",
                tuple(blended),
                "Mesa's llvmpipe rounds each product of a value and a factor to 8 bits"
                + (" and converts the constant color to 8 bits" if constant else "")
                + ", where the specification blends as if in floating point (section "
                "4.1.8): up to 1 LSB a product"
                + (", 2 where the constant color enters" if constant else "")
                + "; the renderer, drawn by the same llvmpipe, does as Mesa",
            )
        )
    if halfway:
        out.append(
            Departure(
                "an alpha test on an alpha halfway between two 8-bit values",
                tuple(halfway),
                "the alpha test compares 8-bit values (section 4.1.4), and this alpha "
                "rounds up or down as the last bit of its interpolation decides, in "
                "either pipeline",
                mesa_departs=False,
            )
        )
    if singular:
        out.append(
            Departure(
                "a singular modelview",
                tuple(singular),
                "Mesa inverts the singular matrix for its normal matrix; the renderer "
                "takes the normals as 0 (emission and ambient remain)",
            )
        )
    offset = [k for i, o in enumerate(scene.objects) for k in _fill_offset_keys(i, o)]
    if offset:
        out.append(
            Departure(
                "filled polygons offset by the line or point enable",
                tuple(offset),
                "Mesa offsets filled polygons where GL_POLYGON_OFFSET_LINE or "
                "GL_POLYGON_OFFSET_POINT is on and GL_POLYGON_OFFSET_FILL off, where "
                "section 3.5.5 offsets a polygon only by the enable of the mode it is "
                "drawn in; the renderer does as Mesa",
            )
        )
    switched = [k for i, o in enumerate(scene.objects) for k in _switch_point_keys(i, o)]
    if switched:
        out.append(
            Departure(
                "the switch between magnification and minification",
                tuple(switched),
                "with GL_LINEAR magnification and GL_NEAREST_MIPMAP_NEAREST or "
                "GL_NEAREST_MIPMAP_LINEAR minification section 3.8.9 switches to "
                'minification at c = 0.5 ("so that a minified texture does not appear '
                'sharper than a magnified texture"); llvmpipe switches at lambda = 0, so '
                "where 0 < lambda <= 0.5 Mesa minifies (nearest texels of the mip "
                "levels) where the specification magnifies (GL_LINEAR on the base "
                "level); the renderer, sampling on the same llvmpipe, does as Mesa",
            )
        )
    return tuple(out)


def _fill_offset_keys(i: int, obj: Object) -> list[str]:
    """The enables that make Mesa offset ``obj``'s filled polygons against section
    3.5.5: both faces filled (a culled face taking the other's mode), GL_POLYGON_
    OFFSET_FILL off, the line or point enable on."""
    front, back = obj.polygon_mode_front, obj.polygon_mode_back
    if obj.cull == "back":
        back = front
    elif obj.cull == "front":
        front = back
    if obj.draw not in (None, "triangles") or (front, back) != ("fill", "fill"):
        return []
    if obj.polygon_offset_fill:
        return []
    return [
        f"objects[{i}].polygon_offset_{mode} = true"
        for mode in ("line", "point")
        if getattr(obj, f"polygon_offset_{mode}")
    ]


SWITCH_MIN_FILTERS = ("nearest_mipmap_nearest", "nearest_mipmap_linear")
"""The minification filters for which section 3.8.9 puts c at 0.5 (with a
GL_LINEAR magnification filter)."""


def _switch_point_keys(i: int, obj: Object) -> list[str]:
    """The keys of ``obj``'s texture units (object ``i``) whose filters put section
    3.8.9's switch point c at 0.5 where llvmpipe switches at 0: GL_LINEAR
    magnification with GL_NEAREST_MIPMAP_NEAREST or _LINEAR minification (unit 0
    named ``objects[i].texture``, unit u ``objects[i].textures[u]``)."""
    keys = []
    for u, tex in obj.units():
        min_filter, mag_filter = tex.filters
        if mag_filter != "linear" or min_filter not in SWITCH_MIN_FILTERS:
            continue
        where = f"objects[{i}]." + ("texture" if u == 0 else f"textures[{u}]")
        keys.append(f'{where}.min_filter = "{min_filter}"')
        if tex.mag_filter is not None:
            keys.append(f'{where}.mag_filter = "linear"')
        else:
            keys.append(f'{where}.filter = "{tex.filter}"')
    return keys


def _add(keys: list[str], key: str) -> None:
    if key not in keys:
        keys.append(key)
