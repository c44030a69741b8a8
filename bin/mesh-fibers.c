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

int main(int argc, char **argv)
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
	const char *output = NULL, *statsfile = NULL, *picture = NULL, *cores = NULL, *clad = NULL, *tmf = NULL, *slices = NULL, *gcvf = NULL;
	char *material[2] = {"VeroClear", "Agilus30Clr"};
	double dpi[2] = {600, 300}, layer = 0.027;
	int hex = 1, thin = 1, allow_narrow = 0, corefine = 0;
	long maxtri = 0;
	/* the PolyJet preset: the thesis's 0.15 mm cladding gap at a 0.042 mm resolution */
	double gap = 0.15, res = 0.042, tol = 3, maxseg = 2, min_conn = 95, nozzle_mm = 0;
	int gap_given = 0, res_given = 0, fdm = 0;
	int c, count = 1000, timing = 0;
	double stepf = 0.25;
	struct afs_reader r;
	struct fibre_field F;
	char err[256];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		if (c == O_FIBRES)
			count = (int)parse_long(optarg, 1, 10000000, "--fibres");
		else if (c == O_STEP) {
			stepf = parse_double(optarg, "--step");
			if (!(stepf > 0 && stepf <= 1))
				usage_die("--step is a fraction of a voxel in (0, 1]");
		} else if (c == O_STATS)
			statsfile = optarg;
		else if (c == O_TIMING)
			timing = 1;
		else if (c == O_PICTURE)
			picture = optarg;
		else if (c == O_LATTICE) {
			if (strcmp(optarg, "hex") && strcmp(optarg, "square"))
				usage_die("--lattice is hex or square");
			hex = !strcmp(optarg, "hex");
		} else if (c == O_GAP)
			gap = parse_double(optarg, "--gap"), gap_given = 1;
		else if (c == O_PRINTER) {
			if (strcmp(optarg, "polyjet") && strcmp(optarg, "fdm"))
				usage_die("--printer is polyjet or fdm, not '%s'", optarg);
			fdm = !strcmp(optarg, "fdm");
		} else if (c == O_NOZZLE) {
			nozzle_mm = parse_double(optarg, "--nozzle");
			if (!(nozzle_mm >= 0.1 && nozzle_mm <= 2))
				usage_die("--nozzle is a nozzle's diameter in mm, 0.1 to 2");
		} else if (c == O_RES) {
			res_given = 1;
			res = parse_double(optarg, "--resolution");
			if (!(res > 0))
				usage_die("--resolution must be positive");
		} else if (c == O_CORES)
			cores = optarg;
		else if (c == O_CLAD)
			clad = optarg;
		else if (c == O_3MF)
			tmf = optarg;
		else if (c == O_SLICES)
			slices = optarg;
		else if (c == O_NOTHIN)
			thin = 0;
		else if (c == O_ALLOWNARROW)
			allow_narrow = 1;
		else if (c == O_COREFINE)
			corefine = 1;
		else if (c == O_MINCONN) {
			min_conn = parse_double(optarg, "--min-connected");
			if (!(min_conn >= 0 && min_conn <= 100))
				usage_die("--min-connected is a percentage, 0 to 100");
		}
		else if (c == O_GCVF)
			gcvf = optarg;
		else if (c == O_MATERIALS) {
			char *comma = strchr(optarg, ',');
			if (!comma || comma == optarg || !comma[1] || strchr(comma + 1, ',') || strpbrk(optarg, "<>&\"'"))
				usage_die("--materials is CORE,CLADDING: two names, without XML's special characters");
			material[0] = xstrdup(optarg), material[1] = strchr(material[0], ',') + 1;
			material[1][-1] = 0;
		}
		else if (c == O_DPI) {
			if (parse_doubles(optarg, dpi, 2, "--dpi") != 2 || !(dpi[0] > 0 && dpi[1] > 0))
				usage_die("--dpi is X,Y (positive)");
		} else if (c == O_LAYER) {
			layer = parse_double(optarg, "--layer");
			if (!(layer > 0))
				usage_die("--layer must be positive");
		}
		else if (c == O_MAXTRI)
			maxtri = parse_long(optarg, 12, 2000000000, "--max-triangles");
		else if (c == O_TOL) {
			tol = parse_double(optarg, "--tolerance");
			if (!(tol > 0 && tol < 90))
				usage_die("--tolerance is in degrees, between 0 and 90");
		} else if (c == O_SEG) {
			maxseg = parse_double(optarg, "--max-segment");
			if (!(maxseg > 0))
				usage_die("--max-segment must be positive");
		}
		else
			args_common(c, &output);
	}
	afs_check_output(output);
	if (argc - optind > 1)
		usage_die("one input at most");
	if (nozzle_mm && !fdm)
		usage_die("--nozzle goes with --printer fdm");
	/* FDM: a wall is one extrusion wide, so the cladding gap and the narrowest
	 * core are the nozzle's width (0.15 mm gaps were laid down as 115 to 146% of
	 * the cladding's volume by PrusaSlicer, a 0.4 mm nozzle's within 10%) */
	if (fdm) {
		if (!nozzle_mm)
			nozzle_mm = 0.4;
		if (!gap_given)
			gap = nozzle_mm;
		if (!res_given)
			res = nozzle_mm;
		if (gcvf)
			usage_die("--gcvf is a PolyJet job: not with --printer fdm");
	}
	if (gcvf) {
		struct stat st;
		/* the modes of the public .gcvf builders: 600 x 300 dpi, 27 or 14 um layers */
		if (dpi[0] != 600 || dpi[1] != 300)
			usage_die("--gcvf: --dpi %g,%g is no voxel-print resolution (GrabCAD's is 600,300)", dpi[0], dpi[1]);
		if (fabs(layer - 0.027) > 1e-9 && fabs(layer - 0.014) > 1e-9)
			usage_die("--gcvf: --layer %g mm is no voxel-print layer (0.027 or 0.014)", layer);
		for (int k = 0; k < 2; k++)
			if (!strncasecmp(material[k], "SUP", 3))
				usage_die("--gcvf: %s is a support material, which a MODEL_ONLY voxel print does not place; "
				          "name model materials (default VeroClear,Agilus30Clr)", material[k]);
		if (stat(gcvf, &st) == 0 && S_ISDIR(st.st_mode))
			die("%s: exists and is a directory; --gcvf writes one file (a zip)", gcvf);
	}
	if ((cores || clad || tmf || slices || gcvf) && !hex)
		usage_die("core meshes need hexagonal sections: --lattice hex");
	/* the printer cannot print a cladding wall thinner than its resolution */
	if (!(gap >= res))
		die("%s: --gap %g mm is below the printer's resolution of %g mm: the cladding would not print",
		    optind < argc ? argv[optind] : "<stdin>", gap, res);
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	fibre_field_read(&r, &F);
	if (mesh_check_geometry(&F.m, err, sizeof err) < 0)
		afs_die(&r, "the surface: %s", err);
	fibre_field_gradients(&F);
	F.tree = mesh_tree_new(&F.m);
	F.density = route_surface_density(&F.m);
	if (!(F.density > 0))
		afs_die(&r, "the surface's (u, v) has no area");

	struct timespec t0, t1;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	double *tuv, *txyz, zmax = -INFINITY;
	double lat[4];
	struct fibre_growth gr = {stepf * F.g.h, 0, {0, 0}};
	int *ij, nf = fibre_targets(&F.m, count, hex, &tuv, &txyz, &ij, lat);
	for (int i = 0; i < F.m.nv; i++)
		gr.prefer[0] += F.m.xyz[3 * i] / F.m.nv, gr.prefer[1] += F.m.xyz[3 * i + 1] / F.m.nv,
		zmax = fmax(zmax, F.m.xyz[3 * i + 2]);
	struct fibre *fib = xcalloc(nf > 0 ? nf : 1, sizeof *fib);
	/* a fibre longer than this many times the base-to-top height loops */
	gr.max_len = 4 * ((zmax - F.zb) + (F.g.nx + F.g.ny) * F.g.h);
	int done = 0;
	#pragma omp parallel for schedule(dynamic, 16)
	for (int i = 0; i < nf; i++) {
		struct fibre *f = &fib[i];
		f->uv[0] = tuv[2 * i], f->uv[1] = tuv[2 * i + 1];
		memcpy(f->target, txyz + 3 * i, sizeof f->target);
		fibre_grow_at(&F, &gr, f);
		#pragma omp atomic
		done++;
		if ((i & 63) == 0)
			#pragma omp critical
			progress("growing fibres", done, nf);
	}
	progress_end();
	clock_gettime(CLOCK_MONOTONIC, &t1);
	int conn = 0, wrong = 0, unstarted = 0;
	for (int i = 0; i < nf; i++)
		conn += fib[i].connected, wrong += fib[i].wrong_side, unstarted += !fib[i].started;
	if (timing)
		fprintf(stderr, "%s: %d fibres grown in %.3f s\n", argv0, nf,
		        t1.tv_sec - t0.tv_sec + 1e-9 * (t1.tv_nsec - t0.tv_nsec));
	if (conn == 0)
		afs_die(&r, "no fibre reaches the surface (of %d grown): the fields do not connect the base to it", nf);
	/* a print with whole regions dark is not what was asked for */
	if ((cores || clad || tmf || slices || gcvf) && 100.0 * conn < min_conn * nf)
		afs_die(&r, "%d of %d fibres reach the surface (%.1f%%, under --min-connected %g%%): %d never leave the base "
		        "and %d are lost on the way; %s may connect more",
		        conn, nf, 100.0 * conn / nf, min_conn, unstarted, nf - conn - unstarted,
		        F.base_layout ? "a finer grid (route --voxels)"
		                      : "route --base-layout (a base spread under the display) or a finer grid (route --voxels)");

	/* the base: folds and fibres too close to print, found before meshing; said
	 * after it, or in the refusal's one line when meshing fails on them */
	struct base_check bc = {0};
	char why[256] = "";
	if (hex) {
		fibre_base_check(&F, fib, nf, ij, gap + res, &bc);
		if (bc.fold_cells)
			snprintf(why, sizeof why, " (the base folds over itself over %.3g mm2 around (%.2f, %.2f) mm)",
			         bc.folded_mm2, bc.fold_at[0], bc.fold_at[1]);
		else if (bc.crammed)
			snprintf(why, sizeof why, " (%d of the fibres start nearer a neighbour than %.3g mm, the closest "
			         "pair %.3g mm apart at (%.2f, %.2f) mm)", bc.crammed, gap + res, bc.min_spacing, bc.min_at[0],
			         bc.min_at[1]);
	}

	/* hexagonal sections, their width distribution, and the core meshes */
	struct timespec m0, m1;
	clock_gettime(CLOCK_MONOTONIC, &m0);
	struct fibre_print pr = {0};
	struct uv_index uvix;
	uv_index_build(&F.m, &uvix);
	/* slices print the fibres the meshes would: moved off the walls, or left out */
	int meshes = cores || clad || tmf || slices || gcvf;
	struct fibre_print_opts po = {gap, res, tol, maxseg, maxtri, thin, meshes, clad || tmf, &gr, &uvix, lat[2], allow_narrow, corefine};
	if (hex) {
		int built = fibre_print_build(&F, fib, nf, ij, &po, &pr, err, sizeof err);
		/* refused: the one line says why; what was left out on the way is moot */
		if (built < 0)
			afs_die(&r, "%s%s", err, why);
		/* a fibre left out of the print leaves its pixel as dark as a lost one */
		if (meshes && 100.0 * pr.printed < min_conn * nf) {
			/* the advice for the largest loss, and only what helps it: fewer fibres
			 * do not keep rim fibres off the walls (a dome at 1,000 fibres printed
			 * 73.6% against 74.6% at 1,500); the base layout does */
			int walls = pr.walls.left_out;
			const char *advice = walls >= pr.thinned_out && walls >= pr.crossed_out && walls >= pr.crammed_out
			                         ? (F.base_layout ? "the walls take the most: a lower --min-connected prints what fits"
			                                          : "the walls take the most: route --base-layout spreads the base "
			                                            "under the display and keeps rim fibres off them")
			                         : "fewer --fibres or a smaller --gap leaves each fibre more room";
			afs_die(&r, "%d of %d fibres would print (%.1f%%, under --min-connected %g%%): of the %d that reach "
			        "the surface, %d are left out at the display's walls, %d where neighbours crammed them, "
			        "%d where thinning left them too narrow and %d where cores still crossed; %s%s",
			        pr.printed, nf, 100.0 * pr.printed / nf, min_conn, conn, walls, pr.crammed_out, pr.thinned_out,
			        pr.crossed_out, advice, why);
		}
		if (bc.fold_cells)
			warn("%s: the base folds over itself over %.3g mm2 around (%.2f, %.2f) mm: the base layout is not "
			     "one-to-one there and fibres from both sheets cross (a larger --ws in route keeps it flatter)",
			     r.name, bc.folded_mm2, bc.fold_at[0], bc.fold_at[1]);
		if (bc.crammed)
			warn("%s: %d %s nearer a neighbour than the gap plus the printer's resolution (%.3g mm); "
			     "the closest pair %.3g mm apart at (%.2f, %.2f) mm: fewer --fibres or a smaller --gap", r.name,
			     bc.crammed, bc.crammed == 1 ? "fibre starts" : "fibres start", gap + res, bc.min_spacing, bc.min_at[0], bc.min_at[1]);
		if (pr.walls.left_out)
			warn("%s: %d %s left out of the print: %s too near the display's side for a core of the "
			     "printer's resolution, moved in as far as half a fibre spacing or as their neighbours' cores allow (the first at (%.2f, %.2f, %.2f) mm); %s "
			     "stay dark", r.name, pr.walls.left_out, pr.walls.left_out == 1 ? "rim fibre is" : "rim fibres are",
			     pr.walls.left_out == 1 ? "it ends" : "they end", pr.walls.left_at[0], pr.walls.left_at[1],
			     pr.walls.left_at[2], pr.walls.left_out == 1 ? "its pixels" : "their pixels");
		if (pr.crammed_out)
			warn("%s: %d %s left out of the print where %s neighbours left a section narrower than the "
			     "printer's resolution (the first at (%.2f, %.2f, %.2f) mm); %s stay dark", r.name, pr.crammed_out,
			     pr.crammed_out == 1 ? "fibre is" : "fibres are", pr.crammed_out == 1 ? "its" : "their",
			     pr.crammed_out_at[0], pr.crammed_out_at[1], pr.crammed_out_at[2],
			     pr.crammed_out == 1 ? "its pixels" : "their pixels");
		if (pr.thinned_out)
			warn("%s: %d %s left out of the print where %s crossed and thinning left %s narrower "
			     "than the printer's resolution (the first at (%.2f, %.2f, %.2f) mm); %s stay dark", r.name,
			     pr.thinned_out, pr.thinned_out == 1 ? "fibre is" : "fibres are",
			     pr.thinned_out == 1 ? "its core" : "their cores", pr.thinned_out == 1 ? "it" : "them",
			     pr.thinned_out_at[0], pr.thinned_out_at[1], pr.thinned_out_at[2],
			     pr.thinned_out == 1 ? "its pixels" : "their pixels");
		if (pr.crossed_out)
			warn("%s: %d %s left out of the print where %s still crossed after thinning (the first at "
			     "(%.2f, %.2f, %.2f) mm); %s dark", r.name, pr.crossed_out,
			     pr.crossed_out == 1 ? "fibre is" : "fibres are", pr.crossed_out == 1 ? "its core" : "their cores",
			     pr.crossed_out_at[0], pr.crossed_out_at[1], pr.crossed_out_at[2],
			     pr.crossed_out == 1 ? "its pixel stays" : "their pixels stay");
		/* the meta's spacing is the print's: rim fibres moved or left out */
		fibre_base_spacing(fib, nf, ij, gap + res, &bc);
		if (pr.below_resolution && meshes)
			warn("%s: %ld %s narrower than the printer's resolution of %g mm (the thinnest %.3g mm, at "
			     "(%.2f, %.2f, %.2f) mm): %s", r.name, pr.below_resolution,
			     pr.below_resolution == 1 ? "section is" : "sections are", res, pr.core_q[0], pr.narrow_at[0],
			     pr.narrow_at[1], pr.narrow_at[2],
			     pr.below_resolution == 1 ? "it will not print as a core" : "they will not print as cores");
	}
	int collapsed = pr.collapsed;
	double *core_q = pr.core_q, t_bool = pr.t_bool, t_cross = pr.t_cross;
	long shrunk = pr.thinned, clipped = pr.inside_walls, thin_cores = pr.below_resolution, kept = pr.kept;
	struct trimesh cm = pr.cores, clm = pr.cladding;

	clock_gettime(CLOCK_MONOTONIC, &m1);
	if (timing)
		fprintf(stderr, "%s: sections and core mesh in %.3f s (crossing checks and thinning %.3f s), the cladding "
		        "boolean %.3f s (%d of %d core ends cut directly, %d of %d cores' middles kept out of the "
		        "corefinement)\n", argv0, m1.tv_sec - m0.tv_sec + 1e-9 * (m1.tv_nsec - m0.tv_nsec) - t_bool, t_cross,
		        t_bool, pr.ends_cut, 2 * pr.tubes, pr.joined, pr.tubes);

	/* the bundle: medians and maxima over the connected fibres */
	double bundle[2][FIBRE_BUNDLE_NCOLS];
	fibre_bundle(fib, nf, bundle);
	static const char *pcols[] = {"line", "x", "y", "z", "curvature", "compression", NULL};
	struct afs_frame f;
	struct afs_writer w;
	afs_frame_init(&f, "polylines", AFS_F64);
	size_t npts = 0;        /* after any fibre moved off the walls grew again */
	for (int i = 0; i < nf; i++)
		npts += fib[i].n;
	afs_add_axis(&f, "point", (int64_t)npts);
	afs_axis_labels(afs_add_axis(&f, "channel", 6), (char **)pcols);
	afs_meta_setf(&f, "fibres", "%d", nf);
	afs_meta_setf(&f, "connected", "%d", conn);
	afs_meta_setf(&f, "wrong_side", "%d", wrong);
	afs_meta_setf(&f, "unstarted", "%d", unstarted);
	if (hex) {
		afs_meta_setf(&f, "base.folded_mm2", "%.6g", bc.folded_mm2);
		afs_meta_setf(&f, "base.crammed", "%d", bc.crammed);
		afs_meta_setf(&f, "base.min_spacing", "%.6g", isfinite(bc.min_spacing) ? bc.min_spacing : -1);
	}
	/* where along the connected fibres each compression peaks: base, middle or
	 * surface third of the arc length */
	int peak[2][3] = {{0, 0, 0}, {0, 0, 0}};
	for (int i = 0; i < nf; i++)
		if (fib[i].connected && isfinite(fib[i].max_comp_at) && isfinite(fib[i].max_comp_lin_at)) {
			peak[0][(int)fmin(2, 3 * fib[i].max_comp_at)]++;
			peak[1][(int)fmin(2, 3 * fib[i].max_comp_lin_at)]++;
		}
	afs_meta_setf(&f, "compression.peaks_base_middle_surface", "%d,%d,%d", peak[0][0], peak[0][1], peak[0][2]);
	afs_meta_setf(&f, "compression_linear.peaks_base_middle_surface", "%d,%d,%d", peak[1][0], peak[1][1], peak[1][2]);
	if (hex) {
		afs_meta_setf(&f, "core.min_median_max", "%.6g,%.6g,%.6g", core_q[0], core_q[1], core_q[2]);
		afs_meta_setf(&f, "gap", "%.17g", gap);
		afs_meta_setf(&f, "sections.collapsed", "%d", collapsed);
		afs_meta_setf(&f, "sections.thinned", "%ld", shrunk);
		if (kept)
			afs_meta_setf(&f, "sections.kept", "%ld", kept);
		if (cm.nf)
			afs_meta_setf(&f, "cores.triangles", "%d", cm.nf);
		if (clm.nf) {
			afs_meta_setf(&f, "cladding.triangles", "%d", clm.nf);
			afs_meta_setf(&f, "cladding.slivers_dropped", "%ld", pr.slivers);
			afs_meta_setf(&f, "cladding.ends_cut", "%d", pr.ends_cut);
			afs_meta_setf(&f, "cladding.volume_mm3", "%.17g", trimesh_volume(&clm));
		}
		afs_meta_setf(&f, "sections.inside_walls", "%ld", clipped);
		afs_meta_setf(&f, "fibres.moved_off_walls", "%d", pr.walls.moved);
		afs_meta_setf(&f, "fibres.moved_max_mm", "%.6g", pr.walls.moved_max);
		afs_meta_setf(&f, "fibres.left_out", "%d", pr.walls.left_out);
		afs_meta_setf(&f, "fibres.left_out_thinned", "%d", pr.thinned_out);
		afs_meta_setf(&f, "fibres.left_out_crossing", "%d", pr.crossed_out);
		afs_meta_setf(&f, "fibres.left_out_crammed", "%d", pr.crammed_out);
		afs_meta_setf(&f, "sections.below_resolution", "%ld", thin_cores);
	}
	afs_meta_setf(&f, "step", "%.17g", stepf * F.g.h);
	afs_meta_provenance(&f, argc, argv);
	FILE *sfp = statsfile ? ofile_open(statsfile) : NULL;
	afs_open_output(&w, output);
	eafs_write_header(&w, &f);
	for (int i = 0; i < nf; i++)
		for (int k = 0; k < fib[i].n; k++) {
			double row[6] = {i, fib[i].p[3 * k], fib[i].p[3 * k + 1], fib[i].p[3 * k + 2], fib[i].curv[k], fib[i].comp[k]};
			eafs_write_f64(&w, row, 6);
		}
	afs_frame_free(&f);
	fibre_tables_write(&w, fib, nf, (const double (*)[FIBRE_BUNDLE_NCOLS])bundle, argc, argv);
	if (sfp)
		fibre_bundle_tsv(sfp, (const double (*)[FIBRE_BUNDLE_NCOLS])bundle);

	if (cores)
		stl_write(cores, &cm, "appfab mesh-fibers: fibre cores, mm");
	if (clad)
		stl_write(clad, &clm, "appfab mesh-fibers: cladding, mm");
	if (tmf) {
		struct threemf_object o[2] = {{"fibre cores", "VeroClear (core)", &cm, {225, 235, 255}, 1},
		                              {"cladding", "Support (cladding)", &clm, {110, 110, 110}, 2}};
		if (threemf_write(tmf, o, 2, err, sizeof err) < 0)
			die("%s: %s", tmf, err);
	}
	/* every output stays a temporary until all are whole (ofile.h) */
	afs_close_output(&w);
	if (sfp)
		ofile_close(sfp);
	if (picture && fibre_picture(picture, fib, nf, &F, err, sizeof err) < 0)
		die("%s: %s", picture, err);
	if (slices) {
		struct slice_opts so = {gap, dpi[0], dpi[1], layer, ofile_dir(slices, "manifest.tsv"), NULL, NULL,
		                        {material[0], material[1]}};
		if (fibre_slices(&F, fib, nf, ij, lat, &so, NULL, err, sizeof err) < 0)
			die("%s: %s", slices, err);
	}
	if (gcvf) {
		FILE *gf = ofile_open(gcvf);
		struct slice_opts so = {gap, dpi[0], dpi[1], layer, NULL, gf, gcvf, {material[0], material[1]}};
		if (fibre_slices(&F, fib, nf, ij, lat, &so, NULL, err, sizeof err) < 0)
			die("%s: %s", gcvf, err);
		ofile_close(gf);
	}
	if (!quiet) {
		fprintf(stderr, "%s: %d of %d fibres reach the surface (%d do not: %d never start, %d from its front)\n",
		        argv0, conn, nf, nf - conn, unstarted, wrong);
		if (hex)
			fprintf(stderr, "%s: core width (across flats) %.3f / %.3f / %.3f mm (min / median / max), gap %.3f mm, "
			        "%d collapsed sections%s\n", argv0, core_q[0], core_q[1], core_q[2], gap, collapsed,
			        cores ? "" : "");
		if (meshes)
			fprintf(stderr, "%s: core mesh %d triangles, %d vertices; %d rim fibres moved off the walls (at most "
			        "%.3f mm) to keep their cores printable\n", argv0, cm.nf, cm.nv, pr.walls.moved, pr.walls.moved_max);
		if (clad || tmf)
			fprintf(stderr, "%s: cladding %d triangles (the boolean took %.2f s)\n", argv0, clm.nf, t_bool);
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
	for (int i = 0; i < nf; i++)
		fibre_free(&fib[i]);
	free(fib), free(tuv), free(txyz), free(ij);
	uv_index_free(&uvix);
	trimesh_free(&cm);
	trimesh_free(&clm);
	return 0;
}
