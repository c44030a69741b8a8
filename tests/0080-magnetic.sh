#!/bin/sh
# Magnetic-flake printing: field-plan and send-field.
. "$(dirname "$0")/lib.sh"

# The simulated magnets (finite cylinders, formats/field-plan.md): the quadrature
# against the closed-form field on a cylinder's axis, at the centre.
field-plan --write-calibration "$T/cal.tsv"
is "$(wc -l < "$T/cal.tsv" | tr -d ' ')" 26 "the simulated calibration: 25 positions"
is "$($PY - "$T/cal.tsv" <<'PY'
import math, sys
rows = [list(map(float, l.split("\t"))) for l in open(sys.argv[1]).read().split("\n")[1:] if l]
c = [r for r in rows if r[0] == 0 and r[1] == 0][0]
# B on the axis at z from the face of a cylinder (length L, radius a) magnetised at M:
# mu0 M / 2 ((z + L) / hypot(z + L, a) - z / hypot(z, a)); the x pair makes 13.877 mT
# at 0.7 A (so that the full field, after the scaling, is the thesis's 9 mT)
f = lambda z, L, a: (z + L) / math.hypot(z + L, a) - z / math.hypot(z, a)
x = 13.877 / 1.4
print("%.4f %.4f" % (c[3] / -x, c[3 + 12 + 2] / (x * f(16, 25, 20) / f(20, 25, 20))))
PY
)" "1.0000 0.9999" "the +x magnet's centre field is 13.877 / 1.4 mT/A, the z magnet's the closed form's to 0.02%"

# The report: in sample, out of sample on grids off every solve position, the
# thesis's protocol, the perceived normal, and magnets built within tolerances; the
# five-magnet solve beats the naive drive everywhere.
field-plan --report "$T/report" > "$T/stdout"
ok $? "field-plan --report FILE"
is "$(wc -c < "$T/stdout" | tr -d ' ')" 0 "and nothing on standard output"
get() { awk -F '\t' -v k="$1" '$1 == k { print $2 }' "$T/report"; }
near "$(get full_field_mT)" 9.000 0.0005 "full field at 0.7 A: the thesis's 9 mT after the scaling (3.5.1)"
near "$(get pair_field_mT)" 13.877 0.001 "which the x pair alone makes 13.877 mT of (the exact least-squares map loses 35.1%)"
for w in in_sample out_of_sample centre protocol protocol_tolerance tolerance; do
	mx=max; case $w in *tolerance) mx=max_mean ;; esac
	mean=$(get ${w}_angle_error_mean_deg) max=$(get ${w}_angle_error_${mx}_deg) nmean=$(get ${w}_naive_angle_error_mean_deg) nmax=$(get ${w}_naive_angle_error_${mx}_deg)
	awk -v a="$mean" -v b="$nmean" -v c="$max" -v d="$nmax" 'BEGIN { exit !(a < b && c < d) }'
	ok $? "$w: angle error of 5 magnets $mean/$max degrees, naive $nmean/$nmax (mean/max)"
done
is "$(get out_of_sample_positions):$(get out_of_sample_area_mm):$(get centre_positions)" "256:7.5:64" "out of sample: 16 x 16 over 7.5 x 7.5 mm; the centre 8 x 8 over 1.75 x 1.75 mm"
like "$(get out_of_sample_normal_error_mean_deg):$(get out_of_sample_normal_error_max_deg)" "^[0-9]\.[0-9][0-9]:[0-9]\.[0-9][0-9]$" "the perceived normal's error is reported ($(get out_of_sample_normal_error_mean_deg)/$(get out_of_sample_normal_error_max_deg))"
# built within tolerances the solve is worse than on its own model, and still better
# than the naive drive is on its own model
awk -v t="$(get protocol_tolerance_angle_error_mean_deg)" -v i="$(get protocol_angle_error_mean_deg)" -v n="$(get protocol_naive_angle_error_mean_deg)" 'BEGIN { exit !(t > i && t < n) }'
ok $? "the protocol under tolerances: $(get protocol_tolerance_angle_error_mean_deg) mean, between in sample $(get protocol_angle_error_mean_deg) and naive $(get protocol_naive_angle_error_mean_deg)"
is "$(get tolerance_draws):$(get tolerance_position_mm):$(get tolerance_strength_percent):$(get tolerance_tilt_deg)" "100:1:5:2" "100 builds within 1 mm, 5% and 2 degrees"
# the guide's figures are the report's
for k in protocol_angle_error_mean_deg protocol_angle_error_max_deg protocol_naive_angle_error_mean_deg protocol_naive_angle_error_max_deg out_of_sample_angle_error_mean_deg out_of_sample_angle_error_max_deg out_of_sample_normal_error_max_deg protocol_tolerance_angle_error_mean_deg protocol_tolerance_angle_error_max_mean_deg protocol_tolerance_angle_error_max_worst_deg protocol_tolerance_naive_angle_error_mean_deg protocol_tolerance_naive_angle_error_max_mean_deg protocol_tolerance_naive_angle_error_max_worst_deg full_field_mT pair_field_mT full_field_loss_percent; do
	grep -q "$k $(get $k)" "$TOP/examples/magnetic/README.md"; ok $? "the magnetic guide quotes $k $(get $k)"
done

# Calibration beyond the thesis: the magnets as built, fitted to Hall-probe readings.
# Noise-free readings of the nominal magnets give them back; readings of a build
# within tolerances (seed 7) with a probe's 0.05 mT noise fit to the noise, and the
# currents solved on the fit bring the protocol back near the nominal figure.
magnet-fit --simulate 0 --noise-mt 0 -o "$T/hall0.tsv"
magnet-fit --report "$T/fit0.tsv" -o "$T/cal0.tsv" "$T/hall0.tsv"
fget() { awk -F '\t' -v k="$2" '$1 == k { print $2 }' "$1"; }
is "$(for m in 0 1 2 3 4; do printf '%s %s %s ' "$(fget "$T/fit0.tsv" m${m}_dx_mm)" "$(fget "$T/fit0.tsv" m${m}_strength)" "$(fget "$T/fit0.tsv" m${m}_rms_mT)"; done)" \
	"0.000 1.0000 0.0000 0.000 1.0000 0.0000 0.000 1.0000 0.0000 0.000 1.0000 0.0000 0.000 1.0000 0.0000 " "noise-free readings of the nominal magnets fit back to them exactly"
