"""The scene model: frozen dataclasses holding OpenGL's fixed-function state.

Every default is the one OpenGL 2.1 gives (tables 2.10 and 2.11 of the
specification, section 6.2), so a scene states only what differs. Every range
OpenGL enforces with GL_INVALID_VALUE is enforced here with a
:class:`~glsl_fixedfunc.errors.SceneError` naming the field.

The model knows nothing of files or of the GPU: the scene file loader builds
it, the renderer and the references read it.
"""

from __future__ import annotations

import functools
import os
import sys
from dataclasses import InitVar, dataclass, field, fields, replace
from typing import Any

from .. import encoding
from ..encoding import MAX_CLIP_PLANES, MAX_LIGHTS, NO_SPOT_CUTOFF, is_attenuated, is_spot
from ..errors import SceneError, keyword_errors, unknown_key
from .camera import Camera
from .checks import (
    Color,
    Matrix4,
    Text,
    Vec3,
    Vec4,
    as_list,
    check_bool,
    check_choice,
    check_color,
    check_float,
    check_instance,
    check_int,
    check_matrix,
    check_range,
    check_vector,
    num_text,
    set_checked,
)
from .mesh import Mesh

# the texture unit's state and its choices live in texturing.py, named here too
from .texturing import MESH_IMAGE as MESH_IMAGE
from .texturing import TEXTURE_ENV_MODES as TEXTURE_ENV_MODES
from .texturing import TEXTURE_FILTERS as TEXTURE_FILTERS
from .texturing import TEXTURE_WRAP_MODES as TEXTURE_WRAP_MODES
from .texturing import Texture

MAX_OBJECTS = 10_000
"""The most objects a scene may have (each is one draw call with uniform buffers
of its own)."""


SHADING_MODES = ("flat", "gouraud", "phong")
SHADING_CHOICES = (*SHADING_MODES, "auto")
"""What a scene may ask for: a mode, or "auto" (the cheapest within an error budget)."""
NORMAL_SOURCES = ("smooth", "faceted", "mesh")
NORMALIZE_MODES = ("none", "normalize", "rescale")
COLOR_MATERIAL_MODES = (
    "none",
    "ambient_and_diffuse",
    "ambient",
    "diffuse",
    "specular",
    "emission",
)
FOG_MODES = ("linear", "exp", "exp2")
COLOR_CONTROLS = ("single_color", "separate_specular_color")
LIGHT_SPACES = ("world", "eye")
CLIP_PLANE_SPACES = LIGHT_SPACES
"""Under which modelview a clip plane is given, as for lights: the viewing matrix
("world") or the identity ("eye")."""
FRONT_FACES = ("ccw", "cw")
CULL_MODES = ("none", "back", "front")
VERTEX_COLOR_SOURCES = ("mesh", "none")
ANTIALIAS_MODES = ("none", "post")
"""output.antialias: none, or "post", the renderer's screen-space filter over the
geometric edges of the single-sampled image (see glsl_fixedfunc.passes.postfilter)."""
NORMAL_SPACES = ("eye", "world")
"""output.normal_space: the space of output.normal's vectors."""
PHONG_MODES = ("split", "per_fragment")
"""output.phong: how Phong shading is drawn. "split": per fragment only on the
triangles where lighting per vertex could change the 8-bit image by more than
1 LSB, the rest with the Gouraud program (glsl_fixedfunc.render.phong_split);
"per_fragment": every fragment lit."""
PRIMITIVE_KINDS = ("icosphere", "uv_sphere", "box", "torus", "cylinder", "plane")

# Per-fragment operations (OpenGL 2.1 chapter 4): the choices of each key.
COMPARE_FUNCS = ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always")
"""glAlphaFunc's and glDepthFunc's functions (sections 4.1.4 and 4.1.5)."""
BLEND_FACTORS = (
    "zero",
    "one",
    "src_color",
    "one_minus_src_color",
    "dst_color",
    "one_minus_dst_color",
    "src_alpha",
    "one_minus_src_alpha",
    "dst_alpha",
    "one_minus_dst_alpha",
    "constant_color",
    "one_minus_constant_color",
    "constant_alpha",
    "one_minus_constant_alpha",
    "src_alpha_saturate",
)
"""glBlendFunc(Separate)'s source factors (section 4.1.8, table 4.2)."""
BLEND_DST_FACTORS = BLEND_FACTORS[:-1]
"""Its destination factors: all but src_alpha_saturate, "valid only for source RGB
and alpha blending functions" (table 4.2)."""
BLEND_EQUATIONS = ("add", "subtract", "reverse_subtract", "min", "max")
"""glBlendEquation(Separate)'s modes (section 4.1.8, table 4.1): GL_FUNC_ADD,
GL_FUNC_SUBTRACT, GL_FUNC_REVERSE_SUBTRACT, GL_MIN, GL_MAX."""
BLEND_SHORTHANDS = ("blend_src", "blend_dst", "blend_equation")

# Primitives and their rasterization (OpenGL 2.1 sections 2.6.1, 3.3-3.5).
DRAW_MODES = ("triangles", "points", "lines", "line_strip", "line_loop")
"""What an object draws (glDrawElements' mode): its mesh's triangles, its points
(the mesh's points, or every vertex), or its lines as independent segments, one
strip or one loop (section 2.6.1)."""
POLYGON_MODES = ("fill", "line", "point")
"""glPolygonMode's modes (section 3.5.4), per face."""
UNREPRODUCED_RASTER = {
    "line_stipple": "GL_LINE_STIPPLE is not drawn: the core-profile pipeline has no line "
    "stipple, and no emulation of Mesa's stipple counter is exact",
    "point_smooth": "GL_POINT_SMOOTH is not drawn: the core-profile pipeline has no smooth "
    "points, and no emulation of Mesa's antialiased point coverage is exact",
}
"""Rasterization states that are refused when on, and why."""
"""Object arguments (and scene file keys) that set the RGB and alpha halves of a
blend key at once, as glBlendFunc and glBlendEquation do."""

