"""The first picture: the built-in scene, saved, and looked at as arrays.

Run: python examples/quickstart.py  (writes teapot.png in the current folder)
"""

import gloss

frame = gloss.render(width=640, height=480)
frame.save("teapot.png")
print(f"teapot.png: {frame.width}x{frame.height}, mean sRGB value {frame.rgb.mean():.1f}")
covered = frame.depth < 1.0
print(f"the teapot and floor cover {covered.mean():.0%} of the pixels")
