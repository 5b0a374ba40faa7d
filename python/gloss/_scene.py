"""Scenes: loaded from files, parsed from text or dicts, or built from
objects in code. Every piece is a table of the scene-file schema
(docs/scene-format.md) with the same keys, checked by the same parser with
the same messages: a :class:`gloss.Camera` is a ``[camera]`` table, a
:class:`gloss.Light` a ``[[lights]]`` entry, and so on.
"""

from __future__ import annotations

import copy
import json
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _gloss
from ._errors import TextureError
from ._mesh import Mesh

PathLike = Union[str, "os.PathLike[str]"]

# Textures from arrays and meshes from arrays reach the library as objects;
# in the scene's text they stand as these placeholders until the native
# side puts the real ones in their place.
_MESH_PLACEHOLDER = {"shape": "cube"}
_TEXTURE_PLACEHOLDER = {"procedural": "checker", "size": 1}
_MAP_SLOTS = ("texture", "specular_texture", "bump", "normal_map")
_ARRAY_PLACEHOLDER = "<array>"


def _plain(value: Any) -> Any:
    """A JSON-ready copy: NumPy arrays and scalars become lists and numbers,
    pieces their tables."""
    if isinstance(value, _Piece):
        return _plain(value.to_dict())
    if isinstance(value, Mesh):
        return dict(_MESH_PLACEHOLDER)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items() if v is not None}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _json(value: Any) -> str:
    return json.dumps(_plain(value), allow_nan=True)


class _Piece:
    """One table of the scene-file schema, checked when it is made."""

    _slot = ""

    def __init__(self, **keys: Any) -> None:
        self._keys: Dict[str, Any] = {k: v for k, v in keys.items() if v is not None}
        _gloss.validate(self._slot, _json(self._table()))

    def _table(self) -> Dict[str, Any]:
        return self._keys

    def to_dict(self) -> Dict[str, Any]:
        """The table as a dict of the scene-file schema (what
        :meth:`Scene.from_dict` takes)."""
        return dict(self._table())

    def __getitem__(self, key: str) -> Any:
        return self._keys[key]

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and _plain(self) == _plain(other)

    def __hash__(self) -> int:
        return hash(_json(self))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._keys.items())
        return f"gloss.{type(self).__name__}({args})"


class Camera(_Piece):
    """A look-at camera (the ``[camera]`` table).

    >>> import gloss
    >>> gloss.Camera(eye=[0, 2, 6], fov=40)
    gloss.Camera(eye=[0, 2, 6], fov=40)
    >>> gloss.Camera(fov=200)
    Traceback (most recent call last):
    ...
    gloss.SceneError: Camera: fov: must be between 0 and 180 degrees (exclusive), found 200
    """

    _slot = "camera"

    def __init__(
        self,
        *,
        eye: Optional[Sequence[float]] = None,
        target: Optional[Sequence[float]] = None,
        up: Optional[Sequence[float]] = None,
        projection: Optional[str] = None,
        fov: Optional[float] = None,
        height: Optional[float] = None,
        near: Optional[float] = None,
        far: Optional[float] = None,
    ) -> None:
        super().__init__(
            eye=eye, target=target, up=up, projection=projection, fov=fov, height=height,
            near=near, far=far,
        )


