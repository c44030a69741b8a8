#!/bin/sh
# fibres.sh [OUTDIR]: fibre routing for three displays (thesis Figure 4.14): the
# face (nefertiti.off from libcgal-demo, parameterised by LSCM, base layout), a
# hemisphere looking out, and one looking in (the sensing dome of 4.5.2, which
# needs room beside it and a stretch prior). Each: route, grow, the bundle table,
# and a picture of the fibres and the base.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
out=${1:-$top/build/fibres}
mkdir -p "$out"
python3 "$top/examples/fibres/shapes.py" dome 30 16 > "$out/dome.obj"
python3 "$top/examples/fibres/shapes.py" dome 30 16 in > "$out/dome-in.obj"

one() {  # NAME MESH FIBRES ROUTE-OPTIONS...
	name=$1 mesh=$2 nf=$3
	shift 3
	route -q "$@" -o "$out/$name-route.afs" "$mesh"
	mesh-fibers -q --fibres "$nf" --stats "$out/$name-stats.tsv" --picture "$out/$name.png" \
		-o "$out/$name-fibres.afs" "$out/$name-route.afs"
	afs-info "$out/$name-fibres.afs" | sed -n '1,4s/^  meta \(fibres\|connected\)=//p' | tr '\n' ' ' |
		awk -v n="$name" '{ printf "fibres: %-8s %d of %d fibres connect;", n, $2, $1 }'
	awk -F '\t' '$1 == "median" { printf " median mean curvature %.4f/mm, max curvature %.4f/mm, max compression %.2f, transmission %.3f\n", $2, $3, $4, $7 }' \
		"$out/$name-stats.tsv"
}
one face "$top/data/meshes/nefertiti.off" 5000 --scale 15 --voxels 30000 --base-layout --ws 0.0001
one dome "$out/dome.obj" 3000 --voxels 30000 --base-layout
one dome-in "$out/dome-in.obj" 2000 --voxels 30000 --room 15 --base-layout --ws 0.001
echo "fibres: pictures $out/face.png $out/dome.png $out/dome-in.png; bundle tables $out/*-stats.tsv"
