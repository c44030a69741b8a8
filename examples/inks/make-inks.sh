#!/bin/sh
# make-inks.sh [DIR]: writes the synthetic ink sets of this folder (see README.md
# here) into DIR, this folder by default.
# They are made from analytic models with plausible parameters, not measured: the
# thesis's measured inks are not available. Rerun to regenerate; the test suite
# checks that the committed files are what this script writes.
set -eu
out=${1:-$(dirname "$0")}
mkdir -p "$out"
cd "$out"
awk -v OFS='\t' '
function clamp(v) { return v < 0 ? 0 : v > 1 ? 1 : v }
# subtractive stacks: white paper times each layer transmittance (once for the
# diffuse path: light already crosses each layer twice in the albedo; twice on foil)
function stack(s, c,   i, t, n, ch) {
	t = 1
	n = split(s, ch, "")
	for (i = 1; i <= n; i++) t *= T[ch[i], c]
	return t
}
function diffuse(name, s, gloss, scale,   c, kd) {
	kd = ""
	for (c = 1; c <= 3; c++) kd = kd (c > 1 ? "," : "") sprintf("%.4f", scale * W[c] * stack(s, c) * (gloss ? 0.92 : 1))
	if (gloss == 0) print name, "lambert", kd, "0.04", "0", "0.1", "1.5", "schlick" > f
	else print name, "ggx", kd, "0.04", sprintf("%.3f", scale), gloss, "1.5", "exact" > f
}
function foil(name, s, metal, coat, scale,   c, f0) {
	f0 = ""
	for (c = 1; c <= 3; c++) f0 = f0 (c > 1 ? "," : "") sprintf("%.4f", scale * F[metal, c] * stack(s, c) * stack(s, c))
	print name, "ggx", "0", f0, "0", coat ? 0.05 : 0.12, "1.5", "schlick" > f
}
# metallic ink: metal flakes in a binder, a rougher and dimmer metal than foil
function metallic(name, metal, alpha, scale,   c, f0) {
	f0 = ""
	for (c = 1; c <= 3; c++) f0 = f0 (c > 1 ? "," : "") sprintf("%.4f", scale * F[metal, c])
	print name, "ggx", "0", f0, "0", alpha, "1.5", "schlick" > f
}
BEGIN {
	split("0.80 0.80 0.78", W, " ")
	split("0.125 0.56 0.90", t, " "); for (c = 1; c <= 3; c++) T["C", c] = t[c]
	split("0.75 0.10 0.38", t, " "); for (c = 1; c <= 3; c++) T["M", c] = t[c]
	split("0.97 0.81 0.08", t, " "); for (c = 1; c <= 3; c++) T["Y", c] = t[c]
	split("0.04 0.04 0.04", t, " "); for (c = 1; c <= 3; c++) T["K", c] = t[c]
	split("0.93 0.93 0.91", t, " "); for (c = 1; c <= 3; c++) F["silver", c] = t[c]
	split("0.98 0.76 0.34", t, " "); for (c = 1; c <= 3; c++) F["gold", c] = t[c]
	for (c = 1; c <= 3; c++) { T["c", c] = sqrt(T["C", c]); T["m", c] = sqrt(T["M", c]); T["y", c] = sqrt(T["Y", c]) }
	hdr = "name\tmodel\tkd\tf0\tks\talpha\tior\tfresnel"

	# 12 inks in the spirit of thesis Figure 2.2: foil stacks in columns 4, 6, 10, 12
	f = "inks-12.tsv"; print hdr > f
	diffuse("white-matte", "", 0, 1);      diffuse("white-gloss", "", 0.06, 1)
	diffuse("cyan-matte", "C", 0, 1);      foil("silver-foil", "", "silver", 0, 1)
	diffuse("magenta-matte", "M", 0, 1);   foil("gold-foil", "", "gold", 0, 1)
	diffuse("yellow-matte", "Y", 0, 1);    diffuse("cyan-gloss", "C", 0.06, 1)
	diffuse("magenta-gloss", "M", 0.06, 1); foil("cyan-on-silver", "C", "silver", 0, 1)
	diffuse("yellow-gloss", "Y", 0.06, 1);  foil("gold-foil-gloss", "", "gold", 1, 1)
	close(f)

	# 22 inks a reflectance printer could lay down, the default set: white, CMY,
	# their overprints (red MY, green CY, blue CM) and black in matte and gloss
	# finishes, a black satin, silver and gold foil plain and under a gloss coat,
	# and a silver metallic ink
	f = "inks-22.tsv"; print hdr > f
	diffuse("white-matte", "", 0, 1);       diffuse("white-gloss", "", 0.06, 1)
	diffuse("cyan-matte", "C", 0, 1);       diffuse("cyan-gloss", "C", 0.06, 1)
	diffuse("magenta-matte", "M", 0, 1);    diffuse("magenta-gloss", "M", 0.06, 1)
	diffuse("yellow-matte", "Y", 0, 1);     diffuse("yellow-gloss", "Y", 0.06, 1)
	diffuse("red-matte", "MY", 0, 1);       diffuse("red-gloss", "MY", 0.06, 1)
	diffuse("green-matte", "CY", 0, 1);     diffuse("green-gloss", "CY", 0.06, 1)
	diffuse("blue-matte", "CM", 0, 1);      diffuse("blue-gloss", "CM", 0.06, 1)
	diffuse("black-matte", "K", 0, 1);      diffuse("black-gloss", "K", 0.06, 1)
	diffuse("black-satin", "K", 0.2, 1)
	foil("silver-foil", "", "silver", 0, 1); foil("silver-foil-gloss", "", "silver", 1, 1)
	foil("gold-foil", "", "gold", 0, 1);     foil("gold-foil-gloss", "", "gold", 1, 1)
	metallic("silver-metallic", "silver", 0.3, 0.7)
	close(f)

	# 57 stack combinations
	f = "inks-57.tsv"; print hdr > f
	n = split("white:,cyan:C,magenta:M,yellow:Y,blue:CM,green:CY,red:MY,darkbrown:CMY,black:K", S, ",")
	for (i = 1; i <= n; i++) { split(S[i], p, ":")
		diffuse(p[1] "-matte", p[2], 0, 1); diffuse(p[1] "-gloss", p[2], 0.06, 1) }
	n = split("plain:,cyan:C,magenta:M,yellow:Y,blue:CM,green:CY,red:MY", S, ",")
	for (i = 1; i <= n; i++) { split(S[i], p, ":")
		for (m = 1; m <= 2; m++) { metal = m == 1 ? "silver" : "gold"
			foil(p[1] "-on-" metal, p[2], metal, 0, 1); foil(p[1] "-on-" metal "-gloss", p[2], metal, 1, 1) } }
	n = split("lightcyan:c,lightmagenta:m,lightyellow:y", S, ",")
	for (i = 1; i <= n; i++) { split(S[i], p, ":")
		diffuse(p[1] "-matte", p[2], 0, 1); diffuse(p[1] "-gloss", p[2], 0.06, 1) }
	diffuse("grey25-matte", "", 0, 0.75); diffuse("grey50-matte", "", 0, 0.5)
	diffuse("grey75-matte", "", 0, 0.25)
	diffuse("white-satin", "", 0.2, 1); diffuse("black-satin", "K", 0.2, 1)
	close(f)
}'
# The restricted gamuts of the thesis, from the 12-ink set.
grep -v -e '-foil	' -e 'gold-foil-gloss' inks-12.tsv > inks-12-no-metallic.tsv
grep -v -e 'foil' -e 'on-silver' inks-12.tsv > inks-12-no-foil.tsv
grep -e '^name' -e 'lambert' inks-12.tsv > inks-12-diffuse.tsv
awk -F '\t' -v OFS='\t' 'NR == 1 { print; next }
	function s(v,   a, i, o) { n = split(v, a, ","); o = ""; for (i = 1; i <= n; i++) o = o (i > 1 ? "," : "") sprintf("%.4f", 0.9 * a[i]); return o }
	{ $3 = s($3); if ($2 == "ggx" && $8 == "schlick") $4 = s($4); if ($8 == "exact") $5 = s($5); print }' inks-12.tsv > inks-12-scaled90.tsv