class Light(_Piece):
    """A light (one ``[[lights]]`` entry): ``type`` is ``"ambient"``,
    ``"directional"`` (with ``direction``, the way the light travels),
    ``"point"`` (with ``position`` and ``attenuation``) or ``"spot"`` (a
    point light with a ``direction`` and a cone from ``inner_angle`` to
    ``outer_angle`` degrees).

    Directional, point and spot lights cast shadows with ``shadows=True``,
    tuned by the scene file's other shadow keys (``shadow_bias``,
    ``shadow_slope_bias``, ``shadow_filter`` "hard" or "pcf",
    ``shadow_kernel``, ``shadow_resolution``, and ``shadow_box`` =
    ``{"min": [...], "max": [...]}`` for a directional light), which every
    constructor below takes as keywords.

    >>> import gloss
    >>> gloss.Light.directional([0, -1, -1], intensity=0.8)
    gloss.Light(type='directional', intensity=0.8, direction=[0, -1, -1])
    >>> gloss.Light.point([4, 6, 3], shadows=True, shadow_filter="hard")["shadow_filter"]
    'hard'
    >>> gloss.Light.point([4, 6, 3], shadow_kernel=5)
    Traceback (most recent call last):
    ...
    gloss.SceneError: Light: shadow_kernel: has no effect without "shadows = true" in the same light (write shadows = false to keep it while shadows are off)
    """

    _slot = "light"

    def __init__(
        self,
        type: str,
        *,
        color: Optional[Union[float, Sequence[float]]] = None,
        intensity: Optional[float] = None,
        direction: Optional[Sequence[float]] = None,
        position: Optional[Sequence[float]] = None,
        attenuation: Optional[Sequence[float]] = None,
        inner_angle: Optional[float] = None,
        outer_angle: Optional[float] = None,
        shadows: Optional[bool] = None,
        shadow_bias: Optional[float] = None,
        shadow_slope_bias: Optional[float] = None,
        shadow_filter: Optional[str] = None,
        shadow_kernel: Optional[int] = None,
        shadow_resolution: Optional[int] = None,
        shadow_box: Optional[Mapping[str, Sequence[float]]] = None,
    ) -> None:
        super().__init__(
            type=type, color=color, intensity=intensity, direction=direction, position=position,
            attenuation=attenuation, inner_angle=inner_angle, outer_angle=outer_angle,
            shadows=shadows, shadow_bias=shadow_bias, shadow_slope_bias=shadow_slope_bias,
            shadow_filter=shadow_filter, shadow_kernel=shadow_kernel,
            shadow_resolution=shadow_resolution, shadow_box=shadow_box,
        )

    @classmethod
    def ambient(cls, intensity: Optional[float] = None, *, color: Optional[Any] = None) -> "Light":
        """Ambient light: every surface receives ka · color · intensity."""
        return cls("ambient", intensity=intensity, color=color)

    @classmethod
    def directional(
        cls,
        direction: Sequence[float],
        intensity: Optional[float] = None,
        *,
        color: Optional[Any] = None,
        **shadow: Any,
    ) -> "Light":
        """A light from infinitely far away, travelling along ``direction``
        (``shadow``: the shadow keywords)."""
        return cls("directional", direction=direction, intensity=intensity, color=color, **shadow)

    @classmethod
    def point(
        cls,
        position: Sequence[float],
        intensity: Optional[float] = None,
        *,
        color: Optional[Any] = None,
        attenuation: Optional[Sequence[float]] = None,
        **shadow: Any,
    ) -> "Light":
        """A point light, scaled by 1 / (c + l·d + q·d²) at distance d
        (``shadow``: the shadow keywords)."""
        return cls(
            "point", position=position, intensity=intensity, color=color, attenuation=attenuation,
            **shadow,
        )

    @classmethod
    def spot(
        cls,
        position: Sequence[float],
        direction: Sequence[float],
        intensity: Optional[float] = None,
        *,
        inner_angle: Optional[float] = None,
        outer_angle: Optional[float] = None,
        color: Optional[Any] = None,
        attenuation: Optional[Sequence[float]] = None,
        **shadow: Any,
    ) -> "Light":
        """A spot light at ``position`` pointing along ``direction``: full
        strength within ``inner_angle`` degrees of its axis (default 0),
        nothing beyond ``outer_angle`` (default 45), a smooth falloff between
        (``shadow``: the shadow keywords).

        >>> import gloss
        >>> gloss.Light.spot([0, 4, 0], [0, -1, 0], inner_angle=20, outer_angle=30)["outer_angle"]
        30
        """
        return cls(
            "spot", position=position, direction=direction, intensity=intensity, color=color,
            attenuation=attenuation, inner_angle=inner_angle, outer_angle=outer_angle, **shadow,
        )


