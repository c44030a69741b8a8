#!/bin/sh
# Prints in tiles: pbr-svbrdf cuts the maps over one basis, project maps each tile,
# separate stitches them a row at a time. A clipped print in tiles is the whole
# print to the byte, under make -j and as a Slurm job array on a one-node cluster
# this test starts; tiles that are missing, overlap, are stale or failed are refused
# with the place named and nothing written.
. "$(dirname "$0")/lib.sh"
M=$T/maps
mkdir -p "$M"
# 67 x 53: tiles of 24 leave a ragged last column and row
$PY "$TOP/tests/mkmaps.py" tiles "$M" 67 53
maps="--base-color $M/base-color.png --metallic $M/metallic.png --roughness $M/roughness.png"
rho-sample -q --kind inks --table "$TOP/examples/inks/inks-22.tsv" -o "$T/inks.afs"
# shellcheck disable=SC2086
pbr-svbrdf -q $maps -o "$T/whole.afs"
project -q --inks "$T/inks.afs" --method clip -o "$T/whole-print.afs" "$T/whole.afs"
mkdir "$T/A"
separate -q --exr "$T/A/print.exr" --prefix "$T/A/sep" "$T/whole-print.afs"
ok $? "the whole print separates"

# one tile's weights are the whole's window
# shellcheck disable=SC2086
pbr-svbrdf -q $maps --basis-only -o "$T/basis.afs"
# shellcheck disable=SC2086
pbr-svbrdf -q $maps --basis "$T/basis.afs" --region 24,24,24,24 --halo 3 -o "$T/t.afs"
is "$(afs-info "$T/t.afs" | grep -E 'meta tile' | tr -d ' ' | tr '\n' ' ')" \
	"metatile=24,24,24,24 metatile.window=21,21,30,30 metatile.image=67,53 metatile.basis=$(afs-info "$T/t.afs" | sed -n 's/^ *meta tile.basis=//p') " \
	"--region 24,24,24,24 --halo 3: the tile, its window, the image and the basis in meta"
afs-dump -f 2 "$T/whole.afs" | awk -F '\t' 'NR > 1 && $1 >= 21 && $1 < 51 && $2 >= 21 && $2 < 51' | cut -f3- > "$T/w1"
afs-dump -f 2 "$T/t.afs" | tail -n +2 | cut -f3- > "$T/w2"
cmp -s "$T/w1" "$T/w2"
ok $? "and its weights are the whole svBRDF's window ($(wc -l < "$T/w2" | tr -d ' ') pixels)"

# the tiled job, local: every file the same bytes as the whole's
sh "$TOP/pipelines/tiled-print.sh" --tile 24 --halo 3 --keep-tiles "$M" "$T/B" > "$T/B.log" 2>&1
is "$?:$(cat "$T/B.log")" "0:tiled-print: 67 x 53 pixels in 9 tiles of 24 (local); $T/B/print.exr and 22 separations" "pipelines/tiled-print.sh: 9 tiles under make -j"
same() {  # same DIR-A DIR-B: the count of identical files, or the first that differs
	c=0
	for f in "$1"/sep-* "$1"/print.exr; do
		cmp -s "$f" "$2/${f##*/}" || { echo "differs: ${f##*/}"; return; }
		c=$((c + 1))
	done
	echo "$c identical"
}
is "$(same "$T/A" "$T/B")" "45 identical" "the clipped print in tiles is the whole print to the byte (22 TIFFs, 22 masks, the EXR)"
sh "$TOP/pipelines/tiled-print.sh" --tile 24 --halo 3 --keep-tiles "$M" "$T/B" > /dev/null 2>&1
is "$(same "$T/A" "$T/B")" "45 identical" "and a rerun over its own tiles gives the same bytes"
# glTF's packed metallic-roughness map in place of the two grey maps: the same print
mkdir -p "$T/Mp"
$PY "$TOP/tests/mkmaps.py" tiles "$T/Mp" 67 53 packed
sh "$TOP/pipelines/tiled-print.sh" --tile 24 --halo 3 "$T/Mp" "$T/Bp" > /dev/null 2>&1
is "$?:$(same "$T/A" "$T/Bp")" "0:45 identical" "glTF's packed metallic-roughness.png (B, G) in place of two grey maps: the same bytes"

