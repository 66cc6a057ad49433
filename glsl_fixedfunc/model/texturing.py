"""One texture unit's state: its image, sampling, environment, texgen and matrix.

OpenGL 2.1 gives each texture unit its own texture object (section 3.8: the
image and its mip levels, the wrap modes, filters and level-of-detail limits),
its own texture environment (section 3.8.13: GL_TEXTURE_ENV_MODE, the
GL_COMBINE functions, sources, operands and scales), its own texture
coordinate generation (section 2.11.4, glTexGen) and its own texture matrix
(section 2.11.2). :class:`Texture` holds all of it for one unit, with GL's
defaults; an object's units are ``Object.textures``, applied in unit order.

The classic environment modes are restated here as GL_COMBINE settings per
base internal format (:func:`derived_combine`), the way Mesa's
``calculate_derived_texenv`` restates them (and OpenGL 2.1's tables 3.22 and
3.23 define them), so that the shaders have one combiner and no second copy of
the environment equations.
"""

from __future__ import annotations

from dataclasses import InitVar, dataclass

from ..encoding import MAX_TEXTURE_UNITS
from ..errors import SceneError, keyword_errors
from .checks import (
    Color,
    Matrix4,
    Vec4,
    check_choice,
    check_color,
    check_float,
    check_int,
    check_matrix,
    check_vector,
    set_checked,
)

TEXTURE_ENV_MODES = ("modulate", "replace", "decal", "blend", "add", "combine")
"""GL_TEXTURE_ENV_MODE (section 3.8.13)."""
TEXTURE_FORMATS = ("rgb", "rgba", "luminance", "luminance_alpha", "intensity", "alpha")
"""Base internal formats (section 3.8.1, table 3.15); ``None`` takes the image's own
(gray: luminance, gray with alpha: luminance_alpha, color: rgb, with alpha: rgba)."""
TEXTURE_WRAP_MODES = ("repeat", "clamp_to_edge", "mirrored_repeat", "clamp", "clamp_to_border")
"""GL_TEXTURE_WRAP_S, _T and _R (section 3.8.7)."""
TEXTURE_FILTERS = ("linear", "nearest", "mipmap")
"""``Texture.filter``, the shorthand for both filters: min and mag GL_LINEAR, both
GL_NEAREST, or min GL_LINEAR_MIPMAP_LINEAR with mag GL_LINEAR."""
MIN_FILTERS = (
    "nearest",
    "linear",
    "nearest_mipmap_nearest",
    "linear_mipmap_nearest",
    "nearest_mipmap_linear",
    "linear_mipmap_linear",
)
"""GL_TEXTURE_MIN_FILTER (section 3.8.8)."""
CLAMP_MIN_FILTERS = tuple(f for f in MIN_FILTERS if f != "linear_mipmap_nearest")
"""The minification filters GL_CLAMP may be drawn with (Texture._check_clamp)."""
MAG_FILTERS = ("nearest", "linear")
"""GL_TEXTURE_MAG_FILTER (section 3.8.9)."""
COMBINE_RGB_FUNCS = (
    "replace",
    "modulate",
    "add",
    "add_signed",
    "interpolate",
    "subtract",
    "dot3_rgb",
    "dot3_rgba",
)
"""GL_COMBINE_RGB (table 3.24)."""
COMBINE_ALPHA_FUNCS = COMBINE_RGB_FUNCS[:6]
"""GL_COMBINE_ALPHA (table 3.25): the RGB functions but the two dot products."""
COMBINE_SOURCES = (
    "texture",
    *(f"texture{i}" for i in range(MAX_TEXTURE_UNITS)),
    "constant",
    "primary_color",
    "previous",
)
"""GL_SOURCEn_RGB and _ALPHA: the unit's own texel, unit i's (ARB_texture_env_crossbar;
a unit without a texture gives (0, 0, 0, 0), as in Mesa), the environment color,
the fragment's primary color, the previous unit's result."""
RGB_OPERANDS = ("src_color", "one_minus_src_color", "src_alpha", "one_minus_src_alpha")
"""GL_OPERANDn_RGB (table 3.26)."""
ALPHA_OPERANDS = ("src_alpha", "one_minus_src_alpha")
"""GL_OPERANDn_ALPHA (table 3.27)."""
COMBINE_SCALES = (1.0, 2.0, 4.0)
"""GL_RGB_SCALE and GL_ALPHA_SCALE."""
TEXGEN_MODES = ("none", "object_linear", "eye_linear", "sphere_map", "normal_map", "reflection_map")
"""glTexGen's GL_TEXTURE_GEN_MODE per coordinate (section 2.11.4); "none" leaves the
coordinate as given."""
TEXGEN_COORDS = ("s", "t", "r", "q")
TEXGEN_ALLOWED = {
    "s": TEXGEN_MODES,
    "t": TEXGEN_MODES,
    "r": tuple(m for m in TEXGEN_MODES if m != "sphere_map"),
    "q": TEXGEN_MODES[:3],
}
"""What each coordinate may be generated with: sphere mapping is an error for r and
q, normal and reflection mapping for q (section 2.11.4, GL_INVALID_ENUM)."""
TEXGEN_SHORTHAND = ("texgen",)
PLANE_SPACES = ("world", "eye")
"""Under which modelview an eye-linear plane is given, as for lights and clip
planes: the viewing matrix ("world") or the identity ("eye")."""
CUBE_FACES = ("+x", "-x", "+y", "-y", "+z", "-z")
"""The order of ``Texture.cube``'s six images: GL_TEXTURE_CUBE_MAP_POSITIVE_X,
NEGATIVE_X, POSITIVE_Y, NEGATIVE_Y, POSITIVE_Z, NEGATIVE_Z."""
MESH_IMAGE = "mesh"
"""``Texture.image`` for the mesh file's own material image (its base color map)."""
MESH_MAPS = {
    "base_color": "baseColorTexture",
    "emissive": "emissiveTexture",
    "occlusion": "occlusionTexture",
    "normal": "normalTexture",
    "metallic_roughness": "metallicRoughnessTexture",
}
"""The maps of a mesh's material ``image = "mesh:NAME"`` may take (glTF's texture
maps, as trimesh's PBRMaterial holds them; an OBJ's MTL has ``map_Kd``, the base
color, alone): "mesh" is "mesh:base_color"."""


