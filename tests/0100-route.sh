#!/bin/sh
# route and mesh-fibers: the cases of issue 5 (thesis 4.4), checked against what
# the geometry says the answer must be.
. "$(dirname "$0")/lib.sh"
F="$PY $TOP/tests/fibres.py"
S="$PY $TOP/examples/fibres/shapes.py"
meta() { afs-info "$1" | sed -n "s/^  meta $2=//p" | head -n 1; }
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }
$S plane 20 10 > "$T/plane.obj"
$S turn 20 10 > "$T/turn.obj"
$S dome 30 12 > "$T/dome.obj"
$S dome 30 12 in > "$T/dome-in.obj"

# A plane over a parallel base with identity (u, v): u = x/W exactly, fibres
# straight, arriving at 0 degrees, with the straight-fibre transmission.
route --voxels 8000 -o "$T/plane.afs" "$T/plane.obj"
ok $? "route: plane"
for f in u v; do
	lt "$(meta "$T/plane.afs" feasibility.$f)" 1e-8; ok $? "plane: constraints on $f met to 1e-8 ($(meta "$T/plane.afs" feasibility.$f))"
	lt "$(meta "$T/plane.afs" kkt.$f)" 1e-8; ok $? "plane: KKT residual of $f below 1e-8 ($(meta "$T/plane.afs" kkt.$f))"
done
lt "$($F linear "$T/plane.afs" 20)" 1e-8; ok $? "plane: the fields are (x, y)/W to 1e-8"
mesh-fibers -q --fibres 400 -o "$T/plane-f.afs" "$T/plane.afs"
set -- $($F count "$T/plane-f.afs")
is "$2" "$1" "plane: all $1 fibres reach the surface"
lt "$($F stat "$T/plane-f.afs" max_curvature max)" 1e-6; ok $? "plane: zero curvature"
lt "$($F stat "$T/plane-f.afs" arrival_deg max)" 1e-4; ok $? "plane: fibres arrive along the normal"
lt "$($F stat "$T/plane-f.afs" drift max)" 1e-6; ok $? "plane: each fibre ends where its (u, v) says"
gap=$(afs-info "$T/plane.afs" | sed -n 's/^  meta base.z=-//p')
near "$($F stat "$T/plane-f.afs" transmission median)" "$(awk -v g="$gap" 'BEGIN { print exp(-0.37 * g / 10) }')" 1e-6 \
	"plane: transmission of a straight fibre is exp(-0.37 L)"

# Compression two ways: areal (fibres per unit area, over the surface's mean
# parameter density) and the thesis's per field (|grad u|, |grad v|: fibres per
# unit length, 4.4.2). The plane: both 1. Its (u, v) stretched to (x/W, 2y/W):
# still 1 per area, but sqrt(2) along y.
is "$($F stat "$T/plane-f.afs" max_compression min) $($F stat "$T/plane-f.afs" max_compression_linear max)" "1 1" \
	"plane: compression 1 per area and per field"
awk '/^vt / { $3 = 2 * $3 } { print }' "$T/plane.obj" > "$T/plane2.obj"
route --voxels 8000 -o "$T/plane2.afs" "$T/plane2.obj" && mesh-fibers -q --fibres 200 -o "$T/plane2-f.afs" "$T/plane2.afs"
near "$($F stat "$T/plane2-f.afs" max_compression median)" 1 1e-6 "stretched plane: areal compression 1"
near "$($F stat "$T/plane2-f.afs" max_compression_linear median)" 1.41421356 1e-5 "stretched plane: per field, sqrt(2) (the v lines twice as dense)"

# A 90-degree turn (Figure 4.9): fibres leave the base upwards and meet the
# standing square along +x.
route --voxels 10000 --axis +z --base-affine 0,0,0.05,0,-0.05,0 -o "$T/turn.afs" "$T/turn.obj"
ok $? "route: 90-degree turn"
mesh-fibers -q --fibres 400 -o "$T/turn-f.afs" "$T/turn.afs"
set -- $($F count "$T/turn-f.afs")
lt "$(($1 * 9 / 10))" "$2"; ok $? "turn: over 90% of fibres connect ($2 of $1)"
set -- $($F ends "$T/turn-f.afs")
lt 0.99 "$1"; ok $? "turn: fibres leave the base along +z ($1)"
lt 0.99 "$2"; ok $? "turn: fibres arrive along +x ($2)"
lt "$($F stat "$T/turn-f.afs" arrival_deg median)" 5; ok $? "turn: median arrival angle under 5 degrees"

