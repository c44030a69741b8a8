#!/bin/sh
# Options mean what they say: -o is honoured or refused, values an option cannot
# take are usage errors (exit 2), and binary never goes to a terminal.
. "$(dirname "$0")/lib.sh"
for p in separate send-field field-sim; do
	err=$($p -o "$T/x" 2>&1 < /dev/null)
	is "$?:$(echo "$err" | head -1)" "2:$p: -o: $p writes no output file" "$p refuses -o"
done
[ ! -e "$T/x" ]; ok $? "... and writes nothing there"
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
done_testing
