#!/bin/sh
# tiles.sh: the print-shop job in tiles (pipelines/tiled-print.sh, clip onto the 22
# inks, tiles of 512 under make -j): PBR maps of 1024 x 1024 in, separations and the
# ink EXR out. Throughput (median of 3 runs) and the largest resident memory of any
# one process, at 1024 x 1024 and at 2048 x 2048 (one run): tiles keep it from
# growing with the image.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
S=1024 S2=2048 T=512 runs="1 2 3"
[ -n "${APPFAB_BENCH_TINY:-}" ] && S=48 S2=96 T=32 runs=1
med() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
job() {  # job SIZE RUN: seconds and peak KiB of one run
	[ -d "$t/m$1" ] || { mkdir "$t/m$1"; /usr/bin/python3 "$top/tests/mkmaps.py" tiles "$t/m$1" "$1" "$1"; }
	rm -rf "$t/o"
	/usr/bin/time -f '%e %M' -o "$t/time" sh "$top/pipelines/tiled-print.sh" --tile $T "$t/m$1" "$t/o" > /dev/null
	cat "$t/time"
}
for i in $runs; do job $S; done > "$t/a"
s=$(cut -d' ' -f1 "$t/a" | med) kb=$(cut -d' ' -f2 "$t/a" | med)
echo "tiled_print_${S}x${S}_clip_22inks $s s"
awk -v s="$s" -v S=$S 'BEGIN { printf "tiled_print_throughput %.2f MP/min\n", S * S / 1e6 / s * 60 }'
echo "tiled_print_${S}x${S}_peak_memory $((kb / 1024)) MiB"
# cluster in tiles, two tiles at a time: the pipeline's default has idle OpenMP
# threads sleep; beside it the same job with them spinning (OMP_WAIT_POLICY=active),
# as libgomp's own default nearly does
C=128 CT=48
[ -n "${APPFAB_BENCH_TINY:-}" ] && C=40 CT=24
mkdir "$t/c"; /usr/bin/python3 "$top/tests/mkmaps.py" tiles "$t/c" $C $C
for pol in passive active; do
	for i in $runs; do
		rm -rf "$t/o"
		/usr/bin/time -f '%e' -o "$t/time" env OMP_WAIT_POLICY=$pol sh "$top/pipelines/tiled-print.sh" \
			--tile $CT --halo 8 --method cluster --project-opts "-k 8" "$t/c" "$t/o" > /dev/null
		cat "$t/time"
	done | med | awk -v n="tiled_print_${C}x${C}_cluster_tiles_of_${CT}_omp_$pol" '{ print n, $1, "s" }'
done
job $S2 > "$t/b"
echo "tiled_print_${S2}x${S2}_peak_memory $(( $(cut -d' ' -f2 "$t/b") / 1024 )) MiB"
# a photograph-like texture (tests/mkmaps.py noisy: noise at several scales in
# colour, roughness and metallic, metal islands; almost every pixel distinct)
# beside the pattern above, whose pixels are few: the same job, and the peak of
# the whole job (every process of the run, their resident sets summed, sampled
# every 0.1 s; shared pages count once per process, so this is an upper bound)
N=1024 NC=512
[ -n "${APPFAB_BENCH_TINY:-}" ] && N=64 NC=32
mkdir "$t/n"; /usr/bin/python3 "$top/tests/mkmaps.py" noisy "$t/n" $N $N
whole_job() {  # whole_job CMD...: seconds and the job's peak KiB
	s0=$(date +%s.%N)
	setsid "$@" > /dev/null 2>&1 &
	pid=$! peak=0
	while kill -0 $pid 2> /dev/null; do
		k=$(ps -o rss= -s $pid | awk '{ k += $1 } END { print k + 0 }')
		[ "$k" -gt "$peak" ] && peak=$k
		sleep 0.1
	done
	wait $pid || { echo "tiles.sh: $* failed" >&2; exit 1; }
	echo "$(echo "$(date +%s.%N) $s0" | awk '{ printf "%.2f", $1 - $2 }') $peak"
}
for i in $runs; do rm -rf "$t/o"; whole_job sh "$top/pipelines/tiled-print.sh" --tile $T "$t/n" "$t/o"; done > "$t/nj"
s=$(cut -d' ' -f1 "$t/nj" | med) kb=$(cut -d' ' -f2 "$t/nj" | med)
echo "tiled_print_noisy_${N}x${N}_clip_22inks $s s"
awk -v s="$s" -v S=$N 'BEGIN { printf "tiled_print_noisy_throughput %.2f MP/min\n", S * S / 1e6 / s * 60 }'
echo "tiled_print_noisy_${N}x${N}_whole_job_peak_memory $((kb / 1024)) MiB"
P=$top/bin
for m in "$t/m$S" "$t/n"; do
	"$P/pbr-svbrdf" -q --maps "$m" -o "$t/sv.afs"
	"$P/afs-dump" -f 2 "$t/sv.afs" | tail -n +2 | cut -f3- | sort -u | wc -l | tr -d ' '
