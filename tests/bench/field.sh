#!/bin/sh
# field.sh: magnetic printing figures (issue targets: command timing jitter at
# 100 Hz against the schedule, p99 under 2 ms; field-plan on 1024 x 1024 under 5 s).
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
# APPFAB_BENCH_TINY=1 (tests/0120): the same steps on a tiny case, to show they run
N=1024 runs="1 2 3"
[ -n "${APPFAB_BENCH_TINY:-}" ] && N=64 runs=1
sim=
# the trap must not fail: under set -e its status would become the script's
trap 'if [ -n "$sim" ]; then kill "$sim" 2>/dev/null || :; fi; rm -rf "$t"' EXIT
med() { awk '{ v[NR] = $0 } END { print v[int((NR + 1) / 2)] }'; }   # of sorted lines
# a 1024 x 1024 bump map: concentric rings
awk -v N=$N 'BEGIN { print "P2\n" N " " N "\n255"; for (y = 0; y < N; y++) { s = ""
	for (x = 0; x < N; x++) s = s int(127.5 + 127.5 * sin(sqrt((x - N / 2) ^ 2 + (y - N / 2) ^ 2) / 20)) " "
	print s } }' > "$t/rings.pgm"
for i in $runs; do
	/usr/bin/time -f '%e' -o "$t/time" field-plan -q --height "$t/rings.pgm" --levels 8 --masks "$t/m" -o "$t/plan.afs" 2> /dev/null
	cat "$t/time"
done | sort -g | med | awk -v N=$N '{ print "field_plan_" N "x" N, $1, "s" }'
# the same with a spread ramp, a tangent map and dithering: 6-d features, error diffusion
awk -v N=$N 'BEGIN { print "P2\n" N " " N "\n255"; for (y = 0; y < N; y++) { s = ""
	for (x = 0; x < N; x++) s = s int(x / 4 * 1024 / N) " "
	print s } }' > "$t/spread.pgm"
awk -v N=$N 'BEGIN { print "P3\n" N " " N "\n255"; for (y = 0; y < N; y++) { s = ""
	for (x = 0; x < N; x++) s = s (y < N / 2 ? "255 128 128 " : "128 128 128 ")
	print s } }' > "$t/tangent.ppm"
for i in $runs; do
	/usr/bin/time -f '%e' -o "$t/time" field-plan -q --height "$t/rings.pgm" --spread "$t/spread.pgm" --tangent "$t/tangent.ppm" \
		--dither --levels 8 --masks "$t/m" -o "$t/plan.afs" 2> /dev/null
	cat "$t/time"
done | sort -g | med | awk -v N=$N '{ print "field_plan_" N "x" N "_spread_tangent_dither", $1, "s" }'
printf 'P2\n4 2\n255\n0 50 100 150 0 50 100 150\n' > "$t/b.pgm"
field-plan --height "$t/b.pgm" --levels 2 --align 1.5 --cure 0.5 --final-cure 0 -o "$t/p.afs"
# three runs against the simulator (polling like the firmware's loop); medians of
# each run's median and 99th percentile of arrival against t0 + k / 100 s
for run in $runs; do
	field-sim --spin --link "$t/dev" --log "$t/log" &
	sim=$!
	for i in $(seq 50); do [ -e "$t/dev" ] && break; sleep 0.05; done
	send-field --device "$t/dev" "$t/p.afs"
	sleep 0.1
	kill -TERM $sim; wait $sim || true
	sim=
	awk -F '\t' 'NR > 1 && $3 == "set" { if (!n) t0 = $1; d = $1 - t0 - 10 * n++; print (d < 0 ? -d : d) }' "$t/log" |
		sort -g | awk '{ v[NR] = $1 } END { printf "%.3f %.3f %d\n", v[int(NR * 0.5)], v[int(NR * 0.99)], NR }'
done > "$t/jit"
sort -g -k1 "$t/jit" | med | awk '{ print "send_field_jitter_median", $1, "ms" }'
sort -g -k2 "$t/jit" | med | awk '{ print "send_field_jitter_p99", $2, "ms" }'
sed -n 1p "$t/jit" | awk '{ print "send_field_commands", $3, "count" }'
