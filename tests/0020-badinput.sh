#!/bin/sh
# The bad-input table (tests/badinput.tsv): each program against each defect.
. "$(dirname "$0")/lib.sh"

# Good inputs of each kind, from which the defective ones are made.
printf 'material\ttheta_h\tR\tG\tB\n0\t0\t0.5\t0.25\t1\n0\t1\t0.125\t0.0625\t0.5\n' |
	afs-pack -k rho -t f32 -a material:1 -a theta_h:2:midpoint:0:1.5707963267948966 -a channel > "$T/good-rho.afs"
env-precompute --env 1/f --theta-o 4 --like "$T/good-rho.afs" > "$T/good-angular.afs"
rho-sample --model lambert --kd 0.5 --write-merl "$T/good.merl"
printf 'material\ttheta_h\tR\tG\tB\n0\t0\t0.5\t0.5\t0.5\n0\t1\t0.5\t0.5\t0.5\n1\t0\t0.1\t0.1\t0.1\n1\t1\t0.1\t0.1\t0.1\n' |
	afs-pack -k inks -a material:2 -l material=a,b -a theta_h:2:midpoint:0:1.5707963267948966 -a channel > "$T/good-inks.afs"
printf 'material\ttheta_h\tR\tG\tB\n0\t0\t0.5\t0.5\t0.5\n0\t1\t0.5\t0.5\t0.5\n1\t0\t0.1\t0.1\t0.1\n1\t1\t0.1\t0.1\t0.1\n' |
	afs-pack -k rho -a material:2 -l material=dark,light -a theta_h:2:midpoint:0:1.5707963267948966 -a channel > "$T/good-rho2.afs"
svbrdf-gen --case edge --size 4x2 "$T/good-rho2.afs" > "$T/good-svbrdf.afs"
project --inks "$T/good-inks.afs" --method cluster -k 2 --model-only -o "$T/good-model.afs" "$T/good-svbrdf.afs"
printf 'P2\n4 2\n255\n0 50 100 150 0 50 100 150\n' > "$T/bump.pgm"
field-plan --height "$T/bump.pgm" --levels 2 --align 0.05 --cure 0.02 --final-cure 0.01 -o "$T/good-field-plan.afs"
printf 'row\tcol.0\tcol.1\n0\t1\t2\n' | afs-pack -k table -a row:1 -a col > "$T/good-table.afs"
printf 'label\ttilt_deg\tazimuth_deg\twidth_deg\ttangent_deg\n0\t10\t0\t-\t-\n1\t0\t0\t15\t-\n' > "$T/good-targets.tsv"
printf 'P2\n4 2\n255\n0 1 1 0 0 1 1 0\n' > "$T/good-labels.pgm"
cp "$T/bump.pgm" "$T/good-image.pgm"
$PY "$TOP/tests/mkmaps.py" pfm "$T/good-pbr.pfm" 4 2 0.5,0.5,0.5
# a folder of maps as a texture site names them
mkdir "$T/good-maps"
$PY "$TOP/tests/mkmaps.py" png "$T/good-maps/stone_color.png" 4 2 8 none 0.5,0.4,0.3
$PY "$TOP/tests/mkmaps.py" png "$T/good-maps/stone_rough.png" 4 2 8 none 0.6
field-plan --write-calibration "$T/good-cal.tsv"
magnet-fit --simulate 0 --noise-mt 0 -o "$T/good-hall.tsv"
printf 'schedule\tintensity\tfull_field_mT\ttau\ttilt_deg\twidth_deg\tpolar_ratio\ncircular\t0\t9\t0\t0\t13\t-\ncircular\t1\t9\t0\t0\t9.5\t-\n' > "$T/good-lobes.tsv"

printf 'row\tcol.0\tcol.1\n0\t1\t2\n1\t3\t4\n' > "$T/good.tsv"
$PY "$TOP/examples/fibres/shapes.py" plane 20 4 > "$T/good.obj"
route --voxels 1000 -o "$T/good-route.afs" "$T/good.obj"
mesh-fibers -q --fibres 40 -o "$T/good-fibres.afs" "$T/good-route.afs"
printf 'P6 2 2 255\n123456789012' > "$T/good-texture.ppm"

