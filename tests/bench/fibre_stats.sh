#!/bin/sh
# fibre_stats.sh: thesis Table 4.1 for our displays (median and max over fibres of
# each fibre's mean curvature, max curvature and max compression, areal and per
# field) with the thesis's weights per case, and a resolution study: the face's
# statistics at three voxel counts, to show whether 45k voxels are converged.
# Statistics, not timings: one run each (route is deterministic).
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
# APPFAB_BENCH_TINY=1 (tests/0120): the same steps on a tiny case, to show they run
V=45000 VS="22500 45000 90000" NF=5000 ND=2000
[ -n "${APPFAB_BENCH_TINY:-}" ] && V=3000 VS="3000 4000" NF=100 ND=60
face=$top/data/meshes/nefertiti.off
[ -f "$face" ] || { echo "fibre_stats.sh: no $face (make data)" >&2; exit 1; }
shapes=$top/examples/fibres/shapes.py
/usr/bin/python3 "$shapes" dome 30 16 > "$t/dome.obj"
/usr/bin/python3 "$shapes" dome 30 16 in > "$t/dome-in.obj"

# NAME FIBRES MESH ROUTE-OPTIONS...: the Table 4.1 row as bench lines
row() {
	name=$1 nf=$2 mesh=$3
	shift 3
	route -q "$@" -o "$t/r.afs" "$mesh"
	mesh-fibers -q --fibres "$nf" --stats "$t/s.tsv" -o "$t/f.afs" "$t/r.afs"
	awk -F '\t' -v n="$name" 'NR == 1 { for (i = 2; i <= NF; i++) col[i] = $i; next }
		{ for (i = 2; i <= NF; i++) if (col[i] ~ /curvature|compression/)
			printf "%s_%s_%s %s %s\n", n, $1, col[i], $i, col[i] ~ /curvature/ ? "1/mm" : "ratio" }' "$t/s.tsv"
	afs-info "$t/f.afs" | sed -n 's/^  meta \(compression[a-z_]*\)\.peaks_base_middle_surface=\(.*\),\(.*\),\(.*\)/\1 \2 \3 \4/p' |
		awk -v n="$name" '{ printf "%s_%s_peaks_at_base %s count\n%s_%s_peaks_in_middle %s count\n%s_%s_peaks_at_surface %s count\n",
			n, $1, $2, n, $1, $3, n, $1, $4 }'
}
# Table 4.1's weights (compression / stretch): face 0 / 0, inward 0 / 0.001,
# sphere 0.01 / 0.001; all with base layout, as the thesis's were
row table41_face $NF "$face" --scale 15 --voxels $V --base-layout
row table41_hemisphere $ND "$t/dome.obj" --voxels $V --base-layout --wk 0.01 --ws 0.001
row table41_inward $ND "$t/dome-in.obj" --voxels $V --room 15 --base-layout --ws 0.001
# the resolution study
for v in $VS; do
	row "resolution_face_${v}" $NF "$face" --scale 15 --voxels "$v" --base-layout |
		grep -E '_median_(mean_curvature|max_curvature|max_compression|max_compression_linear) '
done
