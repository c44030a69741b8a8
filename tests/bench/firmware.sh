#!/bin/sh
# firmware.sh: the Uno firmware as its Makefile builds it, on an ATmega328P emulated
# by simavr (tests/firmware/avr-board.c), taking send-field's frames from a plan of
# 2 s at 100 Hz: cycles from a frame's last byte handed to the UART to its answer's
# first byte out, worst case and median, against the 10 ms period (160,000 cycles at
# 16 MHz). The worst of each run, median of three runs.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
if ! [ -f /usr/include/simavr/sim_avr.h ] || ! [ -f /usr/share/arduino/Arduino.mk ]; then
	echo "firmware.sh: libsimavr-dev or arduino-mk missing: no firmware figures" >&2
	exit 0
fi
t=$(mktemp -d)
board=
trap 'if [ -n "$board" ]; then kill "$board" 2>/dev/null || :; fi; rm -rf "$t"' EXIT
runs="1 2 3" align=1.5
[ -n "${APPFAB_BENCH_TINY:-}" ] && runs=1 align=0.3
med() { awk '{ v[NR] = $0 } END { print v[int((NR + 1) / 2)] }'; }   # of sorted lines
cp -RL "$top/examples/firmware" "$t/fw"
(cd "$t/fw" && field-plan --header field.h 2> /dev/null && make -s > /dev/null 2>&1)
cc -O2 -I/usr/include/simavr -o "$t/board" "$top/tests/firmware/avr-board.c" -lsimavr -lm
printf 'P2\n4 2\n255\n0 50 100 150 0 50 100 150\n' > "$t/b.pgm"
field-plan --height "$t/b.pgm" --levels 2 --align $align --cure 0.5 --final-cure 0 -o "$t/p.afs" 2> /dev/null
for run in $runs; do
	"$t/board" --link "$t/dev" --log "$t/log" "$t"/fw/build-uno/*.elf > /dev/null 2>&1 &
	board=$!
	for i in $(seq 100); do grep -q announce "$t/log" 2> /dev/null && break; sleep 0.05; done
	send-field --device "$t/dev" "$t/p.afs"
	sleep 0.1
	kill -TERM $board; wait $board || true
	board=
	grep '^end' "$t/log" | cut -f3,5,7
done > "$t/cyc"
sort -g -k2 "$t/cyc" | med | awk '{ print "firmware_frame_worst_cycles", $2, "cycles"; printf "firmware_frame_worst %.2f ms\n", $2 / 16000 }'
sort -g -k3 "$t/cyc" | med | awk '{ print "firmware_frame_median_cycles", $3, "cycles" }'
sed -n 1p "$t/cyc" | awk '{ print "firmware_frames", $1, "count" }'
