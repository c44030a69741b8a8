#!/bin/sh
# tiled-print.sh [OPTIONS] MAPS OUTDIR: a print of any size from PBR maps, in
# tiles. MAPS is a folder of texture maps found by the tags in their names, or a
# .gltf or .glb file's material (pbr-svbrdf(1), --maps). The maps get one basis
# (and with --method cluster one cluster model of the whole image, project(1));
# every tile is cut with its halo, mapped onto the inks by project, and written as
# OUTDIR/tiles/t-N.afs; the tiles are stitched a row at a time into
# OUTDIR/sep-INK.tif, OUTDIR/sep-INK-dots.png and OUTDIR/print.exr, and removed.
# The tiles run under make -j here (--run local, the default) or as a Slurm job
# array (--run slurm: sbatch --array, each task a range of tiles, then a wait).
# Both run the same make rules (OUTDIR/tiles.mk), so both give the same bytes, and
# a rerun after a failure makes only the tiles that are missing or whose inputs
# (the maps, the inks, the options) changed.
# Tiles run side by side, each program with its OpenMP team, so idle threads sleep
# rather than spin (OMP_WAIT_POLICY=passive unless it is set): spinning, they held
# the cores the other tiles needed (6 cluster tiles: 9 to 80 s, against 5 s). A
# Slurm task runs as many threads as it was given CPUs.
#
#   --tile N            tile side in pixels (default 512)
#   --halo N            pixels around each tile the methods see (default 0; clip
#                       and cluster need none: their tiles are the whole print's
#                       bytes; gradient wants 16 or more)
#   --method M          project's method (default clip); --project-opts "..." adds
#                       options to project (for instance "-k 8 --alpha 1000")
#   --inks TABLE        the ink table (default examples/inks/inks-22.tsv)
#   --dpi N             the separations' resolution, recorded in them so that a
#                       print workflow places them at their size (default none)
#   --base-color, --metallic, --roughness, --glossiness, --diffuse, --specular MAP
#                       a map named, not looked for; --material NAME a glTF material
#   --jobs N            make -j for local runs (default: the cores)
#   --progress          a line on stderr for each tile made, also when stderr is
#                       not a terminal (a terminal always gets them; Slurm task
#                       logs always do)
#   --keep-tiles        leave OUTDIR/tiles when the print is made
#   --run local|slurm
#   --partition P, --account A, --tiles-per-task N (default 4), --sbatch-opts "..."
#                       where the Slurm job goes (a site's own cluster)
# Exit status: 0 done; 1 a tile failed or the stitch refused (no print written;
# the tiles made are kept, for the rerun); 2 usage.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
# the programs: APPFAB_BIN when set (a test's build), else this tree's bin
PATH=${APPFAB_BIN:-$top/bin}:$PATH
export PATH
me=tiled-print
usage() { echo "$me: $*" >&2; echo "usage: $me [--tile N] [--halo N] [--method M] [--run local|slurm] [--progress] MAPS OUTDIR" >&2; exit 2; }
num() { case $2 in '' | *[!0-9]*) usage "$1 needs a whole number, not $2" ;; esac; }
tile=512 halo=0 method=clip popts= inks=$top/examples/inks/inks-22.tsv jobs=$(nproc 2>/dev/null || echo 2)
run=local partition= account= per=4 sbopts= dpi= roles= progress=: keep=0
. "$top/pipelines/pbr-maps.sh"
while [ $# -gt 0 ]; do
	if pbr_role_opt "$1"; then
		[ $# -ge 2 ] || usage "$1 needs a value"
		roles="$roles $1 $2"; shift 2; continue
	fi
	case $1 in
	--progress) progress=echo; shift ;;
	--keep-tiles) keep=1; shift ;;
	--tile) num "$1" "${2-}"; tile=$2; shift 2 ;;
	--halo) num "$1" "${2-}"; halo=$2; shift 2 ;;
	--method) method=${2?}; shift 2 ;;
	--project-opts) popts=${2?}; shift 2 ;;
	--inks) inks=${2?}; shift 2 ;;
	--jobs) num "$1" "${2-}"; jobs=$2; shift 2 ;;
	--dpi) num "$1" "${2-}"; dpi=$2; shift 2 ;;
	--run) run=${2?}; shift 2 ;;
	--partition) partition=${2?}; shift 2 ;;
	--account) account=${2?}; shift 2 ;;
	--tiles-per-task) num "$1" "${2-}"; per=$2; shift 2 ;;
	--sbatch-opts) sbopts=${2?}; shift 2 ;;
	-h | --help) sed -n '2,/^set -eu/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
	-*) usage "unknown option $1" ;;
	*) break ;;
	esac
