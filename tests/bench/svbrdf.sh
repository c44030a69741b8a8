#!/bin/sh
# svbrdf.sh: svBRDF mapping figures (issue targets: gradient on 30x30 under 10 s;
# cluster on 1024x1024 with 12 inks and the exact per-pixel final clip in 30 s and
# 1 GiB, run at that size, median of three). The 256x256 runs compare the exact
# final clip with the thesis's quantised one.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
# APPFAB_BENCH_TINY=1 (tests/0120): the same steps on a tiny case, to show they run
E=30 S=256 B=1024 runs="1 2 3"
[ -n "${APPFAB_BENCH_TINY:-}" ] && E=6 S=16 B=32 runs=1
rho-sample -q --kind inks --table "$top/examples/svbrdf/fig29-inks.tsv" -o "$t/f29.afs"
rho-sample -q --kind inks --table "$top/examples/inks/inks-12.tsv" -o "$t/i12.afs"
rho-sample -q --table "$top/examples/svbrdf/fig29-edge.tsv" | svbrdf-gen --case edge --size ${E}x$E > "$t/e30.afs"
rho-sample -q --table "$top/examples/svbrdf/fig29-half.tsv" | svbrdf-gen --case noisy-gradient --size ${S}x$S > "$t/n256.afs"
rho-sample -q --table "$top/examples/svbrdf/fig29-half.tsv" | svbrdf-gen --case noisy-gradient --size ${B}x$B > "$t/n1024.afs"
med() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
for i in $runs; do
	/usr/bin/time -f '%e' project -q --inks "$t/f29.afs" --method gradient --alpha 1000 -o "$t/g.afs" "$t/e30.afs" 2>&1
done | med | awk -v E=$E '{ print "svbrdf_gradient_" E "x" E, $1, "s" }'
for q in 0 400; do
	opt=""; [ $q -gt 0 ] && opt="--quantise $q"
	# shellcheck disable=SC2086
	/usr/bin/time -f '%e %M' project -q --inks "$t/i12.afs" --method cluster -k 25 --alpha 1000 $opt \
		-o "$t/c$q.afs" "$t/n256.afs" 2> "$t/time"
	read -r s kb < "$t/time"
	name=svbrdf_cluster_${S}x${S}_12inks; [ $q -gt 0 ] && name=${name}_quantise$q
	echo "$name $s s"
	echo "${name}_peak_memory $((kb / 1024)) MiB"
	afs-dump -f 3 "$t/c$q.afs" | awk -v n="$name" 'NR > 1 { e += $3; k++ } END { printf "%s_mean_error %.4f delta_e\n", n, e / k }'
done
for i in $runs; do
	/usr/bin/time -f '%e %M' project -q --inks "$t/i12.afs" --method cluster -k 25 --alpha 1000 \
		-o "$t/c.afs" "$t/n1024.afs" 2>&1
done > "$t/times"
name=svbrdf_cluster_${B}x${B}_12inks
awk '{ print $1 }' "$t/times" | med | awk -v n=$name '{ print n, $1, "s" }'
awk -v n=$name '$2 > m { m = $2 } END { print n "_peak_memory", int(m / 1024), "MiB" }' "$t/times"
afs-dump -f 3 "$t/c.afs" | awk -v n="$name" 'NR > 1 { e += $3; k++ } END { printf "%s_mean_error %.4f delta_e\n", n, e / k }'