class Material(_Piece):
    """The surface of an object (its ``material`` table): the Phong
    coefficients ``ka``, ``kd``, ``ks`` (a number or [r, g, b]),
    ``shininess`` n, ``emission``, ``model`` ("phong" or "blinn"), and the
    opacity ``alpha`` (0 – 1, read by the object's ``alpha_mode``, "mask"
    or "blend").

    >>> import gloss
    >>> gloss.Material(kd=[0.8, 0.2, 0.2], shininess=64)
    gloss.Material(kd=[0.8, 0.2, 0.2], shininess=64)
    """

    _slot = "material"

    def __init__(
        self,
        *,
        name: Optional[str] = None,
        ka: Optional[Any] = None,
        kd: Optional[Any] = None,
        ks: Optional[Any] = None,
        shininess: Optional[float] = None,
        emission: Optional[Any] = None,
        model: Optional[str] = None,
        miss_color: Optional[Any] = None,
        alpha: Optional[float] = None,
    ) -> None:
        super().__init__(
            name=name, ka=ka, kd=kd, ks=ks, shininess=shininess, emission=emission, model=model,
            miss_color=miss_color, alpha=alpha,
        )


class Texture(_Piece):
    """A texture and how it is looked up (a ``texture`` table).

    The texels come from exactly one of: ``image`` (a file path, also the
    first positional argument when it is a string), ``procedural`` (a
    pattern name, with ``params`` and ``size``), or ``array``, an (H, W, 3)
    or (H, W, 4) array (also the first positional argument), uint8 decoded
    as ``color_space`` (default "srgb") or float32/float64 linear values.
    The other keys (``mapping``, ``filter``, ``wrap``, …) are the scene
    file's.

    >>> import numpy as np, gloss
    >>> t = gloss.Texture(procedural="checker", size=64, filter="ewa")
    >>> t.native().levels
    7
    >>> gloss.Texture(np.zeros((4, 8, 3), np.uint8)).native().width
    8
    """

    _slot = "texture"
    _array: Optional[_gloss.NativeTexture]

    def __init__(
        self,
        source: Union[None, PathLike, npt.ArrayLike] = None,
        *,
        image: Optional[PathLike] = None,
        procedural: Optional[str] = None,
        array: Optional[npt.ArrayLike] = None,
        params: Optional[Mapping[str, Any]] = None,
        size: Optional[Union[int, Sequence[int]]] = None,
        color_space: Optional[str] = None,
        mapping: Optional[Union[str, Mapping[str, Any]]] = None,
        filter: Optional[str] = None,
        mag_filter: Optional[str] = None,
        wrap: Optional[Union[str, Sequence[str]]] = None,
        scale: Optional[Sequence[float]] = None,
        offset: Optional[Sequence[float]] = None,
        lod_bias: Optional[float] = None,
        max_anisotropy: Optional[float] = None,
    ) -> None:
        if isinstance(source, (str, os.PathLike)):
            image = os.fspath(source) if image is None else image
        elif source is not None:
            array = source if array is None else array
        self._array = None
        self._pixels: Any = None
        self._space_given = color_space is not None
        if array is not None:
            if image is not None or procedural is not None:
                raise TextureError("give exactly one of image, procedural and array")
            self._pixels = array
            self._array = _native_from_array(array, color_space or "srgb")
            color_space = None
        super().__init__(
            image=None if image is None else os.fspath(image), procedural=procedural,
            params=params, size=size, color_space=color_space, mapping=mapping, filter=filter,
            mag_filter=mag_filter, wrap=wrap, scale=scale, offset=offset, lod_bias=lod_bias,
            max_anisotropy=max_anisotropy,
        )

    def _table(self) -> Dict[str, Any]:
        if self._array is None:
            return self._keys
        return {**_TEXTURE_PLACEHOLDER, **self._keys}

    def native(self) -> _gloss.NativeTexture:
        """The texels with their mip chain, made as a scene makes them
        (``.width``, ``.height``, ``.levels``, ``.level(k)``)."""
        if self._array is not None:
            return self._array
        if "image" in self._keys:
            return _gloss.NativeTexture.load(self._keys["image"], self._keys.get("color_space", "srgb"))
        return _gloss.NativeTexture.from_table(_json(self._keys))

    def __repr__(self) -> str:
        if self._array is None:
            return super().__repr__()
        keys = "".join(f", {k}={v!r}" for k, v in self._keys.items())
        return f"gloss.Texture(array {self._array.height}x{self._array.width}{keys})"


