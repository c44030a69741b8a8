#!/bin/sh
# The controller firmware's logic (lib/magnetic/field_controller.h, linked from
# examples/firmware/) on the host, fed what send-field sends and frames made by hand:
# currents applied, the announcement, the watchdog (projector included), checksums,
# sequence numbers, the driver's limit, and the matrix of field-direction commands.
. "$(dirname "$0")/lib.sh"
FW=$TOP/examples/firmware
field-plan --header "$T/field.h"
cc -std=c11 -Wall -Wextra -Werror -o "$T/host" -I"$T" -I"$FW" "$FW/host_test.c" 2> "$T/cc.log"
ok $? "field_controller.h and the generated field.h compile"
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
t=$(awk -F '\t' '$2 == "magnet" && $4 == 0 && $1 != "end" && $1 >= 500 { print $1; exit }' "$T/dog")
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

# Frames by hand (tests/fieldframes.py): lines "SEQ CMD PAYLOAD-HEX" and "gap N".
frames() { $PY "$TOP/tests/fieldframes.py" > "$T/f.bin" && "$T/host" "$@" < "$T/f.bin"; }
le() { $PY -c 'import struct, sys; print(struct.pack("<%dh" % (len(sys.argv) - 1), *map(int, sys.argv[1:])).hex())' "$@"; }

# It announces itself at power-on: protocol 2, 5 channels, its limit, its watchdog.
is "$(printf '' | frames | grep announce)" "0	announce	2	5	700	200" "at power-on: protocol 2, 5 channels, 700 mA, 200 ms"
is "$(echo "3 5" | frames 450 | grep announce | tail -n 1)" "0	announce	2	5	450	200" "an identify frame is answered with the announcement (a 450 mA driver)"

# A field-direction command (0, 0, 1) at full intensity: the matrix's z column.
want=$(awk '/^static const float field_matrix/ { for (i = 0; i < 5; i++) getline; gsub(/[{},f]/, " "); print $3; exit }' "$T/field.h" | awk '{ printf "%d", $1 * 1000 + 0.5 }')
z=$(echo "0 4 $(le 0 0 10000)ff" | frames | awk -F '\t' '$1 == 0 && $2 == "magnet" && $3 == 4 { print $4 }')
near "$z" "$want" 1 "an upward field: the z magnet carries the matrix's z entry ($z mA)"

# The limit is the driver's, in mA, and scales all five together.
is "$(echo "1 1 $(le 30000 -30000 0 0 0)" | frames | grep '^end' | sed -n 1,2p | cut -f4 | tr '\n' ' ')" "700 -700 " "30 A asked: 700 mA"
is "$(echo "1 1 $(le 1400 700 -350 0 100)" | frames | grep '^end' | sed -n 1,5p | cut -f4 | tr '\n' ' ')" "700 350 -175 0 50 " "1.4 A asked of one magnet: all five halved, the field's direction kept"
is "$(echo "1 1 $(le 1400 700 -350 0 100)" | frames 500 | grep '^end' | sed -n 1,5p | cut -f4 | tr '\n' ' ')" "500 250 -125 0 35 " "a 500 mA driver: the same direction at 500 mA"

# Sequence numbers: a repeated or an old frame is refused (status 3) and not applied;
# a gap (frames lost) is not an error.
out=$(printf '5 1 %s\n5 1 %s\n4 1 %s\n9 1 %s\n' "$(le 100 0 0 0 0)" "$(le 200 0 0 0 0)" "$(le 300 0 0 0 0)" "$(le 400 0 0 0 0)" | frames)
is "$(echo "$out" | grep nak | cut -f3,4 | tr '\t\n' ': ')" "5:3 4:3 " "a repeat and an old frame: status 3"
is "$(echo "$out" | awk -F '\t' '$2 == "magnet" && $3 == 0 && $1 != "end" { printf "%s ", $4 }')" "100 400 " "neither applied; frame 9 after 5 is"

# The watchdog guards the projector too: on after a zero frame, off 200 ms after the
# host fell silent.
out=$(printf '1 2\n2 3 01\ngap 30\n' | frames)
is "$(echo "$out" | grep projector | grep -v end | cut -f1,3 | tr '\t\n' ': ')" "10:1 220:0 " "projector on by the frame at 10 ms, off by the watchdog 210 ms later"

# The sketch builds for an Arduino Uno with Debian's arduino-mk (a copy of the folder,
# so nothing is built inside the source tree); no warning comes from our files.
if [ -f /usr/share/arduino/Arduino.mk ] && command -v avr-gcc > /dev/null; then
	mkdir "$T/fw"
	cp "$FW/field.ino" "$FW/field_controller.h" "$FW/Makefile" "$T/field.h" "$T/fw/"
	make -s -C "$T/fw" > "$T/avr.log" 2>&1
	ok $? "field.ino compiles for the ATmega328P"
	is "$(grep -E '(field\.ino|field_controller\.h|field\.h):[0-9]+' "$T/avr.log" | head -3)" "" "without a warning in our files"
	flash=$(avr-size "$T"/fw/build-uno/*.elf | awk 'NR == 2 { print $1 + $2 }')
	awk -v f="$flash" 'BEGIN { exit !(f > 1000 && f < 32256) }'
	ok $? "and fits the Uno's 31.5 KiB of flash ($flash bytes)"
	# the hardware watchdog is armed (WDTCSR written) and fed (wdr) by the firmware
	avr-objdump -d "$T"/fw/build-uno/*.elf > "$T/avr.dis"
	grep -q 'wdr' "$T/avr.dis"; ok $? "the firmware feeds the AVR hardware watchdog (wdr)"
	# a plan made for more current than the driver's limit does not build
	sed 's/^#define FIELD_PLAN_IMAX_MA .*/#define FIELD_PLAN_IMAX_MA 900/' "$T/field.h" > "$T/fw/field.h"
	make -s -C "$T/fw" > "$T/avr2.log" 2>&1
	st=$?
	like "$st:$(grep -o 'error: #error.*' "$T/avr2.log" | head -1)" "^[1-9][0-9]*:error: #error \"the plan's currents \(FIELD_PLAN_IMAX_MA\) exceed this driver's LIMIT_MA\"" "a header of 900 mA against the 700 mA driver: the build stops"
else
	ok 0 "# SKIP arduino-mk or gcc-avr missing (sh .ci/setup-debian installs them)"
fi
done_testing
