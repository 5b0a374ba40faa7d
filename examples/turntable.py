"""A turntable: one scene, twelve cameras around it; the meshes are loaded
once and shared by every view (Scene.replace).

Run: python examples/turntable.py  (writes turntable_00.png … turntable_11.png)
"""

import math

import gloss

scene = gloss.default_scene(320, 240)
eye, target, _ = scene.camera
radius = math.hypot(eye[0] - target[0], eye[2] - target[2])
for i in range(12):
    angle = 2 * math.pi * i / 12
    camera = gloss.Camera(
        eye=[target[0] + radius * math.sin(angle), eye[1], target[2] + radius * math.cos(angle)],
        target=list(target),
    )
    gloss.render(scene.replace(camera=camera)).save(f"turntable_{i:02d}.png")
print("turntable_00.png … turntable_11.png")
