"""mkmaps.py: small PBR texture maps for the tests and the demo, without libraries.

write_png(path, w, h, nch, pixel, bits): pixel(x, y) gives nch values in [0, 1],
stored as 8- or 16-bit integers; write_pfm(path, w, h, pixel): a 3-channel float
map (OpenImageIO reads PFM as floats, so colour in it is taken as linear).
"""
import struct
import sys
import zlib


def write_png(path, w, h, nch, pixel, bits=8):
    colour = {1: 0, 2: 4, 3: 2, 4: 6}[nch]
    top = (1 << bits) - 1
    raw = bytearray()
    for y in range(h):
        raw.append(0)
        for x in range(w):
            for v in pixel(x, y):
                q = int(round(min(1.0, max(0.0, v)) * top))
                raw += struct.pack(">H", q) if bits == 16 else bytes([q])

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, bits, colour, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(bytes(raw), 9)))
        f.write(chunk(b"IEND", b""))


def write_pfm(path, w, h, pixel):
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (w, h))
        # PFM stores the bottom row first
        for y in range(h - 1, -1, -1):
            for x in range(w):
                f.write(struct.pack("<3f", *pixel(x, y)))


if __name__ == "__main__":
    # mkmaps.py gradient PATH W BITS: a grey roughness ramp from 0 to 1 across W pixels
    # mkmaps.py pfm PATH W H R,G,B [X,Y=R,G,B ...]: a float map of one colour, with
    # single pixels set otherwise (nan allowed)
    if sys.argv[1] == "pfm":
        w, h = int(sys.argv[3]), int(sys.argv[4])
        base = [float(x) for x in sys.argv[5].split(",")]
        px = {}
        for a in sys.argv[6:]:
            at, c = a.split("=")
            px[tuple(int(v) for v in at.split(","))] = [float(v) for v in c.split(",")]
        write_pfm(sys.argv[2], w, h, lambda x, y: px.get((x, y), base))
    elif sys.argv[1] == "tiles":
        # mkmaps.py tiles DIR W H: a larger metallic/roughness set for the bench: 8 x 8
        # tiles of gold, copper, red and blue plastic, white paint, with roughness
        # varying smoothly across the whole map (16-bit: many distinct values)
        out, w, h = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
        mats = [((1.0, 0.766, 0.336), 1), ((0.955, 0.638, 0.538), 1), ((0.6, 0.05, 0.04), 0),
                ((0.05, 0.12, 0.5), 0), ((0.8, 0.8, 0.78), 0)]

        def mat(x, y):
            return mats[(x * 8 // w + 3 * (y * 8 // h)) % len(mats)]

        enc = lambda v: 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
        write_png(out + "/base-color.png", w, h, 3, lambda x, y: [enc(c) for c in mat(x, y)[0]], 8)
        write_png(out + "/metallic.png", w, h, 1, lambda x, y: (mat(x, y)[1],), 8)
        write_png(out + "/roughness.png", w, h, 1, lambda x, y: (0.1 + 0.7 * (x + y) / (w + h),), 16)
    elif sys.argv[1] == "tiles-np":
        # mkmaps.py tiles-np DIR W H: the same pixels as tiles, made with numpy a band
        # of rows at a time and compressed fast, for maps of 100 megapixels
        import numpy as np
        out, w, h = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
        mats = [((1.0, 0.766, 0.336), 1), ((0.955, 0.638, 0.538), 1), ((0.6, 0.05, 0.04), 0),
                ((0.05, 0.12, 0.5), 0), ((0.8, 0.8, 0.78), 0)]
        enc = lambda v: 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
        col = np.array([[int(round(min(1.0, max(0.0, enc(c))) * 255)) for c in m[0]] for m in mats], dtype=np.uint8)
        met = np.array([int(round(m[1] * 255)) for m in mats], dtype=np.uint8)
        x = np.arange(w)

        def write(path, nch, bits, rows):
            colour = {1: 0, 3: 2}[nch]
            z = zlib.compressobj(1)
            with open(path, "wb") as f:
                f.write(b"\x89PNG\r\n\x1a\n")
                hdr = struct.pack(">IIBBBBB", w, h, bits, colour, 0, 0, 0)
                f.write(struct.pack(">I", 13) + b"IHDR" + hdr + struct.pack(">I", zlib.crc32(b"IHDR" + hdr) & 0xFFFFFFFF))
                data = bytearray()
                for y0 in range(0, h, 256):
                    for y in range(y0, min(h, y0 + 256)):
                        data += b"\x00" + rows(y)
                    comp = z.compress(bytes(data))
                    data = bytearray()
                    if comp:
                        f.write(struct.pack(">I", len(comp)) + b"IDAT" + comp + struct.pack(">I", zlib.crc32(b"IDAT" + comp) & 0xFFFFFFFF))
                comp = z.flush()
                f.write(struct.pack(">I", len(comp)) + b"IDAT" + comp + struct.pack(">I", zlib.crc32(b"IDAT" + comp) & 0xFFFFFFFF))
                f.write(struct.pack(">I", 0) + b"IEND" + struct.pack(">I", zlib.crc32(b"IEND") & 0xFFFFFFFF))

        idx = lambda y: (x * 8 // w + 3 * (y * 8 // h)) % len(mats)
        write(out + "/base-color.png", 3, 8, lambda y: col[idx(y)].tobytes())
        write(out + "/metallic.png", 1, 8, lambda y: met[idx(y)].tobytes())
        rough = lambda y: np.round(np.clip(0.1 + 0.7 * (x + y) / (w + h), 0, 1) * 65535).astype(">u2").tobytes()
        write(out + "/roughness.png", 1, 16, rough)
    elif sys.argv[1] == "gradient":
        w, bits = int(sys.argv[3]), int(sys.argv[4])
        write_png(sys.argv[2], w, 1, 1, lambda x, y: (x / (w - 1),), bits)
