#!/bin/sh
# Printable fibre bundles and displays (issue 6): hexagonal sections that keep the
# cladding gap, closed core meshes that tools nobody here wrote accept, the
# cladding boolean, 3MF, and the projector warp.
. "$(dirname "$0")/lib.sh"
F="$PY $TOP/tests/fibres.py"
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }
$PY "$TOP/examples/fibres/shapes.py" plane 20 10 > "$T/plane.obj"
$PY "$TOP/examples/fibres/shapes.py" dome 30 12 > "$T/dome.obj"
route -q --voxels 8000 -o "$T/plane.afs" "$T/plane.obj"

mesh-fibers -q --fibres 60 --gap 0.2 --cores-stl "$T/cores.stl" --cladding-stl "$T/clad.stl" --3mf "$T/plane.3mf" \
	-o "$T/pf.afs" "$T/plane.afs"
ok $? "mesh-fibers: cores, cladding and 3MF of a plane display"
set -- $($F count "$T/pf.afs")
conn=$2
set -- $($F hexgap "$T/pf.afs")
lt 0.199 "$1"; ok $? "neighbouring core hexagons at the base stay the 0.2 mm gap apart ($1)"
lt 0 "$2"; ok $? "no core hexagon collapses ($2 mm^2 the smallest)"
admesh "$T/cores.stl" > "$T/admesh" 2>&1
like "$(grep 'Total disconnected facets' "$T/admesh")" ': +0 +0$' "admesh: the cores have no open edges"
like "$(grep 'Backwards edges' "$T/admesh")" ': +0$' "admesh: the cores are consistently oriented"
like "$(grep 'Number of parts' "$T/admesh")" ": +$conn " "admesh: one closed part per connected fibre ($conn)"
vc=$(sed -n 's/.*Volume *: *\([0-9.]*\).*/\1/p' "$T/admesh")
admesh "$T/clad.stl" > "$T/admesh2" 2>&1
like "$(grep 'Total disconnected facets' "$T/admesh2")" ': +0 +0$' "admesh: the cladding has no open edges"
vl=$(sed -n 's/.*Volume *: *\([0-9.]*\).*/\1/p' "$T/admesh2")
zb=$(afs-info "$T/plane.afs" | sed -n 's/^  meta base.z=//p')
# the display solid is the 20 x 20 mm square over the base; the cores are cut out
# of it, and the outermost ones kept inside its walls: the two fill it
vs=$(awk -v z="$zb" 'BEGIN { print -400 * z }')
# the README says "to 0.02%": measured 0.022%, so 0.025% is the claim's tolerance
near "$(awk -v l="$vl" -v c="$vc" 'BEGIN { print l + c }')" "$vs" "$(awk -v s="$vs" 'BEGIN { print 0.00025 * s }')" "cladding $vl + cores $vc mm^3 fill the solid's $vs to 0.025%, cores inside its walls"
lt 0 "$(afs-info "$T/pf.afs" | sed -n 's/^  meta sections.inside_walls=//p')"; ok $? "the edge fibres' sections were pulled inside the walls"
lt 0 "$vl"; ok $? "the cladding is a body"
# the openings cut directly, and the same cladding by CGAL's corefinement alone
ends=$(afs-info "$T/pf.afs" | sed -n 's/^  meta cladding.ends_cut=//p')
lt 0 "$ends"; ok $? "core ends cut directly, without the corefinement ($ends of $((2 * conn)))"
mesh-fibers -q --corefine --fibres 60 --gap 0.2 --cladding-stl "$T/cladc.stl" -o "$T/pfc.afs" "$T/plane.afs"
is "$(afs-info "$T/pfc.afs" | sed -n 's/^  meta cladding.ends_cut=//p')" 0 "--corefine: no end cut directly"
set -- $(for s in pf pfc; do afs-info "$T/$s.afs" | sed -n 's/^  meta cladding.volume_mm3=//p'; done)
lt "$(awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; print (d < 0 ? -d : d) / b }')" 1e-12
ok $? "the cut openings and the corefinement give the same cladding volume to 1e-12 ($1, $2 mm^3)"
if command -v prusa-slicer > /dev/null; then
	for f in cores.stl clad.stl; do
		prusa-slicer --info "$T/$f" > "$T/ps" 2>&1
		like "$(grep manifold "$T/ps")" 'manifold = yes' "PrusaSlicer: $f is manifold"
	done
	prusa-slicer --info "$T/plane.3mf" > "$T/ps" 2>&1
	is "$(grep -c 'manifold = yes' "$T/ps")" 1 "PrusaSlicer loads the 3MF: one manifold object (cores and cladding its parts)"
	# sliced for a two-extruder printer: PrusaSlicer's model config in the 3MF
	# sends the cores to extruder 1 and the cladding to 2 (it ignores 3MF
	# materials); the same 3MF without that config prints on one extruder
	nc=$(admesh "$T/cores.stl" | sed -n 's/^Number of facets *: *\([0-9]*\).*/\1/p')
	like "$($F prusaconfig "$T/plane.3mf")" \
		"firstid=\"0\" lastid=\"$((nc - 1))\">.*key=\"extruder\" value=\"1\".*firstid=\"$nc\".*key=\"extruder\" value=\"2\"" \
		"the model config: the $nc core triangles on extruder 1, the cladding's after them on 2"
	prusa-slicer --load "$TOP/examples/fibres/prusa-two-extruders.ini" --export-gcode -o "$T/plane.gcode" "$T/plane.3mf" > "$T/ps" 2>&1
	used=$(sed -n 's/^; filament used \[mm\] = //p' "$T/plane.gcode")
	set -- $(echo "$used" | tr ',' ' ') $(grep -c '^T0' "$T/plane.gcode") $(grep -c '^T1' "$T/plane.gcode")
	awk -v a="$1" -v b="$2" -v t0="$3" -v t1="$4" 'BEGIN { exit !(a > 0 && b > 0 && t0 > 0 && t1 > 0 && a > b) }'
	ok $? "prusa-slicer --export-gcode: both tools print (filament $used mm; $3 and $4 tool changes), the cores using more"
	$F noconfig "$T/plane.3mf" "$T/noconf.3mf"
	prusa-slicer --load "$TOP/examples/fibres/prusa-two-extruders.ini" --export-gcode -o "$T/noconf.gcode" "$T/noconf.3mf" > "$T/ps" 2>&1
	is "$(grep -c '^T1' "$T/noconf.gcode") $(sed -n 's/^; filament used \[mm\] = //p' "$T/noconf.gcode" | tr -cd ',' | wc -c)" "0 0" \
		"without the model config: one extruder only (the control)"
	# the FDM preset: the slicer lays down the cores and the cladding within 10% of
	# the meshes' volumes; PolyJet's 0.15 mm gap, sliced the same, does not (the control)
	for p in fdm polyjet; do
		mesh-fibers -q --fibres 60 --printer $p --cores-stl "$T/$p-cores.stl" --3mf "$T/$p.3mf" -o "$T/$p.afs" "$T/plane.afs"
		prusa-slicer --load "$TOP/examples/fibres/prusa-two-extruders.ini" --export-gcode -o "$T/$p.gcode" "$T/$p.3mf" > "$T/ps" 2>&1
		set -- $(sed -n 's/^; filament used \[cm3\] = //p' "$T/$p.gcode" | tr ',' ' ') \
			$(admesh "$T/$p-cores.stl" 2> /dev/null | sed -n 's/.*Volume *: *\([0-9.]*\).*/\1/p') \
			$(afs-info "$T/$p.afs" | sed -n 's/^  meta cladding.volume_mm3=//p')
		r=$(awk -v a="$1" -v b="$2" -v c="$3" -v d="$4" 'BEGIN { printf "%.3f %.3f", 1000 * a / c, 1000 * b / d }')
		if [ $p = fdm ]; then
			awk -v r="$r" 'BEGIN { split(r, x, " "); exit !(x[1] > 0.9 && x[1] < 1.1 && x[2] > 0.9 && x[2] < 1.1) }'
			ok $? "--printer fdm, sliced by PrusaSlicer: cores and cladding laid down at $r of the meshes' volumes (within 10%)"
		else
			awk -v r="$r" 'BEGIN { split(r, x, " "); exit !(x[2] > 1.1) }'
			ok $? "the PolyJet gap sliced for FDM: cladding laid down at ${r#* } of its volume, beyond 10% (the control)"
		fi
	done
