#!/bin/sh
# route.sh: fibre routing figures (issue 5 targets: the face at 45k voxels and the
# sphere at 48k optimised in under 10 s each, peak memory under 4 GiB, factor and
# solve reported apart; 5,000 fibres grown in under 5 s), the base-layout
# comparison of thesis 4.4.3 on the face, and IPOPT solving the same equality
# problem as a peer. Medians of three runs.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
# APPFAB_BENCH_TINY=1 (tests/0120): the same steps on a tiny case, to show they run
V=45000 VS=48000 VD=30000 NF=5000 NB=1500 runs="1 2 3"
[ -n "${APPFAB_BENCH_TINY:-}" ] && V=3000 VS=3000 VD=3000 NF=100 NB=60 runs=1
face=$top/data/meshes/nefertiti.off
[ -f "$face" ] || { echo "route.sh: no $face (make data)" >&2; exit 1; }
/usr/bin/python3 "$top/examples/fibres/shapes.py" dome 30 16 > "$t/dome.obj"

med() { sort -g | awk '{ v[NR] = $0 } END { print v[int((NR + 1) / 2)] }'; }
# NAME MESH ARGS...: factor, solve, wall time and peak memory of route
run() {
	name=$1 mesh=$2
	shift 2
	for i in $runs; do
		/usr/bin/time -f 'time %e %M' route -q --timing "$@" -o "$t/$name.afs" "$mesh" 2>&1 |
			sed -n 's/.*factor \([0-9.]*\) s, solve \([0-9.]*\) s.*memory estimate \([0-9]*\) MiB.*/\1 \2 \3/p; s/^time //p' | tr '\n' ' '
		echo
	done > "$t/$name.runs"
	# columns: factor, solve, estimate (MiB), wall time, peak (KiB)
	awk '{ print $1 }' "$t/$name.runs" | med | awk -v n="$name" '{ print n "_factor", $1, "s" }'
	awk '{ print $2 }' "$t/$name.runs" | med | awk -v n="$name" '{ print n "_solve", $1, "s" }'
	awk '{ print $4 }' "$t/$name.runs" | med | awk -v n="$name" '{ print n "_total", $1, "s" }'
	awk '{ print $5 }' "$t/$name.runs" | med | awk -v n="$name" '{ printf "%s_peak_memory %.0f MiB\n", n, $1 / 1024 }'
	awk '{ print $3 }' "$t/$name.runs" | med | awk -v n="$name" '{ printf "%s_memory_estimate %.0f MiB\n", n, $1 }'
	awk '{ print $5 / 1024 / $3 }' "$t/$name.runs" | med | awk -v n="$name" '{ printf "%s_peak_over_estimate %.3f ratio\n", n, $1 }'
	afs-info "$t/$name.afs" | sed -n '1s/.* z=\([0-9]*\) .* y=\([0-9]*\) .* x=\([0-9]*\) .*/\1 \2 \3/p' |
		awk -v n="$name" '{ print n "_voxels", $1 * $2 * $3, "count" }'
}
run route_face45k "$face" --scale 15 --voxels $V
run route_face45k_layout "$face" --scale 15 --voxels $V --base-layout
run route_sphere48k "$t/dome.obj" --voxels $VS

for i in $runs; do
	mesh-fibers -q --timing --fibres $NF -o "$t/ff.afs" "$t/route_face45k_layout.afs" 2>&1 | sed -n 's/.* grown in \([0-9.]*\) s$/\1/p'
done | med | awk '{ print "mesh_fibers_grow_5000", $1, "s" }'

# the thesis's comparison: base layout against the fixed base, 5,000 fibres
mesh-fibers -q --fibres $NF --stats "$t/fixed.tsv" -o "$t/f1.afs" "$t/route_face45k.afs"
mesh-fibers -q --fibres $NF --stats "$t/layout.tsv" -o "$t/f2.afs" "$t/route_face45k_layout.afs"
for s in mean_curvature max_curvature max_compression max_compression_linear; do
	a=$(awk -F '\t' -v s="$s" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == s) c = i } $1 == "median" { print $c }' "$t/fixed.tsv")
	b=$(awk -F '\t' -v s="$s" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == s) c = i } $1 == "median" { print $c }' "$t/layout.tsv")
	echo "face_median_${s}_fixed $a $(case $s in *compression*) echo ratio ;; *) echo 1/mm ;; esac)"
	echo "face_median_${s}_layout $b $(case $s in *compression*) echo ratio ;; *) echo 1/mm ;; esac)"
	awk -v a="$a" -v b="$b" -v s="$s" 'BEGIN { printf "face_layout_change_median_%s %+.1f %%\n", s, 100 * (b - a) / a }'
