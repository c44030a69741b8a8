/* mesh-fibers: grow fibres through routed fields, measure them, and make their print
 * files (meshes, 3MF, slices, .gcvf).
 *
 * Fibres grown through the fields route(1) solved: one per (u, v) pixel of the
 * surface, from its base position (Newton on the base layout) along grad u x grad v
 * until it meets the surface; per-point curvature and compression, per-fibre and
 * bundle statistics (thesis Table 4.1). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <errno.h>
#include <sys/stat.h>

#include "afs_io.h"
#include "args.h"
#include "fibre.h"
#include "ofile.h"
#include "correlation.h"
#include "util.h"

enum { O_FIBRES = 256, O_STEP, O_STATS, O_TIMING, O_PICTURE, O_LATTICE, O_GAP, O_RES, O_CORES, O_MAXTRI, O_TOL, O_SEG, O_CLAD, O_3MF, O_SLICES, O_DPI, O_LAYER, O_NOTHIN, O_GCVF, O_MATERIALS, O_ALLOWNARROW, O_COREFINE, O_MINCONN, O_PRINTER, O_NOZZLE };

/* What the command line asks for; the PolyJet preset (the thesis's 0.15 mm
 * cladding gap at a 0.042 mm resolution) unless --printer fdm. */
struct mf_opts {
	const char *output, *statsfile, *picture, *cores, *clad, *tmf, *slices, *gcvf;
	char *material[2];
	double dpi[2], layer, gap, res, tol, maxseg, min_conn, nozzle_mm, stepf;
	int hex, thin, allow_narrow, corefine, gap_given, res_given, fdm, count, timing;
	long maxtri;
};

/* Print files asked for: the fibres become cores (and slices print the same). */
static int mf_meshes(const struct mf_opts *o)
{
	return o->cores || o->clad || o->tmf || o->slices || o->gcvf;
}

static void mf_option(int c, struct mf_opts *o)
{
	if (c == O_FIBRES)
		o->count = (int)parse_long(optarg, 1, 10000000, "--fibres");
	else if (c == O_STEP) {
		o->stepf = parse_double(optarg, "--step");
		if (!(o->stepf > 0 && o->stepf <= 1))
			usage_die("--step is a fraction of a voxel in (0, 1]");
	} else if (c == O_STATS)
		o->statsfile = optarg;
	else if (c == O_TIMING)
		o->timing = 1;
	else if (c == O_PICTURE)
		o->picture = optarg;
	else if (c == O_LATTICE) {
		if (strcmp(optarg, "hex") && strcmp(optarg, "square"))
			usage_die("--lattice is hex or square");
		o->hex = !strcmp(optarg, "hex");
	} else if (c == O_GAP)
		o->gap = parse_double(optarg, "--gap"), o->gap_given = 1;
	else if (c == O_PRINTER) {
		if (strcmp(optarg, "polyjet") && strcmp(optarg, "fdm"))
			usage_die("--printer is polyjet or fdm, not '%s'", optarg);
		o->fdm = !strcmp(optarg, "fdm");
	} else if (c == O_NOZZLE) {
		o->nozzle_mm = parse_double(optarg, "--nozzle");
		if (!(o->nozzle_mm >= 0.1 && o->nozzle_mm <= 2))
			usage_die("--nozzle is a nozzle's diameter in mm, 0.1 to 2");
	} else if (c == O_RES) {
		o->res_given = 1;
		o->res = parse_double(optarg, "--resolution");
		if (!(o->res > 0))
			usage_die("--resolution must be positive");
	} else if (c == O_CORES)
		o->cores = optarg;
	else if (c == O_CLAD)
		o->clad = optarg;
	else if (c == O_3MF)
		o->tmf = optarg;
	else if (c == O_SLICES)
		o->slices = optarg;
	else if (c == O_NOTHIN)
		o->thin = 0;
	else if (c == O_ALLOWNARROW)
		o->allow_narrow = 1;
	else if (c == O_COREFINE)
		o->corefine = 1;
	else if (c == O_MINCONN) {
		o->min_conn = parse_double(optarg, "--min-connected");
		if (!(o->min_conn >= 0 && o->min_conn <= 100))
			usage_die("--min-connected is a percentage, 0 to 100");
	}
	else if (c == O_GCVF)
		o->gcvf = optarg;
	else if (c == O_MATERIALS) {
		char *comma = strchr(optarg, ',');
		if (!comma || comma == optarg || !comma[1] || strchr(comma + 1, ',') || strpbrk(optarg, "<>&\"'"))
			usage_die("--materials is CORE,CLADDING: two names, without XML's special characters");
		o->material[0] = xstrdup(optarg), o->material[1] = strchr(o->material[0], ',') + 1;
		o->material[1][-1] = 0;
	}
	else if (c == O_DPI) {
		if (parse_doubles(optarg, o->dpi, 2, "--dpi") != 2 || !(o->dpi[0] > 0 && o->dpi[1] > 0))
			usage_die("--dpi is X,Y (positive)");
	} else if (c == O_LAYER) {
		o->layer = parse_double(optarg, "--layer");
		if (!(o->layer > 0))
			usage_die("--layer must be positive");
	}
	else if (c == O_MAXTRI)
		o->maxtri = parse_long(optarg, 12, 2000000000, "--max-triangles");
	else if (c == O_TOL) {
		o->tol = parse_double(optarg, "--tolerance");
		if (!(o->tol > 0 && o->tol < 90))
			usage_die("--tolerance is in degrees, between 0 and 90");
	} else if (c == O_SEG) {
		o->maxseg = parse_double(optarg, "--max-segment");
		if (!(o->maxseg > 0))
			usage_die("--max-segment must be positive");
	}
	else
		args_common(c, &o->output);
}

