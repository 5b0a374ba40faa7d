"""Before and after: the built-in teapot with 1 sample per pixel (every edge
a staircase) and with 4 (multisample anti-aliasing, the default of
`gloss render` and `gloss.render`), a detail enlarged 3x side by side.

Run: python examples/antialiasing.py  (writes antialiasing.png in the current folder;
docs/images/antialiasing.png is this picture)
"""

import numpy as np
from PIL import Image

import gloss

scene = gloss.default_scene(400, 300)
halves = []
for samples in (1, 4):
    rgb = gloss.render(scene, samples=samples).rgb
    detail = rgb[40:140, 110:250]  # the lid and the rim
    halves.append(np.repeat(np.repeat(detail, 3, axis=0), 3, axis=1))
gap = np.full((halves[0].shape[0], 6, 3), 255, np.uint8)
Image.fromarray(np.concatenate([halves[0], gap, halves[1]], axis=1)).save("antialiasing.png")
print("antialiasing.png: 1 sample (left), 4 samples (right)")
