"""Before and after: a mirror ball under an HDR sky made in NumPy (a sun
band 40 times brighter than white), without a tone curve (clipped to
white) and with `tone_map="aces"` at -1 stop (the bright sky keeps its
gradient), side by side.

Run: python examples/tone_mapping.py  (writes tone_mapping.png in the current folder;
docs/images/tone_mapping.png is this picture)
"""

import numpy as np
from PIL import Image

import gloss

h, w = 128, 256
elevation = np.linspace(1.0, -1.0, h)[:, None, None]  # row 0 looks straight up
sky = np.where(elevation > 0, [0.6, 0.8, 2.5], [0.35, 0.3, 0.25]) * np.ones((h, w, 3))
sky *= 1.0 + 3.0 * np.clip(elevation, 0, 1)  # up to 4x brighter overhead
sky[10:18] = [40.0, 36.0, 30.0]  # the sun band: HDR, far above 1
env = gloss.Environment(sphere=sky.astype(np.float32))
ball = gloss.Object(gloss.shapes.uv_sphere(), material=gloss.Material(kd=0.05, ks=0.0),
                    reflection=gloss.Reflection(env, reflectivity=0.9))
scene = gloss.Scene(objects=[ball], environment=env, width=320, height=240,
                    camera=gloss.Camera(eye=[0, -0.4, 2.6], target=[0, 0.1, 0], fov=60))
plain = gloss.render(scene).rgb
mapped = gloss.render(scene, tone_map="aces", exposure=-1.0).rgb
gap = np.full((plain.shape[0], 6, 3), 255, np.uint8)
Image.fromarray(np.concatenate([plain, gap, mapped], axis=1)).save("tone_mapping.png")
print("tone_mapping.png: no tone curve (left), aces at -1 stop (right)")
