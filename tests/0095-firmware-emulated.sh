#!/bin/sh
# The Uno firmware itself, as a user builds it (examples/firmware: field-plan --header
# field.h && make), run on an ATmega328P emulated by simavr in real time
# (tests/firmware/avr-board.c), with send-field talking to it through its UART's
# pseudo-terminal as to a board. Everything is read at the pins: the PWM compare
# registers, the port and direction levels, the projector pin; the coils are a
# model that feeds the firmware's shunts and supply divider on the ADC.
. "$(dirname "$0")/lib.sh"
if ! [ -f /usr/share/arduino/Arduino.mk ] || ! command -v avr-gcc > /dev/null || ! [ -f /usr/include/simavr/sim_avr.h ]; then
	skip "arduino-mk, gcc-avr or libsimavr-dev missing (sh .ci/setup-debian installs them)"
	done_testing
	exit
fi
cp -RL "$TOP/examples/firmware" "$T/fw"
(cd "$T/fw" && field-plan --header field.h && make -s) > "$T/avr.log" 2>&1
ok $? "the firmware builds as its Makefile says"
ELF=$(ls "$T"/fw/build-uno/*.elf)
cc -O2 -Wall -Wextra -I/usr/include/simavr -o "$T/board" \
	"$TOP/tests/firmware/avr-board.c" -lsimavr -lm 2> "$T/cc.log"
ok $? "the emulated board (libsimavr) builds"
# the same folder with the one line the hardware watchdog needs taken out of loop()
cp -RL "$TOP/examples/firmware" "$T/fw-nowdr"
sed -i '/^void loop()/,/^}/ { /wdt_reset();/d }' "$T/fw-nowdr/field.ino"
(cd "$T/fw-nowdr" && field-plan --header field.h && make -s) > "$T/avr2.log" 2>&1
NOWDR=$(ls "$T"/fw-nowdr/build-uno/*.elf)

board() {  # board NAME [OPTIONS] ELF: the emulated board, log $T/NAME.log, device $T/NAME.dev
	name=$1; shift
	"$T/board" --link "$T/$name.dev" --log "$T/$name.log" "$@" > "$T/$name.board" 2>&1 &
	bpid=$!
	for i in $(seq 100); do grep -q announce "$T/$name.log" 2> /dev/null && break; sleep 0.05; done
}
unboard() { sleep 0.3; kill -TERM $bpid; wait $bpid; }
# the largest current at the pins, in mA, over a log's pins lines
peak() { awk -F '\t' '$2 == "pins" { for (i = 3; i <= 7; i++) { v = $i < 0 ? -$i : $i; if (v > m) m = v } } END { print m + 0 }' "$1"; }
# ms from time T to the first moment after it that every pin is off: off_after LOG T
off_after() {
	awk -F '\t' -v r="$2" '$2 == "pins" && $1 > r && $3 == 0 && $4 == 0 && $5 == 0 && $6 == 0 && $7 == 0 && $8 == 0 { printf "%.0f", $1 - r; exit }' "$1"
}
last_rx() { awk -F '\t' '$2 == "rx" { r = $1 } END { print r }' "$1"; }
le() { $PY -c 'import struct, sys; print(struct.pack("<%dh" % (len(sys.argv) - 1), *map(int, sys.argv[1:])).hex())' "$@"; }
raw() { $PY "$TOP/tests/firmware/rawlink.py" "$1"; }

{ printf 'P2\n16 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 15); do printf '%d ' $((x * 15)); done; echo; done; } > "$T/bump.pgm"
field-plan --height "$T/bump.pgm" --levels 2 --align 0.3 --cure 0.1 --final-cure 0.05 -o "$T/short.afs" 2> /dev/null
field-plan --height "$T/bump.pgm" --levels 2 -o "$T/long.afs" 2> /dev/null

# Power-on: every pin off, the announcement within milliseconds, not armed.
board boot "$ELF"
unboard
is "$(sed -n 2p "$T/boot.log" | cut -f2-)" "pins	0	0	0	0	0	0" "at power-on every coil and the UV are off at the pins"
like "$(grep announce "$T/boot.log" | head -1)" "^[0-9]\.[0-9]+	announce	0	0$" "the firmware announces itself within 10 ms, not armed ($(grep announce "$T/boot.log" | head -1 | cut -f1) ms)"
is "$(grep -c -E 'exit|reset' "$T/boot.log")" 0 "and neither exits nor resets"

# A whole run through send-field, on a 20 ohm loop where the firmware assumes 34:
# the handshake measures the loops, and the pins never carry more than the plan asks.
board run --loop-ohm 20 "$ELF"
send-field --device "$T/run.dev" "$T/short.afs" 2> "$T/run.err"
ok $? "send-field runs a plan on the emulated firmware" || sed 's/^/#   /' "$T/run.err"
unboard
want=$(send-field --dry-run "$T/short.afs" | send-field --decode | awk -F '\t' 'NR > 1 && $2 == "set" { for (i = 3; i <= 7; i++) { v = $i < 0 ? -$i : $i; if (v > m) m = v } } END { print m }')
got=$(peak "$T/run.log")
near "$got" "$want" 5 "on a 20 ohm loop the largest current at the pins is $got mA for $want mA asked (uncalibrated: $((want * 34 / 20)) mA)"
is "$(grep pins "$T/run.log" | tail -n 1 | cut -f3-)" "0	0	0	0	0	0" "and the run ends with every pin off"
is "$(grep -c -E 'reset|exit|refused' "$T/run.log")" 0 "no reset, no refusal"
grep '^end' "$T/run.log" | awk -F '\t' '{ exit !($3 > 100 && $5 < 160000) }'
ok $? "each frame answered within the 10 ms period: worst $(grep '^end' "$T/run.log" | cut -f5) cycles of 160000 at 16 MHz, median $(grep '^end' "$T/run.log" | cut -f7)"

# The same run on the firmware built without loop()'s wdt_reset: the hardware
# watchdog resets it, so the check just above fails for it.
board nowdr --loop-ohm 20 "$NOWDR"
send-field --device "$T/nowdr.dev" "$T/short.afs" > /dev/null 2>&1
unboard
like "$(grep -c reset "$T/nowdr.log")" "^[1-9]" "without loop()'s wdt_reset the same run resets the chip ($(grep -c reset "$T/nowdr.log") times): the check fails"

# A killed host: no zero frame comes; the controller's watchdog turns the pins off.
board kill "$ELF"
send-field --device "$T/kill.dev" "$T/long.afs" 2> /dev/null &
sf=$!
sleep 1.2
kill -KILL $sf; wait $sf 2> /dev/null
sleep 0.5
unboard
gap=$(off_after "$T/kill.log" "$(last_rx "$T/kill.log")")
awk -v g="$gap" 'BEGIN { exit !(g >= 195 && g <= 215) }'
ok $? "SIGKILL on send-field: every pin off ${gap} ms after the last frame (watchdog 200 ms)"

# A frozen host: SIGSTOP for 1 s, then SIGCONT. The controller trips and stays off;
# send-field, on waking, finds itself late and ends the run without a catch-up burst.
board freeze "$ELF"
send-field --device "$T/freeze.dev" "$T/long.afs" 2> "$T/freeze.err" &
sf=$!
sleep 1.2
kill -STOP $sf; sleep 1; kill -CONT $sf
wait $sf; st=$?
# the latch at the pins: currents asked after the trip are refused (4), an arming
# frame re-arms
printf '200 1 %s\nsleep 50\n0 7\nsleep 50\n1 1 %s\nsleep 50\n2 2\nsleep 30\n' "$(le 300 0 0 0 0)" "$(le 300 0 0 0 0)" | raw "$T/freeze.dev" > "$T/freeze.raw"
unboard
like "$st:$(head -n 1 "$T/freeze.err")" "^1:send-field: $T/freeze.dev: frame [0-9]+ was [0-9]+ ms late \(bound 100 ms\): the host stalled; the run is stopped$" "SIGSTOP then SIGCONT: send-field ends with exit 1, saying how late"
# the freeze: the last pause of over 500 ms between frames before the raw frames
# (a loaded host can pause as long at send-field's start, before the run arms)
frz=$(awk -F '\t' '$2 == "rx" && $3 == 200 { exit } $2 == "rx" { if (p && $1 - p > 500) f = p; p = $1 } END { print f }' "$T/freeze.log")
gap=$(off_after "$T/freeze.log" "$frz")
awk -v g="$gap" 'BEGIN { exit !(g >= 195 && g <= 215) }'
ok $? "the pins went off ${gap} ms after the last frame before the freeze"
# (the raw frames below start at sequence number 200)
is "$(awk -F '\t' -v f="$frz" '$2 == "rx" && $3 == 200 { exit } $2 == "rx" && $1 > f + 500 { printf "%s ", $4 }' "$T/freeze.log")" "2 3 " "on waking send-field sends no current frame, only zero and projector-off"
is "$(head -n 1 "$T/freeze.raw")" "ack 200 4" "after the trip a current frame is refused as disarmed (4)"
arm=$(awk -F '\t' -v f="$frz" '$2 == "rx" && $1 > f && $4 == 7 { print $1; exit }' "$T/freeze.log")
is "$(awk -F '\t' -v f="$frz" -v g="$gap" -v a="$arm" '$2 == "pins" && $1 > f + g + 1 && $1 < a && ($3 != 0 || $4 != 0 || $5 != 0 || $6 != 0 || $7 != 0 || $8 != 0)' "$T/freeze.log" | wc -l | tr -d ' ')" 0 "from the trip to the new arming frame no pin is on"
like "$(awk -F '\t' -v a="$arm" '$2 == "pins" && $1 > a && $3 != 0 { print $3; exit }' "$T/freeze.log")" "^(29[0-9]|30[0-9])$" "and after it 300 mA asked drives $(awk -F '\t' -v a="$arm" '$2 == "pins" && $1 > a && $3 != 0 { print $3; exit }' "$T/freeze.log") mA"

# Whatever the host sends, the limit holds at the pins: 30 A asked of a calibrated
# controller on a 20 ohm loop is 700 mA; uncalibrated, the assumed 34 ohm would drive
# 1.19 A, and the shunt trips it (over-current, cause 2).
board limit --loop-ohm 20 "$ELF"
printf '0 7\nsleep 20\n1 6\nawait calibration\n2 1 %s\nsleep 100\n3 2\nsleep 20\n' "$(le 30000 0 0 0 0)" | raw "$T/limit.dev" > "$T/limit.raw"
unboard
like "$(grep calibration "$T/limit.raw" | cut -d' ' -f2-6)" "^(20[0-2] ){4}20[0-2]$" "calibration measures every loop at 20 ohm ($(grep calibration "$T/limit.raw" | cut -d' ' -f2) x 0.1 ohm: the model's 20, through a 10-bit ADC)"
near "$(peak "$T/limit.log")" 700 8 "30 A asked, calibrated: $(peak "$T/limit.log") mA at the pins (700 within the calibration's 0.5% and a PWM step of 4.7 mA)"
board limit2 --loop-ohm 20 "$ELF"
printf '0 7\nsleep 20\n1 1 %s\nsleep 100\n2 5\nsleep 50\n' "$(le 700 0 0 0 0)" | raw "$T/limit2.dev" > "$T/limit2.raw"
unboard
like "$(grep announce "$T/limit2.raw" | tail -n 1)" "^announce 0 2$" "uncalibrated on 20 ohm (1.19 A at the pins): the shunt trips it, as over-current (cause 2)"
t=$(awk -F '\t' '$2 == "pins" && $3 > 0 { print $1; exit }' "$T/limit2.log")
off=$(off_after "$T/limit2.log" "$t")
awk -v t="$off" 'BEGIN { exit !(t >= 0 && t <= 8) }'
ok $? "every pin off ${off} ms after it"

# Refusals, each named by its status: checksum (1), length (2), sequence (3).
board refuse "$ELF"
printf '0 7\nsleep 20\nraw a50501010a32\nsleep 20\n5 1 000000\nsleep 20\n6 1 %s\nsleep 20\n6 1 %s\nsleep 20\n4 1 %s\nsleep 20\n7 2\nsleep 20\n' \
	"$(le 100 0 0 0 0)" "$(le 100 0 0 0 0)" "$(le 100 0 0 0 0)" | raw "$T/refuse.dev" > "$T/refuse.raw"
unboard
is "$(grep '^ack' "$T/refuse.raw" | grep -v ' 0$' | tr '\n' ' ')" "ack 5 1 ack 5 2 ack 6 3 ack 4 3 " "a bad checksum (1), a wrong length (2), a repeat and an old frame (3)"

# Over-current measured mid-run (the shunt of magnet 0 reads twice the limit): the
# firmware trips within one turn of its shunt readings, and send-field says why.
board oc --overcurrent-at 1500 "$ELF"
send-field --device "$T/oc.dev" "$T/long.afs" 2> "$T/oc.err"; st=$?
unboard
is "$st:$(head -n 1 "$T/oc.err")" "1:send-field: $T/oc.dev: the controller has tripped: over-current; its outputs are off until a new run arms it" "send-field ends with the controller's reason"
t=$(awk -F '\t' '$2 == "pins" && $1 >= 1500 && $3 == 0 && $4 == 0 && $5 == 0 && $6 == 0 && $7 == 0 { print $1 - 1500; exit }' "$T/oc.log")
awk -v t="$t" 'BEGIN { exit !(t >= 0 && t <= 8) }'
ok $? "every pin off ${t} ms after the over-current appeared (a shunt is read every 6 ms)"

# A main loop that hangs (the CPU wedged mid-run): the AVR hardware watchdog resets
# the chip, the reset leaves every pin an input (off), and the firmware comes back
# announcing the reset as its trip (cause 5), disarmed.
board hang --hang-at 1500 "$ELF"
send-field --device "$T/hang.dev" "$T/long.afs" 2> "$T/hang.err"; st=$?
unboard
r=$(awk -F '\t' '$2 == "reset" { print $1 - 1500; exit }' "$T/hang.log")
awk -v t="$r" 'BEGIN { exit !(t >= 230 && t <= 300) }'
ok $? "the hung loop is reset by the hardware watchdog after ${r} ms (WDTO_250MS)"
is "$(awk -F '\t' -v r="$r" '$2 == "pins" && $1 > 1500 + r { print; exit }' "$T/hang.log" | cut -f3-)" "0	0	0	0	0	0" "every pin off through the reset"
like "$(awk -F '\t' '$2 == "announce" { a = $3 " " $4 } END { print a }' "$T/hang.log")" "^0 5$" "it comes back disarmed, announcing a watchdog reset (cause 5)"
is "$st" 1 "send-field ends with exit 1"
done_testing
