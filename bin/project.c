/* project: gamut mapping of BRDFs and svBRDFs onto a printer's inks. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "afs_io.h"
#include "args.h"
#include "gamut.h"
#include "image_io.h"
#include "metric_setup.h"
#include "ofile.h"
#include "svbrdf_map.h"
#include "util.h"

/* the message of a library call that failed */
static char emsg[1024];

enum { O_INKS = 256, O_METRIC, O_ANGULAR, O_METHOD, O_ALPHA, O_K, O_SPATIAL, O_NEIGH, O_QUANT, O_SEED,
       O_EXR, O_TOL, O_MAXMEM, O_START, O_MODEL, O_MODELONLY };

static void same_theta(const struct curves *a, const struct curves *b, const char *an, const char *bn)
{
	const struct afs_axis *x = &a->f.axis[1], *y = &b->f.axis[1];
	if (!afs_axis_same(x, y))
		die("%s: frame 1: theta_h axis (%lld samples) does not match the inks' in %s (%lld samples)", bn,
		    (long long)y->count, an, (long long)x->count);
}

/* Single BRDFs: one row per material: ink weights, distance, in gamut, iterations. */
static void project_curves(const struct gamut *g, const struct curves *inks, const struct curves *in,
                           double tol, struct afs_writer *w, int argc, char **argv)
{
	int K = g->K, ns = g->m->ns, i, q, ncol = K + 3;
	double *row = xmalloc((size_t)in->n * ncol * sizeof *row), I[3 * 512], Y[3 * 512], F;
	struct afs_frame f;
	char **labels = xmalloc((size_t)ncol * sizeof *labels);
	if (ns > 512)
		die("the metric has %d samples; at most 512", ns);
	for (i = 0; i < in->n; i++) {
		double *x = row + (size_t)i * ncol;
		int it;
		metric_render(g->m, in->rho + (size_t)i * in->nh * 3, I);
		gamut_target(g, I, Y);
		gamut_start(g, Y, x);
		it = gamut_project(g, Y, x, NULL, &F);
		x[K] = pow(F, 1 / g->m->p);
		x[K + 1] = x[K] <= tol;
		x[K + 2] = it;
	}
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", in->n);
	afs_add_axis(&f, "col", ncol);
	if (in->f.axis[0].labels)
		afs_axis_labels(&f.axis[0], in->f.axis[0].labels);
	for (q = 0; q < K; q++)
		labels[q] = inks->f.axis[0].labels[q];
	labels[K] = "distance", labels[K + 1] = "in_gamut", labels[K + 2] = "iterations";
	afs_axis_labels(&f.axis[1], labels);
	afs_meta_set(&f, "role", "projection");
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(w, &f);
	eafs_write_f64(w, row, (size_t)in->n * ncol);
	afs_frame_free(&f);
	free(row);
	free(labels);
}

/* --model-only: the cluster model of the input (formats/svbrdf.md, Cluster models) */
static void write_model(const struct gamut *g, const struct svbrdf *sv, const struct svmap_opts *o,
                        const struct curves *inks, const char *output, int argc, char **argv)
{
	struct cluster_model cm;
	struct afs_writer w;
	if (svbrdf_cluster_model(g, sv, o, &cm, emsg, sizeof emsg) < 0)
		die("%s", emsg);
	afs_open_output(&w, output);
	if (cluster_model_write(&w, &cm, inks->f.axis[0].labels, argc, argv) < 0)
		afs_write_die(&w);
	afs_close_output(&w);
	cluster_model_free(&cm);
}

