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
# the description, as paragraphs of plain text (--help shows it, so "see above" in
# an option refers to something the reader has)
sec == "DESCRIPTION" {
	if (/^\.(PP|P|LP|TP|IP)/) { if (para != "") { np++; pars[np] = para; para = "" } next }
	if (/^\.(RS|RE|EX|EE|nf|fi|br)/) next
	line = /^\./ ? macro($0) : plain($0)
	if (line != "") para = para (para == "" ? "" : " ") line
	next
}
function wrap(p,   w, n, i, out, cur) {
	n = split(p, w, " "); out = ""; cur = ""
	for (i = 1; i <= n; i++) {
		if (cur != "" && length(cur) + 1 + length(w[i]) > 80) { out = out cur "\n"; cur = w[i] }
		else cur = cur (cur == "" ? "" : " ") w[i]
	}
	return out cur "\n"
}
sec == "EXAMPLES" {
	if (/^\.(EX|EE|nf|fi|RS|RE|br)/) next
	if (/^\.(PP|P|LP)/) { ex = ex "\n"; next }
	line = /^\./ ? macro($0) : plain($0)
	if (line != "") ex = ex "  " line "\n"
	next
}
sec == "OPTIONS" {
	if (/^\.TP/) { tp = 1; next }
	if (/^\.(PP|P|LP)/) { opts = opts "\n"; next }
	if (/^\.(RS|RE|EX|EE|nf|fi)/) next
	line = /^\./ ? macro($0) : plain($0)
	if (tp) { opts = opts "  " line "\n"; tp = 0 } else opts = opts "        " line "\n"
}
END {
	if (para != "") { np++; pars[np] = para }
	desc = ""
	for (i = 1; i <= np; i++) desc = desc (i > 1 ? "\n" : "") wrap(pars[i])
	n = split(syn, s, "\n")
	print "/* generated from the man page by lib/stream/man2usage.awk; do not edit */"
	printf "const char usage_synopsis[] ="
	for (i = 1; i <= n; i++) printf "\n\t%s", cstr((i == 1 ? "usage: " : "       ") s[i])
	print ";"
	printf "const char usage_text[] =\n\t%s", cstr(name)
	printf "\n\t%s", cstr("")
	for (i = 1; i <= n; i++) printf "\n\t%s", cstr((i == 1 ? "usage: " : "       ") s[i])
	printf "\n\t%s", cstr("")
	m = split(desc, o, "\n")
	for (i = 1; i < m; i++) printf "\n\t%s", cstr(o[i])
	printf "\n\t%s", cstr("")
	m = split(opts, o, "\n")
	for (i = 1; i < m; i++) printf "\n\t%s", cstr(o[i])
	printf "\n\t%s", cstr("")
	if (ex != "") {
		printf "\n\t%s", cstr("Example:")
		m = split(ex, o, "\n")
		for (i = 1; i < m; i++) printf "\n\t%s", cstr(o[i])
		printf "\n\t%s", cstr("")
	}
	printf "\n\t%s;\n", cstr("Exit status: 0 success, 1 error, 2 usage error. See " prog "(1).")
}
