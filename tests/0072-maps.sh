#!/bin/sh
# The maps users have: folders named as texture sites name them (found by the
# tags in the names, as Blender's Node Wrangler finds them, any format
# OpenImageIO reads) and glTF materials (textures beside the file, embedded, or
# factors alone); what the pipelines say when maps are missing or ambiguous; and a
# tiled job that resumes.
. "$(dirname "$0")/lib.sh"
weights() { afs-dump -f 2 "$1" | tail -n +2 | cksum; }  # the pixels, not the command line
M=$T/maps
mkdir -p "$M" "$T/packed"
$PY "$TOP/tests/mkmaps.py" tiles "$M" 20 12
$PY "$TOP/tests/mkmaps.py" tiles "$T/packed" 20 12 packed

# a Poly Haven folder: diff as JPEG, the packed arm map, and maps with no role
P=$T/rock
mkdir "$P"
oiiotool "$M/base-color.png" -o "$P/aerial_rocks_02_diff_1k.jpg"
cp "$T/packed/metallic-roughness.png" "$P/aerial_rocks_02_arm_1k.png"
cp "$M/roughness.png" "$P/aerial_rocks_02_nor_gl_1k.png"
cp "$M/roughness.png" "$P/aerial_rocks_02_disp_1k.png"
echo "CC0" > "$P/aerial_rocks_02.txt"
is "$(pbr-svbrdf --list-maps --maps "$P" | cut -f1,2 | tr '\t\n' ' |')" \
	"base colour $P/aerial_rocks_02_diff_1k.jpg|metallic $P/aerial_rocks_02_arm_1k.png:b|roughness $P/aerial_rocks_02_arm_1k.png:g|" \
	"a Poly Haven folder: diff (JPEG) and the packed arm map found; nor_gl, disp and the licence left alone"
pbr-svbrdf -q --maps "$P" -o "$T/rock.afs"
pbr-svbrdf -q --base-color "$P/aerial_rocks_02_diff_1k.jpg" --metallic "$P/aerial_rocks_02_arm_1k.png:b" \
	--roughness "$P/aerial_rocks_02_arm_1k.png:g" -o "$T/rock-named.afs"
is "$(weights "$T/rock.afs")" "$(weights "$T/rock-named.afs")" "and the svBRDF is the one the maps named by hand give"
err=$(pbr-svbrdf --maps "$P" -o "$T/said.afs" 2>&1)
is "$err" "pbr-svbrdf: $P: base colour aerial_rocks_02_diff_1k.jpg, metallic aerial_rocks_02_arm_1k.png:b (packed metallic-roughness: blue), roughness aerial_rocks_02_arm_1k.png:g (packed metallic-roughness: green)" \
	"and it says on stderr which file plays which role"

# names as other sites and tools write them: FILES... -> what --list-maps finds
names() {  # names CASE FILE...: the roles found, "role=file[:c];" each, or the refusal
	d=$T/names/$1
	shift
	mkdir -p "$d"
	for f in "$@"; do cp "$M/base-color.png" "$d/$f"; done
	# shellcheck disable=SC2086
	pbr-svbrdf --list-maps --maps "$d" ${OPTS-} 2>&1 | awk -F '\t' -v d="$d/" 'NF < 3 { print; next } { sub(d, "", $2); printf "%s=%s;", $1, $2 }'
}
is "$(names plate Metal_Plate_BaseColor.png Metal_Plate_Metalness.png Metal_Plate_Roughness.png Metal_Plate_Normal.png)" \
	"base colour=Metal_Plate_BaseColor.png;metallic=Metal_Plate_Metalness.png;roughness=Metal_Plate_Roughness.png;" \
	"Metal_Plate_*: the material's name (metal) is no metallic tag"
is "$(OPTS="--roughness 0.5" names one Metal_Plate_BaseColor.png)" "base colour=Metal_Plate_BaseColor.png;metallic=0;" \
	"a single Metal_Plate_BaseColor: the last role tag counts (the roughness given)"
is "$(names brick brick_albedo.tif brick_metal.tif brick_rough.tif)" \
	"base colour=brick_albedo.tif;metallic=brick_metal.tif;roughness=brick_rough.tif;" "albedo, metal, rough (TIFF)"
is "$(names wood T_Wood_Col.PNG T_Wood_Mtl.PNG T_Wood_Rgh.PNG)" \
	"base colour=T_Wood_Col.PNG;metallic=T_Wood_Mtl.PNG;roughness=T_Wood_Rgh.PNG;" "col, mtl, rgh, in capitals"
