#!/bin/sh
# magnetic.sh [OUTDIR]: the magnetic-flake print job. A logo drawn here (a raised disc
# with a ring) is three target maps: a bump map, a spread map that makes the
# background dark (wide spiral-field lobes, as the thesis's logo print) and a tangent
# map that brushes the ring along its circumference (line fields). They become a plan
# of passes with their UV masks (dithered between passes) and the firmware's current
# matrix, and a dry run of send-field shows the commands the controller would
# get. A second plan comes from a label image and a target table.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
out=${1:-$top/build/magnetic}
mkdir -p "$out"
awk 'BEGIN { n = 128; print "P2\n" n " " n "\n255"
	for (y = 0; y < n; y++) { s = ""
		for (x = 0; x < n; x++) { r = sqrt((x - 64) ^ 2 + (y - 64) ^ 2)
			h = r < 30 ? 200 * (1 - (r / 30) ^ 2) : (r > 40 && r < 52 ? 127 * sin((r - 40) * 3.14159 / 12) : 0)
			s = s int(h < 0 ? 0 : h) " " }
		print s } }' > "$out/logo.pgm"
awk 'BEGIN { n = 128; print "P2\n" n " " n "\n255"
	for (y = 0; y < n; y++) { s = ""
		for (x = 0; x < n; x++) s = s ((x - 64) ^ 2 + (y - 64) ^ 2 > 56 ^ 2 ? 255 : 0) " "
		print s } }' > "$out/spread.pgm"
awk 'BEGIN { n = 128; print "P3\n" n " " n "\n255"
	for (y = 0; y < n; y++) { s = ""
		for (x = 0; x < n; x++) { r = sqrt((x - 64) ^ 2 + (y - 64) ^ 2)
			if (r > 40 && r < 52) s = s int(127.5 - 127 * (y - 64) / r) " " int(127.5 + 127 * (x - 64) / r) " 128 "
			else s = s "128 128 128 " }
		print s } }' > "$out/tangent.ppm"
field-plan --report "$out/report.tsv"
field-plan --height "$out/logo.pgm" --pitch 50 --bump-um 300 --spread "$out/spread.pgm" --tangent "$out/tangent.ppm" \
	--levels 14 --dither --masks "$out/mask" --header "$out/field.h" --predict "$out/predicted.png" -o "$out/plan.afs"
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n0\t0\t0\t16\t-\n1\t15\t0\t-\t-\n2\t15\t180\t-\t-\n3\t0\t0\t-\t45\n' > "$out/targets.tsv"
awk 'BEGIN { n = 96; print "P2\n" n " " n "\n255"
	for (y = 0; y < n; y++) { s = ""
		for (x = 0; x < n; x++) s = s (y < 16 || y >= 80 ? 0 : x < 32 ? 1 : x < 64 ? 2 : 3) " "
		print s } }' > "$out/labels.pgm"
field-plan --labels "$out/labels.pgm" --targets "$out/targets.tsv" --pitch 50 --masks "$out/label-mask" \
	--predict "$out/label-predicted.png" -o "$out/label-plan.afs"
send-field --dry-run "$out/plan.afs" > "$out/commands.bin"
send-field --decode < "$out/commands.bin" > "$out/commands.tsv"
awk -F '\t' '$1 ~ /^(full_field|pair_field|out_of_sample_angle|out_of_sample_normal_error_max|protocol_)/ { printf "magnetic: %s %s\n", $1, $2 }' "$out/report.tsv"
afs-dump -f 1 "$out/plan.afs" | awk -F '\t' 'NR > 1 { t += $12 + $13; n++ } END { printf "magnetic: %d passes, %.0f s of printing\n", n, t }'
awk -F '\t' 'NR > 1 { c[$2]++ } END { printf "magnetic: %d current commands, %d projector switches, ending with %s\n", c["set"], c["projector-on"] + c["projector-off"], "zero" in c ? "zero current" : "?" }' "$out/commands.tsv"
afs-dump -f 1 "$out/plan.afs" | awk -F '\t' 'NR > 1 { c[$2]++ } END { printf "magnetic: schedules: %d circular, %d spiral, %d line\n", c[1], c[2], c[3] }'
echo "magnetic: masks $out/mask-*.png, firmware header $out/field.h, predicted look $out/predicted.png"
echo "magnetic: from labels: $out/label-plan.afs, masks $out/label-mask-*.png, predicted look $out/label-predicted.png"