# STL, a triangle soup (every corner repeated, no (u, v)), as CAD writes meshes:
# its corners are merged, so it routes as the same mesh without (u, v) does
grep -v '^vt' "$T/dome.obj" | sed 's#/[0-9]*##g' > "$T/dome-novt.obj"
$F stl "$T/dome.obj" "$T/dome-a.stl" ascii && $F stl "$T/dome.obj" "$T/dome-b.stl" binary
for m in dome-novt.obj dome-a.stl dome-b.stl; do route -q --voxels 6000 -o "$T/$m.afs" "$T/$m" || break; done
ok $? "route: the hemisphere as OBJ without (u, v), ASCII STL and binary STL"
is "$($F diff "$T/dome-novt.obj.afs" "$T/dome-a.stl.afs")" 0 "ASCII STL (17 digits): the same fields"
d=$($F diff "$T/dome-novt.obj.afs" "$T/dome-b.stl.afs")
lt "$d" 1e-6; ok $? "binary STL (float32 corners, 30 mm dome): fields within 1e-6 ($d)"
head -c 1000 "$T/dome-b.stl" > "$T/cut-b.stl"; { head -n 4 "$T/dome-a.stl"; echo 'vertex 1 0'; } > "$T/cut-a.stl"
for m in cut-b cut-a; do
	err=$(route -q --voxels 3000 -o "$T/$m.afs" "$T/$m.stl" 2>&1)
	like "$?:$([ -e "$T/$m.afs" ] && echo written):$err" "^1::route: $T/$m.stl: not a readable mesh \\((CGAL could not parse it|no whole face)\\)$" "$m: a cut-off STL: exit 1, said, nothing written"
done
is "$(afs-info "$T/dome-b.stl.afs" | awk '/table f64 row=[0-9]+ x col=8/ { sub(/.*row=/, ""); print $1; exit }')" "$(grep -c '^v ' "$T/dome.obj")" "and the soup's corners merge into the mesh's vertices"

# Hemispheres looking out and in (Figure 4.14); base layout straightens them.
route --voxels 12000 -o "$T/dome.afs" "$T/dome.obj" && route --voxels 12000 --base-layout -o "$T/dome-l.afs" "$T/dome.obj"
ok $? "route: outward hemisphere, fixed base and base layout"
mesh-fibers -q --fibres 600 -o "$T/dome-f.afs" "$T/dome.afs" && mesh-fibers -q --fibres 600 -o "$T/dome-lf.afs" "$T/dome-l.afs"
for v in dome-f dome-lf; do
	set -- $($F count "$T/$v.afs")
	lt "$(($1 * 9 / 10))" "$2"; ok $? "$v: over 90% of fibres connect ($2 of $1)"
done
lt "$($F stat "$T/dome-lf.afs" max_curvature median)" "$($F stat "$T/dome-f.afs" max_curvature median)"
ok $? "outward hemisphere: base layout lowers the median max curvature"
route --voxels 12000 --room 15 --base-layout --ws 0.001 -o "$T/in.afs" "$T/dome-in.obj"
ok $? "route: inward-looking hemisphere with room and stretch prior"
mesh-fibers -q --fibres 600 -o "$T/in-f.afs" "$T/in.afs"
set -- $($F count "$T/in-f.afs")
lt "$(($1 * 98 / 100))" "$2"; ok $? "inward hemisphere: over 98% connect ($2 of $1)"
lt "$($F stat "$T/in-f.afs" arrival_deg median)" 5; ok $? "inward hemisphere: median arrival under 5 degrees"

# Weights in units of the surface (formats/route.md, Weights): the inward dome 20
# times larger, given in centimetres, with the same --ws, gives the same fibres
# scaled; without the prior its base runs off the grid; at twice the voxels the
# base and the curvature move by what the discretisation moves them.
$S dome 600 12 in > "$T/dome-in-big.obj"
route --voxels 12000 --room 300 --units cm --scale 0.1 --base-layout --ws 0.001 -o "$T/in20.afs" "$T/dome-in-big.obj" &&
	mesh-fibers -q --fibres 600 -o "$T/in20-f.afs" "$T/in20.afs"
