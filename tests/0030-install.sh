#!/bin/sh
# make install and uninstall under DESTDIR; a print workflow links libappfab through
# pkg-config and writes a frame the programs read.
. "$(dirname "$0")/lib.sh"
d=$T/root
make -s -C "$TOP" install DESTDIR="$d" PREFIX=/usr > "$T/log" 2>&1
ok $? "make install DESTDIR=... PREFIX=/usr"
for p in $(sed -n 's/^PROGS = //p' "$TOP/Makefile"); do
	[ -x "$d/usr/bin/$p" ] && [ -f "$d/usr/share/man/man1/$p.1" ]
	ok $? "$p and its man page are installed"
done
[ -f "$d/usr/lib/libappfab.a" ] && [ -f "$d/usr/include/appfab/afs.h" ]
ok $? "library and headers are installed"
is "$(cd "$TOP/lib" && ls */*.h | wc -l | tr -d ' ')" "$(ls "$d/usr/include/appfab" | wc -l | tr -d ' ')" "every header of every lib/ folder is installed"
cat > "$T/w.c" <<'C'
#include <afs.h>
int main(void)
{
	struct afs_frame f;
	struct afs_writer w;
	double x[3] = {1, 2.5, 4};
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", 1);
	afs_add_axis(&f, "col", 3);
	afs_writer_init(&w, stdout, "stdout");
	return afs_write_header(&w, &f) || afs_write_f64(&w, x, 3);
}
C
flags=$(PKG_CONFIG_PATH=$d/usr/lib/pkgconfig pkg-config --define-variable=prefix="$d/usr" --cflags --libs appfab)
ok $? "pkg-config knows appfab"
cc -o "$T/w" "$T/w.c" $flags 2> "$T/cc.log"
ok $? "a program links against the installed libappfab"
[ -s "$T/cc.log" ] && sed 's/^/# /' "$T/cc.log"
is "$("$T/w" | afs-dump | tail -1)" "0	1	2.5	4" "and writes a frame afs-dump reads"