def _native_from_array(value: Any, color_space: str) -> _gloss.NativeTexture:
    a = np.asarray(value)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4):
        raise _texture_error(f"shape {a.shape} is not (height, width, 3) or (height, width, 4)")
    if a.shape[2] == 1:
        a = np.repeat(a, 3, axis=2)
    if a.dtype == np.uint8:
        if a.shape[2] == 3:
            a = np.concatenate([a, np.full(a.shape[:2] + (1,), 255, np.uint8)], axis=2)
        return _gloss.NativeTexture.from_u8(np.ascontiguousarray(a), color_space)
    if a.dtype.kind == "f":
        a = np.asarray(a, dtype=np.float32)
        if a.shape[2] == 3:
            a = np.concatenate([a, np.ones(a.shape[:2] + (1,), np.float32)], axis=2)
        return _gloss.NativeTexture.from_f32(np.ascontiguousarray(a))
    raise _texture_error(f"dtype {a.dtype} is not uint8, float32 or float64")


def _texture_error(message: str) -> TextureError:
    e = TextureError(f"array: {message}")
    e.array = "array"
    return e


class _MapPiece(_Piece):
    """A map made of a texture plus its own keys (bump, normal map)."""

    _texture: Texture

    def __init__(self, texture: Union[Texture, Mapping[str, Any], PathLike], **keys: Any) -> None:
        if not isinstance(texture, Texture):
            texture = Texture(**texture) if isinstance(texture, Mapping) else Texture(texture)
        if texture._array is not None and not texture._space_given:
            # A height or normal map is data: 8-bit values are read linear
            # here unless a colour space was given (as for image files).
            data = copy.copy(texture)
            data._array = _native_from_array(texture._pixels, "linear")
            texture = data
        self._texture = texture
        super().__init__(**keys)

    def _table(self) -> Dict[str, Any]:
        table = dict(self._texture._table())
        if isinstance(self, NormalMap) and "scale" in table:
            table["uv_scale"] = table.pop("scale")
        table.update(self._keys)
        return table

    def __repr__(self) -> str:
        keys = "".join(f", {k}={v!r}" for k, v in self._keys.items())
        return f"gloss.{type(self).__name__}({self._texture!r}{keys})"


class Bump(_MapPiece):
    """A bump map (an object's ``bump`` table): the texture's red channel is
    the height h; ``strength`` k and ``space`` ("surface" or "texel")."""

    _slot = "bump"

    def __init__(
        self,
        texture: Union[Texture, Mapping[str, Any], PathLike],
        *,
        strength: Optional[float] = None,
        space: Optional[str] = None,
    ) -> None:
        super().__init__(texture, strength=strength, space=space)


class NormalMap(_MapPiece):
    """A tangent-space normal map (an object's ``normal_map`` table);
    ``scale`` multiplies the normal's x and y (the texture's own uv scale
    becomes ``uv_scale``)."""

    _slot = "normal_map"

    def __init__(
        self, texture: Union[Texture, Mapping[str, Any], PathLike], *, scale: Optional[float] = None
    ) -> None:
        super().__init__(texture, scale=scale)