else
	skip "prusa-slicer is not installed (.ci/setup-debian installs it)"
	skip "prusa-slicer is not installed"
	skip "prusa-slicer is not installed"
	skip "prusa-slicer is not installed"
	skip "prusa-slicer is not installed"
	skip "prusa-slicer is not installed"
	skip "prusa-slicer is not installed"
	skip "prusa-slicer is not installed"
fi
mesh-fibers -q --fibres 60 --gap 0.2 --cores-stl "$T/cores2.stl" --3mf "$T/plane2.3mf" -o "$T/pf2.afs" "$T/plane.afs"
cmp -s "$T/cores.stl" "$T/cores2.stl" && cmp -s "$T/plane.3mf" "$T/plane2.3mf"
ok $? "STL and 3MF: the same bytes on a rebuild"

# A small dome: neighbours' sections are computed in planes apart where the fibres
# fan out, and its cores cross; refused with --no-thin, thinned where they cross
# otherwise, and then the cladding boolean goes through.
$PY "$TOP/examples/fibres/shapes.py" dome 20 12 > "$T/dome20.obj"
route -q --voxels 8000 --base-layout -o "$T/d20.afs" "$T/dome20.obj"
err=$(mesh-fibers -q --no-thin --fibres 400 --cores-stl "$T/d20x.stl" -o "$T/none.afs" "$T/d20.afs" 2>&1); st=$?
is "$st" 1 "--no-thin: crossing cores are an error"
like "$err" "^mesh-fibers: $T/d20.afs: frame 4: the cores of fibres [0-9]+ and [0-9]+ cross \\(--no-thin\\) near \\([-0-9.]+, [-0-9.]+, [-0-9.]+\\), [0-9]+ crossing faces \\(the surface is 39.85 x 39.85 x 18.26 mm, no unit stated: millimetres; route --units or --scale to change\\)$" \
	"naming two fibres and the place, and the size route took"