/* The options, the printer's preset, and what the printer cannot take, refused
 * before any input is read. */
static void mf_options(int argc, char **argv, struct mf_opts *o)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"fibres", required_argument, 0, O_FIBRES}, {"step", required_argument, 0, O_STEP},
		{"stats", required_argument, 0, O_STATS}, {"timing", no_argument, 0, O_TIMING}, {"picture", required_argument, 0, O_PICTURE},
		{"lattice", required_argument, 0, O_LATTICE}, {"gap", required_argument, 0, O_GAP},
		{"resolution", required_argument, 0, O_RES}, {"cores-stl", required_argument, 0, O_CORES},
		{"max-triangles", required_argument, 0, O_MAXTRI}, {"tolerance", required_argument, 0, O_TOL},
		{"max-segment", required_argument, 0, O_SEG},
		{"cladding-stl", required_argument, 0, O_CLAD}, {"3mf", required_argument, 0, O_3MF},
		{"slices", required_argument, 0, O_SLICES}, {"dpi", required_argument, 0, O_DPI}, {"layer", required_argument, 0, O_LAYER},
		{"no-thin", no_argument, 0, O_NOTHIN}, {"gcvf", required_argument, 0, O_GCVF},
		{"materials", required_argument, 0, O_MATERIALS}, {"allow-narrow", no_argument, 0, O_ALLOWNARROW},
		{"printer", required_argument, 0, O_PRINTER}, {"nozzle", required_argument, 0, O_NOZZLE},
		{"corefine", no_argument, 0, O_COREFINE}, {"min-connected", required_argument, 0, O_MINCONN}, {0}};
	int c;
	*o = (struct mf_opts){.material = {"VeroClear", "Agilus30Clr"}, .dpi = {600, 300}, .layer = 0.027, .gap = 0.15,
	                      .res = 0.042, .tol = 3, .maxseg = 2, .min_conn = 95, .stepf = 0.25, .hex = 1, .thin = 1,
	                      .count = 1000};
	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1)
		mf_option(c, o);
	afs_check_output(o->output);
	if (argc - optind > 1)
		usage_die("one input at most");
	if (o->nozzle_mm && !o->fdm)
		usage_die("--nozzle goes with --printer fdm");
	/* FDM: a wall is one extrusion wide, so the cladding gap and the narrowest
	 * core are the nozzle's width (0.15 mm gaps were laid down as 115 to 146% of
	 * the cladding's volume by PrusaSlicer, a 0.4 mm nozzle's within 10%) */
	if (o->fdm) {
		if (!o->nozzle_mm)
			o->nozzle_mm = 0.4;
		if (!o->gap_given)
			o->gap = o->nozzle_mm;
		if (!o->res_given)
			o->res = o->nozzle_mm;
		if (o->gcvf)
			usage_die("--gcvf is a PolyJet job: not with --printer fdm");
	}
	if (o->gcvf) {
		struct stat st;
		/* the modes of the public .gcvf builders: 600 x 300 dpi, 27 or 14 um layers */
		if (o->dpi[0] != 600 || o->dpi[1] != 300)
			usage_die("--gcvf: --dpi %g,%g is no voxel-print resolution (GrabCAD's is 600,300)", o->dpi[0], o->dpi[1]);
		if (fabs(o->layer - 0.027) > 1e-9 && fabs(o->layer - 0.014) > 1e-9)
			usage_die("--gcvf: --layer %g mm is no voxel-print layer (0.027 or 0.014)", o->layer);
		for (int k = 0; k < 2; k++)
			if (!strncasecmp(o->material[k], "SUP", 3))
				usage_die("--gcvf: %s is a support material, which a MODEL_ONLY voxel print does not place; "
				          "name model materials (default VeroClear,Agilus30Clr)", o->material[k]);
		if (stat(o->gcvf, &st) == 0 && S_ISDIR(st.st_mode))
			die("%s: exists and is a directory; --gcvf writes one file (a zip)", o->gcvf);
	}
	if (mf_meshes(o) && !o->hex)
		usage_die("core meshes need hexagonal sections: --lattice hex");
	/* the printer cannot print a cladding wall thinner than its resolution */
	if (!(o->gap >= o->res))
		die("%s: --gap %g mm is below the printer's resolution of %g mm: the cladding would not print",
		    optind < argc ? argv[optind] : "<stdin>", o->gap, o->res);
}