# cluster in tiles: the job clusters the whole image once (project --model-only on
# pbr-svbrdf --cluster-image) and every tile maps its pixels with that model, so the
# tiles are the whole print to the byte, with no halo
project -q --inks "$T/inks.afs" --method cluster -k 8 -o "$T/whole-cluster.afs" "$T/whole.afs"
mkdir "$T/AK"
separate -q --exr "$T/AK/print.exr" --prefix "$T/AK/sep" "$T/whole-cluster.afs"
sh "$TOP/pipelines/tiled-print.sh" --tile 32 --method cluster --project-opts "-k 8" "$M" "$T/K" > "$T/K.log" 2>&1
is "$?:$(cat "$T/K.log")" "0:tiled-print: 67 x 53 pixels in 6 tiles of 32 (local); $T/K/print.exr and 22 separations" "cluster in tiles of 32 with no halo: made, and no warning"
is "$(same "$T/AK" "$T/K")" "45 identical" "the cluster print in tiles is the whole print to the byte"
sh "$TOP/pipelines/tiled-print.sh" --tile 24 --halo 5 --method cluster --project-opts "-k 8" "$M" "$T/K2" > /dev/null 2>&1
is "$(same "$T/AK" "$T/K2")" "45 identical" "and so in tiles of 24 with a halo of 5"
is "$(afs-info "$T/K/model.afs" | sed -n 's/^ *meta model\.\(image\|reduced\|neighbours\)=/\1=/p' | tr '\n' ' ')" "image=67,53 reduced=1 neighbours=4 " \
	"the model records the image, its reduction (none below 512 x 512 pixels) and the neighbours"
# a model must be of this image, over these inks and this basis
mkdir -p "$T/C"
# shellcheck disable=SC2086
pbr-svbrdf -q $maps --basis "$T/basis.afs" --region 0,0,32,32 -o "$T/k0.afs"
err=$(project --inks "$T/inks.afs" --method cluster --cluster-model "$T/K/model.afs" -o "$T/C/x.afs" "$T/whole.afs" 2>&1)
is "$?:$err" "0:" "the model maps the whole image it was made of"
afs-dump -f 2 "$T/C/x.afs" | tail -n +2 > "$T/x1"
afs-dump -f 2 "$T/whole-cluster.afs" | tail -n +2 > "$T/x2"
cmp -s "$T/x1" "$T/x2"
ok $? "to the whole print's ink amounts, every pixel ($(wc -l < "$T/x1" | tr -d ' '))"
rm -f "$T/C/x.afs"
rho-sample -q --kind inks --table "$TOP/examples/inks/inks-12.tsv" -o "$T/inks12.afs"
err=$(project --inks "$T/inks12.afs" --method cluster --cluster-model "$T/K/model.afs" -o "$T/C/x.afs" "$T/k0.afs" 2>&1)
like "$?:$(ls "$T/C" | wc -l | tr -d ' '):$err" "^1:0:project: the cluster model was made over other inks or another metric \(model.gamut [0-9a-f]{8}, these [0-9a-f]{8}\)$" "a model over other inks: exit 1, nothing written"
pbr-svbrdf -q --base-color "$M/base-color.png" --metallic "$M/metallic.png" --roughness 0.6 -o "$T/r6.afs"
err=$(project --inks "$T/inks.afs" --method cluster --cluster-model "$T/K/model.afs" -o "$T/C/x.afs" "$T/r6.afs" 2>&1)
like "$?:$(ls "$T/C" | wc -l | tr -d ' '):$err" "^1:0:project: the cluster model was made over another basis \(model.basis [0-9a-f]{8}, this svBRDF's [0-9a-f]{8}\)$" "a model over another basis (other maps): exit 1"
mkdir -p "$T/M3"
$PY "$TOP/tests/mkmaps.py" tiles "$T/M3" 40 30
pbr-svbrdf -q --base-color "$T/M3/base-color.png" --metallic "$T/M3/metallic.png" --roughness "$T/M3/roughness.png" --basis "$T/basis.afs" -o "$T/m3.afs"
err=$(project --inks "$T/inks.afs" --method cluster --cluster-model "$T/K/model.afs" -o "$T/C/x.afs" "$T/m3.afs" 2>&1)
is "$?:$(ls "$T/C" | wc -l | tr -d ' '):$err" "1:0:project: the cluster model is of a 67 x 53 image, this svBRDF of 40 x 30" "a model of another image's size: exit 1"
# tiles mapped with two models (say a rerun with other options, stitched by hand)
project -q --inks "$T/inks.afs" --method cluster -k 6 --model-only -o "$T/model6.afs" "$T/whole.afs"
project -q --inks "$T/inks.afs" --method cluster --cluster-model "$T/model6.afs" -o "$T/k0-6.afs" "$T/k0.afs"
project -q --inks "$T/inks.afs" --method cluster --cluster-model "$T/K/model.afs" -o "$T/k0-8.afs" "$T/k0.afs"
# shellcheck disable=SC2086
pbr-svbrdf -q $maps --basis "$T/basis.afs" --region 32,0,35,32 -o "$T/k1.afs"
project -q --inks "$T/inks.afs" --method cluster --cluster-model "$T/K/model.afs" -o "$T/k1-8.afs" "$T/k1.afs"
err=$(separate --prefix "$T/C/sep" "$T/k0-6.afs" "$T/k1-8.afs" 2>&1)
like "$?:$(ls "$T/C" | wc -l | tr -d ' '):$err" "^1:0:separate: $T/k0-6.afs and $T/k1-8.afs: tiles mapped with different cluster models \([0-9a-f]{8}, [0-9a-f]{8}\): one of them is stale; make it again$" \
	"tiles of two cluster models: refused, nothing written"
