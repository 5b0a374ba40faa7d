"""The exceptions Gloss raises (docs/python.md, "Errors").

Every error of the library is a :class:`GlossError`. Those about a value
(a scene key, an array, a texture) are also :class:`ValueError`, and a
missing file is also :class:`FileNotFoundError`, so code that catches the
built-in classes keeps working.

>>> import gloss
>>> try:
...     gloss.Scene.from_toml("[render]\\nwidth = 0\\n")
... except gloss.SceneError as e:
...     (e.line, e.key)
(2, 'render.width')
"""

from __future__ import annotations

from typing import Optional


class GlossError(Exception):
    """The base of every exception Gloss raises."""


class RenderWarning(UserWarning):
    """A frame does not show what its scene asked for: an object with no
    triangles, an object whose every triangle in view is culled, or a frame
    in which nothing was drawn. :func:`gloss.render` raises one per problem
    through :mod:`warnings` (so ``warnings.simplefilter("error",
    gloss.RenderWarning)`` makes them errors); ``Frame.warnings`` lists them.
    """


class SceneError(GlossError, ValueError):
    """A scene (file, text, dict or object built in code) is malformed.

    ``path`` names the scene (``None`` for a piece checked on its own, such
    as a :class:`gloss.Camera`), ``line`` and ``column`` are 1-based
    (``None`` when unknown), ``key`` is the key path (``objects[0].mesh``)
    when the problem is about a key.
    """

    path: Optional[str] = None
    line: Optional[int] = None
    column: Optional[int] = None
    key: Optional[str] = None


class MeshError(GlossError, ValueError):
    """A mesh file is malformed, or arrays do not make a mesh.

    ``path`` and ``line`` name the file and line (when from a file),
    ``array`` the array at fault (``"faces"``) when from arrays, ``mesh``
    the mesh's name when an invariant is broken.
    """

    path: Optional[str] = None
    line: Optional[int] = None
    array: Optional[str] = None
    mesh: Optional[str] = None


class TextureError(GlossError, ValueError):
    """An image cannot be decoded or encoded, or an array is not a texture.

    ``path`` names the image file, ``array`` the array at fault.
    """

    path: Optional[str] = None
    array: Optional[str] = None


class LimitError(GlossError, ValueError):
    """A request exceeds one of Gloss's limits (frame size, triangle count,
    texture size or memory); the message names the bound."""

    array: Optional[str] = None


class ArgumentError(GlossError, ValueError):
    """A value passed to a function is out of range (a thread count, a frame
    size); ``what`` names the value."""

    what: Optional[str] = None


class GlossOSError(GlossError, OSError):
    """A file cannot be read or written; ``path`` (and ``filename``) name it."""

    path: Optional[str] = None


class GlossFileNotFoundError(GlossOSError, FileNotFoundError):
    """A file that a scene or a call names does not exist."""


__all__ = [
    "GlossError",
    "SceneError",
    "MeshError",
    "TextureError",
    "LimitError",
    "ArgumentError",
    "GlossOSError",
    "GlossFileNotFoundError",
]

# Shown as gloss.SceneError (where users meet them), not gloss._errors.SceneError.
for _cls in (GlossError, SceneError, MeshError, TextureError, LimitError, ArgumentError, GlossOSError, GlossFileNotFoundError):
    _cls.__module__ = "gloss"
