#!/bin/sh
# demo.sh: the main job on the embedded example data (make demo). It runs what exists
# and says what is still to come. Outputs go to build/demo/.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
PATH=$top/bin:$PATH
out=$top/build/demo
mkdir -p "$out"

echo "== the appfab stream: a TSV table of two materials packed, listed, checked"
afs-pack -k rho -t f32 -a material:2 -a theta_h:3:uniform:0:1.5707963267948966 \
	-l material=white-matte,grey-gloss -a channel "$top/examples/two-materials.tsv" > "$out/two.afs"
afs-info "$out/two.afs"
afs-info --check "$out/two.afs"
afs-dump --coords "$out/two.afs"

echo
echo "== still to come (open issues): reflectance (rho-sample, env-precompute, metric,"
echo "   render), gamut mapping (cluster, project), fibre routing (route, mesh-fibers),"
echo "   magnetic-flake printing (field-plan, send-field)."
