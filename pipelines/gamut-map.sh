#!/bin/sh
# gamut-map.sh INKS.tsv SVBRDF.afs OUTDIR [project options]: the print-shop job. An
# svBRDF goes in; its ink weights (stream and EXR), per-ink separations and halftone
# masks, and a picture of target and print side by side come out.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
inks=$1 in=$2 out=$3
shift 3
mkdir -p "$out"
rho-sample -q --kind inks --table "$inks" -o "$out/inks.afs"
project -q --inks "$out/inks.afs" "$@" --exr "$out/print.exr" -o "$out/print.afs" "$in"
separate --prefix "$out/sep" "$out/print.afs"
render -q --size 128 -o "$out/side-by-side.png" "$in" "$out/print.afs"
afs-dump -f 3 "$out/print.afs" | awk 'NR > 1 { s += $3; if ($3 > m) m = $3; n++ }
	END { printf "gamut-map: mean error %.2f, max %.2f Delta E over %d pixels\n", s / n, m, n }'
