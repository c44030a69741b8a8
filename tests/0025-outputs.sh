#!/bin/sh
# Every output or none (formats/exit-status.md): a run that fails, at its last
# output or on a signal, leaves none of its outputs and no temporary; a run that
# succeeds puts all of them in place. Each case makes a later output fail in turn.
. "$(dirname "$0")/lib.sh"
EX=$TOP/examples
# none: nothing but the inputs in DIR (no output, no temporary)
none() {  # none DIR DESCRIPTION INPUT...
	d=$1; desc=$2; shift 2
	got=$(cd "$d" && ls -A | grep -v -x -F "$(printf '%s\n' "$@")" | tr '\n' ' ')
	is "$got" "" "$desc"
}

# mesh-fibers: five outputs (stream, two STLs, 3MF, slices, picture, table).
mkdir "$T/m"
$PY "$EX/fibres/shapes.py" plane 20 10 > "$T/m/plane.obj"
route -q --voxels 8000 -o "$T/m/plane.afs" "$T/m/plane.obj"
cd "$T/m" || exit 1
mesh-fibers -q --fibres 60 --cores-stl c.stl --cladding-stl cl.stl --3mf /nonexistent/x.3mf -o f.afs plane.afs 2> err
is "$?:$(cat err)" "1:mesh-fibers: /nonexistent/x.3mf: cannot create: No such file or directory" \
	"mesh-fibers: the 3MF cannot be written: exit 1, one line"
none . "... and neither STL nor the stream is left" plane.obj plane.afs err
mesh-fibers -q --fibres 60 --slices /nonexistent/sl --picture p.png --stats s.tsv -o f.afs plane.afs 2> err
is "$?" 1 "mesh-fibers: the slices cannot be written"
none . "... and the stream, the picture and the table are not left" plane.obj plane.afs err
mkdir cl.stl
mesh-fibers -q --fibres 60 --cores-stl c.stl --cladding-stl cl.stl -o f.afs plane.afs 2> err
is "$?:$(cat err)" "1:mesh-fibers: cl.stl: is a directory" "mesh-fibers: an output that is a directory is refused before anything is renamed"
rmdir cl.stl
none . "... and the cores' STL and the stream are not left" plane.obj plane.afs err
mesh-fibers -q --fibres 60 --cores-stl c.stl --3mf x.3mf --slices sl --picture p.png -o f.afs plane.afs
ok $? "mesh-fibers: all outputs"
is "$(ls | tr '\n' ' ')" "c.stl err f.afs p.png plane.afs plane.obj sl x.3mf " "... appear together"
is "$(head -1 sl/manifest.tsv | cut -c1-22)" "# appfab voxel slices:" "... the slices with their manifest"
nsl=$(ls sl | wc -l)
mesh-fibers -q --fibres 60 --slices sl --layer 0.1 -o f.afs plane.afs
ok $? "a second run replaces its own slice directory"
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }
lt "$(ls sl | wc -l)" "$nsl"; ok $? "... with fewer, thicker layers ($(ls sl | wc -l) files, $nsl before), none of the old"
mkdir mine && touch mine/notes.txt
mesh-fibers -q --fibres 60 --slices mine -o g.afs plane.afs 2> err
is "$?:$(cat err)" "1:mesh-fibers: mine: is a directory holding other files (no manifest.tsv of an earlier run): not replaced" \
	"a directory of someone else's files is never replaced"
is "$(ls mine):$(ls g.afs 2>/dev/null)" "notes.txt:" "... it is untouched and the stream is not written"
rm -rf mine c.stl x.3mf sl p.png f.afs err