# The wings through pkg-config alone: a gamut projection (the thesis metric, two inks
# and a target half way between them) and a fibre routing (a plane over its base,
# CHOLMOD, then the same field by IPOPT), which pull in CGAL's, lcms2's, CHOLMOD's,
# IPOPT's and OpenMP's libraries.
cat > "$T/g.c" <<'C'
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <afs.h>
#include <angular.h>
#include <env.h>
#include <gamut.h>
#include <mesh.h>
#include <metric.h>
#include <route.h>
int main(int argc, char **argv)
{
	static double A[90 * 90], I[270], Y[270];
	struct afs_axis th = {0}, to = {0};
	struct env e;
	struct metric m;
	struct gamut g;
	double x[2] = {1, 0}, F;
	strcpy(th.name, "theta_h");
	strcpy(to.name, "theta_o");
	th.count = to.count = 90;
	afs_axis_sampling(&th, AFS_MIDPOINT, 0, M_PI / 2);
	afs_axis_sampling(&to, AFS_MIDPOINT, 0, M_PI / 2);
	env_init_invf(&e);
	env_matrix(&e, &to, &th, A);
	metric_init_angular(&m, METRIC_THESIS, 4, &to, &th, A);
	/* grey curves, one three times the other: rho is per channel, 90 x 3 */
	static double inks[2 * 270], target[270];
	for (int i = 0; i < 270; i++) {
		inks[i] = 0.05;
		inks[270 + i] = 0.15;
		target[i] = 0.25 * 0.05 + 0.75 * 0.15;
	}
	gamut_init(&g, &m, 2, inks);
	metric_render(&m, target, I);
	gamut_target(&g, I, Y);
	gamut_project(&g, Y, x, NULL, &F);
	printf("%.4f %.4f\n", x[0], x[1]);

	struct mesh me = {0};
	struct route_problem p;
	struct route_energy en;
	struct route_opts o = {0};
	struct route_report rep;
	double R[3][3], *n, *u, *ui;
	char err[256];
	if (mesh_read(argv[1], &me, err, sizeof err) < 0)
		return fprintf(stderr, "%s\n", err), 1;
	o.voxels = 8000;
	o.sample_sep = 1.5;
	o.margin = 4;
	o.energy = ENERGY_TRIHARMONIC;
	o.wk = 0;
	o.max_bytes = 1e9;
	n = malloc(me.nv * 3 * sizeof *n);
	mesh_vertex_normals(&me, n, 0);
	if (route_setup(&p, &me, n, &o, R, err, sizeof err) < 0)
		return fprintf(stderr, "%s\n", err), 1;
	route_energy_build(&en, &p);
	u = calloc(p.nvar * 2, sizeof *u);
	ui = calloc(p.nvar * 2, sizeof *ui);
	if (route_solve(&p, &en, u, &rep, o.max_bytes, err, sizeof err) < 0 ||
	    route_solve_ipopt(&p, &en, 0, ui, &rep, err, sizeof err) < 0)
		return fprintf(stderr, "%s\n", err), 1;
	double d = 0;
	for (size_t i = 0; i < p.nvar; i++)
		d = fmax(d, fabs(u[i] - ui[i]));
	printf("%s %.0e\n", d < 1e-6 ? "agree" : "differ", d < 1e-6 ? 0.0 : d);
	(void)argc;
	return 0;
}
C
$PY "$TOP/examples/fibres/shapes.py" plane 20 10 > "$T/plane.obj"
cc -o "$T/g" "$T/g.c" $flags 2> "$T/cc.log"
ok $? "a program calling the gamut and routing functions links with pkg-config's flags alone"
[ -s "$T/cc.log" ] && sed 's/^/# /' "$T/cc.log"
is "$("$T/g" "$T/plane.obj" 2> "$T/g.log" | tr '\n' ' ')" "0.2500 0.7500 agree 0e+00 " \
	"it finds the mixture of two inks and CHOLMOD and IPOPT agree on the plane's u"
[ -s "$T/g.log" ] && sed 's/^/# /' "$T/g.log" | head -5
# A library call given bad input returns an error and its caller goes on (the
# library never ends the process): latlong_read on a square map, on a missing file,
# and then on a good one.
cat > "$T/l.c" <<'C'
#include <stdio.h>
#include <stdlib.h>
#include <latlong.h>
int main(int argc, char **argv)
{
	char err[256];
	int w, h;
	for (int i = 1; i < argc; i++) {
		float *rgb = latlong_read(argv[i], &w, &h, err, sizeof err);
		if (rgb)
			printf("read %d x %d\n", w, h), free(rgb);
		else
			printf("refused: %s\n", err);
	}
	puts("went on");
	return 0;
}
C
$PY "$TOP/tests/mkmaps.py" exr "$T/square.exr" 2 2 none 0.5,0.3,0.1
$PY "$TOP/tests/mkmaps.py" exr "$T/latlong.exr" 4 2 none 0.5,0.3,0.1
cc -o "$T/l" "$T/l.c" $flags 2> "$T/cc.log" && "$T/l" "$T/square.exr" "$T/missing.exr" "$T/latlong.exr" > "$T/l.out" 2>&1
ok $? "a program reading lat-long maps through the installed library runs to its end"
is "$(sed -n 1p "$T/l.out")" "refused: $T/square.exr: 2 x 2 is not a lat-long map (width must be twice the height)" \
	"a square map: an error returned, with the library's one-line message"