IDENTITY: Matrix4 = (
    (1.0, 0.0, 0.0, 0.0),
    (0.0, 1.0, 0.0, 0.0),
    (0.0, 0.0, 1.0, 0.0),
    (0.0, 0.0, 0.0, 1.0),
)

WHITE: Color = (1.0, 1.0, 1.0, 1.0)
BLACK: Color = (0.0, 0.0, 0.0, 1.0)


# --------------------------------------------------------------------------
# State
# --------------------------------------------------------------------------


@keyword_errors
@dataclass(frozen=True)
class Light:
    """One light source, GL_LIGHTi (OpenGL 2.1 section 2.14.1, table 2.10).

    ``diffuse`` and ``specular`` left as ``None`` take OpenGL's default for the
    light's index once it is placed in a :class:`Scene`: white for light 0,
    black for lights 1-7. ``space`` says under which modelview the position and
    spot direction are given: ``"world"`` after the camera transform (the light
    stays put in the world), ``"eye"`` under an identity modelview (the light
    moves with the camera).
    """

    enabled: bool = True
    space: str = "world"
    position: Vec4 = (0.0, 0.0, 1.0, 0.0)
    ambient: Color = BLACK
    diffuse: Color | None = None
    specular: Color | None = None
    spot_direction: Vec3 = (0.0, 0.0, -1.0)
    spot_exponent: float = 0.0
    spot_cutoff: float = NO_SPOT_CUTOFF
    constant_attenuation: float = 1.0
    linear_attenuation: float = 0.0
    quadratic_attenuation: float = 0.0

    def __post_init__(self) -> None:
        set_checked(self, "enabled", check_bool("enabled", self.enabled))
        set_checked(self, "space", check_choice("space", self.space, LIGHT_SPACES))
        set_checked(self, "position", check_vector("position", self.position, 4))
        set_checked(self, "ambient", check_color("ambient", self.ambient))
        if self.diffuse is not None:
            set_checked(self, "diffuse", check_color("diffuse", self.diffuse))
        if self.specular is not None:
            set_checked(self, "specular", check_color("specular", self.specular))
        set_checked(self, "spot_direction", check_vector("spot_direction", self.spot_direction, 3))
        set_checked(self, "spot_exponent", check_range("spot_exponent", self.spot_exponent, 0, 128))
        cutoff = check_float("spot_cutoff", self.spot_cutoff)
        if not (0.0 <= cutoff <= 90.0 or cutoff == NO_SPOT_CUTOFF):
            raise SceneError("spot_cutoff", "a number in [0, 90] or 180", self.spot_cutoff)
        set_checked(self, "spot_cutoff", cutoff)
        for name in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
            set_checked(
                self,
                name,
                check_range(name, getattr(self, name), 0, None, "a number >= 0"),
            )

        if (
            self.position[3] != 0.0
            and self.constant_attenuation == 0.0
            and self.linear_attenuation == 0.0
            and self.quadratic_attenuation == 0.0
        ):
            raise SceneError(
                "constant_attenuation",
                "attenuation factors that are not all 0 for a positional light "
                "(the light would be infinitely bright)",
                0.0,
            )

    def for_index(self, index: int) -> Light:
        """This light with unset colors filled in with OpenGL's defaults for GL_LIGHT<index>."""
        if self.diffuse is not None and self.specular is not None:
            return self  # nothing to fill in (a Scene rebuilt from another's lights)
        default = WHITE if index == 0 else BLACK
        return replace(
            self,
            diffuse=self.diffuse if self.diffuse is not None else default,
            specular=self.specular if self.specular is not None else default,
        )

    @property
    def directional(self) -> bool:
        """w = 0: a direction, the light is infinitely far away."""
        return self.position[3] == 0.0

    @property
    def spot(self) -> bool:
        """A cutoff other than 180 degrees makes a spotlight."""
        return is_spot(self.spot_cutoff)

    @property
    def attenuated(self) -> bool:
        """Distance attenuation changes anything only for a positional light whose
        factors differ from (1, 0, 0)."""
        return is_attenuated(
            self.position[3],
            (self.constant_attenuation, self.linear_attenuation, self.quadratic_attenuation),
        )


@keyword_errors
@dataclass(frozen=True)
class ClipPlane:
    """One user clip plane, GL_CLIP_PLANEi (OpenGL 2.1 section 2.12).

    ``equation`` is glClipPlane's (p1, p2, p3, p4): a point is kept where
    (p1 p2 p3 p4) . (x_e y_e z_e w_e) >= 0 in eye coordinates, the equation being
    transformed by the inverse of the modelview current when it is given.
    ``space`` says which modelview that is, as for lights: ``"world"`` the camera's
    viewing matrix (the plane stays put in the world), ``"eye"`` the identity (the
    plane moves with the camera). GL's initial equation (0, 0, 0, 0) keeps every
    point. ``enabled`` is glEnable(GL_CLIP_PLANEi); which objects a plane clips is
    chosen per object (``Object.clip_planes``).
    """

    equation: Vec4 = (0.0, 0.0, 0.0, 0.0)
    space: str = "world"
    enabled: bool = True

    def __post_init__(self) -> None:
        set_checked(self, "equation", check_vector("equation", self.equation, 4))
        set_checked(self, "space", check_choice("space", self.space, CLIP_PLANE_SPACES))
        set_checked(self, "enabled", check_bool("enabled", self.enabled))