set -- $($F scaled "$T/in-f.afs" "$T/in20-f.afs" 20)
lt "$1" 1e-6; ok $? "20 times the size, same --ws: base and hit points the same up to the scale ($1 of the base)"
near "$2" 1 1e-6 "20 times the size: median mean curvature 1/20 ($2)"
route --voxels 12000 --room 15 --base-layout -o "$T/in0.afs" "$T/dome-in.obj" && mesh-fibers -q --fibres 600 -o "$T/in0-f.afs" "$T/in0.afs"
set -- $($F count "$T/in0-f.afs")
lt "$2" "$(($1 / 4))"; ok $? "inward hemisphere without the stretch prior: under a quarter connect ($2 of $1)"
set -- $($F starts "$T/in0-f.afs") "$(meta "$T/in0-f.afs" unstarted)" "$(meta "$T/in0-f.afs" fibres)" "$(meta "$T/in0-f.afs" connected)"
lt 100 "$1"; ok $? "without the prior: the fibres whose base is off the grid never start ($1)"
is "$2 $4 $3" "-1 $1 $(($5 - $6 - $1))" "their transmission is -1, the meta counts them, and the lost ones apart ($3 start and are lost)"
route --voxels 24000 --room 15 --base-layout --ws 0.001 -o "$T/in2.afs" "$T/dome-in.obj" && mesh-fibers -q --fibres 600 -o "$T/in2-f.afs" "$T/in2.afs"
set -- $($F extent "$T/in-f.afs") $($F extent "$T/in2-f.afs")
near "$3" "$1" "$(awk -v a="$1" 'BEGIN { print 0.10 * a }')" "twice the voxels: the base's width within 10% ($1 and $3 mm)"
a=$($F stat "$T/in-f.afs" mean_curvature median) b=$($F stat "$T/in2-f.afs" mean_curvature median)
near "$b" "$a" "$(awk -v a="$a" 'BEGIN { print 0.06 * a }')" "twice the voxels: median mean curvature within 6% ($a and $b /mm)"
# the memory estimate before factoring against the peak the kernel saw
# (not under the sanitizer, whose shadow memory doubles the peak)
if [ "${APPFAB_BUILD%/san}" != "$APPFAB_BUILD" ]; then
	skip "the sanitizer build: its shadow memory is not route's"
elif [ -x /usr/bin/time ]; then
	/usr/bin/time -f 'peak %M' route -q --timing --voxels 20000 --base-layout -o "$T/mem.afs" "$T/dome.obj" 2> "$T/mem.log"
	set -- $(sed -n 's/.*memory estimate \([0-9]*\) MiB.*/\1/p; s/^peak //p' "$T/mem.log")
	r=$(awk -v e="$1" -v p="$2" 'BEGIN { printf "%.3f", p / 1024 / e }')
	lt "$r" 1.5 && lt 0.667 "$r"; ok $? "route's memory estimate is within 1.5x of the peak ($1 MiB against $(($2 / 1024)) MiB: $r)"
else
	skip "no /usr/bin/time (Debian's time package)"
fi
# the mesh's size: warned when read as millimetres and implausible, not when the units are given
w=$(route --voxels 3000 -o "$T/tiny.afs" "$T/dome-in.obj" 2>&1 >/dev/null; route --voxels 3000 --scale 0.01 -o "$T/tiny.afs" "$T/dome-in.obj" 2>&1)
like "$w" "^route: $T/dome-in.obj: read as 59.77 x 59.77 x 27.39 mm \\(no unit stated: millimetres\\); --units or --scale to change
route: $T/dome-in.obj: read as 0.5977 x 0.5977 x 0.2739 mm \\(no unit stated: millimetres, scaled\\); --units or --scale to change$" \
	"a 60 mm mesh, or one scaled by --scale: no size warning, and the size assumed stated"
$S dome 0.3 12 > "$T/small.obj"
w=$(route --voxels 3000 -o "$T/small.afs" "$T/small.obj" 2>&1)
is "$w" "route: $T/small.obj: the mesh is 0.598 mm across, read as millimetres: if it is in other units, give --units (um, mm, cm, m, in, ft) or --scale" \
	"a 0.598 mm mesh read as millimetres: warned with its size and the options"
