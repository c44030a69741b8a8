#!/bin/sh
# env-study.sh [OUTDIR]: thesis 2.4.1 again. For three sets of materials, the pairwise
# distance matrices under eight natural environments (blender-data's lat-long maps,
# rendered by full integration) and under the synthetic 1/f and point environments;
# then how well each pair of environments agrees (Pearson and Spearman over all
# pairs of materials), as a table and as scatter plots.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
out=${1:-$top/build/study}
envdir=$top/data/env
mkdir -p "$out"
[ -d "$envdir" ] || { echo "env-study: run 'make data' first (no $envdir)" >&2; exit 1; }
maps=${MAPS:-"city courtyard forest interior night studio sunrise sunset"}

# The sets: the 100 fitted MERL materials; a grey Ward set with kd + ks <= 1 and
# roughness up to 0.25 (as thesis 2.4.1); the synthetic inks once issue 4 adds them.
rho-sample -q --model abc --table "$top/examples/merl/merl-abc.tsv" -o "$out/merl.afs"
awk 'BEGIN { OFS = "\t"; print "name", "kd", "ks", "alpha"
	split("0.02 0.05 0.1 0.25", a, " ")
	for (i = 0; i <= 4; i++) for (j = 0; j <= 4 - i; j++) for (k = 1; k <= 4; k++) {
		kd = i * 0.25; ks = j * 0.25; if (ks == 0) continue
		print "ward-" kd "-" ks "-" a[k], kd, ks, a[k] } }' > "$out/ward.tsv"
rho-sample -q --model ward --table "$out/ward.tsv" -o "$out/ward.afs"
# the Ward set split by lobe width (sharp: alpha 0.02 and 0.05; broad: 0.1 and
# 0.25): on the whole set point correlates better with the maps than 1/f, the
# reverse of MERL's; within each half it does not
for half in sharp broad; do
	awk -F '\t' -v h=$half 'NR == 1 || (h == "sharp" ? $4 <= 0.05 : $4 >= 0.1)' "$out/ward.tsv" > "$out/ward-$half.tsv"
	rho-sample -q --model ward --table "$out/ward-$half.tsv" -o "$out/ward-$half.afs"
done
sets="merl ward ward-sharp ward-broad"
[ -f "$top/examples/inks/inks-12.tsv" ] && {
	rho-sample -q --table "$top/examples/inks/inks-12.tsv" -o "$out/inks.afs"; sets="$sets inks"; }

for s in $sets; do
	metric -q "$out/$s.afs" -o "$out/$s-1f.afs"
	metric -q --metric point "$out/$s.afs" -o "$out/$s-point.afs"
	for m in $maps; do
		metric -q --map "$envdir/$m.exr" "$out/$s.afs" -o "$out/$s-$m.afs"
	done
done

# Correlations: every synthetic environment against every map, and the maps among
# themselves, for reference.
{
	printf 'set\tenv_a\tenv_b\tpearson\tspearman\n'
	for s in $sets; do
		for a in 1f point $maps; do
			for b in $maps; do
				[ "$a" = "$b" ] && continue
				case " $maps " in *" $a "*) [ "$a" \> "$b" ] && continue ;; esac
				metric --correlate "$out/$s-$a.afs" "$out/$s-$b.afs" |
					awk -v s="$s" -v a="$a" -v b="$b" '{ v[$1] = $2 } END { print s "\t" a "\t" b "\t" v["pearson"] "\t" v["spearman"] }'
			done
		done
	done
} > "$out/correlations.tsv"

# The summary: mean agreement with the natural maps.
awk -F '\t' 'NR > 1 { k = $1 "\t" ($2 == "1f" || $2 == "point" ? $2 : "maps"); p[k] += $4; r[k] += $5; n[k]++ }
	END { for (k in n) printf "%s\t%.3f\t%.3f\n", k, p[k] / n[k], r[k] / n[k] }' "$out/correlations.tsv" |
	sort | sed '1i set\tenvironment\tmean_pearson_vs_maps\tmean_spearman_vs_maps' > "$out/summary.tsv"