@keyword_errors
@dataclass(frozen=True)
class Material:
    """glMaterial state for one face (OpenGL 2.1 section 2.14.2, table 2.11)."""

    emission: Color = BLACK
    ambient: Color = (0.2, 0.2, 0.2, 1.0)
    diffuse: Color = (0.8, 0.8, 0.8, 1.0)
    specular: Color = BLACK
    shininess: float = 0.0

    def __post_init__(self) -> None:
        for name in ("emission", "ambient", "diffuse", "specular"):
            set_checked(self, name, check_color(name, getattr(self, name)))
        set_checked(self, "shininess", check_range("shininess", self.shininess, 0, 128))


@keyword_errors
@dataclass(frozen=True)
class LightModel:
    """glLightModel state (OpenGL 2.1 section 2.14.1, table 2.10)."""

    ambient: Color = (0.2, 0.2, 0.2, 1.0)
    local_viewer: bool = False
    two_side: bool = False
    color_control: str = "single_color"

    def __post_init__(self) -> None:
        set_checked(self, "ambient", check_color("ambient", self.ambient))
        set_checked(self, "local_viewer", check_bool("local_viewer", self.local_viewer))
        set_checked(self, "two_side", check_bool("two_side", self.two_side))
        set_checked(
            self,
            "color_control",
            check_choice("color_control", self.color_control, COLOR_CONTROLS),
        )

    @property
    def separate_specular(self) -> bool:
        """Whether the specular color is added after texturing
        (GL_SEPARATE_SPECULAR_COLOR)."""
        return self.color_control == "separate_specular_color"


@keyword_errors
@dataclass(frozen=True)
class Fog:
    """glFog state (OpenGL 2.1 section 3.10). The fog coordinate is |z_eye|."""

    mode: str = "exp"
    color: Color = (0.0, 0.0, 0.0, 0.0)
    density: float = 1.0
    start: float = 0.0
    end: float = 1.0

    def __post_init__(self) -> None:
        set_checked(self, "mode", check_choice("mode", self.mode, FOG_MODES))
        set_checked(self, "color", check_color("color", self.color))
        set_checked(self, "density", check_range("density", self.density, 0, None, "a number >= 0"))
        set_checked(self, "start", check_float("start", self.start))
        set_checked(self, "end", check_float("end", self.end))


@keyword_errors
@dataclass(frozen=True)
class Output:
    """Image size (width, height), clear color, MSAA samples (0 = off) and the
    anti-aliasing filter applied after drawing (``"none"``, or ``"post"``: edges
    smoothed in screen space, single-sampled; no fixed-function equivalent).
    ``show_lights``: an unlit marker drawn for each enabled light
    (:func:`glsl_fixedfunc.geometry.markers.with_light_markers`). ``instance``:
    the image also carries each pixel's object (``Image.instance``, the 1-based
    index of the object drawn there, 0 where none is). ``normal``: also the unit
    normal the lighting used at each pixel (``Image.normal``), in eye space, or
    in world space where ``normal_space`` is ``"world"``. ``phong``: how Phong
    shading is drawn (:data:`PHONG_MODES`): ``"per_fragment"`` (every fragment lit),
    or ``"split"``: within 1 LSB of it, per fragment only where lighting per vertex
    could change the 8-bit image (docs/SPEED.md: what it costs)."""

    size: tuple[int, int] = (512, 512)
    background: Color = (0.0, 0.0, 0.0, 1.0)
    samples: int = 0
    antialias: str = "none"
    show_lights: bool = False
    instance: bool = False
    normal: bool = False
    normal_space: str = "eye"
    phong: str = "per_fragment"

    def __post_init__(self) -> None:
        size = as_list(self.size)
        if not isinstance(size, (list, tuple)) or len(size) != 2:
            raise SceneError("size", "[width, height]: a list of 2 integers >= 1", size)
        set_checked(
            self,
            "size",
            (check_int("size[0]", size[0], 1), check_int("size[1]", size[1], 1)),
        )
        set_checked(self, "background", check_color("background", self.background))
        samples = check_int("samples", self.samples, 0, 64)
        if samples & (samples - 1):
            raise SceneError("samples", "0 or a power of two up to 64", self.samples)
        set_checked(self, "samples", samples)
        set_checked(self, "show_lights", check_bool("show_lights", self.show_lights))
        set_checked(self, "instance", check_bool("instance", self.instance))
        set_checked(self, "normal", check_bool("normal", self.normal))
        set_checked(
            self, "normal_space", check_choice("normal_space", self.normal_space, NORMAL_SPACES)
        )
        set_checked(self, "phong", check_choice("phong", self.phong, PHONG_MODES))
        antialias = check_choice("antialias", self.antialias, ANTIALIAS_MODES)
        if antialias != "none" and samples:
            raise SceneError(
                "antialias",
                f'"none" where samples > 0 (the "{antialias}" filter works on a '
                "single-sampled image: choose samples or the filter)",
                antialias,
            )