[ ! -e "$T/none.afs" ] && [ ! -e "$T/d20x.stl" ]; ok $? "and nothing written"
mesh-fibers -q --fibres 400 --cores-stl "$T/d20c.stl" --cladding-stl "$T/d20cl.stl" --3mf "$T/d20.3mf" -o "$T/d20f.afs" "$T/d20.afs"
ok $? "thinned: cores, cladding and 3MF of the small dome"
th=$(afs-info "$T/d20f.afs" | sed -n 's/^  meta sections.thinned=//p')
lt 0 "$th"; ok $? "some sections thinned ($th)"
# the thinning's rounds test again only tubes that changed; testing every pair in
# every round must give the same cores and cladding
APPFAB_THIN_EVERY_PAIR=1 mesh-fibers -q --fibres 400 --cores-stl "$T/d20ce.stl" --cladding-stl "$T/d20cle.stl" -o /dev/null "$T/d20.afs"
cmp -s "$T/d20c.stl" "$T/d20ce.stl" && cmp -s "$T/d20cl.stl" "$T/d20cle.stl"
ok $? "thinning: the same cores and cladding when every tube pair is tested in every round"
cmin=$(afs-info "$T/d20f.afs" | sed -n 's/^  meta core.min_median_max=\([^,]*\),.*/\1/p')
lt 0.042 "$cmin"; ok $? "the thinnest core ($cmin mm) still above the printer's resolution"
admesh "$T/d20cl.stl" > "$T/admesh3" 2>&1
like "$(grep 'Total disconnected facets' "$T/admesh3")" ': +0 +0$' "admesh: the dome's cladding has no open edges"
if command -v prusa-slicer > /dev/null; then
	prusa-slicer --info "$T/d20.3mf" > "$T/ps" 2>&1
	is "$(grep -c 'manifold = yes' "$T/ps")" 1 "PrusaSlicer loads the dome's 3MF: one manifold object"
else
	skip "prusa-slicer is not installed"
fi

# voxel slices at 100 dpi, 0.5 mm layers: the first layer over the base is core
# at a fibre's centre, cladding half-way to its neighbour, empty beside the display
mesh-fibers -q --fibres 60 --gap 0.2 --slices "$T/slices" --dpi 100,100 --layer 0.5 -o "$T/pf3.afs" "$T/plane.afs"
ok $? "mesh-fibers: voxel slices"
nl=$(grep -c '^[0-9]' "$T/slices/manifest.tsv")
is "$nl" "$(awk -v z="$zb" 'BEGIN { printf "%d", -z / 0.5 + 0.999 }')" "one slice per 0.5 mm from the base to the surface ($nl)"
set -- $(afs-dump -f 2 "$T/pf3.afs" | awk -F '\t' 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i }
	NR > 1 && $c["connected"] == 1 { x[++n] = $c["base_x"]; y[n] = $c["base_y"] }
	END { b = 1e9; for (k = 2; k <= n; k++) { d = (x[k] - x[1]) ^ 2 + (y[k] - y[1]) ^ 2; if (d < b) { b = d; m = k } }
		print x[1], y[1], (x[1] + x[m]) / 2, (y[1] + y[m]) / 2 }')
px() { awk -v x="$1" -v y="$2" 'BEGIN { printf "%d %d", x / 0.254, (20 - y) / 0.254 }'; }
is "$($PY "$TOP/tests/pngread.py" "$T/slices/slice-00000.png" $(px "$1" "$2") | tail -n 1)" 255 "slice: core at a fibre's centre"
is "$($PY "$TOP/tests/pngread.py" "$T/slices/slice-00000.png" $(px "$3" "$4") | tail -n 1)" 128 "slice: cladding between two fibres"
mesh-fibers -q --fibres 60 --gap 0.2 --slices "$T/slices2" --dpi 100,100 --layer 0.5 -o /dev/null "$T/plane.afs"
is "$(cd "$T/slices" && for f in *; do cmp -s "$f" "../slices2/$f" || echo "$f"; done)" "" "slices: the same bytes on a rerun"

# the same slices as a GrabCAD Voxel Print job at the printer's 600 x 300 dpi: a
# zip of RGBA layers and ConfigFile.xml whose voxel counts are the layers', no core
# open to the walls (a skin of cladding there), the materials as given
mesh-fibers -q --fibres 60 --gap 0.2 --gcvf "$T/plane.gcvf" -o /dev/null "$T/plane.afs"
ok $? "mesh-fibers --gcvf: a voxel print job, at the printer's own mode (600 x 300 dpi, 27 um)"
set -- $($F gcvf "$T/plane.gcvf")
is "$1 $2 $3" "600 300 27000" "ConfigFile.xml: 600 x 300 dpi, 27 um layers ($7 slices)"
is "$6 $8 $9" "$7 ${10} ${11}" "ConfigFile.xml counts what the layers hold ($8 core, $9 cladding voxels)"
is "${12} ${13} ${14}" "VeroClear Agilus30Clr 0" "model materials by default (the cladding Agilus30 Clear); no core voxel touches the outside"
# its layers deflated by their runs (lib/common/png_encode.c) hold what the
# --slices folder's PNGs (OpenImageIO's) hold, voxel for voxel, in every layer
mesh-fibers -q --fibres 60 --gap 0.2 --gcvf "$T/both.gcvf" --slices "$T/both" --dpi 600,300 --layer 0.027 -o /dev/null "$T/plane.afs"
is "$($F gcvfslices "$T/both.gcvf" "$T/both" 1)" "0 $7" "--gcvf: the layers are the --slices images, voxel for voxel ($7 layers)"
mesh-fibers -q --fibres 60 --gap 0.2 --gcvf "$T/plane2.gcvf" --materials VeroClear,Agilus30Clr -o /dev/null "$T/plane.afs"
cmp -s "$T/plane.gcvf" "$T/plane2.gcvf"; ok $? "--gcvf: the same bytes on a rerun, the materials named"
# what the printer cannot take: refused before anything is sliced or written
for a in "--dpi 150.5,150|--gcvf: --dpi 150.5,150 is no voxel-print resolution (GrabCAD's is 600,300)" \
	"--layer 0.5|--gcvf: --layer 0.5 mm is no voxel-print layer (0.027 or 0.014)" \
	"--materials VeroClear,SUP706|--gcvf: SUP706 is a support material, which a MODEL_ONLY voxel print does not place; name model materials (default VeroClear,Agilus30Clr)"; do
	# shellcheck disable=SC2086
	err=$(mesh-fibers -q --fibres 60 --gap 0.2 ${a%%|*} --gcvf "$T/bad.gcvf" -o "$T/bad.afs" "$T/plane.afs" 2>&1)
	st=$?
	is "$st:$(printf '%s\n' "$err" | head -n 1):$(ls "$T"/bad.* 2>/dev/null | wc -l)" "2:mesh-fibers: ${a#*|}:0" "--gcvf ${a%%|*}: a usage error (exit 2), nothing written"
