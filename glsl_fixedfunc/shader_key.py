"""The state key that picks a shader variant.

Modelled on Mesa's fixed-function state key: it holds only what changes the
shape of the program (which lights exist and of what kind, which features are
on), never a value. Two scenes that differ only in colors, positions,
exponents or matrices map to the same key and so share one compiled program.
"""

from __future__ import annotations

from dataclasses import dataclass

from .scene import Object, Scene


@dataclass(frozen=True)
class LightShape:
    """What a light needs compiled in: its index, whether it is positional
    (w != 0), a spotlight (cutoff != 180) and distance-attenuated (positional with
    factors other than (1, 0, 0))."""

    index: int
    positional: bool
    spot: bool
    attenuated: bool


@dataclass(frozen=True)
class ShaderKey:
    shading: str  # "flat" | "gouraud" | "phong"
    lighting: bool = True
    lights: tuple[LightShape, ...] = ()
    two_side: bool = False
    local_viewer: bool = False
    separate_specular: bool = False
    color_material: str = "none"
    normalize: str = "none"
    fog: str = "none"  # "none" | "linear" | "exp" | "exp2"

    @classmethod
    def for_object(cls, scene: Scene, obj: Object) -> ShaderKey:
        shading = obj.shading_mode(scene.shading)
        fog = scene.fog.mode if scene.fog is not None else "none"
        if not obj.lighting:
            # unlit: the color is constant, so every shading mode is the same program
            return cls(shading="gouraud", lighting=False, fog=fog)
        model = scene.light_model
        lights = tuple(
            LightShape(
                i,
                positional=not scene.lights[i].directional,
                spot=scene.lights[i].spot,
                attenuated=scene.lights[i].attenuated,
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
            color_material=obj.color_material,
            normalize=obj.normalize,
            fog=fog,
        )

    def defines(self) -> str:
        """The #define lines that select this variant in shaders/*.glsl."""
        shading_ids = {"flat": 0, "gouraud": 1, "phong": 2}
        cm_ids = {
            "none": 0,
            "ambient_and_diffuse": 1,
            "ambient": 2,
            "diffuse": 3,
            "specular": 4,
            "emission": 5,
        }
        normalize_ids = {"none": 0, "normalize": 1, "rescale": 2}
        fog_ids = {"none": 0, "linear": 1, "exp": 2, "exp2": 3}
        lines = [
            "#define SHADING_FLAT 0",
            "#define SHADING_GOURAUD 1",
            "#define SHADING_PHONG 2",
            f"#define SHADING {shading_ids[self.shading]}",
            "#define NORMALIZE_NONE 0",
            "#define NORMALIZE_NORMALIZE 1",
            "#define NORMALIZE_RESCALE 2",
            f"#define NORMALIZE {normalize_ids[self.normalize]}",
            "#define FOG_NONE 0",
            "#define FOG_LINEAR 1",
            "#define FOG_EXP 2",
            "#define FOG_EXP2 3",
            f"#define FOG {fog_ids[self.fog]}",
            f"#define COLOR_MATERIAL {cm_ids[self.color_material]}",
        ]
        if self.lighting:
            lines.append("#define LIGHTING 1")
        for flag, name in (
            (self.two_side, "TWO_SIDE"),
            (self.local_viewer, "LOCAL_VIEWER"),
            (self.separate_specular, "SEPARATE_SPECULAR"),
        ):
            if flag:
                lines.append(f"#define {name} 1")
        calls = " ".join(
            f"X({s.index}, {_b(s.positional)}, {_b(s.spot)}, {_b(s.attenuated)})"
            for s in self.lights
        )
        lines.append(f"#define FOR_EACH_LIGHT(X) {calls}")
        return "\n".join(lines) + "\n"


def _b(v: bool) -> str:
    return "true" if v else "false"