done

# peer: IPOPT (MUMPS) alone on the same equality problem (--solver ipopt: no
# CHOLMOD, no walls), one run (minutes); its answer checked against ours, and both
# solvers' KKT residuals, defined alike (formats/route.md)
/usr/bin/time -f 'time %e' route -q --timing --solver ipopt --scale 15 --voxels $V \
	-o "$t/peer.afs" "$face" 2> "$t/peer.time"
p=$(sed -n 's/^time //p' "$t/peer.time")
ps=$(sed -n 's/.*solve \([0-9.]*\) s.*/\1/p' "$t/peer.time")
c=$(awk '{ print $4 }' "$t/route_face45k.runs" | med)
cs=$(awk '{ print $1 + $2 }' "$t/route_face45k.runs" | med)
echo "route_face45k_ipopt_peer_total $p s"
echo "route_face45k_ipopt_peer_solve $ps s"
echo "route_face45k_cholmod_factor_and_solve $cs s"
awk -v p="$p" -v c="$c" 'BEGIN { printf "route_face45k_speedup_over_ipopt %.1f ratio\n", p / c }'
awk -v p="$ps" -v c="$cs" 'BEGIN { printf "route_face45k_solver_speedup_over_ipopt %.1f ratio\n", p / c }'
echo "route_face45k_ipopt_max_difference_uv $(/usr/bin/python3 "$top/tests/fibres.py" diff "$t/peer.afs" "$t/route_face45k.afs") abs"
for f in u v; do
	for r in peer route_face45k; do
		afs-info "$t/$r.afs" | sed -n "s/^  meta kkt.$f=\(.*\)/$r.kkt_$f \1 relative/p" | head -1 |
			sed 's/^peer\./route_face45k_ipopt_/; s/^route_face45k\./route_face45k_cholmod_/'
	done
done

# the stretch prior trades the curvature gain against compression (thesis Fig. 4.12),
# at the weight Table 4.1 gives the car and the brain
route -q --scale 15 --voxels $V --base-layout --ws 0.001 -o "$t/ws.afs" "$face"
mesh-fibers -q --fibres $NF --stats "$t/ws.tsv" -o "$t/f3.afs" "$t/ws.afs"
for s in mean_curvature max_curvature max_compression max_compression_linear; do
	a=$(awk -F '\t' -v s="$s" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == s) c = i } $1 == "median" { print $c }' "$t/fixed.tsv")
	b=$(awk -F '\t' -v s="$s" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == s) c = i } $1 == "median" { print $c }' "$t/ws.tsv")
	awk -v a="$a" -v b="$b" -v s="$s" 'BEGIN { printf "face_layout_ws1e-3_change_median_%s %+.1f %%\n", s, 100 * (b - a) / a }'
done
# Figure 4.12 itself: the inward dome's base at --ws 0.0001 against 0.001, the
# prior pulling to the surface's mean slopes (thesis) and to the affine fit's
/usr/bin/python3 "$top/examples/fibres/shapes.py" dome 30 16 in > "$t/dome-in.obj"
for target in mean fit; do
	for ws in 0.0001 0.001; do
		route -q --voxels $VD --room 15 --base-layout --ws $ws --stretch-target $target -o "$t/di.afs" "$t/dome-in.obj"
		mesh-fibers -q --fibres $NB -o "$t/dif.afs" "$t/di.afs"
		/usr/bin/python3 "$top/tests/fibres.py" extent "$t/dif.afs" | awk -v n="dome_in_base_width_ws$ws"_$target '{ print n, ($1 > $2 ? $1 : $2), "mm" }'
	done
done > "$t/fig412"
cat "$t/fig412"
for target in mean fit; do
	awk -v t=$target '$1 ~ "_" t "$" { w[++n] = $2 } END { printf "dome_in_base_wider_at_ws1e-4_%s %+.1f %%\n", t, 100 * (w[1] - w[2]) / w[2] }' "$t/fig412"
done

# meshing (issue 6 target: 5,000 fibres with hexagons and the core mesh under 10 s;
# the cladding boolean reported apart, with its memory)
for i in $runs; do
	mesh-fibers -q --timing --fibres $NF --cores-stl "$t/cores.stl" -o "$t/mf.afs" "$t/route_face45k_layout.afs" 2>&1 |
		awk '/grown in/ { g = $(NF - 1) } /sections and core mesh/ { m = $7 } END { print g + m }'
