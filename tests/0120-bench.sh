#!/bin/sh
# make bench cannot break unseen: each bench script runs its steps on a tiny case
# (APPFAB_BENCH_TINY=1) to the end, and every line it prints is NAME VALUE UNIT.
# No figure is judged here: timings belong to make bench, not to tests.
. "$(dirname "$0")/lib.sh"
for b in "$TOP"/tests/bench/*.sh; do
	name=$(basename "$b")
	APPFAB_BENCH_TINY=1 PATH=$APPFAB_BIN:$PATH sh "$b" > "$T/out" 2> "$T/err"
	st=$?
	is "$st" 0 "bench $name runs to the end"
	[ "$st" -eq 0 ] || sed 's/^/#   /' "$T/err" | tail -5
	bad=$(grep -v -E '^[a-z0-9_.+-]+ [-+]?[0-9.e+-]+ [A-Za-z/%0-9_]+$' "$T/out" | head -3)
	is "$bad" "" "bench $name prints only NAME VALUE UNIT lines"
	like "$(wc -l < "$T/out")" '^ *[1-9][0-9]*$' "bench $name prints figures ($(wc -l < "$T/out" | tr -d ' '))"
done
# the compiled benchmarks (the plain build's: make test builds them there), on their
# tiny cases where they have one
: "${APPFAB_BUILD:=$TOP/build}"
for b in "$APPFAB_BUILD"/bench/*; do
	[ -x "$b" ] || { skip "no compiled benchmarks in $APPFAB_BUILD"; break; }
	(cd "$TOP" && APPFAB_BENCH_TINY=1 "$b") > "$T/out" 2> "$T/err"
	is "$?" 0 "bench $(basename "$b") runs"
	bad=$(grep -v -E '^[a-z0-9_.+-]+ [-+]?[0-9.e+-]+ [A-Za-z/%0-9_]+$' "$T/out" | head -3)
	is "$bad" "" "bench $(basename "$b") prints only NAME VALUE UNIT lines"
done
done_testing
