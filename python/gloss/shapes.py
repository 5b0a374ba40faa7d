"""The built-in shapes, as in a scene file's ``mesh = { shape = … }``.

A parameter left out (``None``) takes the scene file's default, given in
each docstring; values out of range raise :class:`gloss.ArgumentError`.

>>> import gloss
>>> gloss.shapes.teapot(level=2).triangle_count
240
"""

from __future__ import annotations

from typing import Optional

from ._mesh import Mesh, shape


def teapot(level: Optional[int] = None) -> Mesh:
    """The Utah teapot from its 32 Bezier patches, ``level`` (1 – 64,
    default 8) segments per patch side."""
    return shape("teapot", level=level)


def uv_sphere(
    radius: Optional[float] = None, segments: Optional[int] = None, rings: Optional[int] = None
) -> Mesh:
    """A latitude-longitude sphere: ``radius`` (1), ``segments`` 3 – 4096
    (32), ``rings`` 2 – 4096 (16); poles on ±y."""
    return shape("uv_sphere", radius=radius, segments=segments, rings=rings)


def icosphere(radius: Optional[float] = None, subdivisions: Optional[int] = None) -> Mesh:
    """A subdivided icosahedron: ``radius`` (1), ``subdivisions`` 0 – 8 (3)."""
    return shape("icosphere", radius=radius, subdivisions=subdivisions)


def cube(size: Optional[float] = None) -> Mesh:
    """An axis-aligned cube with edge ``size`` (2): six quads."""
    return shape("cube", size=size)


def cylinder(
    radius: Optional[float] = None,
    height: Optional[float] = None,
    segments: Optional[int] = None,
    capped: Optional[bool] = None,
) -> Mesh:
    """Axis y from −height/2 to +height/2: ``radius`` (1), ``height`` (2),
    ``segments`` 3 – 4096 (32), ``capped`` (True)."""
    return shape("cylinder", radius=radius, height=height, segments=segments, capped=capped)


def cone(
    radius: Optional[float] = None,
    height: Optional[float] = None,
    segments: Optional[int] = None,
    capped: Optional[bool] = None,
) -> Mesh:
    """Axis y, apex at +height/2; parameters as :func:`cylinder`."""
    return shape("cone", radius=radius, height=height, segments=segments, capped=capped)


def torus(
    major: Optional[float] = None,
    minor: Optional[float] = None,
    segments_major: Optional[int] = None,
    segments_minor: Optional[int] = None,
) -> Mesh:
    """Around the y axis: ``major`` (1), ``minor`` (0.25),
    ``segments_major`` 3 – 4096 (48), ``segments_minor`` 3 – 4096 (24)."""
    return shape(
        "torus",
        major=major,
        minor=minor,
        segments_major=segments_major,
        segments_minor=segments_minor,
    )


def plane(size: Optional[float] = None, subdivisions: Optional[int] = None) -> Mesh:
    """In the xz plane, normal +y: ``size`` (2), ``subdivisions`` 1 – 4096
    (1) quads per side."""
    return shape("plane", size=size, subdivisions=subdivisions)


__all__ = ["shape", "teapot", "uv_sphere", "icosphere", "cube", "cylinder", "cone", "torus", "plane"]
