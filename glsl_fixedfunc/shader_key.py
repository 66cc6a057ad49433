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

from .scene import Object, Scene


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
    uber: bool = False  # every feature a runtime branch (the benchmark's baseline)

    @classmethod
    def uber_key(cls, shading: str, vertex_color: bool = False) -> ShaderKey:
        """The one program per shading mode with every feature as a runtime branch
        (and per vertex-color input, which changes the vertex inputs)."""
        return cls(shading=shading, lighting=True, uber=True, vertex_color=vertex_color)

    @classmethod
    def for_object(cls, scene: Scene, obj: Object, vertex_colors: bool = False) -> ShaderKey:
        """The key of ``obj`` in ``scene``; ``vertex_colors``: its vertex arrays
        carry a color per vertex (the geometry decides, see geometry.build_mesh)."""
        shading = obj.shading_mode(scene.shading)
        fog = scene.fog.mode if scene.fog is not None else "none"
        if not obj.lighting:
            if vertex_colors:
                # unlit vertex colors: flat takes the provoking vertex's, else interpolated
                mode = "flat" if shading == "flat" else "gouraud"
                return cls(shading=mode, lighting=False, fog=fog, vertex_color=True)
            # unlit: the color is constant, so every shading mode is the same program
            return cls(shading="gouraud", lighting=False, fog=fog)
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
        )

    def defines(self) -> str:
        """The #define lines that select this variant in shaders/*.glsl."""
        lines = [
            "#define SHADING_FLAT 0",
            "#define SHADING_GOURAUD 1",
            "#define SHADING_PHONG 2",
            f"#define SHADING {SHADING_IDS[self.shading]}",
            "#define NORMALIZE_NONE 0",
            "#define NORMALIZE_NORMALIZE 1",
            "#define NORMALIZE_RESCALE 2",
            "#define NORMALIZE_RUNTIME 3",
            "#define FOG_NONE 0",
            "#define FOG_LINEAR 1",
            "#define FOG_EXP 2",
            "#define FOG_EXP2 3",
            "#define FOG_RUNTIME 4",
        ]
        if self.vertex_color:
            lines.append("#define VERTEX_COLOR 1")
        if self.uber:
            lines += [
                f"#define CM_{name.upper()} ((u_color_material & {1 << i}) != 0)"
                for i, name in enumerate(_TRACKABLE)
            ]
        else:
            tracked = COLOR_MATERIAL_TRACKS[self.color_material]
            lines += [f"#define CM_{name.upper()} {_b(name in tracked)}" for name in _TRACKABLE]
        if self.uber:
            # every varying is declared, every switch reads a uniform (blocks.glsl)
            lines += [
                "#define UBER 1",
                "#define LIGHTING 1",
                "#define TWO_SIDE 1",
                "#define SEPARATE_SPECULAR 1",
                "#define NORMALIZE NORMALIZE_RUNTIME",
                "#define FOG FOG_RUNTIME",
                "#define LIGHTING_ON ((u_features & 8) != 0)",
                "#define HAS_LOCAL_VIEWER ((u_features & 1) != 0)",
                "#define HAS_SEPARATE_SPECULAR ((u_features & 2) != 0)",
                "#define HAS_TWO_SIDE ((u_features & 4) != 0)",
                "#define NORMALIZE_MODE u_normalize",
                "#define FOG_MODE u_fog_mode",
                "#define FOR_EACH_LIGHT(X) for (int li = 0; li < 8; ++li) { "
                "if ((u_light_mask & (1 << li)) != 0) { X(li, "
                "u_light[li].position.w != 0.0, u_light[li].spot_direction.w > -1.0, "
                "u_light[li].attenuation.xyz != vec3(1.0, 0.0, 0.0), true) } }",
            ]
            return "\n".join(lines) + "\n"
        lines += [
            f"#define NORMALIZE {NORMALIZE_IDS[self.normalize]}",
            "#define NORMALIZE_MODE NORMALIZE",
            f"#define FOG {FOG_IDS[self.fog]}",
            "#define FOG_MODE FOG",
            f"#define LIGHTING_ON {_b(self.lighting)}",
            f"#define HAS_LOCAL_VIEWER {_b(self.local_viewer)}",
            f"#define HAS_SEPARATE_SPECULAR {_b(self.separate_specular)}",
            f"#define HAS_TWO_SIDE {_b(self.two_side)}",
        ]
        for flag, name in (
            (self.lighting, "LIGHTING"),
            (self.two_side, "TWO_SIDE"),
            (self.separate_specular, "SEPARATE_SPECULAR"),
        ):
            if flag:
                lines.append(f"#define {name} 1")
        calls = " ".join(
            f"X({s.index}, {_b(s.positional)}, {_b(s.spot)}, {_b(s.attenuated)}, {_b(s.specular)})"
            for s in self.lights
        )
        lines.append(f"#define FOR_EACH_LIGHT(X) {calls}")
        return "\n".join(lines) + "\n"

    def uber_uniforms(self) -> dict[str, int]:
        """The uber-shader's switch values that reproduce this specialized key."""
        own = self
        features = (
            (1 if own.local_viewer else 0)
            | (2 if own.separate_specular else 0)
            | (4 if own.two_side else 0)
            | (8 if own.lighting else 0)
        )
        mask = 0
        for shape in own.lights:
            mask |= 1 << shape.index
        return {
            "u_features": features,
            "u_light_mask": mask,
            "u_normalize": NORMALIZE_IDS[own.normalize],
            "u_fog_mode": FOG_IDS[own.fog],
            "u_color_material": sum(
                1 << i
                for i, name in enumerate(_TRACKABLE)
                if name in COLOR_MATERIAL_TRACKS[own.color_material]
            ),
        }


_TRACKABLE = ("emission", "ambient", "diffuse", "specular")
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

SHADING_IDS = {"flat": 0, "gouraud": 1, "phong": 2}
NORMALIZE_IDS = {"none": 0, "normalize": 1, "rescale": 2}
FOG_IDS = {"none": 0, "linear": 1, "exp": 2, "exp2": 3}


def _b(v: bool) -> str:
    return "true" if v else "false"
