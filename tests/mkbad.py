"""mkbad.py CASE GOOD BAD: writes a defective copy of the first frame of stream GOOD.

Cases: truncated-header, truncated-payload, bad-magic, bad-version, header-crc,
payload-crc, absurd-dims, flat-fields (an f64 frame's values all 0.5, the rest of
the stream kept), nan (the first payload value of a float frame made NaN,
with both CRCs recomputed, so only the value rule can catch it).
"""
import struct
import sys
import zlib

case, good, bad = sys.argv[1:4]
b = bytearray(open(good, "rb").read())
hlen, plen = struct.unpack("<IQ", b[12:24])
end = 28 + hlen + plen + 4
b = b[:end]
text = bytes(b[24 : 24 + hlen]).decode()
ptype = [l.split(" ")[1] for l in text.split("\n") if l.startswith("type ")][0]


def frame(text, payload):
    t = text.encode()
    fixed = b[:8] + struct.pack("<IIQ", 1, len(t), len(payload))
    return (fixed + t + struct.pack("<I", zlib.crc32(fixed + t)) + payload
            + struct.pack("<I", zlib.crc32(payload)))


payload = bytes(b[28 + hlen : 28 + hlen + plen])
if case == "truncated-header":
    out = b[:30]
elif case == "truncated-payload":
    out = b[: 28 + hlen + plen // 2]
elif case == "bad-magic":
    out = b"XFSFRM\r\n" + b[8:]
elif case == "bad-version":
    out = b[:8] + struct.pack("<I", 2) + b[12:]
elif case == "header-crc":
    out = b[:]
    out[24 + hlen // 2] ^= 1
elif case == "payload-crc":
    out = b[:]
    out[28 + hlen + plen // 2] ^= 1
elif case == "absurd-dims":
    # the first two axes get 2^31-1 entries: the shape then overflows 64 bits
    lines, grown = text.split("\n"), []
    for i, l in enumerate(lines):
        f = l.split(" ")
        if f[0] == "axis" and len(grown) < 2:
            f[2] = "2147483647"
            grown.append(f[1])
            lines[i] = " ".join(f)
    lines = [l for l in lines if not (l.startswith("labels ") and l.split(" ")[1] in grown)]
    t = "\n".join(lines).encode()
    fixed = b[:8] + struct.pack("<IIQ", 1, len(t), plen)
    out = fixed + t + struct.pack("<I", zlib.crc32(fixed + t)) + payload + struct.pack("<I", zlib.crc32(payload))
elif case == "nan":
    nan = struct.pack("<f", float("nan")) if ptype == "f32" else struct.pack("<d", float("nan"))
    out = frame(text, nan + payload[len(nan):])
elif case == "flat-fields":
    # a grid whose u and v are constant: no tangent anywhere; later frames kept
    import array
    vals = array.array("d", [0.5] * (plen // 8)).tobytes()
    out = frame(text, vals) + bytes(open(good, "rb").read()[end:])
else:
    sys.exit("mkbad.py: unknown case " + case)
open(bad, "wb").write(out)