is "$(names sand sand_Diffuse.png sand_Smoothness.png)" \
	"base colour=sand_Diffuse.png;metallic=0;glossiness=sand_Smoothness.png;" "diffuse and smoothness, no metallic map: a dielectric read as glossiness"
is "$(names robot robot_BaseColor.png robot_metallicRoughness.png)" \
	"base colour=robot_BaseColor.png;metallic=robot_metallicRoughness.png:b;roughness=robot_metallicRoughness.png:g;" "glTF's metallicRoughness, camelCase"
is "$(names bronze Bronze_BaseColor.png Bronze_MaskMap.png)" \
	"base colour=Bronze_BaseColor.png;metallic=Bronze_MaskMap.png:r;glossiness=Bronze_MaskMap.png:a;" "Unity's mask map: metallic in red, smoothness in alpha"
is "$(names leaf leaf_diffuse.png leaf_specular.png leaf_glossiness.png)" \
	"diffuse=leaf_diffuse.png;specular=leaf_specular.png;glossiness=leaf_glossiness.png;" "diffuse, specular and glossiness: the specular convention"
is "$(names both floor_color.png floor_rough.png floor_roughness_old.exr floor_metal.png 2>&1 | sed "s#$T/names/both#D#")" \
	"pbr-svbrdf: D: two roughness maps, floor_rough.png and floor_roughness_old.exr: name one with an option" \
	"two roughness maps: refused, both named"

# refusals: one line, exit 1, nothing written; an option settles them
A=$T/twodiff
mkdir "$A"
cp "$M/base-color.png" "$A/rock_diff_2k.png"
oiiotool "$M/base-color.png" -o "$A/rock_diff_4k.jpg"
cp "$M/roughness.png" "$A/rock_rough_2k.png"
err=$(pbr-svbrdf --maps "$A" -o "$T/out/x.afs" 2>&1)
is "$?:$err:$(ls "$T/out" 2>/dev/null | wc -l)" "1:pbr-svbrdf: $A: two base colour maps, rock_diff_2k.png and rock_diff_4k.jpg: name one with an option:0" \
	"two base colour maps (2k and 4k): exit 1, both named, nothing written"
pbr-svbrdf -q --maps "$A" --base-color "$A/rock_diff_2k.png" -o "$T/a.afs"
ok $? "and --base-color names the one to use"
mkdir "$T/norough"
cp "$M/base-color.png" "$T/norough/wall_color.png"
err=$(pbr-svbrdf --maps "$T/norough" -o "$T/x.afs" 2>&1)
is "$?:$err" "1:pbr-svbrdf: $T/norough: no roughness map (a name carrying roughness, rough or rgh; or glossiness: gloss, glossiness or smoothness; or a packed orm, arm or metallicRoughness map); name it with --roughness or --glossiness" \
	"no roughness map: the tags it looks for and the option named"
pbr-svbrdf -q --maps "$T/norough" --roughness 0.5 -o "$T/x.afs"
ok $? "and --roughness 0.5 completes the folder"
mkdir "$T/nobase"
cp "$M/roughness.png" "$T/nobase/wall_rough.png"
err=$(pbr-svbrdf --maps "$T/nobase" -o "$T/x.afs" 2>&1)
is "$?:$err" "1:pbr-svbrdf: $T/nobase: no base colour map (a file whose name carries basecolor, albedo, diffuse, diff, col, color or colour, in a format OpenImageIO reads); name it with --base-color" \
	"no base colour map: the tags named"
# the pipelines stop with that line, not the shell's
for p in pbr-print tiled-print; do
	err=$(sh "$TOP/pipelines/$p.sh" "$T/norough" "$T/$p-out" 2>&1)
	is "$?:$err" "1:pbr-svbrdf: $T/norough: no roughness map (a name carrying roughness, rough or rgh; or glossiness: gloss, glossiness or smoothness; or a packed orm, arm or metallicRoughness map); name it with --roughness or --glossiness" \
		"pipelines/$p.sh on a folder with no roughness map: pbr-svbrdf's line, exit 1"