class Environment(_Piece):
    """An environment (an environment table): exactly one of ``cube`` (a
    folder or file-name prefix of six faces), ``cross`` (one cross-layout
    image), ``sphere`` (a latitude-longitude image) or ``cylinder`` (a
    panorama), plus the table's other keys (``color_space``) as keywords.

    Each may also be pixels: ``cube`` a sequence of six (H, W, 3/4) arrays
    (+x, −x, +y, −y, +z, −z) or one (6, H, W, 3/4) array, the others one
    (H, W, 3/4) array; uint8 is read as sRGB unless ``color_space="linear"``,
    float32/float64 is linear (an HDR sky straight from NumPy).

    >>> import numpy as np, gloss
    >>> sky = np.zeros((8, 16, 3), np.float32); sky[:4] = [0.4, 0.6, 1.0]
    >>> gloss.Environment(sphere=sky)
    gloss.Environment(sphere=array 8x16)
    """

    _slot = "environment"
    _native: Optional[_gloss.NativeEnvironment]

    def __init__(
        self,
        *,
        cube: Optional[Union[PathLike, Any]] = None,
        cross: Optional[Union[PathLike, Any]] = None,
        sphere: Optional[Union[PathLike, Any]] = None,
        cylinder: Optional[Union[PathLike, Any]] = None,
        color_space: Optional[str] = None,
        **keys: Any,
    ) -> None:
        given = {k: v for k, v in (("cube", cube), ("cross", cross), ("sphere", sphere), ("cylinder", cylinder)) if v is not None}
        pixels = {k: v for k, v in given.items() if not isinstance(v, (str, os.PathLike, Mapping))}
        self._native = None
        self._shape = ""
        if not pixels:
            super().__init__(**given, color_space=color_space, **keys)
            return
        if len(given) != 1:
            raise _texture_error("give exactly one of cube, cross, sphere and cylinder")
        ((kind, value),) = pixels.items()
        space = color_space or "srgb"
        if color_space not in (None, "srgb", "linear"):
            raise _texture_error(f"color_space '{color_space}' is not \"srgb\" or \"linear\"")
        faces = list(value) if kind == "cube" else [value]
        textures = [_native_from_array(a, space) for a in faces]
        self._native = _gloss.NativeEnvironment.from_textures(kind, textures)
        self._shape = f"{textures[0].height}x{textures[0].width}"
        # The table stands in for the pixels until the native side puts them
        # in its place; the path is never read.
        super().__init__(**{kind: _ARRAY_PLACEHOLDER}, **keys)

    def __repr__(self) -> str:
        if self._native is None:
            return super().__repr__()
        kind = next(k for k in ("cube", "cross", "sphere", "cylinder") if k in self._keys)
        rest = "".join(f", {k}={v!r}" for k, v in self._keys.items() if k != kind)
        return f"gloss.Environment({kind}=array {self._shape}{rest})"


class Reflection(_Piece):
    """An environment reflected by a surface (an object's ``reflection``
    table): ``environment`` is an :class:`Environment` or ``"scene"`` (six
    views rendered from the object's centre, ``face_size`` pixels square)."""

    _slot = "reflection"

    def __init__(
        self,
        environment: Union[Environment, Mapping[str, Any], str],
        *,
        face_size: Optional[int] = None,
        reflectivity: Optional[Any] = None,
        combine: Optional[str] = None,
        filter: Optional[str] = None,
        mag_filter: Optional[str] = None,
        lod_bias: Optional[float] = None,
    ) -> None:
        super().__init__(
            environment=environment, face_size=face_size, reflectivity=reflectivity, combine=combine,
            filter=filter, mag_filter=mag_filter, lod_bias=lod_bias,
        )


class Transform(_Piece):
    """An object's placement (its ``transform`` table): ``scale``, then
    ``rotate`` (degrees about the fixed x, y, z axes in turn), then
    ``translate``; or a 4×4 ``matrix`` written row by row."""

    _slot = "transform"

    def __init__(
        self,
        *,
        scale: Optional[Union[float, Sequence[float]]] = None,
        rotate: Optional[Sequence[float]] = None,
        translate: Optional[Sequence[float]] = None,
        matrix: Optional[Any] = None,
    ) -> None:
        super().__init__(scale=scale, rotate=rotate, translate=translate, matrix=matrix)


MeshLike = Union[Mesh, PathLike, Mapping[str, Any]]
MapLike = Union[Texture, Mapping[str, Any]]


