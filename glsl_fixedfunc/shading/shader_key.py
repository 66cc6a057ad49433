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

from dataclasses import dataclass

from .. import encoding
from ..encoding import (
    COLOR_MATERIAL_BITS,
    COMPARE_IDS,
    FEATURE_BITS,
    FOG_IDS,
    MAX_CLIP_PLANES,
    NORMALIZE_IDS,
    SHADING_IDS,
    TEXENV_IDS,
)
from ..model.scene import Object, Scene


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
    texture_env: str = "none"  # "none" (no texture) or the GL_TEXTURE_ENV_MODE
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
            texture_env="modulate" if texture else "none",
            alpha_func="never" if alpha_test else "always",
            clip_planes=tuple(range(MAX_CLIP_PLANES)) if clip_planes else (),
        )

    @classmethod
    def for_object(cls, scene: Scene, obj: Object, vertex_colors: bool = False) -> ShaderKey:
        """The key of ``obj`` in ``scene``; ``vertex_colors``: its vertex arrays
        carry a color per vertex (the geometry decides, see geometry.build_mesh).
        Whether a draw rasterizes points (``points``) is the geometry's and the
        polygon mode's: the plan sets it (render/plan.py)."""
        shading = obj.shading_mode(scene.shading)
        fog = scene.fog.mode if scene.fog is not None else "none"
        env = obj.texture.env if obj.texture is not None else "none"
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
                    texture_env=env,
                    alpha_func=alpha,
                    clip_planes=clip,
                )
            # unlit: the color is constant, so every shading mode is the same program
            return cls(
                shading="gouraud",
                lighting=False,
                fog=fog,
                texture_env=env,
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
            texture_env=env,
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
        if self.texture_env != "none":
            lines.append("#define TEXTURE 1")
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
                "#define TEXENV_MODE u_texenv_mode",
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
            f"#define TEXENV_MODE {TEXENV_IDS[self.texture_env]}",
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
            "u_texenv_mode": TEXENV_IDS[self.texture_env],
            "u_alpha_func": COMPARE_IDS[self.alpha_func],
            "u_color_material": sum(
                bit
                for name, bit in COLOR_MATERIAL_BITS.items()
                if name in COLOR_MATERIAL_TRACKS[self.color_material]
            ),
        }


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
