#!/bin/sh
# Gamut mapping as programs: project, svbrdf-gen, separate.
. "$(dirname "$0")/lib.sh"
EX=$TOP/examples
rho-sample -q --kind inks --table "$EX/inks/inks-12.tsv" -o "$T/inks.afs"
like "$(afs-info "$T/inks.afs")" "frame 1: inks f64 material=12" "an ink set is an inks frame"
sh "$EX/inks/make-inks.sh" "$T/inks" > "$T/make-inks.log" 2>&1
ok $? "make-inks.sh runs (into a temporary folder: tests never write into the source tree)"
for f in "$EX"/inks/*.tsv; do
	cmp -s "$f" "$T/inks/$(basename "$f")"
	ok $? "examples/inks/$(basename "$f") is what make-inks.sh writes"
done
is "$(ls "$T/inks" | wc -l | tr -d ' ')" "$(ls "$EX"/inks/*.tsv | wc -l | tr -d ' ')" "make-inks.sh writes exactly the committed sets"

# Single BRDFs: the 100 MERL materials onto 12 inks.
rho-sample -q --model abc --table "$TOP/examples/merl/merl-abc.tsv" -o "$T/merl.afs"
project --inks "$T/inks.afs" "$T/merl.afs" > "$T/proj.afs"
ok $? "project: single BRDFs"
got=$(afs-dump "$T/proj.afs" | awk -F '\t' 'NR > 1 { s = 0; for (j = 2; j <= 13; j++) { if ($j < 0) neg++; s += $j } if (s < 0.999999 || s > 1.000001) off++; n++ } END { print n, neg + 0, off + 0 }')
is "$got" "100 0 0" "100 rows of ink weights, all on the simplex"
like "$(afs-dump "$T/proj.afs" | head -1)" "white-matte.*distance	in_gamut	iterations$" "columns: inks, distance, in gamut, iterations"
# The README's figures for the MERL set against the default, the 12- and the 57-ink
# sets (the lines make demo prints), recomputed and compared with the README's text.
for k in 22 12 57; do
	f=$T/proj.afs
	if [ $k != 12 ]; then
		rho-sample -q --kind inks --table "$EX/inks/inks-$k.tsv" -o "$T/inks$k.afs"
		project -q --inks "$T/inks$k.afs" "$T/merl.afs" -o "$T/proj$k.afs"
		f=$T/proj$k.afs
	fi
	l=$(afs-dump "$f" | awk -F '\t' -v k=$k 'NR > 1 { d += $(k + 2); g += $(k + 3); n++; if ($(k + 2) > x) x = $(k + 2) }
		END { printf "inks-%d: mean distance to the gamut %.2f Delta E, max %.2f; %d of %d materials in gamut", k, d / n, x, g, n }')
	grep -qF "$l" "$TOP/examples/reflectance/README.md"; ok $? "the reflectance guide quotes '$l'"
	eval "d$k=$(printf '%s' "$l" | awk '{ print $7 }')"
done
# the default set carries the dark and metallic inks the 12 lack
awk -v a="$d22" -v b="$d12" 'BEGIN { exit !(a < 6 && b > 25) }'; ok $? "the default set is within 6 Delta E of the MERL set on average ($d22); the 12-ink set is not ($d12)"
# an ink itself is in gamut, at distance 0
rho-sample -q --model ggx --kd 0.7360,0.7360,0.7176 --ks 1 --alpha 0.06 --ior 1.5 --fresnel exact --name gloss > "$T/g.afs"
is "$(project --inks "$T/inks.afs" "$T/g.afs" | afs-dump | awk -F '\t' 'NR == 2 { printf "%.3f %d %.3f", $3, $15, $14 }')" "1.000 1 0.000" "an ink projects onto itself, in gamut"

# svBRDFs: the Figure 2.9 edge between two out-of-gamut whites.
rho-sample -q --kind inks --table "$EX/svbrdf/fig29-inks.tsv" -o "$T/f29.afs"
printf 'name\tmodel\tkd\nbright\tlambert\t0.95\nwhite\tlambert\t0.7\n' > "$T/whites.tsv"
rho-sample -q --table "$T/whites.tsv" | svbrdf-gen --case edge --size 16x4 > "$T/edge.afs"
like "$(afs-info "$T/edge.afs" | sed -n '/frame 2/p')" "image f32 row=4 x col=16 x channel=2" "svbrdf-gen writes basis then weights"
for m in clip convex gradient cluster; do
	project --inks "$T/f29.afs" --method $m -k 2 --alpha 20 --exr "$T/$m.exr" "$T/edge.afs" > "$T/$m.afs"
	ok $? "project --method $m"
	is "$(afs-info "$T/$m.afs" | grep -c '^.*frame [123]:')" 3 "$m: inks, ink weights and an error map"
	is "$(head -c 4 "$T/$m.exr" | od -An -tx1 | tr -d ' ')" "762f3101" "$m: a multi-channel EXR"
done
a=$(afs-dump -f 2 "$T/cluster.afs" | awk -F '\t' '$1 == 1 && ($2 == 7 || $2 == 8) { print $4 }' | tr '\n' ' ')
b=$(afs-dump -f 2 "$T/clip.afs" | awk -F '\t' '$1 == 1 && ($2 == 7 || $2 == 8) { print $4 }' | tr '\n' ' ')
like "$b" "^0 0 $" "clip prints both sides of the edge alike (the brightest ink: $b)"
like "$a" "^0 0\\.[0-9]" "cluster keeps the edge: the darker side takes some of the darker ink ($a)"
project --inks "$T/f29.afs" --method cluster -k 2 --alpha 20 --exr "$T/cluster.exr" "$T/edge.afs" | cmp -s - "$T/cluster.afs"
ok $? "a rerun gives identical bytes"

# cluster: the two sides of the edge are two clusters that touch along 4 pixel pairs.
cluster -k 2 "$T/edge.afs" > "$T/cl.afs"
ok $? "cluster"
is "$(afs-dump -f 2 "$T/cl.afs" | tail -n 2 | cut -f 2- | sort | tr '\n' ' ')" "0	1	32 1	0	32 " "cluster means: each side pure, 32 pixels each"
is "$(afs-dump -f 3 "$T/cl.afs" | tail -n 1)" "0	0	1	4" "the clusters touch along the edge's 4 rows"
is "$(afs-dump -f 1 "$T/cl.afs" | awk -F '\t' 'NR > 1 { l[$2 < 8 ? "left" : "right", $3]++ } END { print length(l) }')" 2 "labels split the image at the edge"

# Separations: contone TIFFs, and halftone masks whose local fractions match.
rho-sample -q --table "$EX/svbrdf/fig29-half.tsv" | svbrdf-gen --case gradient --size 64x32 |
	project --inks "$T/f29.afs" > "$T/grad.afs"
separate --prefix "$T/sep" "$T/grad.afs"
ok $? "separate"
is "$(ls "$T" | grep -c '^sep-')" 4 "a TIFF and a mask per ink"
is "$(head -c 4 "$T/sep-diffuse-ink.tif" | od -An -tx1 | tr -d ' ')" "49492a00" "contone separations are TIFF"
# a plate is one grey channel (it was RGB, three equal channels) holding the ink's
# weight; without --dpi no size is recorded, with it the TIFF and PNG record it
is "$($PY "$TOP/tests/tiffread.py" "$T/sep-diffuse-ink.tif")" "64 32 16 1 1 - - -" "a 16-bit grey TIFF (min-is-black), no resolution without --dpi"
px=$(afs-dump -f 2 "$T/grad.afs" | awk -F '\t' 'NR == 1 { for (i = 3; i <= NF; i++) if ($i == "diffuse-ink") c = i } $1 == 5 && $2 == 62 { printf "%d", $c * 65535 + 0.5 }')
is "$($PY "$TOP/tests/tiffread.py" "$T/sep-diffuse-ink.tif" 62 5 | tail -n 1)" "$px" "its pixel (62, 5) is the ink's weight times 65535 ($px)"
is "$($PY "$TOP/tests/pngread.py" "$T/sep-diffuse-ink-dots.png" | head -n 1)" "64 32 1" "the dot masks are grey PNGs"
separate -q --dpi 600 --prefix "$T/sep600" "$T/grad.afs"
is "$($PY "$TOP/tests/tiffread.py" "$T/sep600-diffuse-ink.tif")" "64 32 16 1 1 600 600 2" "--dpi 600: the TIFF records 600 pixels an inch"
is "$($PY "$TOP/tests/pngread.py" "$T/sep-diffuse-ink-dots.png" --phys | tail -n 1)" "-" "the mask records none without --dpi"
is "$($PY "$TOP/tests/pngread.py" "$T/sep600-diffuse-ink-dots.png" --phys | tail -n 1)" "23622 23622 1" "and with --dpi 600, 23622 pixels a metre"
cmp -s "$T/sep600-diffuse-ink-dots.png" "$T/sep-diffuse-ink-dots.png"; is $? 1 "(so the files differ)"
separate -q --dpi 0 --prefix "$T/sep0" "$T/grad.afs" 2> /dev/null
is "$?:$(ls "$T" | grep -c '^sep0')" "2:0" "--dpi 0: a usage error, nothing written"
afs-dump -f 2 "$T/grad.afs" | awk -F '\t' 'NR > 1 { s[int($1 / 8) "," int($2 / 8)] += $3 } END { for (k in s) print k, s[k] / 64 }' | sort > "$T/want"
$PY "$TOP/tests/pngread.py" "$T/sep-diffuse-ink-dots.png" --block-means | awk 'NR > 1 { print $2 "," $1, $3 }' | sort > "$T/got"
worst=$(join "$T/want" "$T/got" | awk '{ d = $2 - $3; if (d < 0) d = -d; if (d > m) m = d } END { printf "%.3f", m }')
near "$worst" 0 0.05 "dot fractions match the weights in every 8x8 block (worst $worst)"

# Bad svBRDFs.
printf 'row\tcol\tbright\twhite\n0\t0\t0.5\t0.4\n' | afs-pack -k image -t f32 -m role=weights -a row:1 -a col:1 -a channel > "$T/w.afs"
rho-sample -q --table "$T/whites.tsv" | cat - "$T/w.afs" > "$T/badsum.afs"
err=$(project --inks "$T/f29.afs" "$T/badsum.afs" -o "$T/out.afs" 2>&1); st=$?
is "$st:$err" "1:project: $T/badsum.afs: frame 2: pixel (0, 0): weights sum to 0.9, not 1" "weights that do not sum to one"
[ ! -e "$T/out.afs" ]; ok $? "and nothing written"
printf 'row\tcol\tbright\tgrey\n0\t0\t0.5\t0.5\n' | afs-pack -k image -t f32 -m role=weights -a row:1 -a col:1 -a channel > "$T/w2.afs"
rho-sample -q --table "$T/whites.tsv" | cat - "$T/w2.afs" > "$T/badname.afs"
like "$(project --inks "$T/f29.afs" "$T/badname.afs" 2>&1)" "frame 2: weight channel 2 is 'grey' but basis material 2 is 'white'" "channel names that do not match the basis"
like "$(project --inks "$T/f29.afs" --method cluster -k 99 "$T/edge.afs" 2>&1)" "k = 99 clusters is more than the 64 pixels" "k larger than the pixel count"
rho-sample -q --samples 45 --kind inks --table "$EX/svbrdf/fig29-inks.tsv" -o "$T/f29-45.afs"
like "$(project --inks "$T/f29-45.afs" "$T/edge.afs" 2>&1)" "theta_h axis \\(90 samples\\) does not match the inks'" "inks of mismatched sampling"
# The cluster method keeps a uniform region uniform: Figure 2.9's edge, its right
# half (one white, out of gamut) printed along column 36 and along row 12 stays
# within 0.5 Delta E of itself (the clusters that split it by position used to print
# a band across it).
rho-sample -q --kind inks --table "$EX/svbrdf/fig29-inks.tsv" -o "$T/f29inks.afs"
rho-sample -q --table "$EX/svbrdf/fig29-edge.tsv" | svbrdf-gen --case edge --size 48x24 > "$T/f29edge.afs"
project -q --inks "$T/f29inks.afs" --method cluster -k 6 --alpha 1000 -o "$T/f29c.afs" "$T/f29edge.afs"
afs-dump "$T/f29c.afs" | awk 'BEGIN { RS = ""; ORS = "\n\n" } NR <= 2' > "$T/f29c.tsv"
$PY "$TOP/tests/svcurves.py" "$T/f29c.tsv" | awk -F '\t' -v OFS='\t' 'NR == 1 { print; next }
	{ r = int($1 / 48); c = $1 % 48 } (c == 36 || (r == 12 && c >= 26)) { if (!($1 in id)) id[$1] = n++; $1 = id[$1]; print }
	END { print n > "/dev/stderr" }' 2> "$T/n" > "$T/uni.tsv"
afs-pack -k rho -t f64 -a material:$(cat "$T/n") -a theta_h:90:midpoint:0:1.5707963267948966 -a channel "$T/uni.tsv" > "$T/uni.afs"
d=$(metric -q "$T/uni.afs" | afs-dump | awk -F '\t' 'NR > 1 { for (i = 2; i <= NF; i++) if ($i > m) m = $i } END { printf "%.4f", m }')
awk -v d="$d" 'BEGIN { exit !(d <= 0.5) }'; ok $? "cluster: the uniform half of the edge prints within 0.5 Delta E of itself ($d, over $(cat "$T/n") pixels)"
# thesis Figures 2.7, 2.11, 2.12 (pipelines/restricted.sh): aluminium without foil
# is nearest its target under the metric it was mapped by; the texture clipped onto
# the nested sets (12 inks, no metallic, no foil, diffuse) only moves further away
sh "$TOP/pipelines/restricted.sh" "$T/rg" > "$T/rg.log" 2> /dev/null
ok $? "pipelines/restricted.sh runs"
is "$(ls "$T/rg" | grep -c '^fig2-[0-9]*-\(point\|1f\)\.png$')" 6 "six pictures: three figures under the point light and 1/f"
fig() { sed -n "s/^restricted: Figure $1.*$2: \([0-9.]*\) Delta E.*/\1/p" "$T/rg.log"; }
a=$(fig 2.7 thesis) b=$(fig 2.7 l2) c=$(fig 2.7 point)
awk -v a="$a" -v b="$b" -v c="$c" 'BEGIN { exit !(a < b && a < c) }'
ok $? "Figure 2.7: the 1/f mapping's print is the nearest under the thesis metric ($a against l2 $b, point $c)"
s1=$(fig 2.12 'inks-12') s2=$(fig 2.12 no-metallic) s3=$(fig 2.12 no-foil) s4=$(fig 2.12 diffuse)
awk -v a="$s1" -v b="$s2" -v c="$s3" -v d="$s4" 'BEGIN { exit !(a <= b && b <= c && c <= d && a < d) }'
ok $? "Figure 2.12: the smaller the gamut, the further the clipped texture ($s1, $s2, $s3, $s4 Delta E)"
is "$(grep -c '^restricted: Figure 2.11, .*: [0-9.]* Delta E$' "$T/rg.log")" 2 "Figure 2.11: clip and cluster, each with its distance"
# render --labels: the panels' own names given are the picture without it; a list
# shorter than the panels leaves the rest theirs; another name draws another picture
render -q --size 24 -o "$T/l0.png" "$T/rg/texture.afs" "$T/rg/texture-inks-12.afs"
render -q --size 24 --labels target,clip -o "$T/l1.png" "$T/rg/texture.afs" "$T/rg/texture-inks-12.afs"
render -q --size 24 --labels target -o "$T/l2.png" "$T/rg/texture.afs" "$T/rg/texture-inks-12.afs"
render -q --size 24 --labels target,inks-12 -o "$T/l3.png" "$T/rg/texture.afs" "$T/rg/texture-inks-12.afs"
is "$(cmp -s "$T/l0.png" "$T/l1.png" && echo same) $(cmp -s "$T/l0.png" "$T/l2.png" && echo same) $(cmp -s "$T/l0.png" "$T/l3.png" || echo differs)" \
	"same same differs" "render --labels: the methods' own names change nothing, a short list keeps the rest, a new name is drawn"

# an svBRDF too large for --max-memory is refused before its pixels are read
err=$(project --inks "$T/f29inks.afs" --max-memory 1e-6 -o "$T/big.afs" "$T/f29edge.afs" 2>&1)
is "$?:$(ls "$T" | grep -c '^big.afs')" "1:0" "project --max-memory: exit 1 and no output"
like "$err" "^project: $T/f29edge.afs: frame 2: 48 x 24 pixels over 2 basis materials need about [0-9.e-]+ GiB, above --max-memory 1e-06 GiB$" "and the message says how much"
done_testing