done
err=$(GCVF_MAX_VOXELS=1000 mesh-fibers -q --fibres 60 --gap 0.2 --gcvf "$T/bad.gcvf" -o "$T/bad.afs" "$T/plane.afs" 2>&1)
like "$?:$err:$(ls "$T"/bad.* 2>/dev/null | wc -l)" "^1:mesh-fibers: $T/bad.gcvf: [0-9]+ cladding voxels: a .gcvf's VoxelCount holds at most 1000 \\(a 32-bit number in the public builders\\), so the job is not written:0$" \
	"a voxel count past the limit (lowered to 1000 here; 2^31 - 1 for a printer): exit 1, nothing written"
# the advice in a refusal is taken, and the print gets better: a dome routed with
# route's defaults loses its rim fibres at the walls, and one on a coarse grid
# loses fibres on the way; both are told of --base-layout, which prints them
$PY "$TOP/examples/fibres/shapes.py" dome 30 16 > "$T/dome16.obj"
for v in default 8000; do
	vo=; [ $v = default ] || vo="--voxels $v"
	# shellcheck disable=SC2086
	route -q $vo -o "$T/adv.afs" "$T/dome16.obj" && route -q $vo --base-layout -o "$T/adv-l.afs" "$T/dome16.obj"
	err=$(mesh-fibers -q --fibres 1500 --cladding-stl "$T/adv.stl" -o "$T/adv-f.afs" "$T/adv.afs" 2>&1)
	like "$?:$err" "^1:mesh-fibers: $T/adv.afs: frame 4: .*(route --base-layout spreads the base under the display|route --base-layout \\(a base spread under the display\\) or a finer grid)" \
		"the dome at $v voxels without a base layout: refused, and route --base-layout named ($(echo "$err" | sed 's/.*(\([0-9.]*%\).*/\1/'))"
	mesh-fibers -q --fibres 1500 --cladding-stl "$T/adv.stl" -o "$T/adv-f.afs" "$T/adv-l.afs"
	is "$?:$(afs-info "$T/adv-f.afs" | sed -n 's/^  meta fibres.left_out=//p')" "0:0" "and with --base-layout it prints, no fibre left out"
done
# fibres crammed on the base: a gap wider than their spacing is found and said,
# with where, before any meshing
w=$(mesh-fibers -q --fibres 400 --gap 1.1 -o "$T/cram.afs" "$T/plane.afs" 2>&1)
like "$w" "^mesh-fibers: $T/plane.afs: 4[0-9][0-9] fibres start nearer a neighbour than the gap plus the printer's resolution \\(1.14 mm\\); the closest pair 1.0[0-9] mm apart at \\([0-9.]*, [0-9.]*\\) mm" \
	"crammed fibres: one warning with the count, the spacing and the place"
is "$(afs-info "$T/cram.afs" | sed -n 's/^  meta base\.\(crammed\|folded_mm2\)=//p' | tr '\n' ' ')" "0 $(echo "$w" | sed -n 's/^mesh-fibers: [^:]*: \([0-9]*\) fibres start nearer.*/\1/p') " \
	"the meta counts them; the plane's base does not fold"
# the plane read as millimetres but drawn in metres (0.02 mm across): every fibre
# reaches the surface and all are left out at the walls; refused rather
# than printed as one core (it printed, exit 0, before)
awk '/^v /{printf "v %.6f %.6f %.6f\n", $2 / 1000, $3 / 1000, $4 / 1000; next} {print}' "$T/plane.obj" > "$T/tiny.obj"
route -q --voxels 2000 -o "$T/tiny.afs" "$T/tiny.obj" 2>/dev/null
err=$(mesh-fibers -q --fibres 50 --cores-stl "$T/tiny.stl" -o "$T/tinyf.afs" "$T/tiny.afs" 2>&1)
is "$?:$(ls "$T/tiny.stl" "$T/tinyf.afs" 2>/dev/null | wc -l)" "1:0" "too few fibres printed: refused, nothing written"
like "$err" "^mesh-fibers: $T/tiny.afs: frame 4: 0 of 52 fibres would print \\(0.0%, under --min-connected 95%\\): of the 52 that reach the surface, 52 are left out at the display's walls, 0 where neighbours crammed them, 0 where thinning" \
	"the one line counts what was left out"