magnet-fit --simulate 7 -o "$T/hall7.tsv"
is "$(wc -l < "$T/hall7.tsv" | tr -d ' ')" 126 "a simulated session: 25 points x 5 magnets, one at a time"
magnet-fit --report "$T/fit7.tsv" --truth 7 -o "$T/cal7.tsv" "$T/hall7.tsv"
ok $? "magnet-fit fits the readings"
worst=$(for m in 0 1 2 3 4; do fget "$T/fit7.tsv" m${m}_rms_mT; done | sort -g | tail -n 1)
awk -v r="$worst" 'BEGIN { exit !(r > 0.035 && r < 0.06) }'
ok $? "every magnet fits to the probe's noise (worst rms $worst mT for 0.05)"
fm=$(fget "$T/fit7.tsv" fitted_protocol_angle_error_mean_deg) nm=$(fget "$T/fit7.tsv" nominal_protocol_angle_error_mean_deg)
near "$fm" "$(get protocol_angle_error_mean_deg)" 0.3 "on build 7 the fitted calibration gives $fm degrees mean on the protocol, near the nominal model's in-sample $(get protocol_angle_error_mean_deg)"
awk -v f="$fm" -v n="$nm" 'BEGIN { exit !(f < 0.7 * n) }'
ok $? "where the nominal calibration gives $nm"
field-plan --calibration "$T/cal7.tsv" --report "$T/fitted-report.tsv"
ok $? "field-plan takes the fitted calibration"

# Lobes from measurements: swatches a printer measured (here made from known
# constants by the model's own formula, with 0.1 degree of measurement noise) give the
# constants back; field-plan --lobes plans with them. Swatches at one tilt fit no
# tilt term: it stays the thesis's, marked assumed.
$PY - "$T/swatches.tsv" "$T/flat-swatches.tsv" <<'PY'
import math, random, sys
random.seed(7)
U, D, TILT, S, R = 14.0, 4.2, 0.15, 6.0, 2.8   # the "printer's" constants
step = lambda tau: 1 / (1 + math.exp(-(tau - 0.3) / 0.03))
def rows(tilts):
    out = ["schedule\tintensity\tfull_field_mT\ttau\ttilt_deg\twidth_deg\tpolar_ratio"]
    for tilt in tilts:
        for i in (0, 0.25, 0.5, 0.75, 1):
            w = U - D * min(1, i * 9 / 9) + TILT * tilt + random.gauss(0, 0.1)
            out.append("circular\t%g\t9\t0\t%g\t%.3f\t-" % (i, tilt, w))
        for tau in (0.2, 0.3, 0.45, 0.8):
            st = step(tau)
            w = U - D + TILT * tilt + S * st + random.gauss(0, 0.1)
            out.append("spiral\t1\t9\t%g\t%g\t%.3f\t-" % (tau, tilt, w))
            out.append("line\t1\t9\t%g\t%g\t%.3f\t%.3f" % (tau, tilt, w, 1 + (R - 1) * st + random.gauss(0, 0.02)))
    return "\n".join(out) + "\n"
open(sys.argv[1], "w").write(rows((0, 10, 20, 30)))
open(sys.argv[2], "w").write(rows((0,)))
PY
lobe-fit -q -o "$T/lobes.tsv" "$T/swatches.tsv"
ok $? "lobe-fit fits 52 swatches"
lk() { awk -F '\t' -v k="$2" '$1 == k { print $2 }' "$1"; }
near "$(lk "$T/lobes.tsv" width_unaligned_deg)" 14 0.1 "the unaligned width comes back ($(lk "$T/lobes.tsv" width_unaligned_deg) for 14)"
near "$(lk "$T/lobes.tsv" width_drop_deg)" 4.2 0.15 "its drop at full alignment ($(lk "$T/lobes.tsv" width_drop_deg) for 4.2)"
near "$(lk "$T/lobes.tsv" width_per_tilt_deg)" 0.15 0.01 "the growth per degree of tilt ($(lk "$T/lobes.tsv" width_per_tilt_deg) for 0.15)"
near "$(lk "$T/lobes.tsv" width_spiral_deg)" 6 0.15 "the spiral's widening ($(lk "$T/lobes.tsv" width_spiral_deg) for 6)"
near "$(lk "$T/lobes.tsv" line_polar_ratio)" 2.8 0.03 "the line field's polar ratio ($(lk "$T/lobes.tsv" line_polar_ratio) for 2.8)"
is "$(awk -F '\t' 'NR > 1 && $3 ~ /^assumed/ { printf "%s ", $1 }' "$T/lobes.tsv")" "full_alignment_mT spiral_step_tau rounding_radius_per_tilt spiral_darkening line_min_tau " "and names each constant still assumed"
lobe-fit -q -o "$T/flat-lobes.tsv" "$T/flat-swatches.tsv"
is "$(awk -F '\t' '$1 == "width_per_tilt_deg" { print $2, substr($3, 1, 7) }' "$T/flat-lobes.tsv")" "0.1000 assumed" "swatches at one tilt: the tilt term stays the thesis's 0.1, assumed"
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n0\t0\t0\t30\t-\n' > "$T/far.tsv"
printf 'P2\n2 1\n255\n0 0\n' > "$T/far.pgm"
is "$(field-plan --lobes "$T/lobes.tsv" --labels "$T/far.pgm" --targets "$T/far.tsv" -o "$T/none.afs" 2>&1)" "field-plan: $T/far.tsv: line 2: lobe width 30 degrees is out of reach at tilt 0 ($(awk -v u="$(lk "$T/lobes.tsv" width_unaligned_deg)" -v d="$(lk "$T/lobes.tsv" width_drop_deg)" -v s="$(lk "$T/lobes.tsv" width_spiral_deg)" 'BEGIN { printf "%.2f to %.2f", u - d, u - d + s / (1 + exp(-0.7 / 0.03)) }'))" "field-plan --lobes plans with the fitted constants (its reach is theirs)"

# A measured calibration goes through the same path, with a leave-one-out error;
# too few positions are refused.
field-plan --calibration "$T/cal.tsv" --report "$T/mreport"
is "$(sed -n 2,8p "$T/mreport")" "$(sed -n 2,8p "$T/report")" "reading it back gives the same solve"
like "$(grep leave_one_out "$T/mreport" | cut -f2 | tr '\n' ' ')" "^[0-9]+\.[0-9]+ [0-9]+\.[0-9]+ $" "and a leave-one-out error"
head -n 2 "$T/cal.tsv" > "$T/cal1.tsv"
err=$(field-plan --calibration "$T/cal1.tsv" --report "$T/r1" 2>&1); st=$?
is "$st:$err" "1:field-plan: $T/cal1.tsv: 1 positions: at least 2 are needed to solve 5 currents (3 equations each)" "a calibration with too few positions"
awk -F '\t' -v OFS='\t' 'NR > 1 { for (i = 4; i <= 6; i++) $i = 0 } { print }' "$T/cal.tsv" > "$T/dead.tsv"
like "$(field-plan --calibration "$T/dead.tsv" --report "$T/r1" 2>&1)" "the magnets' response is singular" "a magnet that does nothing makes the response singular"
like "$(field-plan --intensity 1.5 --report "$T/r1" 2>&1)" "intensity 1.5 is outside \\(0, 1\\]" "intensity out of range is a usage error"

