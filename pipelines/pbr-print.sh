#!/bin/sh
# pbr-print.sh [MAPS-DIR [OUTDIR]]: the print shop's job, PBR maps in, separations
# out. The metallic/roughness maps (base-color, metallic, roughness, or base-color
# and glTF's packed metallic-roughness or orm map: pipelines/pbr-maps.sh;
# examples/pbr by default) become an svBRDF, are mapped onto the default 22-ink set
# by clip and by cluster, and the cluster print is split into separations. One
# picture shows the target, both prints and their error maps.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
maps=${1:-$top/examples/pbr}
out=${2:-$top/build/pbr-print}
. "$top/pipelines/pbr-maps.sh"
mopts=$(pbr_maps "$maps" pbr-print) || exit 1
mkdir -p "$out"
# shellcheck disable=SC2086
pbr-svbrdf -q $mopts -o "$out/target.afs"
rho-sample -q --kind inks --table "$top/examples/inks/inks-22.tsv" -o "$out/inks.afs"
for m in clip cluster; do
	project -q --inks "$out/inks.afs" --method $m -k 8 -o "$out/print-$m.afs" "$out/target.afs"
	afs-dump -f 3 "$out/print-$m.afs" | awk -F '\t' -v m=$m 'NR > 1 { s += $3; n++; if ($3 > x) x = $3 }
		END { printf "pbr-print: %s: mean %.2f, max %.2f Delta E from the maps over %d pixels\n", m, s / n, x, n }'
done
separate -q --prefix "$out/sep" "$out/print-cluster.afs"
render -q --error-map --size 96 -o "$out/target-and-prints.png" "$out/target.afs" "$out/print-clip.afs" \
	"$out/print-cluster.afs"
echo "pbr-print: $(afs-info "$out/target.afs" | awk '/frame 1/ { sub(/^.*material=/, ""); print $1 }') basis curves for the maps;" \
	"$(ls "$out" | grep -c '^sep-.*\.tif$') separations ($out/sep-*.tif);" \
	"picture $out/target-and-prints.png"
