"""fieldframes.py: frames of formats/field-protocol.md by hand, for the tests.
As a program: reads lines "SEQ CMD PAYLOAD-HEX", "gap N" (N x 10 ms of silence
for tests/firmware/host_test.c) and "raw HEX" (bytes as they are: a half frame) and
writes the stream. As a module: crc8, frame."""
import sys


def crc8(p):
    c = 0
    for x in p:
        c ^= x
        for _ in range(8):
            c = ((c << 1) ^ 0x07) & 0xFF if c & 0x80 else (c << 1) & 0xFF
    return c


def frame(seq, cmd, pay=b""):
    body = bytes([seq, cmd, len(pay)]) + pay
    return b"\xa5" + body + bytes([crc8(body)])


if __name__ == "__main__":
    out = bytearray()
    for line in sys.stdin:
        w = line.split()
        if w[0] == "gap":
            out += bytes([0xFF, int(w[1])])
        elif w[0] == "raw":
            out += bytes.fromhex(w[1])
        else:
            out += frame(int(w[0]), int(w[1]), bytes.fromhex(w[2]) if len(w) > 2 else b"")
    sys.stdout.buffer.write(out)