/* The fibres, one per target (u, v) of the lattice, and what became of them. */
struct grown {
	struct fibre *fib;
	int nf, conn, wrong, unstarted, *ij;
	double *tuv, *txyz, lat[4];
	struct fibre_growth gr;
};

/* Every fibre grown from its base point through the fields, in parallel. */
static void grow(const struct fibre_field *F, const struct mf_opts *o, struct grown *g)
{
	struct timespec t0, t1;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	double zmax = -INFINITY;
	g->gr = (struct fibre_growth){o->stepf * F->g.h, 0, {0, 0}};
	g->nf = fibre_targets(&F->m, o->count, o->hex, &g->tuv, &g->txyz, &g->ij, g->lat);
	for (int i = 0; i < F->m.nv; i++)
		g->gr.prefer[0] += F->m.xyz[3 * i] / F->m.nv, g->gr.prefer[1] += F->m.xyz[3 * i + 1] / F->m.nv,
		zmax = fmax(zmax, F->m.xyz[3 * i + 2]);
	int nf = g->nf;
	struct fibre *fib = g->fib = xcalloc(nf > 0 ? nf : 1, sizeof *fib);
	/* a fibre longer than this many times the base-to-top height loops */
	g->gr.max_len = 4 * ((zmax - F->zb) + (F->g.nx + F->g.ny) * F->g.h);
	int done = 0;
	#pragma omp parallel for schedule(dynamic, 16)
	for (int i = 0; i < nf; i++) {
		struct fibre *f = &fib[i];
		f->uv[0] = g->tuv[2 * i], f->uv[1] = g->tuv[2 * i + 1];
		memcpy(f->target, g->txyz + 3 * i, sizeof f->target);
		fibre_grow_at(F, &g->gr, f);
		#pragma omp atomic
		done++;
		if ((i & 63) == 0)
			#pragma omp critical
			progress("growing fibres", done, nf);
	}
	progress_end();
	clock_gettime(CLOCK_MONOTONIC, &t1);
	g->conn = g->wrong = g->unstarted = 0;
	for (int i = 0; i < nf; i++)
		g->conn += fib[i].connected, g->wrong += fib[i].wrong_side, g->unstarted += !fib[i].started;
	if (o->timing)
		fprintf(stderr, "%s: %d fibres grown in %.3f s\n", argv0, nf,
		        t1.tv_sec - t0.tv_sec + 1e-9 * (t1.tv_nsec - t0.tv_nsec));
}

/* A refusal that a mis-scaled surface could cause ends with the size and the
 * unit route took (a 10 in display read as 10 mm has fibres too thin to print). */
static const char *size_said(const struct fibre_field *F)
{
	static char s[256];
	double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (int i = 0; i < F->m.nv; i++)
		for (int k = 0; k < 3; k++)
			lo[k] = fmin(lo[k], F->m.xyz[3 * i + k]), hi[k] = fmax(hi[k], F->m.xyz[3 * i + k]);
	snprintf(s, sizeof s, " (the surface is %.4g x %.4g x %.4g mm%s%s; route --units or --scale to change)",
	         hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], *F->unit ? ", " : "", F->unit);
	return s;
}

