"""Meshes from NumPy arrays, trimesh and the built-in shapes."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from . import _gloss
from ._errors import ArgumentError, MeshError

_INT64_MAX = np.iinfo(np.int64).max


def _floats(name: str, value: Any, columns: int) -> npt.NDArray[np.float32]:
    a = np.asarray(value)
    if a.dtype.kind not in "fiu":
        raise _mesh_error(name, f"dtype {a.dtype} is not a number type (use float32 or float64)")
    if a.ndim != 2 or a.shape[1] != columns:
        raise _mesh_error(name, f"shape {a.shape} is not (n, {columns})")
    with np.errstate(over="ignore"):  # too large for float32: inf, reported by index
        return np.asarray(a, dtype=np.float32)


def _indices(name: str, value: Any) -> npt.NDArray[np.int64]:
    a = np.asarray(value)
    if a.dtype.kind not in "iu":
        raise _mesh_error(name, f"dtype {a.dtype} is not an integer type")
    if a.ndim != 2 or a.shape[1] != 3:
        raise _mesh_error(name, f"shape {a.shape} is not (m, 3): one row of three vertex indices per triangle")
    if a.dtype.kind == "u" and a.dtype.itemsize == 8 and a.size and int(a.max()) > _INT64_MAX:
        flat = int(np.argmax(a))
        i, j = divmod(flat, 3)
        raise _mesh_error(name, f"[{i}, {j}] = {int(a[i, j])} is not a vertex index (too large)")
    return np.asarray(a, dtype=np.int64)


def _mesh_error(array: str, message: str) -> MeshError:
    e = MeshError(f"{array}: {message}")
    e.array = array
    return e


class Mesh:
    """A triangle mesh: positions, faces and, optionally, per-vertex
    normals, uvs and tangents.

    Arrays may be float32 or float64 (positions, normals, uvs, tangents:
    shapes (n, 3), (n, 3), (n, 2), (n, 4)) and any integer type (faces:
    (m, 3), counter-clockwise seen from outside), in C or Fortran order.
    Every value is checked: a :class:`gloss.MeshError` names the array and
    the index of the first bad one. Normals are normalised; without them the
    object's ``normals`` option computes them.

    >>> import numpy as np, gloss
    >>> m = gloss.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> (m.vertex_count, m.triangle_count)
    (3, 1)
    >>> gloss.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]])
    Traceback (most recent call last):
    ...
    gloss.MeshError: faces: [0, 2] = 3 is not a vertex index (0 to 2; 3 vertices)
    """

    _native: _gloss.Mesh

    def __init__(
        self,
        positions: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: Optional[npt.ArrayLike] = None,
        uvs: Optional[npt.ArrayLike] = None,
        tangents: Optional[npt.ArrayLike] = None,
        *,
        name: str = "mesh",
    ) -> None:
        p = _floats("positions", positions, 3)
        f = _indices("faces", faces)
        n = None if normals is None else _floats("normals", normals, 3)
        t = None if uvs is None else _floats("uvs", uvs, 2)
        g = None if tangents is None else _floats("tangents", tangents, 4)
        for label, arr in (("normals", n), ("uvs", t), ("tangents", g)):
            if arr is not None and arr.shape[0] != p.shape[0]:
                raise _mesh_error(label, f"{arr.shape[0]} rows for {p.shape[0]} vertices")
        self._native = _gloss.Mesh(name, p, f, n, t, g)

    @classmethod
    def _wrap(cls, native: _gloss.Mesh) -> "Mesh":
        m = cls.__new__(cls)
        m._native = native
        return m

    @classmethod
    def load_obj(cls, path: str) -> "Mesh":
        """The mesh of a Wavefront OBJ file (its polygons kept for constant
        shading; MTL materials are not part of a mesh: load the file as a
        scene with :meth:`gloss.Scene.load` to keep them)."""
        native, _warnings = _gloss.Mesh.load_obj(str(path))
        return cls._wrap(native)

    @classmethod
    def from_trimesh(cls, mesh: Any, *, normals: Optional[bool] = None) -> "Mesh":
        """From a ``trimesh.Trimesh``: its vertices, faces and uvs (when its
        visual has them), and its vertex normals when ``normals`` is true,
        or (``None``) when the mesh holds them already."""
        if normals is None:
            cache = getattr(getattr(mesh, "_cache", None), "cache", {})
            normals = "vertex_normals" in cache
        uv = getattr(getattr(mesh, "visual", None), "uv", None)
        return cls(
            mesh.vertices,
            mesh.faces,
            normals=mesh.vertex_normals if normals else None,
            uvs=uv,
            name=str(getattr(mesh, "metadata", {}).get("name", "trimesh")),
        )

    def to_trimesh(self) -> Any:
        """A ``trimesh.Trimesh`` of this mesh (needs trimesh installed)."""
        import trimesh

        visual = None
        if self.uvs is not None:
            visual = trimesh.visual.TextureVisuals(uv=self.uvs)
        return trimesh.Trimesh(
            vertices=self.positions,
            faces=self.faces,
            vertex_normals=self.normals,
            visual=visual,
            process=False,
        )

    @property
    def name(self) -> str:
        """The name used in messages (and, by default, by an object)."""
        return self._native.name

    @property
    def positions(self) -> npt.NDArray[np.float32]:
        """(n, 3) float32 vertex positions (a copy)."""
        return self._native.positions

    @property
    def faces(self) -> npt.NDArray[np.uint32]:
        """(m, 3) uint32 vertex indices per triangle (a copy)."""
        return self._native.faces

    @property
    def normals(self) -> Optional[npt.NDArray[np.float32]]:
        """(n, 3) float32 unit normals, or ``None``."""
        return self._native.normals

    @property
    def uvs(self) -> Optional[npt.NDArray[np.float32]]:
        """(n, 2) float32 texture coordinates, or ``None``."""
        return self._native.uvs

    @property
    def tangents(self) -> Optional[npt.NDArray[np.float32]]:
        """(n, 4) float32 tangents (xyz, handedness w), or ``None``."""
        return self._native.tangents

    @property
    def vertex_count(self) -> int:
        """Number of vertices."""
        return self._native.vertex_count

    @property
    def triangle_count(self) -> int:
        """Number of triangles."""
        return self._native.triangle_count

    def __repr__(self) -> str:
        return repr(self._native)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    raise ArgumentError(f"shape parameter {v!r} is not a number or a boolean")


def shape(name: str, **params: Any) -> Mesh:
    """A built-in shape by its scene-file name and parameters (unknown or
    out-of-range ones are errors; the defaults are the scene file's).

    >>> import gloss
    >>> gloss.shapes.shape("cube").triangle_count
    12
    """
    parts = [f'shape = "{name}"'] + [
        f"{k} = {_toml_value(v)}" for k, v in params.items() if v is not None
    ]
    return Mesh._wrap(_gloss.Mesh.shape("{ " + ", ".join(parts) + " }"))
