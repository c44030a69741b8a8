/* route: route optical fibres from a flat base to a parameterised surface.
 *
 * Fibre routing by the implicit variational method (thesis 4.4): a parameterised
 * surface in, the u and v fields on a voxel grid out, with the base layout and the
 * surface itself, for mesh-fibers. formats/route.md has the frames. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "mesh.h"
#include "route.h"
#include "util.h"

enum { O_SPACING = 256, O_VOXELS, O_MARGIN, O_GAP, O_AXIS, O_LAYOUT, O_AFFINE, O_ENERGY, O_WK, O_WS,
       O_SMOOTH, O_PARAM, O_RELAY, O_RELAYU, O_RELAYV, O_WALL, O_MAXMEM, O_TIMING, O_SEP, O_SCALE, O_ROOM, O_BASEZ, O_SOLVER, O_UNITS, O_STRETCH };

static void path_opt(struct route_opts *o, int c, const char *arg)
{
	double v[9];
	struct route_path *q;
	o->paths = xreallocarray(o->paths, o->npaths + 1, sizeof *o->paths);
	q = &o->paths[o->npaths++];
	memset(q, 0, sizeof *q);
	if (c == O_RELAY) {
		if (parse_doubles(arg, v, 5, "--relay") != 5)
			usage_die("--relay needs U,V,X,Y,Z");
		q->field = FIELD_BOTH, q->op = ROW_EQ, q->value[0] = v[0], q->value[1] = v[1];
		memcpy(q->a, v + 2, sizeof q->a);
	} else if (c == O_RELAYU || c == O_RELAYV) {
		if (parse_doubles(arg, v, 4, "--relay-u/v") != 4)
			usage_die("--relay-u and --relay-v need VALUE,X,Y,Z");
		q->field = c == O_RELAYU ? FIELD_U : FIELD_V, q->op = ROW_EQ, q->value[0] = v[0];
		memcpy(q->a, v + 1, sizeof q->a);
	} else {
		/* FIELD,OP,VALUE,X0,Y0,Z0,X1,Y1,Z1 */
		char f[8], op[8];
		int k = 0;
		if (sscanf(arg, "%7[^,],%7[^,],%n", f, op, &k) != 2 || k == 0)
			usage_die("--wall needs u|v,le|ge,VALUE,X0,Y0,Z0,X1,Y1,Z1");
		if (parse_doubles(arg + k, v, 7, "--wall") != 7)
			usage_die("--wall needs u|v,le|ge,VALUE,X0,Y0,Z0,X1,Y1,Z1");
		if ((strcmp(f, "u") && strcmp(f, "v")) || (strcmp(op, "le") && strcmp(op, "ge")))
			usage_die("--wall: the field is u or v and the side le or ge");
		q->field = f[0] == 'u' ? FIELD_U : FIELD_V;
		q->op = op[0] == 'l' ? ROW_LE : ROW_GE;
		q->value[0] = v[0];
		memcpy(q->a, v + 1, sizeof q->a);
		memcpy(q->b, v + 4, sizeof q->b);
	}
}


struct rt_opts {
	struct route_opts ro;
	const char *output, *param, *unit_given;
	int timing, use_ipopt, scaled;
	double scale, unit_mm;
};

/* --axis: the index in axes[] */
static int axis_opt(const char *s)
{
	static const char *axes[] = {"auto", "+x", "-x", "+y", "-y", "+z", "-z"};
	int a;
	for (a = 0; a < 7 && strcmp(s, axes[a]); a++)
		;
	if (a == 7)
		usage_die("--axis is auto, +x, -x, +y, -y, +z or -z");
	return a;
}

/* --units: the mesh's unit in mm */
static void units_opt(const char *s, struct rt_opts *o)
{
	static const struct { const char *name; double mm; } units[] = {
		{"um", 1e-3}, {"mm", 1}, {"cm", 10}, {"m", 1000}, {"in", 25.4}, {"ft", 304.8}};
	size_t u;
	for (u = 0; u < sizeof units / sizeof *units && strcmp(s, units[u].name); u++)
		;
	if (u == sizeof units / sizeof *units)
		usage_die("--units is um, mm, cm, m, in or ft, not '%s'", s);
	o->unit_mm = units[u].mm, o->scaled = 1, o->unit_given = units[u].name;
}

