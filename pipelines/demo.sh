#!/bin/sh
# demo.sh: the main job on the embedded example data (make demo). It runs what exists
# and says what is not done. Outputs go to build/demo/.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
out=$top/build/demo
mkdir -p "$out"

echo "== the appfab stream: a TSV table of two materials packed, listed, checked"
afs-pack -k rho -t f32 -a material:2 -a theta_h:3:uniform:0:1.5707963267948966 \
	-l material=white-matte,grey-gloss -a channel "$top/examples/two-materials.tsv" > "$out/two.afs"
afs-info "$out/two.afs"
afs-dump --coords "$out/two.afs"

echo
echo "== reflectance: the 100 fitted MERL materials as rho curves, pictured under the"
echo "   synthetic 1/f environment and under a real map (full integration)"
rho-sample -q --model abc --table "$top/examples/merl/merl-abc.tsv" -o "$out/merl.afs"
render -q --size 64 --columns 10 -o "$out/merl-1f.png" "$out/merl.afs"
render -q --size 64 --columns 10 --map "$top/data/env/city.exr" -o "$out/merl-city.png" "$out/merl.afs"
metric -q "$out/merl.afs" -o "$out/merl-1f.afs"
echo "   pictures: $out/merl-1f.png, $out/merl-city.png; distances: $out/merl-1f.afs"
echo "   the three materials closest to gold-paint under the 1/f metric:"
afs-dump --coords "$out/merl-1f.afs" | awk -F '\t' 'NR == 1 { for (j = 2; j <= NF; j++) name[j] = $j }
	$1 == "gold-paint" { for (j = 2; j <= NF; j++) if ($j > 0) print $j "\t" name[j] }' | sort -g | head -3

echo
echo "== the environment study (thesis 2.4.1): does 1/f agree with natural maps?"
sh "$top/pipelines/env-study.sh" "$out/study"

echo
echo "== gamut mapping: the 100 MERL materials onto the synthetic ink sets (the default 22,"
echo "   the thesis-like 12 without a dark ink, the 57 stack combinations)"
for k in 22 12 57; do
	rho-sample -q --kind inks --table "$top/examples/inks/inks-$k.tsv" -o "$out/inks-$k.afs"
	project -q --inks "$out/inks-$k.afs" "$out/merl.afs" -o "$out/merl-on-inks-$k.afs"
	afs-dump "$out/merl-on-inks-$k.afs" | awk -F '\t' -v k=$k 'NR > 1 { d += $(k + 2); g += $(k + 3); n++; if ($(k + 2) > x) x = $(k + 2) }
		END { printf "   inks-%d: mean distance to the gamut %.2f Delta E, max %.2f; %d of %d materials in gamut\n", k, d / n, x, g, n }'
done

echo
echo "== thesis Figure 2.9: four svBRDF methods on three cases (pictures in $out/fig29)"
sh "$top/pipelines/fig29.sh" "$out/fig29"
echo "   the same three test svBRDFs clipped onto the default 22-ink set:"
for c in gradient noisy edge; do
	project -q --inks "$out/inks-22.afs" --method clip -o "$out/fig29/$c-on-inks-22.afs" "$out/fig29/$c.afs"
	afs-dump -f 3 "$out/fig29/$c-on-inks-22.afs" | awk -F '\t' -v c=$c 'NR > 1 { s += $3; n++; if ($3 > x) x = $3 }
		END { printf "   fig29 %s on inks-22: mean %.2f, max %.2f Delta E\n", c, s / n, x }'
done

echo
echo "== thesis Figures 2.7, 2.11, 2.12: restricted gamuts (pictures in $out/restricted)"
sh "$top/pipelines/restricted.sh" "$out/restricted" 2> /dev/null | sed 's/^restricted: /   /'

echo
echo "== a make-driven print build: svBRDF in, separations out, reproducible"
make -s -C "$top/examples/print" OUT="$out/print" check | tail -1

echo
echo "== the print shop's job: PBR texture maps in, separations out (examples/pbr)"
sh "$top/pipelines/pbr-print.sh" "$top/examples/pbr" "$out/pbr-print"
echo "== the same maps clipped in tiles of 16 (make -j; --run slurm for a cluster)"
sh "$top/pipelines/tiled-print.sh" --tile 16 "$top/examples/pbr" "$out/tiled-print"

echo
echo "== magnetic-flake printing: a logo's bump, spread and tangent maps, and a label image, planned into passes (thesis 3.6-3.8)"
sh "$top/pipelines/magnetic.sh" "$out/magnetic"

echo
echo "== printed optical fibres: the face and two hemispheres routed, printed and warped (thesis 4.4, 4.5)"
sh "$top/pipelines/fibres.sh" "$out/fibres"

echo
echo "== not done: each guide's last section says what is not built:"
echo "   examples/reflectance/README.md, examples/magnetic/README.md, examples/fibres/README.md"
