#!/bin/sh
# The gamut-mapping pipelines as documented: the make-driven print build reproduces
# itself byte for byte, the print-shop pipeline writes what it says, and the Figure
# 2.9 comparison shows clip losing the edge and cluster keeping it.
. "$(dirname "$0")/lib.sh"
P=$T/print
out=$(make -s -C "$TOP/examples/print" OUT="$P" BIN="$APPFAB_BIN" check 2>&1 | tail -1)
like "$out" "^print build: reproducible \\([0-9]+ files identical\\)" "examples/print: a rerun gives the same bytes"
[ -s "$P/sep-white-matte.tif" ] && [ -s "$P/sep-white-matte-dots.png" ]
ok $? "examples/print: separations and masks per ink"
sh "$TOP/pipelines/gamut-map.sh" "$TOP/examples/inks/inks-12.tsv" "$P/target.afs" "$T/gm" --method clip > "$T/log" 2>&1
ok $? "pipelines/gamut-map.sh runs"
like "$(cat "$T/log")" "gamut-map: mean error [0-9.]+, max [0-9.]+ Delta E over 2048 pixels" "and reports the error"
[ -s "$T/gm/side-by-side.png" ] && [ -s "$T/gm/print.exr" ]; ok $? "and draws target and print side by side"
# The print shop's job on PBR maps: separations for all 22 inks, the picture, and
# the figures the README quotes.
sh "$TOP/pipelines/pbr-print.sh" "$TOP/examples/pbr" "$T/pbr" > "$T/pbr.log" 2>&1
ok $? "pipelines/pbr-print.sh on examples/pbr"
is "$(ls "$T/pbr" | grep -c '^sep-.*\.tif$')" 22 "a separation for each of the 22 inks"
[ -s "$T/pbr/target-and-prints.png" ]; ok $? "and the picture of target, prints and error maps"
# the same maps with metallic and roughness packed as glTF packs them: the same plates
mkdir -p "$T/packed"
$PY "$TOP/examples/pbr/make-maps.py" "$T/packed" packed
sh "$TOP/pipelines/pbr-print.sh" "$T/packed" "$T/pbr-packed" > /dev/null 2>&1
ok $? "pipelines/pbr-print.sh on base-color.png and a packed metallic-roughness.png"
same=0; for f in "$T"/pbr/sep-*; do cmp -s "$f" "$T/pbr-packed/${f##*/}" && same=$((same + 1)); done
is "$same" 44 "the same 22 plates and 22 masks, byte for byte"
for m in clip cluster; do
	l=$(grep "^pbr-print: $m:" "$T/pbr.log")
	grep -qF "$l" "$TOP/examples/reflectance/README.md"; ok $? "the reflectance guide quotes '$l'"
done
done_testing