class Object(_Piece):
    """A thing to draw (one ``[[objects]]`` entry). ``mesh`` is a
    :class:`gloss.Mesh` (from arrays or :mod:`gloss.shapes`), a path to an
    OBJ or glTF file, or a shape table such as ``{"shape": "torus"}``.
    ``alpha_mode="mask"`` (with ``alpha_cutoff``, default 0.5) cuts every
    material of the object out where its alpha (the material's ``alpha``
    times the texture's alpha) is below the cutoff; ``alpha_mode="blend"``
    draws it translucent, over what is behind it.

    >>> import gloss
    >>> o = gloss.Object(gloss.shapes.torus(), material=gloss.Material(kd=0.5),
    ...                  transform=gloss.Transform(rotate=[30, 0, 0]), shading="gouraud")
    >>> o["shading"]
    'gouraud'
    """

    _slot = "object"

    def __init__(
        self,
        mesh: MeshLike,
        *,
        name: Optional[str] = None,
        transform: Optional[Union[Transform, Mapping[str, Any]]] = None,
        material: Optional[Union[Material, Mapping[str, Any]]] = None,
        shading: Optional[str] = None,
        normals: Optional[str] = None,
        crease_angle: Optional[float] = None,
        cull: Optional[str] = None,
        interpolation: Optional[str] = None,
        texture: Optional[MapLike] = None,
        specular_texture: Optional[MapLike] = None,
        bump: Optional[Union[Bump, Mapping[str, Any]]] = None,
        normal_map: Optional[Union[NormalMap, Mapping[str, Any]]] = None,
        reflection: Optional[Union[Reflection, Mapping[str, Any]]] = None,
        alpha_mode: Optional[str] = None,
        alpha_cutoff: Optional[float] = None,
    ) -> None:
        if isinstance(mesh, os.PathLike):
            mesh = os.fspath(mesh)
        if isinstance(mesh, Mesh) and name is None:
            name = mesh.name
        super().__init__(
            mesh=mesh, name=name, transform=transform, material=material, shading=shading,
            normals=normals, crease_angle=crease_angle, cull=cull, interpolation=interpolation,
            texture=texture, specular_texture=specular_texture, bump=bump, normal_map=normal_map,
            reflection=reflection, alpha_mode=alpha_mode, alpha_cutoff=alpha_cutoff,
        )

    def _environment(self) -> Optional[_gloss.NativeEnvironment]:
        r = self._keys.get("reflection")
        e = r._keys.get("environment") if isinstance(r, Reflection) else None
        return e._native if isinstance(e, Environment) else None

    def _natives(self) -> Tuple[Optional[_gloss.Mesh], List[Tuple[str, _gloss.NativeTexture]]]:
        mesh = self._keys["mesh"]
        textures: List[Tuple[str, _gloss.NativeTexture]] = []
        for slot in _MAP_SLOTS:
            v = self._keys.get(slot)
            t = v._texture if isinstance(v, _MapPiece) else v
            if isinstance(t, Texture) and t._array is not None:
                textures.append((slot, t._array))
        return (mesh._native if isinstance(mesh, Mesh) else None), textures


class ObjectInfo(NamedTuple):
    """One object of a loaded scene."""

    name: str
    triangles: int
    vertices: int


def _as_object(value: Union[Object, Mapping[str, Any]]) -> Object:
    return value if isinstance(value, Object) else Object(**value)


