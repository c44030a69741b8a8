#!/usr/bin/env python3
"""shapes.py: parameterised test surfaces for route(1), as OBJ with one (u, v) per
vertex (vt). Sizes in mm.

  shapes.py plane W N        a W x W square at z = 0 facing +z, (u, v) = (x, y)/W
  shapes.py turn W N         the square stood up at x = 0 facing +x: (u, v) = (y, z)/W
  shapes.py dome R N [in]    a hemisphere of radius R (polar angle up to 85 degrees),
                             azimuthal equidistant (u, v); facing out, or in with "in"
  shapes.py wave W N         a W x 0.625 W sheet facing +z (N x 0.625 N cells), waves
                             0.0625 W high, one and a half along x, half a wave
                             along y; no (u, v), so
                             route parameterises it (its (u, v) then bulges past the
                             sheet's outline on the base)
  shapes.py height W N       a W x W height field facing +z, (u, v) = (x, y)/W: hills
                             at three scales (a wave across, 2.5 and 5.5 along), at
                             most 0.08 W high; a relief of the size people print
"""
import math
import sys


def write(verts, uvs, faces, out):
    for v in verts:
        out.write("v %.9g %.9g %.9g\n" % v)
    for t in uvs:
        out.write("vt %.9g %.9g\n" % t)
    for f in faces:
        out.write("f %s\n" % " ".join("%d/%d" % (i + 1, i + 1) if uvs else "%d" % (i + 1) for i in f))


def square(w, n, place, m=None):
    # n x m cells (m = n unless given)
    verts, uvs, faces, m = [], [], [], n if m is None else m
    for j in range(m + 1):
        for i in range(n + 1):
            a, b = i / n, j / m
            verts.append(place(a * w, b * w))
            uvs.append((a, b))
    for j in range(m):
        for i in range(n):
            p = j * (n + 1) + i
            faces += [(p, p + 1, p + n + 2), (p, p + n + 2, p + n + 1)]
    return verts, uvs, faces


def dome(r, n, inward):
    tmax = math.radians(85)
    k = 6 * n
    verts, uvs, faces = [(0.0, 0.0, r)], [(0.5, 0.5)], []
    for i in range(1, n + 1):
        t = tmax * i / n
        for j in range(k):
            p = 2 * math.pi * j / k
            verts.append((r * math.sin(t) * math.cos(p), r * math.sin(t) * math.sin(p), r * math.cos(t)))
            s = 0.5 * t / tmax
            uvs.append((0.5 + s * math.cos(p), 0.5 + s * math.sin(p)))
    ring = lambda i, j: 1 + (i - 1) * k + j % k
    for j in range(k):
        faces.append((0, ring(1, j), ring(1, j + 1)))
    for i in range(1, n):
        for j in range(k):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
            faces += [(a, c, d), (a, d, b)]
    if inward:
        faces = [(f[0], f[2], f[1]) for f in faces]
    return verts, uvs, faces


def main(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    kind, size, n = argv[1], float(argv[2]), int(argv[3])
    if kind == "plane":
        shape = square(size, n, lambda x, y: (x, y, 0.0))
    elif kind == "turn":
        shape = square(size, n, lambda y, z: (0.0, y, z))
        # facing +x: the square's (y, z) winding must be counter-clockwise seen from +x
    elif kind == "dome":
        shape = dome(size, n, len(argv) > 4 and argv[4] == "in")
    elif kind == "height":
        def z(a, b):
            return 0.08 * size * (0.6 * math.sin(2 * math.pi * a) * math.cos(math.pi * b)
                                  + 0.3 * math.sin(5 * math.pi * a + 1) * math.sin(4 * math.pi * b)
                                  + 0.1 * math.sin(11 * math.pi * a) * math.cos(9 * math.pi * b + 0.5))
        shape = square(size, n, lambda x, y: (x, y, z(x / size, y / size)))
    elif kind == "wave":
        h = 0.625 * size
        shape = square(1.0, n, lambda a, b: (a * size, b * h, 0.0625 * size * math.sin(3 * math.pi * a) * math.cos(math.pi * b)),
                       round(0.625 * n))
        shape = (shape[0], [], shape[2])
    else:
        sys.exit("shapes.py: unknown shape %r" % kind)
    write(*shape, sys.stdout)


if __name__ == "__main__":
    main(sys.argv)
