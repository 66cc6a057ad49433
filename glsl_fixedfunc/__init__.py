"""glsl_fixedfunc: OpenGL's fixed-function lighting, reproduced in GLSL, rendered headless."""

from .errors import (
    ContextError,
    FixedFuncError,
    MeshError,
    OutputError,
    RenderError,
    SceneError,
    SceneFileError,
)
from .model.mesh import Mesh
from .model.scene import (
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
from .version import __version__ as __version__

__all__ = [
    "Camera",
    "ClipPlane",
    "ContextError",
    "FixedFuncError",
    "Fog",
    "Image",
    "Light",
    "LightModel",
    "Material",
    "Mesh",
    "MeshError",
    "Object",
    "Output",
    "OutputError",
    "Primitive",
    "RenderError",
    "RenderResult",
    "Renderer",
    "FixedFunction",
    "Scene",
    "SceneError",
    "SceneFileError",
    "Texture",
    "fit",
    "grid",
    "load_scene",
    "orbit",
    "orbit_light",
    "render_many",
    "save_animation",
]


def __getattr__(name: str):
    # The renderer and the loader pull in moderngl and trimesh; load them on first use.
    if name == "Renderer":
        from .render.renderer import Renderer

        return Renderer
    if name in ("Image", "RenderResult"):
        from .output.image import Image

        return Image
    if name == "orbit":
        from .geometry.framing import orbit

        return orbit
    if name == "save_animation":
        from .output.animation import save_animation

        return save_animation
    if name == "grid":
        from .output.grid import grid

        return grid
    if name == "orbit_light":
        from .geometry.framing import orbit_light

        return orbit_light
    if name == "fit":
        from .geometry.framing import fit

        return fit
    if name == "FixedFunction":
        from .render.fixed_function import FixedFunction

        return FixedFunction
    if name == "load_scene":
        from .model.loader import load_scene

        return load_scene
    if name == "render_many":
        from .batch.run import render_many

        return render_many
    raise AttributeError(name)
