#!/bin/sh
# pbr.sh: PBR maps in, an svBRDF and a clipped print out, on a generated texture set
# (tests/mkmaps.py tiles): pbr-svbrdf on 1024 x 1024 (the whole map: its time,
# throughput and peak memory) and the clip onto the default 22 inks on its top-left
# 128 x 128 (projection dominates: megapixels per minute). Medians of 3 runs.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
PATH=$top/bin:$PATH
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
S=1024 C=128 runs="1 2 3"
[ -n "${APPFAB_BENCH_TINY:-}" ] && S=32 C=8 runs=1
mkdir -p "$t/big" "$t/crop"
/usr/bin/python3 "$top/tests/mkmaps.py" tiles "$t/big" $S $S
/usr/bin/python3 "$top/tests/mkmaps.py" tiles "$t/crop" $C $C
rho-sample -q --kind inks --table "$top/examples/inks/inks-22.tsv" -o "$t/inks.afs"
med() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
for i in $runs; do
	/usr/bin/time -f '%e %M' pbr-svbrdf -q --base-color "$t/big/base-color.png" --metallic "$t/big/metallic.png" \
		--roughness "$t/big/roughness.png" -o "$t/sv.afs" 2>&1
done > "$t/pbr"
s=$(cut -d' ' -f1 "$t/pbr" | med) kb=$(cut -d' ' -f2 "$t/pbr" | med)
echo "pbr_svbrdf_${S}x${S} $s s"
awk -v s="$s" -v S=$S 'BEGIN { printf "pbr_svbrdf_throughput %.1f MP/min\n", S * S / 1e6 / s * 60 }'
echo "pbr_svbrdf_${S}x${S}_peak_memory $((kb / 1024)) MiB"
pbr-svbrdf -q --base-color "$t/crop/base-color.png" --metallic "$t/crop/metallic.png" \
	--roughness "$t/crop/roughness.png" -o "$t/crop.afs"
for i in $runs; do
	/usr/bin/time -f '%e' project -q --inks "$t/inks.afs" --method clip -o "$t/p.afs" "$t/crop.afs" 2>&1
done | med > "$t/clip"
s=$(cat "$t/clip")
echo "pbr_clip_${C}x${C}_22inks $s s"
awk -v s="$s" -v C=$C 'BEGIN { printf "pbr_clip_throughput %.3f MP/min\n", C * C / 1e6 / s * 60 }'
afs-dump -f 3 "$t/p.afs" | awk 'NR > 1 { e += $3; k++ } END { printf "pbr_clip_mean_error %.2f delta_e\n", e / k }'
# a tile's maps read natively against through OpenImageIO (APPFAB_IMAGE_NATIVE=0):
# pbr-svbrdf on the 128 x 128 set, the whole command, most of it OpenImageIO's load
# when that reads them. Median of 5 runs each, side by side.
for how in native oiio; do
	for i in 1 2 3 4 5; do
		[ $how = oiio ] && export APPFAB_IMAGE_NATIVE=0 || unset APPFAB_IMAGE_NATIVE
		/usr/bin/time -f '%e' pbr-svbrdf -q --maps "$t/crop" -o "$t/c-$how.afs" 2>&1
	done | med | awk -v n="pbr_svbrdf_${C}x${C}_maps_read_$how" '{ print n, $1, "s" }'
done
unset APPFAB_IMAGE_NATIVE
cmp -s "$t/c-native.afs" "$t/c-oiio.afs" || { echo "pbr.sh: the native read and OpenImageIO's give different svBRDFs" >&2; exit 1; }
