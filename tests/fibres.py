"""fibres.py CMD ...: numbers from route and mesh-fibers streams for the tests,
read with formats/afs.py (a second reader, independent of the C one).

  linear F W          max |u - x/W| and |v - y/W| over the grid
  at F X Y Z          u v trilinearly at a point
  diff F G            max |difference| of the u and v fields of two route outputs
  stat F COL AGG      a column of the fibres table over connected fibres: AGG is
                      median, max, min or mean; COL may be ratio (max/mean curvature)
  count F             fibres and connected fibres
  printed F           fibres with a core in the print, and their narrowest core
  scaled F G K        G against F scaled by K: the largest difference of the base
                      and hit points of connected fibres over K times F's base
                      extent, and the ratio of median mean curvatures (G's times K)
  prusaconfig F       the 3MF F's PrusaSlicer model config, on one line
  noconfig F G        writes G: the 3MF F without PrusaSlicer's config
  gcvf F              a GrabCAD voxel job: XDpi YDpi SliceThicknessNanoMeter width
                      height slices, the PNG members, the core and cladding voxel
                      counts ConfigFile.xml gives and those the PNGs hold, the
                      material names, and the core voxels touching empty space or
                      the image's edge (0 when the walls have their skin)
  gcvfzlib F          the layers' compressed bytes in the .gcvf F, the same layers
                      deflated by zlib at levels 6 and 1 (the bench's peers), and
                      zlib's seconds of thread time at each
  gcvfslices F D K    voxels where the .gcvf F's layers and the --slices folder D
                      (grey PNGs by OpenImageIO) disagree, in every K-th layer,
                      and the layers compared
  extent F            the x and y span of the connected fibres' base points
  starts F            fibres that never start, the distinct transmissions they are
                      given, and fibres that start and are lost
  ends F              median z-component of the first segment's direction and
                      median x-component of the last one (connected fibres)
  slot F Z0 Z1        min and max x of the points of connected fibres in Z0 <= z <= Z1
  hexgap F            the smallest distance between two connected fibres' base
                      hexagons, and the smallest hexagon area
  roundtrip A B       the fraction of B's lit pixels within 0.1 of A (PPM images
                      of one size)
  stl OBJ OUT ascii|binary   writes the OBJ's triangles as an STL triangle soup
                      (every corner repeated, as CAD writes it; binary in float32)
  pixels P F X0 Y0 X1 Y1 N   for N connected fibres spread over the table: the
                      projector image P's grey level at each fibre's base centre
                      (base rectangle X0..Y1) and the fibre's transmission
"""
import os
import sys
import zipfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "formats"))
import afs  # noqa: E402
import numpy as np  # noqa: E402


def frames(path):
    return list(afs.read(path))


def table(fr, name):
    for f in fr:
        if f.kind == "table" and f.meta.get("table") == name:
            return f
    sys.exit("fibres.py: no %s table" % name)


def grid(path):
    g = frames(path)[0]
    return g, g.axis("x").coords(), g.axis("y").coords(), g.axis("z").coords()


def trilinear(g, x, y, z, p):
    h = x[1] - x[0]
    q = [(p[0] - x[0]) / h, (p[1] - y[0]) / h, (p[2] - z[0]) / h]
    i = [int(np.floor(c)) for c in q]
    t = [c - k for c, k in zip(q, i)]
    out = np.zeros(2)
    for a in range(8):
        b = [(a >> k) & 1 for k in range(3)]
        w = np.prod([t[k] if b[k] else 1 - t[k] for k in range(3)])
        out += w * g.data[i[2] + b[2], i[1] + b[1], i[0] + b[0], :]
    return out


def fibre_table(path):
    t = table(frames(path), "fibres")
    cols = list(t.axis("col").labels)
    d = t.data
    return d[d[:, cols.index("connected")] > 0.5], cols


def ppm(path):
    b = open(path, "rb").read()
    parts, pos = [], 0
    while len(parts) < 4:
        while b[pos:pos + 1].isspace():
            pos += 1
        end = pos
        while not b[end:end + 1].isspace():
            end += 1
        parts.append(b[pos:end])
        pos = end
    w, h = int(parts[1]), int(parts[2])
    return np.frombuffer(b[pos + 1:pos + 1 + 3 * w * h], dtype=np.uint8).reshape(h, w, 3) / 255.0


def png_idat(b, ctype):
    """The width, height and deflated data of an 8-bit PNG of colour type ctype
    (0 grey, 6 RGBA)."""
    import struct
    pos, idat = 8, b""
    while pos < len(b):
        n, kind = struct.unpack(">I4s", b[pos:pos + 8])
        if kind == b"IHDR":
            w, h, depth, ct = struct.unpack(">IIBB", b[pos + 8:pos + 18])
            assert depth == 8 and ct == ctype, "not 8-bit colour type %d" % ctype
        elif kind == b"IDAT":
            idat += b[pos + 8:pos + 8 + n]
        pos += 12 + n
    return w, h, idat