done
sh "$TOP/pipelines/pbr-print.sh" --roughness 0.5 --dpi 300 --inks "$TOP/examples/inks/inks-12.tsv" "$T/norough" "$T/pp" > /dev/null 2>&1
is "$?:$(ls "$T/pp" | grep -c '^sep-.*\.tif$')" "0:12" "pbr-print.sh --roughness 0.5 --inks inks-12: 12 separations"
like "$(oiiotool --info -v "$T/pp/sep-white-matte.tif" | grep -i 'XResolution')" "XResolution: 300" "and --dpi 300 is recorded in them"
like "$(sh "$TOP/pipelines/pbr-print.sh" --help)" "^pbr-print.sh \\[OPTIONS\\] \\[MAPS \\[OUTDIR\\]\\]" "pbr-print.sh --help"
err=$(sh "$TOP/pipelines/pbr-print.sh" --bogus 2>&1)
is "$?:$err" "2:pbr-print: unknown option --bogus
usage: pbr-print [--inks TABLE] [--dpi N] [--base-color MAP ...] [MAPS [OUTDIR]]" "an unknown option: exit 2 and the synopsis"
# a tinted roughness map: the refusal names the way out
$PY "$TOP/tests/mkmaps.py" png "$T/tinted_rough.png" 4 2 8 none 0.5,0.45,0.5
err=$(pbr-svbrdf --base-color 0.5 --metallic 0 --roughness "$T/tinted_rough.png" -o "$T/x.afs" 2>&1)
like "$?:$err" "^1:pbr-svbrdf: $T/tinted_rough.png: pixel \\(0, 0\\) is coloured .*; a scalar map must be grey \\(or name one channel: $T/tinted_rough.png:g\\)$" \
	"a tinted roughness map: :g named as the way to read one channel"

# glTF: textures beside the file, in a .glb, as data URIs: the maps' svBRDF
G=$T/gltf
mkdir "$G"
cp "$T/packed/base-color.png" "$T/packed/metallic-roughness.png" "$G/"
pbr-svbrdf -q --base-color "$G/base-color.png" --metallic "$G/metallic-roughness.png:b" --roughness "$G/metallic-roughness.png:g" -o "$T/g-named.afs"
want=$(weights "$T/g-named.afs")
for m in ext:gltf glb:glb datauri:gltf; do
	$PY "$TOP/tests/mkgltf.py" "${m%:*}" "$G/${m%:*}.${m#*:}" "$G/base-color.png" "$G/metallic-roughness.png"
	pbr-svbrdf -q --maps "$G/${m%:*}.${m#*:}" -o "$T/g.afs"
	is "$?:$(weights "$T/g.afs")" "0:$want" "glTF, textures ${m%:*} (.${m#*:}): the svBRDF of the same maps named by hand"
done
# factors: into the textures (metallic 1 x 0.3, roughness 204/255 x 0.5), or alone
$PY "$TOP/tests/mkmaps.py" png "$G/mr.png" 20 12 8 none 1,0.8,1
$PY "$TOP/tests/mkgltf.py" glb "$G/f.glb" "$G/base-color.png" "$G/mr.png" 1,1,1,0.3,0.5
pbr-svbrdf -q --maps "$G/f.glb" -o "$T/g.afs"
pbr-svbrdf -q --base-color "$G/base-color.png" --metallic 0.3 --roughness 0.4 -o "$T/g-named.afs"
is "$(weights "$T/g.afs")" "$(weights "$T/g-named.afs")" "glTF factors multiply the textures (metallic 1 x 0.3, roughness 0.8 x 0.5)"
$PY "$TOP/tests/mkgltf.py" factors "$G/c.gltf" 0.8,0.2,0.1 0.3 0.6
pbr-svbrdf -q --maps "$G/c.gltf" -o "$T/g.afs"
pbr-svbrdf -q --base-color 0.8,0.2,0.1 --metallic 0.3 --roughness 0.6 -o "$T/g-named.afs"
is "$(weights "$T/g.afs")" "$(weights "$T/g-named.afs")" "a glTF material with factors and no textures: those constants"
# KHR_materials_pbrSpecularGlossiness: diffuse, specular in RGB, glossiness in A
$PY "$TOP/tests/mkmaps.py" png "$G/sg.png" 20 12 8 none 0.2,0.2,0.2,0.7 3,4=0.9,0.6,0.2,0.3
$PY "$TOP/tests/mkgltf.py" specgloss "$G/sg.gltf" "$G/base-color.png" "$G/sg.png"
pbr-svbrdf -q --maps "$G/sg.gltf" -o "$T/g.afs"
pbr-svbrdf -q --diffuse "$G/base-color.png" --specular "$G/sg.png" --glossiness "$G/sg.png:a" -o "$T/g-named.afs"
is "$?:$(weights "$T/g.afs")" "0:$(weights "$T/g-named.afs")" "KHR_materials_pbrSpecularGlossiness: the specular convention's maps"
$PY "$TOP/tests/mkgltf.py" two "$G/two.gltf"
err=$(pbr-svbrdf --maps "$G/two.gltf" -o "$T/out/x.afs" 2>&1)
is "$?:$err" "1:pbr-svbrdf: $G/two.gltf: 2 materials (rock, gold): choose one with --material NAME or INDEX" "two materials: refused, named"
pbr-svbrdf -q --maps "$G/two.gltf" --material gold -o "$T/g.afs"
pbr-svbrdf -q --base-color 1,0.8,0.3 --metallic 1 --roughness 0.3 -o "$T/g-named.afs"
is "$(weights "$T/g.afs")" "$(weights "$T/g-named.afs")" "and --material gold picks the second"