done | med | awk '{ print "mesh_fibers_face_5000_grow_sections_cores", $1, "s" }'
/usr/bin/python3 "$top/examples/fibres/shapes.py" dome 30 16 > "$t/dome.obj"
route -q --voxels $VD --base-layout -o "$t/dl.afs" "$t/dome.obj"
/usr/bin/time -f 'peak %M' mesh-fibers -q --timing --fibres $NB --cladding-stl "$t/clad.stl" -o "$t/mf2.afs" "$t/dl.afs" 2> "$t/bool.log"
sed -n 's/.*cladding boolean \([0-9.]*\) s.*/cladding_boolean_hemisphere_1500 \1 s/p' "$t/bool.log"
sed -n 's/^peak \([0-9]*\)/\1/p' "$t/bool.log" | awk '{ printf "cladding_boolean_hemisphere_1500_peak_memory %.0f MiB\n", $1 / 1024 }'
mesh-fibers -q --timing --corefine --fibres $NB --cladding-stl "$t/clad_corefine.stl" -o "$t/mf2c.afs" "$t/dl.afs" 2> "$t/boolc.log"
sed -n 's/.*cladding boolean \([0-9.]*\) s.*/cladding_boolean_hemisphere_1500_corefine_only \1 s/p' "$t/boolc.log"
# the face's whole print: cores thinned where they cross, cladding, 3MF (one run: a minute)
/usr/bin/time -f 'peak %M' mesh-fibers -q --timing --fibres $NF --cores-stl "$t/fc.stl" --cladding-stl "$t/fcl.stl" \
	--3mf "$t/face.3mf" -o "$t/mf3.afs" "$t/route_face45k_layout.afs" 2> "$t/fbool.log"
sed -n 's/.*crossing checks and thinning \([0-9.]*\) s.*/mesh_fibers_face_5000_crossings_and_thinning \1 s/p' "$t/fbool.log"
sed -n 's/.*cladding boolean \([0-9.]*\) s.*/cladding_boolean_face_5000 \1 s/p' "$t/fbool.log"
sed -n 's/^peak \([0-9]*\)/\1/p' "$t/fbool.log" | awk '{ printf "cladding_boolean_face_5000_peak_memory %.0f MiB\n", $1 / 1024 }'
sed -n 's/.*(\([0-9]*\) of \([0-9]*\) core ends cut directly.*/cladding_face_5000_ends_cut_directly \1 count\ncladding_face_5000_ends \2 count/p' "$t/fbool.log"
# beside it, the same cladding by CGAL's corefinement alone (the boolean before the
# openings were cut directly), its result checked to be the same solid
/usr/bin/time -f 'peak %M' mesh-fibers -q --timing --corefine --fibres $NF --cladding-stl "$t/fcl_corefine.stl" \
	-o "$t/mf3c.afs" "$t/route_face45k_layout.afs" 2> "$t/fboolc.log"
sed -n 's/.*cladding boolean \([0-9.]*\) s.*/cladding_boolean_face_5000_corefine_only \1 s/p' "$t/fboolc.log"
sed -n 's/^peak \([0-9]*\)/\1/p' "$t/fboolc.log" | awk '{ printf "cladding_boolean_face_5000_corefine_only_peak_memory %.0f MiB\n", $1 / 1024 }'
for s in mf3 mf3c; do afs-info "$t/$s.afs" | sed -n 's/^  meta cladding.volume_mm3=//p'; done | tr '\n' ' ' |
	awk '{ d = $1 - $2; if (d < 0) d = -d; printf "cladding_face_5000_volume_relative_difference %.2g ratio\n", d / $2 }'
afs-info "$t/mf3.afs" | sed -n 's/^  meta sections.thinned=\(.*\)/face_5000_sections_thinned \1 count/p'

# issue 35's size: a 100 x 100 mm height field (shapes.py height: hills at three
# scales, 8 mm high) at 40k voxels, 40,000 fibres with cores and cladding (target:
# under 60 s and 2 GiB on 2 cores); wall time, peak memory, the boolean's share, and
# how many fibres print
NH=40000 VH=40000
[ -n "${APPFAB_BENCH_TINY:-}" ] && NH=300 VH=3000
/usr/bin/python3 "$top/examples/fibres/shapes.py" height 100 100 > "$t/height.obj"
route -q --voxels $VH -o "$t/height.afs" "$t/height.obj"
for i in $runs; do
	/usr/bin/time -f 'time %e %M' mesh-fibers -q --timing --fibres $NH --cores-stl "$t/hc.stl" --cladding-stl "$t/hcl.stl" \
		-o "$t/hf.afs" "$t/height.afs" 2>&1 |
		sed -n 's/.*cladding boolean \([0-9.]*\) s.*/\1/p; s/^time //p' | tr '\n' ' '
	echo
