"""Draws labels.png: three superellipse regions (labels 1-3) on background 0, 320x240.

Run `python3 make_labels.py` (Pillow, NumPy) to make it again; the output is deterministic.
"""
import numpy as np
from PIL import Image

h, w = 240, 320
yy, xx = np.mgrid[0:h, 0:w].astype(float)
img = np.zeros((h, w), np.uint8)
# (label, centre x, centre y, a, b, m, theta): pixels, radians
for label, cx, cy, a, b, m, th in [(1, 80, 80, 50, 30, 2.0, 0.3),
                                    (2, 220, 90, 40, 40, 6.0, 0.0),
                                    (3, 160, 180, 70, 25, 4.0, -0.5)]:
    dx, dy = xx - cx, yy - cy
    u = np.cos(th) * dx + np.sin(th) * dy
    v = -np.sin(th) * dx + np.cos(th) * dy
    img[np.abs(u / a) ** m + np.abs(v / b) ** m <= 1.0] = label
Image.fromarray(img, "L").save("labels.png", optimize=True)