PRIMITIVE_DEFAULTS: dict[str, dict[str, Any]] = {
    "icosphere": {"subdivisions": 3, "radius": 1.0},
    "uv_sphere": {"rings": 32, "segments": 32, "radius": 1.0},
    "box": {"extents": (1.0, 1.0, 1.0)},
    "torus": {
        "major_radius": 1.0,
        "minor_radius": 0.25,
        "major_segments": 32,
        "minor_segments": 32,
    },
    "cylinder": {"radius": 1.0, "height": 1.0, "segments": 32},
    "plane": {"size": 2.0, "subdivisions": 1},
}
"""Each primitive kind's parameters and the values taken when left out."""

_PRIMITIVE_LIMITS: dict[str, tuple[int, int]] = {
    "subdivisions": (0, 10),
    "rings": (2, 4096),
    "segments": (3, 4096),
    "major_segments": (3, 4096),
    "minor_segments": (3, 4096),
}


@keyword_errors
@dataclass(frozen=True)
class Primitive:
    """A mesh built by trimesh.creation (or the plane of the scene format).

    ``params`` holds every parameter of the kind, defaults filled in, as sorted
    (name, value) pairs so that the primitive is hashable and comparable.
    """

    kind: str
    params: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        kind = check_choice("kind", self.kind, PRIMITIVE_KINDS)
        given = dict(self.params)
        allowed = PRIMITIVE_DEFAULTS[kind]
        for name in given:
            if name not in allowed:
                raise unknown_key(name, name, tuple(allowed), f'"{kind}"', "a parameter")
        merged: dict[str, Any] = {}
        for name, default in allowed.items():
            v = given.get(name, default)
            if name in _PRIMITIVE_LIMITS:
                lo, hi = _PRIMITIVE_LIMITS[name]
                if kind == "plane" and name == "subdivisions":
                    lo, hi = 1, 4096
                v = check_int(name, v, lo, hi)
            elif name == "extents":
                v = check_vector(name, v, 3)
                if any(x <= 0 for x in v):
                    raise SceneError(name, "3 numbers > 0", list(v))
            else:
                v = check_float(name, v)
                if v <= 0:
                    raise SceneError(name, "a number > 0", v)
            merged[name] = v
        set_checked(self, "kind", kind)
        set_checked(self, "params", tuple(sorted(merged.items())))

    @classmethod
    def make(cls, kind: str, **params: Any) -> Primitive:
        """The primitive ``kind`` with its parameters as keywords:
        ``Primitive.make("icosphere", subdivisions=4)``."""
        return cls(kind, tuple(params.items()))

    def get(self, name: str) -> Any:
        """The value of the parameter ``name`` (a KeyError where it is not set)."""
        return dict(self.params)[name]


MESH_KINDS = "a path (str or pathlib.Path), a glsl_fixedfunc.Mesh or a trimesh.Trimesh"


def _is_trimesh(value: Any) -> bool:
    """Whether ``value`` is a trimesh.Trimesh (without importing trimesh: where it is
    not imported, nothing is one)."""
    trimesh = sys.modules.get("trimesh")
    return trimesh is not None and isinstance(value, trimesh.Trimesh)


def _kind_of(value: Any) -> Any:
    trimesh = sys.modules.get("trimesh")
    if trimesh is not None and isinstance(value, trimesh.Scene):
        return Text("a trimesh.Scene (load with trimesh.load(path, force='mesh'))")
    if isinstance(value, (int, float, bool, str)) or value is None:
        return value
    return Text(f"a {type(value).__module__}.{type(value).__qualname__}")


def _unit_zero_argument(cls: type) -> type:
    """Give ``cls(...)`` (and so ``dataclasses.replace``) the argument ``texture``:
    texture unit 0, set into ``textures`` (which keeps the other units). It is an
    argument, not a field, so that ``replace(obj, textures=...)`` is not undone by
    the old unit 0 that a field would carry along."""
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self: Any, *args: Any, texture: Any = _NOT_GIVEN, **kwargs: Any) -> None:
        if texture is not _NOT_GIVEN:
            units = kwargs.get("textures", ())
            units = (units,) if isinstance(units, Texture) else as_list(units)
            if not isinstance(units, (list, tuple)):
                raise SceneError("textures", "a list of Texture (or None) per texture unit", units)
            if texture is not None and not isinstance(texture, Texture):
                raise SceneError("texture", "a Texture or None", _kind_of(texture))
            kwargs["textures"] = (texture, *tuple(units)[1:])
        init(self, *args, **kwargs)

    cls.__init__ = __init__  # type: ignore[misc]
    return cls


_NOT_GIVEN: Any = object()


