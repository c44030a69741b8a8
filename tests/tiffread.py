"""tiffread.py FILE [X Y]: prints a TIFF's width, height, bits a sample, samples a
pixel, photometric interpretation, resolution (x, y) and its unit (2: inch, 3: cm;
"-" without), and with X Y the pixel's samples. Only what the tests need: the first
image, strips, no compression or Deflate (8), integer samples."""
import struct
import sys
import zlib

data = open(sys.argv[1], "rb").read()
bo = {b"II": "<", b"MM": ">"}[data[:2]]
assert struct.unpack(bo + "H", data[2:4])[0] == 42, "not a TIFF"
off = struct.unpack(bo + "I", data[4:8])[0]
size = {1: 1, 2: 1, 3: 2, 4: 4, 5: 8}
tags = {}
for i in range(struct.unpack(bo + "H", data[off : off + 2])[0]):
    tag, typ, cnt, raw = struct.unpack(bo + "HHI4s", data[off + 2 + 12 * i : off + 14 + 12 * i])
    body = raw if size[typ] * cnt <= 4 else data[struct.unpack(bo + "I", raw)[0] :]
    if typ == 5:
        vals = [a / b for a, b in (struct.unpack(bo + "II", body[8 * k : 8 * k + 8]) for k in range(cnt))]
    else:
        fmt = {1: "B", 2: "B", 3: "H", 4: "I"}[typ]
        vals = list(struct.unpack(bo + fmt * cnt, body[: size[typ] * cnt]))
    tags[tag] = vals
w, h, bits, spp = tags[256][0], tags[257][0], tags[258][0], tags.get(277, [1])[0]
res = "%g %g %d" % (tags[282][0], tags[283][0], tags.get(296, [2])[0]) if 282 in tags else "- - -"
print(w, h, bits, spp, tags[262][0], res)
if len(sys.argv) > 3:
    x, y = int(sys.argv[2]), int(sys.argv[3])
    rps = tags.get(278, [h])[0]
    strip = data[tags[273][y // rps] : tags[273][y // rps] + tags[279][y // rps]]
    if tags.get(259, [1])[0] == 8:
        strip = zlib.decompress(strip)
    stride, nb = w * spp * bits // 8, bits // 8
    row = strip[(y % rps) * stride : (y % rps + 1) * stride]
    if tags.get(317, [1])[0] == 2:  # horizontal differencing
        vals = list(struct.unpack(bo + {1: "B", 2: "H"}[nb] * (w * spp), row))
        for i in range(spp, len(vals)):
            vals[i] = (vals[i] + vals[i - spp]) & ((1 << bits) - 1)
    else:
        vals = list(struct.unpack(bo + {1: "B", 2: "H"}[nb] * (w * spp), row))
    print(" ".join(str(v) for v in vals[x * spp : (x + 1) * spp]))
