#!/bin/sh
# Options mean what they say: -o is honoured or refused, values an option cannot
# take are usage errors (exit 2), and binary never goes to a terminal.
. "$(dirname "$0")/lib.sh"
for p in separate send-field field-sim; do
	err=$($p -o "$T/x" 2>&1 < /dev/null)
	is "$?:$(echo "$err" | head -1)" "2:$p: -o: $p writes no output file" "$p refuses -o"
done
[ ! -e "$T/x" ]; ok $? "... and writes nothing there"
# a usage error shows the synopsis, the usage lines of --help, before the pointer to it
for p in $(sed -n 's/^PROGS = //p' "$TOP/Makefile"); do
	err=$($p --no-such-option 2>&1 < /dev/null); st=$?
	want=$(printf "%s: unknown option '--no-such-option'\n%s\nTry '%s --help' for more information." "$p" \
		"$($p --help | sed -n '/^usage: /,/^$/p' | sed '$d')" "$p")
	is "$st:$err" "2:$want" "$p: a usage error prints the synopsis"
done
err=$(send-field --baud 14400 --device /dev/null "$T/none.afs" 2>&1)
is "$?:$(echo "$err" | head -1)" "2:send-field: --baud must be 9600, 19200, 38400, 57600, 115200 or 230400" "send-field --baud 14400 is refused, not replaced"
# a terminal on standard output: a pseudo-terminal stands in for one
ontty() {  # ontty COMMAND...: exit status and stderr of COMMAND with stdout a terminal
	$PY -c 'import os, subprocess, sys
m, s = os.openpty()
r = subprocess.run(sys.argv[1:], stdout=s, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
os.close(s)
sys.stdout.write("%d:%s" % (r.returncode, r.stderr.decode().split("\n")[0]))' "$@"
}
is "$(ontty rho-sample --model lambert --kd 0.5)" \
	"2:rho-sample: standard output is a terminal: write the stream with -o FILE or into a pipe" "rho-sample refuses to write a stream to a terminal"
$PY "$TOP/examples/fibres/shapes.py" plane 20 4 > "$T/plane.obj"
is "$(ontty route --voxels 1000 "$T/plane.obj")" \
	"2:route: standard output is a terminal: write the stream with -o FILE or into a pipe" "route refuses to write a stream to a terminal"
route --voxels 1000 "$T/plane.obj" | afs-info --check > /dev/null
ok $? "... and writes it into a pipe"
printf 'P2\n4 2\n255\n0 50 100 150 0 50 100 150\n' > "$T/b.pgm"
field-plan --height "$T/b.pgm" --levels 2 --align 0.05 --cure 0.02 --final-cure 0.01 -o "$T/p.afs"
like "$(ontty send-field --dry-run "$T/p.afs")" "^2:send-field: standard output is a terminal" "send-field --dry-run refuses a terminal"
is "$(ontty afs-info "$T/p.afs" | cut -c1-2)" "0:" "a text listing on a terminal is fine"
# --progress: lines where stderr is a file (a job's log), with -q too; without it
# such a log gets none
rho-sample -q --kind inks --table "$TOP/examples/inks/inks-12.tsv" -o "$T/inks.afs"
rho-sample -q --table "$TOP/examples/svbrdf/fig29-half.tsv" | svbrdf-gen --case gradient --size 16x8 -o "$T/sv.afs"
project -q --progress --inks "$T/inks.afs" -o "$T/pr.afs" "$T/sv.afs" 2> "$T/log"
like "$?:$(tail -n 1 "$T/log")" "^0:project: projecting 100% \([0-9]+ s\)$" "--progress: a line in a log, the last at 100%, with -q"
project --inks "$T/inks.afs" -o "$T/pr.afs" "$T/sv.afs" 2> "$T/log"
is "$(wc -c < "$T/log" | tr -d ' ')" 0 "without it, a log gets no progress"
route -q --progress --voxels 1000 -o "$T/r.afs" "$T/plane.obj" 2> "$T/log"
is "$?:$(sed 's/ ([0-9]* s)$//' "$T/log" | tr '\n' ,)" "0:route: sampling the surface 100%,route: ordering and factorising 100%,route: solving 100%," \
	"route --progress: a line for each of its stages in its log"
mesh-fibers -q --progress --fibres 40 -o "$T/mf.afs" "$T/r.afs" 2> "$T/log"
like "$?:$(tail -n 1 "$T/log")" "^0:mesh-fibers: [a-z ]+ 100% \([0-9]+ s\)$" "mesh-fibers --progress: the same in its log"
done_testing
