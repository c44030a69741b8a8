#!/bin/sh
# Every mesh of libcgal-demo (make data), as a user would bring it: route with
# the defaults plus --base-layout at a small voxel count, then mesh-fibers with
# cores, cladding and a 3MF. Each mesh either gives the three print files with at
# least 95% of its fibres connected, or is refused by one of the two programs with
# a message that says why (exit 1, nothing written); a printed cladding has most of
# its openings cut directly (mesh-fibers refuses under 95% by default).
# A mesh route warns is not in
# millimetres (most of these are about 1 unit across) is tried again as the
# warning advises, scaled to 60 mm across. One line per mesh and size.
. "$(dirname "$0")/lib.sh"
dir=$TOP/data/meshes
if [ ! -d "$dir" ]; then
	skip "no data/meshes (make data)"
	done_testing
	exit 0
fi
made=0 refused=0

walk() {  # MESH LABEL ROUTE-OPTIONS...
	m=$1 label=$2
	shift 2
	rm -rf "$T/o"; mkdir -p "$T/o"
	route -q --voxels 3000 --base-layout "$@" -o "$T/o/r.afs" "$m" 2> "$T/route.err"
	st=$?
	if [ $st -ne 0 ]; then
		why=$(grep -v 'mm across, read as millimetres' "$T/route.err")
		[ $st -eq 1 ] && [ "$(printf '%s\n' "$why" | wc -l)" -eq 1 ] && [ ! -e "$T/o/r.afs" ] &&
			case $why in "route: $m: "?*) true ;; *) false ;; esac
		ok $? "$label: refused by route: ${why#route: $m: }"
		refused=$((refused + 1))
		return
	fi
	mesh-fibers -q --fibres 200 --cores-stl "$T/o/c.stl" --cladding-stl "$T/o/cl.stl" --3mf "$T/o/d.3mf" \
		-o "$T/o/f.afs" "$T/o/r.afs" 2> "$T/mf.err"
	st=$?
	last=$(tail -n 1 "$T/mf.err")
	if [ $st -ne 0 ]; then
		[ $st -eq 1 ] && [ ! -e "$T/o/f.afs" ] && [ ! -e "$T/o/c.stl" ] && [ ! -e "$T/o/d.3mf" ] &&
			case $last in "mesh-fibers: $T/o/r.afs: "?*) true ;; *) false ;; esac
		ok $? "$label: refused by mesh-fibers: ${last#mesh-fibers: $T/o/r.afs: }$(grep -q 'fibres start nearer' "$T/mf.err" && echo ' (after warning that fibres are crammed)')"
		refused=$((refused + 1))
		return
	fi
	f=$(afs-info "$T/o/f.afs" | sed -n 's/^  meta fibres=//p') c=$(afs-info "$T/o/f.afs" | sed -n 's/^  meta connected=//p')
	e=$(afs-info "$T/o/f.afs" | sed -n 's/^  meta cladding.ends_cut=//p')
	# the cladding's openings cut directly at most ends (tests/0110 compares the result with the corefinement's)
	[ -s "$T/o/c.stl" ] && [ -s "$T/o/cl.stl" ] && [ -s "$T/o/d.3mf" ] && [ $((c * 100)) -ge $((f * 95)) ] &&
		[ $((e * 2)) -gt $((c * 2)) ]
	ok $? "$label: printed: $c of $f fibres connected; cores, cladding ($e of $((2 * c)) core ends cut directly) and 3MF written"
	made=$((made + 1))
}

for m in "$dir"/*.off; do
	mesh=$(basename "$m")
	walk "$m" "$mesh"
	across=$(sed -n 's/.*: the mesh is \([0-9.e+]*\) mm across, read as millimetres.*/\1/p' "$T/route.err")
	[ -n "$across" ] && walk "$m" "$mesh at 60 mm" --scale "$(awk -v a="$across" 'BEGIN { printf "%.6g", 60 / a }')"
done
echo "# $made printed, $refused refused"
done_testing