like "$(sed -n 2p "$T/l.out")" "^refused: $T/missing.exr: " "a missing file: an error returned"
is "$(sed -n '3,$p' "$T/l.out" | tr '\n' ' ')" "read 4 x 2 went on " "and the program goes on to read a good map"
# the same for the table and stream readers: brdf_table_read on a row that is no
# number, curves_read on a stream cut short, then both on good input
cat > "$T/t.c" <<'C'
#include <stdio.h>
#include <brdf_table.h>
#include <svbrdf.h>
int main(int argc, char **argv)
{
	char err[1024];
	for (int i = 1; i < argc; i++) {
		struct brdf_set set = {0};
		struct afs_reader r;
		struct curves c;
		if (i % 2 && brdf_table_read(argv[i], -1, &set, err, sizeof err) < 0)
			printf("refused: %s\n", err);
		else if (i % 2)
			printf("%d materials\n", set.n);
		else if (afs_open(&r, argv[i], err, sizeof err) < 0 || curves_read(&r, &c, err, sizeof err) < 0)
			printf("refused: %s\n", err);
		else
			printf("%d curves\n", c.n);
	}
	puts("went on");
	return 0;
}
C
printf 'name\tmodel\tkd\nred\tlambert\tlots\n' > "$T/bad.tsv"
printf 'name\tmodel\tkd\nred\tlambert\t0.5\nblue\tlambert\t0.2\n' > "$T/good.tsv"
"$d/usr/bin/rho-sample" --table "$T/good.tsv" -o "$T/good.afs" && head -c 300 "$T/good.afs" > "$T/cut.afs"
cc -o "$T/t" "$T/t.c" $flags 2> "$T/cc.log" && "$T/t" "$T/bad.tsv" "$T/cut.afs" "$T/good.tsv" "$T/good.afs" > "$T/t.out" 2>&1
ok $? "a program reading tables and streams through the installed library runs to its end"
is "$(sed -n 1p "$T/t.out")" "refused: $T/bad.tsv: line 2: kd: 'lots' is not one or three numbers" \
	"a table with a bad number: an error returned naming file and line"
is "$(sed -n 2p "$T/t.out")" "refused: $T/cut.afs: frame 1: truncated payload" \
	"a stream cut short: an error returned naming file and frame"
is "$(sed -n '3,$p' "$T/t.out" | tr '\n' ' ')" "2 materials 2 curves went on " "and the program goes on to read good ones"
# OpenImageIO is opened on a program's first image, from the program's own tree
# (lib/common/image_oiio_load.c); no program links it, so those that write no image
# do not load its 260 libraries
[ -f "$d/usr/lib/appfab/appfab-oiio.so" ]
ok $? "the OpenImageIO bridge is installed"
linked=$(for p in $(sed -n 's/^PROGS = //p' "$TOP/Makefile"); do
	readelf -d "$d/usr/bin/$p" | grep -q 'NEEDED.*OpenImageIO' && printf '%s ' "$p"; done)
is "$linked" "" "no installed program links OpenImageIO"
rho-sample -q --model lambert --kd 0.5 -o "$T/lam.afs"
LD_DEBUG=files "$d/usr/bin/render" --env point --size 17 --no-labels -o "$T/lam.png" "$T/lam.afs" 2> "$T/ld.log"
is "$?:$(grep -c "file=$d/usr/bin/../lib/appfab/appfab-oiio.so .*dynamically loaded" "$T/ld.log")" "0:1" \
	"the installed render writes its PNG through the installed bridge"
printf 'material\ttheta_h\tR\tG\tB\n0\t0\t0.5\t0.5\t0.5\n1\t0\t0.1\t0.1\t0.1\n' |
	afs-pack -k rho -a material:2 -a theta_h:1:midpoint:0:1.5707963267948966 -a channel > "$T/two.afs"
LD_DEBUG=files "$d/usr/bin/svbrdf-gen" --case edge --size 4x2 -o "$T/sv.afs" "$T/two.afs" 2> "$T/ld.log"
is "$?:$(grep -c 'appfab-oiio\|libOpenImageIO' "$T/ld.log")" "0:0" "svbrdf-gen, writing no picture, loads no OpenImageIO"
make -s -C "$TOP" uninstall DESTDIR="$d" PREFIX=/usr > "$T/log" 2>&1
is "$(find "$d" -type f | wc -l | tr -d ' ')" 0 "make uninstall removes every installed file"
done_testing
