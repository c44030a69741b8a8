#!/bin/sh
# tile_halo.sh: what a halo buys the gradient method in tiles (clip and cluster
# tiles are the whole print's bytes; tests/0075, tests/bench/tiles.sh). A 32 x 24
# texture set (tests/mkmaps.py tiles) is mapped onto the 22 inks by gradient
# (--alpha 1000) whole, and in tiles of 16 with halos of 0, 4 and 8 pixels
# (pipelines/tiled-print.sh). metric --pixels gives the
# distance from each stitched print to the whole print, pixel by pixel (mean and max,
# Delta E), and each print's mean distance to the target. One run each: the results
# are deterministic.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
rho-sample -q --kind inks --table "$top/examples/inks/inks-22.tsv" -o "$t/inks.afs"
dist() { metric --pixels "$1" "$2" -o /dev/null 2>&1 | sed 's/^.*mean \([0-9.]*\), max \([0-9.]*\) .*$/\1 \2/'; }
# study METHOD "PROJECT-OPTS" W H TILE HALOS...
study() {
	method=$1 opts=$2 W=$3 H=$4 T=$5
	shift 5
	rm -rf "$t/m" && mkdir "$t/m"
	/usr/bin/python3 "$top/tests/mkmaps.py" tiles "$t/m" "$W" "$H"
	pbr-svbrdf -q --base-color "$t/m/base-color.png" --metallic "$t/m/metallic.png" --roughness "$t/m/roughness.png" -o "$t/sv.afs"
	# shellcheck disable=SC2086
	project -q --inks "$t/inks.afs" --method "$method" $opts -o "$t/whole.afs" "$t/sv.afs"
	echo "tiled_${method}_whole_to_target_mean $(dist "$t/whole.afs" "$t/sv.afs" | cut -d' ' -f1) delta_e"
	for h in "$@"; do
		rm -rf "$t/o"
		sh "$top/pipelines/tiled-print.sh" --keep-tiles --tile "$T" --halo "$h" --method "$method" --project-opts "$opts" "$t/m" "$t/o" > /dev/null
		separate -q --print "$t/st.afs" --prefix "$t/o/again" "$t"/o/tiles/t-*.afs
		# shellcheck disable=SC2046
		set -- $(dist "$t/st.afs" "$t/whole.afs")
		echo "tiled_${method}_halo${h}_vs_whole_mean $1 delta_e"
		echo "tiled_${method}_halo${h}_vs_whole_max $2 delta_e"
		echo "tiled_${method}_halo${h}_to_target_mean $(dist "$t/st.afs" "$t/sv.afs" | cut -d' ' -f1) delta_e"
	done
}
if [ -n "${APPFAB_BENCH_TINY:-}" ]; then
	study gradient "--alpha 1000" 8 6 4 0
else
	study gradient "--alpha 1000" 32 24 16 0 4 8
fi