/* No fibre connected, or (with print files asked for) too few: refused. */
static void refuse_unconnected(struct afs_reader *r, const struct fibre_field *F, const struct mf_opts *o,
                               const struct grown *g)
{
	int conn = g->conn, nf = g->nf;
	if (conn == 0)
		afs_die(r, "no fibre reaches the surface (of %d grown): the fields do not connect the base to it%s", nf,
		        size_said(F));
	/* a print with whole regions dark is not what was asked for */
	if (mf_meshes(o) && 100.0 * conn < o->min_conn * nf)
		afs_die(r, "%d of %d fibres reach the surface (%.1f%%, under --min-connected %g%%): %d never leave the base "
		        "and %d are lost on the way; %s may connect more%s",
		        conn, nf, 100.0 * conn / nf, o->min_conn, g->unstarted, nf - conn - g->unstarted,
		        F->base_layout ? "a finer grid (route --voxels)"
		                       : "route --base-layout (a base spread under the display) or a finer grid (route --voxels)",
		        size_said(F));
}

/* The base: folds and fibres too close to print, found before meshing; said after
 * it, or in the refusal's one line (why) when meshing fails on them. */
static void check_base(const struct fibre_field *F, const struct mf_opts *o, const struct grown *g,
                       struct base_check *bc, char *why, size_t whylen)
{
	if (!o->hex)
		return;
	fibre_base_check(F, g->fib, g->nf, g->ij, o->gap + o->res, bc);
	if (bc->fold_cells)
		snprintf(why, whylen, " (the base folds over itself over %.3g mm2 around (%.2f, %.2f) mm)",
		         bc->folded_mm2, bc->fold_at[0], bc->fold_at[1]);
	else if (bc->crammed)
		snprintf(why, whylen, " (%d of the fibres start nearer a neighbour than %.3g mm, the closest "
		         "pair %.3g mm apart at (%.2f, %.2f) mm)", bc->crammed, o->gap + o->res, bc->min_spacing, bc->min_at[0],
		         bc->min_at[1]);
}

/* "NAME: N fibres are left out of the print where WHY (the first at (x, y, z)
 * mm); DARK", in the singular for one */
static void warn_left_out(const char *name, int n, const double at[3], const char *why_one, const char *why_many,
                          const char *dark_one, const char *dark_many)
{
	if (n)
		warn("%s: %d %s left out of the print where %s (the first at (%.2f, %.2f, %.2f) mm); %s", name, n,
		     n == 1 ? "fibre is" : "fibres are", n == 1 ? why_one : why_many, at[0], at[1], at[2],
		     n == 1 ? dark_one : dark_many);
}

/* What the print left out or moved, and the base's faults, as warnings. */
static void warn_print(const char *name, const struct mf_opts *o, const struct base_check *bc,
                       const struct fibre_print *pr)
{
	if (bc->fold_cells)
		warn("%s: the base folds over itself over %.3g mm2 around (%.2f, %.2f) mm: the base layout is not "
		     "one-to-one there and fibres from both sheets cross (a larger --ws in route keeps it flatter)",
		     name, bc->folded_mm2, bc->fold_at[0], bc->fold_at[1]);
	if (bc->crammed)
		warn("%s: %d %s nearer a neighbour than the gap plus the printer's resolution (%.3g mm); "
		     "the closest pair %.3g mm apart at (%.2f, %.2f) mm: fewer --fibres or a smaller --gap", name,
		     bc->crammed, bc->crammed == 1 ? "fibre starts" : "fibres start", o->gap + o->res, bc->min_spacing,
		     bc->min_at[0], bc->min_at[1]);
	if (pr->walls.left_out)
		warn("%s: %d %s left out of the print: %s too near the display's side for a core of the "
		     "printer's resolution, moved in as far as half a fibre spacing or as their neighbours' cores allow (the first at (%.2f, %.2f, %.2f) mm); %s "
		     "stay dark", name, pr->walls.left_out, pr->walls.left_out == 1 ? "rim fibre is" : "rim fibres are",
		     pr->walls.left_out == 1 ? "it ends" : "they end", pr->walls.left_at[0], pr->walls.left_at[1],
		     pr->walls.left_at[2], pr->walls.left_out == 1 ? "its pixels" : "their pixels");
	warn_left_out(name, pr->crammed_out, pr->crammed_out_at,
	              "its neighbours left a section narrower than the printer's resolution",
	              "their neighbours left a section narrower than the printer's resolution", "its pixels stay dark",
	              "their pixels stay dark");
	warn_left_out(name, pr->thinned_out, pr->thinned_out_at,
	              "its core crossed and thinning left it narrower than the printer's resolution",
	              "their cores crossed and thinning left them narrower than the printer's resolution",
	              "its pixels stay dark", "their pixels stay dark");
	warn_left_out(name, pr->crossed_out, pr->crossed_out_at, "its core still crossed after thinning",
	              "their cores still crossed after thinning", "its pixel stays dark", "their pixels stay dark");
}