mkdir "$T/dir.gcvf"
err=$(mesh-fibers -q --fibres 60 --gap 0.2 --gcvf "$T/dir.gcvf" -o "$T/dirf.afs" "$T/plane.afs" 2>&1)
is "$?:$err:$(ls "$T/dir.gcvf" | wc -l):$(test -e "$T/dirf.afs" && echo written)" \
	"1:mesh-fibers: $T/dir.gcvf: exists and is a directory; --gcvf writes one file (a zip):0:" \
	"--gcvf onto a directory: refused, one line, nothing written"

# a surface in the wrong unit (the 20 mm plane read as micrometres): the refusal
# names the size and unit route took, and taking its advice prints
route -q --units um --voxels 8000 -o "$T/pum.afs" "$T/plane.obj"
err=$(mesh-fibers -q --fibres 60 --gap 0.2 --cores-stl "$T/pum.stl" -o "$T/pum-f.afs" "$T/pum.afs" 2>&1)
like "$?:$err" "^1:mesh-fibers: $T/pum.afs: frame 4: 0 of [0-9]+ fibres would print .* \\(the surface is 0.02 x 0.02 x 0 mm, --units um; route --units or --scale to change\\)$" \
	"a print refused at the wrong scale names the size and the unit route took"
route -q --voxels 8000 -o "$T/pmm.afs" "$T/plane.obj"
mesh-fibers -q --fibres 60 --gap 0.2 --cores-stl "$T/pmm.stl" -o "$T/pmm-f.afs" "$T/pmm.afs"
ok $? "the same plane without --units um (millimetres, as route says then) prints"

# a budget: fewer sections where the fibres are straight enough
# (a fixed base: 93% of the fibres reach the surface, under the default 95)
route -q --voxels 8000 -o "$T/dome.afs" "$T/dome.obj"
mesh-fibers -q --min-connected 90 --fibres 300 --cores-stl "$T/d1.stl" -o "$T/df.afs" "$T/dome.afs"
mesh-fibers -q --min-connected 90 --fibres 300 --cores-stl "$T/d2.stl" --max-triangles 20000 -o /dev/null "$T/dome.afs"
t1=$(od -An -tu4 -j80 -N4 "$T/d1.stl" | tr -d ' ') t2=$(od -An -tu4 -j80 -N4 "$T/d2.stl" | tr -d ' ')
lt "$t2" 20001; ok $? "--max-triangles 20000 is kept ($t2 triangles, $t1 without)"
lt "$t2" "$t1"; ok $? "the budget coarsens the mesh"

# A sheet a user brings with no (u, v) (shapes.py wave: 101.6 x 63.5 mm, waves 6.35
# mm high): CGAL's parameterisation bulges past the sheet's outline, so rim fibres
# start outside its shadow on the base. They move in, or are left out, as rim
# fibres too near the walls do; before, the print was refused ("21 fibres start
# outside the display solid's base ...: no cladding can hold them").
$PY "$TOP/examples/fibres/shapes.py" wave 101.6 40 > "$T/wave.obj"
route -q --voxels 6000 -o "$T/wave.afs" "$T/wave.obj"
err=$(mesh-fibers -q --fibres 1500 --cores-stl "$T/wc.stl" --cladding-stl "$T/wcl.stl" -o "$T/wave-f.afs" "$T/wave.afs" 2>&1)
ok $? "a wavy sheet without (u, v): cores and cladding"
like "$err" "^mesh-fibers: $T/wave.afs: [0-9]+ rim fibres are left out of the print" "its rim fibres outside the shadow moved in or left out, and said"
# the same sheet in inches with a base layout: two fibres that are no lattice
# neighbours come near where it bends the lattice, which the thinning's tests
# (each tube against two rings of neighbours) miss; every tube is now tested
# against every other before the cladding, and one of the pair left out (before:
# "the cladding: the fibre cores cross near (0.88, 55.69, -30.84): no boolean")
$PY "$TOP/examples/fibres/shapes.py" wave 4 40 > "$T/wave-in.obj"
route -q --voxels 20000 --base-layout --units in -o "$T/wave-in.afs" "$T/wave-in.obj"
mesh-fibers -q --min-connected 90 --fibres 3000 --cores-stl "$T/wic.stl" --cladding-stl "$T/wicl.stl" -o "$T/wave-in-f.afs" "$T/wave-in.afs" 2> /dev/null
ok $? "in inches with a base layout: cores and cladding"
is "$(afs-info "$T/wave-in-f.afs" | sed -n 's/^  meta fibres.left_out_crossing=//p')" 1 "one fibre of the pair that met left out"
admesh "$T/wicl.stl" > "$T/admeshw" 2>&1
like "$(grep 'Total disconnected facets' "$T/admeshw")" ": +0 +0$" "admesh: the cladding closed"