# Programs reading TSV tables get their own defects.
tsv_cases='empty|empty input
truncated-table|line 3: the table ends early
not-a-number|line 2: .x1. is not a f64 value
short-row|line 2: 2 fields, expected 3
unreadable|cannot open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'

# MERL files
merl_cases='empty|MERL file has 0 bytes, expected|not a MERL file
truncated-merl|MERL file has 1000 bytes, expected 34992012
wrong-dims|MERL dimensions are 90 x 91 x 180, expected 90 x 90 x 180
long-merl|MERL file has 34992020 bytes, expected 34992012
unreadable|cannot open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'

# Meshes for route; the last few are good meshes made bad by arguments.
mesh_cases='empty|no vertices or no faces
not-manifold|not an oriented 2-manifold
not-disk|not a topological disk
degenerate|face [0-9]+ is degenerate
nan-coord|vertex [0-9]+ has a coordinate that is not a finite number
self-intersecting|the surface intersects itself
base-meets|the base at z = [-0-9.e]+ meets the surface
huge-grid|a grid of .* voxels needs about .* GiB
infeasible|the constraints are infeasible
unreadable|cannot open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'

# field-plan's own inputs: a target table, a target image, a magnet calibration.
targets_cases='empty|line 1: not a target table
bad-label|line 2: label 300 is not an integer in 0..255
far-width|line 3: lobe width 40 degrees is out of reach at tilt 0
far-tilt|line 2: tilt 80 degrees is outside \[0, 60\]
not-a-number|line 2: field 2 is not a finite number
unreadable|cannot open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'
image_cases='empty|cannot read image
not-an-image|cannot read image
steep|pixel \(0, 0\): tilt 76.0 degrees is beyond --max-tilt 60
unreadable|cannot read image: Could not open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'
# pbr-svbrdf's maps (PFM: floats, so values outside [0, 1] can be written)
pbr_cases='empty|cannot read image
not-an-image|cannot read image
out-of-range|value 1.5 at pixel \(1, 0\) is outside \[0, 1\]
nan|value nan at pixel \(0, 1\) is outside \[0, 1\]
other-size|1 x 1 pixels, but the other maps have 4 x 2
coloured|pixel \(0, 0\) is coloured \(0.5, 0.25, 0.5\); a scalar map must be grey
missing-channel|the map has 1 channel, so no .b. to read
grey-profile|its ICC profile is not RGB, but the image has 3 channels
corrupt-profile|its ICC profile \(208 bytes\) cannot be read
zero-chromaticities|its chromaticities \(0, 0; 0, 0; 0, 0; white 0, 0\) are not CIE xy coordinates
unreadable|cannot read image: Could not open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'
# pbr-svbrdf --maps: folders (found by the tags in the names) and glTF files
maps_cases='ambiguous|two base colour maps, stone_color.png and stone_diff.png: name one with an option
no-base|no base colour map \(a file whose name carries basecolor, .*\); name it with --base-color
no-roughness|no roughness map \(.*\); name it with --roughness or --glossiness
mixed-sizes|1 x 1 pixels, but the other maps have 4 x 2
gltf-missing|the base colour texture.s image .missing.png. is not there
gltf-remote|the base colour texture.s image .https://example.com/base.png. is not a local file
gltf-two|2 materials \(rock, gold\): choose one with --material NAME or INDEX
gltf-corrupt|not a readable glTF file
unreadable|no such folder or glTF file
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'
cal_cases='empty|line 1: not a calibration table
one-position|1 positions: at least 2 are needed
singular|the magnets. response is singular
not-a-number|line 2: field 4 is not a finite number
unreadable|cannot open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'

# magnet-fit's Hall-probe readings
hall_cases='empty|line 1: not a Hall-probe reading table
too-few|magnet 4 has 3 readings: at least 6 are needed
inconsistent|lines 2 and 127: magnet 0 reads .* mT/A apart at the same point: the readings are inconsistent
out-of-range|line 2: field 900 mT is beyond what these magnets make
bad-magnet|line 2: magnet 7 is not one of 0 to 4
not-a-number|line 2: field 4 is not a finite number
unreadable|cannot open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'

