"""Before and after: the built-in teapot without shadows and with the
shadow of its key light (a point light's cube shadow map, PCF 3x3, the
built-in scene's default), and the same shadow with the hard filter,
enlarged 3x, to show what the percentage-closer filter softens.

Run: python examples/shadows.py  (writes shadows.png in the current folder;
docs/images/shadows.png is this picture)
"""

import numpy as np
from PIL import Image

import gloss

scene = gloss.default_scene(400, 300)
off = gloss.render(scene, shadows=False).rgb
on = gloss.render(scene).rgb
gap = np.full((300, 6, 3), 255, np.uint8)
top = np.concatenate([off, gap, on], axis=1)

# The shadow's edge on the floor, hard against PCF, from a scene file's light.
text = """
[camera]
eye = [3.2, 2.6, 4.6]
target = [0, 0.65, 0]
fov = 35
[[lights]]
type = "ambient"
intensity = 0.15
[[lights]]
type = "point"
position = [4, 6, 3]
intensity = 0.9
shadows = true
shadow_filter = "FILTER"
shadow_resolution = 256
[[objects]]
mesh = { shape = "teapot" }
material = { kd = [0.9, 0.35, 0.25], ks = 0.6, shininess = 48 }
[[objects]]
mesh = { shape = "plane", size = 8 }
material = { kd = [0.45, 0.5, 0.55], ks = 0.1, shininess = 8 }
"""
details = []
for filter in ("hard", "pcf"):
    rgb = gloss.Scene.from_toml(text.replace("FILTER", filter)).render(width=400, height=300).rgb
    detail = rgb[135:235, 75:209]  # the shadow's edge left of the teapot
    details.append(np.repeat(np.repeat(detail, 3, axis=0), 3, axis=1)[:, :400])
bottom = np.concatenate([details[0], gap, details[1]], axis=1)
sheet = np.concatenate([top, np.full((6, top.shape[1], 3), 255, np.uint8), bottom], axis=0)
Image.fromarray(sheet).save("shadows.png")
print("shadows.png: without and with shadows (top); a 256-texel map, hard and PCF, 3x (bottom)")
