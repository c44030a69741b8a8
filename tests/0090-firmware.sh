#!/bin/sh
# The controller firmware's logic (lib/magnetic/field_controller.h, linked from
# examples/firmware/) on the host with a fake clock (tests/firmware/host_test.c), fed
# what send-field sends and frames made by hand: currents applied, the announcement,
# the arming handshake, trips that latch (watchdog, heat), checksums, sequence
# numbers, half frames, the limit in measured current on a loop of another
# resistance, and the matrix of field-direction commands. Then the sketch's folder
# built as its Makefile says; tests/0095 runs that ELF on an emulated chip.
. "$(dirname "$0")/lib.sh"
FW=$TOP/examples/firmware
nl='
'
field-plan --header "$T/field.h"
cc -std=c11 -Wall -Wextra -Werror -o "$T/host" -I"$T" -I"$FW" "$TOP/tests/firmware/host_test.c" 2> "$T/cc.log"
ok $? "field_controller.h and the generated field.h compile"
[ -s "$T/cc.log" ] && sed 's/^/# /' "$T/cc.log"
{ printf 'P2\n16 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 15); do printf '%d ' $((x * 15)); done; echo; done; } > "$T/bump.pgm"
field-plan --height "$T/bump.pgm" --levels 2 --align 0.5 --cure 0.2 --final-cure 0.1 -o "$T/plan.afs"
send-field --dry-run "$T/plan.afs" > "$T/cmd.bin"
"$T/host" < "$T/cmd.bin" > "$T/out"
is "$(grep -E '^end	(magnet|projector)' "$T/out" | cut -f4 | tr '\n' ' ')" "0 0 0 0 0 0 " "after a full run every magnet and the projector are off"
# the controller's magnet 4 takes every value send-field sent, in order
send-field --decode < "$T/cmd.bin" | awk -F '\t' 'NR > 1 && $2 == "set" { if ($7 != p) print $7; p = $7 }' > "$T/want"
awk -F '\t' '$2 == "magnet" && $3 == 4 && $1 != "end" { print $4 }' "$T/out" > "$T/got"
cmp -s "$T/want" "$T/got"
ok $? "the z magnet follows the commands ($(wc -l < "$T/want" | tr -d ' ') changes)"
grep -q 'nak' "$T/out"; ok $((! $?)) "no frame refused"

is "$(grep '^end	armed' "$T/out" | cut -f4,5)" "1	0" "and the controller stays armed, with no trip"

# Watchdog: the arming frame and 50 frames, then 300 ms of silence.
head -c 755 "$T/cmd.bin" > "$T/part.bin"
printf '\377\036' >> "$T/part.bin"
"$T/host" < "$T/part.bin" > "$T/dog"
is "$(grep '^end' "$T/dog" | grep -v true | cut -f4 | tr '\n' ' ')" "0 0 0 0 0 0 0 " "silence zeroes every output and disarms"
t=$(awk -F '\t' '$2 == "trip" { print $1; exit }' "$T/dog")
near "$t" 701 1 "201 ms after the last frame taken (at 500 ms), the watchdog trips ($t ms)"
is "$(awk -F '\t' '$2 == "trip" { print $3; exit }' "$T/dog")" 1 "as a watchdog trip (cause 1)"

# The trip latches: a frozen host that comes back sends the rest of its plan, and
# every current command is refused (4: disarmed); only a new arming frame re-arms.
{ cat "$T/part.bin"; tail -c +756 "$T/cmd.bin"; } > "$T/resume.bin"
"$T/host" < "$T/resume.bin" > "$T/resume"
is "$(awk -F '\t' '$2 == "magnet" && $1 != "end" && $1 > 711' "$T/resume" | wc -l | tr -d ' ')" 0 "after the trip no magnet is driven again by the resumed host"
n4=$(awk -F '\t' '$2 == "nak" && $4 == 4' "$T/resume" | wc -l | tr -d ' ')
awk -v n="$n4" 'BEGIN { exit !(n > 50) }'
ok $? "its current commands are refused as disarmed ($n4)"

# Two runs without a reset: each starts with its arming frame, which resets the
# sequence numbers; nothing of the second run is refused as stale.
cat "$T/cmd.bin" "$T/cmd.bin" | "$T/host" > "$T/twice"
is "$(grep -c nak "$T/twice")" 0 "a second run on a controller that was not reset: no frame refused"
is "$(grep -c '^[0-9].*magnet' "$T/twice")" "$((2 * $(grep -c '^[0-9].*magnet' "$T/out")))" "and it is applied as the first was"

# A corrupt frame is refused and changes nothing.
$PY - "$T/cmd.bin" "$T/bad.bin" <<'PY'
import sys
b = bytearray(open(sys.argv[1], "rb").read()[:150])
b[5 + 15 + 6] ^= 0xFF   # a current byte of the second set frame (after the arming frame)
open(sys.argv[2], "wb").write(b)
PY
"$T/host" < "$T/bad.bin" > "$T/badout"
like "$(grep nak "$T/badout")" "^20	nak	2	1$" "a bad checksum is answered with status 1"

# Frames by hand (tests/fieldframes.py): lines "SEQ CMD PAYLOAD-HEX" and "gap N".
frames() { $PY "$TOP/tests/fieldframes.py" > "$T/f.bin" && "$T/host" "$@" < "$T/f.bin"; }
le() { $PY -c 'import struct, sys; print(struct.pack("<%dh" % (len(sys.argv) - 1), *map(int, sys.argv[1:])).hex())' "$@"; }

# It announces itself at power-on: protocol 2, 5 channels, its limit, its watchdog.
is "$(printf '' | frames | grep announce)" "0	announce	3	5	700	200	0	0" "at power-on: protocol 3, 5 channels, 700 mA, 200 ms, not armed"
is "$(echo "3 5" | frames 450 | grep announce | tail -n 1)" "0	announce	3	5	450	200	0	0" "an identify frame is answered with the announcement (a 450 mA driver), and arms nothing"
is "$(printf '0 7\n3 5\n' | frames | grep announce | tail -n 1)" "10	announce	3	5	700	200	1	0" "after the arming frame it announces itself armed"
is "$(echo "1 1 $(le 300 0 0 0 0)" | frames | grep -E 'nak|^end	magnet	0')" "0	nak	1	4${nl}end	magnet	0	0" "before the arming frame currents are refused (4) and not applied"

# A field-direction command (0, 0, 1) at full intensity: the matrix's z column.
want=$(awk '/^static const float field_matrix/ { for (i = 0; i < 5; i++) getline; gsub(/[{},f]/, " "); print $3; exit }' "$T/field.h" | awk '{ printf "%d", $1 * 1000 + 0.5 }')
z=$(printf '0 7\n1 4 %sff\n' "$(le 0 0 10000)" | frames | awk -F '\t' '$1 == 10 && $2 == "magnet" && $3 == 4 { print $4 }')
near "$z" "$want" 1 "an upward field: the z magnet carries the matrix's z entry ($z mA)"

# The limit is the driver's, in mA, and scales all five together.
is "$(printf '0 7\n1 1 %s\n' "$(le 30000 -30000 0 0 0)" | frames | grep '^end' | sed -n 1,2p | cut -f4 | tr '\n' ' ')" "700 -700 " "30 A asked: 700 mA"
is "$(printf '0 7\n1 1 %s\n' "$(le 1400 700 -350 0 100)" | frames | grep '^end' | sed -n 1,5p | cut -f4 | tr '\n' ' ')" "700 350 -175 0 50 " "1.4 A asked of one magnet: all five halved, the field's direction kept"
is "$(printf '0 7\n1 1 %s\n' "$(le 1400 700 -350 0 100)" | frames 500 | grep '^end' | sed -n 1,5p | cut -f4 | tr '\n' ' ')" "500 250 -125 0 35 " "a 500 mA driver: the same direction at 500 mA"

# The limit is a measured current: on a 20 ohm loop (the firmware assumes 34) a
# calibrated controller drives 700 mA as 700 mA, within a step of the 8-bit PWM
# (24 V / 20 ohm / 255 = 4.7 mA); uncalibrated, the assumed loop would drive 1.19 A.
out=$(printf '0 7\n1 6\ngap 25\n2 1 %s\n' "$(le 700 -700 0 0 0)" | frames 700 200)
is "$(echo "$out" | grep calibration | cut -f3-8)" "200	200	200	200	200	24000" "calibration measures 20.0 ohm on every loop at 24 V"
tr0=$(echo "$out" | awk -F '\t' '$2 == "true" && $3 == 0 { print $4 }')
tr1=$(echo "$out" | awk -F '\t' '$2 == "true" && $3 == 1 { print $4 }')
near "$tr0" 700 5 "and 700 mA asked of a 20 ohm loop drives $tr0 mA"
near "$tr1" -700 5 "in either direction ($tr1 mA)"
out=$(printf '0 7\n2 1 %s\n' "$(le 700 0 0 0 0)" | frames 700 200)
is "$(echo "$out" | grep '^end	armed')" "end	armed	-	0	2" "without calibration the shunt reads over-current on that loop, and the controller trips (cause 2)"
is "$(echo "$out" | awk -F '\t' '$2 == "true" { printf "%s ", $4 }')" "0 0 0 0 0 " "every coil off"

# Heat: 700 mA held (a frame every 190 ms, so the watchdog is fed) on coils rated 500
# mA continuous with a 120 s time constant trips after 120 ln(0.49 / 0.24) = 85.7 s.
$PY - "$(le 700 0 0 0 0)" > "$T/hot.txt" <<'PY'
import sys
print("0 7")
for k in range(600):
    print("%d 1 %s" % (1 + k % 250, sys.argv[1]))
    print("gap 18")
PY
out=$(frames < "$T/hot.txt" 2>&1)
t=$(echo "$out" | awk -F '\t' '$2 == "trip" { print $1; exit }')
near "$t" 85700 200 "700 mA held on a 500 mA coil trips on heat after $t ms"
is "$(echo "$out" | awk -F '\t' '$2 == "trip" { print $3; exit }')" 3 "as a heat trip (cause 3), and it latches"
is "$(echo "$out" | awk -F '\t' '$2 == "magnet" && $1 != "end" && $1 > '"${t:-0}"'' | wc -l | tr -d ' ')" 0 "no current after it"

# A half frame (a host that died mid-frame) is dropped after 20 ms; the next frame is
# taken whole, not read as the rest of the old one.
out=$(printf '0 7\nraw a50101\ngap 3\n2 1 %s\n' "$(le 123 0 0 0 0)" | frames)
is "$(echo "$out" | grep -E 'nak|^end	magnet	0')" "end	magnet	0	123" "a half frame, 30 ms of silence, then a whole frame: it applies"
out=$(printf '0 7\nraw a50101\n2 1 %s\n' "$(le 123 0 0 0 0)" | frames)
is "$(echo "$out" | grep '^end	magnet	0')" "end	magnet	0	0" "without the silence the two run together, and neither is applied"

# Sequence numbers: a repeated or an old frame is refused (status 3) and not applied;
# a gap (frames lost) is not an error.
out=$(printf '0 7\n5 1 %s\n5 1 %s\n4 1 %s\n9 1 %s\n' "$(le 100 0 0 0 0)" "$(le 200 0 0 0 0)" "$(le 300 0 0 0 0)" "$(le 400 0 0 0 0)" | frames)
is "$(echo "$out" | grep nak | cut -f3,4 | tr '\t\n' ': ')" "5:3 4:3 " "a repeat and an old frame: status 3"
# (these frames follow the arming frame)
is "$(echo "$out" | awk -F '\t' '$2 == "magnet" && $3 == 0 && $1 != "end" { printf "%s ", $4 }')" "100 400 " "neither applied; frame 9 after 5 is"

# The watchdog guards the projector too: on after a zero frame, off 200 ms after the
# host fell silent.
out=$(printf '0 7\n1 2\n2 3 01\ngap 30\n' | frames)
is "$(echo "$out" | grep projector | grep -v end | cut -f1,3 | tr '\t\n' ': ')" "20:1 221:0 " "projector on by the frame at 20 ms, off by the watchdog 201 ms later"

# The sketch builds for an Arduino Uno with Debian's arduino-mk as its Makefile says
# (field-plan --header field.h && make), in a copy of the whole folder as it stands,
# so whatever a user's build would compile, this one does; no warning comes from our
# files.
if [ -f /usr/share/arduino/Arduino.mk ] && command -v avr-gcc > /dev/null; then
	cp -RL "$FW" "$T/fw"
	(cd "$T/fw" && field-plan --header field.h && make -s) > "$T/avr.log" 2>&1
	ok $? "field.ino compiles for the ATmega328P"
	is "$(grep -E '(field\.ino|field_controller\.h|field\.h):[0-9]+' "$T/avr.log" | head -3)" "" "without a warning in our files"
	flash=$(avr-size "$T"/fw/build-uno/*.elf | awk 'NR == 2 { print $1 + $2 }')
	awk -v f="$flash" 'BEGIN { exit !(f > 1000 && f < 32256) }'
	ok $? "and fits the Uno's 31.5 KiB of flash ($flash bytes)"
	# no main() of ours besides the core's: a second one (a host test left in the
	# folder) replaces the sketch's, and the board calls exit() before it announces
	is "$(ls "$T"/fw/build-uno/*.o "$T"/fw/build-uno/*/*.o 2>/dev/null | grep -c host_test)" 0 "no host test compiled into the sketch"
	# a plan made for more current than the driver's limit does not build
	sed -i 's/^#define FIELD_PLAN_IMAX_MA .*/#define FIELD_PLAN_IMAX_MA 900/' "$T/fw/field.h"
	make -s -C "$T/fw" > "$T/avr2.log" 2>&1
	st=$?
	like "$st:$(grep -o 'error: #error.*' "$T/avr2.log" | head -1)" "^[1-9][0-9]*:error: #error \"the plan's currents \(FIELD_PLAN_IMAX_MA\) exceed this driver's LIMIT_MA\"" "a header of 900 mA against the 700 mA driver: the build stops"
else
	ok 0 "# SKIP arduino-mk or gcc-avr missing (sh .ci/setup-debian installs them)"
fi
done_testing