err=$(separate --prefix "$T/C/sep" "$T/k0-8.afs" "$T/k1-8.afs" 2>&1)
like "$?:$err" "^1:separate: the 2 tiles do not cover the 67 x 53 image" "and tiles of one model pass that check (to the cover check)"
rm -f "$T"/C/*
err=$(project --inks "$T/inks.afs" --cluster-model "$T/K/model.afs" -o "$T/C/x.afs" "$T/k0.afs" 2>&1)
like "$?:$err" "^2:project: --cluster-model and --model-only are for --method cluster" "a model for the clip: a usage error"
err=$(project --inks "$T/inks.afs" --method cluster --cluster-model "$T/whole.afs" -o "$T/C/x.afs" "$T/k0.afs" 2>&1)
is "$?:$err" "1:project: $T/whole.afs: frame 1: kind rho, expected table" "an svBRDF given as the model: exit 1, the file named"

# bad tiles: refused before anything is written
mkdir -p "$T/C"
tl=$T/B/tiles
err=$(separate --prefix "$T/C/sep" "$tl/t-0.afs" "$tl/t-1.afs" "$tl/t-2.afs" "$tl/t-3.afs" "$tl/t-5.afs" "$tl/t-6.afs" "$tl/t-7.afs" "$tl/t-8.afs" 2>&1)
is "$?:$(ls "$T/C" | wc -l | tr -d ' '):$err" "1:0:separate: the 8 tiles do not cover the 67 x 53 image: no tile owns columns 24..47, rows 24..47 (576 pixels in all): a tile is missing or failed" "a missing tile: exit 1, the pixels named, nothing written"
err=$(separate --prefix "$T/C/sep" "$tl"/t-?.afs "$tl/t-4.afs" 2>&1)
is "$?:$(ls "$T/C" | wc -l | tr -d ' '):$err" "1:0:separate: $tl/t-4.afs and $tl/t-4.afs: both own columns 24..47, rows 24..47: tiles must not overlap (their halos may)" "overlapping tiles: exit 1, the files and pixels named"
err=$(separate --prefix "$T/C/sep" "$tl"/t-?.afs "$T/whole-print.afs" 2>&1)
is "$?:$err" "1:separate: $T/whole-print.afs: not a tile (no meta tile): give one whole print, or tiles of one image" "a whole print among tiles is refused"
# a stale tile: made from maps changed since (a constant roughness)
mkdir "$T/M2"
cp "$M/base-color.png" "$M/metallic.png" "$T/M2/"
pbr-svbrdf -q --base-color "$T/M2/base-color.png" --metallic "$T/M2/metallic.png" --roughness 0.6 --basis-only -o "$T/basis2.afs"
pbr-svbrdf -q --base-color "$T/M2/base-color.png" --metallic "$T/M2/metallic.png" --roughness 0.6 --basis "$T/basis2.afs" --region 24,24,24,24 -o "$T/s.afs"
project -q --inks "$T/inks.afs" -o "$T/stale.afs" "$T/s.afs"
set -- "$tl/t-0.afs" "$tl/t-1.afs" "$tl/t-2.afs" "$tl/t-3.afs" "$T/stale.afs" "$tl/t-5.afs" "$tl/t-6.afs" "$tl/t-7.afs" "$tl/t-8.afs"
err=$(separate --basis "$T/B/basis.afs" --prefix "$T/C/sep" "$@" 2>&1)
like "$?:$(ls "$T/C" | wc -l | tr -d ' '):$err" "^1:0:separate: $T/stale.afs: made over basis [0-9a-f]{8}, not this job's [0-9a-f]{8}: a stale tile \\(from other maps or an earlier run\\); make it again$" "a stale tile against the job's basis: exit 1, the file named, nothing written"
err=$(separate --prefix "$T/C/sep" "$@" 2>&1)
like "$?:$err" "^1:separate: $tl/t-0.afs and $T/stale.afs: tiles over different bases \\([0-9a-f]{8}, [0-9a-f]{8}\\): one of them is stale; make it again$" "and without it, tiles over two bases"
# a tile whose basis cannot hold the maps' pixels
err=$(pbr-svbrdf --base-color 0.5 --metallic 1 --roughness 0.95 --basis "$T/basis.afs" -o "$T/C/x.afs" 2>&1)
like "$?:$(ls "$T/C" | wc -l | tr -d ' '):$err" "^1:0:pbr-svbrdf: pixel \\(0, 0\\) has roughness 0\\.9[0-9]+, outside the basis's nodes 0\\.1[0-9]* to 0\\.7[0-9]+: the basis was made from other maps$" "pbr-svbrdf --basis over other maps: exit 1, the pixel named"
# a tile that fails in the job: the pipeline names it and stitches nothing
cp -r "$T/B" "$T/D"
rm -f "$T/D"/sep-* "$T/D/print.exr" "$T/D/tiles/t-4.afs"
mkdir "$T/D/tiles/t-4.afs"
err=$(sh "$TOP/pipelines/tiled-print.sh" --tile 24 --halo 3 "$M" "$T/D" 2>&1 | tail -n 1)
is "$?:$(ls "$T/D" | grep -c '^sep-\|^print'):$err" "0:0:tiled-print: tiles not made: 4 (24,24,24,24): nothing stitched" "a tile that fails: named with its region, nothing stitched"
sh "$TOP/pipelines/tiled-print.sh" --tile 24 --halo 3 "$M" "$T/D" > /dev/null 2>&1
is "$?" 1 "and the job exits 1"
rmdir "$T/D/tiles/t-4.afs"

# Slurm: the same job as an array on a one-node cluster started here
if [ "$(id -u)" != 0 ] || ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
	skip "Slurm: needs root and Debian's slurm-wlm and munge (.ci/setup-debian installs them)"
	skip "Slurm: a cancelled job"
elif ! grep -q ' /sys/fs/cgroup ' /proc/mounts; then
	# slurmd 22.05 starts its cgroup plugin whatever the configuration says
	skip "Slurm: slurmd needs /sys/fs/cgroup, which is not mounted here (a chroot without /sys)"
	skip "Slurm: a cancelled job"
else
	. "$TOP/tests/slurm-local.sh"
	if slurm_start "$T/slurm"; then
		sh "$TOP/pipelines/tiled-print.sh" --run slurm --tiles-per-task 4 --partition tiles --tile 24 --halo 3 "$M" "$T/E" > "$T/E.log" 2>&1
		got="$?:$(tail -n 1 "$T/E.log"):$(same "$T/B" "$T/E")"
		want="0:tiled-print: 67 x 53 pixels in 9 tiles of 24 (slurm); $T/E/print.exr and 22 separations:45 identical"
		is "$got" "$want" "Slurm: 9 tiles as an array of 3 tasks, stitched: the local run's bytes"
		[ "$got" = "$want" ] || tail -n 5 "$T/E.log" "$T/slurm/slurmctld.log" "$T/slurm/slurmd.log" | sed 's/^/# /'
		is "$(cat "$T/E"/slurm-*.log | grep -c 'made, of 9'):$(cat "$T/E"/slurm-*.log | grep -c 'threads$')" "9:3" \
			"Slurm: the task logs show each task's tiles and threads, and a line per tile made"
		# a job cancelled while it waits: nothing stitched, the tiles named
		rm -rf "$T/E/tiles" "$T/E"/sep-* "$T/E/print.exr"
		sh "$TOP/pipelines/tiled-print.sh" --run slurm --sbatch-opts --begin=now+600 --tile 24 --halo 3 "$M" "$T/E" > "$T/F.log" 2>&1 &
		tp=$!
		# the job appears once the basis is made (at most 120 s, for a loaded machine)
		for i in $(seq 1200); do squeue -h -n appfab-tiles -o %i 2>/dev/null | grep -q . && break; sleep 0.1; done
		scancel -n appfab-tiles
		wait $tp
		is "$?:$(ls "$T/E" | grep -c '^sep-\|^print'):$(tail -n 1 "$T/F.log")" \
			"1:0:tiled-print: tiles not made: 0 (0,0,24,24) 1 (24,0,24,24) 2 (48,0,19,24) 3 (0,24,24,24) 4 (24,24,24,24) 5 (48,24,19,24) 6 (0,48,24,5) 7 (24,48,24,5) 8 (48,48,19,5): nothing stitched" \
			"Slurm: a cancelled job: exit 1, every tile named, nothing stitched"
	else
		ok 1 "Slurm: the one-node cluster started ($(tail -n 3 "$T/slurm/slurmctld.out" "$T/slurm/slurmd.out" | tr '\n' ' '))"
		skip "Slurm: a cancelled job"
	fi
	slurm_stop
fi
done_testing
