#!/bin/sh
# Docs kept in step with the code: a man page per program with the sections users
# look for, --help generated from it, and the README's program list complete.
. "$(dirname "$0")/lib.sh"
progs=$(sed -n 's/^PROGS = //p' "$TOP/Makefile")
for p in $progs; do
	m=$TOP/bin/$p.1
	for s in NAME SYNOPSIS DESCRIPTION OPTIONS '"EXIT STATUS"' EXAMPLES; do
		grep -q "^\.SH $(echo "$s" | tr -d '"')\$" "$m" 2>/dev/null || grep -q "^\.SH $s\$" "$m" 2>/dev/null
		ok $? "$p(1) has a $s section"
	done
	w=$(LC_ALL=C groff -man -ww -z "$m" 2>&1)
	is "$w" "" "$p(1) renders without roff warnings"
	syn=$(awk -v prog="$p" -f "$TOP/lib/stream/man2usage.awk" "$m" | sed -n 's/^\t"usage: \(.*\)\\n"[;]*$/\1/p' | head -1)
	like "$($p --help | sed -n 2,3p)" "usage: " "$p --help prints a usage"
	is "$($p --help | grep '^usage: ')" "usage: $(echo "$syn" | sed 's/\\"/"/g')" "$p --help matches its man page"
	h=$($p --help)
	case $h in *"see above"*) ok 1 "$p --help says 'see above'" ;; *) ok 0 "$p --help never says 'see above'" ;; esac
	ex=$(awk '/^\.SH EXAMPLES/ { e = 1; next } /^\.SH/ { e = 0 } e && !/^\./ { print; exit }' "$m" | sed 's/\\-/-/g; s/\\f[BIRP]//g')
	like "$h" "$(printf '%s' "$ex" | sed 's/[][\.*^$|+?(){}]/\\&/g')" "$p --help shows the man page's first example"
	like "$h" "$(sed -n '/^\.SH DESCRIPTION/{n;n;p;q}' "$m" | sed 's/\\-/-/g; s/\\f[BIRP]//g' | cut -d' ' -f1-4 | sed 's/[][\.*^$|+?(){}]/\\&/g')" "$p --help shows the description"
	# the program's opening comment begins with its man page's NAME line
	name=$(sed -n '/^\.SH NAME/{n;p;q}' "$m" | sed 's/ \\- /: /; s/\\-/-/g')
	head=$(awk '{ e = /\*\//; sub(/^\/\* /, ""); sub(/^ \* ?/, ""); sub(/ ?\*\/.*/, "") }
		$0 == "" { exit } { printf "%s%s", (NR > 1 ? " " : ""), $0 } e { exit }' "$TOP/bin/$p.c")
	is "$head" "$name." "bin/$p.c opens with its NAME line"
	grep -q "^| \`$p\` " "$TOP/README.md"
	ok $? "README lists $p"
done
done_testing