# lobe-fit's swatch measurements
lobes_cases='empty|line 1: not a swatch table
bad-schedule|line 2: schedule swirl is not circular, spiral or line
too-few|1 swatch: at least 2 are needed to fit anything
out-of-range|line 2: lobe width 900 degrees is outside \(0, 90\]
not-a-number|line 2: field 2 is not a finite number
unreadable|cannot open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'

# case name | expected stderr (extended regex, after "program: input: ")
cases='empty|empty input
truncated-header|frame 1: truncated header
truncated-payload|frame 1: truncated payload
bad-magic|frame 1: bad magic
bad-version|frame 1: unsupported version 2
header-crc|frame 1: header CRC mismatch
payload-crc|frame 1: payload CRC mismatch
absurd-dims|frame 1: (shape overflows|payload .* exceeds the limit|payload length|kind inks: axis material needs labels|kind polylines: channel axis needs labels)
nan|frame 1: NaN in payload
wrong-kind|frame 1: kind table, expected
unreadable|cannot open
unwritable|cannot create
devfull|write error: No space left on device|cannot create.*No space left on device'

mkplan() {  # mkplan CASE GOOD OUT: the good field plan with one defect
	np=$(afs-dump -f 1 "$2" | awk 'END { print NR - 1 }')
	set -- "$1" "$2" "$3" -m imax_a=0.7
	[ "$1" = no-imax ] && set -- "$1" "$2" "$3"
	[ "$1" = control-masks ] && set -- "$@" -m "masks=pm$(printf '\001')x"
	[ "$1" = c1-masks ] && set -- "$@" -m "masks=pm$(printf '\302\233')x"
	c=$1 good=$2 out=$3; shift 3
	afs-dump -f 1 "$good" | awk -F '\t' -v OFS='\t' -v c="$c" 'c == "fast-field" && NR == 3 { $11 = 20 } { print }' |
		afs-pack -k field-plan "$@" -a pass:"$np" -a channel > "$out"
	if [ "$c" = old-plan ]; then
		awk 'BEGIN { printf "row"; for (k = 0; k < 15; k++) printf "\tcol.%d", k; print ""
			for (m = 0; m < 5; m++) { printf "%d", m; for (k = 0; k < 15; k++) printf "\t0.1"; print "" } }'
	else
		afs-dump -f 2 "$good"
	fi | afs-pack -k table -a row:5 -a col >> "$out"
}

# The controller send-field meets is an input too: field-sim with one fault, the
# plan good. Exit 1, one line naming program and device, and no current sent.
controller_cases='silent|no announcement from the controller within 300 ms
old-firmware|the controller speaks protocol 1 with 5 channels
weak-driver|the controller.s limit is 500 mA, the plan needs 700 mA
long-watchdog|the controller.s watchdog is 5000 ms, above the 250 ms this run allows
weak-loop|magnet 0.s loop measures (39.9|40.0) ohm at 24.00 V, so it drives at most 60[0-2] mA
shorted-coil|the controller has tripped: over-current
locked-port|in use by another run \(locked\)
projector-hangs|the projector command .* did not finish within 0.3 s'
check_controller() {  # program args case want
	prog=$1 c=$3 want=$4 dev=$T/sim-$3.dev opt= plan=$T/good-field-plan.afs cargs=$2
	case $c in
	silent) opt=--no-announce; cargs="$cargs --announce-timeout 300" ;;
	old-firmware) opt="--announce-version 1" ;;
	weak-driver) opt="--limit 500" ;;
	long-watchdog) opt="--watchdog-ms 5000" ;;
	weak-loop) opt="--loop-ohm 40" ;;
	shorted-coil) opt="--short-after 5" ;;
	projector-hangs) printf '#!/bin/sh\nsleep 30\n' > "$T/hang.sh"; chmod +x "$T/hang.sh"
		cargs="$cargs --projector $T/hang.sh --projector-timeout 0.3" ;;
	esac
	# shellcheck disable=SC2086
	field-sim --link "$dev" --log "$T/sim.log" $opt &
	sim=$!
	for i in $(seq 50); do [ -e "$dev" ] && break; sleep 0.05; done
	holder=
	if [ "$c" = locked-port ]; then
		flock "$dev" sleep 30 &
		holder=$!
		sleep 0.2
	fi
	a=$(printf '%s' "$cargs" | sed "s#{dev}#$dev#g; s#{good-field-plan}#$plan#g")
	# shellcheck disable=SC2086
	$prog $a > "$T/stdout" 2> "$T/err"
	st=$?
	[ -n "$holder" ] && { kill $holder; wait $holder 2> /dev/null; }
	kill -TERM $sim; wait $sim
	name=$dev
	[ "$c" = projector-hangs ] && name="pass 1"
	is "$st" 1 "$prog $cargs: $c: exit 1"
	is "$(wc -l < "$T/err" | tr -d ' ')" 1 "$prog $cargs: $c: one line on stderr"
	like "$(cat "$T/err")" "^$prog: $name[^:]*: ($want)" "$prog $cargs: $c: message names program, device and defect"
	if [ "$c" = projector-hangs ] || [ "$c" = shorted-coil ]; then
		is "$(tail -n 2 "$T/sim.log" | cut -f3 | tr '\n' ' ')" "zero projector-off " "$prog $cargs: $c: the run ends zeroed"
	else
		is "$(awk -F '\t' '$3 == "set" { for (i = 4; i <= 8; i++) if ($i != 0) k++ } END { print k + 0 }' "$T/sim.log")" 0 "$prog $cargs: $c: no current sent"
	fi
}