def mesh_map(image: object) -> str | None:
    """The material map ``image`` names ("mesh" or "mesh:NAME"), else None."""
    if image == MESH_IMAGE:
        return "base_color"
    if isinstance(image, str) and image.startswith(MESH_IMAGE + ":"):
        name = image[len(MESH_IMAGE) + 1 :]
        return name if name in MESH_MAPS else None
    return None


MESH_IMAGE_CHOICES = (MESH_IMAGE, *(f"{MESH_IMAGE}:{m}" for m in MESH_MAPS))
MAX_LEVEL = 1000
"""GL_TEXTURE_MAX_LEVEL's initial value (table 6.16)."""

IDENTITY: Matrix4 = (
    (1.0, 0.0, 0.0, 0.0),
    (0.0, 1.0, 0.0, 0.0),
    (0.0, 0.0, 1.0, 0.0),
    (0.0, 0.0, 0.0, 1.0),
)
CLEAR: Color = (0.0, 0.0, 0.0, 0.0)

_PLANE_DEFAULTS: dict[str, Vec4] = {
    "s": (1.0, 0.0, 0.0, 0.0),
    "t": (0.0, 1.0, 0.0, 0.0),
    "r": (0.0, 0.0, 0.0, 0.0),
    "q": (0.0, 0.0, 0.0, 0.0),
}
"""glTexGen's initial GL_OBJECT_PLANE and GL_EYE_PLANE per coordinate (table 6.18)."""