static void read_model(const char *path, struct cluster_model *cm)
{
	struct afs_reader r;
	afs_open_input(&r, path);
	if (cluster_model_read(&r, cm, emsg, sizeof emsg) < 0)
		die("%s", emsg);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"inks", required_argument, 0, O_INKS}, {"metric", required_argument, 0, O_METRIC},
		{"angular", required_argument, 0, O_ANGULAR}, {"method", required_argument, 0, O_METHOD},
		{"alpha", required_argument, 0, O_ALPHA}, {"k", required_argument, 0, O_K},
		{"spatial", required_argument, 0, O_SPATIAL}, {"neighbours", required_argument, 0, O_NEIGH},
		{"quantise", required_argument, 0, O_QUANT}, {"seed", required_argument, 0, O_SEED},
		{"exr", required_argument, 0, O_EXR}, {"gamut-tol", required_argument, 0, O_TOL},
		{"max-memory", required_argument, 0, O_MAXMEM}, {"start", required_argument, 0, O_START},
		{"cluster-model", required_argument, 0, O_MODEL}, {"model-only", no_argument, 0, O_MODELONLY}, {0}};
	const char *output = NULL, *inkpath = NULL, *mname = "thesis", *angular = NULL, *exr = NULL, *model = NULL;
	struct svmap_opts o = {SV_CLIP, 1, 25, 50, 4, 0, 1, 0, NULL};
	double tol = 0.5, max_bytes = 8.0 * (1 << 30);
	int c, got, rc, model_only = 0;
	struct cluster_model cm;
	struct afs_reader ri, r;
	struct afs_writer w;
	struct curves inks;
	struct svbrdf sv = {0};
	struct metric m;
	struct gamut g;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS "k:", longopts, NULL)) != -1) {
		switch (c) {
		case O_INKS: inkpath = optarg; break;
		case O_METRIC: mname = optarg; break;
		case O_ANGULAR: angular = optarg; break;
		case O_METHOD:
			if ((o.method = svmap_method_parse(optarg)) < 0)
				usage_die("--method: clip, convex, gradient or cluster, not '%s'", optarg);
			break;
		case O_ALPHA: o.alpha = parse_double(optarg, "--alpha"); break;
		case 'k': case O_K: o.k = (int)parse_long(optarg, 1, 100000, "-k"); break;
		case O_SPATIAL: o.spatial = parse_double(optarg, "--spatial"); break;
		case O_NEIGH: o.neighbours = (int)parse_long(optarg, 1, 16, "--neighbours"); break;
		case O_QUANT: o.quantise = (int)parse_long(optarg, 1, 1000000, "--quantise"); break;
		case O_START:
			if (strcmp(optarg, "neighbour") && strcmp(optarg, "ink"))
				usage_die("--start: '%s' is not neighbour or ink", optarg);
			o.cold = !strcmp(optarg, "ink");
			break;
		case O_SEED: o.seed = (unsigned long long)parse_long(optarg, 1, 1L << 40, "--seed"); break;
		case O_EXR: exr = optarg; break;
		case O_TOL: tol = parse_double(optarg, "--gamut-tol"); break;
		case O_MAXMEM: max_bytes = parse_gib(optarg, "--max-memory"); break;
		case O_MODEL: model = optarg; break;
		case O_MODELONLY: model_only = 1; break;
		default: args_common(c, &output);
		}
	}
	if (!inkpath)
		usage_die("--inks FILE is needed");
	if (o.alpha < 0)
		usage_die("--alpha must be >= 0");
	if (argc - optind > 1)
		usage_die("one input at most");
	if ((model || model_only) && o.method != SV_CLUSTER)
		usage_die("--cluster-model and --model-only are for --method cluster");
	if (model && model_only)
		usage_die("--model-only makes a model: give --cluster-model only to use one");
	afs_open_input(&ri, inkpath);
	if (curves_read(&ri, &inks, emsg, sizeof emsg) < 0)
		die("%s", emsg);
	if (!inks.f.axis[0].labels)
		afs_die(&ri, "the inks need names (axis labels)");
	if (inks.n > 256)
		afs_die(&ri, "%d inks: at most 256", inks.n);
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	if (curves_read(&r, &sv.basis, emsg, sizeof emsg) < 0)
		die("%s", emsg);
	same_theta(&inks, &sv.basis, inkpath, r.name);
	if ((rc = metric_setup(&m, mname, 4, angular, &inks.f.axis[1], inkpath, emsg, sizeof emsg)) < 0)
		die_status(rc, emsg);
	gamut_init(&g, &m, inks.n, inks.rho);

	/* per pixel beside the weights: the ink weights, the error, and the methods'
	 * labels and warm starts (the EXR holds the ink weights again) */
	if ((got = svbrdf_read_weights_max(&r, &sv, 4.0 * inks.n * (exr ? 2 : 1) + 16, max_bytes, emsg, sizeof emsg)) < 0)
		die("%s", emsg);
	if (!got && (model || model_only))
		die("%s: no weights frame: a cluster model is of an svBRDF", r.name);
	if (model_only) {
		write_model(&g, &sv, &o, &inks, output, argc, argv);
		return EXIT_OK;
	}
	if (model) {
		read_model(model, &cm);
		o.model = &cm;
		/* so that separate stitches tiles of one model only */
		afs_meta_setf(&sv.wf, "tile.model", "%08x", (unsigned)cm.crc);
	}
	if (!got) {
		afs_open_output(&w, output);
		project_curves(&g, &inks, &sv.basis, tol, &w, argc, argv);
		afs_close_output(&w);
		return EXIT_OK;
	}
	{
		size_t n = (size_t)sv.rows * sv.cols;
		float *X = xmalloc(n * inks.n * sizeof *X), *err = xmalloc(n * sizeof *err);
		const char *names[] = {"ink-weights", "clip", "convex", "gradient", "cluster"};
		long its = svmap_run(&g, &sv, &o, X, err, emsg, sizeof emsg);
		if (its < 0)
			die("%s", emsg);
		afs_open_output(&w, output);
		/* a tile stays a tile: its place in the image goes with the print */
		if (svbrdf_write_head(&w, &inks, sv.rows, sv.cols, argc, argv, names[o.method + 1], &sv.wf) < 0 ||
		    afs_write_raw(&w, X, n * inks.n) < 0 || svbrdf_write_error(&w, sv.rows, sv.cols, err, its, argc, argv) < 0)
			afs_write_die(&w);
		if (exr) {
			char e2[256];
			if (exr_write_channels(ofile_path(exr), sv.cols, sv.rows, inks.n,
			                       (const char *const *)inks.f.axis[0].labels, X, e2, sizeof e2) < 0)
				die("%s: cannot create: %s", exr, e2);
		}
		afs_close_output(&w);
	}
	return EXIT_OK;
}