def png_rgba(b):
    """An 8-bit RGBA PNG whose rows are all filter 0 (what png_encode_indexed writes)."""
    import zlib
    w, h, idat = png_idat(b, 6)
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 4 * w + 1)
    assert (raw[:, 0] == 0).all(), "a row filter other than none"
    return raw[:, 1:].reshape(h, w, 4)


def png_grey(path):
    """An 8-bit grey PNG with any row filters (as libpng writes it)."""
    import zlib
    w, h, idat = png_idat(open(path, "rb").read(), 0)
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, w + 1)
    out, prev = np.zeros((h, w), dtype=np.int32), np.zeros(w, dtype=np.int32)
    for y in range(h):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if f == 2:
            line = (line + prev) & 255
        elif f == 1:
            line = np.cumsum(line) & 255
        elif f in (3, 4):
            for x in range(w):
                a = line[x - 1] if x else 0
                c = prev[x - 1] if x else 0
                if f == 3:
                    p = (a + prev[x]) // 2
                else:
                    q = a + prev[x] - c
                    pa, pb, pc = abs(q - a), abs(q - prev[x]), abs(q - c)
                    p = a if pa <= pb and pa <= pc else prev[x] if pb <= pc else c
                line[x] = (line[x] + p) & 255
        out[y], prev = line, line
    return out


def segdist(p, a, b):
    t = np.clip(np.dot(p - a, b - a) / max(np.dot(b - a, b - a), 1e-300), 0, 1)
    return np.hypot(*(a + t * (b - a) - p))


def polydist(P, Q):
    return min(min(segdist(p, Q[k], Q[(k + 1) % 6]) for p in P for k in range(6)),
               min(segdist(q, P[k], P[(k + 1) % 6]) for q in Q for k in range(6)))


def write_3mf(obj, out, unit, scale):
    """An OBJ's vertices and faces (fans) as a 3MF build of one mesh object, its
    coordinates times scale, drawn in unit (micron, millimeter, centimeter, inch,
    foot, meter), without lib3mf."""
    import zipfile
    v, f = [], []
    for line in open(obj):
        w = line.split()
        if w and w[0] == "v":
            v.append([float(x) * scale for x in w[1:4]])
        elif w and w[0] == "f":
            ix = [int(x.split("/")[0]) - 1 for x in w[1:]]
            f += [(ix[0], ix[k], ix[k + 1]) for k in range(1, len(ix) - 1)]
    xml = ['<?xml version="1.0" encoding="UTF-8"?>',
           '<model unit="%s" xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">' % unit,
           '<resources><object id="1" type="model"><mesh><vertices>']
    xml += ['<vertex x="%.9g" y="%.9g" z="%.9g"/>' % tuple(p) for p in v]
    xml += ['</vertices><triangles>'] + ['<triangle v1="%d" v2="%d" v3="%d"/>' % t for t in f]
    xml += ['</triangles></mesh></object></resources><build><item objectid="1"/></build></model>']
    ct = ('<?xml version="1.0" encoding="UTF-8"?><Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
          '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
          '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>')
    rels = ('<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
            '<Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>'
            '</Relationships>')
    with zipfile.ZipFile(out, "w") as z:
        for name, data in (("[Content_Types].xml", ct), ("_rels/.rels", rels), ("3D/3dmodel.model", "\n".join(xml))):
            z.writestr(zipfile.ZipInfo(name, (1980, 1, 1, 0, 0, 0)), data)


