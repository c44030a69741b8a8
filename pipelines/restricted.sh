#!/bin/sh
# restricted.sh [OUTDIR]: thesis Figures 2.7, 2.11 and 2.12, the restricted gamuts
# rendered. 2.7: aluminium (its MERL fit) mapped onto the 12 inks without foil under
# the thesis's metric, L2 and the point light. 2.12: the PBR example texture
# (examples/pbr) clipped onto the 12 inks, then without metallic inks, without
# foil, and onto the diffuse inks alone. 2.11: the same texture with 25% matte
# white mixed into every pixel (pipelines/white-mix.sh), onto the 12 inks scaled to
# 90%, by clip and by cluster (10 clusters, alpha 1000). Each figure is drawn on
# cylinders under the point light and under 1/f (OUTDIR/fig2-N-point.png and
# -1f.png), target first; each print's mean distance to its target (the thesis
# metric, Delta E) is printed.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=${APPFAB_BIN:-$top/bin}:$PATH
out=${1:-$top/build/restricted}
ik=$top/examples/inks
mkdir -p "$out"
. "$top/pipelines/white-mix.sh"
inks() { rho-sample -q --kind inks --table "$ik/$1.tsv" -o "$out/$1.afs"; }
mean() { afs-dump -f 3 "$1" | awk -F '\t' 'NR > 1 { s += $3; n++ } END { printf "%.2f", s / n }'; }
draw() {  # draw FIGURE LABELS SVBRDF...: the figure under the point light and under 1/f
	f=$1 l=$2
	shift 2
	render -q --env point --size 96 --labels "$l" -o "$out/$f-point.png" "$@"
	render -q --size 96 --labels "$l" -o "$out/$f-1f.png" "$@"
}
# Figure 2.7: a uniform patch of aluminium (the gradient case between two copies)
awk -F '\t' -v OFS='\t' 'NR == 1 { print; next } $1 == "aluminium" { print; $1 = "aluminium-2"; print }' \
	"$top/examples/merl/merl-abc.tsv" | rho-sample -q --model abc --table /dev/stdin |
	svbrdf-gen --case gradient --size 16x8 -o "$out/aluminium.afs"
inks inks-12-no-foil
for m in thesis l2 point; do
	project -q --inks "$out/inks-12-no-foil.afs" --metric $m -o "$out/aluminium-$m.afs" "$out/aluminium.afs"
	echo "restricted: Figure 2.7, aluminium on the 12 inks without foil, mapped under $m: $(mean "$out/aluminium-$m.afs") Delta E (the thesis metric)"
done
draw fig2-7 aluminium,1/f,l2,point "$out/aluminium.afs" "$out/aluminium-thesis.afs" "$out/aluminium-l2.afs" "$out/aluminium-point.afs"
# Figure 2.12: the texture clipped onto ever smaller gamuts
pbr-svbrdf -q --maps "$top/examples/pbr" -o "$out/texture.afs"
set --
for s in inks-12 inks-12-no-metallic inks-12-no-foil inks-12-diffuse; do
	inks $s
	project -q --inks "$out/$s.afs" -o "$out/texture-$s.afs" "$out/texture.afs"
	echo "restricted: Figure 2.12, the texture clipped onto $s: $(mean "$out/texture-$s.afs") Delta E"
	set -- "$@" "$out/texture-$s.afs"
done
draw fig2-12 target,inks-12,no-metal,no-foil,diffuse "$out/texture.afs" "$@"
# Figure 2.11: 25% white mixed in, inks scaled to 90%, clip against cluster
white_mix "$out/texture.afs" "$out/texture-white25.afs"
inks inks-12-scaled90
for m in clip cluster; do
	project -q --inks "$out/inks-12-scaled90.afs" --method $m -k 10 --alpha 1000 -o "$out/white25-$m.afs" "$out/texture-white25.afs"
	echo "restricted: Figure 2.11, the texture with 25% white on the 12 inks scaled to 90%, $m: $(mean "$out/white25-$m.afs") Delta E"
done
draw fig2-11 target,clip,cluster "$out/texture-white25.afs" "$out/white25-clip.afs" "$out/white25-cluster.afs"
echo "restricted: pictures $out/fig2-7-*.png, $out/fig2-12-*.png, $out/fig2-11-*.png" >&2