# The firmware header compiles.
field-plan --header "$T/field.h"
printf '#include "field.h"\nint main(void) { return field_matrix[4][2] > 0 && FIELD_PLAN_IMAX_MA == 700 ? 0 : 1; }\n' > "$T/fw.c"
cc -o "$T/fw" -I"$T" "$T/fw.c" && "$T/fw"
ok $? "the C header of the current matrix compiles (z magnet positive for an upward field, 700 mA)"

# A bump map: a ramp in x, three normals, reset first, final cure last, masks partition it.
{ printf 'P2\n16 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 15); do printf '%d ' $((x < 8 ? x * 20 : (15 - x) * 20)); done; echo; done; } > "$T/bump.pgm"
field-plan --height "$T/bump.pgm" --levels 3 --align 1 --cure 0.5 --final-cure 0.2 --masks "$T/mask" -o "$T/plan.afs" 2> "$T/summary"
ok $? "field-plan on a bump map"
is "$(cat "$T/summary")" "field-plan: 5 passes (1 reset, 3 circular, 0 spiral, 0 line, 1 final cure), tilt 9 to 17 degrees, 6 s of printing (0 min 06 s)" "a summary on standard error: passes by schedule, tilts, time (1 + 3 x 1.5 + 0.2 s)"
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
like "$(cat "$T/warn")" "^send-field: pass 1: [0-9]+ mA asked of a magnet; all five scaled by 0\\.[0-9]+ to 200 mA, keeping the field's direction$" "and one warning says so"
# scaled together, not clamped one by one: every frame's field points where the plan's does
paste "$T/cmd.tsv" "$T/clamp.tsv" | awk -F '\t' 'NR > 1 && $2 == "set" { d = 0; n1 = 0; n2 = 0
	for (i = 3; i <= 7; i++) { d += $i * $(i + 7); n1 += $i * $i; n2 += $(i + 7) * $(i + 7) }
	if (n1 > 0) { c = d / sqrt(n1 * n2); if (c < worst || worst == "") worst = c } } END { printf "%.6f", worst }' > "$T/cos"
awk -v c="$(cat "$T/cos")" 'BEGIN { exit !(c > 0.99999) }'
ok $? "the scaled currents are parallel to the planned ones (worst cosine $(cat "$T/cos"))"