w=$(route --voxels 3000 --units m -o "$T/small.afs" "$T/small.obj" 2>&1)
like "$?:$w" "^0:route: $T/small.obj: read as 59[0-9.]* x 59[0-9.]* x [0-9.]+ mm \\(--units m\\); --units or --scale to change$" "--units m: no warning; the size in mm stated"
# a 3MF says its unit: the same sheet drawn in inches is read as inches
$PY "$TOP/tests/fibres.py" 3mf "$T/plane.obj" "$T/plane-in.3mf" inch 0.03937007874015748
w=$(route --voxels 8000 -o "$T/plane3.afs" "$T/plane-in.3mf" 2>&1)
like "$?:$w" "^0:route: $T/plane-in.3mf: read as 20 x 20 x 0 mm \\(the 3MF file's unit, 25.4 mm\\); --units or --scale to change$" \
	"a 3MF in inches: read with its unit, the size stated in mm"
err=$(route --voxels 8000 -o "$T/x.afs" "$T/plane.obj.3mf" 2>&1)
is "$?:$err" "1:route: $T/plane.obj.3mf: cannot open: No such file or directory" "a missing 3MF: one line"
printf 'not a zip' > "$T/bad.3mf"
err=$(route --voxels 8000 -o "$T/x.afs" "$T/bad.3mf" 2>&1)
is "$?:$err" "1:route: $T/bad.3mf: not a readable 3MF file (lib3mf could not read it)" "a 3MF that is not one: one line"

# Triharmonic against thin-plate (Figure 4.10) on an S-bend: similar mean
# curvature, but thin-plate concentrates it.
for e in triharmonic thin-plate; do
	route --voxels 15000 --base-gap 20 --base-affine 0.5,0.05,0,0,0,0.05 --energy $e -o "$T/s-$e.afs" "$T/plane.obj" &&
		mesh-fibers -q --fibres 300 -o "$T/s-$e-f.afs" "$T/s-$e.afs"
	ok $? "route: S-bend, $e"
done
m3=$($F stat "$T/s-triharmonic-f.afs" mean_curvature median) m2=$($F stat "$T/s-thin-plate-f.afs" mean_curvature median)
near "$m2" "$m3" "$(awk -v a="$m3" 'BEGIN { print 0.15 * a }')" "S-bend: median mean curvature within 15% ($m2 against $m3)"
x3=$($F stat "$T/s-triharmonic-f.afs" max_curvature max) x2=$($F stat "$T/s-thin-plate-f.afs" max_curvature max)
lt "$(awk -v a="$x3" 'BEGIN { print 1.4 * a }')" "$x2"; ok $? "S-bend: thin-plate's max curvature is over 1.4x ($x2 against $x3)"
# the fibres guide quotes these four figures to three digits
readme=$(tr '\n' ' ' < "$TOP/examples/fibres/README.md" | sed 's/  */ /g')
set -- $(printf '%s' "$readme" | sed -n 's/.*similar median mean curvature (\([0-9.]*\) against \([0-9.]*\) \/mm) and a maximum curvature [0-9.]* times higher for thin-plate (\([0-9.]*\) against \([0-9.]*\) \/mm).*/\1 \2 \3 \4/p')
near "$m2" "${1:-x}" 0.00006 "README: S-bend median mean curvature, thin-plate ${1:-?}"
near "$m3" "${2:-x}" 0.00006 "README: S-bend median mean curvature, triharmonic ${2:-?}"
near "$x2" "${3:-x}" 0.0006 "README: S-bend max curvature, thin-plate ${3:-?}"
near "$x3" "${4:-x}" 0.0006 "README: S-bend max curvature, triharmonic ${4:-?}"

# A bottleneck (Figure 4.16b): walls u <= 0 left of x = 6 and u >= 1 right of
# x = 14 at mid-height; IPOPT solves u. Without them fibres span [0, 20].
walls="--wall u,le,0,-10,-10,-11,6,30,-9 --wall u,ge,1,14,-10,-11,30,30,-9"
route --voxels 5000 --base-gap 20 $walls -o "$T/bn.afs" "$T/plane.obj"
ok $? "route: bottleneck walls"
is "$(meta "$T/bn.afs" solver.u) $(meta "$T/bn.afs" solver.v)" "ipopt cholmod" "bottleneck: u by IPOPT, v by CHOLMOD"
lt "$(meta "$T/bn.afs" feasibility.u)" 1e-8; ok $? "bottleneck: IPOPT meets every constraint"
h=$(afs-info "$T/bn.afs" | sed -n 's/.* x=[0-9]* (regular [^ ]* \([^)]*\)).*/\1/p')
mesh-fibers -q --fibres 300 -o "$T/bn-f.afs" "$T/bn.afs"
set -- $($F slot "$T/bn-f.afs" -11 -9)
lt "$(awk -v h="$h" 'BEGIN { print 6 - h }')" "$1"; ok $? "bottleneck: no fibre left of the left wall ($1)"
lt "$2" "$(awk -v h="$h" 'BEGIN { print 14 + h }')"; ok $? "bottleneck: no fibre right of the right wall ($2)"
route --voxels 5000 --base-gap 20 -o "$T/nobn.afs" "$T/plane.obj" && mesh-fibers -q --fibres 300 -o "$T/nobn-f.afs" "$T/nobn.afs"
set -- $($F slot "$T/nobn-f.afs" -11 -9)
lt "$1" 2; ok $? "without walls fibres pass where the walls were ($1)"

