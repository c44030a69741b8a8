"""pngread.py FILE [X Y | --block-means | --points | --phys]: prints a PNG's width,
height and channels, and the pixel at (X, Y), or the mean of channel 0 over each
8 x 8 block (0..1, one block a line), or channel 0 at each "X Y" line of standard
input (one value a line), or its pHYs chunk (x and y pixels a unit, the unit: 1 for
the metre; "-" without one). Only what the tests need: 8-bit, non-interlaced, any filter."""
import struct
import sys
import zlib

data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
pos, idat, w, phys = 8, b"", None, "-"
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos : pos + 8])
    body = data[pos + 8 : pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
    elif kind == b"IDAT":
        idat += body
    elif kind == b"pHYs":
        phys = "%d %d %d" % struct.unpack(">IIB", body[:9])
    pos += 12 + n
ch = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]


def rows():
    raw, stride, out, prev = zlib.decompress(idat), w * ch, [], bytearray(w * ch)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - ch] if i >= ch else 0
            b, c = prev[i], prev[i - ch] if i >= ch else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out.append(line)
        prev = line
    return out


print(w, h, ch)
if len(sys.argv) > 3:
    x, y = int(sys.argv[2]), int(sys.argv[3])
    print(*rows()[y][x * ch : (x + 1) * ch])
elif len(sys.argv) == 3 and sys.argv[2] == "--block-means":
    r = rows()
    for by in range(0, h - 7, 8):
        for bx in range(0, w - 7, 8):
            s = sum(r[by + j][(bx + i) * ch] for j in range(8) for i in range(8))
            print("%d %d %.4f" % (bx // 8, by // 8, s / 64 / 255))
elif len(sys.argv) == 3 and sys.argv[2] == "--phys":
    print(phys)
elif len(sys.argv) == 3 and sys.argv[2] == "--points":
    r = rows()
    for line in sys.stdin:
        x, y = map(int, line.split())
        print(r[y][x * ch])