static void rt_options(int argc, char **argv, struct rt_opts *o)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"spacing", required_argument, 0, O_SPACING}, {"voxels", required_argument, 0, O_VOXELS},
		{"margin", required_argument, 0, O_MARGIN}, {"base-gap", required_argument, 0, O_GAP},
		{"axis", required_argument, 0, O_AXIS}, {"base-layout", no_argument, 0, O_LAYOUT},
		{"base-affine", required_argument, 0, O_AFFINE}, {"energy", required_argument, 0, O_ENERGY},
		{"wk", required_argument, 0, O_WK}, {"ws", required_argument, 0, O_WS},
		{"smooth-normals", required_argument, 0, O_SMOOTH}, {"param", required_argument, 0, O_PARAM},
		{"relay", required_argument, 0, O_RELAY}, {"relay-u", required_argument, 0, O_RELAYU},
		{"relay-v", required_argument, 0, O_RELAYV}, {"wall", required_argument, 0, O_WALL},
		{"max-memory", required_argument, 0, O_MAXMEM}, {"timing", no_argument, 0, O_TIMING},
		{"solver", required_argument, 0, O_SOLVER},
		{"sample-spacing", required_argument, 0, O_SEP}, {"scale", required_argument, 0, O_SCALE},
		{"room", required_argument, 0, O_ROOM}, {"base-z", required_argument, 0, O_BASEZ},
		{"units", required_argument, 0, O_UNITS}, {"stretch-target", required_argument, 0, O_STRETCH}, {0}};
	int c;
	*o = (struct rt_opts){.ro = {.voxels = 40000, .sample_sep = 1.5, .margin = 4, .energy = ENERGY_TRIHARMONIC,
	                             .max_bytes = 8.0 * (1 << 30)},
	                      .param = "lscm", .use_ipopt = -1, .scale = 1, .unit_mm = 1};
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_SPACING: o->ro.spacing = parse_double(optarg, "--spacing"); if (!(o->ro.spacing > 0)) usage_die("--spacing must be positive"); break;
		case O_VOXELS: o->ro.voxels = parse_long(optarg, 512, 200000000, "--voxels"); break;
		case O_MARGIN: o->ro.margin = (int)parse_long(optarg, 2, 64, "--margin"); break;
		case O_GAP: o->ro.base_gap = parse_double(optarg, "--base-gap"); if (!(o->ro.base_gap > 0)) usage_die("--base-gap must be positive"); break;
		case O_AXIS: o->ro.axis = axis_opt(optarg); break;
		case O_LAYOUT: o->ro.layout = 1; break;
		case O_AFFINE:
			if (parse_doubles(optarg, &o->ro.affine[0][0], 6, "--base-affine") != 6)
				usage_die("--base-affine needs U0,UX,UY,V0,VX,VY");
			o->ro.has_affine = 1;
			break;
		case O_ENERGY:
			if (!strcmp(optarg, "triharmonic")) o->ro.energy = ENERGY_TRIHARMONIC;
			else if (!strcmp(optarg, "thin-plate")) o->ro.energy = ENERGY_THINPLATE;
			else usage_die("--energy is triharmonic or thin-plate");
			break;
		case O_WK: o->ro.wk = parse_double(optarg, "--wk"); if (!(o->ro.wk >= 0)) usage_die("--wk must be >= 0"); break;
		case O_WS: o->ro.ws = parse_double(optarg, "--ws"); if (!(o->ro.ws >= 0)) usage_die("--ws must be >= 0"); break;
		case O_SMOOTH: o->ro.smooth = (int)parse_long(optarg, 0, 10000, "--smooth-normals"); break;
		case O_PARAM:
			o->param = optarg;
			if (strcmp(o->param, "lscm") && strcmp(o->param, "dcm") && strcmp(o->param, "mvc") && strcmp(o->param, "arap"))
				usage_die("--param is lscm, dcm, mvc or arap");
			break;
		case O_RELAY: case O_RELAYU: case O_RELAYV: case O_WALL: path_opt(&o->ro, c, optarg); break;
		case O_MAXMEM: o->ro.max_bytes = parse_gib(optarg, "--max-memory"); break;
		case O_TIMING: o->timing = 1; break;
		case O_SOLVER:
			if (!strcmp(optarg, "ipopt")) o->use_ipopt = 1;
			else if (strcmp(optarg, "cholmod")) usage_die("--solver must be cholmod or ipopt");
			else o->use_ipopt = 0;
			break;
		case O_BASEZ: o->ro.base_z = parse_double(optarg, "--base-z"); o->ro.has_base_z = 1; break;
		case O_ROOM: o->ro.room = parse_double(optarg, "--room"); if (!(o->ro.room >= 0)) usage_die("--room must be >= 0"); break;
		case O_SCALE: o->scale = parse_double(optarg, "--scale"); if (!(o->scale > 0)) usage_die("--scale must be positive"); o->scaled = 1; break;
		case O_STRETCH:
			if (!strcmp(optarg, "fit")) o->ro.stretch_fit = 1;
			else if (strcmp(optarg, "mean")) usage_die("--stretch-target is mean or fit");
			else o->ro.stretch_fit = 0;
			break;
		case O_UNITS: units_opt(optarg, o); break;
		case O_SEP: o->ro.sample_sep = parse_double(optarg, "--sample-spacing"); if (!(o->ro.sample_sep >= 0.5)) usage_die("--sample-spacing must be at least 0.5 (voxels)"); break;
		default: args_common(c, &o->output);
		}
	}
	afs_check_output(o->output);
	if (argc - optind != 1)
		usage_die("one mesh file is needed (OFF, OBJ, PLY, STL or 3MF)");
}

