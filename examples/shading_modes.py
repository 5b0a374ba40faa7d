"""The lecture's three shading modes side by side: the built-in teapot scene
with constant (flat), Gouraud and Phong shading, each with its label, and
shadows off (a shadow is looked up where the lighting is computed: once
per polygon, per vertex or per pixel, which would be another lesson).

Run: python examples/shading_modes.py  (writes shading-modes.png in the current folder).
The README's picture of the same comparison is drawn by the command line instead:
`gloss compare --vary shading=constant,gouraud,phong` (docs/compare.md, docs/images/make.sh).
"""

import numpy as np
from PIL import Image, ImageDraw

import gloss

W, H, LABEL, GAP = 400, 300, 30, 10
sheet = Image.new("RGB", (3 * W + 2 * GAP, H + LABEL), "white")
draw = ImageDraw.Draw(sheet)
scene = gloss.default_scene(W, H)
for k, (mode, label) in enumerate([("constant", "constant (flat)"), ("gouraud", "Gouraud"), ("phong", "Phong")]):
    rgb = gloss.render(scene, shading=mode, shadows=False).rgb
    x = k * (W + GAP)
    sheet.paste(Image.fromarray(np.ascontiguousarray(rgb)), (x, LABEL))
    draw.text((x + 8, 8), label, fill="black")
sheet.save("shading-modes.png")
print("shading-modes.png: constant, Gouraud and Phong shading")