done
[ $# -eq 2 ] || usage "give MAPS and OUTDIR"
[ -t 2 ] && progress=echo
[ "$tile" -ge 1 ] && [ "$per" -ge 1 ] || usage "--tile and --tiles-per-task must be at least 1"
case $run in local|slurm) ;; *) usage "--run local or slurm, not $run" ;; esac
maps=$1 out=$2
# make cannot name files with spaces or colons: plain names only
case $out$maps$roles in *[!A-Za-z0-9._/+\ -]*) usage "OUTDIR, MAPS and the maps named may hold letters, digits and . _ / + - only" ;; esac
[ "$method" = clip ] && [ $((tile % 8)) -ne 0 ] && echo "$me: warning: --tile $tile is no multiple of 8: the clip tiles then differ from the whole print in the blocks they cut, project(1)" >&2
[ "$method" = gradient ] && [ "$halo" -eq 0 ] && echo "$me: warning: --method gradient with --halo 0: each tile is mapped alone, so it differs from the whole print at its seams; give --halo 16 or more" >&2
# shellcheck disable=SC2086
mopts=$(pbr_maps "$maps" "$me" $roles) || exit 1
case $inks in /*) ;; *) inks=$PWD/$inks ;; esac
[ -f "$inks" ] || { echo "$me: $inks: no such ink table" >&2; exit 1; }
mkdir -p "$out/tiles"
out=$(cd "$out" && pwd)
# the files the maps come from (constants and channels aside): what the basis and
# every tile depend on, so that a rerun remakes what they changed
# shellcheck disable=SC2086
found=$(pbr-svbrdf --list-maps $mopts)
deps=$(echo "$found" | awk -F '\t' '$2 ~ /^\// && !($3 == "glTF texture" && $2 ~ / image /) {
	f = $2; sub(/:[rgba]$/, "", f); print f }' | sort -u | tr '\n' ' ')
mpath=$(echo "$mopts" | awk '{ print $2 }')
[ -f "$mpath" ] && deps="$deps$mpath"
# what the basis and the tiles are made with, each rewritten only when it changes,
# so that its date says when
opts() { printf '%s\n' "$2" | cmp -s - "$1" 2> /dev/null || printf '%s\n' "$2" > "$1"; }
opts "$out/maps.opts" "$mopts
$found"
opts "$out/job.opts" "$method $popts halo $halo inks $inks"

# one basis for every tile, and the inks: made (and remade) by the same rules
cat > "$out/basis.mk" <<EOF
OUT = $out
MAPS = $mopts
\$(OUT)/basis.afs: $deps \$(OUT)/maps.opts
	pbr-svbrdf -q --basis-only \$(MAPS) -o \$@
\$(OUT)/inks.afs: $inks \$(OUT)/job.opts
	rho-sample -q --kind inks --table $inks -o \$@
EOF
# the cluster method's model, once over the whole image (its clusters, their inks
# and displacements): every tile then maps each pixel as the whole print does
model= made='$(OUT)/basis.afs $(OUT)/inks.afs'
if [ "$method" = cluster ]; then
	model=$out/model.afs made="$made"' $(OUT)/model.afs'
	cat >> "$out/basis.mk" <<EOF
\$(OUT)/model.afs: \$(OUT)/basis.afs \$(OUT)/inks.afs \$(OUT)/job.opts \$(OUT)/maps.opts $deps
	pbr-svbrdf -q --basis \$(OUT)/basis.afs \$(MAPS) --cluster-image -o \$(OUT)/cluster-image.afs
	project -q --inks \$(OUT)/inks.afs --method cluster $popts --model-only -o \$@ \$(OUT)/cluster-image.afs
	rm -f \$(OUT)/cluster-image.afs
EOF
fi
printf '.PHONY: made\nmade: %s\n' "$made" >> "$out/basis.mk"
unset MAKEFLAGS MFLAGS MAKELEVEL
make -s -f "$out/basis.mk" made || exit 1
size=$(afs-info "$out/basis.afs" | sed -n 's/^ *meta size=//p')
W=${size%,*} H=${size#*,}

# the tiles and their make rules: each tile depends on the maps, the basis, the
# inks and the options, so a tile made over other maps is made again
awk -v W="$W" -v H="$H" -v T="$tile" 'BEGIN { n = 0
	for (y = 0; y < H; y += T) for (x = 0; x < W; x += T)
		printf "%d\t%d,%d,%d,%d\n", n++, x, y, (x + T < W ? T : W - x), (y + T < H ? T : H - y) }' > "$out/tiles.tsv"
ntiles=$(wc -l < "$out/tiles.tsv" | tr -d ' ')
{
	echo "OUT = $out"
	echo "MAPS = $mopts"
	echo "all:"
	echo "PROGRESS = :"
	while IFS='	' read -r i region; do
		printf 'all: $(OUT)/tiles/t-%s.afs\n' "$i"
		printf '$(OUT)/tiles/t-%s.afs: %s $(OUT)/job.opts $(OUT)/maps.opts %s\n' "$i" "$made" "$deps"
		printf '\tpbr-svbrdf -q --basis $(OUT)/basis.afs $(MAPS) --region %s --halo %s -o $(OUT)/tiles/t-%s.svbrdf.afs\n' "$region" "$halo" "$i"
		printf '\tproject -q --inks $(OUT)/inks.afs --method %s %s%s -o $@ $(OUT)/tiles/t-%s.svbrdf.afs\n' "$method" "$popts" "${model:+ --cluster-model $model}" "$i"
		printf '\trm -f $(OUT)/tiles/t-%s.svbrdf.afs\n' "$i"
		printf '\t@$(PROGRESS) "tiled-print: tile t-%s (%s) made, of %s" >&2\n' "$i" "$region" "$ntiles"
	done < "$out/tiles.tsv"
} > "$out/tiles.mk"
# tiles of an earlier, larger cut are not this job's
for f in "$out"/tiles/t-*.afs; do
	[ -e "$f" ] || continue
	i=${f##*/t-}; i=${i%.afs}
	case $i in *[!0-9]*) rm -f "$f"; continue ;; esac
	[ "$i" -lt "$ntiles" ] || rm -f "$f"