class Scene:
    """A scene ready to render: its meshes and textures loaded, everything
    checked.

    Make one with :meth:`load` (a scene file, or an OBJ / glTF / GLB model
    alone), :meth:`from_toml`, :meth:`from_dict`, :func:`gloss.default_scene`,
    or from pieces:

    >>> import gloss
    >>> scene = gloss.Scene(
    ...     camera=gloss.Camera(eye=[0, 1, 4]),
    ...     lights=[gloss.Light.ambient(0.2), gloss.Light.directional([0, -1, -1])],
    ...     objects=[gloss.Object(gloss.shapes.uv_sphere(), material=gloss.Material(kd=[0.8, 0.3, 0.2]))],
    ...     width=160, height=120,
    ... )
    >>> frame = gloss.render(scene)
    >>> frame.rgb.shape
    (120, 160, 3)
    """

    _native: _gloss.NativeScene

    def __init__(
        self,
        *,
        camera: Optional[Union[Camera, Mapping[str, Any]]] = None,
        lights: Sequence[Union[Light, Mapping[str, Any]]] = (),
        objects: Sequence[Union[Object, Mapping[str, Any]]] = (),
        width: Optional[int] = None,
        height: Optional[int] = None,
        background: Optional[Any] = None,
        environment: Optional[Union[Environment, Mapping[str, Any]]] = None,
        render: Optional[Mapping[str, Any]] = None,
        base_dir: Optional[PathLike] = None,
        sandbox: Optional[bool] = None,
    ) -> None:
        settings = dict(render or {})
        for k, v in (("width", width), ("height", height), ("background", background), ("environment", environment)):
            if v is not None:
                settings[k] = v
        d: Dict[str, Any] = {"render": settings, "objects": [_as_object(o) for o in objects]}
        if camera is not None:
            d["camera"] = camera
        if lights:
            d["lights"] = list(lights)
        self._native = _from_dict(d, base_dir, "<python>", sandbox)

    @classmethod
    def _wrap(cls, native: _gloss.NativeScene) -> "Scene":
        s = cls.__new__(cls)
        s._native = native
        return s

    @classmethod
    def load(cls, path: PathLike, *, sandbox: bool = False) -> "Scene":
        """A scene file (``.toml``, ``.json``), or a model file alone
        (``.obj``, ``.gltf``, ``.glb``: its own materials under default
        lights, framed by a default camera, 800×600), as ``gloss render``
        loads it. ``sandbox=True`` is for files from others, as ``gloss
        render --sandbox``: every file it names must lie inside the file's
        own folder, else :class:`gloss.SceneError` names the key."""
        return cls._wrap(_gloss.NativeScene.load(os.fspath(path), sandbox))

    @classmethod
    def from_toml(
        cls, text: str, base_dir: Optional[PathLike] = None, *, sandbox: Optional[bool] = None
    ) -> "Scene":
        """A scene from TOML text; relative paths start at ``base_dir``
        (default: the current folder). Errors name the line and column.

        With a ``base_dir``, the scene is sandboxed unless ``sandbox=False``:
        every file it names (meshes, MTL files and their maps, textures,
        environments, glTF buffers and images) must lie inside ``base_dir``
        (no absolute path, no ``..`` out, no symbolic link out), else
        :class:`gloss.SceneError` names the key. ``sandbox=True`` without a
        ``base_dir`` keeps the scene inside the current folder."""
        file = Path(base_dir or "") / "<toml>"
        return cls._wrap(
            _gloss.NativeScene.from_text(
                text, "toml", str(file), sandbox=_sandbox_root(base_dir, sandbox)
            )
        )

    @classmethod
    def from_json(
        cls, text: str, base_dir: Optional[PathLike] = None, *, sandbox: Optional[bool] = None
    ) -> "Scene":
        """A scene from JSON text (the same schema as TOML; ``base_dir``
        and ``sandbox`` as in :meth:`from_toml`)."""
        file = Path(base_dir or "") / "<json>"
        return cls._wrap(
            _gloss.NativeScene.from_text(
                text, "json", str(file), sandbox=_sandbox_root(base_dir, sandbox)
            )
        )

    @classmethod
    def from_dict(
        cls,
        d: Mapping[str, Any],
        base_dir: Optional[PathLike] = None,
        *,
        sandbox: Optional[bool] = None,
    ) -> "Scene":
        """A scene from a dict of the scene-file schema (``{"render": {...},
        "camera": {...}, "lights": [...], "objects": [...]}``); values may
        also be gloss pieces, meshes and NumPy arrays. ``base_dir`` and
        ``sandbox`` as in :meth:`from_toml`."""
        return cls._wrap(_from_dict(d, base_dir, "<dict>", sandbox))

    @property
    def width(self) -> int:
        """Frame width in pixels."""
        return self._native.width

    @property
    def height(self) -> int:
        """Frame height in pixels."""
        return self._native.height

    @property
    def encoding(self) -> str:
        """How 8-bit output is encoded: "srgb" or "linear"."""
        return self._native.encoding

    @property
    def warnings(self) -> List[str]:
        """Problems met while loading that did not stop it."""
        return self._native.warnings

    @property
    def objects(self) -> List[ObjectInfo]:
        """Name, triangle and vertex count of each object (a glTF entry
        gives one per mesh primitive)."""
        return [ObjectInfo(*o) for o in self._native.objects]

    @property
    def camera(self) -> Tuple[Tuple[float, ...], Tuple[float, ...], Tuple[float, ...]]:
        """The camera's (eye, target, up)."""
        eye, target, up = self._native.camera
        return (tuple(eye), tuple(target), tuple(up))

    def mesh(self, index: int) -> Mesh:
        """The mesh of object ``index`` as drawn (its normals finished)."""
        return Mesh._wrap(self._native.mesh(index))

    def replace(
        self,
        *,
        camera: Optional[Union[Camera, Mapping[str, Any]]] = None,
        lights: Optional[Sequence[Union[Light, Mapping[str, Any]]]] = None,
        width: Optional[int] = None,
        height: Optional[int] = None,
    ) -> "Scene":
        """This scene with another camera, other lights or another size; the
        meshes and textures are shared, not reloaded (a turntable is cheap)."""
        return Scene._wrap(
            self._native.replace(
                None if camera is None else _json(camera),
                None if lights is None else _json(list(lights)),
                None if width is None else _json(width),
                None if height is None else _json(height),
            )
        )

    def framed(self) -> "Scene":
        """This scene seen by a camera that frames every object."""
        return Scene._wrap(self._native.framed())

    def render(self, **options: Any) -> "_gloss.Frame":
        """``gloss.render(self, **options)``."""
        from ._render import render

        return render(self, **options)

    def __repr__(self) -> str:
        return f"gloss.Scene({self.width}x{self.height}, {len(self.objects)} object(s))"