# Signals: every one that ends the process ends it through the zeroing path, whole
# frames only (the stream decodes), also when a second signal follows at once. dfl runs
# a command with SIGINT and SIGQUIT at their defaults (a shell's background job
# ignores them, and send-field keeps a signal ignored at start ignored); it execs, so
# only in the background.
# wait_for FILE BYTES: until FILE holds that much (at most 10 s, so slow builds pass)
wait_for() { for i in $(seq 200); do [ "$(wc -c 2>/dev/null < "$1" || echo 0)" -ge "$2" ] && return; sleep 0.05; done; }
dfl() { exec $PY -c 'import os, signal, sys
for s in (signal.SIGINT, signal.SIGQUIT): signal.signal(s, signal.SIG_DFL)
os.execvp(sys.argv[1], sys.argv[1:])' "$@"; }
for sig in INT QUIT TERM HUP USR1 USR2 ALRM XCPU PROF RTMIN SEGV TERM+USR1; do
	# the background job truncates the file when it gets there: until then the last
	# round's frames would pass for this one's and the signal would hit the shell
	rm -f "$T/int.bin"
	dfl send-field --dry-run --realtime "$T/plan.afs" > "$T/int.bin" 2> "$T/int.err" &
	pid=$!
	wait_for "$T/int.bin" 300
	first=${sig%+*}
	kill -s "$first" $pid
	[ "$first" != "$sig" ] && kill -s "${sig#*+}" $pid
	wait $pid
	st=$?
	num=$(kill -l "$first" 2>/dev/null || $PY -c "import signal; print(int(signal.SIG$first))")
	send-field --decode < "$T/int.bin" > "$T/int.tsv" 2>&1
	got="$st $(tail -n 2 "$T/int.tsv" | cut -f2 | tr '\n' ' ')"
	sent=$(awk 'NR > 1 && $2 == "set"' "$T/int.tsv" | wc -l | tr -d ' ')
	[ "$sent" -ge 20 ] && [ "$sent" -lt 570 ] || got="$got (sent $sent)"
	# of two signals at once either may be the one taken
	[ "$sig" = TERM+USR1 ] && [ "$st" = 138 ] && got="$((128 + num))${got#138}"
	is "$got" "$((128 + num)) zero projector-off " "SIG$sig mid-run ($sent of 570 frames): exit 128 + $num, whole frames, then zero and projector off"
done
like "$(cat "$T/int.err")" "^send-field: (Terminated|User defined signal 1): the magnets are zeroed and the UV is off$" "and it says so on standard error"

# A closed pipe is quiet; a corrupt stream is caught; a plan out of range refused.
err=$( (send-field --dry-run "$T/plan.afs" | head -c 100 > /dev/null) 2>&1)
is "$err" "" "send-field | head: nothing on stderr"
printf '\245\000\001\012' > "$T/short.bin"
like "$(send-field --decode < "$T/short.bin" 2>&1)" "unexpected end of file" "a truncated command stream"
afs-dump -f 1 "$T/plan.afs" | awk -F '\t' -v OFS='\t' 'NR == 3 { $6 = 1.5 } { print }' |
	afs-pack -k field-plan -m imax_a=0.7 -a pass:5 -a channel > "$T/p1.afs"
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
for i in $(seq 100); do grep -q tripped-watchdog "$T/dog.log" && break; sleep 0.05; done
kill -TERM $sim; wait $sim
gap=$(awk -F '\t' '$3 == "set" { last = $1 } $3 == "tripped-watchdog" { printf "%.0f", $1 - last; exit }' "$T/dog.log")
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
nl='
'
is "$st:$err" "1:send-field: $T/mute.dev: frame 33 not acknowledged within 100 ms: the controller is not answering${nl}send-field: $T/mute.dev: the zero frames were not confirmed (5 tries): the controller's watchdog is the last guard; check that the magnets and the UV are off" "a hung controller is noticed (frame 33: 0 to 2 were the handshake), and the zeroing could not be confirmed"
is "$(awk -F '\t' '$3 == "set"' "$T/mute.log" | wc -l | tr -d ' ')" 30 "it took 30 commands"
is "$(tail -n 1 "$T/mute.log" | cut -f3)" tripped-watchdog "and its watchdog zeroed the magnets"
start_sim nak --nak-every 7
err=$(send-field --device "$T/nak.dev" "$T/short.afs" 2>&1); st=$?
sleep 0.1; kill -TERM $sim; wait $sim
is "$st" 0 "every 7th frame refused: the run still ends"
like "$err" "^send-field: $T/nak.dev: [0-9]+ of [0-9]+ frames refused by the controller \\([0-9]+ checksum error\\), 0 answers corrupted; the next command replaced each$" "and the refusals are reported, named"
refused=$(echo "$err" | sed 's/.*: \([0-9]*\) of \([0-9]*\) frames.*/\1 \2/')
awk -v r="$refused" 'BEGIN { split(r, a, " "); exit !(a[1] >= int(a[2] / 7) - 1 && a[1] <= int(a[2] / 7) + 2) }'
ok $? "one in seven ($refused)"
is "$(tail -n 2 "$T/nak.log" | cut -f3 | tr '\n' ' ')" "zero projector-off " "the zero frames were taken at the end"
start_sim deaf --nak-every 1
err=$(send-field --device "$T/deaf.dev" "$T/short.afs" 2>&1); st=$?
sleep 0.1; kill -TERM $sim; wait $sim
is "$st:$err" "1:send-field: $T/deaf.dev: 10 frames in a row refused by the controller (the last: checksum error): the link is corrupting commands${nl}send-field: $T/deaf.dev: the zero frames were not confirmed (5 tries): the controller's watchdog is the last guard; check that the magnets and the UV are off" "refusal after refusal is an error"

# The controller says who it is; send-field refuses one that does not match the plan.
start_sim silent --no-announce
err=$(send-field --device "$T/silent.dev" --announce-timeout 500 "$T/short.afs" 2>&1); st=$?
kill -TERM $sim; wait $sim
is "$st:$(echo "$err" | head -n 1)" "1:send-field: $T/silent.dev: no announcement from the controller within 500 ms: not a field controller, or firmware older than protocol 3" "a controller that does not announce itself"
is "$(awk -F '\t' '$3 == "set"' "$T/silent.log" | wc -l | tr -d ' ')" 0 "is sent no current"
start_sim old --announce-version 1
err=$(send-field --device "$T/old.dev" "$T/short.afs" 2>&1); st=$?
kill -TERM $sim; wait $sim
is "$st:$(echo "$err" | head -n 1)" "1:send-field: $T/old.dev: the controller speaks protocol 1 with 5 channels; send-field speaks 3 with 5: flash examples/firmware" "a controller of another protocol version"
start_sim weak --limit 500
err=$(send-field --device "$T/weak.dev" "$T/short.afs" 2>&1); st=$?
kill -TERM $sim; wait $sim
is "$st:$(echo "$err" | head -n 1)" "1:send-field: $T/weak.dev: the controller's limit is 500 mA, the plan needs 700 mA (meta imax_a; --imax 0.5 scales the field down)" "a controller whose limit is below the plan's imax"
is "$(awk -F '\t' '$3 == "set"' "$T/weak.log" | wc -l | tr -d ' ')" 0 "is sent no current"
start_sim weak2 --limit 500
# (a generous --ack-timeout: this run is about the limit, and a loaded machine with
# sanitizers once took longer than the default 100 ms to answer)
err=$(send-field --device "$T/weak2.dev" --imax 0.5 --ack-timeout 500 "$T/short.afs" 2>&1)
ok $? "with --imax 0.5 the plan runs on the 500 mA controller" || printf '%s\n' "$err" | sed 's/^/#   /'
kill -TERM $sim; wait $sim
is "$(awk -F '\t' 'NR > 1 && $3 == "set" { for (i = 4; i <= 8; i++) if ($i > 500 || $i < -500) bad++ } END { print bad + 0 }' "$T/weak2.log")" 0 "and never above 500 mA"
err=$(send-field --dry-run --imax 0.9 "$T/short.afs" 2>&1 > /dev/null); st=$?
is "$st:$err" "1:send-field: --imax 0.9 A is above the plan's 0.7 A (meta imax_a): the plan never asks more than its own" "--imax above the plan's"

# field-sim takes every command of the protocol: a field-direction frame goes through
# the current matrix of the simulated magnets at its limit (the header's).
start_sim dir
ack=$($PY - "$T/dir.dev" "$TOP/tests" <<'PY'
import os, struct, sys, time
sys.path.insert(0, sys.argv[2])
from fieldframes import crc8, frame
fd = os.open(sys.argv[1], os.O_RDWR | os.O_NOCTTY)
def answer(seq):
    got, end = b"", time.time() + 2
    while time.time() < end and bytes([0x5A, seq]) not in got:
        got += os.read(fd, 64)
    i = got.index(bytes([0x5A, seq]))
    return "%d %d" % (got[i + 2], got[i + 3] == crc8(got[i + 1 : i + 3]))
# before the handshake's arming frame a command is refused as disarmed (4)
os.write(fd, frame(5, 4, struct.pack("<hhhB", 0, 0, 10000, 255)))
first = answer(5)
os.write(fd, frame(6, 7, b""))
answer(6)
os.write(fd, frame(7, 4, struct.pack("<hhhB", 0, 0, 10000, 255)))
print(first, answer(7))
PY
)
sleep 0.1; kill -TERM $sim; wait $sim
is "$ack" "4 1 0 1" "a direction frame is refused before the arming frame (4), then acknowledged ok, with a good CRC"
want=$(awk '/^static const float field_matrix/ { for (i = 0; i < 5; i++) getline; gsub(/[{},f]/, " "); printf "%d", $3 * 1000 + 0.5; exit }' "$T/field.h")
is "$(awk -F '\t' '$3 == "direction" { print $8 }' "$T/dir.log")" "$want" "and drives the z magnet with the matrix's z entry ($want mA)"

# Answers with bad checksums are counted; a later answer stands for the lost one.
start_sim noisy --corrupt-acks 5
err=$(send-field --device "$T/noisy.dev" "$T/short.afs" 2>&1); st=$?
sleep 0.1; kill -TERM $sim; wait $sim
is "$st" 0 "every 5th answer corrupted on the way back: the run still ends"
like "$err" "^send-field: $T/noisy.dev: 0 of [0-9]+ frames refused by the controller \\(none\\), [1-9][0-9]* answers corrupted; the next command replaced each$" "and the corrupted answers are reported"
is "$(tail -n 2 "$T/noisy.log" | cut -f3 | tr '\n' ' ')" "zero projector-off " "the zero frames were taken"

# A signal against the controller: zeroed by frames the controller confirmed, not by
# its watchdog.
start_sim sig
dfl send-field --device "$T/sig.dev" "$T/plan.afs" 2> "$T/sig.err" &
sf=$!
wait_for "$T/sig.log" 3000
kill -USR1 $sf; wait $sf; st=$?
sleep 0.3; kill -TERM $sim; wait $sim
is "$st:$(tail -n 2 "$T/sig.log" | cut -f3 | tr '\n' ' ')$(grep -c watchdog "$T/sig.log")" "138:zero projector-off 0" "SIGUSR1: exit 138, zero and projector off confirmed, no watchdog needed"

# The projector command runs without a shell, with the pass and its mask; the field
# is held meanwhile (no watchdog trip) and the pass's clock starts after it.
field-plan --height "$T/bump.pgm" --levels 2 --align 0.3 --cure 0.1 --final-cure 0.05 --masks "$T/pm;touch INJECTED" -o "$T/proj.afs"
printf '#!/bin/sh\nprintf "%%s|%%s\\n" "$1" "$2" >> "%s/proj.args"\nsleep 0.3\n' "$T" > "$T/proj.sh"; chmod +x "$T/proj.sh"
start_sim proj
(cd "$T" && send-field --device "$T/proj.dev" --projector "$T/proj.sh" "$T/proj.afs")
ok $? "send-field --projector runs"
sleep 0.1; kill -TERM $sim; wait $sim
[ ! -e "$T/INJECTED" ]; ok $? "a mask prefix with shell syntax reaches no shell"
is "$(cat "$T/proj.args" | tr '\n' ' ')" "1|$T/pm;touch INJECTED-01.png 2|$T/pm;touch INJECTED-02.png 3|white " "the projector gets each pass and its mask file"
is "$(grep -c watchdog "$T/proj.log")" 0 "the field is held while the projector command runs (0.9 s in all, beyond the 200 ms watchdog each time)"
close=$(awk -F '\t' '$3 == "set" { if (p != "" && $1 - p < 2) k++; p = $1 } END { print k + 0 }' "$T/proj.log")
awk -v k="$close" 'BEGIN { exit !(k <= 5) }'
ok $? "and the pacing restarts after it: $close of the set frames under 2 ms apart"
printf '#!/bin/sh\nsleep 30\n' > "$T/hang.sh"; chmod +x "$T/hang.sh"
start_sim hang
t0=$(date +%s)
err=$(send-field --device "$T/hang.dev" --projector "$T/hang.sh" --projector-timeout 1 "$T/proj.afs" 2>&1); st=$?
t1=$(date +%s)
sleep 0.1; kill -TERM $sim; wait $sim
is "$st:$err" "1:send-field: pass 1: the projector command $T/hang.sh did not finish within 1 s (--projector-timeout)" "a projector command that hangs is killed"
[ $((t1 - t0)) -le 4 ]; ok $? "within the timeout ($((t1 - t0)) s)"
is "$(tail -n 2 "$T/hang.log" | cut -f3 | tr '\n' ' ')" "zero projector-off " "and the run ends zeroed"
pgrep -f "$T/hang.sh" > /dev/null; ok $((! $?)) "the hung command is gone"
# a controller that stops answering while the projector command runs: the run ends,
# and the command with it
start_sim pmute --mute-after 40
err=$(send-field --device "$T/pmute.dev" --projector "$T/hang.sh" "$T/proj.afs" 2>&1); st=$?
sleep 0.1; kill -TERM $sim; wait $sim
like "$st:$err" "^1:send-field: $T/pmute.dev: frame [0-9]+ not acknowledged within 100 ms" "the controller hangs while the projector command runs"
sleep 0.1
pgrep -f "$T/hang.sh" > /dev/null; ok $((! $?)) "and the projector command is killed with the run"
printf '#!/bin/sh\nexit 3\n' > "$T/fail.sh"; chmod +x "$T/fail.sh"
err=$(send-field --dry-run --projector "$T/fail.sh" "$T/proj.afs" 2>&1 > /dev/null); st=$?
is "$st:$err" "1:send-field: pass 1: the projector command $T/fail.sh 1 $T/pm;touch INJECTED-01.png failed (exit status 3)" "a projector command that fails"
err=$(field-plan --height "$T/bump.pgm" --masks "$(printf 'a\tb')" -o "$T/none.afs" 2>&1); st=$?
is "$st:$(echo "$err" | head -n 1)" "2:field-plan: --masks holds the control character 0x09: give a plain path prefix" "a mask prefix with a control character is refused at the start"

# A mask prefix that looks like an option, or holds a C1 control, reaches nobody as
# such: a relative path is passed as ./PATH, and the cure pass's word "white" is
# never a path (paths start with / or ./).
(cd "$T" && field-plan --height "$T/bump.pgm" --levels 2 --align 0.3 --cure 0.1 --final-cure 0.05 --masks=--help -o "$T/dash.afs")
rm -f "$T/proj.args"
(cd "$T" && send-field --dry-run --projector "$T/proj.sh" "$T/dash.afs" > /dev/null)
is "$(cat "$T/proj.args" | tr '\n' ' ')" "1|./--help-01.png 2|./--help-02.png 3|white " "a mask prefix --help reaches the projector as ./--help-NN.png"
err=$(field-plan --height "$T/bump.pgm" --masks "$(printf 'a\302\233b')" -o "$T/none.afs" 2>&1); st=$?
is "$st:$(echo "$err" | head -n 1)" "2:field-plan: --masks holds the control character 0x9b: give a plain path prefix" "a mask prefix with U+009B (CSI) is refused"
(cd "$T" && field-plan --height "$T/bump.pgm" --levels 1 --masks "$(printf 'm\321\200\305\221')" -o "$T/utf.afs" 2> /dev/null)
ok $? "a mask prefix of Cyrillic and Hungarian letters (continuation bytes 0x80, 0x91) is taken"

# The handshake refuses what cannot carry the plan safely, before any current.
start_sim longdog --watchdog-ms 5000
err=$(send-field --device "$T/longdog.dev" "$T/short.afs" 2>&1); st=$?
kill -TERM $sim; wait $sim
is "$st:$(echo "$err" | head -n 1)" "1:send-field: $T/longdog.dev: the controller's watchdog is 5000 ms, above the 250 ms this run allows (--max-watchdog): a host that dies would leave the magnets on that long" "a controller announcing a 5 s watchdog is refused"
is "$(awk -F '\t' '$3 == "set"' "$T/longdog.log" | wc -l | tr -d ' ')" 0 "is sent no current"
start_sim ohm40 --loop-ohm 40
err=$(send-field --device "$T/ohm40.dev" "$T/short.afs" 2>&1); st=$?
kill -TERM $sim; wait $sim
like "$st:$(echo "$err" | head -n 1)" "^1:send-field: $T/ohm40.dev: magnet 0's loop measures (39\\.9|40\\.0) ohm at 24\\.00 V, so it drives at most 60[0-2] mA; the plan needs 700 mA \\(--imax 0\\.60[0-2]? scales the field down\\)$" "a 40 ohm loop cannot drive the plan: refused, with the --imax that fits"
is "$(awk -F '\t' '$3 == "set"' "$T/ohm40.log" | wc -l | tr -d ' ')" 0 "is sent no current"
start_sim ohm20 --loop-ohm 20
send-field --device "$T/ohm20.dev" "$T/short.afs"
ok $? "a 20 ohm loop (the firmware assumes 34) runs"
kill -TERM $sim; wait $sim
peak=$(awk -F '\t' '$3 == "set" { for (i = 9; i <= 13; i++) { v = $i < 0 ? -$i : $i; if (v > m) m = v } } END { print m }' "$T/ohm20.log")
want=$(send-field --dry-run "$T/short.afs" | send-field --decode | awk -F '\t' 'NR > 1 && $2 == "set" { for (i = 3; i <= 7; i++) { v = $i < 0 ? -$i : $i; if (v > m) m = v } } END { print m }')
near "$peak" "$want" 5 "its coils carry at most $peak mA for $want asked (uncalibrated: $((want * 34 / 20)))"
start_sim short --short-after 40
err=$(send-field --device "$T/short.dev" "$T/plan.afs" 2>&1); st=$?
sleep 0.1; kill -TERM $sim; wait $sim
is "$st:$(echo "$err" | head -n 1)" "1:send-field: $T/short.dev: the controller has tripped: over-current; its outputs are off until a new run arms it" "a coil that shorts mid-run trips the controller, and send-field says so"
is "$(grep -c tripped-over-current "$T/short.log")" 1 "the simulated shunt tripped it"

# The line is set whole: flow control, two stop bits and a parity a previous program
# left on the port are gone after the run, read back from the line.
start_sim line
$PY -c 'import sys, termios
f = open(sys.argv[1], "rb", buffering=0); fd = f.fileno(); t = termios.tcgetattr(fd)
t[0] |= termios.IXOFF | termios.IXON; t[2] |= termios.CRTSCTS | termios.CSTOPB | termios.PARENB
termios.tcsetattr(fd, termios.TCSANOW, t)' "$T/line.dev"
send-field --device "$T/line.dev" "$T/short.afs"
ok $? "a port left with CRTSCTS, CSTOPB, PARENB and IXON/IXOFF: the run goes through"
flags=$($PY -c 'import sys, termios
f = open(sys.argv[1], "rb", buffering=0); t = termios.tcgetattr(f.fileno())
print(" ".join(n for n in ("IXON", "IXOFF", "CRTSCTS", "CSTOPB", "PARENB") if (t[0] if n.startswith("IX") else t[2]) & getattr(termios, n)) or "none",
      "CS8" if t[2] & termios.CSIZE == termios.CS8 else "not-CS8", "CLOCAL" if t[2] & termios.CLOCAL else "", "HUPCL" if t[2] & termios.HUPCL else "")' "$T/line.dev")
kill -TERM $sim; wait $sim
is "$flags" "none CS8 CLOCAL HUPCL" "and the line holds 8N1, no flow control, CLOCAL and HUPCL"

# One controller, one host: a second run on a locked port is refused before a byte;
# and a controller not reset between runs takes the second run whole.
start_sim lock
send-field --device "$T/lock.dev" "$T/plan.afs" 2> /dev/null &
sf=$!
wait_for "$T/lock.log" 600
err=$(send-field --device "$T/lock.dev" "$T/short.afs" 2>&1); st=$?
kill -TERM $sf; wait $sf 2> /dev/null
is "$st:$err" "1:send-field: $T/lock.dev: in use by another run (locked): one controller takes one host" "a second run on a port in use is refused"
send-field --device "$T/lock.dev" "$T/short.afs" 2> "$T/again.err"; st=$?
kill -TERM $sim; wait $sim
is "$st:$(cat "$T/again.err")" "0:" "a third run on the same controller, not reset: no frame refused, nothing said"

# A terminal's stop (^Z, SIGTSTP): zeroed and confirmed first, then stopped; on SIGCONT
# the run ends, since a pass cannot resume in the middle.
start_sim tstp
dfl send-field --device "$T/tstp.dev" "$T/plan.afs" 2> "$T/tstp.err" &
sf=$!
wait_for "$T/tstp.log" 600
kill -TSTP $sf
for i in $(seq 40); do [ "$(ps -o stat= -p $sf | cut -c1)" = T ] && break; sleep 0.05; done
state=$(ps -o stat= -p $sf | cut -c1)
last=$(tail -n 2 "$T/tstp.log" | cut -f3 | tr '\n' ' ')
kill -CONT $sf; wait $sf; st=$?
kill -TERM $sim; wait $sim
is "$state:$last" "T:zero projector-off " "SIGTSTP: zero and projector-off confirmed, then the process stops"
is "$st:$(tail -n 1 "$T/tstp.err")" "1:send-field: $T/tstp.dev: continued after Stopped: a pass cannot resume in the middle; start the run again" "on SIGCONT it ends with exit 1"

# The held field is bounded by the coils' heat: on coils rated 100 mA continuous with
# a 10 s time constant, a hung projector is killed when the held currents would pass
# the rating, before --projector-timeout.
start_sim heat --cont-ma 100 --tau-s 10
err=$(send-field --device "$T/heat.dev" --projector "$T/hang.sh" "$T/proj.afs" 2>&1); st=$?
sleep 0.1; kill -TERM $sim; wait $sim
like "$st:$err" "^1:send-field: pass 1: the projector command $T/hang.sh did not finish within [0-9.]+ s, as long as the held field may heat the coils" "a hung projector on hot coils is killed at the heat bound"
is "$(grep -c tripped "$T/heat.log")" 0 "before the controller's own heat trip"

# The field's frequency against the command rate: 20 Hz at 100 commands a second.
field-plan --height "$T/bump.pgm" --levels 2 --freq 20 -o "$T/fast.afs"
err=$(send-field --dry-run "$T/fast.afs" 2>&1 > "$T/none.bin"); st=$?
is "$st:$err" "1:send-field: $T/fast.afs: frame 1: pass 1: a 20 Hz field sampled at --rate 100 Hz gets 5.0 commands a turn; at least 10 are needed (--rate 200 or more)" "--freq 20 against --rate 100"
send-field --dry-run --rate 200 "$T/fast.afs" > /dev/null; ok $? "--rate 200 takes it"

# The predicted appearance (a model fitted to reported figures): a flat print lit from
# higher up is nearer its specular direction, so brighter.
printf 'P2\n8 8\n255\n' > "$T/flat.pgm"; for i in $(seq 64); do echo 0; done >> "$T/flat.pgm"
field-plan --height "$T/flat.pgm" --levels 1 --predict "$T/pred.png" -o "$T/flat.afs"
is "$($PY "$TOP/tests/pngread.py" "$T/pred.png" | cut -d' ' -f1-2)" "52 40" "--predict: 3 elevations x 4 azimuths of 8 x 8"
lo=$($PY "$TOP/tests/pngread.py" "$T/pred.png" 8 8 | tail -1 | cut -d' ' -f1)
hi=$($PY "$TOP/tests/pngread.py" "$T/pred.png" 8 32 | tail -1 | cut -d' ' -f1)
awk -v a="$lo" -v b="$hi" 'BEGIN { exit !(b > a) }'
ok $? "a flat print is brighter lit from 70 degrees than from 30 ($hi > $lo)"

# Targets from a label image and a table: the narrowest lobe at a tilt is circular,
# a wider one spiral, a stretched one a line field along its tangent.
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n7\t0\t0\t16\t-\n3\t20\t90\t-\t-\n9\t0\t0\t-\t-\n5\t10\t0\t-\t45\n' > "$T/targets.tsv"
{ printf 'P2\n16 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 15); do printf '%d ' $((x < 4 ? 7 : x < 8 ? 3 : 5)); done; echo; done; } > "$T/labels.pgm"
field-plan --labels "$T/labels.pgm" --targets "$T/targets.tsv" --align 1 --cure 0.5 --final-cure 0.2 --masks "$T/lmask" -o "$T/lplan.afs"
ok $? "field-plan --labels --targets"
afs-dump -f 1 "$T/lplan.afs" > "$T/lplan.tsv"
is "$(awk 'NR > 1 { printf "%s ", $2 }' "$T/lplan.tsv")" "0 2 1 3 4 " "reset, spiral (16 degrees), circular, line, cure: the table's order, unused label 9 left out"
is "$(awk -F '\t' 'NR == 4 { printf "%.4f %.4f %.4f %s", $3, $4, $5, $6 }' "$T/lplan.tsv")" "0.0000 0.3420 0.9397 1" "the circular pass: tilt 20 towards +y at full intensity"
is "$(awk -F '\t' 'NR == 5 { printf "%.4f %.4f %.4f %.2f", $8, $9, $10, $7 }' "$T/lplan.tsv")" "0.7071 0.7071 0.0000 0.45" "the line pass: its tangent at 45 degrees in the print plane (the one measured), after a spiral of tau 0.45 (a line field after a circular one does nothing)"
sp=$(awk -F '\t' 'NR == 3 { print $7 }' "$T/lplan.tsv")
awk -v t="$sp" 'BEGIN { exit !(t > 0.25 && t < 0.4) }'
ok $? "a 16-degree lobe at tilt 0 takes a spiral with tau near its 0.3 transition ($sp)"
is "$($PY "$TOP/tests/pngread.py" "$T/lmask-01.png" --block-means | awk 'NR > 1 { printf "%.2f ", $3 }')" "0.50 0.00 " "the spiral pass cures the label-7 columns"
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n7\t0\t0\t16\t-\n' > "$T/t1.tsv"
err=$(field-plan --labels "$T/labels.pgm" --targets "$T/t1.tsv" -o "$T/none.afs" 2>&1); st=$?
is "$st:$err" "1:field-plan: $T/labels.pgm: pixel (4, 0): label 3 is not in $T/t1.tsv" "a label the table lacks"
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n7\t0\t0\t30\t-\n' > "$T/t2.tsv"
is "$(field-plan --labels "$T/labels.pgm" --targets "$T/t2.tsv" -o "$T/none.afs" 2>&1)" "field-plan: $T/t2.tsv: line 2: lobe width 30 degrees is out of reach at tilt 0 (9.50 to 17.50)" "a lobe width out of reach (the full 9 mT field: the thesis's narrowest lobe, 9.5 degrees)"
is "$(field-plan --imax 0.35 --labels "$T/labels.pgm" --targets "$T/t2.tsv" -o "$T/none.afs" 2>&1)" "field-plan: $T/t2.tsv: line 2: lobe width 30 degrees is out of reach at tilt 0 (11.25 to 19.25)" "half the current, half the millitesla: wider lobes (13 - 3.5 x 4.5 / 9)"
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n7\t75\t0\t-\t-\n' > "$T/t3.tsv"
is "$(field-plan --labels "$T/labels.pgm" --targets "$T/t3.tsv" -o "$T/none.afs" 2>&1)" "field-plan: $T/t3.tsv: line 2: tilt 75 degrees is outside [0, 60] (--max-tilt)" "a tilt out of reach"
is "$(ls "$T"/none.afs 2>/dev/null)" "" "and nothing written"

# A spread map: lobes widen (and the print darkens) where it rises.
printf 'P2\n32 8\n255\n' > "$T/flat32.pgm"; for i in $(seq 256); do echo 0; done >> "$T/flat32.pgm"
{ printf 'P2\n32 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 31); do printf '%d ' $((x * 255 / 31)); done; echo; done; } > "$T/spread.pgm"
field-plan --height "$T/flat32.pgm" --spread "$T/spread.pgm" --levels 4 --predict "$T/spred.png" -o "$T/splan.afs"
ok $? "field-plan --spread"
afs-dump -f 1 "$T/splan.afs" | awk 'NR > 2 && $2 != 4 { c[$2]++ } END { exit !(c[1] >= 1 && c[2] >= 1) }'
ok $? "narrow lobes from circular passes, wide ones from spiral passes"
lum=$(for x in 2 10 18 26; do $PY "$TOP/tests/pngread.py" "$T/spred.png" $((4 + 3 * 36 + x)) $((4 + 2 * 12 + 4)) | tail -1 | cut -d' ' -f1; done | tr '\n' ' ')
echo "$lum" | awk '{ exit !($1 > $2 && $2 > $3 && $3 > $4) }'
ok $? "predicted (70 degrees up): darker quarter by quarter ($lum)"

# A tangent map: two halves brushed across each other become two line passes.
{ printf 'P3\n16 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 15); do [ $x -lt 8 ] && printf '255 128 128 ' || printf '128 255 128 '; done; echo; done; } > "$T/tangent.ppm"
is "$(field-plan --height "$T/flat.pgm" --tangent "$T/tangent.ppm" -o "$T/none.afs" 2>&1)" "field-plan: $T/tangent.ppm: 16 x 8, the normals are 8 x 8" "a tangent map of another size"
printf 'P2\n16 8\n255\n' > "$T/flat16.pgm"; for i in $(seq 128); do echo 0; done >> "$T/flat16.pgm"
field-plan --height "$T/flat16.pgm" --tangent "$T/tangent.ppm" --levels 2 --masks "$T/tmask" -o "$T/tplan.afs"
is "$(afs-dump -f 1 "$T/tplan.afs" | awk -F '\t' 'NR > 2 && $2 == 3 { printf "%.0f %.0f\n", ($8 < 0 ? -$8 : $8), ($9 < 0 ? -$9 : $9) }' | sort | tr '\n' '|')" "0 1|1 0|" "two line passes, tangents along x and along y"
xp=$(afs-dump -f 1 "$T/tplan.afs" | awk -F '\t' 'NR > 2 && $2 == 3 { k++; if ($8 > 0.5 || $8 < -0.5) print k }')
is "$($PY "$TOP/tests/pngread.py" "$T/tmask-0$xp.png" --block-means | awk 'NR > 1 { printf "%.0f ", $3 }')" "1 0 " "the x-tangent pass cures the left half"

# Dithering between masks follows a tilt ramp that two passes cannot: the 8 x 8 block
# means of the normals printed stay near the wanted ones between the two passes'.
{ printf 'P3\n64 16\n255\n'; for y in $(seq 16); do awk 'BEGIN { for (x = 0; x < 64; x++) { nx = -0.3 + 0.6 * (x + 0.5) / 64
	printf "%d 128 %d ", (nx + 1) / 2 * 255 + 0.5, (sqrt(1 - nx * nx) + 1) / 2 * 255 + 0.5 } print "" }'; done; } > "$T/ramp.ppm"
for d in hard dither; do
	opt=; [ $d = dither ] && opt=--dither
	field-plan --normals "$T/ramp.ppm" --levels 2 $opt --masks "$T/$d" -o "$T/$d.afs"
	afs-dump -f 1 "$T/$d.afs" | awk -F '\t' 'NR == 3 || NR == 4 { print $3 }' > "$T/$d.nx"
	$PY "$TOP/tests/pngread.py" "$T/$d-01.png" --block-means | awk 'NR > 1 { print $3 }' > "$T/$d.f1"
	err=$(awk -v nxf="$T/$d.nx" 'BEGIN { getline a < nxf; getline b < nxf }
		{ bx = (NR - 1) % 8; want = -0.3 + 0.6 * (bx * 8 + 4) / 64; got = $1 * a + (1 - $1) * b
		  if ((want - a) * (want - b) < 0) { e += (got > want ? got - want : want - got); m++ } }
		END { printf "%.4f", e / m }' "$T/$d.f1")
	eval "err_$d=$err"
done
awk -v a="$err_dither" -v b="$err_hard" 'BEGIN { exit !(a < b / 3) }'
ok $? "--dither: block-mean normal error $err_dither, against $err_hard without"

# Physical scale: mask pixels of 31.25 um plan at the printable 250 um, one pass per
# 8 x 8 cell; detail finer than that is warned about; heights can be micrometres.
field-plan --normals "$T/ramp.ppm" --levels 2 --dither --pitch 31.25 --masks "$T/cm" -o "$T/cm.afs" 2> "$T/cm.err"
ok $? "field-plan --pitch 31.25 (cells of 8 pixels)"
is "$($PY "$TOP/tests/pngread.py" "$T/cm-01.png" --block-means | awk 'NR > 1 && $3 != 0 && $3 != 1' | wc -l | tr -d ' ')" 0 "every 250 um cell is cured by one pass: its mask is all 0 or all 1"
is "$(grep -c 'detail below' "$T/cm.err")" 0 "a smooth ramp has no detail below the pitch"
is "$(afs-dump -f 1 "$T/cm.afs" > /dev/null; afs-info "$T/cm.afs" | grep -E 'meta (width_mm|height_mm|pitch_um)' | tr -d ' ' | tr '\n' ' ')" "metawidth_mm=2 metaheight_mm=0.5 metapitch_um=31.25 " "the plan says its size and pitch"
{ printf 'P3\n64 16\n255\n'; for y in $(seq 16); do awk 'BEGIN { for (x = 0; x < 64; x++) { nx = (int(x / 2) % 2 ? 0.26 : -0.26)
	printf "%d 128 %d ", (nx + 1) / 2 * 255 + 0.5, (sqrt(1 - nx * nx) + 1) / 2 * 255 + 0.5 } print "" }'; done; } > "$T/stripes.ppm"
field-plan --normals "$T/stripes.ppm" --levels 2 --pitch 31.25 -o "$T/st.afs" 2> "$T/st.err"
like "$(grep detail "$T/st.err")" "^field-plan: $T/stripes.ppm: 16 of 16 cells of 250 um hold detail below the printable pitch \\(normals 1[45]\\.[0-9] degrees apart" "stripes 62.5 um wide: every cell warns"
{ printf 'P2\n32 8\n255\n'; for y in $(seq 8); do for x in $(seq 0 31); do [ "$x" -ge 16 ] && [ "$x" -lt 18 ] && printf '1 ' || printf '0 '; done; echo; done; } > "$T/thin.pgm"
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n0\t0\t0\t-\t-\n1\t10\t0\t-\t-\n' > "$T/thin.tsv"
field-plan --labels "$T/thin.pgm" --targets "$T/thin.tsv" --pitch 31.25 -o "$T/thin.afs" 2> "$T/thin.err"
like "$(grep narrower "$T/thin.err")" "^field-plan: $T/thin.pgm: 16 pixels lie in regions narrower than the printable 250 um \\(the first at pixel \\(16, 0\\)\\)" "a label stripe 2 pixels (62.5 um) wide"
field-plan --height "$T/bump.pgm" --levels 3 --bump-um 1000 -o "$T/um.afs" 2> /dev/null
field-plan --height "$T/bump.pgm" --levels 3 --bump 4 -o "$T/px.afs" 2> /dev/null
is "$(afs-dump -f 1 "$T/um.afs" | md5sum)" "$(afs-dump -f 1 "$T/px.afs" | md5sum)" "--bump-um 1000 at 250 um a pixel is --bump 4 (pixels)"
field-plan --height "$T/bump.pgm" --levels 3 --bump-um 1000 --pitch 125 -o "$T/um2.afs" 2> /dev/null
field-plan --height "$T/bump.pgm" --levels 3 --bump 8 --pitch 125 -o "$T/px2.afs" 2> /dev/null
is "$(afs-dump -f 1 "$T/um2.afs" | md5sum)" "$(afs-dump -f 1 "$T/px2.afs" | md5sum)" "and at 125 um a pixel it is --bump 8"
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n0\t40\t0\t-\t-\n1\t0\t0\t-\t-\n' > "$T/steep.tsv"
like "$(field-plan --labels "$T/thin.pgm" --targets "$T/steep.tsv" -o "$T/steep.afs" 2>&1)" "field-plan: a target tilts 40.0 degrees: the lobe model is fitted up to 30 \\(thesis 3.7.1\\)" "a tilt beyond the fitted 30 degrees is a warning"
like "$(field-plan --normals "$T/ramp.ppm" --levels 2 -o "$T/big.afs" 2>&1)" "field-plan: the print is 16.00 x 4.00 mm \\(250 um a pixel\\); the calibration covers 8 x 8 mm" "a print larger than the calibrated square is a warning"

# The documented pipeline.
sh "$TOP/pipelines/magnetic.sh" "$T/pipe" > "$T/pipe.log" 2>&1
ok $? "pipelines/magnetic.sh runs"
like "$(cat "$T/pipe.log")" "magnetic: 16 passes, [0-9]+ s of printing" "a reset, 14 passes and the final cure"
like "$(cat "$T/pipe.log")" "magnetic: schedules: [1-9][0-9]* circular, 1 spiral, [1-9][0-9]* line" "circular (the bumps), spiral (the dark background), line (the ring)"
is "$(ls "$T/pipe" | grep -c '^mask-')" 14 "14 masks"
[ -s "$T/pipe/predicted.png" ] && [ -s "$T/pipe/label-predicted.png" ]; ok $? "and the predicted looks"
done_testing