/* Hexagonal sections, their width distribution, and the core meshes and the
 * cladding when asked for (fibre_print_build); refused, with the advice for the
 * largest loss, when fewer than --min-connected would print. */
static void build_print(struct afs_reader *r, const struct fibre_field *F, const struct mf_opts *o, struct grown *g,
                        const struct uv_index *uvix, struct base_check *bc, const char *why, struct fibre_print *pr)
{
	char err[256];
	int meshes = mf_meshes(o), nf = g->nf;
	/* slices print the fibres the meshes would: moved off the walls, or left out */
	struct fibre_print_opts po = {o->gap, o->res, o->tol, o->maxseg, o->maxtri, o->thin, meshes, o->clad || o->tmf,
	                              &g->gr, uvix, g->lat[2], o->allow_narrow, o->corefine};
	/* refused: the one line says why; what was left out on the way is moot */
	if (fibre_print_build(F, g->fib, nf, g->ij, &po, pr, err, sizeof err) < 0)
		afs_die(r, "%s%s%s", err, why, size_said(F));
	/* a fibre left out of the print leaves its pixel as dark as a lost one */
	if (meshes && 100.0 * pr->printed < o->min_conn * nf) {
		/* the advice for the largest loss, and only what helps it: fewer fibres
		 * do not keep rim fibres off the walls (a dome at 1,000 fibres printed
		 * 73.6% against 74.6% at 1,500); the base layout does */
		int walls = pr->walls.left_out;
		const char *advice = walls >= pr->thinned_out && walls >= pr->crossed_out && walls >= pr->crammed_out
		                         ? (F->base_layout ? "the walls take the most: a lower --min-connected prints what fits"
		                                           : "the walls take the most: route --base-layout spreads the base "
		                                             "under the display and keeps rim fibres off them")
		                         : "fewer --fibres or a smaller --gap leaves each fibre more room";
		afs_die(r, "%d of %d fibres would print (%.1f%%, under --min-connected %g%%): of the %d that reach "
		        "the surface, %d are left out at the display's walls, %d where neighbours crammed them, "
		        "%d where thinning left them too narrow and %d where cores still crossed; %s%s%s",
		        pr->printed, nf, 100.0 * pr->printed / nf, o->min_conn, g->conn, walls, pr->crammed_out,
		        pr->thinned_out, pr->crossed_out, advice, why, size_said(F));
	}
	warn_print(r->name, o, bc, pr);
	/* the meta's spacing is the print's: rim fibres moved or left out */
	fibre_base_spacing(g->fib, nf, g->ij, o->gap + o->res, bc);
	if (pr->below_resolution && meshes)
		warn("%s: %ld %s narrower than the printer's resolution of %g mm (the thinnest %.3g mm, at "
		     "(%.2f, %.2f, %.2f) mm): %s", r->name, pr->below_resolution,
		     pr->below_resolution == 1 ? "section is" : "sections are", o->res, pr->core_q[0], pr->narrow_at[0],
		     pr->narrow_at[1], pr->narrow_at[2],
		     pr->below_resolution == 1 ? "it will not print as a core" : "they will not print as cores");
}

