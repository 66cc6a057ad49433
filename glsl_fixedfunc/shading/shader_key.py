"""The state key that picks a shader variant.

Modelled on Mesa's fixed-function state key: it holds only what changes the
shape of the program (which lights exist and of what kind, which features are
on), never a value. glColorMaterial is in it only where the current color
varies per vertex (a mesh with vertex colors, as glColorPointer gives them):
then the tracked material property is a vertex attribute, and which property
it is changes the program. With one color per object the materials in force
are formed on the CPU and the mode is not in the key. Two scenes
that differ only in colors, positions, exponents or matrices map to the same
key and so share one compiled program. One boolean per light does depend on
values, as Mesa's "shininess is zero" does: whether it has a specular term at
all (black light or material specular leaves the half vector and the power out).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .. import encoding
from ..encoding import (
    COLOR_MATERIAL_BITS,
    COMBINE_IDS,
    COMPARE_IDS,
    FEATURE_BITS,
    FOG_IDS,
    MAX_CLIP_PLANES,
    NORMALIZE_IDS,
    OPERAND_IDS,
    SHADING_IDS,
    SOURCE_IDS,
)
from ..model.scene import Object, Scene
from ..model.texturing import Combine, Texture, derived_combine


@dataclass(frozen=True)
class LightShape:
    """What a light needs compiled in: its index, whether it is positional
    (w != 0), a spotlight (cutoff != 180), distance-attenuated (positional with
    factors other than (1, 0, 0)) and whether it has a specular term at all (a
    black light specular color, or a black material specular on both faces,
    leaves out the half vector and the power)."""

    index: int
    positional: bool
    spot: bool
    attenuated: bool
    specular: bool = True


@dataclass(frozen=True)
class TextureUnitShape:
    """What one texture unit needs compiled in (OpenGL 2.1 sections 2.11.4 and
    3.8): its index, the target ("2d" or "cube"), the texture coordinate set
    it reads (-1: none, s and t are generated), each coordinate's texgen mode,
    whether its texture matrix is other than the identity, whether the
    coordinates are projective (q may differ from 1: a texture matrix or q
    generated, so the lookup divides by q as Mesa's does), which coordinates
    GL_CLAMP clamps to [0, 1] before a linear filter reads them (s, t, r), whether
    it has a level-of-detail bias, and its combiner in force
    (:func:`~glsl_fixedfunc.model.texturing.derived_combine`: the classic modes
    restated per base format, as Mesa's state key holds them)."""

    index: int
    target: str
    uv_set: int
    texgen: tuple[str, str, str, str]
    matrix: bool
    projective: bool
    clamp: tuple[bool, bool, bool]
    lod_bias: bool
    combine: Combine

    @classmethod
    def of(cls, unit: int, tex: Texture, base_format: str) -> TextureUnitShape:
        gen = tex.texgens
        linear = tex.linear_filtering
        return cls(
            index=unit,
            target=tex.target,
            uv_set=tex.uv_set if tex.reads_coordinates else -1,
            texgen=gen,
            matrix=tex.has_matrix,
            projective=tex.has_matrix or gen[3] != "none",
            clamp=tuple(w == "clamp" and linear for w in tex.wraps),  # type: ignore[arg-type]
            lod_bias=tex.lod_bias != 0.0,
            combine=derived_combine(tex, unit, base_format),
        )

    def uv_name(self) -> str:
        """The vertex attribute of its coordinate set (shaders.ATTRIBUTES)."""
        return "in_uv" if self.uv_set <= 0 else f"in_uv{self.uv_set}"


UBER_TEXTURE_UNIT = TextureUnitShape(
    index=0,
    target="2d",
    uv_set=0,
    texgen=("none", "none", "none", "none"),
    matrix=False,
    projective=False,
    clamp=(False, False, False),
    lod_bias=False,
    combine=derived_combine(Texture("-"), 0, "rgba"),
)
"""The one texture unit of the uber-shader: unit 0, 2D, coordinate set 0, nothing
generated or transformed; its combiner is a switch (``u_combine_*``)."""


def texture_units(
    obj: Object, formats: dict[int, str] | None = None
) -> tuple[TextureUnitShape, ...]:
    """The shapes of ``obj``'s texture units; ``formats``: each unit's base
    internal format, where its image is loaded (else the unit's ``format`` key,
    else "rgba": the classic modes read an RGB image as RGBA of alpha 1)."""
    formats = formats or {}
    return tuple(
        TextureUnitShape.of(i, t, formats.get(i) or t.format or "rgba") for i, t in obj.units()
    )


@dataclass(frozen=True)
class ShaderKey:
    shading: str  # "flat" | "gouraud" | "phong"
    lighting: bool = True
    lights: tuple[LightShape, ...] = ()
    two_side: bool = False
    local_viewer: bool = False
    separate_specular: bool = False
    normalize: str = "none"
    fog: str = "none"  # "none" | "linear" | "exp" | "exp2"
    vertex_color: bool = False  # the current color is a vertex attribute
    color_material: str = "none"  # the property it tracks (only with vertex_color)
    textures: tuple[TextureUnitShape, ...] = ()  # the texture units with a texture
    points: bool = False  # rasterizes points: GL_POINTS, or polygons in point mode
    edge_flags: bool = False  # draws polygons' edges or vertices where their edge flag is on
    alpha_func: str = "always"  # glAlphaFunc where GL_ALPHA_TEST is on; "always": no test
    uber: bool = False  # every feature a runtime branch (the benchmark's baseline)
    clip_planes: tuple[int, ...] = ()  # the user clip planes enabled (section 2.12)
    instance: bool = False  # a second fragment output: the object's index (output.instance)
    normal: bool = False  # a fragment output: the unit normal lit with (output.normal)

    @classmethod
    def uber_key(
        cls,
        shading: str,
        vertex_color: bool = False,
        texture: bool = False,
        alpha_test: bool = False,
        clip_planes: bool = False,
    ) -> ShaderKey:
        """The one program per shading mode with every feature as a runtime branch
        (and per vertex input: a color per vertex, texture coordinates; the texture
        environment is a switch uniform). ``alpha_test``: the program may discard
        fragments (which costs the early depth test of programs that never do),
        with the function a switch uniform (``u_alpha_func``); "never" stands for
        any function here, as "modulate" stands for any texture environment.
        ``clip_planes``: the program writes the distance to every user clip plane
        (which ones clip is GL state, glEnable(GL_CLIP_DISTANCEi), as for
        fixed-function GL_CLIP_PLANEi)."""
        return cls(
            shading=shading,
            lighting=True,
            uber=True,
            vertex_color=vertex_color,
            textures=(UBER_TEXTURE_UNIT,) if texture else (),
            alpha_func="never" if alpha_test else "always",
            clip_planes=tuple(range(MAX_CLIP_PLANES)) if clip_planes else (),
        )

    @classmethod
    def for_object(
        cls,
        scene: Scene,
        obj: Object,
        vertex_colors: bool = False,
        formats: dict[int, str] | None = None,
    ) -> ShaderKey:
        """The key of ``obj`` in ``scene``; ``vertex_colors``: its vertex arrays
        carry a color per vertex (the geometry decides, see geometry.build_mesh);
        ``formats``: the base internal format of each texture unit's image.
        Whether a draw rasterizes points (``points``) is the geometry's and the
        polygon mode's: the plan sets it (render/plan.py)."""
        shading = obj.shading_mode(scene.shading)
        fog = scene.fog.mode if scene.fog is not None else "none"
        env = texture_units(obj, formats)
        alpha = obj.alpha_func if obj.alpha_test else "always"  # section 4.1.4
        clip = scene.object_clip_planes(obj)  # section 2.12
        if not obj.lighting:
            if vertex_colors:
                # unlit vertex colors: flat takes the provoking vertex's, else interpolated
                mode = "flat" if shading == "flat" else "gouraud"
                return cls(
                    shading=mode,
                    lighting=False,
                    fog=fog,
                    vertex_color=True,
                    textures=env,
                    alpha_func=alpha,
                    clip_planes=clip,
                )
            # unlit: the color is constant, so every shading mode is the same program
            return cls(
                shading="gouraud",
                lighting=False,
                fog=fog,
                textures=env,
                alpha_func=alpha,
                clip_planes=clip,
            )
        model = scene.light_model
        faces = (obj.material, obj.back) if model.two_side else (obj.material,)
        tracked = obj.color_material if vertex_colors else "none"
        material_specular = tracked == "specular" or any(
            any(c != 0.0 for c in obj.in_force(m).specular[:3]) for m in faces
        )
        lights = tuple(
            LightShape(
                i,
                positional=not scene.lights[i].directional,
                spot=scene.lights[i].spot,
                attenuated=scene.lights[i].attenuated,
                specular=material_specular and any(c != 0.0 for c in scene.lights[i].specular[:3]),
            )
            for i in scene.object_lights(obj)
        )
        return cls(
            shading=shading,
            lighting=True,
            lights=lights,
            two_side=model.two_side,
            local_viewer=model.local_viewer,
            separate_specular=model.separate_specular,
            normalize=obj.normalize,
            fog=fog,
            vertex_color=vertex_colors,
            color_material=tracked,
            textures=env,
            alpha_func=alpha,
            clip_planes=clip,
        )

    def defines(self) -> str:
        """The #define lines that select this variant in shaders/*.glsl.

        One switch style: every feature is a constant the compiler folds (true,
        false, a mode id) in a specialized program, and an expression over the
        switch uniforms in the uber-shader; the shaders test it with plain
        ``if``. Only what changes a stage's interface is a preprocessor switch:
        the shading mode (what each stage computes, how the varyings are
        interpolated), a color per vertex (an extra vertex input) and a texture
        (texture coordinates in, a sampler), and the extra fragment outputs: the
        object's index (output.instance) and the normal (output.normal)."""
        lines = [
            encoding.glsl_defines().rstrip("\n"),
            f"#define SHADING {SHADING_IDS[self.shading]}",
            f"#define DRAW_POINTS {_b(self.points)}",
        ]
        if self.vertex_color:
            lines.append("#define VERTEX_COLOR 1")
        if self.textures:
            lines.append("#define TEXTURE 1")
            lines += self._texture_defines()
        if self.edge_flags:
            lines.append("#define EDGE_FLAGS 1")
        if self.instance:
            lines.append("#define INSTANCE_OUTPUT 1")
        if self.normal:
            # after the color and the index, where there is one
            lines.append(f"#define NORMAL_OUTPUT {1 + self.instance}")
        if self.instance or self.normal:
            lines.append("#define EXTRA_OUTPUTS 1")
        # one X(i) per enabled user clip plane, in the uber-shader too (GL state says
        # which distances clip): nothing at all where none is enabled
        planes = " ".join(f"X({i})" for i in self.clip_planes)
        lines.append(f"#define FOR_EACH_CLIP_PLANE(X) {planes}")
        if self.uber:
            # every switch reads a uniform (blocks.glsl)
            lines += [
                f"#define CM_{name.upper()} ((u_color_material & CM_BIT_{name.upper()}) != 0)"
                for name in COLOR_MATERIAL_BITS
            ]
            lines += [
                "#define UBER 1",
                "#define LIGHTING_ON ((u_features & FEATURE_LIGHTING) != 0)",
                "#define HAS_LOCAL_VIEWER ((u_features & FEATURE_LOCAL_VIEWER) != 0)",
                "#define HAS_SEPARATE_SPECULAR ((u_features & FEATURE_SEPARATE_SPECULAR) != 0)",
                "#define HAS_TWO_SIDE ((u_features & FEATURE_TWO_SIDE) != 0)",
                "#define NORMALIZE_MODE u_normalize",
                "#define FOG_MODE u_fog_mode",
                "#define ALPHA_FUNC "
                + ("COMPARE_ALWAYS" if self.alpha_func == "always" else "u_alpha_func"),
                "#define FOR_EACH_LIGHT(X) for (int li = 0; li < MAX_LIGHTS; ++li) { "
                "if ((u_light_mask & (1 << li)) != 0) { X(li, "
                "LIGHT_POSITIONAL(u_light[li]), LIGHT_SPOT(u_light[li]), "
                "LIGHT_ATTENUATED(u_light[li]), true) } }",
            ]
            return "\n".join(lines) + "\n"
        tracked = COLOR_MATERIAL_TRACKS[self.color_material]
        lines += [
            f"#define CM_{name.upper()} {_b(name in tracked)}" for name in COLOR_MATERIAL_BITS
        ]
        lines += [
            f"#define NORMALIZE_MODE {NORMALIZE_IDS[self.normalize]}",
            f"#define FOG_MODE {FOG_IDS[self.fog]}",
            f"#define ALPHA_FUNC {COMPARE_IDS[self.alpha_func]}",
            f"#define LIGHTING_ON {_b(self.lighting)}",
            f"#define HAS_LOCAL_VIEWER {_b(self.local_viewer)}",
            f"#define HAS_SEPARATE_SPECULAR {_b(self.separate_specular)}",
            f"#define HAS_TWO_SIDE {_b(self.two_side)}",
        ]
        calls = " ".join(
            f"X({s.index}, {_b(s.positional)}, {_b(s.spot)}, {_b(s.attenuated)}, {_b(s.specular)})"
            for s in self.lights
        )
        lines.append(f"#define FOR_EACH_LIGHT(X) {calls}")
        return "\n".join(lines) + "\n"

    def uber_uniforms(self) -> dict[str, int]:
        """The uber-shader's switch values that reproduce this specialized key."""
        features = 0
        for name, bit in FEATURE_BITS.items():
            if getattr(self, name):
                features |= bit
        mask = 0
        for shape in self.lights:
            mask |= 1 << shape.index
        return {
            "u_features": features,
            "u_light_mask": mask,
            "u_normalize": NORMALIZE_IDS[self.normalize],
            "u_fog_mode": FOG_IDS[self.fog],
            **self._uber_texture_uniforms(),
            "u_alpha_func": COMPARE_IDS[self.alpha_func],
            "u_color_material": sum(
                bit
                for name, bit in COLOR_MATERIAL_BITS.items()
                if name in COLOR_MATERIAL_TRACKS[self.color_material]
            ),
        }

    def _texture_defines(self) -> list[str]:
        """The X-macros of the texture units (section 3.8): one X(...) per unit with
        a texture, in unit order, with the names and constants of that unit.

        - FOR_EACH_UV_SET(X): X(attribute, location) per texture coordinate set read;
        - FOR_EACH_TEXTURE_UNIT(X): X(unit, sampler, sampler type, varying);
        - FOR_EACH_TEXCOORD(X): X(unit, varying, coordinates in, texgen s, t, r, q
          mode ids, has a texture matrix), for the vertex stage;
        - FOR_EACH_TEXTURE_SAMPLE(X): X(unit, sampler, varying, projective,
          clamped bvec3, has a bias), for the fragment stage;
        - FOR_EACH_TEXTURE_ENV(X): X(unit, RGB function, ivec3 sources, ivec3
          operands, alpha function, ivec3 sources, ivec3 operands, vec2 scales),
          the combiner in force; in the uber-shader, the switch uniforms of unit 0.
        """
        sets = sorted({u.uv_set for u in self.textures if u.uv_set >= 0})
        uv_sets = " ".join(f"X({_uv(k)}, {_uv(k).upper()}_LOCATION)" for k in sets)
        units, coords, samples, envs = [], [], [], []
        for u in self.textures:
            i = u.index
            sampler, varying = f"u_texture{i}", f"v_texcoord{i}"
            kind = "samplerCube" if u.target == "cube" else "sampler2D"
            units.append(f"X({i}, {sampler}, {kind}, {varying})")
            uv = _uv(u.uv_set) if u.uv_set >= 0 else "vec2(0.0)"
            gens = ", ".join(f"TEXGEN_{g.upper()}" for g in u.texgen)
            coords.append(f"X({i}, {varying}, {uv}, {gens}, {_b(u.matrix)})")
            clamp = ", ".join(_b(c) for c in u.clamp)
            samples.append(
                f"X({i}, {sampler}, {varying}, {_b(u.projective)}, bvec3({clamp}), "
                f"{_b(u.lod_bias)})"
            )
            c = u.combine
            if self.uber:
                envs.append(
                    "X(0, u_combine_func.x, u_combine_rgb_source, u_combine_rgb_operand, "
                    "u_combine_func.y, u_combine_alpha_source, u_combine_alpha_operand, "
                    "u_combine_scale)"
                )
                continue
            envs.append(
                f"X({i}, COMBINE_{c.rgb.upper()}, {_ivec3(c.rgb_args, 0)}, "
                f"{_ivec3(c.rgb_args, 1)}, COMBINE_{c.alpha.upper()}, "
                f"{_ivec3(c.alpha_args, 0)}, {_ivec3(c.alpha_args, 1)}, "
                f"vec2({c.rgb_scale!r}, {c.alpha_scale!r}))"
            )
        return [
            f"#define FOR_EACH_UV_SET(X) {uv_sets}",
            f"#define FOR_EACH_TEXTURE_UNIT(X) {' '.join(units)}",
            f"#define FOR_EACH_TEXCOORD(X) {' '.join(coords)}",
            f"#define FOR_EACH_TEXTURE_SAMPLE(X) {' '.join(samples)}",
            f"#define FOR_EACH_TEXTURE_ENV(X) {' '.join(envs)}",
        ]

    def _uber_texture_uniforms(self) -> dict[str, object]:
        """The uber-shader's combiner switches: unit 0's combiner in force."""
        if not self.textures:
            return {}
        c = self.textures[0].combine
        return {
            "u_combine_func": (COMBINE_IDS[c.rgb], COMBINE_IDS[c.alpha]),
            "u_combine_rgb_source": tuple(SOURCE_IDS[s] for s, _ in c.rgb_args),
            "u_combine_rgb_operand": tuple(OPERAND_IDS[o] for _, o in c.rgb_args),
            "u_combine_alpha_source": tuple(SOURCE_IDS[s] for s, _ in c.alpha_args),
            "u_combine_alpha_operand": tuple(OPERAND_IDS[o] for _, o in c.alpha_args),
            "u_combine_scale": (c.rgb_scale, c.alpha_scale),
        }

    @property
    def uber_textures(self) -> bool:
        """Whether the uber-shader can draw these texture units: unit 0 alone, a 2D
        texture read with coordinate set 0, no texgen, matrix, GL_CLAMP or bias."""
        if len(self.textures) != 1:
            return False
        unit = self.textures[0]
        return replace(unit, combine=UBER_TEXTURE_UNIT.combine) == UBER_TEXTURE_UNIT


def _uv(k: int) -> str:
    return "in_uv" if k == 0 else f"in_uv{k}"


def _ivec3(args: tuple[tuple[str, str], ...], part: int) -> str:
    ids = SOURCE_IDS if part == 0 else OPERAND_IDS
    return "ivec3(" + ", ".join(str(ids[a[part]]) for a in args) + ")"


COLOR_MATERIAL_TRACKS: dict[str, tuple[str, ...]] = {
    "none": (),
    "ambient_and_diffuse": ("ambient", "diffuse"),
    "ambient": ("ambient",),
    "diffuse": ("diffuse",),
    "specular": ("specular",),
    "emission": ("emission",),
}
"""The material properties each glColorMaterial mode makes track the current color
(OpenGL 2.1 section 2.14.3)."""


def _b(v: bool) -> str:
    return "true" if v else "false"
