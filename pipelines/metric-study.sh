#!/bin/sh
# metric-study.sh [OUTDIR]: thesis 2.5's question, asked of renderings instead of
# people. The 100 MERL fits are mapped onto an ink set under each metric project
# takes (thesis, point, rgb, l2, cosine); every print and its target are rendered
# under the natural environments of make data (lat-long maps, full integration, not
# the metric); per metric, the mean rendered error; and, as the nearest objective
# stand-in for the thesis's user study (Table 2.1), the share of materials whose
# 1/f print renders nearer its target than the point or cosine print, counting only
# materials whose two prints differ visibly (at least 1 Delta E on average there, the
# study's 1 JND). INKS names the ink tables (default the 22 inks, the 12 and its
# restricted sets: no metallic, no foil, diffuse, scaled to 90%, and scaled to 90%
# with 25% of the set's diffuse white mixed into every target, as thesis Figure
# 2.11 moves its image further out of gamut: a name ending +white25); MAPS the maps.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=${APPFAB_BIN:-$top/bin}:$PATH
out=${1:-$top/build/metric-study}
envdir=${ENVDIR:-$top/data/env}
[ -d "$envdir" ] || { echo "metric-study: run 'make data' first (no $envdir)" >&2; exit 1; }
maps=${MAPS:-"city courtyard forest interior night studio sunrise sunset"}
inks=${INKS:-"inks-22 inks-12 inks-12-no-metallic inks-12-no-foil inks-12-diffuse inks-12-scaled90 inks-12-scaled90+white25"}
metrics="thesis point rgb l2 cosine"
mkdir -p "$out"
rho-sample -q --model abc --table "$top/examples/merl/merl-abc.tsv" -o "$out/merl.afs"
# the print's curves: the inks mixed by the projection's weights
mix() {  # mix INKS.afs PROJECTION.afs OUT.afs
	{ afs-dump "$1"; echo "--"; afs-dump "$2"; } | awk -F '\t' '
		/^--$/ { part = 2; next }
		part != 2 && NR > 1 { c[$1, $2, 0] = $3; c[$1, $2, 1] = $4; c[$1, $2, 2] = $5; if ($1 + 1 > K) K = $1 + 1; if ($2 + 1 > H) H = $2 + 1; next }
		part == 2 && /^row/ { next }
		part == 2 { n++; for (k = 0; k < K; k++) x[$1, k] = $(k + 2) }
		END {
			printf "material\ttheta_h\tR\tG\tB\n"
			for (m = 0; m < n; m++) for (h = 0; h < H; h++) {
				printf "%d\t%d", m, h
				for (ch = 0; ch < 3; ch++) { v = 0; for (k = 0; k < K; k++) v += x[m, k] * c[k, h, ch]; printf "\t%.17g", v }
				printf "\n" } }' |
		afs-pack -k rho -a "material:$(afs-info "$2" | sed -n "s/.*table f64 row=\([0-9]*\).*/\1/p")" -a "theta_h:90:midpoint:0:1.5707963267948966" -a channel -o "$3"
}
diag() { afs-dump "$1" | awk 'NR > 1 { print $(NR) }'; }  # the distance of each curve to its own partner
# the targets of ink set IK: the MERL fits, or with +white25 each mixed 3:1 with
# the matte white (pipelines/white-mix.sh)
. "$top/pipelines/white-mix.sh"
targets() {
	case $1 in *+white25) [ -f "$out/merl-white25.afs" ] || white_mix "$out/merl.afs" "$out/merl-white25.afs" ;; esac
}
tgt() { case $1 in *+white25) echo "$out/merl-white25.afs" ;; *) echo "$out/merl.afs" ;; esac; }
{
	printf 'inks\tmetric\tenvironment\tmean_rendered_delta_e\n'
	for ik in $inks; do
		rho-sample -q --kind inks --table "$top/examples/inks/${ik%+white25}.tsv" -o "$out/$ik.afs"
		targets "$ik"
		for m in $metrics; do
			project -q --inks "$out/$ik.afs" --metric $m -o "$out/$ik-$m-x.afs" "$(tgt "$ik")"
			mix "$out/$ik.afs" "$out/$ik-$m-x.afs" "$out/$ik-$m.afs"
			for e in $maps; do
				metric -q --map "$envdir/$e.exr" "$out/$ik-$m.afs" "$(tgt "$ik")" -o "$out/d.afs"
				diag "$out/d.afs" > "$out/$ik-$m-$e.err"
				printf '%s\t%s\t%s\t%s\n' "$ik" "$m" "$e" "$(awk '{ s += $1 } END { printf "%.3f", s / NR }' "$out/$ik-$m-$e.err")"
			done
		done
	done
} > "$out/errors.tsv"
# the stand-in for the user study: the 1/f print against the point and the cosine
# print, per environment, over the materials whose two prints differ visibly there
{
	printf 'inks\tversus\tenvironment\tmaterials_differing\tshare_1f_nearer\n'
	for ik in $inks; do
		for m in point cosine; do
			for e in $maps; do
				metric -q --map "$envdir/$e.exr" "$out/$ik-thesis.afs" "$out/$ik-$m.afs" -o "$out/d.afs"
				diag "$out/d.afs" | paste - "$out/$ik-thesis-$e.err" "$out/$ik-$m-$e.err" |
					awk -F '\t' -v ik="$ik" -v m="$m" -v e="$e" '$1 >= 1 { n++; w += $2 < $3 }
						END { printf "%s\t%s\t%s\t%d\t%.3f\n", ik, m, e, n, n ? w / n : 0 }'
			done
		done
	done
} > "$out/shares.tsv"
# which metric gives the best print, material by material and map by map (ties
# to the first in the list)
for ik in $inks; do
	for e in $maps; do
		paste "$out/$ik-thesis-$e.err" "$out/$ik-point-$e.err" "$out/$ik-rgb-$e.err" "$out/$ik-l2-$e.err" "$out/$ik-cosine-$e.err" |
			awk -F '\t' -v ik="$ik" '{ b = 1; for (i = 2; i <= NF; i++) if ($i < $b) b = i; print ik "\t" b }'
	done