done > "$t/height.runs"
awk '{ print $2 }' "$t/height.runs" | med | awk '{ print "mesh_fibers_height100_40k_cladding_total", $1, "s" }'
awk '{ print $1 }' "$t/height.runs" | med | awk '{ print "mesh_fibers_height100_40k_cladding_boolean", $1, "s" }'
awk '{ print $3 }' "$t/height.runs" | med | awk '{ printf "mesh_fibers_height100_40k_cladding_peak_memory %.0f MiB\n", $1 / 1024 }'
afs-info "$t/hf.afs" | sed -n 's/^  meta fibres=//p' > "$t/hn"
/usr/bin/python3 "$top/tests/fibres.py" printed "$t/hf.afs" | awk -v n="$(cat "$t/hn")" '{ printf "mesh_fibers_height100_40k_printed %.2f %%\n", 100 * $1 / n }'

# issue 35's slicing: the 60 mm dome (shapes.py dome 30 16, 30k voxels, base
# layout) at 1,500 fibres as a .gcvf at the printer's mode, 600 x 300 dpi and
# 27 um layers (target: 3e9 voxels a minute on 2 cores); its size beside the same
# layers deflated by zlib (levels 6 and 1), the peers for the PNG members
DR=30
[ -n "${APPFAB_BENCH_TINY:-}" ] && DR=5
/usr/bin/python3 "$top/examples/fibres/shapes.py" dome $DR 16 > "$t/gdome.obj"
route -q --voxels $VD --base-layout -o "$t/gdome.afs" "$t/gdome.obj"
for i in $runs; do
	/usr/bin/time -f 'peak %M' mesh-fibers -q --timing --fibres $NB --gcvf "$t/dome.gcvf" -o /dev/null "$t/gdome.afs" 2>&1 |
		sed -n 's/.*: \([0-9]*\) voxels (.*sliced in \([0-9.]*\) s.*PNG deflate \([0-9.]*\) s.*/\1 \2 \3/p; s/^peak //p' | tr '\n' ' '
	echo
done > "$t/gcvf.runs"
awk '{ print $1 }' "$t/gcvf.runs" | med | awk -v r=$DR '{ print "gcvf_dome" 2 * r "_voxels", $1, "count" }'
awk '{ print $2 }' "$t/gcvf.runs" | med | awk -v r=$DR '{ print "gcvf_dome" 2 * r "_slicing", $1, "s" }'
awk '{ print 60 * $1 / $2 }' "$t/gcvf.runs" | med | awk -v r=$DR '{ printf "gcvf_dome%d_voxels_per_minute %.3g voxels/min\n", 2 * r, $1 }'
awk '{ print $4 }' "$t/gcvf.runs" | med | awk -v r=$DR '{ printf "gcvf_dome%d_peak_memory %.0f MiB\n", 2 * r, $1 / 1024 }'
awk '{ print $3 }' "$t/gcvf.runs" | med > "$t/deflate"
awk -v r=$DR '{ print "gcvf_dome" 2 * r "_png_deflate_thread_time", $1, "s" }' "$t/deflate"
wc -c < "$t/dome.gcvf" | awk -v r=$DR '{ printf "gcvf_dome%d_size %.1f MB\n", 2 * r, $1 / 1e6 }'
/usr/bin/python3 "$top/tests/fibres.py" gcvfzlib "$t/dome.gcvf" | awk -v r=$DR -v d="$(cat "$t/deflate")" '{
	printf "gcvf_dome%d_layers_over_zlib6 %.2f ratio\n", 2 * r, $1 / $2
	printf "gcvf_dome%d_layers_over_zlib1 %.2f ratio\n", 2 * r, $1 / $3
	printf "gcvf_dome%d_zlib6_thread_time %.3f s\n", 2 * r, $4
	printf "gcvf_dome%d_zlib1_thread_time %.3f s\n", 2 * r, $5
	printf "gcvf_dome%d_png_deflate_speedup_over_zlib1 %.2f ratio\n", 2 * r, $5 / d
	printf "gcvf_dome%d_png_deflate_speedup_over_zlib6 %.2f ratio\n", 2 * r, $4 / d }'