cat "$out/summary.tsv"
# The Ward set's pairs split by lobe width: pairs of a sharp lobe (alpha 0.02, 0.05)
# and a broad one (0.1, 0.25) against pairs of one width, Pearson of each synthetic
# environment against each map over those pairs only (where the Ward set's
# reversal comes from)
{
	printf 'map\tenv\tcross_pairs\tpearson_cross\tsame_pairs\tpearson_same\n'
	for m in $maps; do
		for a in 1f point; do
			afs-dump "$out/ward-$a.afs" > "$out/wa.tsv"
			afs-dump "$out/ward-$m.afs" > "$out/wm.tsv"
			awk -F '\t' -v m="$m" -v a="$a" 'FILENAME == ARGV[1] { if (FNR > 1) sharp[FNR - 2] = $4 <= 0.05; next }
				FILENAME == ARGV[2] { if (FNR > 1) for (j = 2; j <= NF; j++) A[FNR - 2, j - 2] = $j; next }
				FNR > 1 { i = FNR - 2
					for (j = 2; j <= NF; j++) { k = j - 2; if (k <= i) continue
						t = sharp[i] != sharp[k] ? "cross" : "same"; x = A[i, k]; y = $j
						n[t]++; sx[t] += x; sy[t] += y; sxx[t] += x * x; syy[t] += y * y; sxy[t] += x * y } }
				END { printf "%s\t%s", m, a
					for (q = 1; q <= 2; q++) { t = q == 1 ? "cross" : "same"
						printf "\t%d\t%.3f", n[t], (n[t] * sxy[t] - sx[t] * sy[t]) / sqrt((n[t] * sxx[t] - sx[t] ^ 2) * (n[t] * syy[t] - sy[t] ^ 2)) }
					printf "\n" }' "$out/ward.tsv" "$out/wa.tsv" "$out/wm.tsv"
		done
	done
	rm -f "$out/wa.tsv" "$out/wm.tsv"
} > "$out/ward-pairs.tsv"
awk -F '\t' 'NR > 1 { c[$2] += $4; s[$2] += $6; n[$2]++ }
	END { for (a in n) printf "env-study: Ward pairs of unequal lobe width, %s against the maps: %.3f (pairs of one width %.3f)\n", a, c[a] / n[a], s[a] / n[a] }' \
	"$out/ward-pairs.tsv" | sort

# Scatter plots: for each set, 1/f (top row) and point (bottom row) against each map.
if command -v gnuplot > /dev/null; then
	for s in $sets; do
		for a in 1f point; do
			for m in $maps; do
				afs-dump "$out/$s-$a.afs" | awk 'NR > 1 { for (j = NR; j <= NF; j++) print $j }' > "$out/$s-$a.col"
				afs-dump "$out/$s-$m.afs" | awk 'NR > 1 { for (j = NR; j <= NF; j++) print $j }' > "$out/$s-$m.col"
				paste "$out/$s-$m.col" "$out/$s-$a.col" > "$out/$s-$a-$m.xy"
			done
		done
		{
			echo "set terminal pngcairo size 1600,440 font ',8'"
			echo "set output '$out/scatter-$s.png'"
			echo "set multiplot layout 2,8 title '$s: distances under each map (x) against 1/f (top) and point (bottom), Delta E'"
			echo "unset key; set tics scale 0.5"
			for a in 1f point; do
				for m in $maps; do
					echo "set title '$a vs $m'"
					echo "plot '$out/$s-$a-$m.xy' using 1:2 with points pt 7 ps 0.2 lc rgb '#1f5fa0', x with lines lc rgb '#999999'"
				done
			done
			echo "unset multiplot"
		} | gnuplot
		rm -f "$out"/*.col "$out"/*.xy
	done
	echo "env-study: scatter plots in $out/scatter-*.png" >&2
fi

# The spherical-harmonic spectra of the maps (thesis 2.4.1: exponents 1.5 to 4).
{
	printf 'map\texponent\n'
	for m in $maps; do
		printf '%s\t%s\n' "$m" "$(env-precompute --spectrum "$envdir/$m.exr" --lmax 48 | awk '/^# exponent/ { print $3 }')"
	done
} > "$out/spectra.tsv"
cat "$out/spectra.tsv"
