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
from .mesh import Mesh
from .scene import (
    Camera,
    Fog,
    Light,
    LightModel,
    Material,
    Object,
    Output,
    Primitive,
    Scene,
)

__version__ = "0.1.0"

__all__ = [
    "Camera",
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
    "Scene",
    "SceneError",
    "SceneFileError",
    "load_scene",
    "orbit",
    "render_many",
]


def __getattr__(name: str):
    # The renderer and the loader pull in moderngl and trimesh; load them on first use.
    if name == "Renderer":
        from .renderer import Renderer

        return Renderer
    if name in ("Image", "RenderResult"):
        from .image import Image

        return Image
    if name == "orbit":
        from .camera import orbit

        return orbit
    if name == "load_scene":
        from .loader import load_scene

        return load_scene
    if name == "render_many":
        from .batch import render_many

        return render_many
    raise AttributeError(name)