check_case() {  # program args kind case want
	prog=$1 args=$2 kind=$3 c=$4 want=$5
	good=$T/good-$( [ "$kind" = any ] && echo rho || echo "$kind").afs
	[ "$kind" = tsv ] && good=$T/good.tsv
	[ "$kind" = merl ] && good=$T/good.merl
	[ "$kind" = mesh ] && good=$T/good.obj
	case $kind in targets|cal|hall|lobes) good=$T/good-$kind.tsv ;; image) good=$T/good-image.pgm ;; pbr) good=$T/good-pbr.pfm ;; maps) good=$T/good-maps ;; esac
	in=$T/in-$c.afs out=$T/out/result.afs extra=
	[ "$kind" = mesh ] && in=$T/in-$c.obj
	case $kind in targets|cal|hall|lobes) in=$T/in-$c.tsv ;; image) in=$T/in-$c.pgm ;; pbr) in=$T/in-$c.pfm ;; maps) in=$T/in-$c ;; esac
	case $c in gltf-*) in=$T/in-$c.gltf ;; esac
	rm -rf "$T/out" "$in"; mkdir -p "$T/out"
	case $c in
	empty) : > "$in" ;;
	ambiguous) cp -r "$good" "$in"; cp "$good/stone_color.png" "$in/stone_diff.png" ;;
	no-base) mkdir "$in"; cp "$good/stone_rough.png" "$in/" ;;
	no-roughness) mkdir "$in"; cp "$good/stone_color.png" "$in/" ;;
	mixed-sizes) cp -r "$good" "$in"; $PY "$TOP/tests/mkmaps.py" png "$in/stone_rough.png" 1 1 8 none 0.6 ;;
	gltf-missing) $PY "$TOP/tests/mkgltf.py" missing "$in" ;;
	gltf-remote) $PY "$TOP/tests/mkgltf.py" remote "$in" ;;
	gltf-two) $PY "$TOP/tests/mkgltf.py" two "$in" ;;
	gltf-corrupt) $PY "$TOP/tests/mkgltf.py" two "$in"; head -c 60 "$in" > "$in.cut"; mv "$in.cut" "$in" ;;
	truncated-table) head -n 2 "$good" > "$in" ;;
	truncated-merl) head -c 1000 "$good" > "$in" ;;
	wrong-dims) { head -c 4 "$good"; printf '\133\0\0\0'; tail -c +9 "$good"; } > "$in" ;;
	long-merl) { cat "$good"; printf '12345678'; } > "$in" ;;
	not-a-number) case $kind in targets) sed '2s/\t10\t/\tten\t/' "$good" ;; cal|hall) sed '2s/\t[^\t]*/\tx/3' "$good" ;; lobes) sed '2s/\t0\t/\tx\t/' "$good" ;; *) sed '2s/1/x1/' "$good" ;; esac > "$in" ;;
	no-imax|control-masks|c1-masks|fast-field|old-plan) mkplan "$c" "$good" "$in" ;;
	bad-label) sed '2s/^0/300/' "$good" > "$in" ;;
	far-width) sed '3s/\t15\t/\t40\t/' "$good" > "$in" ;;
	far-tilt) sed '2s/\t10\t/\t80\t/' "$good" > "$in" ;;
	not-an-image) case $kind in pbr) printf 'PF\n4 2\n-1.0\n0123' ;; *) printf 'P2\n4 2\n255\n0 1\n' ;; esac > "$in" ;;
	other-size) $PY "$TOP/tests/mkmaps.py" pfm "$in" 1 1 0.5,0.5,0.5 ;;
	coloured) $PY "$TOP/tests/mkmaps.py" pfm "$in" 4 2 0.5,0.5,0.5 0,0=0.5,0.25,0.5 ;;
	# a grey map named with a channel it lacks (a packed map's :b)
	missing-channel) $PY "$TOP/tests/mkmaps.py" png "$in" 4 2 8 none 0.5 ;;
	grey-profile) $PY "$TOP/tests/mkmaps.py" tiff "$in" 4 2 8 grey 0.5,0.5,0.5 ;;
	corrupt-profile) $PY "$TOP/tests/mkmaps.py" tiff "$in" 4 2 8 corrupt 0.5,0.5,0.5 ;;
	zero-chromaticities) $PY "$TOP/tests/mkmaps.py" exr "$in" 4 2 zero 0.5,0.5,0.5 ;;
	steep) printf 'P2\n4 2\n255\n0 255 0 255 0 255 0 255\n' > "$in" ;;
	one-position) head -n 2 "$good" > "$in" ;;
	too-few) case $kind in lobes) head -n 2 "$good" ;; *) awk -F '\t' 'NR == 1 || $4 != 4 || ++k <= 3' "$good" ;; esac > "$in" ;;
	bad-schedule) sed '2s/^circular/swirl/' "$good" > "$in" ;;
	inconsistent) { cat "$good"; sed -n 2p "$good" | awk -F '\t' -v OFS='\t' '{ $6 = $6 + 1; print }'; } > "$in" ;;
	out-of-range) case $kind in pbr) $PY "$TOP/tests/mkmaps.py" pfm "$in" 4 2 0.5,0.5,0.5 1,0=1.5,1.5,1.5 ;;
		*) awk -F '\t' -v OFS='\t' 'NR == 2 { $6 = 900 } { print }' "$good" > "$in" ;; esac ;;
	bad-magnet) awk -F '\t' -v OFS='\t' 'NR == 2 { $4 = 7 } { print }' "$good" > "$in" ;;
	singular) awk -F '\t' -v OFS='\t' 'NR > 1 { for (i = 4; i <= 6; i++) $i = 0 } { print }' "$good" > "$in" ;;
	short-row) sed '2s/\t2$//' "$good" > "$in" ;;
	wrong-kind) [ "$kind" = any ] && return; cp "$T/good-table.afs" "$in" ;;
	nan) [ "$kind" = angular ] && return
		if [ "$kind" = pbr ]; then $PY "$TOP/tests/mkmaps.py" pfm "$in" 4 2 0.5,0.5,0.5 0,1=nan,nan,nan
		else $PY "$TOP/tests/mkbad.py" "$c" "$good" "$in"; fi ;;
	not-manifold) printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n' > "$in" ;;
	not-disk) printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n' > "$in" ;;
	degenerate) { cat "$good"; printf 'v 0 0 1\nv 1 0 1\nv 2 0 1\nvt 0 0\nvt 0 0\nvt 0 0\nf -3/-3 -2/-2 -1/-1\n'; } > "$in" ;;
	nan-coord) sed '1s/^v [^ ]*/v nan/' "$good" > "$in" ;;
	self-intersecting) printf 'v 0 0 0\nv 2 0 0\nv 0 2 0\nv 0.5 0.5 -1\nv 0.5 0.5 1\nv 3 3 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 0 0\nvt 0 1\nvt 1 1\nf 1/1 2/2 3/3\nf 4/4 5/5 6/6\n' > "$in" ;;
	base-meets) cp "$good" "$in"; extra="--base-z 0" ;;
	huge-grid) cp "$good" "$in"; extra="--spacing 0.001" ;;
	infeasible) cp "$good" "$in"; extra="--relay 0.2,0.2,10,10,-2 --relay 0.8,0.8,10,10,-2" ;;
	low-gap) cp "$good" "$in"; extra="--gap 0.01" ;;
	narrow) cp "$good" "$in"; extra="--gap 2.5 --resolution 2.5 --cores-stl $T/out/cores.stl" ;;
	# a gap wider than the fibres' spacing collapses every core to width 0
	wide-gap) cp "$good" "$in"; extra="--gap 5 --cores-stl $T/out/cores.stl" ;;
	bad-texture) cp "$good" "$in"; printf 'not an image' > "$T/bad-texture.png"; extra="--texture $T/bad-texture.png" ;;
	profile-texture) cp "$good" "$in"; $PY "$TOP/tests/mkmaps.py" tiff "$T/grey-profile.tif" 4 4 8 grey 0.5,0.5,0.5; extra="--texture $T/grey-profile.tif" ;;
	unreadable) in=$T/no-such-file.afs; [ "$kind" = mesh ] && in=$T/no-such-file.obj; [ "$kind" = image ] && in=$T/no-such-file.pgm; [ "$kind" = pbr ] && in=$T/no-such-file.pfm; [ "$kind" = maps ] && in=$T/no-such-maps ;;
	unwritable) case $args in *'{out}'*) out=$T/no-such-dir/result.afs; cp -r "$good" "$in" ;; *) return ;; esac ;;
	devfull) cp -r "$good" "$in" ;;
	*) $PY "$TOP/tests/mkbad.py" "$c" "$good" "$in" ;;
	esac
	a=$(printf '%s' "$args" | sed "s#{in}#$in#g; s#{out}#$out#g; s#{good-rho}#$T/good-rho.afs#g; s#{good-inks}#$T/good-inks.afs#g; s#{good-svbrdf}#$T/good-svbrdf.afs#g; s#{good-texture}#$T/good-texture.ppm#g; s#{good-labels}#$T/good-labels.pgm#g; s#{good-image}#$T/good-image.pgm#g; s#{good-pbr}#$T/good-pbr.pfm#g")
	a="$a $extra"
	full=
	if [ "$c" = devfull ] && [ -n "$fullfs" ]; then
		# a full file system, not /dev/full: the output and its staged temporary
		# live there, so a file left behind would be seen
		case $args in *'{out}'*)
			mount -t tmpfs -o size=4k tmpfs "$T/out" && full=1
			dd if=/dev/zero of="$T/out/.fill" bs=1024 count=64 2> /dev/null
			;; esac
	fi
	if [ "$c" = devfull ] && [ -z "$full" ]; then
		case $args in *'{out}'*) a=$(printf '%s' "$args" | sed "s#{in}#$in#g; s#{out}#/dev/full#g; s#{good-rho}#$T/good-rho.afs#g; s#{good-inks}#$T/good-inks.afs#g; s#{good-svbrdf}#$T/good-svbrdf.afs#g; s#{good-labels}#$T/good-labels.pgm#g; s#{good-image}#$T/good-image.pgm#g; s#{good-pbr}#$T/good-pbr.pfm#g") ;; esac
		a="$a $extra"
		# shellcheck disable=SC2086
		$prog $a > /dev/full 2> "$T/err"
	elif [ -n "$full" ]; then
		# shellcheck disable=SC2086
		$prog $a > "$T/stdout" 2> "$T/err"
	else
		# shellcheck disable=SC2086
		$prog $a > "$T/stdout" 2> "$T/err"
	fi
	st=$?
	name=$in
	[ "$c" = unwritable ] && name=$out
	[ "$c" = bad-texture ] && name=$T/bad-texture.png
	[ "$c" = profile-texture ] && name=$T/grey-profile.tif
	[ "$c" = devfull ] && case $args in *'{out}'*) name=/dev/full ;; *) name='<stdout>' ;; esac
	[ -n "$full" ] && name=$out
	is "$st" 1 "$prog $args: $c: exit 1"
	is "$(wc -l < "$T/err" | tr -d ' ')" 1 "$prog $args: $c: one line on stderr"
	like "$(cat "$T/err")" "^$prog: $name(:[rgba])?[^:]*: ($want)" "$prog $args: $c: message names program, input and defect"
	is "$(ls -A "$T/out" | grep -v -x '.fill' | wc -l | tr -d ' ')" 0 "$prog $args: $c${full:+ (a full file system)}: no output file left"
	[ -n "$full" ] && umount "$T/out"
}