@keyword_errors
@_unit_zero_argument
@dataclass(frozen=True)
class Object:
    """One drawn object: geometry, materials and per-object GL state.

    Exactly one of ``mesh`` and ``primitive`` is set. ``mesh`` is a mesh file's
    path (a ``pathlib.Path`` is kept as its string), a :class:`~glsl_fixedfunc.Mesh`
    or a ``trimesh.Trimesh``, drawn alike (see :mod:`glsl_fixedfunc.model.mesh`; a Trimesh
    changed in place through its own arrays is noticed at the next render, as
    trimesh tracks such changes). ``back_material``
    ``None`` means the front material is used for back faces too. ``shading``
    ``None`` takes the scene's default; ``normals`` ``None`` takes "faceted"
    for flat shading and "smooth" otherwise. ``lights`` ``None`` means every
    enabled light. ``matrix`` is the row-major model matrix. ``shading`` "auto"
    picks the cheapest mode within ``error_budget`` LSB (default: the scene's;
    see :mod:`glsl_fixedfunc.render.auto`). ``vertex_colors`` "mesh" makes a mesh's
    per-vertex colors the current color at each vertex (glColorPointer), "none"
    ignores them. ``textures`` are the object's texture units in unit order
    (GL_TEXTURE0 first; ``None`` where a unit has no texture; at most
    :data:`~glsl_fixedfunc.encoding.MAX_TEXTURE_UNITS`), applied in that order
    (section 3.8.13). ``texture`` is unit 0: the argument ``texture=`` sets unit 0
    of ``textures`` (also in ``dataclasses.replace``), and the property
    ``obj.texture`` reads it.
    ``clip_planes`` ``None`` means every enabled plane of ``Scene.clip_planes``
    clips the object (GL enables them for every draw); a list chooses some, ``[]``
    none.

    The per-fragment operations (OpenGL 2.1 chapter 4) are per object, with GL's
    defaults, set before the object's draw as an application sets them: the alpha
    test (``alpha_test``, glAlphaFunc's ``alpha_func`` and ``alpha_ref``, section
    4.1.4; the reference is kept as given and clamped to [0, 1] when drawn, as
    glAlphaFunc clamps it), the depth test (``depth_test``, glDepthFunc's
    ``depth_func``, glDepthMask's ``depth_mask``, section 4.1.5), blending
    (``blend``, glBlendFuncSeparate's ``blend_src_rgb``, ``blend_dst_rgb``,
    ``blend_src_alpha``, ``blend_dst_alpha``, glBlendEquationSeparate's
    ``blend_equation_rgb`` and ``blend_equation_alpha``, glBlendColor's
    ``blend_color``, kept as given and clamped when drawn; section 4.1.8) and
    glColorMask's ``color_mask`` (section 4.2.2). Objects are drawn in the order
    of ``Scene.objects``. The arguments ``blend_src``, ``blend_dst`` (glBlendFunc)
    and ``blend_equation`` (glBlendEquation) set both halves at once; they are not
    fields, and giving one with a different RGB or alpha value is an error.

    What is drawn (section 2.6.1) is ``draw``: "triangles" (the mesh's faces),
    "points" (the mesh's points, or every vertex where it names none), "lines",
    "line_strip" or "line_loop" (the mesh's line indices read as independent
    segments, one strip or one loop); ``None`` takes triangles where the mesh has
    faces, else lines where it has lines, else points. A vertex without a normal
    of its own (a mesh of lines or points that gives none) is lit with ``normal``,
    GL's current normal (glNormal3f, (0, 0, 1) initially; section 2.7). Lines are
    ``line_width`` wide (glLineWidth, section 3.4.2) and antialiased where
    ``line_smooth`` (GL_LINE_SMOOTH, 3.4.2); points ``point_size`` (glPointSize,
    3.3; drawn as squares of the size rounded as Mesa rounds it,
    :func:`~glsl_fixedfunc.encoding.drawn_point_size`). glPolygonMode's
    ``polygon_mode_front`` and ``polygon_mode_back`` draw a face's triangles
    filled, as their edges or as their vertices, after facing and culling are
    decided (3.5.4); glPolygonOffset's ``polygon_offset_factor`` and
    ``polygon_offset_units`` move the depth of the polygons drawn in each mode
    whose enable is on (``polygon_offset_fill``, ``_line``, ``_point``; 3.5.5).
    ``line_stipple`` and ``point_smooth`` are refused when true.
    """

    mesh: str | Mesh | Any | None = None
    primitive: Primitive | None = None
    material: Material = field(default_factory=Material)
    back_material: Material | None = None
    shading: str | None = None
    normals: str | None = None
    normalize: str = "none"
    lights: tuple[int, ...] | None = None
    lighting: bool = True
    color: Color = WHITE
    color_material: str = "none"
    vertex_colors: str = "mesh"
    textures: tuple[Texture | None, ...] = ()
    front_face: str = "ccw"
    cull: str = "none"
    matrix: Matrix4 = IDENTITY
    error_budget: float | None = None
    # primitives and their rasterization (sections 2.6.1, 2.7, 3.3-3.5), GL's defaults
    draw: str | None = None
    normal: Vec3 = (0.0, 0.0, 1.0)
    line_width: float = 1.0
    line_smooth: bool = False
    line_stipple: bool = False
    point_size: float = 1.0
    point_smooth: bool = False
    polygon_mode_front: str = "fill"
    polygon_mode_back: str = "fill"
    polygon_offset_factor: float = 0.0
    polygon_offset_units: float = 0.0
    polygon_offset_fill: bool = False
    polygon_offset_line: bool = False
    polygon_offset_point: bool = False
    # per-fragment operations (chapter 4), GL's defaults
    alpha_test: bool = False
    alpha_func: str = "always"
    alpha_ref: float = 0.0
    blend: bool = False
    blend_src_rgb: str = "one"
    blend_dst_rgb: str = "zero"
    blend_src_alpha: str = "one"
    blend_dst_alpha: str = "zero"
    blend_equation_rgb: str = "add"
    blend_equation_alpha: str = "add"
    blend_color: Color = (0.0, 0.0, 0.0, 0.0)
    depth_test: bool = True
    depth_func: str = "less"
    depth_mask: bool = True
    color_mask: tuple[bool, bool, bool, bool] = (True, True, True, True)
    # glBlendFunc / glBlendEquation: both halves at once (BLEND_SHORTHANDS)
    blend_src: InitVar[str | None] = None
    blend_dst: InitVar[str | None] = None
    blend_equation: InitVar[str | None] = None
    # user clip planes (section 2.12): indices into Scene.clip_planes, None = all
    clip_planes: tuple[int, ...] | None = None

    def __post_init__(
        self,
        blend_src: str | None = None,
        blend_dst: str | None = None,
        blend_equation: str | None = None,
    ) -> None:
        if (self.mesh is None) == (self.primitive is None):
            raise SceneError(
                "mesh", "exactly one of `mesh` and `primitive`", detail="both or neither given"
            )
        mesh = self.mesh
        if isinstance(mesh, os.PathLike):
            set_checked(self, "mesh", os.fspath(mesh))
        elif mesh is not None and not isinstance(mesh, (str, Mesh)) and not _is_trimesh(mesh):
            raise SceneError("mesh", MESH_KINDS, _kind_of(mesh))
        if self.primitive is not None and not isinstance(self.primitive, Primitive):
            raise SceneError("primitive", "a Primitive", self.primitive)
        if not isinstance(self.material, Material):
            raise SceneError("material", "a Material", self.material)
        if self.back_material is not None and not isinstance(self.back_material, Material):
            raise SceneError("back_material", "a Material", self.back_material)
        if self.shading is not None:
            check_choice("shading", self.shading, SHADING_CHOICES)
        if self.error_budget is not None:
            set_checked(self, "error_budget", _check_budget(self.error_budget))
        if self.normals is not None:
            check_choice("normals", self.normals, NORMAL_SOURCES)
        check_choice("normalize", self.normalize, NORMALIZE_MODES)
        if self.lights is not None:
            lights = as_list(self.lights)
            if not isinstance(lights, (list, tuple)):
                raise SceneError("lights", "a list of light indices", self.lights)
            idx = tuple(
                check_int(f"lights[{i}]", v, 0, MAX_LIGHTS - 1) for i, v in enumerate(lights)
            )
            set_checked(self, "lights", idx)
        set_checked(self, "lighting", check_bool("lighting", self.lighting))
        set_checked(self, "color", check_color("color", self.color))
        check_choice("color_material", self.color_material, COLOR_MATERIAL_MODES)
        check_choice("vertex_colors", self.vertex_colors, VERTEX_COLOR_SOURCES)
        self._check_textures()
        check_choice("front_face", self.front_face, FRONT_FACES)
        check_choice("cull", self.cull, CULL_MODES)
        set_checked(self, "matrix", check_matrix("matrix", self.matrix))
        self._check_fragment_ops(blend_src, blend_dst, blend_equation)
        self._check_raster()
        if self.clip_planes is not None:
            planes = as_list(self.clip_planes)
            if not isinstance(planes, (list, tuple)):
                raise SceneError("clip_planes", "a list of clip plane indices", self.clip_planes)
            set_checked(
                self,
                "clip_planes",
                tuple(
                    check_int(f"clip_planes[{i}]", v, 0, MAX_CLIP_PLANES - 1)
                    for i, v in enumerate(planes)
                ),
            )

    def _check_textures(self) -> None:
        """The texture units: Texture or None each, at most MAX_TEXTURE_UNITS,
        trailing units without a texture dropped (they change nothing)."""
        units = as_list(self.textures)
        if isinstance(units, Texture):
            units = (units,)
        if not isinstance(units, (list, tuple)):
            raise SceneError("textures", "a list of Texture (or None) per texture unit", units)
        if len(units) > encoding.MAX_TEXTURE_UNITS:
            raise SceneError(
                "textures",
                f"at most {encoding.MAX_TEXTURE_UNITS} texture units "
                "(GL_MAX_TEXTURE_UNITS of Mesa's fixed-function pipeline)",
                detail=f"{len(units)} given",
            )
        for i, t in enumerate(units):
            if t is not None:
                check_instance(f"textures[{i}]", t, Texture, "a Texture or None")
        units = list(units)
        while units and units[-1] is None:
            units.pop()
        set_checked(self, "textures", tuple(units))

    @property
    def texture(self) -> Texture | None:
        """Texture unit 0's texture, or None."""
        return self.textures[0] if self.textures else None

    def units(self) -> tuple[tuple[int, Texture], ...]:
        """(unit, texture) of every unit that has a texture, in unit order."""
        return tuple((i, t) for i, t in enumerate(self.textures) if t is not None)

    def _check_raster(self) -> None:
        """The primitive and rasterization keys (sections 2.7, 3.3-3.5): widths and
        sizes within what is drawn as Mesa draws it; line stipple and smooth points,
        which are not reproduced, refused."""
        if self.draw is not None:
            check_choice("draw", self.draw, DRAW_MODES)
        set_checked(self, "normal", check_vector("normal", self.normal, 3))
        for name in (
            "line_smooth",
            "line_stipple",
            "point_smooth",
            "polygon_offset_fill",
            "polygon_offset_line",
            "polygon_offset_point",
        ):
            set_checked(self, name, check_bool(name, getattr(self, name)))
        for name, top, what in (
            ("line_width", encoding.MAX_LINE_WIDTH, "Mesa's widest line"),
            ("point_size", encoding.MAX_POINT_SIZE, "the largest point drawn exactly"),
        ):
            v = check_float(name, getattr(self, name))
            if not 0.0 < v <= top:
                raise SceneError(
                    name, f"a number > 0 and at most {num_text(top)} ({what})", getattr(self, name)
                )
            set_checked(self, name, v)
        for name, why in UNREPRODUCED_RASTER.items():
            if getattr(self, name):
                raise SceneError(name, "false", True, detail=why)
        for face in ("front", "back"):
            key = f"polygon_mode_{face}"
            check_choice(key, getattr(self, key), POLYGON_MODES)
        for name in ("polygon_offset_factor", "polygon_offset_units"):
            set_checked(self, name, check_float(name, getattr(self, name)))

    @property
    def raster_default(self) -> bool:
        """Whether the object is drawn as filled triangles with GL's initial
        rasterization state (no polygon offset enabled, both faces filled)."""
        offsets = (self.polygon_offset_fill, self.polygon_offset_line, self.polygon_offset_point)
        return (
            self.draw in (None, "triangles")
            and self.polygon_mode_front == "fill"
            and self.polygon_mode_back == "fill"
            and not any(offsets)
        )

    def _check_fragment_ops(
        self, blend_src: str | None, blend_dst: str | None, blend_equation: str | None
    ) -> None:
        """The per-fragment operations' keys (chapter 4), the shorthands applied."""
        for name in ("alpha_test", "blend", "depth_test", "depth_mask"):
            set_checked(self, name, check_bool(name, getattr(self, name)))
        check_choice("alpha_func", self.alpha_func, COMPARE_FUNCS)
        set_checked(self, "alpha_ref", check_float("alpha_ref", self.alpha_ref))
        check_choice("depth_func", self.depth_func, COMPARE_FUNCS)
        for half in ("rgb", "alpha"):
            check_choice(f"blend_src_{half}", getattr(self, f"blend_src_{half}"), BLEND_FACTORS)
            _check_dst_factor(f"blend_dst_{half}", getattr(self, f"blend_dst_{half}"))
            check_choice(
                f"blend_equation_{half}", getattr(self, f"blend_equation_{half}"), BLEND_EQUATIONS
            )
        set_checked(self, "blend_color", check_color("blend_color", self.blend_color))
        set_checked(self, "color_mask", _check_mask("color_mask", self.color_mask))
        for short, value, choices in (
            ("blend_src", blend_src, BLEND_FACTORS),
            ("blend_dst", blend_dst, BLEND_DST_FACTORS),
            ("blend_equation", blend_equation, BLEND_EQUATIONS),
        ):
            if value is None:
                continue
            if short == "blend_dst":
                _check_dst_factor(short, value)
            else:
                check_choice(short, value, choices)
            halves = (f"{short}_rgb", f"{short}_alpha")
            default = _OBJECT_DEFAULTS[halves[0]]
            for half in halves:
                if getattr(self, half) not in (default, value):
                    raise SceneError(
                        short,
                        f"{short} or {halves[0]} and {halves[1]}, not both",
                        detail=f"{short} = {value!r}, {half} = {getattr(self, half)!r}",
                    )
                set_checked(self, half, value)

    @property
    def fragment_ops_default(self) -> bool:
        """Whether every per-fragment operation has GL's default (no alpha test, no
        blending, depth test GL_LESS writing depth, every color written)."""
        return all(getattr(self, name) == v for name, v in _FRAGMENT_DEFAULTS.items())

    @property
    def back(self) -> Material:
        """The back faces' material: ``back_material``, or ``material`` where
        none is given."""
        return self.back_material if self.back_material is not None else self.material

    def in_force(self, material: Material) -> Material:
        """``material`` as glColorMaterial leaves it (section 2.14.3): the current
        color stands in for the tracked colors, front and back alike."""
        c = self.color
        mode = self.color_material
        if mode == "ambient_and_diffuse":
            return replace(material, ambient=c, diffuse=c)
        if mode == "ambient":
            return replace(material, ambient=c)
        if mode == "diffuse":
            return replace(material, diffuse=c)
        if mode == "specular":
            return replace(material, specular=c)
        if mode == "emission":
            return replace(material, emission=c)
        return material

    def shading_mode(self, default: str = "gouraud") -> str:
        """The object's shading, or ``default`` (the scene's) where it sets none."""
        return self.shading if self.shading is not None else default

    def normal_source(self, shading: str) -> str:
        """Where the normals come from under ``shading``: the object's
        ``normals``, else faceted for flat shading and smooth otherwise."""
        if self.normals is not None:
            return self.normals
        return "faceted" if shading == "flat" else "smooth"


