"""Every procedural texture Gloss makes, by name, as a contact sheet: the
texels of each one's base level, generated with no image file.

Run: python examples/procedural.py  (writes procedural.png in the current folder;
docs/images/procedural.png is this picture)
"""

import numpy as np
from PIL import Image, ImageDraw

import gloss

NAMES = ["checker", "uv_grid", "wood", "marble", "bricks", "value_noise", "perlin", "lecture_bump"]
SIDE, LABEL, GAP = 128, 24, 10
sheet = Image.new("RGB", (len(NAMES) * (SIDE + GAP) + GAP, SIDE + LABEL + GAP), "white")
draw = ImageDraw.Draw(sheet)
for k, name in enumerate(NAMES):
    # A linear float (H, W, 4) array of the base level, shown sRGB-encoded.
    texels = gloss.Texture(procedural=name, size=SIDE).native().level(0)[..., :3]
    srgb = np.where(texels <= 0.0031308, 12.92 * texels, 1.055 * np.power(np.clip(texels, 0, 1), 1 / 2.4) - 0.055)
    pixels = np.clip(np.rint(srgb * 255), 0, 255).astype(np.uint8)
    x = GAP + k * (SIDE + GAP)
    sheet.paste(Image.fromarray(np.ascontiguousarray(pixels)), (x, LABEL))
    draw.text((x, 6), name, fill="black")
sheet.save("procedural.png")
print("procedural.png: " + ", ".join(NAMES))
