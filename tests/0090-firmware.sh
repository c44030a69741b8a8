#!/bin/sh
# The controller firmware's logic (examples/firmware/controller.h) on the host, fed
# what send-field sends: currents applied, the watchdog, checksums, the clamp, and
# the polynomial it evaluates for field-direction commands.
. "$(dirname "$0")/lib.sh"
FW=$TOP/examples/firmware
field-plan --header "$T/field.h"
cc -std=c11 -Wall -Wextra -Werror -o "$T/host" -I"$T" -I"$FW" "$FW/host_test.c" 2> "$T/cc.log"
ok $? "controller.h and the generated field.h compile"
[ -s "$T/cc.log" ] && sed 's/^/# /' "$T/cc.log"
{ printf 'P2\n16 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 15); do printf '%d ' $((x * 15)); done; echo; done; } > "$T/bump.pgm"
field-plan --height "$T/bump.pgm" --levels 2 --align 0.5 --cure 0.2 --final-cure 0.1 -o "$T/plan.afs"
send-field --dry-run "$T/plan.afs" > "$T/cmd.bin"
"$T/host" < "$T/cmd.bin" > "$T/out"
is "$(grep '^end' "$T/out" | cut -f4 | tr '\n' ' ')" "0 0 0 0 0 0 " "after a full run every magnet and the projector are off"
# the controller's magnet 4 takes every value send-field sent, in order
send-field --decode < "$T/cmd.bin" | awk -F '\t' 'NR > 1 && $2 == "set" { if ($7 != p) print $7; p = $7 }' > "$T/want"
awk -F '\t' '$2 == "magnet" && $3 == 4 && $1 != "end" { print $4 }' "$T/out" > "$T/got"
cmp -s "$T/want" "$T/got"
ok $? "the z magnet follows the commands ($(wc -l < "$T/want" | tr -d ' ') changes)"
grep -q 'nak' "$T/out"; ok $((! $?)) "no frame refused"

# Watchdog: 50 frames, then 300 ms of silence.
head -c 750 "$T/cmd.bin" > "$T/part.bin"
printf '\377\036' >> "$T/part.bin"
"$T/host" < "$T/part.bin" > "$T/dog"
is "$(grep '^end' "$T/dog" | cut -f4 | tr '\n' ' ')" "0 0 0 0 0 0 " "silence zeroes every output"
t=$(awk -F '\t' '$2 == "magnet" && $4 == 0 && $1 != "end" { print $1; exit }' "$T/dog")
near "$t" 710 10 "210 ms after the last frame (at 500 ms), the watchdog acts ($t ms)"

# A corrupt frame is refused and changes nothing.
$PY - "$T/cmd.bin" "$T/bad.bin" <<'PY'
import sys
b = bytearray(open(sys.argv[1], "rb").read()[:150])
b[15 + 6] ^= 0xFF   # a current byte of the second frame
open(sys.argv[2], "wb").write(b)
PY
"$T/host" < "$T/bad.bin" > "$T/badout"
like "$(grep nak "$T/badout")" "^10	nak	1	1$" "a bad checksum is answered with status 1"

# The clamp, and the polynomial of a field-direction command (0, 0, 1) at full intensity.
$PY - "$T/dir.bin" <<'PY'
import struct, sys
def crc8(p):
    c = 0
    for x in p:
        c ^= x
        for _ in range(8):
            c = ((c << 1) ^ 0x07) & 0xFF if c & 0x80 else (c << 1) & 0xFF
    return c
body = bytes([0, 4, 7]) + struct.pack("<hhhB", 0, 0, 10000, 255)
up = bytes([1, 1, 10]) + struct.pack("<5h", 30000, -30000, 0, 0, 0)
open(sys.argv[1], "wb").write(b"\xa5" + body + bytes([crc8(body)]) + b"\xa5" + up + bytes([crc8(up)]))
PY
"$T/host" < "$T/dir.bin" > "$T/dirout"
want=$(awk '/field_coef/ { for (i = 0; i < 5; i++) getline; gsub(/[{},f]/, " "); print $0; exit }' "$T/field.h" | awk '{ printf "%d", $1 * 1000 }')
z=$(awk -F '\t' '$1 == 0 && $2 == "magnet" && $3 == 4 { print $4 }' "$T/dirout")
near "$z" "$want" 1 "an upward field: the z magnet carries the polynomial's constant term ($z mA)"
is "$(grep '^end' "$T/dirout" | sed -n 1,2p | cut -f4 | tr '\n' ' ')" "700 -700 " "30 A asked: clamped to 700 mA"

# The sketch builds for an Arduino Uno with Debian's arduino-mk (a copy of the folder,
# so nothing is built inside the source tree); no warning comes from our files.
if [ -f /usr/share/arduino/Arduino.mk ] && command -v avr-gcc > /dev/null; then
	mkdir "$T/fw"
	cp "$FW/field.ino" "$FW/controller.h" "$FW/Makefile" "$T/field.h" "$T/fw/"
	make -s -C "$T/fw" > "$T/avr.log" 2>&1
	ok $? "field.ino compiles for the ATmega328P"
	is "$(grep -E '(field\.ino|controller\.h|field\.h):[0-9]+' "$T/avr.log" | head -3)" "" "without a warning in our files"
	flash=$(avr-size "$T"/fw/build-uno/*.elf | awk 'NR == 2 { print $1 + $2 }')
	awk -v f="$flash" 'BEGIN { exit !(f > 1000 && f < 32256) }'
	ok $? "and fits the Uno's 31.5 KiB of flash ($flash bytes)"
else
	ok 0 "# SKIP arduino-mk or gcc-avr missing (sh .ci/setup-debian installs them)"
fi
done_testing
