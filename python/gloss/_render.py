"""``gloss.render``: a scene → a :class:`gloss.Frame`."""

from __future__ import annotations

import os
import warnings
from typing import Any, Callable, Dict, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _gloss
from ._errors import RenderWarning
from ._scene import PathLike, Scene, _json, default_scene

ProgressCallback = Callable[[int, int], Any]


def _tqdm_progress() -> Callable[[int, int, str, str], None]:
    """A tqdm bar of every stage of the frame, named (the native module
    calls it with ``(done, total, unit, stage)``)."""
    try:
        from tqdm.auto import tqdm  # type: ignore[import-untyped]
    except ImportError as e:  # pragma: no cover - tqdm is in the test environment
        raise ImportError("progress=True draws a bar with tqdm: pip install tqdm") from e
    bar = tqdm(total=0, unit="tile", leave=False)

    def update(done: int, total: int, unit: str, stage: str) -> None:
        if bar.desc != stage:
            bar.set_description_str(stage, refresh=False)
            bar.reset(total=total)
        if unit and bar.unit != unit:
            bar.unit = unit
        if total and bar.total != total:
            bar.total = total
        bar.n = done
        bar.refresh()
        if stage == "rendering" and total and done >= total:
            bar.close()

    return update


def _native(scene: Union[Scene, PathLike, None]) -> _gloss.NativeScene:
    """The native scene of a :class:`Scene`, of a path loaded, or of the
    built-in scene for ``None``."""
    if scene is None:
        return default_scene()._native
    if isinstance(scene, Scene):
        return scene._native
    if isinstance(scene, (str, os.PathLike)):
        return Scene.load(scene)._native
    raise TypeError(f"scene must be a gloss.Scene, a path or None, not {type(scene).__name__}")


def render(
    scene: Union[Scene, PathLike, None] = None,
    *,
    width: Optional[int] = None,
    height: Optional[int] = None,
    shading: Optional[str] = None,
    threads: Optional[int] = None,
    filter: Optional[str] = None,
    max_anisotropy: Optional[float] = None,
    encoding: Optional[str] = None,
    background: Optional[Any] = None,
    exposure: Optional[float] = None,
    tone_map: Optional[str] = None,
    samples: Optional[int] = None,
    supersample: Optional[int] = None,
    shadows: Optional[bool] = None,
    four_wide: bool = True,
    progress: Union[None, bool, ProgressCallback] = None,
    time_limit: Optional[float] = None,
) -> _gloss.Frame:
    """Renders ``scene`` (a :class:`Scene`, a path to load, or ``None`` for
    the built-in scene) and returns the :class:`gloss.Frame`.

    The keywords override the scene as ``gloss render``'s options do:
    ``width``/``height``, ``shading`` of every object ("constant",
    "gouraud", "phong"), ``filter`` and ``max_anisotropy`` of every texture
    lookup, ``encoding`` ("srgb", "linear"), ``background``, ``exposure``
    (stops) and ``tone_map`` ("none", "reinhard", "aces", "agx") of the 8-bit
    arrays and PNG files (``linear`` stays the frame as rendered),
    ``samples`` (multisample anti-aliasing: 1, 2, 4, 8, 16 per pixel),
    ``supersample`` (k: render k×k larger, average in linear light),
    ``shadows`` (``True``: every directional, point and spot light casts
    shadows, with the default settings where it has none; ``False``: none
    does). ``threads`` is
    the number of worker threads (default: the scene's ``threads``, whose
    default 0 means one per core); the bytes never depend on it. ``four_wide=False`` runs
    the scalar reference path (the same bytes, slower).

    The GIL is released while the frame renders; Ctrl-C stops it within a
    tile and raises ``KeyboardInterrupt``. ``progress`` is a callable
    ``(tiles_done, tiles_total)``, called every 50 ms and at the end, or
    ``True`` for a tqdm bar. ``time_limit`` (seconds) stops a render that
    runs longer within a tile and raises ``TimeoutError`` naming the stage
    it stopped (for scenes from others: docs/robustness.md).

    >>> import gloss
    >>> frame = gloss.render(width=64, height=48, shading="gouraud")
    >>> (frame.width, frame.height, frame.rgb.dtype.name)
    (64, 48, 'uint8')
    """
    native = _native(scene)  # the default scene is sized by the keywords below
    callback: Optional[Callable[..., Any]]
    callback = _tqdm_progress() if progress is True else (progress or None)
    # Every override goes to the native module as JSON text, where the scene
    # file's own check of the key judges it (an ArgumentError naming the keyword).
    js = lambda v: None if v is None else _json(v)  # noqa: E731
    frame = _gloss.render(
        native,
        js(width),
        js(height),
        js(shading),
        js(threads),
        filter,
        js(max_anisotropy),
        js(encoding),
        js(background),
        js(exposure),
        js(tone_map),
        js(samples),
        js(supersample),
        js(shadows),
        four_wide,
        callback,
        progress is True,
        time_limit,
    )
    for message in frame.warnings:
        warnings.warn(message, RenderWarning, stacklevel=2)
    return frame


#: The names :func:`passes` knows, in the order of docs/passes.md (the
#: library's own list).
PASSES = _gloss.PASSES


def passes(
    scene: Union[Scene, PathLike, None] = None,
    names: Sequence[str] = ("depth",),
    *,
    width: Optional[int] = None,
    height: Optional[int] = None,
    threads: Optional[int] = None,
) -> Dict[str, npt.NDArray[np.float32]]:
    """The diagnostic passes ``names`` of ``scene`` (a :class:`Scene`, a
    path, or ``None`` for the built-in scene), as ``gloss render --pass``
    writes them: a dict from each name to a float32 array of shape
    ``(height, width, 4)`` holding the pass's values (docs/passes.md) — the
    distance from the camera plane, normals, uv, barycentrics, the object,
    triangle and polygon index, facing, the textures' mip level, texel
    density and anisotropy — with alpha 1 where a triangle is seen and 0
    elsewhere; the wireframes and |Gouraud − Phong| are whole pictures. They come from the frame's own raster at each pixel centre
    (one sample per pixel). The GIL is released while they are computed.

    >>> import gloss
    >>> p = gloss.passes(None, ["facing", "triangle_id"], width=64, height=48)
    >>> p["facing"].shape, p["facing"][24, 32].tolist()
    ((48, 64, 4), [1.0, 1.0, 1.0, 1.0])
    >>> int(p["triangle_id"][24, 32, 0])  # the teapot is the first object
    0
    """
    native = _native(scene)
    if isinstance(names, str):
        names = [names]
    js = lambda v: None if v is None else _json(v)  # noqa: E731
    return _gloss.passes(native, list(names), js(width), js(height), js(threads))
