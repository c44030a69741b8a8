#!/usr/bin/python3
"""mkimages.py DIR W H: the image files tests/0072 reads both ways (natively and
through OpenImageIO), a seeded noise in every one. PNG in every depth and colour
type the native reader takes, each of PNG's five row filters, its rows split over
IDAT chunks (one of them empty), and PNGs it leaves to OpenImageIO (gAMA, sRGB,
palette, interlaced, 1-bit, a bad CRC at the start or in the last rows, cut short); binary PGM and PPM of 8 and 16
bits with a comment; PFM grey and RGB in both byte orders."""
import random
import struct
import sys
import zlib

out, W, H = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rng = random.Random(20261224)


def chunk(t, data):
    return struct.pack(">I", len(data)) + t + data + struct.pack(">I", zlib.crc32(t + data) & 0xFFFFFFFF)


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else b if pb <= pc else c


def filtered(rows, bpp, pick):
    """rows of bytes, each with the filter pick(y) applied and its type byte first"""
    out_rows, prev = [], bytes(len(rows[0]))
    for y, r in enumerate(rows):
        f = pick(y)
        o = bytearray([f])
        for i, v in enumerate(r):
            a = r[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            pred = [0, a, b, (a + b) // 2, paeth(a, b, c)][f]
            o.append((v - pred) & 255)
        out_rows.append(bytes(o))
        prev = r
    return b"".join(out_rows)


def png(name, ctype, depth, pick=lambda y: y % 5, extra=b"", split=3, interlace=0, corrupt=None):
    nch = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[ctype]
    bpp = max(1, nch * depth // 8)
    rows = []
    for y in range(H):
        if depth == 1:
            rows.append(bytes(rng.randrange(256) for _ in range((W + 7) // 8)))
        elif ctype == 3:
            rows.append(bytes(rng.randrange(4) for _ in range(W)))
        else:
            rows.append(bytes(rng.randrange(256) for _ in range(W * nch * depth // 8)))
    z = zlib.compress(filtered(rows, bpp, pick), 6)
    ihdr = struct.pack(">IIBBBBB", W, H, depth, ctype, 0, 0, interlace)
    body = chunk(b"IHDR", ihdr) + extra
    if ctype == 3:
        body += chunk(b"PLTE", bytes(rng.randrange(256) for _ in range(12)))
    cuts = sorted(rng.randrange(len(z)) for _ in range(split - 1))
    parts = [z[a:b] for a, b in zip([0] + cuts, cuts + [len(z)])]
    parts.insert(1, b"")
    for p in parts:
        body += chunk(b"IDAT", p)
    body += chunk(b"IEND", b"")
    data = b"\x89PNG\r\n\x1a\n" + body
    if corrupt == "crc":
        data = data[:40] + bytes([data[40] ^ 1]) + data[41:]
    elif corrupt == "idat":
        # a byte of the last rows' compressed data: seen only when they are read
        k = len(data) - 20
        data = data[:k] + bytes([data[k] ^ 0x55]) + data[k + 1 :]
    elif corrupt == "short":
        data = data[: len(data) * 2 // 3]
    with open(f"{out}/{name}.png", "wb") as f:
        f.write(data)


for ctype, tag in ((0, "g"), (4, "ga"), (2, "rgb"), (6, "rgba")):
    for depth in (8, 16):
        png(f"n-{tag}{depth}", ctype, depth)
for f in range(5):
    png(f"n-filter{f}", 2, 8, pick=lambda y, f=f: f)
png("n-text", 2, 8, extra=chunk(b"tEXt", b"Comment\0made by mkimages.py") + chunk(b"pHYs", struct.pack(">IIB", 11811, 11811, 1)))
png("o-gamma", 2, 8, extra=chunk(b"gAMA", struct.pack(">I", 45455)))
png("o-srgb", 2, 8, extra=chunk(b"sRGB", b"\0"))
png("o-palette", 3, 8)
png("o-1bit", 0, 1)
png("o-badcrc", 2, 8, corrupt="crc")
png("o-short", 2, 8, corrupt="short")
png("o-idatcrc", 2, 8, corrupt="idat")


def pnm(name, magic, nch, maxval):
    vals = [rng.randrange(maxval + 1) for _ in range(W * H * nch)]
    fmt = ">%dB" % len(vals) if maxval < 256 else ">%dH" % len(vals)
    with open(f"{out}/{name}", "wb") as f:
        f.write(b"%s\n# mkimages.py\n%d %d\n%d\n" % (magic, W, H, maxval) + struct.pack(fmt, *vals))


pnm("n-g8.pgm", b"P5", 1, 255)
pnm("o-g16.pgm", b"P5", 1, 65535)
pnm("n-rgb8.ppm", b"P6", 3, 255)
pnm("o-rgb16.ppm", b"P6", 3, 65535)
pnm("o-max1000.pgm", b"P5", 1, 1000)


def pfm(name, magic, nch, scale):
    vals = [rng.uniform(0, 1.5) for _ in range(W * H * nch)]
    fmt = ("<" if scale < 0 else ">") + "%df" % len(vals)
    with open(f"{out}/{name}.pfm", "wb") as f:
        f.write(b"%s\n%d %d\n%g\n" % (magic, W, H, scale) + struct.pack(fmt, *vals))


pfm("n-pf-le", b"PF", 3, -1)
pfm("n-pf-be", b"PF", 3, 1)
pfm("o-pfg-le2", b"Pf", 1, -2)
