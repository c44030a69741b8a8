#!/bin/sh
# The documented pipelines run as documented: formats/stream.md's example, and the
# environment study on two of the natural maps (when 'make data' has fetched them).
. "$(dirname "$0")/lib.sh"
cd "$TOP" || exit 1
ex=$(sed -n '/^## A pipeline/,/^## /p' formats/stream.md | sed -n 's/^    //p')
out=$(sh -c "$ex" 2>&1)
like "$out" "frame 1: rho f32 material=2 x theta_h=3" "the pipeline of formats/stream.md runs and prints what it says"
if [ -f data/env/city.exr ] && [ -f data/env/night.exr ]; then
	MAPS="city night" sh pipelines/env-study.sh "$T/study" > "$T/log" 2>&1
	ok $? "pipelines/env-study.sh runs"
	for s in merl ward; do
		for e in 1f point maps; do
			v=$(awk -F '\t' -v s=$s -v e=$e '$1 == s && $2 == e { print $3 }' "$T/study/summary.tsv")
			like "$v" "^0\\.[0-9]{3}$" "$s: a mean correlation for $e ($v)"
		done
		[ -s "$T/study/scatter-$s.png" ]; ok $? "$s: scatter plots drawn"
	done
	# what the study shows, for the record: 1/f follows the outdoor map, point the lamp-lit one
	c=$(awk -F '\t' '$1 == "merl" && $2 == "1f" && $3 == "city" { print $4 }' "$T/study/correlations.tsv")
	p=$(awk -F '\t' '$1 == "merl" && $2 == "point" && $3 == "city" { print $4 }' "$T/study/correlations.tsv")
	awk -v c="$c" -v p="$p" 'BEGIN { exit !(c > p) }'
	ok $? "MERL under city: 1/f correlates better than point ($c > $p)"
	is "$(wc -l < "$T/study/spectra.tsv" | tr -d ' ')" 3 "a spectrum exponent per map"
	# the Ward set's reversal, located: under the lamp-lit map the point light follows
	# the pairs of unequal lobe width far better than 1/f does (README figures, night)
	wp() { awk -F '\t' -v e="$1" '$1 == "night" && $2 == e { print $3 ":" $4 }' "$T/study/ward-pairs.tsv"; }
	is "$(wp 1f) $(wp point)" "400:0.635 400:0.987" "README: Ward under night, the 400 pairs of unequal lobe width: 1/f 0.635, point 0.987"
	# the per-map figures the README reports for these two maps (to its two digits)
	corr() { awk -F '\t' -v s="$1" -v e="$2" -v m="$3" '$1 == s && $2 == e && $3 == m { print $4 }' "$T/study/correlations.tsv"; }
	near "$(corr merl 1f city)" 0.99 0.005 "README: MERL, 1/f against city 0.99 ($(corr merl 1f city))"
	near "$(corr merl point city)" 0.785 0.0701 "README: MERL, point against the outdoor maps 0.72 to 0.85 (city $(corr merl point city))"
	near "$(corr merl point night)" 0.975 0.0101 "README: MERL, point against the lamp-lit maps 0.97 to 0.98 (night $(corr merl point night))"
	near "$(corr merl 1f night)" 0.835 0.0301 "README: MERL, 1/f against the lamp-lit maps 0.81 to 0.86 (night $(corr merl 1f night))"
	# the metrics inside gamut mapping, on one map and the 22 inks: a mean rendered
	# error and a share of the best prints per metric (the shares sum to 1), the
	# stand-in for Table 2.1, the picture, and the figures the README quotes
	INKS=inks-22 MAPS=city sh pipelines/metric-study.sh "$T/ms" > "$T/mlog" 2>&1
	ok $? "pipelines/metric-study.sh runs"
	is "$(awk -F '\t' 'NR > 1 { n++; s += $4 } END { printf "%d %.2f", n, s }' "$T/ms/summary.tsv")" "5 1.00" \
		"five metrics, each with its share of the best prints"
	row() { awk -F '\t' -v m="$1" -v c="$2" '$2 == m { print $c }' "$T/ms/$3"; }
	is "$(row thesis 3 summary.tsv) $(row point 3 summary.tsv) $(row cosine 3 summary.tsv)" "6.659 7.640 10.341" \
		"README: under city the 1/f print renders 6.659 Delta E from its target on average, point's 7.640, cosine's 10.341"
	is "$(row point 3 table-2.1.tsv):$(row point 4 table-2.1.tsv) $(row cosine 3 table-2.1.tsv):$(row cosine 4 table-2.1.tsv)" "70:0.929 73:0.973" \
		"README: of the materials whose prints differ visibly, the 1/f print is nearer than point's on 0.929 (of 70), than cosine's on 0.973 (of 73)"
	[ -s "$T/ms/prints-by-metric.png" ]; ok $? "and the picture of prints by metric"
	# thesis Figure 2.11's 25% diffuse white, mixed into every target (the study's
	# +white25 sets, pipelines/white-mix.sh), on the study's own MERL curves
	( . "$TOP/pipelines/white-mix.sh"; white_mix "$T/ms/merl.afs" "$T/mw.afs" )
	ok $? "white_mix runs on the MERL curves"
	rho-sample -q --model lambert --kd 0.8,0.8,0.78 -o "$T/white.afs"
	afs-dump "$T/white.afs" > "$T/w.tsv"
	mixed=$(afs-dump "$T/mw.afs" | awk -F '\t' 'NR == 3 { print $3 }')
	want=$(afs-dump "$T/ms/merl.afs" | awk -F '\t' 'NR == 3 { print $3 }')
	w=$(awk -F '\t' 'NR == 3 { print $3 }' "$T/w.tsv")
	near "$mixed" "$(awk -v a="$want" -v b="$w" 'BEGIN { printf "%.12f", 0.75 * a + 0.25 * b }')" 1e-9 \
		"a target's rho is 0.75 of the material's and 0.25 of the matte white's ($mixed)"
	is "$(afs-info "$T/mw.afs" | sed -n 's/.*frame 1: rho f64 \(material=[0-9]*\) .*/\1/p')" "material=100" "and every one of the 100 is mixed"
else
	skip "no data/env: run 'make data' for the environment study test"
fi
done_testing