done

OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY
status=0
if [ "$run" = local ]; then
	make -s -f "$out/tiles.mk" -j"$jobs" PROGRESS=$progress all || status=$?
else
	ntasks=$(( (ntiles + per - 1) / per ))
	# each task makes its range of tiles by the same rules
	cat > "$out/task.sh" <<EOF
#!/bin/sh
set -eu
PATH=$PATH
OMP_WAIT_POLICY=$OMP_WAIT_POLICY
# the CPUs the task was given, not the node's
OMP_NUM_THREADS=\${SLURM_CPUS_PER_TASK:-\${SLURM_CPUS_ON_NODE:-1}}
export PATH OMP_WAIT_POLICY OMP_NUM_THREADS
i=\$((SLURM_ARRAY_TASK_ID * $per)) t=
while [ \$i -lt \$(( (SLURM_ARRAY_TASK_ID + 1) * $per )) ] && [ \$i -lt $ntiles ]; do
	t="\$t $out/tiles/t-\$i.afs"; i=\$((i + 1))
done
echo "tiled-print: task \$SLURM_ARRAY_TASK_ID: tiles\$t, \$OMP_NUM_THREADS threads" >&2
exec make -s -f $out/tiles.mk PROGRESS=echo \$t
EOF
	set -- --wait --parsable --array=0-$((ntasks - 1)) --job-name=appfab-tiles --output="$out/slurm-%A_%a.log"
	[ -n "$partition" ] && set -- "$@" --partition="$partition"
	[ -n "$account" ] && set -- "$@" --account="$account"
	# shellcheck disable=SC2086
	sbatch "$@" $sbopts "$out/task.sh" > "$out/slurm-job" || status=$?
fi
# a failed or cancelled tile leaves no file (every program writes atomically)
missing=$(while IFS='	' read -r i region; do { [ -f "$out/tiles/t-$i.afs" ] && [ -s "$out/tiles/t-$i.afs" ]; } || printf ' %s (%s)' "$i" "$region"; done < "$out/tiles.tsv")
if [ -n "$missing" ]; then
	echo "$me: tiles not made:$missing: nothing stitched" >&2
	exit 1
fi
[ "$status" -eq 0 ] || { echo "$me: the tile run failed (exit $status): nothing stitched" >&2; exit 1; }
files=$(awk -F '\t' -v d="$out/tiles" '{ printf "%s/t-%s.afs ", d, $1 }' "$out/tiles.tsv")
# shellcheck disable=SC2086
separate --basis "$out/basis.afs" --exr "$out/print.exr" ${dpi:+--dpi "$dpi"} --prefix "$out/sep" $files || exit 1
[ "$keep" -eq 1 ] || rm -rf "$out/tiles" "$out/tiles.tsv" "$out/tiles.mk" "$out/basis.mk"
echo "$me: $W x $H pixels in $ntiles tiles of $tile ($run); $out/print.exr and $(ls "$out" | grep -c '^sep-.*\.tif$') separations"
