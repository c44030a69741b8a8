"""mkmaps.py: small PBR texture maps for the tests and the demo, without libraries.

write_png(path, w, h, nch, pixel, bits, icc): pixel(x, y) gives nch values in
[0, 1], stored as 8- or 16-bit integers, with an ICC profile embedded (iCCP) when
icc is given; write_pfm(path, w, h, pixel): a 3-channel float map (OpenImageIO
reads PFM as floats, so colour in it is taken as linear). icc_profile(...) makes a
matrix/TRC profile (ICC v2) such as a display's.
"""
import struct
import sys
import zlib


# Primaries and white (CIE xy) of the profiles the tests embed
PRIMARIES = {"srgb": ((0.64, 0.33), (0.30, 0.60), (0.15, 0.06)),
             "p3": ((0.680, 0.320), (0.265, 0.690), (0.150, 0.060))}
D65 = (0.3127, 0.3290)
D50 = (0.9642, 1.0, 0.8249)
SRGB_CURVE = (2.4, 1 / 1.055, 0.055 / 1.055, 1 / 12.92, 0.04045)


def _xyz(xy):
    return (xy[0] / xy[1], 1.0, (1 - xy[0] - xy[1]) / xy[1])


def _solve3(m, v):
    # Cramer's rule: small and exact enough for a 3 x 3 colour matrix
    det = lambda a: (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                     + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    d = det(m)
    return [det([[v[r] if c == k else m[r][c] for c in range(3)] for r in range(3)]) / d for k in range(3)]


def colorants_d50(prim, white=D65):
    """The red, green, blue colorants (XYZ) of an RGB space, adapted from its white to
    D50 by Bradford, as an ICC profile stores them."""
    cols = [_xyz(p) for p in prim]
    m = [[cols[c][r] for c in range(3)] for r in range(3)]
    s = _solve3(m, _xyz(white))
    brad = [[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367], [0.0389, -0.0685, 1.0296]]
    mul = lambda a, v: [sum(a[r][c] * v[c] for c in range(3)) for r in range(3)]
    src, dst = mul(brad, _xyz(white)), mul(brad, D50)
    out = []
    for c in range(3):
        lms = mul(brad, [cols[c][r] * s[c] for r in range(3)])
        lms = [lms[i] * dst[i] / src[i] for i in range(3)]
        out.append(_solve3(brad, lms))
    return out


def icc_profile(desc, colour="RGB ", prim=None, curve=SRGB_CURVE):
    """An ICC v2 display profile: RGB with the given primaries (D65 white), or grey;
    curve is a gamma (a number, 1 for linear) or the five parameters of an ICC
    parametric curve of type 3 (sRGB's by default)."""
    s15 = lambda v: struct.pack(">i", int(round(v * 65536)))
    xyz = lambda v: b"XYZ \0\0\0\0" + b"".join(s15(c) for c in v)
    if isinstance(curve, tuple):
        trc = b"para\0\0\0\0" + struct.pack(">HH", 3, 0) + b"".join(s15(c) for c in curve)
    elif curve == 1:
        trc = b"curv\0\0\0\0" + struct.pack(">I", 0)
    else:
        trc = b"curv\0\0\0\0" + struct.pack(">IH", 1, int(round(curve * 256)))
    text = desc.encode() + b"\0"
    tags = [(b"desc", b"desc\0\0\0\0" + struct.pack(">I", len(text)) + text + bytes(4 + 4 + 2 + 1 + 67)),
            (b"cprt", b"text\0\0\0\0" + b"made by tests/mkmaps.py\0"), (b"wtpt", xyz(D50))]
    if colour == "RGB ":
        for sig, c in zip((b"rXYZ", b"gXYZ", b"bXYZ"), colorants_d50(prim)):
            tags.append((sig, xyz(c)))
        tags += [(b"rTRC", trc), (b"gTRC", trc), (b"bTRC", trc)]
    else:
        tags.append((b"kTRC", trc))
    table, data = b"", b""
    off = 128 + 4 + 12 * len(tags)
    for sig, body in tags:
        body += bytes(-len(body) % 4)
        table += sig + struct.pack(">II", off + len(data), len(body))
        data += body
    size = off + len(data)
    head = (struct.pack(">I", size) + bytes(4) + struct.pack(">I", 0x02100000) + b"mntr" + colour.encode() + b"XYZ "
            + bytes(12) + b"acsp" + bytes(4 + 4 + 4 + 4 + 8 + 4) + b"".join(s15(c) for c in D50) + bytes(4 + 16 + 28))
    return head + struct.pack(">I", len(tags)) + table + data


def named_profile(name):
    """The profiles the tests use, by name: p3 (Display P3: P3 primaries, D65, the
    sRGB curve), srgb, linear (sRGB primaries, gamma 1), grey (the sRGB curve),
    gamma22 (sRGB primaries, gamma 2.2), corrupt (not a profile)."""
    if name == "corrupt":
        return b"this is not an ICC profile" * 8
    if name == "grey":
        return icc_profile("grey sRGB curve (test)", "GRAY")
    prim = PRIMARIES["p3" if name == "p3" else "srgb"]
    curve = {"linear": 1, "gamma22": 2.2}.get(name, SRGB_CURVE)
    return icc_profile({"p3": "Display P3 (test)", "srgb": "sRGB (test)", "linear": "linear sRGB (test)",
                        "gamma22": "gamma 2.2 (test)"}[name], "RGB ", prim, curve)


def write_png(path, w, h, nch, pixel, bits=8, icc=None):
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
        if icc is not None:
            f.write(chunk(b"iCCP", b"test\0\0" + zlib.compress(icc, 9)))
        f.write(chunk(b"IDAT", zlib.compress(bytes(raw), 9)))
        f.write(chunk(b"IEND", b""))


def write_png_rows(path, w, h, nch, bits, rows):
    """A PNG written a band of rows at a time, compressed fast: rows(y) gives row y's
    bytes (big-endian for 16 bits)."""
    colour = {1: 0, 3: 2}[nch]
    z = zlib.compressobj(1)

    def chunk(f, tag, data):
        f.write(struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        chunk(f, b"IHDR", struct.pack(">IIBBBBB", w, h, bits, colour, 0, 0, 0))
        data = bytearray()
        for y0 in range(0, h, 256):
            for y in range(y0, min(h, y0 + 256)):
                data += b"\x00" + rows(y)
            comp = z.compress(bytes(data))
            data = bytearray()
            if comp:
                chunk(f, b"IDAT", comp)
        chunk(f, b"IDAT", z.flush())
        chunk(f, b"IEND", b"")


def noisy_maps(out, w, h, seed):
    """A photograph-like metallic/roughness set: value noise summed over octaves
    (cells of 2 to 256 pixels, amplitude growing with the cell) in the colour, the
    roughness and the metallic map; metal islands (a fifth of the area, gold, copper
    or silver, with soft edges) in a painted, weathered dielectric. Almost every
    pixel is distinct, as in a scanned or painted texture."""
    import numpy as np
    rng = np.random.default_rng(seed)

    def noise(cells=(256, 128, 64, 32, 16, 8, 4, 2), beta=0.7):
        acc = np.zeros((h, w))
        total = 0.0
        for c in cells:
            gy, gx = h // c + 2, w // c + 2
            g = rng.random((gy, gx))
            fy, fx = np.arange(h) / c, np.arange(w) / c
            iy, ix = fy.astype(int), fx.astype(int)
            ty, tx = (fy - iy)[:, None], (fx - ix)[None, :]
            ty, tx = ty * ty * (3 - 2 * ty), tx * tx * (3 - 2 * tx)
            a = g[iy][:, ix] * (1 - tx) + g[iy][:, ix + 1] * tx
            b = g[iy + 1][:, ix] * (1 - tx) + g[iy + 1][:, ix + 1] * tx
            amp = c ** beta
            acc += amp * (a * (1 - ty) + b * ty)
            total += amp
        n = acc / total
        return (n - n.min()) / (n.max() - n.min())

    paint = np.array([[0.55, 0.12, 0.08], [0.12, 0.30, 0.14], [0.70, 0.66, 0.58], [0.10, 0.14, 0.40]])
    metals = np.array([[1.0, 0.766, 0.336], [0.955, 0.638, 0.538], [0.972, 0.960, 0.915]])
    hue, grime, island, which = noise(), noise((8, 4, 2), 0.3), noise((256, 128, 64, 32, 16), 1.0), noise((256, 128))
    k = np.clip(hue * (len(paint) - 1), 0, len(paint) - 1 - 1e-9)
    i0 = k.astype(int)
    t = (k - i0)[..., None]
    col = paint[i0] * (1 - t) + paint[i0 + 1] * t
    col *= (0.55 + 0.45 * grime)[..., None]
    metal = np.clip((island - 0.66) / 0.04, 0, 1)
    mcol = metals[np.clip((which * 3).astype(int), 0, 2)] * (0.85 + 0.15 * grime)[..., None]
    col = col * (1 - metal[..., None]) + mcol * metal[..., None]
    rough = np.clip(0.2 + 0.6 * noise() * (1 - 0.4 * metal), 0.05, 1)
    enc = np.where(col <= 0.0031308, 12.92 * col, 1.055 * np.clip(col, 0, 1) ** (1 / 2.4) - 0.055)
    c8 = np.round(np.clip(enc, 0, 1) * 255).astype(np.uint8)
    m8 = np.round(metal * 255).astype(np.uint8)
    r16 = np.round(rough * 65535).astype(">u2")
    write_png_rows(out + "/base-color.png", w, h, 3, 8, lambda y: c8[y].tobytes())
    write_png_rows(out + "/metallic.png", w, h, 1, 8, lambda y: m8[y].tobytes())
    write_png_rows(out + "/roughness.png", w, h, 1, 16, lambda y: r16[y].tobytes())


def write_tiff(path, w, h, pixel, icc=None):
    """An 8-bit RGB TIFF, uncompressed, with icc embedded as it is (TIFF, unlike
    libpng, does not check a profile against the image)."""
    pix = bytes(int(round(min(1.0, max(0.0, v)) * 255)) for y in range(h) for x in range(w) for v in pixel(x, y))
    extra = struct.pack("<3H", 8, 8, 8) + bytes(2)
    tags = [(256, 4, 1, w), (257, 4, 1, h), (258, 3, 3, None), (259, 3, 1, 1), (262, 3, 1, 2), (273, 4, 1, None),
            (277, 3, 1, 3), (278, 4, 1, h), (279, 4, 1, len(pix)), (284, 3, 1, 1)]
    if icc is not None:
        tags.append((34675, 7, len(icc), None))
    at = 8 + 2 + 12 * len(tags) + 4
    bits_at, icc_at = at, at + len(extra)
    pix_at = icc_at + (len(icc) + len(icc) % 2 if icc else 0)
    ifd = struct.pack("<H", len(tags))
    for tag, typ, n, v in tags:
        v = {258: bits_at, 273: pix_at, 34675: icc_at}.get(tag, v)
        ifd += struct.pack("<HHI", tag, typ, n) + (struct.pack("<HH", v, 0) if typ == 3 and n == 1 else struct.pack("<I", v))
    with open(path, "wb") as f:
        f.write(b"II*\0" + struct.pack("<I", 8) + ifd + bytes(4) + extra)
        if icc:
            f.write(icc + bytes(len(icc) % 2))
        f.write(pix)


def write_exr(path, w, h, pixel, chroma=None):
    """An uncompressed RGB float OpenEXR, with a chromaticities attribute (red,
    green, blue, white CIE xy) when chroma is given."""
    def attr(name, typ, data):
        return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<i", len(data)) + data
    chl = b"".join(c + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in (b"B", b"G", b"R")) + b"\0"
    box = struct.pack("<4i", 0, 0, w - 1, h - 1)
    head = (b"\x76\x2f\x31\x01" + struct.pack("<i", 2) + attr("channels", "chlist", chl)
            + attr("compression", "compression", b"\0") + attr("dataWindow", "box2i", box)
            + attr("displayWindow", "box2i", box) + attr("lineOrder", "lineOrder", b"\0")
            + attr("pixelAspectRatio", "float", struct.pack("<f", 1)) + attr("screenWindowCenter", "v2f", struct.pack("<2f", 0, 0))
            + attr("screenWindowWidth", "float", struct.pack("<f", 1)))
    if chroma is not None:
        head += attr("chromaticities", "chromaticities", struct.pack("<8f", *chroma))
    head += b"\0"
    size = 3 * 4 * w
    start = len(head) + 8 * h
    table = b"".join(struct.pack("<Q", start + y * (8 + size)) for y in range(h))
    rows = b""
    for y in range(h):
        px = [pixel(x, y) for x in range(w)]
        rows += struct.pack("<ii", y, size) + b"".join(struct.pack("<%df" % w, *[p[c] for p in px]) for c in (2, 1, 0))
    with open(path, "wb") as f:
        f.write(head + table + rows)


# ACEScg's primaries (AP1) and white (the ACES white, about D60)
ACESCG = (0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767)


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
    # mkmaps.py png PATH W H BITS PROFILE R,G,B [X,Y=R,G,B ...]: an RGB PNG of one
    # stored colour (single pixels set otherwise) with a named profile embedded
    # (named_profile; "none" for none); grey with one value
    # mkmaps.py tiff PATH W H 8 PROFILE R,G,B [...]: the same as an RGB TIFF
    if sys.argv[1] in ("png", "tiff"):
        w, h, bits, prof = int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
        base = [float(x) for x in sys.argv[7].split(",")]
        px = {}
        for a in sys.argv[8:]:
            at, c = a.split("=")
            px[tuple(int(v) for v in at.split(","))] = [float(v) for v in c.split(",")]
        icc = None if prof == "none" else named_profile(prof)
        if sys.argv[1] == "tiff":
            write_tiff(sys.argv[2], w, h, lambda x, y: px.get((x, y), base), icc)
        else:
            write_png(sys.argv[2], w, h, len(base), lambda x, y: px.get((x, y), base), bits, icc)
    # mkmaps.py exr PATH W H CHROMA R,G,B: a float map of one linear colour with
    # chromaticities acescg, srgb (Rec. 709's), zero (not coordinates) or none
    elif sys.argv[1] == "exr":
        w, h, ch = int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
        base = [float(x) for x in sys.argv[6].split(",")]
        chroma = {"acescg": ACESCG, "srgb": (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290), "none": None,
                  "zero": (0,) * 8}[ch]
        write_exr(sys.argv[2], w, h, lambda x, y: base, chroma)
    elif sys.argv[1] == "pfm":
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
        # varying smoothly across the whole map (16-bit: many distinct values);
        # with "packed" after H, metallic and roughness go into glTF's one
        # metallic-roughness.png instead (16-bit: occlusion 1, roughness, metallic)
        out, w, h = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
        packed = sys.argv[5:] == ["packed"]
        mats = [((1.0, 0.766, 0.336), 1), ((0.955, 0.638, 0.538), 1), ((0.6, 0.05, 0.04), 0),
                ((0.05, 0.12, 0.5), 0), ((0.8, 0.8, 0.78), 0)]

        def mat(x, y):
            return mats[(x * 8 // w + 3 * (y * 8 // h)) % len(mats)]

        enc = lambda v: 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
        write_png(out + "/base-color.png", w, h, 3, lambda x, y: [enc(c) for c in mat(x, y)[0]], 8)
        rough = lambda x, y: 0.1 + 0.7 * (x + y) / (w + h)
        if packed:
            write_png(out + "/metallic-roughness.png", w, h, 3, lambda x, y: (1, rough(x, y), mat(x, y)[1]), 16)
        else:
            write_png(out + "/metallic.png", w, h, 1, lambda x, y: (mat(x, y)[1],), 8)
            write_png(out + "/roughness.png", w, h, 1, lambda x, y: (rough(x, y),), 16)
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

        idx = lambda y: (x * 8 // w + 3 * (y * 8 // h)) % len(mats)
        write = lambda path, nch, bits, rows: write_png_rows(path, w, h, nch, bits, rows)
        write(out + "/base-color.png", 3, 8, lambda y: col[idx(y)].tobytes())
        write(out + "/metallic.png", 1, 8, lambda y: met[idx(y)].tobytes())
        rough = lambda y: np.round(np.clip(0.1 + 0.7 * (x + y) / (w + h), 0, 1) * 65535).astype(">u2").tobytes()
        write(out + "/roughness.png", 1, 16, rough)
    elif sys.argv[1] == "noisy":
        # mkmaps.py noisy DIR W H [SEED]: a photograph-like set (noisy_maps)
        noisy_maps(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]) if len(sys.argv) > 5 else 1)
    elif sys.argv[1] == "gradient":
        w, bits = int(sys.argv[3]), int(sys.argv[4])
        write_png(sys.argv[2], w, 1, 1, lambda x, y: (x / (w - 1),), bits)
