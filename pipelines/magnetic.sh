#!/bin/sh
# magnetic.sh [OUTDIR]: the magnetic-flake print job. A bump map of a logo (a raised
# disc with a ring, drawn here) becomes a plan of circular-field passes with their UV
# masks and the firmware's current polynomials, and a dry run of send-field shows the
# commands the controller would get.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
out=${1:-$top/build/magnetic}
mkdir -p "$out"
awk 'BEGIN { n = 128; print "P2\n" n " " n "\n255"
	for (y = 0; y < n; y++) { s = ""
		for (x = 0; x < n; x++) { r = sqrt((x - 64) ^ 2 + (y - 64) ^ 2)
			h = r < 30 ? 255 - r * r / 4 : (r > 40 && r < 52 ? 128 + 127 * sin((r - 40) * 3.14159 / 12) : 0)
			s = s int(h < 0 ? 0 : h) " " }
		print s } }' > "$out/logo.pgm"
field-plan --report > "$out/report.tsv"
field-plan --height "$out/logo.pgm" --bump 8 --levels 6 --masks "$out/mask" --header "$out/field.h" \
	--predict "$out/predicted.png" -o "$out/plan.afs"
send-field --dry-run "$out/plan.afs" > "$out/commands.bin"
send-field --decode < "$out/commands.bin" > "$out/commands.tsv"
awk -F '\t' '$1 ~ /angle_error/ { printf "magnetic: %s %s\n", $1, $2 }' "$out/report.tsv"
afs-dump -f 1 "$out/plan.afs" | awk -F '\t' 'NR > 1 { t += $12 + $13; n++ } END { printf "magnetic: %d passes, %.0f s of printing\n", n, t }'
awk -F '\t' 'NR > 1 { c[$2]++ } END { printf "magnetic: %d current commands, %d projector switches, ending with %s\n", c["set"], c["projector-on"] + c["projector-off"], "zero" in c ? "zero current" : "?" }' "$out/commands.tsv"
echo "magnetic: masks $out/mask-*.png, firmware header $out/field.h, predicted look $out/predicted.png"
