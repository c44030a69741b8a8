#!/bin/sh
# tiled-print.sh [OPTIONS] MAPS-DIR OUTDIR: a print of any size from PBR maps, in
# tiles. The maps (MAPS-DIR/base-color, metallic, roughness; .png, .tif, .tiff or
# .exr; or base-color and glTF's packed metallic-roughness or orm map, metallic in
# blue and roughness in green) get one basis; every tile is cut with its halo, mapped onto the inks by
# project, and written as OUTDIR/tiles/t-N.afs; the tiles are stitched a row at a
# time into OUTDIR/sep-INK.tif, OUTDIR/sep-INK-dots.png and OUTDIR/print.exr.
# The tiles run under make -j here (--run local, the default) or as a Slurm job
# array (--run slurm: sbatch --array, each task a range of tiles, then a wait).
# Both run the same make rules (OUTDIR/tiles.mk), so both give the same bytes.
# Tiles run side by side, each program with its OpenMP team, so idle threads sleep
# rather than spin (OMP_WAIT_POLICY=passive unless it is set): spinning, they held
# the cores the other tiles needed (6 cluster tiles: 9 to 80 s, against 5 s).
#
#   --tile N            tile side in pixels (default 512)
#   --halo N            pixels around each tile the methods see (default 0; the
#                       clip needs none, gradient and cluster want 16 or more)
#   --method M          project's method (default clip); --project-opts "..." adds
#                       options to project (for instance "-k 8 --alpha 1000")
#   --inks TABLE        the ink table (default examples/inks/inks-22.tsv)
#   --dpi N             the separations' resolution, recorded in them so that a
#                       print workflow places them at their size (default none)
#   --jobs N            make -j for local runs (default: the cores)
#   --run local|slurm
#   --partition P, --account A, --tiles-per-task N (default 4), --sbatch-opts "..."
#                       where the Slurm job goes (a site's own cluster)
# Exit status: 0 done; 1 a tile failed or the stitch refused (no print written);
# 2 usage.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
# the programs: APPFAB_BIN when set (a test's build), else this tree's bin
PATH=${APPFAB_BIN:-$top/bin}:$PATH
export PATH
me=tiled-print
usage() { echo "$me: $*" >&2; echo "usage: $me [--tile N] [--halo N] [--method M] [--run local|slurm] MAPS-DIR OUTDIR" >&2; exit 2; }
num() { case $2 in '' | *[!0-9]*) usage "$1 needs a whole number, not $2" ;; esac; }
tile=512 halo=0 method=clip popts= inks=$top/examples/inks/inks-22.tsv jobs=$(nproc 2>/dev/null || echo 2)
run=local partition= account= per=4 sbopts= dpi=
while [ $# -gt 0 ]; do
	case $1 in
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
[ $# -eq 2 ] || usage "give MAPS-DIR and OUTDIR"
[ "$tile" -ge 1 ] && [ "$per" -ge 1 ] || usage "--tile and --tiles-per-task must be at least 1"
case $run in local|slurm) ;; *) usage "--run local or slurm, not $run" ;; esac
maps=$1 out=$2
# make cannot name files with spaces or colons: plain names only
case $out$maps in *[!A-Za-z0-9._/+-]*) usage "OUTDIR and MAPS-DIR may hold letters, digits and . _ / + - only" ;; esac
. "$top/pipelines/pbr-maps.sh"
mopts=$(pbr_maps "$maps" "$me") || exit 1
mkdir -p "$out/tiles"
out=$(cd "$out" && pwd)

# one basis for every tile, and the inks
pbr-svbrdf -q --basis-only $mopts -o "$out/basis.afs"
rho-sample -q --kind inks --table "$inks" -o "$out/inks.afs"
size=$(afs-info "$out/basis.afs" | sed -n 's/^ *meta size=//p')
W=${size%,*} H=${size#*,}

# the tiles and their make rules: each tile depends on the basis and the inks, so
# a tile made over other maps is made again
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
		printf '$(OUT)/tiles/t-%s.afs: $(OUT)/basis.afs $(OUT)/inks.afs\n' "$i"
		printf '\tpbr-svbrdf -q --basis $(OUT)/basis.afs $(MAPS) --region %s --halo %s -o $(OUT)/tiles/t-%s.svbrdf.afs\n' "$region" "$halo" "$i"
		printf '\tproject -q --inks $(OUT)/inks.afs --method %s %s -o $@ $(OUT)/tiles/t-%s.svbrdf.afs\n' "$method" "$popts" "$i"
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

# the tiles are a make of their own, not a part of one this script runs under
unset MAKEFLAGS MFLAGS MAKELEVEL
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY
status=0
if [ "$run" = local ]; then
	# progress on a terminal: a line a tile
	prog=:
	[ -t 2 ] && prog=echo
	make -s -f "$out/tiles.mk" -j"$jobs" PROGRESS=$prog all || status=$?
else
	ntasks=$(( (ntiles + per - 1) / per ))
	# each task makes its range of tiles by the same rules
	cat > "$out/task.sh" <<EOF
#!/bin/sh
set -eu
PATH=$PATH
OMP_WAIT_POLICY=$OMP_WAIT_POLICY
export PATH OMP_WAIT_POLICY
i=\$((SLURM_ARRAY_TASK_ID * $per)) t=
while [ \$i -lt \$(( (SLURM_ARRAY_TASK_ID + 1) * $per )) ] && [ \$i -lt $ntiles ]; do
	t="\$t $out/tiles/t-\$i.afs"; i=\$((i + 1))
done
exec make -s -f $out/tiles.mk \$t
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
echo "$me: $W x $H pixels in $ntiles tiles of $tile ($run); $out/print.exr and $(ls "$out" | grep -c '^sep-.*\.tif$') separations"