# Signals: every signal that ends a program leaves nothing behind. The slices of a
# fine grid take seconds; the signal comes once the staged directory is there. (A
# background job of a script starts with SIGINT and SIGQUIT ignored, and a program
# leaves what it was given ignored, as nohup needs: the wrapper restores them.)
dfl() {  # dfl IGNORED-SIGNAL COMMAND...: COMMAND with default signals but one ignored
	exec $PY -c 'import os, signal, sys
for s in (signal.SIGINT, signal.SIGQUIT): signal.signal(s, signal.SIG_DFL)
if sys.argv[1]: signal.signal(getattr(signal, "SIG" + sys.argv[1]), signal.SIG_IGN)
os.execvp(sys.argv[2], sys.argv[2:])' "$@"
}
staged() {  # waits until the slices' staged directory exists
	i=0
	while [ $i -lt 600 ] && ! ls -A | grep -q '^\.sl\.tmp'; do sleep 0.05; i=$((i + 1)); done
}
for sig in INT:130 QUIT:131 TERM:143 HUP:129 USR1:138 ALRM:142; do
	want=${sig#*:} sig=${sig%:*}
	dfl "" mesh-fibers -q --fibres 60 --cores-stl c.stl --slices sl --dpi 1200,1200 -o f.afs plane.afs 2> /dev/null &
	pid=$!
	staged
	kill -s $sig $pid
	{ wait $pid; } 2> /dev/null
	is "$?" "$want" "mesh-fibers ends on SIG$sig, by the signal"
	none . "... and leaves no output and no temporary" plane.obj plane.afs
done
dfl HUP mesh-fibers -q --fibres 60 --slices sl --dpi 1200,1200 -o f.afs plane.afs 2> /dev/null &
pid=$!
staged
kill -s HUP $pid
sleep 0.3
kill -s 0 $pid 2> /dev/null
ok $? "a SIGHUP ignored on entry (nohup) stays ignored"
kill -s TERM $pid
{ wait $pid; } 2> /dev/null
none . "... and SIGTERM then leaves nothing" plane.obj plane.afs
cd "$TOP" || exit 1

# field-plan: plan, masks, header, calibration and picture.
mkdir "$T/f"
cd "$T/f" || exit 1
{ printf 'P2\n16 8\n255\n'; for y in 1 2 3 4 5 6 7 8; do for x in $(seq 0 15); do printf '%d ' $((x * 16)); done; echo; done; } > bump.pgm
printf 'P2\n4 2\n255\n0 255 0 255 0 255 0 255\n' > steep.pgm
for what in "steep.pgm -o plan.afs" "bump.pgm" ; do
	set -- $what
	if [ "$1" = bump.pgm ]; then out=/dev/full; desc="standard output is full"; else out=/dev/null; desc="a bump map too steep"; fi
	field-plan --height "$1" --levels 2 --masks mask --header field.h --write-calibration cal.tsv --predict pred.png \
		${2:-} ${3:-} > $out 2> err
	is "$?" 1 "field-plan fails: $desc"
	none . "... and leaves no mask, header, calibration, picture or plan" bump.pgm steep.pgm err
done
field-plan --height bump.pgm --levels 2 --masks mask --header field.h --write-calibration cal.tsv --predict pred.png -o plan.afs
ok $? "field-plan: all outputs"
is "$(ls | tr '\n' ' ')" "bump.pgm cal.tsv err field.h mask-01.png mask-02.png plan.afs pred.png steep.pgm " "... appear together"
cd "$TOP" || exit 1

# project --exr and -o; separate's per-ink files.
mkdir "$T/p"
cd "$T/p" || exit 1
rho-sample -q --table "$EX/svbrdf/fig29-inks.tsv" --kind inks -o inks.afs
rho-sample -q --table "$EX/svbrdf/fig29-half.tsv" | svbrdf-gen --case gradient --size 16x8 -o sv.afs
project --inks inks.afs --exr /nonexistent/w.exr -o p.afs sv.afs 2> err
is "$?" 1 "project: the EXR cannot be written"
none . "... and -o is not left" inks.afs sv.afs err
project --inks inks.afs --exr w.exr -o /nonexistent/p.afs sv.afs 2> err
is "$?" 1 "project: -o cannot be written"
none . "... and the EXR is not left" inks.afs sv.afs err
project --inks inks.afs --exr w.exr -o p.afs sv.afs
ok $? "project: both outputs"
ink2=$(sed -n 3p "$EX/svbrdf/fig29-inks.tsv" | cut -f 1)
mkdir "sep-$ink2.tif"
separate --prefix sep p.afs 2> err
is "$?:$(cat err)" "1:separate: sep-$ink2.tif: is a directory" "separate: the second ink's TIFF cannot be written"
rmdir "sep-$ink2.tif"
none . "... and the first ink's files are not left" inks.afs sv.afs err p.afs w.exr
separate --prefix sep p.afs
is "$?:$(ls | grep -c '^sep-')" "0:4" "separate: a TIFF and a mask per ink, together"
cd "$TOP" || exit 1
done_testing
