#!/bin/sh
# pbr-print.sh [OPTIONS] [MAPS [OUTDIR]]: the print shop's job, PBR maps in,
# separations out. MAPS is a folder of texture maps, found by the tags in their
# names (base colour, metallic, roughness or glossiness, or a packed orm, arm or
# metallicRoughness map: pbr-svbrdf(1), --maps), or a .gltf or .glb file's
# material; examples/pbr by default. They become an svBRDF, are mapped onto the
# inks by clip and by cluster, and the cluster print is split into separations.
# One picture shows the target, both prints and their error maps.
#
#   --inks TABLE        the ink table (default examples/inks/inks-22.tsv)
#   --dpi N             the separations' resolution, recorded in them (default none)
#   --base-color, --metallic, --roughness, --glossiness, --diffuse, --specular MAP
#                       a map named, not looked for (pbr-svbrdf(1))
#   --material NAME     the glTF file's material
# Exit status: 0 done; 1 the maps or a program refused (one line says why); 2 usage.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=${APPFAB_BIN:-$top/bin}:$PATH
me=pbr-print
usage() { echo "$me: $*" >&2; echo "usage: $me [--inks TABLE] [--dpi N] [--base-color MAP ...] [MAPS [OUTDIR]]" >&2; exit 2; }
. "$top/pipelines/pbr-maps.sh"
inks=$top/examples/inks/inks-22.tsv dpi= roles=
while [ $# -gt 0 ]; do
	if pbr_role_opt "$1"; then
		[ $# -ge 2 ] || usage "$1 needs a value"
		roles="$roles $1 $2"; shift 2; continue
	fi
	case $1 in
	--inks) [ $# -ge 2 ] || usage "--inks needs a table"; inks=$2; shift 2 ;;
	--dpi) case ${2-} in '' | *[!0-9]*) usage "--dpi needs a whole number, not ${2-}" ;; esac; dpi=$2; shift 2 ;;
	-h | --help) sed -n '2,/^set -eu/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
	--) shift; break ;;
	-*) usage "unknown option $1" ;;
	*) break ;;
	esac
done
[ $# -le 2 ] || usage "give at most MAPS and OUTDIR"
maps=${1:-$top/examples/pbr}
out=${2:-$top/build/pbr-print}
# shellcheck disable=SC2086
mopts=$(pbr_maps "$maps" "$me" $roles) || exit 1
mkdir -p "$out"
# shellcheck disable=SC2086
pbr-svbrdf -q $mopts -o "$out/target.afs"
rho-sample -q --kind inks --table "$inks" -o "$out/inks.afs"
for m in clip cluster; do
	project -q --inks "$out/inks.afs" --method $m -k 8 -o "$out/print-$m.afs" "$out/target.afs"
	afs-dump -f 3 "$out/print-$m.afs" | awk -F '\t' -v m=$m 'NR > 1 { s += $3; n++; if ($3 > x) x = $3 }
		END { printf "pbr-print: %s: mean %.2f, max %.2f Delta E from the maps over %d pixels\n", m, s / n, x, n }'
done
separate -q ${dpi:+--dpi "$dpi"} --prefix "$out/sep" "$out/print-cluster.afs"
render -q --error-map --size 96 -o "$out/target-and-prints.png" "$out/target.afs" "$out/print-clip.afs" \
	"$out/print-cluster.afs"
echo "pbr-print: $(afs-info "$out/target.afs" | awk '/frame 1/ { sub(/^.*material=/, ""); print $1 }') basis curves for the maps;" \
	"$(ls "$out" | grep -c '^sep-.*\.tif$') separations ($out/sep-*.tif);" \
	"picture $out/target-and-prints.png"
