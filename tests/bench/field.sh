#!/bin/sh
# field.sh: magnetic printing figures (issue targets: command timing jitter at
# 100 Hz against the schedule, p99 under 2 ms; field-plan on 1024 x 1024 under 5 s).
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
trap 'kill $sim 2>/dev/null; rm -rf "$t"' EXIT
# a 1024 x 1024 bump map: concentric rings
awk 'BEGIN { print "P2\n1024 1024\n255"; for (y = 0; y < 1024; y++) { s = ""
	for (x = 0; x < 1024; x++) s = s int(127.5 + 127.5 * sin(sqrt((x - 512) ^ 2 + (y - 512) ^ 2) / 20)) " "
	print s } }' > "$t/rings.pgm"
for i in 1 2 3; do
	/usr/bin/time -f '%e' field-plan --height "$t/rings.pgm" --levels 8 --masks "$t/m" -o "$t/plan.afs" 2>&1
done | sort -g | sed -n 2p | awk '{ print "field_plan_1024x1024", $1, "s" }'
# the same with a spread ramp, a tangent map and dithering: 6-d features, error diffusion
awk 'BEGIN { print "P2\n1024 1024\n255"; for (y = 0; y < 1024; y++) { s = ""
	for (x = 0; x < 1024; x++) s = s int(x / 4) " "
	print s } }' > "$t/spread.pgm"
awk 'BEGIN { print "P3\n1024 1024\n255"; for (y = 0; y < 1024; y++) { s = ""
	for (x = 0; x < 1024; x++) s = s (y < 512 ? "255 128 128 " : "128 128 128 ")
	print s } }' > "$t/tangent.ppm"
for i in 1 2 3; do
	/usr/bin/time -f '%e' field-plan --height "$t/rings.pgm" --spread "$t/spread.pgm" --tangent "$t/tangent.ppm" \
		--dither --levels 8 --masks "$t/m" -o "$t/plan.afs" 2>&1
done | sort -g | sed -n 2p | awk '{ print "field_plan_1024x1024_spread_tangent_dither", $1, "s" }'
printf 'P2\n4 2\n255\n0 50 100 150 0 50 100 150\n' > "$t/b.pgm"
field-plan --height "$t/b.pgm" --levels 2 --align 1.5 --cure 0.5 --final-cure 0 -o "$t/p.afs"
# three runs against the simulator (polling like the firmware's loop); medians of
# each run's median and 99th percentile of arrival against t0 + k / 100 s
for run in 1 2 3; do
	field-sim --spin --link "$t/dev" --log "$t/log" &
	sim=$!
	for i in $(seq 50); do [ -e "$t/dev" ] && break; sleep 0.05; done
	send-field --device "$t/dev" "$t/p.afs"
	sleep 0.1
	kill -TERM $sim; wait $sim || true
	awk -F '\t' 'NR > 1 && $3 == "set" { if (!n) t0 = $1; d = $1 - t0 - 10 * n++; print (d < 0 ? -d : d) }' "$t/log" |
		sort -g | awk '{ v[NR] = $1 } END { printf "%.3f %.3f %d\n", v[int(NR * 0.5)], v[int(NR * 0.99)], NR }'
done > "$t/jit"
sort -g -k1 "$t/jit" | sed -n 2p | awk '{ print "send_field_jitter_median", $1, "ms" }'
sort -g -k2 "$t/jit" | sed -n 2p | awk '{ print "send_field_jitter_p99", $2, "ms" }'
sed -n 1p "$t/jit" | awk '{ print "send_field_commands", $3, "count" }'