/* The surface read, checked, in millimetres (a 3MF states its unit; the user's
 * --units still has the last word; unit_from says which), parameterised, with its
 * vertex normals. */
static double *rt_surface(const char *in, struct rt_opts *o, struct mesh *m, char *unit_from, size_t len)
{
	char err[512];
	double *nrm;
	if (mesh_read(in, m, err, sizeof err) < 0)
		die("%s: %s", in, err);
	mesh_drop_unused(m);
	if (mesh_check_geometry(m, err, sizeof err) < 0 || mesh_check_manifold(m, !m->uv, err, sizeof err) < 0)
		die("%s: %s", in, err);
	if (o->unit_given)
		snprintf(unit_from, len, "--units %s", o->unit_given);
	else if (m->unit_mm > 0)
		o->unit_mm = m->unit_mm, snprintf(unit_from, len, "the 3MF file's unit, %g mm", m->unit_mm);
	else
		snprintf(unit_from, len, "no unit stated: millimetres");
	for (int i = 0; i < 3 * m->nv; i++)
		m->xyz[i] *= o->scale * o->unit_mm;
	if (mesh_self_intersects(m))
		die("%s: the surface intersects itself (CGAL): fibres could not end on it", in);
	if (!m->uv && mesh_parameterize(m, o->param, err, sizeof err) < 0)
		die("%s: %s", in, err);
	nrm = xmalloc((size_t)m->nv * 3 * sizeof *nrm);
	mesh_vertex_normals(m, nrm, o->ro.smooth);
	return nrm;
}

/* The fields u and v: CHOLMOD on the equality problem, IPOPT on a field with walls
 * (inequalities) or when asked for (the peer). */
