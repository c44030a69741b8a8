#!/bin/sh
# cladding_sweep.sh: the cladding boolean under tiny perturbations. The 60 mm wave
# (shapes.py wave 60 40, a sheet route parameterises) is routed in mm, cm, m and
# inches (the same sheet to 1e-11 relative, through route --units), and each is
# printed with cladding at 500 to 1,500 fibres in steps of 50: once the mm and inch
# versions of 800 fibres were refused as "open or self-intersecting" while the metre
# one printed. Lines: the prints asked, the prints made, and the core ends the
# boolean could not cut directly (those go through CGAL's corefinement). Exits 1
# when a print is refused, so that tests/0120's tiny run fails with it.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
UNITS="mm cm m in" COUNTS=$(seq 500 50 1500) GRID=40
[ -n "${APPFAB_BENCH_TINY:-}" ] && UNITS="mm in" COUNTS=800
runs=0 made=0 ends=0 direct=0
for u in $UNITS; do
	w=$(awk -v u="$u" 'BEGIN { s = u == "cm" ? 10 : u == "m" ? 1000 : u == "in" ? 25.4 : 1; printf "%.17g", 60 / s }')
	/usr/bin/python3 "$top/examples/fibres/shapes.py" wave "$w" $GRID > "$t/w.obj"
	route -q --units "$u" -o "$t/w.afs" "$t/w.obj"
	for n in $COUNTS; do
		runs=$((runs + 1))
		if mesh-fibers -q --timing --fibres "$n" --cladding-stl "$t/c.stl" -o /dev/null "$t/w.afs" 2> "$t/err"; then
			made=$((made + 1))
		else
			echo "cladding_sweep.sh: wave of 60 mm in $u, $n fibres: $(grep -v 'rim fibres are left out' "$t/err" | head -n 1)" >&2
		fi
		set -- $(sed -n 's/.*(\([0-9]*\) of \([0-9]*\) core ends cut directly.*/\1 \2/p' "$t/err") 0 0
		direct=$((direct + $1)) ends=$((ends + $2))
	done
done
echo "cladding_sweep_wave60_prints_asked $runs prints"
echo "cladding_sweep_wave60_prints_made $made prints"
echo "cladding_sweep_wave60_core_ends_to_corefinement $((ends - direct)) ends"
echo "cladding_sweep_wave60_core_ends $ends ends"
[ "$made" -eq "$runs" ]
