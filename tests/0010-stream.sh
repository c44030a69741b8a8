#!/bin/sh
# The stream tools: afs-pack, afs-dump, afs-info, and the Python reader.
. "$(dirname "$0")/lib.sh"

PI2=1.5707963267948966
printf 'material\ttheta_h\tR\tG\tB\n0\t0\t0.5\t0.25\t1\n0\t1\t0.125\t0.0625\t0.5\n1\t0\t1\t2\t3\n1\t1\t4\t5.5\t6.0999999\n' > "$T/rho.tsv"
afs-pack -k rho -t f32 -a material:2 -a theta_h:2:uniform:0:$PI2 -a channel "$T/rho.tsv" > "$T/rho.afs"
ok $? "afs-pack makes a rho frame"
afs-dump "$T/rho.afs" | cmp -s - "$T/rho.tsv"
ok $? "afs-pack | afs-dump reproduces f32 TSV byte for byte"

# f64 with 17 digits, negative numbers and exponents, i32 and u8.
printf 'row\tcol.0\tcol.1\tcol.2\n0\t0.10000000000000001\t-2.5e-300\t1.7976931348623157e+308\n1\t3\t-0\t12345.678901234567\n' > "$T/f64.tsv"
afs-pack -k table -a row:2 -a col "$T/f64.tsv" | afs-dump | cmp -s - "$T/f64.tsv"
ok $? "f64 values round-trip exactly with %.17g"
printf 'row\tcol.0\tcol.1\n0\t-2147483648\t2147483647\n1\t0\t7\n' > "$T/i32.tsv"
afs-pack -k table -t i32 -a row:2 -a col "$T/i32.tsv" | afs-dump | cmp -s - "$T/i32.tsv"
ok $? "i32 round-trips"
printf 'row\tcol\tr\tg\tb\n0\t0\t0\t128\t255\n0\t1\t1\t2\t3\n' > "$T/u8.tsv"
afs-pack -k image -t u8 -m role=color -a row:1 -a col:2 -a channel "$T/u8.tsv" | afs-dump | cmp -s - "$T/u8.tsv"
ok $? "u8 image with channel labels round-trips"
printf 'row\tcol\tr\tg\tb\n0\t0\t0\t128\t256\n0\t1\t1\t2\t3\n' > "$T/u8bad.tsv"
err=$(afs-pack -k image -t u8 -a row:1 -a col:2 -a channel "$T/u8bad.tsv" 2>&1 >/dev/null)
is "$err" "afs-pack: $T/u8bad.tsv: line 2: '256' is not a u8 value" "out-of-range u8 named with its line"
printf 'row\tcol.0\n0\t1\n2\t1\n' > "$T/order.tsv"
err=$(afs-pack -k table -a row:2 -a col "$T/order.tsv" 2>&1 >/dev/null)
is "$err" "afs-pack: $T/order.tsv: line 3: index '2' of axis row out of order, expected 1" "rows out of order are refused"

# Listing: shape, sampling, labels and provenance.
info=$(afs-info "$T/rho.afs")
like "$info" "^$T/rho.afs: frame 1: rho f32 material=2 x theta_h=2 \\(uniform 0 $PI2\\) x channel=3" "afs-info prints kind, type, shape and sampling"
like "$info" "labels channel: R G B" "afs-info prints labels"
like "$info" "meta program=afs-pack" "provenance names the program"
like "$info" "meta args=-k rho -t f32 -a material:2" "provenance keeps the arguments intact"

# Concatenation and frame selection.
afs-pack -k table -a row:2 -a col "$T/f64.tsv" > "$T/f64.afs"
cat "$T/rho.afs" "$T/f64.afs" > "$T/two.afs"
is "$(afs-info --check "$T/two.afs")" "$T/two.afs: 2 frames ok" "cat of two streams is a two-frame stream"
afs-dump -f 2 "$T/two.afs" | cmp -s - "$T/f64.tsv"
ok $? "afs-dump -f 2 selects the second frame"
is "$(afs-dump "$T/two.afs" | grep -c '^$')" "1" "frames are separated by one empty line"
is "$(afs-dump --coords "$T/rho.afs" | sed -n 3p | cut -f2)" "$PI2" "--coords prints sample positions"
err=$(afs-dump -f 3 "$T/two.afs" 2>&1)
is "$err" "afs-dump: $T/two.afs: no frame 3 (the stream has 2)" "a missing frame is named"

# Determinism: the same inputs give the same bytes.
afs-pack -k rho -t f32 -a material:2 -a theta_h:2:uniform:0:$PI2 -a channel "$T/rho.tsv" | cmp -s - "$T/rho.afs"
ok $? "a rerun writes identical bytes"

# Atomic output: a failed run leaves an existing file as it was and no temporary.
cp "$T/rho.afs" "$T/keep.afs"
afs-pack -k table -a row:3 -a col -o "$T/keep.afs" "$T/f64.tsv" 2>/dev/null
ok $((! $?)) "a short table fails"
cmp -s "$T/keep.afs" "$T/rho.afs"
ok $? "and leaves the existing output untouched"
is "$(ls "$T" | grep -c tmp)" "0" "and leaves no temporary behind"
afs-pack -k table -a row:2 -a col -o "$T/new.afs" "$T/f64.tsv"
cmp -s "$T/new.afs" "$T/f64.afs"
ok $? "-o FILE writes the same bytes as stdout"

# A closed pipe is quiet.
awk 'BEGIN { print "row\tcol.0"; for (i = 0; i < 200000; i++) print i "\t" i * 0.5 }' > "$T/big.tsv"
afs-pack -k table -a row:200000 -a col "$T/big.tsv" > "$T/big.afs"
err=$(afs-dump "$T/big.afs" 2>&1 | head -n 2 | tail -n 1)
is "$err" "0	0" "afs-dump | head: the output is right"
err=$( (afs-dump "$T/big.afs" | head -n 1 >/dev/null) 2>&1)
is "$err" "" "afs-dump | head: nothing on stderr"

# --help comes from the man page; usage errors exit 2.
afs-info --help | grep -q '^usage: afs-info \[--check\] \[FILE...\]$'
ok $? "--help prints the man page's synopsis"
afs-dump --nosuch >/dev/null 2>&1
is $? 2 "an unknown option exits 2"
like "$(afs-pack --version)" "^afs-pack \\(appfab\\) [0-9]" "--version"

# The Python reader agrees with the C reader.
if $PY -c 'import numpy' 2>/dev/null; then
	got=$(PYTHONPATH=$TOP/formats $PY -c '
import afs, sys
fr = list(afs.read(sys.argv[1]))
r = fr[0]
print(r.kind, r.data.shape, r.data[1, 1, 1], repr(r.axis("theta_h").coords()[1]), r.axis("channel").labels, r.meta["program"])
print(fr[1].data[0, 2])' "$T/two.afs")
	is "$got" "rho (2, 2, 3) 5.5 1.5707963267948966 ['R', 'G', 'B'] afs-pack
1.7976931348623157e+308" "formats/afs.py reads what the C writer wrote"
	$PY "$TOP/tests/mkbad.py" payload-crc "$T/rho.afs" "$T/bad.afs"
	err=$(PYTHONPATH=$TOP/formats $PY -c 'import afs, sys; list(afs.read(sys.argv[1]))' "$T/bad.afs" 2>&1 | tail -1)
	is "$err" "afs.FormatError: payload CRC mismatch" "formats/afs.py catches a corrupt payload"
else
	skip "python3-numpy absent: formats/afs.py not tested"
	skip "python3-numpy absent"
fi
done_testing