done > "$t/distinct"
{ read -r a; read -r b; } < "$t/distinct"
awk -v a="$a" -v b="$b" -v S=$S -v N=$N 'BEGIN { printf "tiled_print_pattern_distinct_pixels %.2f %%\ntiled_print_noisy_distinct_pixels %.2f %%\n", 100 * a / (S * S), 100 * b / (N * N) }'
# the clip's warm start (each pixel from its neighbour's answer) against every
# pixel from its nearest ink, the exact per-pixel reference, on the noisy texture's
# top-left NC x NC: time of each and how far apart the prints are
"$P/pbr-svbrdf" -q --maps "$t/n" --basis-only -o "$t/nb.afs"
"$P/pbr-svbrdf" -q --maps "$t/n" --basis "$t/nb.afs" --region 0,0,$NC,$NC -o "$t/nc.afs"
"$P/rho-sample" -q --kind inks --table "$top/examples/inks/inks-22.tsv" -o "$t/inks.afs"
for st in neighbour ink; do
	for i in $runs; do
		/usr/bin/time -f '%e' -o "$t/time" "$P/project" -q --start $st --inks "$t/inks.afs" -o "$t/p-$st.afs" "$t/nc.afs"
		cat "$t/time"
	done | med | awk -v n="clip_noisy_${NC}x${NC}_start_$st" '{ print n, $1, "s" }'
done
"$P/metric" --pixels "$t/p-neighbour.afs" "$t/p-ink.afs" -o /dev/null 2>&1 |
	sed -n 's/.*mean \([0-9.]*\), max \([0-9.]*\).*/clip_warm_vs_cold_mean \1 delta_e\nclip_warm_vs_cold_max \2 delta_e/p'
# cluster in tiles of the noisy texture: the job makes one model of the whole image
# (at half size: 1024 x 1024 is above the 512 x 512 a model is made of) and every
# tile maps with it; the tiled print against the whole one, file by file
"$P/pbr-svbrdf" -q --maps "$t/n" -o "$t/nw.afs"
"$P/project" -q --inks "$t/inks.afs" --method cluster -o "$t/ncw.afs" "$t/nw.afs"
mkdir "$t/cw"
"$P/separate" -q --exr "$t/cw/print.exr" --prefix "$t/cw/sep" "$t/ncw.afs"
rm -rf "$t/o"
sh "$top/pipelines/tiled-print.sh" --tile $T --method cluster "$t/n" "$t/o" > /dev/null
same=0 files=0
for f in "$t"/cw/*; do
	files=$((files + 1))
	cmp -s "$f" "$t/o/${f##*/}" && same=$((same + 1))
done
echo "tiled_cluster_noisy_${N}x${N}_files_like_whole $same files"
echo "tiled_cluster_noisy_${N}x${N}_files $files files"
echo "tiled_cluster_noisy_${N}x${N}_model_reduced_by $("$P/afs-info" "$t/o/model.afs" | sed -n 's/^ *meta model.reduced=//p') times"
# the noisy texture at 16 MP, on request (about 6 minutes): the whole job's peak
# against the 1 MP job's above: APPFAB_BENCH_NOISY16=1 sh tests/bench/tiles.sh
if [ -n "${APPFAB_BENCH_NOISY16:-}" ]; then
	mkdir "$t/n16"
	/usr/bin/python3 "$top/tests/mkmaps.py" noisy "$t/n16" 4096 4096
	rm -rf "$t/o"
	set -- $(whole_job sh "$top/pipelines/tiled-print.sh" --tile $T "$t/n16" "$t/o")
	echo "tiled_print_noisy_4096x4096_clip_22inks $1 s"
	awk -v s="$1" 'BEGIN { printf "tiled_print_noisy_4096x4096_throughput %.2f MP/min\n", 4096 * 4096 / 1e6 / s * 60 }'
	echo "tiled_print_noisy_4096x4096_whole_job_peak_memory $(($2 / 1024)) MiB"
fi
# the print-shop size, on request (about an hour on 2 cores; 35 GB of outputs):
# APPFAB_BENCH_100MP=1 sh tests/bench/tiles.sh
if [ -n "${APPFAB_BENCH_100MP:-}" ]; then
	mkdir "$t/big"
	/usr/bin/python3 "$top/tests/mkmaps.py" tiles-np "$t/big" 10000 10000
	/usr/bin/time -f '%e %M' -o "$t/time" sh "$top/pipelines/tiled-print.sh" --tile 1024 "$t/big" "$t/o100" > /dev/null
	read -r s kb < "$t/time"
	echo "tiled_print_10000x10000_clip_22inks $s s"
	awk -v s="$s" 'BEGIN { printf "tiled_print_10000x10000_throughput %.2f MP/min\n", 100 / s * 60 }'
	echo "tiled_print_10000x10000_peak_memory $((kb / 1024)) MiB"
fi