/* The polylines frame's meta: the counts and figures of the bundle and the print. */
static void set_meta(struct afs_frame *f, const struct mf_opts *o, const struct fibre_field *F, const struct grown *g,
                     const struct base_check *bc, const struct fibre_print *pr, const int peak[2][3])
{
	afs_meta_setf(f, "fibres", "%d", g->nf);
	afs_meta_setf(f, "connected", "%d", g->conn);
	afs_meta_setf(f, "wrong_side", "%d", g->wrong);
	afs_meta_setf(f, "unstarted", "%d", g->unstarted);
	if (o->hex) {
		afs_meta_setf(f, "base.folded_mm2", "%.6g", bc->folded_mm2);
		afs_meta_setf(f, "base.crammed", "%d", bc->crammed);
		afs_meta_setf(f, "base.min_spacing", "%.6g", isfinite(bc->min_spacing) ? bc->min_spacing : -1);
	}
	afs_meta_setf(f, "compression.peaks_base_middle_surface", "%d,%d,%d", peak[0][0], peak[0][1], peak[0][2]);
	afs_meta_setf(f, "compression_linear.peaks_base_middle_surface", "%d,%d,%d", peak[1][0], peak[1][1], peak[1][2]);
	if (o->hex) {
		afs_meta_setf(f, "core.min_median_max", "%.6g,%.6g,%.6g", pr->core_q[0], pr->core_q[1], pr->core_q[2]);
		afs_meta_setf(f, "gap", "%.17g", o->gap);
		afs_meta_setf(f, "sections.collapsed", "%d", pr->collapsed);
		afs_meta_setf(f, "sections.thinned", "%ld", pr->thinned);
		if (pr->kept)
			afs_meta_setf(f, "sections.kept", "%ld", pr->kept);
		if (pr->cores.nf)
			afs_meta_setf(f, "cores.triangles", "%d", pr->cores.nf);
		if (pr->cladding.nf) {
			afs_meta_setf(f, "cladding.triangles", "%d", pr->cladding.nf);
			afs_meta_setf(f, "cladding.slivers_dropped", "%ld", pr->slivers);
			afs_meta_setf(f, "cladding.ends_cut", "%d", pr->ends_cut);
			afs_meta_setf(f, "cladding.volume_mm3", "%.17g", trimesh_volume(&pr->cladding));
		}
		afs_meta_setf(f, "sections.inside_walls", "%ld", pr->inside_walls);
		afs_meta_setf(f, "fibres.moved_off_walls", "%d", pr->walls.moved);
		afs_meta_setf(f, "fibres.moved_max_mm", "%.6g", pr->walls.moved_max);
		afs_meta_setf(f, "fibres.left_out", "%d", pr->walls.left_out);
		afs_meta_setf(f, "fibres.left_out_thinned", "%d", pr->thinned_out);
		afs_meta_setf(f, "fibres.left_out_crossing", "%d", pr->crossed_out);
		afs_meta_setf(f, "fibres.left_out_crammed", "%d", pr->crammed_out);
		afs_meta_setf(f, "sections.below_resolution", "%ld", pr->below_resolution);
	}
	afs_meta_setf(f, "step", "%.17g", o->stepf * F->g.h);
}

/* Voxel slices to a folder or a .gcvf (name), timed with --timing. */
static void slice(const struct mf_opts *o, const struct fibre_field *F, const struct grown *g,
                  const struct slice_opts *so, const char *name)
{
	struct timespec t0, t1;
	struct slice_opts sp = *so;
	long n[4];
	double png = 0;
	char err[256], deflate[64] = "";
	sp.png_seconds = &png;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	if (fibre_slices(F, g->fib, g->nf, g->ij, g->lat, &sp, n, err, sizeof err) < 0)
		die("%s: %s", name, err);
	clock_gettime(CLOCK_MONOTONIC, &t1);
	double s = t1.tv_sec - t0.tv_sec + 1e-9 * (t1.tv_nsec - t0.tv_nsec), nv = (double)n[0] + n[1] + n[2];
	if (so->gcvf)
		snprintf(deflate, sizeof deflate, " (PNG deflate %.3f s of thread time)", png);
	if (o->timing)
		fprintf(stderr, "%s: %.0f voxels (%ld core, %ld cladding) sliced in %.3f s: %.3g voxels a minute%s\n", argv0,
		        nv, n[2], n[1], s, 60 * nv / s, deflate);
}

/* An STL staged with the program's other outputs. */
static void write_stl(const char *path, const struct trimesh *m, const char *what)
{
	FILE *fp = ofile_open(path);
	stl_write(fp, path, m, what);
	ofile_close(fp);
}

/* The stream (the polylines, then the fibres tables), the statistics, the meshes,
 * 3MF, picture, slices and .gcvf: each a temporary until all are whole (ofile.h). */
