"""make-maps.py DIR [packed]: the small PBR texture set of the demo (metallic/roughness).

48 x 32 pixels: a gold band (metal, roughness 0.3), a red plastic band whose
roughness runs from 0.2 at the top to 0.8 at the bottom, and a blue paint band
(roughness 0.6) with a glossy round spot (roughness 0.1). base-color.png is 8-bit
sRGB, metallic.png 8-bit grey, roughness.png 16-bit grey; with "packed", glTF's
metallic-roughness.png (16-bit: occlusion 1, roughness green, metallic blue) in
place of the two grey maps.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
from mkmaps import write_png  # noqa: E402

W, H = 48, 32


def srgb(v):
    return 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055


def material(x, y):
    if x < 16:
        return (1.0, 0.766, 0.336), 1.0, 0.3
    if x < 32:
        return (0.6, 0.05, 0.04), 0.0, 0.2 + 0.6 * y / (H - 1)
    spot = (x - 40) ** 2 + (y - 16) ** 2 <= 36
    return (0.05, 0.12, 0.5), 0.0, 0.1 if spot else 0.6


out = sys.argv[1] if len(sys.argv) > 1 else "."
write_png(os.path.join(out, "base-color.png"), W, H, 3, lambda x, y: [srgb(c) for c in material(x, y)[0]], 8)
if sys.argv[2:] == ["packed"]:
    write_png(os.path.join(out, "metallic-roughness.png"), W, H, 3,
              lambda x, y: (1, material(x, y)[2], material(x, y)[1]), 16)
else:
    write_png(os.path.join(out, "metallic.png"), W, H, 1, lambda x, y: (material(x, y)[1],), 8)
    write_png(os.path.join(out, "roughness.png"), W, H, 1, lambda x, y: (material(x, y)[2],), 16)
