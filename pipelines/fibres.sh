#!/bin/sh
# fibres.sh [OUTDIR]: fibre displays (thesis 4.4, 4.5, Figure 4.14). The face
# (nefertiti.off from libcgal-demo, parameterised by LSCM, base layout), a
# hemisphere looking out, and one looking in (the sensing dome of 4.5.2, which
# needs room beside it and a stretch prior): each routed, grown, measured and
# drawn. The face and the hemisphere also become prints (core and cladding STL, a
# 3MF; voxel slices of the face, a .gcvf of the hemisphere), and
# the face and the hemisphere get projector images of a checkerboard and of a
# picture; the inward dome turns a camera image of its base back into a texture.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
out=${1:-$top/build/fibres}
mkdir -p "$out"
python3 "$top/examples/fibres/shapes.py" dome 30 16 > "$out/dome.obj"
python3 "$top/examples/fibres/shapes.py" dome 30 16 in > "$out/dome-in.obj"
python3 -c "import sys; w = 256; sys.stdout.buffer.write(b'P6 %d %d 255\n' % (w, w) + bytes(v for y in range(w)
	for x in range(w) for v in ((255, 255, 255) if (x // 32 + y // 32) % 2 == 0 else (200, 30, 30))))" > "$out/checker.ppm"

one() {  # NAME MESH FIBRES "MESH-FIBERS OPTIONS" ROUTE-OPTIONS...
	name=$1 mesh=$2 nf=$3 mo=$4
	shift 4
	route -q "$@" -o "$out/$name-route.afs" "$mesh"
	# shellcheck disable=SC2086
	mesh-fibers -q --fibres "$nf" --stats "$out/$name-stats.tsv" --picture "$out/$name.png" $mo \
		-o "$out/$name-fibres.afs" "$out/$name-route.afs"
	afs-info "$out/$name-fibres.afs" | sed -n '1,6s/^  meta \(fibres\|connected\|unstarted\)=//p' | tr '\n' ' ' |
		awk -v n="$name" '{ printf "fibres: %-8s %d of %d fibres connect (%d never start);", n, $2, $1, $3 }'
	awk -F '\t' '$1 == "median" { printf " median mean curvature %.4f/mm, max curvature %.4f/mm, max compression %.2f, transmission %.3f\n", $2, $3, $4, $7 }' \
		"$out/$name-stats.tsv"
	# the print's figures the README quotes
	if [ -f "$out/$name-cladding.stl" ]; then
		meta() { afs-info "$out/$name-fibres.afs" | sed -n "s/^  meta $1=//p" | head -1; }
		parts=$(admesh "$out/$name-cladding.stl" 2> /dev/null | sed -n 's/^Number of parts *: *\([0-9]*\).*/\1/p')
		printf 'fibres: %-8s %s of %s core sections thinned where tubes cross; cores %s triangles; cladding %s triangles in %s part(s)\n' \
			"$name" "$(meta sections.thinned)" "$(meta sections.kept)" "$(meta cores.triangles)" "$(meta cladding.triangles)" "$parts"
		printf 'fibres: %-8s %s rim fibres moved off the walls (at most %s mm), %s left out there and %s where thinning made them too narrow; thinnest core %s mm\n' \
			"$name" "$(meta fibres.moved_off_walls)" "$(meta fibres.moved_max_mm)" "$(meta fibres.left_out)" "$(meta fibres.left_out_thinned)" \
			"$(meta core.min_median_max | cut -d, -f1)"
	fi
}
# the face: cores, cladding and 3MF (cores thinned where they cross), and voxel slices
one face "$top/data/meshes/nefertiti.off" 5000 "--cores-stl $out/face-cores.stl --cladding-stl $out/face-cladding.stl --3mf $out/face.3mf --slices $out/face-slices --dpi 150,150 --layer 0.5" \
	--scale 15 --voxels 30000 --base-layout --ws 0.001
# the hemisphere: cores, cladding, 3MF, and a GrabCAD Voxel Print job (PolyJet, at
# its 600 x 300 dpi and 27 um layers: 1.6e9 voxels)
one dome "$out/dome.obj" 1500 "--cores-stl $out/dome-cores.stl --cladding-stl $out/dome-cladding.stl --3mf $out/dome.3mf --gcvf $out/dome.gcvf" \
	--voxels 30000 --base-layout
one dome-in "$out/dome-in.obj" 2000 "" --voxels 30000 --room 15 --base-layout --ws 0.001
for d in face dome; do
	fibre-warp --texture "$out/checker.ppm" -o "$out/$d-projector-checker.png" "$out/$d-fibres.afs"
	if [ -f "$top/data/env/city.exr" ]; then
		# before and after evening out the fibres' transmission
		fibre-warp --texture "$top/data/env/city.exr" -o "$out/$d-projector-picture.png" "$out/$d-fibres.afs"
		fibre-warp --texture "$top/data/env/city.exr" --compensate -o "$out/$d-projector-picture-compensated.png" "$out/$d-fibres.afs"
	fi
done
# sensing: a bright spot seen on the inward dome's base, back onto its (u, v)
fibre-warp --texture "$out/checker.ppm" -o "$out/dome-in-base.png" "$out/dome-in-fibres.afs"
fibre-warp --camera "$out/dome-in-base.png" --size 256x256 -o "$out/dome-in-sensed.png" "$out/dome-in-fibres.afs"
echo "fibres: pictures $out/face.png $out/dome.png $out/dome-in.png; projector images $out/*-projector-*.png"
echo "fibres: print files $out/face.3mf, $out/face-cores.stl, $out/face-cladding.stl, $out/dome.3mf, $out/dome-cores.stl, $out/dome-cladding.stl; voxel slices $out/face-slices/ and $out/dome.gcvf"