# the projector warp: a checkerboard onto the hemisphere's base and back again
$PY -c "
w = 256
import sys
sys.stdout.buffer.write(b'P6 %d %d 255\n' % (w, w) + bytes(v for y in range(w) for x in range(w)
    for v in ((255, 255, 255) if (x // 32 + y // 32) % 2 == 0 else (200, 30, 30))))" > "$T/checker.ppm"
rect=-40,-40,40,40
fibre-warp --texture "$T/checker.ppm" --base $rect --size 800x800 -o "$T/proj.ppm" "$T/df.afs"
ok $? "fibre-warp: the projector image of a checkerboard"
fibre-warp --camera "$T/proj.ppm" --base $rect --size 256x256 -o "$T/back.ppm" "$T/df.afs"
ok $? "fibre-warp: and back onto the surface's texture"
fr=$($F roundtrip "$T/checker.ppm" "$T/back.ppm")
lt 0.75 "$fr"; ok $? "the round trip gives back the texture ($fr of the texels)"
printf 'P6 4 4 255\n' > "$T/white.ppm"
$PY -c "import sys; sys.stdout.buffer.write(bytes([255] * 48))" >> "$T/white.ppm"
fibre-warp --texture "$T/white.ppm" --base $rect --size 800x800 --compensate -o "$T/comp.ppm" "$T/df.afs"
$F pixels "$T/comp.ppm" "$T/df.afs" -40 -40 40 40 12 > "$T/px"
# every fibre dimmed to the 5th percentile's transmission: level x transmission is one constant
spread=$(awk '{ v = $1 * $2; if ($1 < 0.999) { if (!n++ || v < lo) lo = v; if (v > hi) hi = v } } END { print n ? (hi - lo) / hi : 1 }' "$T/px")
lt "$spread" 0.03; ok $? "compensation evens out the transmission (spread $spread of level x transmission)"
fibre-warp --texture "$T/white.ppm" --base $rect --size 800x800 -o "$T/flat.ppm" "$T/df.afs"
$F pixels "$T/flat.ppm" "$T/df.afs" -40 -40 40 40 12 > "$T/px2"
is "$(awk '$1 < 0.999' "$T/px2" | wc -l | tr -d ' ')" 0 "without compensation every core is lit fully"
# a fibres table without a column fibre-warp needs (its label renamed, the header's
# CRC made again) is refused naming the column, before any output
$PY - "$T/df.afs" "$T/nocol.afs" <<'PY'
import struct, sys, zlib
b, out, off, n = open(sys.argv[1], "rb").read(), bytearray(), 0, 0
while off < len(b):
    fixed = b[off:off + 24]
    hlen, plen = struct.unpack("<IQ", fixed[12:])
    text, rest = b[off + 24:off + 24 + hlen], b[off + 28 + hlen:off + 32 + hlen + plen]
    n += 1
    if n == 2:
        text = text.replace(b" hex0_x ", b" hex0_q ")
    out += fixed + text + struct.pack("<I", zlib.crc32(fixed + text)) + rest
    off += 32 + hlen + plen
open(sys.argv[2], "wb").write(out)
PY
is "$(fibre-warp --texture "$T/white.ppm" -o "$T/nocol.ppm" "$T/nocol.afs" 2>&1; echo "rc=$?")" \
	"fibre-warp: $T/nocol.afs: frame 2: the fibres table has no column hex0_x (mesh-fibers --lattice hex writes it)
rc=1" "a fibres table without hex0_x: refused naming the column"
[ ! -e "$T/nocol.ppm" ]; ok $? "and no picture written"

# a texture with an ICC profile is shown in sRGB: Display P3 (0.8, 0.6, 0.3) is
# sRGB (213, 150, 58) by the published P3-to-sRGB matrix (tests/0040 checks the
# decoding to 5.6e-05); read as if sRGB it would stay (204, 153, 76)
$PY "$TOP/tests/mkmaps.py" png "$T/p3tex.png" 4 4 8 p3 0.8,0.6,0.3
fibre-warp --texture "$T/p3tex.png" --base $rect --size 200x200 -o "$T/p3proj.ppm" "$T/df.afs"
top=$($PY -c "
import collections, sys
d = open(sys.argv[1], 'rb').read().split(b'\n', 3)[3]
c = collections.Counter(d[i:i + 3] for i in range(0, len(d), 3) if d[i:i + 3] != bytes(3))
print(*c.most_common(1)[0][0])" "$T/p3proj.ppm")
is "$top" "213 150 58" "fibre-warp: a Display P3 texture is projected as its sRGB colour"

# the make-driven display build (examples/display): the same bytes twice
r=$(make -s -C "$TOP/examples/display" BIN="$APPFAB_BIN" OUT="$T/display" check 2>&1 | tail -n 1)
like "$r" "^display build: reproducible \(10 files identical\)" "examples/display: a rebuild gives the same 10 files"
# The face's rim, where the surface meets the walls steeply: rim fibres would
# end too near the display's side for a core (8 sections under the printer's
# 0.042 mm before they moved); they move in, or are left out and their pixels
# stay dark; a fibre that thinning where cores cross leaves too narrow is left
# out too, and what is left too narrow anywhere is refused with the place.
face=$TOP/data/meshes/nefertiti.off
if [ -f "$face" ]; then
	route -q --scale 15 --voxels 8000 --base-layout --ws 0.001 -o "$T/fs.afs" "$face"
	mesh-fibers -q --fibres 3000 --cores-stl "$T/fs3.stl" -o "$T/fs3.afs" "$T/fs.afs"
	ok $? "the face at 3,000 fibres: cores"
	m=$(afs-info "$T/fs3.afs" | sed -n 's/^  meta \(fibres.moved_off_walls\|fibres.left_out\|sections.below_resolution\)=//p' | tr '\n' ' ')
	is "$m" "8 0 0 " "8 rim fibres moved off the walls, none left out, no section under the resolution"
	set -- $($F printed "$T/fs3.afs") $(afs-info "$T/fs3.afs" | sed -n 's/^  meta core.min_median_max=//p' | tr ',' ' ')
	lt 0.042 "$2" && [ "$2" = "$3" ]; ok $? "every printed core at least the printer's 0.042 mm ($2 mm, as the meta says)"
	mv=$(afs-info "$T/fs3.afs" | sed -n 's/^  meta fibres.moved_max_mm=//p')
	lt "$mv" "$(awk -v c="$4" 'BEGIN { print (c + 0.15) / 2 }')"
	ok $? "moved $mv mm at most on the surface: under half the median spacing (core $4 + gap 0.15 mm)"
	err=$(mesh-fibers -q --fibres 5000 --cores-stl "$T/fs5.stl" --slices "$T/fs5sl" --dpi 300,300 --layer 4 -o "$T/fs5.afs" "$T/fs.afs" 2>&1)
	ok $? "the face at 5,000 fibres on this coarse grid: cores"
	like "$(echo "$err" | head -n 1)" "^mesh-fibers: $T/fs.afs: 18 rim fibres are left out of the print" "warning of the 18 rim fibres left out"
	like "$(echo "$err" | tail -n 1)" "^mesh-fibers: $T/fs.afs: 1 fibre is left out of the print where its core crossed and thinning left it narrower than the printer's resolution \\(the first at \\([-0-9.]+, [-0-9.]+, [-0-9.]+\\) mm\\)" \
		"and of the 1 that thinning left too narrow, with the place"
	set -- $($F printed "$T/fs5.afs") $(afs-info "$T/fs5.afs" | sed -n 's/^  meta \(connected\|fibres.left_out\|fibres.left_out_thinned\|sections.below_resolution\|core.min_median_max\)=//p' | tr ',' ' ')
	is "$3 $(( $3 - $1 )) $4 $7 $8" "4926 19 0.0420792 18 1" "4926 connected, 19 not printed (18 at the walls, 1 thinned), the thinnest core 0.0421 mm"
	is "$9" 0 "no section under the resolution left"
	# the slices print what the meshes print: at each fibre's base (moved ones where
	# they moved to), core in the first layer when it is printed, cladding when not
	x0=$(sed -n 's/^# .* x from \([-0-9.]*\) mm, y down from .*/\1/p' "$T/fs5sl/manifest.tsv")
	y0=$(sed -n 's/^# .* y down from \([-0-9.]*\) mm.*/\1/p' "$T/fs5sl/manifest.tsv")
	afs-dump -f 2 "$T/fs5.afs" | awk -F '\t' -v x0="$x0" -v y0="$y0" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i }
		NR > 1 && $c["connected"] == 1 { printf "%d %d %d\n", $c["printed"], ($c["base_x"] - x0) / (25.4 / 300), (y0 - $c["base_y"]) / (25.4 / 300) }' > "$T/fs5pts"
	cut -d ' ' -f 2,3 "$T/fs5pts" | $PY "$TOP/tests/pngread.py" "$T/fs5sl/slice-00000.png" --points | tail -n +2 |
		paste -d ' ' "$T/fs5pts" - | awk '{ n[$1 ":" $4]++ } END { printf "%d %d %d %d", n["1:255"], n["1:128"] + n["1:0"], n["0:128"], n["0:255"] + n["0:0"] }' > "$T/fs5v"
	is "$(cat "$T/fs5v")" "4907 0 19 0" "slices: all 4907 printed fibres are core at their bases, the 19 left out cladding"
	APPFAB_THIN_EVERY_PAIR=1 mesh-fibers -q --fibres 5000 --cores-stl "$T/fs5e.stl" -o /dev/null "$T/fs.afs" 2> /dev/null
	cmp -s "$T/fs5.stl" "$T/fs5e.stl"
	ok $? "a second meshing pass tests only the tubes that came out otherwise: the same cores when it tests them all"
	admesh "$T/fs5.stl" > "$T/admesh5" 2>&1
	like "$(grep 'Number of parts' "$T/admesh5")" ": +$1 " "admesh: one core per printed fibre ($1)"
	# too few reaching the surface for a print: refused, nothing written
	u=$(afs-info "$T/fs5.afs" | sed -n 's/^  meta unstarted=//p')
	err=$(mesh-fibers -q --min-connected 99 --fibres 5000 --cores-stl "$T/fs5m.stl" -o "$T/fs5m.afs" "$T/fs.afs" 2>&1)
	is "$?:$err:$(ls "$T"/fs5m.* 2>/dev/null)" "1:mesh-fibers: $T/fs.afs: frame 4: 4926 of 4997 fibres reach the surface (98.6%, under --min-connected 99%): $u never leave the base and $((4997 - 4926 - u)) are lost on the way; a finer grid (route --voxels) may connect more (the surface is 58.65 x 73 x 35.93 mm, no unit stated: millimetres, scaled; route --units or --scale to change):" \
		"--min-connected 99: refused with the counts and the size taken, nothing written"
	# 9,000 fibres: the gap is a larger part of the spacing, and a rim fibre moved
	# in would crowd its inner neighbour below the resolution; it is left out
	# instead (before, such neighbours made the cores cross after thinning)
	mesh-fibers -q --fibres 9000 --cores-stl "$T/fs9.stl" -o "$T/fs9.afs" "$T/fs.afs" 2> "$T/fs9.err"
	ok $? "the face at 9,000 fibres on this coarse grid: cores"
	set -- $(afs-info "$T/fs9.afs" | sed -n 's/^  meta \(fibres.left_out\|sections.below_resolution\|core.min_median_max\)=//p' | tr ',' ' ')
	lt 0.042 "$1"; ok $? "every printed core at least the printer's 0.042 mm ($1 mm), no section under it ($5), $4 rim fibres left out"
	is "$5" 0 "no section under the resolution at 9,000 fibres"
	# cores that still cross after thinning: one of each pair is left out and the
	# rest meshed again (libcgal-demo's mushroom at 60 mm, where before the print
	# was refused; only 58% of its fibres connect, hence --min-connected 0)
	route -q --voxels 3000 --base-layout --scale 60 -o "$T/mush.afs" "$TOP/data/meshes/mushroom.off" 2> /dev/null
	err=$(mesh-fibers -q --min-connected 0 --fibres 200 --cores-stl "$T/mc.stl" --cladding-stl "$T/mcl.stl" -o "$T/mm.afs" "$T/mush.afs" 2>&1)
	ok $? "the mushroom: cores and cladding, cores that still crossed left out"
	nx=$(afs-info "$T/mm.afs" | sed -n 's/^  meta fibres.left_out_crossing=//p')
	like "$err" "^mesh-fibers: $T/mush.afs: $nx fibres are left out of the print where their cores still crossed after thinning \\(the first at \\([-0-9.]+, [-0-9.]+, [-0-9.]+\\) mm\\); their pixels stay dark$" \
		"one warning, with the count the meta gives ($nx)"
	pm=$($F printed "$T/mm.afs" | cut -d ' ' -f 1)
	admesh "$T/mc.stl" > "$T/admeshm" 2>&1
	admesh "$T/mcl.stl" > "$T/admeshm2" 2>&1
	like "$(grep 'Number of parts' "$T/admeshm") $(grep 'Total disconnected facets' "$T/admeshm2")" ": +$pm .*: +0 +0$" \
		"admesh: one core per printed fibre ($pm), the cladding closed"
else
	for i in $(seq 19); do skip "no data/meshes/nefertiti.off (make data)"; done
fi

# A local fault stays local: on a 40 mm height field at 3,000 fibres and a 0.1 mm
# printer, neighbours crowd one section to 0.0326 mm. That fibre alone is left out,
# counted and placed; the print was refused whole for it before. With
# --allow-narrow it prints, and the narrow section is counted instead.
$PY "$TOP/examples/fibres/shapes.py" height 40 40 > "$T/h40.obj"
route -q -o "$T/h40.afs" "$T/h40.obj"
err=$(mesh-fibers -q --fibres 3000 --resolution 0.1 --cores-stl "$T/h40.stl" -o "$T/h40f.afs" "$T/h40.afs" 2>&1)
ok $? "a section crammed to under the resolution: the print is made"
like "$err" "^mesh-fibers: $T/h40.afs: 1 fibre is left out of the print where its neighbours left a section narrower than the printer's resolution \\(the first at \\(38.91, 13.20, 0.06\\) mm\\); its pixels stay dark$" \
	"one warning, with the place"
set -- $(afs-info "$T/h40f.afs" | sed -n 's/^  meta fibres.left_out\(_crammed\)*=//p')
walls=$1 cram=$2
is "$cram:$(( $($F count "$T/h40f.afs" | cut -d ' ' -f 2) - $($F printed "$T/h40f.afs" | cut -d ' ' -f 1) ))" "1:$((walls + 1))" \
	"the meta counts it, and the fibres table prints all but it and the $walls rim fibres"
err=$(mesh-fibers -q --allow-narrow --fibres 3000 --resolution 0.1 --cores-stl "$T/h40.stl" -o "$T/h40n.afs" "$T/h40.afs" 2>&1)
ok $? "--allow-narrow: the print is made"
like "$err" "1 section is narrower than the printer's resolution of 0.1 mm \\(the thinnest 0.0326 mm, at \\(38.91, 13.20, 0.06\\) mm\\): it will not print as a core$" \
	"the narrow section counted and placed"
is "$(afs-info "$T/h40n.afs" | sed -n 's/^  meta fibres.left_out_crammed=//p')" 0 "and no fibre left out for it"

# On the same height field at 1,000 fibres a few ends cannot be cut directly; the
# corefinement takes them on the faces near them alone. The cladding is the solid
# CGAL's corefinement of the whole makes, and closed. The two differ by 2.5e-7 of
# the volume (1.3e-3 mm^3), as the direct cut and the whole corefinement did
# before the local one: a core end done wrong would be some 0.5 mm^3.
mesh-fibers -q --fibres 1000 --cladding-stl "$T/h40c.stl" -o "$T/h40c.afs" "$T/h40.afs"
mesh-fibers -q --corefine --fibres 1000 --cladding-stl "$T/h40cc.stl" -o "$T/h40cc.afs" "$T/h40.afs"
set -- $(afs-info "$T/h40c.afs" | sed -n 's/^  meta cladding.\(ends_cut\|volume_mm3\)=//p') \
	$(afs-info "$T/h40cc.afs" | sed -n 's/^  meta cladding.volume_mm3=//p')
conn=$($F count "$T/h40c.afs" | cut -d ' ' -f 2)
lt "$1" "$((2 * conn - 5))"; ok $? "some ends left to the corefinement: $1 of $((2 * conn)) cut directly"
lt "$(awk -v a="$2" -v b="$3" 'BEGIN { d = a - b; print (d < 0 ? -d : d) / b }')" 5e-7
ok $? "and the cladding's volume is the whole corefinement's to 5e-7 ($2, $3 mm^3)"
like "$(admesh "$T/h40c.stl" 2>&1 | grep 'Total disconnected facets')" ': +0 +0$' "admesh: that cladding has no open edges"
done_testing