@keyword_errors
@dataclass(frozen=True)
class Scene:
    """A whole scene: what one image shows.

    ``lights`` are GL_LIGHT0 .. GL_LIGHT7 in order; their unset colors are
    filled in with OpenGL's per-index defaults. As in OpenGL, no light is on
    unless one is given: a scene without lights shows emission and the global
    ambient term only. ``fog`` ``None`` means fog off.
    ``clip_planes`` are GL_CLIP_PLANE0 .. 5 in order (none unless given, as in GL).
    ``shading`` is the default shading mode of objects that set none;
    ``error_budget`` (LSB) is what "auto" objects may lose against the exact
    surface.
    ``source`` is the file the scene was read from, for messages.
    """

    objects: tuple[Object, ...] = ()
    lights: tuple[Light, ...] = ()
    light_model: LightModel = field(default_factory=LightModel)
    fog: Fog | None = None
    camera: Camera = field(default_factory=Camera)
    output: Output = field(default_factory=Output)
    shading: str = "gouraud"
    error_budget: float = 2.0
    clip_planes: tuple[ClipPlane, ...] = ()
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        lights = as_list(self.lights)
        if not isinstance(lights, (list, tuple)):
            raise SceneError("lights", "a list of lights", self.lights)
        if len(lights) > MAX_LIGHTS:
            raise SceneError("lights", f"at most {MAX_LIGHTS} lights (GL_MAX_LIGHTS)", len(lights))
        for i, light in enumerate(lights):
            if not isinstance(light, Light):
                raise SceneError(f"lights[{i}]", "a Light", light)
        set_checked(self, "lights", tuple(l.for_index(i) for i, l in enumerate(lights)))
        self._check_clip_planes()
        objects = as_list(self.objects)
        if not isinstance(objects, (list, tuple)):
            raise SceneError("objects", "a list of objects", self.objects)
        objects = tuple(objects)
        if len(objects) > MAX_OBJECTS:
            raise SceneError("objects", f"at most {MAX_OBJECTS:,} objects", len(objects))
        for i, obj in enumerate(objects):
            if not isinstance(obj, Object):
                raise SceneError(f"objects[{i}]", "an Object", obj)
            if obj.lights is not None:
                for j, li in enumerate(obj.lights):
                    if li >= len(self.lights):
                        raise SceneError(
                            f"objects[{i}].lights[{j}]",
                            f"the index of a light in [lights] (0 to {len(self.lights) - 1})"
                            if self.lights
                            else "no light index: the scene has no lights",
                            li,
                        )
            if obj.clip_planes is not None:
                for j, pi in enumerate(obj.clip_planes):
                    if pi >= len(self.clip_planes):
                        raise SceneError(
                            f"objects[{i}].clip_planes[{j}]",
                            "the index of a plane in [clip_planes] "
                            f"(0 to {len(self.clip_planes) - 1})"
                            if self.clip_planes
                            else "no clip plane index: the scene has no clip planes",
                            pi,
                        )
        set_checked(self, "objects", objects)
        check_instance("light_model", self.light_model, LightModel, "a LightModel")
        if self.fog is not None:
            check_instance("fog", self.fog, Fog, "a Fog or None (fog off)")
        check_instance("camera", self.camera, Camera, "a Camera")
        check_instance("output", self.output, Output, "an Output")
        check_choice("shading", self.shading, SHADING_CHOICES)
        set_checked(self, "error_budget", _check_budget(self.error_budget))
        if self.source is not None and not isinstance(self.source, str):
            set_checked(self, "source", os.fspath(self.source))

    def _check_clip_planes(self) -> None:
        planes = as_list(self.clip_planes)
        if not isinstance(planes, (list, tuple)):
            raise SceneError("clip_planes", "a list of clip planes", self.clip_planes)
        if len(planes) > MAX_CLIP_PLANES:
            raise SceneError(
                "clip_planes",
                f"at most {MAX_CLIP_PLANES} clip planes (GL_MAX_CLIP_PLANES)",
                len(planes),
            )
        for i, plane in enumerate(planes):
            if not isinstance(plane, ClipPlane):
                raise SceneError(f"clip_planes[{i}]", "a ClipPlane", plane)
        set_checked(self, "clip_planes", tuple(planes))

    def object_clip_planes(self, obj: Object) -> tuple[int, ...]:
        """Indices of the enabled clip planes that clip ``obj``, ascending
        (glEnable(GL_CLIP_PLANEi) for its draw, section 2.12)."""
        chosen = (
            range(len(self.clip_planes))
            if obj.clip_planes is None
            else sorted(set(obj.clip_planes))
        )
        return tuple(i for i in chosen if self.clip_planes[i].enabled)

    def object_lights(self, obj: Object) -> tuple[int, ...]:
        """Indices of the enabled lights that light ``obj``, ascending."""
        chosen = range(len(self.lights)) if obj.lights is None else sorted(set(obj.lights))
        return tuple(i for i in chosen if self.lights[i].enabled)

    def with_shading(self, shading: str) -> Scene:
        """The same scene with every object drawn in ``shading`` (the CLI's --shading)."""
        check_choice("shading", shading, SHADING_CHOICES)
        return replace(
            self,
            shading=shading,
            objects=tuple(replace(o, shading=shading) for o in self.objects),
        )

    def with_size(self, width: int, height: int) -> Scene:
        """The same scene with the output size ``width`` x ``height``."""
        return replace(self, output=replace(self.output, size=(width, height)))