@dataclass(frozen=True)
class Combine:
    """A unit's combiner in force (section 3.8.13): the RGB and alpha functions,
    three (source, operand) arguments each, and the two scales. Sources are
    COMBINE_SOURCES names with "texture" resolved to the unit's own number."""

    rgb: str
    alpha: str
    rgb_args: tuple[tuple[str, str], ...]
    alpha_args: tuple[tuple[str, str], ...]
    rgb_scale: float = 1.0
    alpha_scale: float = 1.0

    def arguments(self) -> tuple[int, int]:
        """How many arguments the RGB and the alpha function read (Mesa's
        _NumArgsRGB and _NumArgsA)."""
        return ARGUMENT_COUNTS[self.rgb], ARGUMENT_COUNTS[self.alpha]

    def sources(self) -> set[str]:
        """The sources the functions read."""
        n_rgb, n_alpha = self.arguments()
        used = [s for s, _ in self.rgb_args[:n_rgb]]
        if self.rgb != "dot3_rgba":  # (its alpha is the dot product: table 3.24)
            used += [s for s, _ in self.alpha_args[:n_alpha]]
        return set(used)


ARGUMENT_COUNTS = {
    "replace": 1,
    "modulate": 2,
    "add": 2,
    "add_signed": 2,
    "interpolate": 3,
    "subtract": 2,
    "dot3_rgb": 2,
    "dot3_rgba": 2,
}