def _sandbox_root(base_dir: Optional[PathLike], sandbox: Optional[bool]) -> Optional[str]:
    """The folder a scene is kept inside: ``base_dir`` unless ``sandbox``
    is False; none without a ``base_dir`` unless ``sandbox`` is True."""
    if sandbox is None:
        sandbox = base_dir is not None
    return str(Path(base_dir or "")) if sandbox else None


def _from_dict(
    d: Mapping[str, Any], base_dir: Optional[PathLike], name: str, sandbox: Optional[bool] = None
) -> _gloss.NativeScene:
    meshes: List[Tuple[int, _gloss.Mesh]] = []
    textures: List[Tuple[int, str, _gloss.NativeTexture]] = []
    environments: List[Tuple[Optional[int], _gloss.NativeEnvironment]] = []
    background = (d.get("render") or {}).get("environment")
    if isinstance(background, Environment) and background._native is not None:
        environments.append((None, background._native))
    objects = []
    for i, o in enumerate(d.get("objects", []) or []):
        if isinstance(o, Mapping) and any(
            isinstance(v, (Mesh, Texture, _MapPiece, Reflection)) for v in o.values()
        ):
            o = _as_object(o)
        if isinstance(o, Object):
            mesh, maps = o._natives()
            if mesh is not None:
                meshes.append((i, mesh))
            textures.extend((i, slot, t) for slot, t in maps)
            env = o._environment()
            if env is not None:
                environments.append((i, env))
        objects.append(o)
    full = dict(d)
    if "objects" in d:
        full["objects"] = objects
    text = json.dumps(_plain(full), indent=1, allow_nan=True)
    file = Path(base_dir or "") / name
    return _gloss.NativeScene.from_text(
        text, "json", str(file), meshes, textures, environments, _sandbox_root(base_dir, sandbox)
    )


def default_scene(width: int = 800, height: int = 600) -> Scene:
    """The built-in scene: the Utah teapot on a floor, what ``gloss render``
    draws without a scene file.

    >>> import gloss
    >>> gloss.default_scene(64, 48).objects[0].name
    'teapot'
    """
    return Scene._wrap(_gloss.NativeScene.default(width, height))