static void write_outputs(const struct mf_opts *o, const struct fibre_field *F, const struct grown *g,
                          const struct base_check *bc, const struct fibre_print *pr,
                          const double bundle[2][FIBRE_BUNDLE_NCOLS], const int peak[2][3], int argc, char **argv)
{
	static const char *pcols[] = {"line", "x", "y", "z", "curvature", "compression", NULL};
	const struct fibre *fib = g->fib;
	int nf = g->nf;
	char err[256];
	struct afs_frame f;
	struct afs_writer w;
	afs_frame_init(&f, "polylines", AFS_F64);
	size_t npts = 0;        /* after any fibre moved off the walls grew again */
	for (int i = 0; i < nf; i++)
		npts += fib[i].n;
	afs_add_axis(&f, "point", (int64_t)npts);
	afs_axis_labels(afs_add_axis(&f, "channel", 6), (char **)pcols);
	set_meta(&f, o, F, g, bc, pr, peak);
	afs_meta_provenance(&f, argc, argv);
	FILE *sfp = o->statsfile ? ofile_open(o->statsfile) : NULL;
	afs_open_output(&w, o->output);
	eafs_write_header(&w, &f);
	for (int i = 0; i < nf; i++)
		for (int k = 0; k < fib[i].n; k++) {
			double row[6] = {i, fib[i].p[3 * k], fib[i].p[3 * k + 1], fib[i].p[3 * k + 2], fib[i].curv[k], fib[i].comp[k]};
			eafs_write_f64(&w, row, 6);
		}
	afs_frame_free(&f);
	if (fibre_tables_write(&w, fib, nf, bundle, argc, argv) < 0)
		afs_write_die(&w);
	if (sfp)
		fibre_bundle_tsv(sfp, bundle);
	if (o->cores)
		write_stl(o->cores, &pr->cores, "appfab mesh-fibers: fibre cores, mm");
	if (o->clad)
		write_stl(o->clad, &pr->cladding, "appfab mesh-fibers: cladding, mm");
	if (o->tmf) {
		struct threemf_object ob[2] = {{"fibre cores", "VeroClear (core)", &pr->cores, {225, 235, 255}, 1},
		                               {"cladding", "Support (cladding)", &pr->cladding, {110, 110, 110}, 2}};
		if (threemf_write(o->tmf, ob, 2, err, sizeof err) < 0)
			die("%s: %s", o->tmf, err);
	}
	afs_close_output(&w);
	if (sfp)
		ofile_close(sfp);
	if (o->picture && fibre_picture(o->picture, fib, nf, F, err, sizeof err) < 0)
		die("%s: %s", o->picture, err);
	if (o->slices) {
		struct slice_opts so = {o->gap, o->dpi[0], o->dpi[1], o->layer, ofile_dir(o->slices, "manifest.tsv"), NULL, NULL,
		                        {o->material[0], o->material[1]}, NULL};
		slice(o, F, g, &so, o->slices);
	}
	if (o->gcvf) {
		FILE *gf = ofile_open(o->gcvf);
		struct slice_opts so = {o->gap, o->dpi[0], o->dpi[1], o->layer, NULL, gf, o->gcvf, {o->material[0], o->material[1]},
		                        NULL};
		slice(o, F, g, &so, o->gcvf);
		ofile_close(gf);
	}
}

/* The summary on stderr (not with -q). */
static void summary(const struct mf_opts *o, const struct grown *g, const struct fibre_print *pr,
                    const double bundle[2][FIBRE_BUNDLE_NCOLS], const int peak[2][3])
{
	const double *core_q = pr->core_q;
	fprintf(stderr, "%s: %d of %d fibres reach the surface (%d do not: %d never start, %d from its front)\n",
	        argv0, g->conn, g->nf, g->nf - g->conn, g->unstarted, g->wrong);
	if (o->hex)
		fprintf(stderr, "%s: core width (across flats) %.3f / %.3f / %.3f mm (min / median / max), gap %.3f mm, "
		        "%d collapsed sections\n", argv0, core_q[0], core_q[1], core_q[2], o->gap, pr->collapsed);
	if (mf_meshes(o))
		fprintf(stderr, "%s: core mesh %d triangles, %d vertices; %d rim fibres moved off the walls (at most "
		        "%.3f mm) to keep their cores printable\n", argv0, pr->cores.nf, pr->cores.nv, pr->walls.moved,
		        pr->walls.moved_max);
	if (o->clad || o->tmf)
		fprintf(stderr, "%s: cladding %d triangles (the boolean took %.2f s)\n", argv0, pr->cladding.nf, pr->t_bool);
	fprintf(stderr, "%-7s %14s %14s %15s %15s %10s %11s %12s %9s\n", "", "mean curv/mm", "max curv/mm",
	        "max compression", "(per field)", "length mm", "arrival deg", "transmission", "drift mm");
	for (int rr = 0; rr < 2; rr++)
		fprintf(stderr, "%-7s %14.4f %14.4f %15.3f %15.3f %10.2f %11.2f %12.4f %9.3f\n", rr ? "max" : "median",
		        bundle[rr][0], bundle[rr][1], bundle[rr][2], bundle[rr][7], bundle[rr][3], bundle[rr][4],
		        bundle[rr][5], bundle[rr][6]);
	fprintf(stderr, "%s: compression peaks at the base, middle, surface third of the fibres: %d, %d, %d "
	        "(areal), %d, %d, %d (per field)\n", argv0, peak[0][0], peak[0][1], peak[0][2], peak[1][0], peak[1][1],
	        peak[1][2]);
}