@keyword_errors
@dataclass(frozen=True)
class Texture:
    """One texture unit (OpenGL 2.1 sections 2.11.2, 2.11.4, 3.8 and 3.8.13).

    The texture object: ``image`` is a PNG/JPEG file (a path) or ``"mesh"``, the
    mesh file's own material image; ``cube`` six image files instead (a cube map,
    :data:`CUBE_FACES` order). ``levels`` are mip levels 1, 2, ... given as image
    files (each half the size of the one before, rounded down, as glTexImage2D
    per level uploads them; the chain may end before 1x1 where ``max_level``
    says so); without them a mipmap filter generates the levels
    (glGenerateMipmap). ``format`` is the base internal format, table 3.15 (for
    an image with other channels: luminance and intensity take red, alpha takes
    alpha, as glTexImage2D converts them); ``None`` takes the image's own.
    ``wrap`` sets GL_TEXTURE_WRAP_S and _T (and _R), each of which ``wrap_s``,
    ``wrap_t`` and ``wrap_r`` override; ``border_color`` is
    GL_TEXTURE_BORDER_COLOR (kept as given, sampled clamped to [0, 1]).
    ``filter`` is the shorthand of both filters ("linear", "nearest", "mipmap":
    GL_LINEAR_MIPMAP_LINEAR and GL_LINEAR), which ``min_filter`` and
    ``mag_filter`` override. ``min_lod``, ``max_lod``, ``base_level``,
    ``max_level`` and ``lod_bias`` are GL_TEXTURE_MIN_LOD, _MAX_LOD,
    _BASE_LEVEL, _MAX_LEVEL and the bias (section 3.8.8).

    The environment: ``env`` is GL_TEXTURE_ENV_MODE, ``env_color``
    GL_TEXTURE_ENV_COLOR (kept as given; drawn clamped to [0, 1], as glTexEnv
    clamps it). With ``env = "combine"``: ``combine_rgb`` and ``combine_alpha``,
    ``source0_rgb`` .. ``source2_rgb``, ``operand0_rgb`` .. ``operand2_rgb``, the
    same for alpha, ``rgb_scale`` and ``alpha_scale``, with GL's names and
    defaults (table 6.19).

    The coordinates: ``uv_set`` is the mesh's set of texture coordinates the
    unit reads (glTexCoordPointer with glClientActiveTexture; 0 for every unit
    unless given). ``texgen_s`` .. ``texgen_q`` generate coordinates instead
    (``texgen`` sets s and t, and r too for normal and reflection mapping);
    ``object_plane_s`` .. ``_q`` and ``eye_plane_s`` .. ``_q`` are their planes,
    the eye planes given under the viewing matrix (``eye_plane_space =
    "world"``) or the identity ("eye") and carried into eye space by its
    inverse, as glTexGen does. ``matrix`` is the unit's texture matrix,
    row-major.
    """

    image: str | None = None
    cube: tuple[str, ...] | None = None
    levels: tuple[str, ...] = ()
    format: str | None = None
    env: str = "modulate"
    env_color: Color = CLEAR
    combine_rgb: str = "modulate"
    combine_alpha: str = "modulate"
    source0_rgb: str = "texture"
    source1_rgb: str = "previous"
    source2_rgb: str = "constant"
    source0_alpha: str = "texture"
    source1_alpha: str = "previous"
    source2_alpha: str = "constant"
    operand0_rgb: str = "src_color"
    operand1_rgb: str = "src_color"
    operand2_rgb: str = "src_alpha"
    operand0_alpha: str = "src_alpha"
    operand1_alpha: str = "src_alpha"
    operand2_alpha: str = "src_alpha"
    rgb_scale: float = 1.0
    alpha_scale: float = 1.0
    wrap: str = "repeat"
    wrap_s: str | None = None
    wrap_t: str | None = None
    wrap_r: str | None = None
    border_color: Color = CLEAR
    filter: str = "linear"
    min_filter: str | None = None
    mag_filter: str | None = None
    min_lod: float = -1000.0
    max_lod: float = 1000.0
    base_level: int = 0
    max_level: int = MAX_LEVEL
    lod_bias: float = 0.0
    uv_set: int = 0
    texgen_s: str = "none"
    texgen_t: str = "none"
    texgen_r: str = "none"
    texgen_q: str = "none"
    object_plane_s: Vec4 = _PLANE_DEFAULTS["s"]
    object_plane_t: Vec4 = _PLANE_DEFAULTS["t"]
    object_plane_r: Vec4 = _PLANE_DEFAULTS["r"]
    object_plane_q: Vec4 = _PLANE_DEFAULTS["q"]
    eye_plane_s: Vec4 = _PLANE_DEFAULTS["s"]
    eye_plane_t: Vec4 = _PLANE_DEFAULTS["t"]
    eye_plane_r: Vec4 = _PLANE_DEFAULTS["r"]
    eye_plane_q: Vec4 = _PLANE_DEFAULTS["q"]
    eye_plane_space: str = "world"
    matrix: Matrix4 = IDENTITY
    texgen: InitVar[str | None] = None

    def __post_init__(self, texgen: str | None = None) -> None:
        self._check_images()
        if self.format is not None:
            check_choice("format", self.format, TEXTURE_FORMATS)
        check_choice("env", self.env, TEXTURE_ENV_MODES)
        # kept as given, like the fog and clear colors: whoever draws it clamps it to
        # [0, 1] as glTexEnv does when GL_TEXTURE_ENV_COLOR is specified (3.8.13)
        set_checked(self, "env_color", check_color("env_color", self.env_color))
        check_choice("combine_rgb", self.combine_rgb, COMBINE_RGB_FUNCS)
        check_choice("combine_alpha", self.combine_alpha, COMBINE_ALPHA_FUNCS)
        for i in range(3):
            for half, operands in (("rgb", RGB_OPERANDS), ("alpha", ALPHA_OPERANDS)):
                check_choice(
                    f"source{i}_{half}", getattr(self, f"source{i}_{half}"), COMBINE_SOURCES
                )
                check_choice(f"operand{i}_{half}", getattr(self, f"operand{i}_{half}"), operands)
        for name in ("rgb_scale", "alpha_scale"):
            v = check_float(name, getattr(self, name))
            if v not in COMBINE_SCALES:
                raise SceneError(
                    name, "1, 2 or 4 (GL_RGB_SCALE / GL_ALPHA_SCALE)", getattr(self, name)
                )
            set_checked(self, name, v)
        check_choice("wrap", self.wrap, TEXTURE_WRAP_MODES)
        for name in ("wrap_s", "wrap_t", "wrap_r", "min_filter", "mag_filter"):
            if getattr(self, name) is not None:
                allowed = {"min_filter": MIN_FILTERS, "mag_filter": MAG_FILTERS}.get(
                    name, TEXTURE_WRAP_MODES
                )
                check_choice(name, getattr(self, name), allowed)
        set_checked(self, "border_color", check_color("border_color", self.border_color))
        check_choice("filter", self.filter, TEXTURE_FILTERS)
        self._check_clamp()
        for name in ("min_lod", "max_lod", "lod_bias"):
            set_checked(self, name, check_float(name, getattr(self, name)))
        set_checked(self, "base_level", check_int("base_level", self.base_level, 0, MAX_LEVEL))
        set_checked(self, "max_level", check_int("max_level", self.max_level, 0, MAX_LEVEL))
        set_checked(self, "uv_set", check_int("uv_set", self.uv_set, 0, MAX_TEXTURE_UNITS - 1))
        self._check_texgen(texgen)
        set_checked(self, "matrix", check_matrix("matrix", self.matrix))

    def _check_images(self) -> None:
        if self.cube is not None:
            faces = self.cube
            if isinstance(faces, str) or not isinstance(faces, (list, tuple)) or len(faces) != 6:
                raise SceneError("cube", "a list of 6 image files (+x, -x, +y, -y, +z, -z)", faces)
            for i, face in enumerate(faces):
                if not isinstance(face, str) or not face or face == MESH_IMAGE:
                    raise SceneError(f"cube[{i}]", "an image file (a path)", face)
            set_checked(self, "cube", tuple(faces))
            if self.image is not None:
                raise SceneError(
                    "image", "either `image` or `cube`", self.image, detail="both given"
                )
            if self.levels:
                raise SceneError(
                    "levels",
                    "no explicit levels for a cube map (a mipmap filter generates them)",
                    list(self.levels),
                )
            return
        if not isinstance(self.image, str) or not self.image:
            raise SceneError(
                "image", f'an image file (a path), "{MESH_IMAGE}", or `cube` instead', self.image
            )
        if self.image.startswith(MESH_IMAGE + ":") and mesh_map(self.image) is None:
            raise SceneError(
                "image",
                "one of " + ", ".join(f'"{c}"' for c in MESH_IMAGE_CHOICES) + " for a map of "
                "the mesh's material",
                self.image,
            )
        levels = self.levels
        if isinstance(levels, str) or not isinstance(levels, (list, tuple)):
            raise SceneError("levels", "a list of image files (mip levels 1, 2, ...)", levels)
        for i, level in enumerate(levels):
            if not isinstance(level, str) or not level or level == MESH_IMAGE:
                raise SceneError(f"levels[{i}]", "an image file (a path)", level)
        if levels and self.from_mesh:
            raise SceneError(
                "levels", f'no explicit levels for image = "{MESH_IMAGE}"', list(levels)
            )
        set_checked(self, "levels", tuple(levels))

    def _check_clamp(self) -> None:
        """Refuse GL_CLAMP where the renderer cannot draw it as Mesa does
        (verify/departures.py, CLAMP_REFUSED): a core profile has no GL_CLAMP, which
        the renderer draws as GL_CLAMP_TO_BORDER with the coordinate clamped to
        [0, 1] for a linear filter and as GL_CLAMP_TO_EDGE for a nearest one, one
        choice for the whole object; GL_CLAMP itself filters each fragment as its
        own filter says. So the filter within a level must be the same for
        minification and magnification, and not GL_LINEAR_MIPMAP_NEAREST (whose
        level switches the explicit derivatives move: measured up to 48 LSB)."""
        wraps = [w for w in (self.wrap_s, self.wrap_t, self.wrap_r) if w is not None]
        if "clamp" not in (*wraps, self.wrap):
            return
        axes = [
            name
            for name in ("wrap_s", "wrap_t", "wrap_r")
            if (getattr(self, name) or self.wrap) == "clamp"
        ]
        if self.cube is None and axes == ["wrap_r"]:
            return  # (a 2D texture never reads r)
        min_filter, mag_filter = self.filters
        within = "nearest" if min_filter.startswith("nearest") else "linear"
        key = "wrap" if self.wrap == "clamp" else axes[0]
        allowed = [f for f in CLAMP_MIN_FILTERS if f.startswith(mag_filter)]
        if within != mag_filter:
            raise SceneError(
                key,
                "a minification filter that filters within a level as the magnification "
                f"filter does ({mag_filter}: {', '.join(allowed)}) "
                'for "clamp", or another wrap mode: GL_CLAMP under mixed filters is '
                "drawn per fragment by Mesa and cannot be reproduced in a core profile",
                "clamp",
                detail=f"min_filter {min_filter}, mag_filter {mag_filter}",
            )
        if min_filter == "linear_mipmap_nearest":
            raise SceneError(
                key,
                'a minification filter other than linear_mipmap_nearest for "clamp" '
                "(its level choice under the clamped coordinates' derivatives differs "
                "from Mesa's), or another wrap mode",
                "clamp",
                detail=f"min_filter {min_filter}",
            )

    def _check_texgen(self, texgen: str | None) -> None:
        if texgen is not None:
            mode = check_choice("texgen", texgen, TEXGEN_MODES)
            coords = ("s", "t", "r") if mode in ("normal_map", "reflection_map") else ("s", "t")
            for c in coords:
                given = getattr(self, f"texgen_{c}")
                if given not in ("none", mode):
                    raise SceneError(
                        f"texgen_{c}",
                        f'"{mode}" as `texgen` sets it, or no `texgen`',
                        given,
                        detail="both given",
                    )
                set_checked(self, f"texgen_{c}", mode)
        for c in TEXGEN_COORDS:
            check_choice(f"texgen_{c}", getattr(self, f"texgen_{c}"), TEXGEN_ALLOWED[c])
            for kind in ("object", "eye"):
                name = f"{kind}_plane_{c}"
                set_checked(self, name, check_vector(name, getattr(self, name), 4))
        check_choice("eye_plane_space", self.eye_plane_space, PLANE_SPACES)

    def __repr__(self) -> str:
        """The fields that differ from GL's defaults alone."""
        from dataclasses import fields

        shown = [
            f"{f.name}={getattr(self, f.name)!r}"
            for f in fields(self)
            if f.name == "image" or getattr(self, f.name) != f.default
        ]
        return f"Texture({', '.join(shown)})"

    # -- what is in force ----------------------------------------------------

    @property
    def from_mesh(self) -> bool:
        """Whether the image is a map of the mesh's own material (``image = "mesh"``
        or ``"mesh:NAME"``, :data:`MESH_MAPS`)."""
        return mesh_map(self.image) is not None

    @property
    def target(self) -> str:
        """ "2d" (GL_TEXTURE_2D) or "cube" (GL_TEXTURE_CUBE_MAP)."""
        return "cube" if self.cube is not None else "2d"

    @property
    def wraps(self) -> tuple[str, str, str]:
        """GL_TEXTURE_WRAP_S, _T and _R in force."""
        return (
            self.wrap_s or self.wrap,
            self.wrap_t or self.wrap,
            self.wrap_r or self.wrap,
        )

    @property
    def filters(self) -> tuple[str, str]:
        """GL_TEXTURE_MIN_FILTER and GL_TEXTURE_MAG_FILTER in force."""
        shorthand = {
            "linear": ("linear", "linear"),
            "nearest": ("nearest", "nearest"),
            "mipmap": ("linear_mipmap_linear", "linear"),
        }[self.filter]
        return (self.min_filter or shorthand[0], self.mag_filter or shorthand[1])

    @property
    def linear_filtering(self) -> bool:
        """Whether a filter in force reads more than one texel of a level (the
        minification filter within a level, or the magnification filter, linear):
        the choice the renderer's drawing of GL_CLAMP turns on."""
        min_filter, mag_filter = self.filters
        return not min_filter.startswith("nearest") or mag_filter == "linear"

    @property
    def mipmapped(self) -> bool:
        """Whether the minification filter reads mip levels."""
        return "mipmap" in self.filters[0]

    @property
    def texgens(self) -> tuple[str, str, str, str]:
        """The texgen mode of s, t, r and q."""
        return (self.texgen_s, self.texgen_t, self.texgen_r, self.texgen_q)

    @property
    def object_planes(self) -> tuple[Vec4, Vec4, Vec4, Vec4]:
        """GL_OBJECT_PLANE of s, t, r and q."""
        return (self.object_plane_s, self.object_plane_t, self.object_plane_r, self.object_plane_q)

    @property
    def eye_planes(self) -> tuple[Vec4, Vec4, Vec4, Vec4]:
        """GL_EYE_PLANE of s, t, r and q, as given (in ``eye_plane_space``)."""
        return (self.eye_plane_s, self.eye_plane_t, self.eye_plane_r, self.eye_plane_q)

    @property
    def reads_coordinates(self) -> bool:
        """Whether some coordinate comes from the mesh (s or t not generated: r and q
        not generated are 0 and 1, GL's current texture coordinate)."""
        return self.texgen_s == "none" or self.texgen_t == "none"

    @property
    def has_matrix(self) -> bool:
        """Whether the texture matrix is other than the identity."""
        return self.matrix != IDENTITY

    def images(self) -> tuple[str, ...]:
        """The image files the unit reads (the cube's faces, or the image and its
        levels; none for "mesh")."""
        if self.cube is not None:
            return self.cube
        if self.from_mesh:
            return ()
        assert self.image is not None
        return (self.image, *self.levels)