def main(a):
    cmd = a[1]
    if cmd == "3mf":
        # fibres.py 3mf OBJ OUT UNIT SCALE
        write_3mf(a[2], a[3], a[4], float(a[5]))
    elif cmd == "linear":
        g, x, y, z = grid(a[2])
        w = float(a[3])
        eu = np.abs(g.data[..., 0] - x[None, None, :] / w).max()
        ev = np.abs(g.data[..., 1] - y[None, :, None] / w).max()
        print("%.3g" % max(eu, ev))
    elif cmd == "at":
        g, x, y, z = grid(a[2])
        print("%.12g %.12g" % tuple(trilinear(g, x, y, z, [float(v) for v in a[3:6]])))
    elif cmd == "diff":
        print("%.3g" % np.abs(frames(a[2])[0].data - frames(a[3])[0].data).max())
    elif cmd == "stat":
        d, cols = fibre_table(a[2])
        if a[3] == "ratio":
            v = d[:, cols.index("max_curvature")] / np.maximum(d[:, cols.index("mean_curvature")], 1e-300)
        else:
            v = d[:, cols.index(a[3])]
        print("%.6g" % {"median": np.median, "max": np.max, "min": np.min, "mean": np.mean}[a[4]](v))
    elif cmd == "scaled":
        (d, cols), (e, _) = fibre_table(a[2]), fibre_table(a[3])
        k = float(a[4])
        if d.shape != e.shape:
            sys.exit("fibres.py: %d and %d connected fibres" % (len(d), len(e)))
        c = [cols.index(n) for n in ("base_x", "base_y", "hit_x", "hit_y", "hit_z")]
        ext = np.ptp(d[:, c[:2]], axis=0).max()
        m = cols.index("mean_curvature")
        print("%.3g %.9f" % (np.abs(e[:, c] / k - d[:, c]).max() / ext, np.median(e[:, m]) * k / np.median(d[:, m])))
    elif cmd == "printed":
        t = table(frames(a[2]), "fibres")
        cols = list(t.axis("col").labels)
        d = t.data[t.data[:, cols.index("printed")] > 0.5]
        print(len(d), "%.6g" % d[:, cols.index("min_core")].min())
    elif cmd == "starts":
        t = table(frames(a[2]), "fibres")
        cols = list(t.axis("col").labels)
        d = t.data
        st, co = d[:, cols.index("started")] > 0.5, d[:, cols.index("connected")] > 0.5
        tr = sorted(set(d[~st, cols.index("transmission")]))
        print(int((~st).sum()), ",".join("%g" % v for v in tr) or "none", int((st & ~co).sum()))
    elif cmd == "prusaconfig":
        print(zipfile.ZipFile(a[2]).read("Metadata/Slic3r_PE_model.config").decode().replace("\n", ""))
    elif cmd == "noconfig":
        z, o = zipfile.ZipFile(a[2]), zipfile.ZipFile(a[3], "w")
        for n in z.namelist():
            if "Slic3r" not in n:
                o.writestr(n, z.read(n))
        o.close()
    elif cmd == "gcvf":
        import re
        z = zipfile.ZipFile(a[2])
        if z.testzip() is not None:
            sys.exit("fibres.py: a bad member in %s" % a[2])
        cfg = z.read("ConfigFile.xml").decode()
        tag = lambda t: re.search("<%s>([^<]*)</%s>" % (t, t), cfg).group(1)
        mats = re.findall(r"<Name>([^<]*)</Name>\s*<RGBA>([^<]*)</RGBA>\s*<VoxelCount>(\d+)</VoxelCount>", cfg)
        colour = {tuple(int(v) for v in rgba.split()): (name, int(n)) for name, rgba, n in mats}
        pngs = sorted((n for n in z.namelist() if n.startswith("layer_")), key=lambda n: int(n[6:-4]))
        counted, exposed = {}, 0
        for n in pngs:
            img = png_rgba(z.read(n))
            for c in colour:
                counted[c] = counted.get(c, 0) + int((img == np.array(c, dtype=np.uint8)).all(axis=2).sum())
            core = (img == np.array(mats[0][1].split(), dtype=np.uint8)).all(axis=2)
            empty = (img == np.array(tag("BackGroundMaterialRGBA").split(), dtype=np.uint8)).all(axis=2)
            pad = np.pad(empty, 1, constant_values=True)
            near = pad[:-2, 1:-1] | pad[2:, 1:-1] | pad[1:-1, :-2] | pad[1:-1, 2:]
            exposed += int((core & near).sum())
        c0 = tuple(int(v) for v in mats[0][1].split())
        c1 = tuple(int(v) for v in mats[1][1].split())
        print(tag("XDpi"), tag("YDpi"), tag("SliceThicknessNanoMeter"), tag("SliceWidth"), tag("SliceHeight"),
              tag("NumberOfSlices"), len(pngs), colour[c0][1], colour[c1][1], counted[c0], counted[c1],
              mats[0][0], mats[1][0], exposed)
    elif cmd == "gcvfzlib":
        import time
        import zlib
        z, n, t = zipfile.ZipFile(a[2]), [0, 0, 0], [0.0, 0.0]
        for m in z.namelist():
            if m.startswith("layer_"):
                idat = png_idat(z.read(m), 6)[2]
                raw = zlib.decompress(idat)
                n[0] += len(idat)
                for k, level in enumerate((6, 1)):
                    t0 = time.thread_time()
                    n[1 + k] += len(zlib.compress(raw, level))
                    t[k] += time.thread_time() - t0
        print(*n, "%.3f %.3f" % tuple(t))
    elif cmd == "gcvfslices":
        z, bad, nl = zipfile.ZipFile(a[2]), 0, 0
        grey = {(0, 0, 0, 255): 0, (128, 128, 128, 255): 128, (255, 255, 255, 255): 255}
        for m in sorted((n for n in z.namelist() if n.startswith("layer_")), key=lambda n: int(n[6:-4]))[::int(a[4])]:
            img = png_rgba(z.read(m))
            want = np.full(img.shape[:2], -1)
            for c, g in grey.items():
                want[(img == np.array(c, dtype=np.uint8)).all(axis=2)] = g
            got = png_grey(os.path.join(a[3], "slice-%05d.png" % int(m[6:-4])))
            bad += int((got != want).sum()) if got.shape == want.shape else want.size
            nl += 1
        print(bad, nl)
    elif cmd == "extent":
        d, cols = fibre_table(a[2])
        print("%.4f %.4f" % tuple(np.ptp(d[:, [cols.index("base_x"), cols.index("base_y")]], axis=0)))
    elif cmd == "count":
        t = table(frames(a[2]), "fibres")
        c = t.data[:, list(t.axis("col").labels).index("connected")]
        print(len(c), int((c > 0.5).sum()))
    elif cmd in ("ends", "slot"):
        fr = frames(a[2])
        pl = fr[0]
        ch = list(pl.axis("channel").labels)
        p = pl.data
        t = table(fr, "fibres")
        conn = t.data[:, list(t.axis("col").labels).index("connected")] > 0.5
        line = p[:, ch.index("line")].astype(int)
        xyz = p[:, [ch.index("x"), ch.index("y"), ch.index("z")]]
        if cmd == "slot":
            z0, z1 = float(a[3]), float(a[4])
            sel = conn[line] & (xyz[:, 2] >= z0) & (xyz[:, 2] <= z1)
            print("%.6g %.6g" % (xyz[sel, 0].min(), xyz[sel, 0].max()))
            return
        first, last = [], []
        for k in np.nonzero(conn)[0]:
            q = xyz[line == k]
            if len(q) < 3:
                continue
            d0, d1 = q[1] - q[0], q[-1] - q[-2]
            first.append(d0[2] / np.linalg.norm(d0))
            last.append(d1[0] / np.linalg.norm(d1))
        print("%.6g %.6g" % (np.median(first), np.median(last)))
    elif cmd == "hexgap":
        d, cols = fibre_table(a[2])
        hx = d[:, cols.index("hex0_x"):cols.index("hex0_x") + 12].reshape(-1, 6, 2)
        c = hx.mean(axis=1)
        best, area = np.inf, np.inf
        for i in range(len(hx)):
            p = hx[i]
            area = min(area, 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1))))
            near = np.nonzero(np.hypot(*(c - c[i]).T) < 3 * np.median(np.ptp(p, axis=0)))[0]
            for j in near:
                if j <= i:
                    continue
                best = min(best, polydist(p, hx[j]))
        print("%.6g %.6g" % (best, area))
    elif cmd == "stl":
        v, tris = [], []
        for line in open(a[2]):
            w = line.split()
            if w and w[0] == "v":
                v.append([float(c) for c in w[1:4]])
            elif w and w[0] == "f":
                idx = [int(c.split("/")[0]) for c in w[1:]]
                idx = [i - 1 if i > 0 else len(v) + i for i in idx]
                tris += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
        if a[4] == "binary":
            import struct
            with open(a[3], "wb") as f:
                f.write(b"fibres.py".ljust(80, b" ") + struct.pack("<I", len(tris)))
                for t in tris:
                    f.write(struct.pack("<12fH", 0, 0, 0, *[c for i in t for c in v[i]], 0))
        else:
            with open(a[3], "w") as f:
                f.write("solid test\n")
                for t in tris:
                    f.write("facet normal 0 0 0\nouter loop\n")
                    f.write("".join("vertex %.17g %.17g %.17g\n" % tuple(v[i]) for i in t))
                    f.write("endloop\nendfacet\n")
                f.write("endsolid test\n")
    elif cmd == "roundtrip":
        A, B = ppm(a[2]), ppm(a[3])
        lit = B.sum(axis=2) > 0.05
        good = (np.abs(A - B).max(axis=2) < 0.1) & lit
        print("%.4f" % (good.sum() / max(lit.sum(), 1)))
    elif cmd == "pixels":
        P = ppm(a[2])
        d, cols = fibre_table(a[3])
        x0, y0, x1, y1 = map(float, a[4:8])
        H, W = P.shape[:2]
        for k in np.linspace(0, len(d) - 1, int(a[8])).astype(int):
            bx, by = d[k, cols.index("base_x")], d[k, cols.index("base_y")]
            px, py = int((bx - x0) / (x1 - x0) * W), int((y1 - by) / (y1 - y0) * H)
            print("%.6g %.6g" % (P[py, px, 0], d[k, cols.index("transmission")]))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