int main(int argc, char **argv)
{
	struct mf_opts o;
	struct afs_reader r;
	struct fibre_field F;
	struct grown g;
	struct base_check bc = {0};
	struct fibre_print pr = {0};
	struct uv_index uvix;
	struct timespec m0, m1;
	char err[256], why[256] = "", msg[1024];

	mf_options(argc, argv, &o);
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	if (fibre_field_read(&r, &F, msg, sizeof msg) < 0)
		die("%s", msg);
	if (mesh_check_geometry(&F.m, err, sizeof err) < 0)
		afs_die(&r, "the surface: %s", err);
	fibre_field_gradients(&F);
	F.tree = mesh_tree_new(&F.m);
	F.density = route_surface_density(&F.m);
	if (!(F.density > 0))
		afs_die(&r, "the surface's (u, v) has no area");

	grow(&F, &o, &g);
	refuse_unconnected(&r, &F, &o, &g);
	check_base(&F, &o, &g, &bc, why, sizeof why);
	clock_gettime(CLOCK_MONOTONIC, &m0);
	uv_index_build(&F.m, &uvix);
	if (o.hex)
		build_print(&r, &F, &o, &g, &uvix, &bc, why, &pr);
	clock_gettime(CLOCK_MONOTONIC, &m1);
	if (o.timing)
		fprintf(stderr, "%s: sections and core mesh in %.3f s (crossing checks and thinning %.3f s), the cladding "
		        "boolean %.3f s (%d of %d core ends cut directly, %d of %d cores' middles kept out of the "
		        "corefinement)\n", argv0, m1.tv_sec - m0.tv_sec + 1e-9 * (m1.tv_nsec - m0.tv_nsec) - pr.t_bool,
		        pr.t_cross, pr.t_bool, pr.ends_cut, 2 * pr.tubes, pr.joined, pr.tubes);

	/* the bundle: medians and maxima over the connected fibres; and where along
	 * them each compression peaks: base, middle or surface third of the arc length */
	double bundle[2][FIBRE_BUNDLE_NCOLS];
	int peak[2][3] = {{0, 0, 0}, {0, 0, 0}};
	fibre_bundle(g.fib, g.nf, bundle);
	for (int i = 0; i < g.nf; i++)
		if (g.fib[i].connected && isfinite(g.fib[i].max_comp_at) && isfinite(g.fib[i].max_comp_lin_at)) {
			peak[0][(int)fmin(2, 3 * g.fib[i].max_comp_at)]++;
			peak[1][(int)fmin(2, 3 * g.fib[i].max_comp_lin_at)]++;
		}
	write_outputs(&o, &F, &g, &bc, &pr, (const double (*)[FIBRE_BUNDLE_NCOLS])bundle, (const int (*)[3])peak, argc,
	              argv);
	if (!quiet)
		summary(&o, &g, &pr, (const double (*)[FIBRE_BUNDLE_NCOLS])bundle, (const int (*)[3])peak);
	for (int i = 0; i < g.nf; i++)
		fibre_free(&g.fib[i]);
	free(g.fib), free(g.tuv), free(g.txyz), free(g.ij);
	uv_index_free(&uvix);
	trimesh_free(&pr.cores);
	trimesh_free(&pr.cladding);
	return 0;
}