# The same equality problem by IPOPT alone (--solver ipopt) and by CHOLMOD: one
# optimum, and residuals defined alike.
route --voxels 5000 --base-gap 20 --solver ipopt -o "$T/peer.afs" "$T/plane.obj"
is "$(meta "$T/peer.afs" solver.u) $(meta "$T/peer.afs" solver.v)" "ipopt ipopt" "--solver ipopt: both fields by IPOPT"
lt "$($F diff "$T/peer.afs" "$T/nobn.afs")" 1e-6; ok $? "IPOPT and CHOLMOD agree on the optimum"
for s in kkt.u kkt.v; do
	lt "$(meta "$T/peer.afs" $s)" 1e-9; ok $? "IPOPT's $s is small ($(meta "$T/peer.afs" $s))"
	lt "$(meta "$T/nobn.afs" $s)" 1e-9; ok $? "CHOLMOD's $s is small ($(meta "$T/nobn.afs" $s))"
done
err=$(route --voxels 5000 --base-gap 20 --solver cholmod --wall u,ge,-100,0,0,-8,20,20,-3 -o "$T/x.afs" "$T/plane.obj" 2>&1)
is "$?:$err" "1:route: $T/plane.obj: walls are inequalities, which --solver cholmod does not solve" "--solver cholmod refuses walls"

# A relay point (Figure 4.16a): the fields take the relay's (u, v) there.
route --voxels 8000 --base-gap 20 --relay 0.5,0.5,13,10,-10 -o "$T/relay.afs" "$T/plane.obj"
set -- $($F at "$T/relay.afs" 13 10 -10)
near "$1" 0.5 1e-8 "relay: u = 0.5 at the relay point"
near "$2" 0.5 1e-8 "relay: v = 0.5 at the relay point"
set -- $($F at "$T/nobn.afs" 13 10 -10)
lt 0.6 "$1"; ok $? "without the relay u there is x/W ($1)"

# The face (nefertiti.off, libcgal-demo), parameterised by LSCM, with and
# without base layout: base layout lowers median mean and max curvature.
face=$TOP/data/meshes/nefertiti.off
if [ -f "$face" ]; then
	route --voxels 15000 --scale 15 -o "$T/face.afs" "$face" && route --voxels 15000 --scale 15 --base-layout -o "$T/face-l.afs" "$face"
	ok $? "route: face, fixed base and base layout"
	mesh-fibers -q --fibres 800 -o "$T/face-f.afs" "$T/face.afs" && mesh-fibers -q --fibres 800 -o "$T/face-lf.afs" "$T/face-l.afs"
	for s in mean_curvature max_curvature; do
		a=$($F stat "$T/face-f.afs" $s median) b=$($F stat "$T/face-lf.afs" $s median)
		lt "$b" "$(awk -v a="$a" 'BEGIN { print 0.85 * a }')"; ok $? "face: base layout cuts the median $s by over 15% ($a to $b)"
	done
else
	skip "no data/meshes/nefertiti.off (make data)"
	skip "no face"
	skip "no face"
fi

# Reproducible: the same bytes twice.
route --voxels 8000 --base-layout -o "$T/again.afs" "$T/plane.obj" && route --voxels 8000 --base-layout -o "$T/again2.afs" "$T/plane.obj"
cmp -s "$T/again.afs" "$T/again2.afs"; ok $? "route: the same bytes on a rerun"
mesh-fibers -q --fibres 300 -o "$T/a1.afs" "$T/again.afs" && mesh-fibers -q --fibres 300 -o "$T/a2.afs" "$T/again.afs"
cmp -s "$T/a1.afs" "$T/a2.afs"; ok $? "mesh-fibers: the same bytes on a rerun"
done_testing