static double *rt_solve(const char *in, const struct rt_opts *o, struct route_problem *p, struct route_energy *e,
                        struct route_report *rep)
{
	int ineq[2] = {0, 0};
	char err[512];
	double *x;
	route_energy_build(e, p);
	for (size_t r = 0; r < p->nrows; r++)
		if (p->rows[r].op != ROW_EQ)
			for (int f = 0; f < 2; f++)
				ineq[f] |= p->rows[r].field == FIELD_BOTH || p->rows[r].field == f + 1;
	if (o->use_ipopt == 0 && (ineq[0] || ineq[1]))
		die("%s: walls are inequalities, which --solver cholmod does not solve", in);
	if (o->use_ipopt == 1)
		ineq[0] = ineq[1] = 1;  /* the peer: IPOPT on the same equality problem */
	x = xcalloc(p->nvar * 2, sizeof *x);
	if ((!ineq[0] || !ineq[1]) && route_solve(p, e, x, rep, o->ro.max_bytes, err, sizeof err) < 0)
		die("%s: %s", in, err);
	for (int f = 0; f < 2; f++)
		if (ineq[f] && route_solve_ipopt(p, e, f, x, rep, err, sizeof err) < 0)
			die("%s: %s", in, err);
	if (o->timing)
		fprintf(stderr, "%s: %d x %d x %d = %zu voxels, %zu constraints: factor %.3f s, solve %.3f s, "
		        "factor nonzeros %.0f, memory estimate %.0f MiB\n", argv0, p->g.nx, p->g.ny, p->g.nz,
		        route_nodes(&p->g), p->nrows, rep->t_factor, rep->t_solve, rep->lnz, rep->mem_estimate / (1 << 20));
	return x;
}

/* The size assumed, always: a 10 in sheet read as 10 mm is found out here; a mesh
 * read as millimetres that no printer would make at that size was most likely
 * modelled in metres, inches or unit size. Said after the output, so that a
 * refused mesh gets one line. */
static void rt_say_size(const char *in, const struct rt_opts *o, const struct mesh *m, double across,
                        const char *unit_from)
{
	double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	if (!o->scaled && !(m->unit_mm > 0) && (across < 5 || across > 2000)) {
		warn("%s: the mesh is %.3g mm across, read as millimetres: if it is in other units, give "
		     "--units (um, mm, cm, m, in, ft) or --scale", in, across);
		return;
	}
	if (quiet)
		return;
	for (int i = 0; i < m->nv; i++)
		for (int k = 0; k < 3; k++)
			lo[k] = fmin(lo[k], m->xyz[3 * i + k]), hi[k] = fmax(hi[k], m->xyz[3 * i + k]);
	fprintf(stderr, "%s: %s: read as %.4g x %.4g x %.4g mm (%s%s); --units or --scale to change\n", argv0, in,
	        hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], unit_from, o->scale != 1 ? ", scaled" : "");
}

int main(int argc, char **argv)
{
	struct rt_opts o;
	struct mesh m;
	struct route_problem p;
	struct route_energy e;
	struct route_report rep = {0};
	struct afs_writer w;
	double R[3][3], *nrm, *x, across;
	char err[512], unit_from[64], unit_said[80];
	const char *in;

	args_init(argc, argv);
	rt_options(argc, argv, &o);
	in = argv[optind];
	nrm = rt_surface(in, &o, &m, unit_from, sizeof unit_from);
	snprintf(unit_said, sizeof unit_said, "%s%s", unit_from, o.scale != 1 ? ", scaled" : "");
	o.ro.unit_from = unit_said;
	across = mesh_extent(&m);
	if (route_setup(&p, &m, nrm, &o.ro, R, err, sizeof err) < 0)
		die("%s: %s", in, err);
	x = rt_solve(in, &o, &p, &e, &rep);
	afs_open_output(&w, o.output);
	if (route_write(&w, &p, &o.ro, &rep, &m, nrm, x, (const double (*)[3])R, argc, argv) < 0)
		afs_write_die(&w);
	afs_close_output(&w);
	rt_say_size(in, &o, &m, across, unit_from);
	route_energy_free(&e);
	free(p.rows), free(x), free(nrm), free(o.ro.paths);
	mesh_free(&m);
	return 0;
}