def _check_dst_factor(key: str, v: Any) -> str:
    """A destination blend factor: src_alpha_saturate is a source factor only."""
    if v == "src_alpha_saturate":
        raise SceneError(
            key,
            "one of " + ", ".join(f'"{c}"' for c in BLEND_DST_FACTORS),
            v,
            detail="src_alpha_saturate is a source factor only (OpenGL 2.1 table 4.2)",
        )
    return check_choice(key, v, BLEND_DST_FACTORS)


def _check_mask(key: str, v: Any) -> tuple[bool, bool, bool, bool]:
    """glColorMask's red, green, blue and alpha: a list of 4 booleans."""
    given, v = v, as_list(v)
    if not isinstance(v, (list, tuple)) or len(v) != 4:
        raise SceneError(key, "a list of 4 booleans (red, green, blue, alpha)", given)
    return tuple(check_bool(f"{key}[{i}]", x) for i, x in enumerate(v))  # type: ignore[return-value]


_OBJECT_DEFAULTS = {f.name: f.default for f in fields(Object)}
_FRAGMENT_DEFAULTS = {
    name: _OBJECT_DEFAULTS[name]
    for name in (
        "alpha_test",
        "blend",
        "depth_test",
        "depth_func",
        "depth_mask",
        "color_mask",
    )
}
"""What leaves the per-fragment operations as GL starts them: with the alpha test and
blending off, their parameters change nothing."""


def _check_budget(v: Any) -> float:
    f = check_float("error_budget", v)
    if f <= 0.0:
        raise SceneError("error_budget", "a number of LSB > 0", v)
    return f


def field_names(cls: type) -> tuple[str, ...]:
    """The names of a dataclass's fields, in order."""
    return tuple(f.name for f in fields(cls))