def derived_combine(tex: Texture, unit: int, base_format: str) -> Combine:
    """The combiner in force for ``tex`` on texture unit ``unit`` whose texture
    has the base internal format ``base_format`` (section 3.8.13).

    GL_COMBINE is taken as given. The classic modes are restated as combiners per
    format, as OpenGL 2.1's tables 3.22 and 3.23 define them and as Mesa restates
    them (``calculate_derived_texenv``): an alpha texture leaves the color as it
    was, luminance and RGB textures leave the alpha; GL_DECAL with a format other
    than RGB and RGBA (undefined in the specification) keeps the previous color,
    as Mesa does."""
    own = f"texture{unit}"

    def resolve(source: str) -> str:
        return own if source == "texture" else source

    if tex.env == "combine":
        return Combine(
            tex.combine_rgb,
            tex.combine_alpha,
            tuple(
                (resolve(getattr(tex, f"source{i}_rgb")), getattr(tex, f"operand{i}_rgb"))
                for i in range(3)
            ),
            tuple(
                (resolve(getattr(tex, f"source{i}_alpha")), getattr(tex, f"operand{i}_alpha"))
                for i in range(3)
            ),
            tex.rgb_scale,
            tex.alpha_scale,
        )
    src_rgb = [own, "previous", "constant"]
    src_a = [own, "previous", "constant"]
    op_rgb = ["src_color", "src_color", "src_alpha"]
    op_a = ["src_alpha", "src_alpha", "src_alpha"]
    fmt = base_format
    if fmt == "alpha":
        src_rgb[0] = "previous"
    elif fmt in ("luminance", "rgb"):
        src_a[0] = "previous"
    mode = tex.env
    if mode in ("replace", "modulate"):
        mode_rgb = "replace" if fmt == "alpha" else mode
        mode_a = mode
    elif mode == "decal":
        mode_rgb, mode_a = "interpolate", "replace"
        src_a[0] = "previous"
        if fmt in ("alpha", "luminance", "luminance_alpha", "intensity"):
            src_rgb[0] = "previous"
        elif fmt == "rgb":
            mode_rgb = "replace"
        else:  # rgba
            src_rgb[2] = own
    elif mode == "blend":
        mode_rgb, mode_a = "interpolate", "modulate"
        if fmt == "alpha":
            mode_rgb = "replace"
        else:
            if fmt == "intensity":
                mode_a = "interpolate"
                src_a[0] = "constant"
                op_a[2] = "src_alpha"
            src_rgb[2] = own
            src_a[2] = own
            src_rgb[0] = "constant"
            op_rgb[2] = "src_color"
    else:  # add
        mode_rgb = "replace" if fmt == "alpha" else "add"
        mode_a = "add" if fmt == "intensity" else "modulate"
    if src_rgb[0] == "previous":
        mode_rgb = "replace"
    if src_a[0] == "previous":
        mode_a = "replace"
    return Combine(
        mode_rgb,
        mode_a,
        tuple(zip(src_rgb, op_rgb)),
        tuple(zip(src_a, op_a)),
    )