done | awk -F '\t' 'BEGIN { split("thesis point rgb l2 cosine", name, " ") }
	{ n[$1]++; c[$1 "\t" name[$2]]++ } END { for (k in c) { split(k, a, "\t"); printf "%s\t%.3f\n", k, c[k] / n[a[1]] } }' |
	sort > "$out/best.tsv"
rm -f "$out/d.afs" "$out"/*.err
# the tables: mean rendered error per metric and ink set (over the environments),
# how often each metric gives the best print, and the shares beside Table 2.1
awk -F '\t' 'FNR == NR { best[$1 "\t" $2] = $3; next }
	FNR > 1 { s[$1 "\t" $2] += $4; n[$1 "\t" $2]++ }
	END { for (k in s) printf "%s\t%.3f\t%.3f\n", k, s[k] / n[k], best[k] + 0 }' "$out/best.tsv" "$out/errors.tsv" |
	sort | sed '1i inks\tmetric\tmean_rendered_delta_e_over_maps\tshare_of_best_prints' > "$out/summary.tsv"
cat "$out/summary.tsv"
awk -F '\t' 'NR > 1 { k = $1 "\t" $2; n[k] += $4; w[k] += $4 * $5 }
	END { for (k in n) printf "%s\t%d\t%.3f\n", k, n[k], n[k] ? w[k] / n[k] : 0 }' "$out/shares.tsv" | sort |
	awk -F '\t' 'BEGIN { print "inks\t1f_versus\tmaterial_maps_differing\tshare_1f_nearer\tthesis_table_2.1_users_preferring_1f" }
		{ print $0 "\t" ($2 == "point" ? "73% (Uffizi, beach), 41% (Grace)" : "74% (Uffizi, beach), 67% (Grace)") }' > "$out/table-2.1.tsv"
cat "$out/table-2.1.tsv"
# the picture (after thesis Figures 2.4 to 2.6): a few materials, each target
# beside its print under every metric, rendered under the first map onto the first
# ink set
pick=${PICK:-"gold-metallic-paint blue-metallic-paint specular-red-phenolic pearl-paint"}
ik=${inks%% *} e=${maps%% *} j=0 labels=
printf 'material\ttheta_h\tR\tG\tB\n' > "$out/picked.tsv"
for name in $pick; do
	i=$(awk -F '\t' -v n="$name" 'NR > 1 && $1 == n { print NR - 2 }' "$top/examples/merl/merl-abc.tsv")
	[ -n "$i" ] || { echo "metric-study: no MERL material $name" >&2; exit 1; }
	for src in merl $ik-thesis $ik-point $ik-rgb $ik-l2 $ik-cosine; do
		f=$out/$src.afs
		[ "$src" = merl ] && tag=target || tag=${src#"$ik"-}
		afs-dump "$f" | awk -F '\t' -v i="$i" -v j="$j" 'NR > 1 && $1 == i { $1 = j; print }' OFS='\t' >> "$out/picked.tsv"
		[ "$tag" = target ] && tag=$(echo "$name" | cut -c1-16); labels="$labels${labels:+,}$tag"
		j=$((j + 1))
	done
done
afs-pack -k rho -a "material:$j" -a "theta_h:90:midpoint:0:1.5707963267948966" -a channel -l "material=$labels" \
	-o "$out/picked.afs" "$out/picked.tsv"
render -q --map "$envdir/$e.exr" --columns 6 -o "$out/prints-by-metric.png" "$out/picked.afs"
echo "metric-study: $out/errors.tsv, $out/shares.tsv, $out/summary.tsv, $out/table-2.1.tsv; picture $out/prints-by-metric.png" >&2
