# man2usage.awk: turns a program's man page (roff, the one source of its docs) into
# the C strings its --help prints, so the two cannot drift apart.
function plain(s) {
	gsub(/\\f[BIRP]/, "", s); gsub(/\\-/, "-", s); gsub(/\\e/, "\\", s)
	gsub(/\\\(em/, "--", s); gsub(/\\&/, "", s)
	return s
}
function macro(s,   m, rest) {
	m = s; sub(/ .*/, "", m); rest = s; sub(/^[^ ]* ?/, "", rest)
	if (m == ".B" || m == ".I") return plain(rest)
	if (m == ".BR" || m == ".BI" || m == ".IR" || m == ".RB") { gsub(/"/, "", rest); gsub(/ /, "", rest); return plain(rest) }
	return ""
}
function cstr(s) { gsub(/\\/, "\\\\", s); gsub(/"/, "\\\"", s); return "\"" s "\\n\"" }
/^\.SH/ { sec = $2; for (i = 3; i <= NF; i++) sec = sec " " $i; gsub(/"/, "", sec); tp = 0; next }
sec == "NAME" && !/^\./ { name = plain($0); next }
sec == "SYNOPSIS" {
	if (/^\.(br|PP)/) { if (syn != "") syn = syn "\n"; next }
	line = /^\./ ? macro($0) : plain($0)
	if (line == "") next
	syn = syn (syn == "" || syn ~ /\n$/ ? "" : " ") line; next
}
sec == "OPTIONS" {
	if (/^\.TP/) { tp = 1; next }
	if (/^\.(PP|P|LP)/) { opts = opts "\n"; next }
	if (/^\.(RS|RE|EX|EE|nf|fi)/) next
	line = /^\./ ? macro($0) : plain($0)
	if (tp) { opts = opts "  " line "\n"; tp = 0 } else opts = opts "        " line "\n"
}
END {
	n = split(syn, s, "\n")
	print "/* generated from the man page by lib/stream/man2usage.awk; do not edit */"
	printf "const char usage_synopsis[] ="
	for (i = 1; i <= n; i++) printf "\n\t%s", cstr((i == 1 ? "usage: " : "       ") s[i])
	print ";"
	printf "const char usage_text[] =\n\t%s", cstr(name)
	printf "\n\t%s", cstr("")
	for (i = 1; i <= n; i++) printf "\n\t%s", cstr((i == 1 ? "usage: " : "       ") s[i])
	printf "\n\t%s", cstr("")
	m = split(opts, o, "\n")
	for (i = 1; i < m; i++) printf "\n\t%s", cstr(o[i])
	printf "\n\t%s", cstr("")
	printf "\n\t%s;\n", cstr("Exit status: 0 success, 1 error, 2 usage error. See " prog "(1).")
}
