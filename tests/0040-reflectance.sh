#!/bin/sh
# rho-sample, env-precompute, metric and render as programs.
. "$(dirname "$0")/lib.sh"
ABC=$TOP/examples/merl/merl-abc.tsv

# Lambert: every sample is kd / pi, in every cell.
rho-sample --model lambert --kd 0.5,0.25,1 --name white > "$T/lam.afs"
ok $? "rho-sample --model lambert"
got=$(afs-dump "$T/lam.afs" | awk 'function off(x, y) { d = x / y - 1; return d > 1e-12 || d < -1e-12 }
	NR > 1 { if (off($3, 0.5 / 3.141592653589793) || off($5, 1 / 3.141592653589793)) bad++ } END { print NR - 1, bad + 0 }')
is "$got" "90 0" "Lambert curves are kd/pi at all 90 samples"
like "$(afs-info "$T/lam.afs")" "theta_h=90 \\(midpoint 0 1.5707963267948966\\)" "theta_h: 90 cell centres of [0, pi/2]"
like "$(afs-info "$T/lam.afs")" "meta reduction=mean:45" "the reduction is recorded"

# The MERL path: our writer, then our reader, against the model itself.
rho-sample --model ward --kd 0.2,0.3,0.1 --ks 0.1 --alpha 0.12 > "$T/ward.afs"
rho-sample --model ward --kd 0.2,0.3,0.1 --ks 0.1 --alpha 0.12 --write-merl "$T/ward.binary"
is "$(wc -c < "$T/ward.binary" | tr -d ' ')" 34992012 "--write-merl writes a MERL-sized file"
rho-sample --merl "$T/ward.binary" > "$T/ward-merl.afs"
ok $? "rho-sample --merl reads it"
like "$(afs-info "$T/ward-merl.afs")" "labels material: ward$" "the material is named after the file"
worst=$(paste "$T/ward.afs.tsv" 2>/dev/null; afs-dump "$T/ward.afs" > "$T/a.tsv"; afs-dump "$T/ward-merl.afs" > "$T/b.tsv"
	paste "$T/a.tsv" "$T/b.tsv" | awk 'NR > 1 { for (c = 3; c <= 5; c++) { r = $(c + 5) / $c - 1; if (r < 0) r = -r; if (r > m) m = r } } END { printf "%.4f", m }')
near "$worst" 0 0.01 "MERL-tabulated and analytic curves agree within 1% (got $worst)"

# The fitted MERL set.
rho-sample --model abc --table "$ABC" > "$T/merl.afs"
ok $? "rho-sample --model abc --table merl-abc.tsv"
like "$(afs-info "$T/merl.afs")" "material=100 x theta_h=90" "100 materials"
is "$(afs-dump "$T/merl.afs" | awk '$1 == 16 && $2 == 89 { print ($3 > 0) }')" 1 "every cell has a value"

# Parameters that make no sense are refused, with exit 1 and nothing written.
err=$(rho-sample --model ward --kd 0.2 --ks 0.1 --alpha -0.1 -o "$T/x.afs" 2>&1); st=$?
is "$st" 1 "negative roughness: exit 1"
is "$err" "rho-sample: ward: roughness alpha must be finite and > 0 (got -0.1)" "negative roughness: the message says why"
[ ! -e "$T/x.afs" ]; ok $? "negative roughness: nothing written"
printf 'name\tkd\talpha\nm\t0.1\tnan\n' > "$T/nan.tsv"
err=$(rho-sample --model ward --table "$T/nan.tsv" 2>&1)
is "$err" "rho-sample: $T/nan.tsv: line 2: roughness alpha must be finite and > 0 (got nan)" "NaN in a table names file and line"
head -c 1000 "$T/ward.binary" > "$T/short.binary"
err=$(rho-sample --merl "$T/short.binary" 2>&1)
is "$err" "rho-sample: $T/short.binary: MERL file has 1000 bytes, expected 34992012" "a short MERL file"

# env-precompute: the normalisation and the point light.
env-precompute --env 1/f > "$T/A.afs"
ok $? "env-precompute --env 1/f"
c=$(afs-dump -f 1 "$T/A.afs" | awk 'NR == 2 { for (i = 2; i <= NF; i++) s += $i; printf "%.6f", s / 3.141592653589793 }')
near "$c" 1 1e-4 "a white Lambertian sphere renders to 1 at the centre ($c)"
env-precompute --env point --theta-o 4 --theta-h 4 > "$T/P.afs"
is "$(afs-dump "$T/P.afs" | awk 'NR == 3 { printf "%.6f %.6f", $2, $3 }')" "0.000000 2.612139" "point light: A = pi cos(theta_o) on the diagonal (theta_o = 3 pi / 16)"
# every row holds pi cos(theta_o), read between the two theta_h samples nearest
# theta_o (so a line through them gives theta_o back) or, beyond the first or the
# last sample, from that one; on grids whose samples meet theta_o (18:540, 7:7) and
# whose do not (90:7, 90:33, 45:90)
for g in 18:540 18:720 18:180 90:7 90:33 90:1000 45:90 7:7; do
	c=$(env-precompute -q --env point --theta-o ${g%:*} --theta-h ${g#*:} | afs-dump | awk -v no=${g%:*} -v nh=${g#*:} 'NR > 1 {
		pi = 3.141592653589793; s = 0; n = 0; m = 0; to = ($1 + 0.5) * pi / 2 / no
		for (i = 2; i <= NF; i++) if ($i != 0) { s += $i; n++; m += $i * (i - 1.5) * pi / 2 / nh; if (n == 2 && i != last + 1) n = 9; last = i }
		want = pi * cos(to)
		if (n > 2 || (s - want) ^ 2 > 1e-18 * want ^ 2) bad++
		else if (to > 0.5 * pi / 2 / nh && to < (nh - 0.5) * pi / 2 / nh && (m / s - to) ^ 2 > 1e-20) bad++ } END { print bad + 0 }')
	is "$c" 0 "point light, theta_o $g theta_h: every row is pi cos(theta_o), between the nearest samples"
done
printf 'theta_deg\tvalue\n0\t1\n180\t1\n' > "$T/const.tsv"
env-precompute --profile "$T/const.tsv" --theta-o 90 > "$T/C.afs"
# a constant environment lights a Lambertian sphere evenly: I = 1 everywhere
c=$(afs-dump "$T/C.afs" | awk 'NR > 1 { s = 0; for (i = 2; i <= NF; i++) s += $i; s /= 3.141592653589793; if (s < lo || NR == 2) lo = s; if (s > hi) hi = s } END { printf "%.4f %.4f", lo, hi }')
is "$c" "1.0000 1.0000" "a uniform environment renders a white Lambertian sphere flat"

# metric: identity, symmetry, mismatched axes.
metric "$T/merl.afs" > "$T/D.afs"
ok $? "metric on the MERL set"
is "$(afs-dump "$T/D.afs" | awk 'NR > 1 { if ($(NR) != 0) bad++ } END { print bad + 0 }')" 0 "zero diagonal"
# two files of the same set: every pair computed both ways (one file computes each
# pair once and mirrors it, which a symmetry check could not see through)
cp "$T/merl.afs" "$T/merl2.afs"
metric "$T/merl.afs" "$T/merl2.afs" > "$T/D2.afs"
asym=$(afs-dump "$T/D2.afs" | awk 'NR > 1 { for (j = 2; j <= NF; j++) d[NR - 2, j - 2] = $j; n = NR - 1 } END { for (i = 0; i < n; i++) for (j = 0; j < n; j++) { e = d[i, j] - d[j, i]; if (e < 0) e = -e; if (e > 1e-9 * (d[i, j] + 1e-300)) bad++ } print bad + 0 }')
is "$asym" 0 "symmetric: d(a, b) = d(b, a) computed apart, to 1e-9 relative"
is "$(afs-dump "$T/D2.afs" | tail -n +2 | md5sum)" "$(afs-dump "$T/D.afs" | tail -n +2 | md5sum)" "... and the mirrored matrix is the same"
metric "$T/merl.afs" "$T/lam.afs" > "$T/AB.afs"
like "$(afs-info "$T/AB.afs")" "row=100 x col=1" "set against set"
rho-sample --model lambert --kd 0.5 --samples 45 > "$T/lam45.afs"
err=$(metric --angular "$T/A.afs" "$T/lam45.afs" 2>&1); st=$?
is "$st" 1 "mismatched theta_h axes: exit 1"
like "$err" "^metric: $T/A.afs: frame 1: theta_h axis \\(90 samples\\) does not match the curves' \\(45 samples" "mismatched theta_h axes: named"
# render takes its environment through the same code as metric: the same check
err=$(render --angular "$T/A.afs" -o "$T/x.png" "$T/lam45.afs" 2>&1); st=$?
like "$st:$err" "^1:render: $T/A.afs: frame 1: theta_h axis \\(90 samples\\) does not match the curves' \\(45 samples" "render: mismatched theta_h axes refused as metric refuses them"
err=$(render --env sunny -o "$T/x.png" "$T/lam45.afs" 2>&1); st=$?
is "$st:$(echo "$err" | head -1)" "2:render: --env: 'sunny' is not 1/f or point" "render: an unknown --env is a usage error"
# correlations against numpy's, over the same pairs (the upper triangle)
pycorr() {
	$PY - "$1" "$2" "$TOP/formats" <<'PY'
import sys
sys.path.insert(0, sys.argv[3])
import numpy as np, afs
a, b = (np.asarray(list(afs.read(f))[0].data, float) for f in sys.argv[1:3])
i, j = np.triu_indices(a.shape[0], 1)
x, y = a[i, j], b[i, j]
rank = lambda v: np.argsort(np.argsort(v)).astype(float)
print("%.6f %.6f" % (np.corrcoef(x, y)[0, 1], np.corrcoef(rank(x), rank(y))[0, 1]))
PY
}
for m in point rgb l2 cosine; do
	metric --metric $m "$T/merl.afs" > "$T/D-$m.afs"
	ok $? "metric --metric $m"
done
got=$(metric --correlate "$T/D.afs" "$T/D-point.afs" | awk '$1 == "pearson" || $1 == "spearman" { printf "%s ", $2 }')
set -- $(pycorr "$T/D.afs" "$T/D-point.afs")
set -- $got $1 $2
near "$1" "$3" 1e-6 "metric --correlate: Pearson of 1/f and point as numpy computes it ($1)"
near "$2" "$4" 1e-6 "metric --correlate: Spearman of 1/f and point as numpy computes it ($2)"
got=$(metric --correlate "$T/D.afs" "$T/D-l2.afs" | awk '$1 == "pearson" { print $2 }')
set -- $(pycorr "$T/D.afs" "$T/D-l2.afs")
near "$got" "$1" 1e-6 "metric --correlate: Pearson of 1/f and L2 as numpy computes it ($got)"

# render: a picture whose centre pixel is what the normalisation says.
render --env point --size 65 --no-labels -o "$T/white.png" "$T/lam.afs"
ok $? "render writes a PNG"
is "$($PY "$TOP/tests/pngread.py" "$T/white.png" 40 40)" "81 81 3
188 137 255" "point light at the camera: the centre of a sphere of albedo (0.5, 0.25, 1) is (0.5, 0.25, 1), sRGB-encoded"
render --size 32 -o "$T/merl.png" "$T/merl.afs"
like "$($PY "$TOP/tests/pngread.py" "$T/merl.png")" "^292 " "a grid of 8 columns"
render -o "$T/bad.xyz" "$T/lam.afs" 2>/dev/null
is $? 1 "an unknown picture format is an error"
[ -z "$(ls "$T" | grep tmp)" ]; ok $? "and leaves no temporary"

# pbr-svbrdf: one pixel is rho-sample's GGX, in both conventions and with an sRGB map
pack() { afs-pack -k rho -t f64 -a material:$1 -a theta_h:90:midpoint:0:1.5707963267948966 -a channel; }
worst() {  # largest relative difference between an svBRDF's pixels and curves, per theta_h sample and channel
	afs-dump "$1" > "$T/sv.tsv"; $PY "$TOP/tests/svcurves.py" "$T/sv.tsv" | pack "$3" > "$T/flat.afs"
	afs-dump "$T/flat.afs" | tail -n +2 > "$T/a.tsv"; afs-dump "$2" | tail -n +2 > "$T/b.tsv"
	paste "$T/a.tsv" "$T/b.tsv" | awk '{ for (c = 3; c <= 5; c++) { d = $c - $(c + 5); d = d < 0 ? -d : d; m = $(c + 5) > 1e-3 ? $(c + 5) : 1e-3; if (d / m > w) w = d / m } } END { printf "%.1e", w }'
}
pbr-svbrdf --base-color 0.8,0.4,0.2 --metallic 0.3 --roughness 0.5 > "$T/p1.afs"
ok $? "pbr-svbrdf with constant maps"
rho-sample --model ggx --kd 0.56,0.28,0.14 --f0 0.268,0.148,0.088 --alpha 0.25 > "$T/r1.afs"
w=$(worst "$T/p1.afs" "$T/r1.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 1e-6) }'; ok $? "metallic/roughness: kd = b (1 - m), f0 = 0.04 (1 - m) + b m, alpha = r^2 (relative difference $w)"
pbr-svbrdf --diffuse 0.2,0.3,0.4 --specular 0.5,0.6,0.7 --glossiness 0.3 > "$T/p2.afs"
rho-sample --model ggx --kd 0.2,0.3,0.4 --f0 0.5,0.6,0.7 --alpha 0.49 > "$T/r2.afs"
w=$(worst "$T/p2.afs" "$T/r2.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 1e-6) }'; ok $? "specular/glossiness: alpha = (1 - g)^2 (relative difference $w)"
$PY -c "import sys; sys.path.insert(0, '$TOP/tests'); import mkmaps; mkmaps.write_png('$T/b128.png', 1, 1, 3, lambda x, y: (128 / 255.0,) * 3, 8)"
pbr-svbrdf --base-color "$T/b128.png" --metallic 0 --roughness 0.5 > "$T/p3.afs"
rho-sample --model ggx --kd 0.21586050011389926 --f0 0.04 --alpha 0.25 > "$T/r3.afs"
w=$(worst "$T/p3.afs" "$T/r3.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 1e-6) }'; ok $? "an 8-bit base colour of 128 is sRGB-decoded to 0.2159 (relative difference $w)"
# an alpha channel (opacity, common in base-colour PNGs) is not multiplied in:
# OpenImageIO does that by default, and halved this 128 before the sRGB decoding
$PY -c "import sys; sys.path.insert(0, '$TOP/tests'); import mkmaps; mkmaps.write_png('$T/b128a.png', 1, 1, 4, lambda x, y: (128 / 255.0,) * 3 + (0.5,), 8)"
pbr-svbrdf --base-color "$T/b128a.png" --metallic 0 --roughness 0.5 > "$T/p3a.afs"
w=$(worst "$T/p3a.afs" "$T/r3.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 1e-6) }'; ok $? "the same colour with alpha 0.5 beside it: alpha ignored, colour as stored (relative difference $w)"
pbr-svbrdf --base-color "$T/b128.png" --metallic 0 --roughness 0.5 --color-encoding linear > "$T/p4.afs"
w=$(worst "$T/p4.afs" "$T/r3.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w > 0.1) }'; ok $? "and --color-encoding linear does not decode it ($w)"
# an embedded ICC profile is honoured: Display P3 to linear sRGB by the published
# matrix (P3-D65 to sRGB, both D65; independent of lcms2 and of the profile's
# Bradford-adapted colorants)
$PY "$TOP/tests/mkmaps.py" png "$T/p3.png" 1 1 8 p3 0.8,0.6,0.3
kd=$(awk 'BEGIN { q[1] = 204; q[2] = 153; q[3] = 76
	for (c = 1; c <= 3; c++) { v = q[c] / 255; l[c] = v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055) ^ 2.4 }
	printf "%.9f,%.9f,%.9f", 1.2249401 * l[1] - 0.2249404 * l[2], -0.0420569 * l[1] + 1.0420571 * l[2], -0.0196376 * l[1] - 0.0786361 * l[2] + 1.0982735 * l[3] }')
pbr-svbrdf --base-color "$T/p3.png" --metallic 0 --roughness 0.5 > "$T/pp3.afs"
rho-sample --model ggx --kd "$kd" --f0 0.04 --alpha 0.25 > "$T/rp3.afs"
w=$(worst "$T/pp3.afs" "$T/rp3.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 2e-4) }'; ok $? "a Display P3 base colour (0.8, 0.6, 0.3) is linear sRGB $kd (relative difference $w)"
$PY "$TOP/tests/mkmaps.py" png "$T/p3red.png" 2 1 8 p3 0.8,0.6,0.3 1,0=1,0,0
pbr-svbrdf --base-color "$T/p3red.png" --metallic 0 --roughness 0.5 2> "$T/err" > "$T/pp3r.afs"
is "$?:$(cat "$T/err")" "0:pbr-svbrdf: 1 pixels of $T/p3red.png lie outside sRGB's gamut in its profile 'Display P3 (test)': clipped to it" "P3's red is outside sRGB: clipped, and said"
# a profile that is sRGB decodes by the formula (the same numbers as none), and a
# linear one not at all
$PY "$TOP/tests/mkmaps.py" png "$T/b128s.png" 1 1 8 srgb 0.50196078431372548,0.50196078431372548,0.50196078431372548
pbr-svbrdf --base-color "$T/b128s.png" --metallic 0 --roughness 0.5 > "$T/p3s.afs"
is "$(afs-dump "$T/p3s.afs" | md5sum)" "$(afs-dump "$T/p3.afs" | md5sum)" "an sRGB profile gives the bytes of no profile"
$PY "$TOP/tests/mkmaps.py" png "$T/b128l.png" 1 1 16 linear 0.21586050011389926,0.21586050011389926,0.21586050011389926
pbr-svbrdf --base-color "$T/b128l.png" --metallic 0 --roughness 0.5 > "$T/p3l.afs"
rho-sample --model ggx --kd "$(awk 'BEGIN { printf "%.9f", int(0.21586050011389926 * 65535 + 0.5) / 65535 }')" --f0 0.04 --alpha 0.25 > "$T/r3l.afs"
w=$(worst "$T/p3l.afs" "$T/r3l.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 1e-6) }'; ok $? "a 16-bit map with a linear profile is not sRGB-decoded (relative difference $w)"
$PY "$TOP/tests/mkmaps.py" png "$T/b128g.png" 1 1 16 gamma22 0.5,0.5,0.5
pbr-svbrdf --base-color "$T/b128g.png" --metallic 0 --roughness 0.5 > "$T/p3g.afs"
rho-sample --model ggx --kd "$(awk 'BEGIN { v = 0.5 ^ (563 / 256); printf "%.9f", v }')" --f0 0.04 --alpha 0.25 > "$T/r3g.afs"
w=$(worst "$T/p3g.afs" "$T/r3g.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 2e-4) }'; ok $? "a gamma 2.2 profile decodes by its gamma (relative difference $w)"
$PY "$TOP/tests/mkmaps.py" png "$T/g128.png" 1 1 8 grey 0.50196078431372548
pbr-svbrdf --base-color "$T/g128.png" --metallic 0 --roughness 0.5 > "$T/p3k.afs"
w=$(worst "$T/p3k.afs" "$T/r3.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 1e-6) }'; ok $? "a grey map with a grey sRGB profile: the formula's numbers ($w)"
# a float map's OpenEXR chromaticities are honoured: ACEScg (AP1, ACES white) to
# linear sRGB by the published matrix (Bradford from the ACES white to D65)
$PY "$TOP/tests/mkmaps.py" exr "$T/ap1.exr" 1 1 acescg 0.5,0.3,0.1
kd=$(awk 'BEGIN { r = 0.5; g = 0.3; b = 0.1
	printf "%.9f,%.9f,%.9f", 1.70505 * r - 0.62179 * g - 0.08326 * b, -0.13026 * r + 1.14080 * g - 0.01055 * b, -0.02400 * r - 0.12897 * g + 1.15297 * b }')
pbr-svbrdf --base-color "$T/ap1.exr" --metallic 0 --roughness 0.5 > "$T/pap1.afs"
rho-sample --model ggx --kd "$kd" --f0 0.04 --alpha 0.25 > "$T/rap1.afs"
w=$(worst "$T/pap1.afs" "$T/rap1.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 1e-4) }'; ok $? "an ACEScg EXR base colour (0.5, 0.3, 0.1) is linear sRGB $kd (relative difference $w)"
$PY "$TOP/tests/mkmaps.py" exr "$T/709.exr" 2 2 srgb 0.5,0.3,0.1
$PY "$TOP/tests/mkmaps.py" exr "$T/none.exr" 2 2 none 0.5,0.3,0.1
pbr-svbrdf --base-color "$T/709.exr" --metallic 0 --roughness 0.5 > "$T/p709.afs"
pbr-svbrdf --base-color "$T/none.exr" --metallic 0 --roughness 0.5 > "$T/pnone.afs"
is "$(afs-dump "$T/p709.afs" | md5sum)" "$(afs-dump "$T/pnone.afs" | md5sum)" "Rec. 709 chromaticities give the bytes of none"
# a scalar map's profile is not applied: roughness is a number, not a colour
$PY "$TOP/tests/mkmaps.py" tiff "$T/rp3.tif" 1 1 8 p3 0.5,0.5,0.5
pbr-svbrdf --base-color 0.5 --metallic 0 --roughness "$T/rp3.tif" > "$T/p3r.afs"
rho-sample --model ggx --kd 0.5 --f0 0.04 --alpha "$(awk 'BEGIN { printf "%.12f", (128 / 255) ^ 2 }')" > "$T/r3r.afs"
w=$(worst "$T/p3r.afs" "$T/r3r.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w < 1e-6) }'; ok $? "a roughness map's ICC profile is ignored (relative difference $w)"
pbr-svbrdf --base-color "$T/p3.png" --metallic 0 --roughness 0.5 --color-encoding srgb > "$T/pp3x.afs"
w=$(worst "$T/pp3x.afs" "$T/rp3.afs" 1)
awk -v w="$w" 'BEGIN { exit !(w > 0.05) }'; ok $? "--color-encoding srgb overrides the profile ($w)"
# equal roughness is reduced once: two values, two nodes, exact
$PY "$TOP/tests/mkmaps.py" pfm "$T/r2v.pfm" 2 1 0.3,0.3,0.3 1,0=0.7,0.7,0.7
pbr-svbrdf --base-color 0.5 --metallic 0 --roughness "$T/r2v.pfm" > "$T/p5.afs"
is "$(afs-info "$T/p5.afs" | awk '/labels material/ { $1 = $2 = ""; print }' | sed 's/^ *//')" "diffuse-R diffuse-G diffuse-B specular-R-r0.3000 specular-G-r0.3000 specular-B-r0.3000 fresnel-r0.3000 specular-R-r0.7000 specular-G-r0.7000 specular-B-r0.7000 fresnel-r0.7000" "two roughness values: one node each, nothing else"
printf 'name\tmodel\tkd\talpha\tf0\na\tggx\t0.5\t0.09\t0.04\nb\tggx\t0.5\t0.49\t0.04\n' > "$T/two.tsv"
rho-sample --table "$T/two.tsv" > "$T/r5.afs"
w=$(worst "$T/p5.afs" "$T/r5.afs" 2)
awk -v w="$w" 'BEGIN { exit !(w < 1e-6) }'; ok $? "and both pixels exact ($w)"
# 64 roughness values on 16 nodes: the interpolation error, dielectric and metal
$PY "$TOP/tests/mkmaps.py" gradient "$T/ramp.png" 64 16
for m in 0 1; do
	if [ $m = 0 ]; then b=0.5 f0=0.04 kd=0.5 lim=0.11; else b=0.9,0.6,0.3 f0=0.9,0.6,0.3 kd=0 lim=0.6; fi
	{ printf 'name\tmodel\tkd\talpha\tf0_r\tf0_g\tf0_b\n'; awk -v kd=$kd -v f0=$f0 'BEGIN { split(f0, f, ","); if (!(2 in f)) f[2] = f[3] = f[1]
		for (x = 0; x < 64; x++) { r = x / 63; if (r < 0.045) r = 0.045; printf "p%d\tggx\t%s\t%.17g\t%s\t%s\t%s\n", x, kd, r * r, f[1], f[2], f[3] } }'; } > "$T/ramp.tsv"
	rho-sample -q --table "$T/ramp.tsv" > "$T/exact.afs"
	pbr-svbrdf -q --base-color $b --metallic $m --roughness "$T/ramp.png" 2> "$T/err" > "$T/ramp.afs"
	afs-dump "$T/ramp.afs" > "$T/sv.tsv"; $PY "$TOP/tests/svcurves.py" "$T/sv.tsv" | pack 64 > "$T/flat.afs"
	d=$(metric -q "$T/flat.afs" "$T/exact.afs" | afs-dump | awk 'NR > 1 { if ($(NR) > m) m = $(NR) } END { printf "%.2f", m }')
	awk -v d="$d" -v l=$lim 'BEGIN { exit !(d <= l && d > 0) }'; ok $? "metallic $m: a 64-value roughness ramp on 16 nodes is at most $d Delta E from exact (formats/svbrdf.md: at most $lim)"
done
like "$(cat "$T/err")" "^pbr-svbrdf: 3 pixels had roughness below 0.045" "roughness below 0.045 is raised, and said"
# packed maps: glTF's metallic-roughness texture (occlusion R, roughness G, metallic
# B) read by channel gives the bytes of the same values as separate grey maps
$PY - "$TOP/tests" "$T" <<'PYEOF'
import sys; sys.path.insert(0, sys.argv[1]); import mkmaps
t = sys.argv[2]
rough = lambda x, y: ((x * 37 + y * 53) % 256) / 255.0
metal = lambda x, y: float((x * y) % 2)
occl = lambda x, y: ((x * 7 + y * 3) % 11) / 10.0
mkmaps.write_png(t + "/orm.png", 6, 5, 3, lambda x, y: (occl(x, y), rough(x, y), metal(x, y)), 8)
mkmaps.write_png(t + "/rough.png", 6, 5, 1, lambda x, y: (rough(x, y),), 8)
mkmaps.write_png(t + "/metal.png", 6, 5, 1, lambda x, y: (metal(x, y),), 8)
mkmaps.write_png(t + "/base.png", 6, 5, 3, lambda x, y: (x / 5.0, y / 4.0, 0.5), 8)
# glossiness (smoothness) in alpha: Unity's mask map, glTF's specular-glossiness
mkmaps.write_png(t + "/sg.png", 6, 5, 4, lambda x, y: (0.3, 0.5, 0.7, 1 - rough(x, y)), 8)
mkmaps.write_png(t + "/ga.png", 6, 5, 2, lambda x, y: (0.2, 1 - rough(x, y)), 8)
PYEOF
pbr-svbrdf -q --base-color "$T/base.png" --metallic "$T/orm.png:b" --roughness "$T/orm.png:g" > "$T/orm.afs" 2> /dev/null
ok $? "a packed map's channels as metallic (:b) and roughness (:g)"
pbr-svbrdf -q --base-color "$T/base.png" --metallic "$T/metal.png" --roughness "$T/rough.png" > "$T/grey.afs" 2> /dev/null
is "$(afs-dump "$T/orm.afs" | md5sum)" "$(afs-dump "$T/grey.afs" | md5sum)" "give the bytes of the same values as grey maps"
pbr-svbrdf -q --base-color "$T/base.png" --metallic "$T/orm.png" --roughness 0.5 > /dev/null 2> "$T/err"
is "$?:$(cat "$T/err")" "1:pbr-svbrdf: $T/orm.png: pixel (1, 0) is coloured (0.698039, 0.145098, 0); a scalar map must be grey (or name one channel: $T/orm.png:g)" "and without a channel the packed map is refused as coloured"
for g in sg ga; do
	pbr-svbrdf -q --base-color "$T/base.png" --metallic "$T/metal.png" --glossiness "$T/$g.png:a" > "$T/gl.afs" 2> /dev/null
	d=$(metric -q --pixels "$T/gl.afs" "$T/grey.afs" | afs-dump | awk 'NR > 1 && $3 > m { m = $3 } END { printf "%.1e", m }')
	awk -v d="$d" 'BEGIN { exit !(d != "" && d < 1e-3) }'; ok $? "glossiness from $g.png's alpha with the metallic convention: 1 - g is the roughness (largest difference $d Delta E)"
done
# weights that would not fit are refused before they are allocated, and nothing is written
err=$(pbr-svbrdf --base-color "$T/ramp.png" --metallic 0 --roughness 0.5 --max-memory 1e-6 -o "$T/big.afs" 2>&1)
is "$?:$(ls "$T" | grep -c '^big.afs')" "1:0" "--max-memory: exit 1 and no output"
like "$err" "^pbr-svbrdf: $T/ramp.png: bands of 32 rows of 64 pixels over 8 basis materials need about [0-9.e-]+ GiB, above --max-memory 1e-06 GiB$" "and the message says how much"
# A map that is no lat-long map: each program that reads one says so in one line
$PY "$TOP/tests/mkmaps.py" exr "$T/sq.exr" 2 2 none 0.5,0.3,0.1
rho-sample -q --model lambert --kd 0.5 -o "$T/lam1.afs"
for cmd in "env-precompute --like $T/lam1.afs --map" "render -o $T/sq.png --map" "metric -o $T/sq.afs --map" "env-precompute --spectrum"; do
	# shellcheck disable=SC2086
	err=$($cmd "$T/sq.exr" $(case $cmd in env-precompute*) ;; *) echo "$T/lam1.afs" ;; esac) 2>&1 > /dev/null)
	is "$?:$err" "1:${cmd%% *}: $T/sq.exr: 2 x 2 is not a lat-long map (width must be twice the height)" "${cmd%% *} refuses a square map"
done
err=$(render --map "$T/sq.exr" --view 0,0,0 -o "$T/sq.png" "$T/lam1.afs" 2>&1)
is "$?:$(echo "$err" | head -1)" "2:render: --view must not be zero" "render --view 0,0,0 is a usage error"
done_testing
