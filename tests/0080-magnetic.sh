#!/bin/sh
# Magnetic-flake printing: field-plan and send-field.
. "$(dirname "$0")/lib.sh"

# The five-magnet solve beats the naive one-magnet-per-axis drive (simulated geometry).
field-plan --report > "$T/report"
ok $? "field-plan --report"
get() { awk -F '\t' -v k="$1" '$1 == k { print $2 }' "$T/report"; }
mean=$(get angle_error_mean_deg) max=$(get angle_error_max_deg) nmean=$(get naive_angle_error_mean_deg) nmax=$(get naive_angle_error_max_deg)
awk -v a="$mean" -v b="$nmean" -v c="$max" -v d="$nmax" 'BEGIN { exit !(a < b && c < d) }'
ok $? "angle error: 5 magnets $mean/$max degrees, naive $nmean/$nmax (mean/max)"
near "$(get full_field_mT)" 12.56 0.05 "full field at 0.7 A in the simulated geometry"

# A measured calibration goes through the same path; too few positions are refused.
field-plan --write-calibration "$T/cal.tsv"
is "$(wc -l < "$T/cal.tsv" | tr -d ' ')" 26 "the simulated calibration: 25 positions"
is "$(field-plan --calibration "$T/cal.tsv" --report | sed -n 3p)" "$(sed -n 3p "$T/report")" "reading it back gives the same solve"
head -n 2 "$T/cal.tsv" > "$T/cal1.tsv"
err=$(field-plan --calibration "$T/cal1.tsv" --report 2>&1); st=$?
is "$st:$err" "1:field-plan: $T/cal1.tsv: 1 positions: at least 2 are needed to solve 5 currents (3 equations each)" "a calibration with too few positions"
awk -F '\t' -v OFS='\t' 'NR > 1 { for (i = 4; i <= 6; i++) $i = 0 } { print }' "$T/cal.tsv" > "$T/dead.tsv"
like "$(field-plan --calibration "$T/dead.tsv" --report 2>&1)" "the magnets' response is singular" "a magnet that does nothing makes the response singular"
like "$(field-plan --intensity 1.5 --report 2>&1)" "intensity 1.5 is outside \\(0, 1\\]" "intensity out of range is a usage error"

# The firmware header compiles.
field-plan --header "$T/field.h"
printf '#include "field.h"\nint main(void) { return field_coef[4][0] > 0 ? 0 : 1; }\n' > "$T/fw.c"
cc -o "$T/fw" -I"$T" "$T/fw.c" && "$T/fw"
ok $? "the C header of the polynomials compiles (z magnet positive for an upward field)"

