#!/bin/sh
# The README's three jobs run as written, from a folder that looks like the top
# folder, and make the files the README says; each guide shows the same job. The
# README stays a page a newcomer reads in minutes.
. "$(dirname "$0")/lib.sh"
ln -s "$TOP/examples" "$T/examples"
ln -s "$APPFAB_BIN" "$T/bin"
# the indented lines under "### TITLE" in the README's "## Three jobs"
job() {
	awk -v t="$1" '/^## / { in3 = ($0 == "## Three jobs") } in3 && /^### / { w = (substr($0, 5) == t); next }
		in3 && w && /^    / { sub(/^    /, ""); print }' "$TOP/README.md"
}
run() {  # TITLE GUIDE OUTPUTS...
	title=$1 guide=$2
	shift 2
	d=$T/$(echo "$title" | tr -c 'a-z\n' '_')
	mkdir "$d" && ln -s "$T/examples" "$d/examples" && ln -s "$T/bin" "$d/bin"
	job "$title" > "$d/job.sh"
	lt=$(wc -l < "$d/job.sh" | tr -d ' ')
	[ "$lt" -ge 3 ]; ok $? "the README shows the job '$title' ($lt lines)"
	(cd "$d" && sh -e job.sh > out.log 2> err.log)
	ok $? "and it runs as written"
	[ $? -eq 0 ] || sed 's/^/# /' "$d/err.log" | tail -5
	miss=
	for f in "$@"; do [ -s "$d/$f" ] || miss="$miss $f"; done
	is "$miss" "" "and makes$(printf ' %s' "$@")"
	sed -n 's/^    //p' "$TOP/examples/$guide/README.md" > "$T/guide.txt"
	grep -vxFf "$T/guide.txt" "$d/job.sh" > "$T/extra"
	is "$(cat "$T/extra")" "" "examples/$guide/README.md shows the same job"
}
run "PBR maps to ink plates" reflectance inks.afs target.afs print.afs side.png plates/ink-black-gloss.tif plates/ink-black-gloss-dots.png
run "A surface to a fibre display" fibres dome.afs fibres.afs dome.3mf dome.png projector.png
run "A bump map to a magnetic-flake plan" magnetic plan.afs mask-01.png out.log
nl=$(wc -l < "$TOP/README.md" | tr -d ' ')
[ "$nl" -le 160 ]; ok $? "README.md is $nl lines (160 at most)"
done_testing