trap 'umount "$T/out" 2> /dev/null; rm -rf "$T"' EXIT
# as root, the devfull case writes to a full tmpfs; elsewhere to /dev/full
fullfs=
if [ "$(id -u)" = 0 ] && mkdir -p "$T/probe" && mount -t tmpfs -o size=4k tmpfs "$T/probe" 2> /dev/null; then
	umount "$T/probe" && fullfs=1
fi
grep -v '^#' "$TOP/tests/badinput.tsv" | while IFS='	' read -r prog kind args skipped; do
	list=$cases
	[ "$kind" = tsv ] && list=$tsv_cases
	[ "$kind" = merl ] && list=$merl_cases
	[ "$kind" = mesh ] && list=$mesh_cases
	[ "$kind" = targets ] && list=$targets_cases
	[ "$kind" = image ] && list=$image_cases
	[ "$kind" = cal ] && list=$cal_cases
	[ "$kind" = hall ] && list=$hall_cases
	[ "$kind" = lobes ] && list=$lobes_cases
	[ "$kind" = pbr ] && list=$pbr_cases
	[ "$kind" = maps ] && list=$maps_cases
	[ "$kind" = route ] && list="$cases
flat-fields|frame 4: no fibre reaches the surface
low-gap|--gap 0.01 mm is below the printer's resolution
narrow|frame 4: 0 of 52 fibres would print \\(0.0%, under --min-connected 95%\\): of the 52 that reach the surface, [0-9]+ are left out at the display's walls, [1-9][0-9]* where neighbours crammed them
wide-gap|frame 4: 0 of 52 fibres would print \\(0.0%, .* [1-9][0-9]* where neighbours crammed them, .*fewer --fibres or a smaller --gap leaves each fibre more room \\(52 of the fibres start nearer a neighbour than 5.04 mm"
	[ "$kind" = field-plan ] && list="$cases
no-imax|frame 1: no meta imax_a
control-masks|frame 1: meta masks holds the control character 0x01
c1-masks|frame 1: meta masks holds the control character 0x9b
fast-field|frame 1: pass 2: a 20 Hz field sampled at --rate 100 Hz gets 5.0 commands a turn
old-plan|frame 2: the current matrix must be 5 x 3"
	[ "$kind" = fibres ] && list="$cases
bad-texture|cannot|(not|no) .*image|could not
profile-texture|its ICC profile is not RGB, but the image has 3 channels"
	if [ "$kind" = controller ]; then
		printf '%s\n' "$controller_cases" | while IFS='|' read -r c want; do
			check_controller "$prog" "$args" "$c" "$want"
		done
		continue
	fi
	printf '%s\n' "$list" | while IFS='|' read -r c want; do
		case ",$skipped," in *",$c,"*) continue ;; esac
		check_case "$prog" "$args" "$kind" "$c" "$want"
	done
done > "$T/tap"
# each program's loop counted on its own: number the lines again
awk '/^(not )?ok/ { sub(/ok [0-9]+/, "ok " ++k) } /^(not )?ok|^#/' "$T/tap"
n=$(grep -c '^\(not \)\?ok' "$T/tap")
nfail=$(grep -c '^not ok' "$T/tap")
echo "1..$n"
[ "$nfail" -eq 0 ]
