"""A mesh and a texture from NumPy arrays: a height field, lit and textured.

Run: python examples/arrays.py  (writes terrain.png)
"""

import numpy as np
import numpy.typing as npt

import gloss


def height_field(n: int) -> gloss.Mesh:
    """An n×n grid over [-1, 1]² with a bump in the middle, as two
    triangles per cell (counter-clockwise seen from above)."""
    u = np.linspace(-1.0, 1.0, n)
    x, z = np.meshgrid(u, u)
    y = 0.4 * np.exp(-4.0 * (x**2 + z**2))
    positions = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    uvs = np.stack([(x + 1) / 2, 1 - (z + 1) / 2], axis=-1).reshape(-1, 2)
    i = np.arange(n * n).reshape(n, n)
    a, b, c, d = i[:-1, :-1], i[:-1, 1:], i[1:, :-1], i[1:, 1:]
    faces = np.concatenate(
        [np.stack([a, c, b], -1).reshape(-1, 3), np.stack([b, c, d], -1).reshape(-1, 3)]
    )
    return gloss.Mesh(positions, faces, uvs=uvs, name="terrain")


def stripes(size: int) -> npt.NDArray[np.uint8]:
    """An sRGB texture: green and brown stripes."""
    t = np.zeros((size, size, 3), np.uint8)
    band = (np.arange(size) // (size // 8)) % 2 == 0
    t[band] = [60, 140, 60]
    t[~band] = [120, 90, 50]
    return t


scene = gloss.Scene(
    camera=gloss.Camera(eye=[0, 1.6, 2.4]),
    lights=[gloss.Light.ambient(0.2), gloss.Light.directional([-1, -1, -0.5])],
    objects=[
        gloss.Object(
            height_field(64),
            normals="average",
            texture=gloss.Texture(stripes(64), filter="trilinear"),
        )
    ],
    width=480,
    height=320,
)
frame = gloss.render(scene)
frame.save("terrain.png")
print(f"terrain.png: {scene.objects[0].triangles} triangles")
