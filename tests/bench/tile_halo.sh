#!/bin/sh
# tile_halo.sh: what a halo buys the cluster method in tiles. A 67 x 53 texture set
# (tests/mkmaps.py tiles) is mapped onto the 22 inks by cluster (-k 8, as pipelines/pbr-print.sh)
# whole, and in tiles of 32 with halos of 0, 8, 16 and 32 pixels
# (pipelines/tiled-print.sh); metric --pixels gives the distance from each stitched
# print to the whole print, pixel by pixel (mean and max, Delta E), and each print's
# mean distance to the target. One run each: the results are deterministic.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
W=67 H=53 T=32 halos="0 8 16 32"
[ -n "${APPFAB_BENCH_TINY:-}" ] && W=24 H=16 T=12 halos="0 4"
mkdir "$t/m"
/usr/bin/python3 "$top/tests/mkmaps.py" tiles "$t/m" $W $H
opts="-k 8"
pbr-svbrdf -q --base-color "$t/m/base-color.png" --metallic "$t/m/metallic.png" --roughness "$t/m/roughness.png" -o "$t/sv.afs"
rho-sample -q --kind inks --table "$top/examples/inks/inks-22.tsv" -o "$t/inks.afs"
# shellcheck disable=SC2086
project -q --inks "$t/inks.afs" --method cluster $opts -o "$t/whole.afs" "$t/sv.afs"
dist() { metric --pixels "$1" "$2" -o /dev/null 2>&1 | sed 's/^.*mean \([0-9.]*\), max \([0-9.]*\) .*$/\1 \2/'; }
echo "tiled_cluster_whole_to_target_mean $(dist "$t/whole.afs" "$t/sv.afs" | cut -d' ' -f1) delta_e"
for h in $halos; do
	rm -rf "$t/o"
	sh "$top/pipelines/tiled-print.sh" --tile $T --halo "$h" --method cluster --project-opts "$opts" "$t/m" "$t/o" > /dev/null
	separate -q --print "$t/st.afs" --prefix "$t/o/again" "$t"/o/tiles/t-*.afs
	set -- $(dist "$t/st.afs" "$t/whole.afs")
	echo "tiled_cluster_halo${h}_vs_whole_mean $1 delta_e"
	echo "tiled_cluster_halo${h}_vs_whole_max $2 delta_e"
	echo "tiled_cluster_halo${h}_to_target_mean $(dist "$t/st.afs" "$t/sv.afs" | cut -d' ' -f1) delta_e"
done
