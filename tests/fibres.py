"""fibres.py CMD ...: numbers from route and mesh-fibers streams for the tests,
read with formats/afs.py (a second reader, independent of the C one).

  linear F W          max |u - x/W| and |v - y/W| over the grid
  at F X Y Z          u v trilinearly at a point
  diff F G            max |difference| of the u and v fields of two route outputs
  stat F COL AGG      a column of the fibres table over connected fibres: AGG is
                      median, max, min or mean; COL may be ratio (max/mean curvature)
  count F             fibres and connected fibres
  ends F              median z-component of the first segment's direction and
                      median x-component of the last one (connected fibres)
  slot F Z0 Z1        min and max x of the points of connected fibres in Z0 <= z <= Z1
"""
import os
import sys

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


def main(a):
    cmd = a[1]
    if cmd == "linear":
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
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
