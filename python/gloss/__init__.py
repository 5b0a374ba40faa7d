"""Gloss — a fast, exact CPU renderer of classic shading and texturing.

Render the built-in scene, or one you load or build, into NumPy arrays:

>>> import gloss
>>> frame = gloss.render(width=80, height=60)
>>> frame.rgb.shape, frame.linear.dtype.name
((60, 80, 3), 'float32')

Scenes follow the scene-file schema (docs/scene-format.md), whether they
come from a file, a dict or the classes here; docs/python.md is the guide.
"""

from ._errors import (
    ArgumentError,
    GlossError,
    GlossFileNotFoundError,
    GlossOSError,
    LimitError,
    MeshError,
    RenderWarning,
    SceneError,
    TextureError,
)
from ._gloss import FILTERS, PROCEDURALS, Frame, NativeTexture, __version__
from ._mesh import Mesh
from ._render import PASSES, passes, render
from ._scene import (
    Bump,
    Camera,
    Environment,
    Light,
    Material,
    NormalMap,
    Object,
    ObjectInfo,
    Reflection,
    Scene,
    Texture,
    Transform,
    default_scene,
)
from . import shapes

__all__ = [
    "ArgumentError",
    "Bump",
    "Camera",
    "Environment",
    "FILTERS",
    "Frame",
    "GlossError",
    "GlossFileNotFoundError",
    "GlossOSError",
    "LimitError",
    "Light",
    "Material",
    "Mesh",
    "MeshError",
    "NativeTexture",
    "NormalMap",
    "RenderWarning",
    "Object",
    "ObjectInfo",
    "PASSES",
    "PROCEDURALS",
    "Reflection",
    "Scene",
    "SceneError",
    "Texture",
    "TextureError",
    "Transform",
    "__version__",
    "default_scene",
    "passes",
    "render",
    "shapes",
]
