"""afs.py: read appfab streams (formats/stream.md) into numpy arrays.

    import afs
    for frame in afs.read("curves.afs"):
        print(frame.kind, frame.data.shape, frame.axis("theta_h").coords())

Written from formats/stream.md alone, as a second reader; the appfab test suite
checks it against the C reader.
"""
import struct
import zlib

import numpy as np

MAGIC = b"AFSFRM\r\n"
VERSION = 1
DTYPES = {"f32": "<f4", "f64": "<f8", "i32": "<i4", "u8": "u1"}


class FormatError(Exception):
    pass


class Axis:
    def __init__(self, name, count, sampling=None, a=None, b=None):
        self.name, self.count, self.sampling, self.a, self.b = name, count, sampling, a, b
        self.labels = None

    def coords(self):
        i = np.arange(self.count, dtype=float)
        if self.sampling == "uniform":
            return self.a + i * (self.b - self.a) / max(self.count - 1, 1)
        if self.sampling == "midpoint":
            return self.a + (i + 0.5) * (self.b - self.a) / self.count
        if self.sampling == "regular":
            return self.a + i * self.b
        return i


class Frame:
    def __init__(self):
        self.kind, self.type, self.axes, self.meta, self.data = None, None, [], {}, None

    def axis(self, name):
        for ax in self.axes:
            if ax.name == name:
                return ax
        raise KeyError(name)


def _unescape(v):
    out, i = [], 0
    while i < len(v):
        if v[i] == "\\":
            nxt = v[i + 1 : i + 2]
            if nxt not in ("\\", "n"):
                raise FormatError("bad escape in meta value")
            out.append("\n" if nxt == "n" else "\\")
            i += 2
        else:
            out.append(v[i])
            i += 1
    return "".join(out)


def _parse_header(text, fr):
    for line in text.split("\n")[:-1]:
        word, _, rest = line.partition(" ")
        if word == "kind":
            fr.kind = rest
        elif word == "type":
            if rest not in DTYPES:
                raise FormatError("unknown element type " + rest)
            fr.type = rest
        elif word == "axis":
            f = rest.split(" ")
            if len(f) == 2:
                fr.axes.append(Axis(f[0], int(f[1])))
            elif len(f) == 5:
                fr.axes.append(Axis(f[0], int(f[1]), f[2], float(f[3]), float(f[4])))
            else:
                raise FormatError("bad axis line: " + line)
        elif word == "labels":
            f = rest.split(" ")
            ax = fr.axis(f[0])
            if len(f) - 1 != ax.count:
                raise FormatError("label count does not match axis " + ax.name)
            ax.labels = f[1:]
        elif word == "meta":
            k, _, v = rest.partition("=")
            fr.meta[k] = _unescape(v)
        else:
            raise FormatError("unexpected header line: " + line)


def _exact(fp, n, what):
    b = fp.read(n)
    if len(b) != n:
        raise FormatError("truncated " + what)
    return b


def read(source):
    """Yields the frames of a stream given as a path or a binary file object."""
    fp = open(source, "rb") if isinstance(source, str) else source
    while True:
        fixed = fp.read(24)
        if not fixed:
            return
        if len(fixed) < 24:
            raise FormatError("truncated header")
        if fixed[:8] != MAGIC:
            raise FormatError("bad magic")
        version, hlen, plen = struct.unpack("<IIQ", fixed[8:])
        if version != VERSION:
            raise FormatError("unsupported version %d" % version)
        if not 1 <= hlen <= 65536:
            raise FormatError("header length out of range")
        text = _exact(fp, hlen, "header")
        (crc,) = struct.unpack("<I", _exact(fp, 4, "header"))
        if zlib.crc32(fixed + text) != crc:
            raise FormatError("header CRC mismatch")
        fr = Frame()
        _parse_header(text.decode("ascii"), fr)
        shape = tuple(ax.count for ax in fr.axes)
        dtype = np.dtype(DTYPES[fr.type])
        if int(np.prod(shape, dtype=object)) * dtype.itemsize != plen:
            raise FormatError("payload length does not match the shape")
        payload = _exact(fp, plen, "payload")
        (crc,) = struct.unpack("<I", _exact(fp, 4, "payload"))
        if zlib.crc32(payload) != crc:
            raise FormatError("payload CRC mismatch")
        fr.data = np.frombuffer(payload, dtype=dtype).reshape(shape)
        yield fr
