#!/bin/sh
# fig29.sh [OUTDIR]: thesis Figure 2.9 again. Three svBRDFs (a gradient between two
# out-of-gamut materials, a half-in-gamut gradient with noisy weights, and an edge
# between two out-of-gamut whites) mapped onto a two-ink gamut by the four methods,
# as one picture of cylinders, with what each keeps: the change along the gradient,
# the noise in each half, and the contrast across the edge.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
ex=$top/examples/svbrdf
out=${1:-$top/build/fig29}
mkdir -p "$out"
rho-sample -q --kind inks --table "$ex/fig29-inks.tsv" -o "$out/inks.afs"
rho-sample -q --table "$ex/fig29-gradient.tsv" | svbrdf-gen --case gradient --size 48x24 > "$out/gradient.afs"
rho-sample -q --table "$ex/fig29-half.tsv" | svbrdf-gen --case noisy-gradient --size 48x24 > "$out/noisy.afs"
rho-sample -q --table "$ex/fig29-edge.tsv" | svbrdf-gen --case edge --size 48x24 > "$out/edge.afs"
for c in gradient noisy edge; do
	for m in clip convex gradient cluster; do
		project -q --inks "$out/inks.afs" --method $m -k 6 --alpha 1000 -o "$out/$c-$m.afs" "$out/$c.afs"
	done
	render -q --size 96 -o "$out/$c.png" "$out/$c.afs" "$out/$c-clip.afs" "$out/$c-convex.afs" \
		"$out/$c-gradient.afs" "$out/$c-cluster.afs"
done
echo "fig29: pictures $out/gradient.png $out/noisy.png $out/edge.png"
# the contrast across the edge (columns 23 and 24, row 12) as printed, per method
for m in clip convex gradient cluster; do
	afs-dump -f 2 "$out/edge-$m.afs" | awk -F '\t' -v m=$m '$1 == 12 && ($2 == 23 || $2 == 24) { w[$2] = $3 }
		END { printf "fig29: edge, %s: diffuse-ink weight %.3f | %.3f\n", m, w[23], w[24] }'
done
# the gradient along row 12 (columns 0 and 47) as printed, per method: clip and
# convex flatten it, gradient and cluster keep some of it (thesis 2.6)
for m in clip convex gradient cluster; do
	afs-dump -f 2 "$out/gradient-$m.afs" | awk -F '\t' -v m=$m '$1 == 12 && ($2 == 0 || $2 == 47) { w[$2] = $3 }
		END { printf "fig29: gradient, %s: diffuse-ink weight %.3f to %.3f\n", m, w[0], w[47] }'
done
# the noise in each half (the standard deviation of the diffuse-ink weight over
# the left, in-gamut half and the right, out-of-gamut one), per method
for m in clip convex gradient cluster; do
	afs-dump -f 2 "$out/noisy-$m.afs" | awk -F '\t' -v m=$m 'NR > 1 { h = $2 < 24; n[h]++; s[h] += $3; q[h] += $3 * $3 }
		END { for (h = 0; h < 2; h++) sd[h] = sqrt(q[h] / n[h] - (s[h] / n[h]) ^ 2)
			printf "fig29: noisy, %s: diffuse-ink spread %.4f left, %.4f right\n", m, sd[1], sd[0] }'
done