# A bump map: a ramp in x, three normals, reset first, final cure last, masks partition it.
{ printf 'P2\n16 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 15); do printf '%d ' $((x < 8 ? x * 20 : (15 - x) * 20)); done; echo; done; } > "$T/bump.pgm"
field-plan --height "$T/bump.pgm" --levels 3 --align 1 --cure 0.5 --final-cure 0.2 --masks "$T/mask" -o "$T/plan.afs"
ok $? "field-plan on a bump map"
is "$(afs-dump -f 1 "$T/plan.afs" | awk 'NR > 1 { printf "%s ", $2 }')" "0 1 1 1 4 " "passes: reset, three circular, final cure"
is "$(ls "$T" | grep -c '^mask-')" 3 "a mask per curing pass"
sum=0
for m in "$T"/mask-*.png; do
	s=$($PY "$TOP/tests/pngread.py" "$m" --block-means | awk 'NR > 1 { s += $3 } END { printf "%.4f", s }')
	sum=$(awk -v a="$sum" -v b="$s" 'BEGIN { print a + b }')
done
near "$sum" 2 1e-6 "the masks cover every pixel exactly once (two 8x8 blocks)"

# send-field: the commanded field turns in the plane orthogonal to the pass normal.
send-field --dry-run "$T/plan.afs" > "$T/cmd.bin"
ok $? "send-field --dry-run"
send-field --decode < "$T/cmd.bin" > "$T/cmd.tsv"
is "$(awk 'NR > 1 && $2 == "set"' "$T/cmd.tsv" | wc -l | tr -d ' ')" 570 "100 samples a second: reset 1 s, 3 passes of 1 + 0.5 s, final cure 0.2 s"
is "$(tail -n 2 "$T/cmd.tsv" | cut -f2 | tr '\n' ' ')" "zero projector-off " "the run ends with zero current and the projector off"
worst=$($PY - "$T/cal.tsv" "$T/cmd.tsv" "$T/plan.afs" "$TOP/formats" <<'PY'
import sys, math
sys.path.insert(0, sys.argv[4])
import afs
cal = [list(map(float, l.split("\t"))) for l in open(sys.argv[1]).read().split("\n")[1:] if l]
centre = min(cal, key=lambda r: r[0] ** 2 + r[1] ** 2)[3:]
plan = list(afs.read(sys.argv[3]))[0].data
rows = [l.split("\t") for l in open(sys.argv[2]).read().split("\n")[1:] if l]
sets = [list(map(int, r[2:7])) for r in rows if r[1] == "set"]
# pass 1 starts after the 100 samples of the reset
n = plan[1][1:4]
worst = 0
for s in sets[100:250]:
    B = [sum(centre[3 * m + c] * s[m] for m in range(5)) for c in range(3)]
    l = math.sqrt(sum(b * b for b in B))
    worst = max(worst, abs(math.degrees(math.asin(sum(B[c] * n[c] for c in range(3)) / l))))
print("%.2f" % worst)
PY
)
awk -v w="$worst" 'BEGIN { exit !(w < 20) }'
ok $? "pass 1: the field stays within 20 degrees of the plane orthogonal to its normal (worst $worst)"
send-field --dry-run --imax 0.2 "$T/plan.afs" 2> "$T/warn" | send-field --decode > "$T/clamp.tsv"
is "$(awk 'NR > 1 && $2 == "set" { for (i = 3; i <= 7; i++) if ($i > 200 || $i < -200) bad++ } END { print bad + 0 }' "$T/clamp.tsv")" 0 "--imax 0.2: no current above 200 mA"
like "$(cat "$T/warn")" "^send-field: pass 1: [0-9]+ mA asked of magnet [0-9], clamped to 200 mA$" "and one warning says so"

# Interrupted: SIGINT mid-run leaves zero current and the projector off.
# wait_for FILE BYTES: until FILE holds that much (at most 10 s, so slow builds pass)
wait_for() { for i in $(seq 200); do [ "$(wc -c < "$1" 2>/dev/null || echo 0)" -ge "$2" ] && return; sleep 0.05; done; }
send-field --dry-run --realtime "$T/plan.afs" > "$T/int.bin" &
pid=$!
wait_for "$T/int.bin" 300
kill -INT $pid
wait $pid
is "$?" 130 "SIGINT ends the run (128 + 2)"
send-field --decode < "$T/int.bin" > "$T/int.tsv"
is "$(tail -n 2 "$T/int.tsv" | cut -f2 | tr '\n' ' ')" "zero projector-off " "and the last commands are zero current and projector off"
sent=$(awk 'NR > 1 && $2 == "set"' "$T/int.tsv" | wc -l | tr -d ' ')
awk -v k="$sent" 'BEGIN { exit !(k >= 20 && k < 570) }'
ok $? "interrupted part way ($sent of 570 commands sent)"

# A closed pipe is quiet; a corrupt stream is caught; a plan out of range refused.
err=$( (send-field --dry-run "$T/plan.afs" | head -c 100 > /dev/null) 2>&1)
is "$err" "" "send-field | head: nothing on stderr"
printf '\245\000\001\012' > "$T/short.bin"
like "$(send-field --decode < "$T/short.bin" 2>&1)" "unexpected end of file" "a truncated command stream"
afs-dump -f 1 "$T/plan.afs" | awk -F '\t' -v OFS='\t' 'NR == 3 { $6 = 1.5 } { print }' |
	afs-pack -k field-plan -a pass:5 -a channel > "$T/p1.afs"
afs-dump -f 2 "$T/plan.afs" | afs-pack -k table -a row:5 -a col > "$T/p2.afs"
cat "$T/p1.afs" "$T/p2.afs" > "$T/bad.afs"
err=$(send-field --dry-run "$T/bad.afs" 2>&1 > "$T/none.bin"); st=$?
is "$st:$err" "1:send-field: $T/bad.afs: frame 1: pass 2: intensity 1.5 is outside (0, 1]" "a plan out of range is refused"
is "$(wc -c < "$T/none.bin" | tr -d ' ')" 0 "before any current is sent"
# Against the simulated controller on a pseudo-terminal.
start_sim() {  # start_sim NAME [OPTIONS]: a simulator logging to $T/NAME.log, device $T/NAME.dev
	name=$1; shift
	field-sim --link "$T/$name.dev" --log "$T/$name.log" "$@" &
	sim=$!
	for i in $(seq 50); do [ -e "$T/$name.dev" ] && break; sleep 0.05; done
}
field-plan --height "$T/bump.pgm" --levels 2 --align 0.3 --cure 0.1 --final-cure 0.05 -o "$T/short.afs"
start_sim run
send-field --device "$T/run.dev" "$T/short.afs"
ok $? "send-field --device: the plan runs on the simulated controller"
sleep 0.1; kill -TERM $sim; wait $sim
send-field --dry-run "$T/short.afs" | send-field --decode | awk -F '\t' 'NR > 1 && $2 == "set" { print $3, $4, $5, $6, $7 }' > "$T/want"
awk -F '\t' 'NR > 1 && $3 == "set" { print $4, $5, $6, $7, $8 }' "$T/run.log" > "$T/got"
cmp -s "$T/want" "$T/got"
ok $? "the controller received every command, in order ($(wc -l < "$T/got" | tr -d ' ') frames)"
is "$(tail -n 2 "$T/run.log" | cut -f3 | tr '\n' ' ')" "zero projector-off " "and ended at zero with the projector off"
med=$(awk -F '\t' 'NR > 1 && $3 == "set" { if (p) print $1 - p; p = $1 }' "$T/run.log" | sort -g | awk '{ v[NR] = $1 } END { print v[int(NR / 2)] }')
awk -v m="$med" 'BEGIN { exit !(m > 5 && m < 20) }'
ok $? "commands arrive paced, median interval $med ms (100 Hz asked)"

start_sim dog
send-field --device "$T/dog.dev" "$T/plan.afs" &
sf=$!
wait_for "$T/dog.log" 600
kill -KILL $sf; wait $sf 2>/dev/null
for i in $(seq 100); do grep -q watchdog "$T/dog.log" && break; sleep 0.05; done
kill -TERM $sim; wait $sim
gap=$(awk -F '\t' '$3 == "set" { last = $1 } $3 == "watchdog" { printf "%.0f", $1 - last; exit }' "$T/dog.log")
like "$gap" "^[0-9]+$" "a killed sender (no zero frame) trips the watchdog"
awk -v g="$gap" 'BEGIN { exit !(g >= 190 && g < 1000) }'
ok $? "after the 200 ms of silence ($gap ms)"

start_sim clamp
send-field --imax 0.2 --device "$T/clamp.dev" "$T/short.afs" 2>/dev/null
sleep 0.1; kill -TERM $sim; wait $sim
is "$(awk -F '\t' 'NR > 1 && $3 == "set" { for (i = 4; i <= 8; i++) if ($i > 200 || $i < -200) bad++ } END { print bad + 0 }' "$T/clamp.log")" 0 "the controller never sees more than --imax"

# Acknowledgements: a controller that hangs after 30 frames ends the run with an
# error within the 100 ms allowed (its own watchdog zeroes it); a noisy line's single
# refusals are counted; refusal after refusal is an error.
start_sim mute --mute-after 30
err=$(send-field --device "$T/mute.dev" "$T/plan.afs" 2>&1); st=$?
sleep 0.3; kill -TERM $sim; wait $sim
is "$st:$err" "1:send-field: $T/mute.dev: frame 30 not acknowledged within 100 ms: the controller is not answering" "a hung controller is noticed"
is "$(awk -F '\t' '$3 == "set"' "$T/mute.log" | wc -l | tr -d ' ')" 30 "it took 30 commands"
is "$(tail -n 1 "$T/mute.log" | cut -f3)" watchdog "and its watchdog zeroed the magnets"
start_sim nak --nak-every 7
err=$(send-field --device "$T/nak.dev" "$T/short.afs" 2>&1); st=$?
sleep 0.1; kill -TERM $sim; wait $sim
is "$st" 0 "every 7th frame refused: the run still ends"
like "$err" "^send-field: $T/nak.dev: [0-9]+ of [0-9]+ frames refused by the controller \\(checksum errors\\); the next command replaced each$" "and the refusals are reported"
refused=$(echo "$err" | sed 's/.*: \([0-9]*\) of \([0-9]*\) frames.*/\1 \2/')
awk -v r="$refused" 'BEGIN { split(r, a, " "); exit !(a[1] >= int(a[2] / 7) - 1 && a[1] <= int(a[2] / 7) + 2) }'
ok $? "one in seven ($refused)"
is "$(tail -n 2 "$T/nak.log" | cut -f3 | tr '\n' ' ')" "zero projector-off " "the zero frames were taken at the end"
start_sim deaf --nak-every 1
err=$(send-field --device "$T/deaf.dev" "$T/short.afs" 2>&1); st=$?
sleep 0.1; kill -TERM $sim; wait $sim
is "$st:$err" "1:send-field: $T/deaf.dev: 10 frames in a row refused by the controller (checksum errors): the link is corrupting commands" "refusal after refusal is an error"
# The predicted appearance (a model fitted to reported figures): a flat print lit from
# higher up is nearer its specular direction, so brighter.
printf 'P2\n8 8\n255\n' > "$T/flat.pgm"; for i in $(seq 64); do echo 0; done >> "$T/flat.pgm"
field-plan --height "$T/flat.pgm" --levels 1 --predict "$T/pred.png" -o "$T/flat.afs"
is "$($PY "$TOP/tests/pngread.py" "$T/pred.png" | cut -d' ' -f1-2)" "52 40" "--predict: 3 elevations x 4 azimuths of 8 x 8"
lo=$($PY "$TOP/tests/pngread.py" "$T/pred.png" 8 8 | tail -1 | cut -d' ' -f1)
hi=$($PY "$TOP/tests/pngread.py" "$T/pred.png" 8 32 | tail -1 | cut -d' ' -f1)
awk -v a="$lo" -v b="$hi" 'BEGIN { exit !(b > a) }'
ok $? "a flat print is brighter lit from 70 degrees than from 30 ($hi > $lo)"

# The documented pipeline.
sh "$TOP/pipelines/magnetic.sh" "$T/pipe" > "$T/pipe.log" 2>&1
ok $? "pipelines/magnetic.sh runs"
like "$(cat "$T/pipe.log")" "magnetic: 8 passes, [0-9]+ s of printing" "a reset, six passes and the final cure"
is "$(ls "$T/pipe" | grep -c '^mask-')" 6 "six masks"
[ -s "$T/pipe/predicted.png" ]; ok $? "and the predicted look"
done_testing