# a tiled job resumes: only what is missing or out of date is made again
R=$T/resume
made() { grep -c 'made, of' "$1"; }
sh "$TOP/pipelines/tiled-print.sh" --tile 8 --keep-tiles --progress "$M" "$R" > "$T/r1.log" 2>&1
is "$?:$(made "$T/r1.log")" "0:6" "tiled-print --progress: a line per tile where stderr is no terminal (6 tiles)"
b1=$(stat -c %Y.%y "$R/basis.afs")
cp -r "$R" "$T/whole"
sh "$TOP/pipelines/tiled-print.sh" --tile 8 --keep-tiles --progress "$M" "$R" > "$T/r2.log" 2>&1
is "$?:$(made "$T/r2.log"):$(stat -c %Y.%y "$R/basis.afs")" "0:0:$b1" "a rerun over made tiles makes none, and leaves the basis as it was"
rm "$R/tiles/t-4.afs"
sh "$TOP/pipelines/tiled-print.sh" --tile 8 --keep-tiles --progress "$M" "$R" > "$T/r3.log" 2>&1
is "$?:$(grep 'made, of' "$T/r3.log")" "0:tiled-print: tile t-4 (8,8,8,4) made, of 6" "a job that lost a tile: the rerun makes that one"
same=0; for f in "$R"/sep-* "$R/print.exr"; do cmp -s "$f" "$T/whole/${f##*/}" && same=$((same + 1)); done
is "$same" 45 "and its print is the first run's to the byte"
touch -d '+1 minute' "$M/roughness.png"
sh "$TOP/pipelines/tiled-print.sh" --tile 8 --progress "$M" "$R" > "$T/r4.log" 2>&1
is "$?:$(made "$T/r4.log"):$([ -e "$R/tiles" ] && echo tiles left || echo no tiles)" "0:6:no tiles" \
	"a map changed: every tile is made again; without --keep-tiles the tiles are removed when the print is made"
err=$(sh "$TOP/pipelines/tiled-print.sh" --tile 8 --method gradient --inks "$T/no-such.tsv" "$M" "$T/cl" 2>&1)
is "$err" "tiled-print: warning: --method gradient with --halo 0: each tile is mapped alone, so it differs from the whole print at its seams; give --halo 16 or more
tiled-print: $T/no-such.tsv: no such ink table" "gradient tiles without a halo: a warning"
err=$(sh "$TOP/pipelines/tiled-print.sh" --tile 8 --method cluster "$M" "$T/cl" 2>&1 | grep -c '^tiled-print: warning')
is "$err" 0 "cluster tiles without a halo: no warning (the job's one model makes them exact)"
# The plainest PNG, PNM and PFM files are read without OpenImageIO
# (lib/common/image_native.c): each pixel the same float as OpenImageIO gives
# (APPFAB_IMAGE_NATIVE=0 sends every file to it), whole and in bands of rows, and
# OpenImageIO not loaded. Files with anything more (gAMA, sRGB, a palette, 1 bit,
# 16-bit PNM, a PFM scale of 2) or a fault (a bad CRC, cut short) go to it, and its
# messages with them, also a fault found only when the rows are read.
I=$T/images
mkdir "$I"
: "${APPFAB_BUILD:=$TOP/build}"
$PY "$TOP/tests/mkimages.py" "$I" 23 17
for f in "$I"/*; do
	name=${f##*/}
	got=$("$APPFAB_BUILD/tests/imgdump" "$f" 2>&1)
	st=$?
	want=$(APPFAB_IMAGE_NATIVE=0 "$APPFAB_BUILD/tests/imgdump" "$f" 2>&1)
	wst=$?
	case $name in
	n-*) how="OpenImageIO not loaded" ;;
	*) how="OpenImageIO loaded" ;;
	esac
	want=$(printf '%s\n' "$want" | sed '$d'; echo "$how")
	case $name in *-badcrc.png | *-idatcrc.png | *-short.png) how="its refusals, by rows and whole" ;; esac
	is "$st:$got" "$wst:$want" "$name: the pixels OpenImageIO gives, $how"
done
done_testing
