"""rawlink.py DEVICE: talks to a field controller on DEVICE frame by frame, for the
tests. Reads lines "SEQ CMD PAYLOAD-HEX", "raw HEX" (bytes as they are), "sleep MS"
and "await calibration" (at most 2 s, as a host waits for the answer) from standard
input; prints each answer: "ack SEQ STATUS", "announce
ARMED TRIP", "calibration OHM0 .. OHM4 SUPPLY_MV" (0.1 ohm, mV)."""
import os, select, sys, termios, time
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from fieldframes import crc8, frame

fd = os.open(sys.argv[1], os.O_RDWR | os.O_NOCTTY)
t = termios.tcgetattr(fd)
t[0] = t[1] = t[3] = 0
t[2] = termios.CS8 | termios.CREAD | termios.CLOCAL
termios.tcsetattr(fd, termios.TCSANOW, t)
buf = bytearray()


def drain(seconds, until=None):
    end = time.time() + seconds
    while True:
        left = end - time.time()
        if left <= 0 or (until is not None and until in buf):
            break
        if select.select([fd], [], [], left)[0]:
            buf.extend(os.read(fd, 256))
    while buf:
        n = {0x5A: 4, 0x5B: 14, 0x5C: 14}.get(buf[0])
        if not n:
            del buf[0]
            continue
        if len(buf) < n:
            break
        m = bytes(buf[:n])
        del buf[:n]
        if crc8(m[1:-1]) != m[-1]:
            print("corrupt")
        elif n == 4:
            print("ack %d %d" % (m[1], m[2]))
        elif m[0] == 0x5B:
            print("announce %d %d" % (m[7], m[8]))
        else:
            print("calibration " + " ".join(str(m[1 + 2 * k] | m[2 + 2 * k] << 8) for k in range(6)))


for line in sys.stdin:
    w = line.split()
    if not w:
        continue
    if w[0] == "sleep":
        drain(int(w[1]) / 1e3)
    elif w[0] == "await":
        drain(2, bytes([0x5C]))
    elif w[0] == "raw":
        os.write(fd, bytes.fromhex(w[1]))
    else:
        os.write(fd, frame(int(w[0]), int(w[1]), bytes.fromhex(w[2]) if len(w) > 2 else b""))
drain(0.05)
