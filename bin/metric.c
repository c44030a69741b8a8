/* metric: distances between rho curves, and correlations between distance matrices. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "latlong.h"
#include "metric.h"
#include "metric_setup.h"
#include "sphere.h"
#include "svbrdf.h"
#include "correlation.h"
#include "util.h"
#include "vec3.h"

/* the message of a library call that failed */
static char emsg[1024];

enum { O_METRIC = 256, O_ANGULAR, O_MAP, O_VIEW, O_SIZE, O_P, O_CORRELATE, O_PIXELS };

struct set {
	struct afs_frame f;
	double *rho;
	int n;
};

static void read_set(const char *path, struct set *s)
{
	struct afs_reader r;
	size_t n;
	afs_open_input(&r, path);
	eafs_next(&r, &s->f, NULL);
	if (strcmp(s->f.kind, "rho") && strcmp(s->f.kind, "inks"))
		afs_die(&r, "kind %s, expected rho or inks", s->f.kind);
	s->rho = eafs_read_all_f64(&r, &s->f, &n);
	s->n = (int)s->f.axis[0].count;
}

static void correlate(const char *p1, const char *p2)
{
	struct afs_reader r1, r2;
	struct afs_frame f1, f2;
	double *a, *b, *x, *y;
	size_t n1, n2, k = 0, i, j, rows;
	afs_open_input(&r1, p1);
	afs_open_input(&r2, p2);
	eafs_next(&r1, &f1, "distance");
	eafs_next(&r2, &f2, "distance");
	a = eafs_read_all_f64(&r1, &f1, &n1);
	b = eafs_read_all_f64(&r2, &f2, &n2);
	if (f1.axis[0].count != f2.axis[0].count || f1.axis[1].count != f2.axis[1].count)
		die("%s: frame 1: shape differs from %s", p2, p1);
	rows = (size_t)f1.axis[0].count;
	x = xmalloc(n1 * sizeof *x), y = xmalloc(n1 * sizeof *y);
	/* a square matrix of one set: each pair once, without the zero diagonal */
	if (f1.axis[0].count == f1.axis[1].count) {
		for (i = 0; i < rows; i++)
			for (j = i + 1; j < rows; j++)
				x[k] = a[i * rows + j], y[k++] = b[i * rows + j];
	} else {
		for (i = 0; i < n1; i++)
			x[k] = a[i], y[k++] = b[i];
	}
	if (k < 3)
		die("%s: too few pairs to correlate", p1);
	printf("pearson\t%.6f\nspearman\t%.6f\npairs\t%zu\n", pearson(x, y, k), spearman(x, y, k), k);
	fshut(stdout, "<stdout>");
}

/* One pixel's curve: its weights times its basis. */
static void pixel_curve(const struct svbrdf *s, size_t p, double *rho)
{
	size_t e, n = (size_t)s->basis.nh * 3;
	memset(rho, 0, n * sizeof *rho);
	for (int j = 0; j < s->M; j++) {
		float wj = s->w[p * s->M + j];
		if (wj != 0)
			for (e = 0; e < n; e++)
				rho[e] += wj * s->basis.rho[(size_t)j * n + e];
	}
}

/* The distance between the pixels of two svBRDFs of one size (a print against
 * another, or against its target): an error image, and its mean and max. */
static void pixels(const struct metric *m, struct svbrdf *a, struct svbrdf *b, const char *pa, const char *pb,
                   const char *output, int argc, char **argv)
{
	size_t n = (size_t)a->rows * a->cols, p;
	float *e = xmalloc(n * sizeof *e);
	double sum = 0, mx = 0;
	struct afs_frame f;
	struct afs_writer w;
	if (a->rows != b->rows || a->cols != b->cols)
		die("%s: %d x %d pixels, but %s has %d x %d", pb, b->cols, b->rows, pa, a->cols, a->rows);
	#pragma omp parallel for schedule(dynamic, 64) reduction(+:sum) reduction(max:mx)
	for (p = 0; p < n; p++) {
		double *ra = xmalloc((size_t)m->nh * 3 * sizeof *ra), *rb = xmalloc((size_t)m->nh * 3 * sizeof *rb);
		double *fa = xmalloc((size_t)m->ns * 3 * sizeof *fa), *fb = xmalloc((size_t)m->ns * 3 * sizeof *fb);
		pixel_curve(a, p, ra);
		pixel_curve(b, p, rb);
		metric_feature(m, ra, fa);
		metric_feature(m, rb, fb);
		e[p] = (float)metric_distance(m, fa, fb);
		sum += e[p];
		mx = fmax(mx, e[p]);
		free(ra), free(rb), free(fa), free(fb);
	}
	afs_frame_init(&f, "image", AFS_F32);
	afs_add_axis(&f, "row", a->rows);
	afs_add_axis(&f, "col", a->cols);
	afs_axis_labels(afs_add_axis(&f, "channel", 1), (char *[]){"delta_e"});
	afs_meta_set(&f, "role", "error");
	afs_meta_provenance(&f, argc, argv);
	afs_open_output(&w, output);
	eafs_write_header(&w, &f);
	eafs_write_raw(&w, e, n);
	afs_close_output(&w);
	if (!quiet)
		fprintf(stderr, "metric: %zu pixels: mean %.4f, max %.4f Delta E\n", n, sum / n, mx);
	free(e);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"metric", required_argument, 0, O_METRIC}, {"angular", required_argument, 0, O_ANGULAR},
		{"map", required_argument, 0, O_MAP}, {"view", required_argument, 0, O_VIEW},
		{"size", required_argument, 0, O_SIZE}, {"p", required_argument, 0, O_P},
		{"correlate", no_argument, 0, O_CORRELATE}, {"pixels", no_argument, 0, O_PIXELS}, {0}};
	const char *output = NULL, *mname = "thesis", *angular = NULL, *map = NULL;
	double view[3] = {1, 0, 0}, p = 4, *fa, *fb, *D;
	int c, rc, kind, size = 48, corr = 0, i, j, point, px = 0;
	struct set sa = {0}, sb = {0}, *b = &sa;
	struct metric m;
	struct afs_frame out;
	struct afs_writer w;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS "p:", longopts, NULL)) != -1) {
		switch (c) {
		case O_METRIC: mname = optarg; break;
		case O_ANGULAR: angular = optarg; break;
		case O_MAP: map = optarg; break;
		case O_VIEW:
			if (parse_doubles(optarg, view, 3, "--view") != 3)
				usage_die("--view needs x,y,z");
			break;
		case O_SIZE: size = (int)parse_long(optarg, 4, 1024, "--size"); break;
		case 'p': case O_P: p = parse_double(optarg, "-p"); break;
		case O_CORRELATE: corr = 1; break;
		case O_PIXELS: px = 1; break;
		default: args_common(c, &output);
		}
	}
	if (corr) {
		if (argc - optind != 2)
			usage_die("--correlate needs two distance matrices");
		correlate(argv[optind], argv[optind + 1]);
		return EXIT_OK;
	}
	if (argc - optind < 1 || argc - optind > 2)
		usage_die("give one set of curves (pairwise) or two (one against the other)");
	if (!(p >= 1 && p <= 64))
		usage_die("-p must be in [1, 64]");
	point = !strcmp(mname, "point");
	kind = point ? METRIC_THESIS : metric_kind_parse(mname);
	if (kind < 0)
		usage_die("--metric: '%s' is not thesis, point, rgb, l2 or cosine", mname);
	if ((angular || map) && (kind == METRIC_L2TH || kind == METRIC_COSINE))
		usage_die("--metric %s compares curves directly: no environment", mname);
	if (angular && map)
		usage_die("--angular and --map exclude each other");
	if (px) {
		struct afs_reader ra, rb;
		struct svbrdf a = {0}, bb = {0};
		int got;
		if (argc - optind != 2 || map || kind >= METRIC_L2TH)
			usage_die("--pixels needs two svBRDFs and a rendered metric (thesis, point or rgb), no --map");
		afs_open_input(&ra, argv[optind]);
		if (curves_read(&ra, &a.basis, emsg, sizeof emsg) < 0 || (got = svbrdf_read_weights(&ra, &a, emsg, sizeof emsg)) < 0)
			die("%s", emsg);
		if (!got)
			die("%s: frame 2: missing (expected the weights of an svBRDF)", ra.name);
		afs_open_input(&rb, argv[optind + 1]);
		if (curves_read(&rb, &bb.basis, emsg, sizeof emsg) < 0 || (got = svbrdf_read_weights(&rb, &bb, emsg, sizeof emsg)) < 0)
			die("%s", emsg);
		if (!got)
			die("%s: frame 2: missing (expected the weights of an svBRDF)", rb.name);
		if (!afs_axis_same(&a.basis.f.axis[1], &bb.basis.f.axis[1]))
			die("%s: frame 1: theta_h axis does not match %s's", rb.name, ra.name);
		if ((rc = metric_setup(&m, mname, p, angular, &a.basis.f.axis[1], argv[optind], emsg, sizeof emsg)) < 0)
			die_status(rc, emsg);
		pixels(&m, &a, &bb, argv[optind], argv[optind + 1], output, argc, argv);
		return EXIT_OK;
	}
	read_set(argv[optind], &sa);
	if (argc - optind == 2) {
		read_set(argv[optind + 1], &sb);
		if (!afs_axis_same(&sa.f.axis[1], &sb.f.axis[1]))
			die("%s: frame 1: theta_h axis does not match %s's", argv[optind + 1], argv[optind]);
		b = &sb;
	}

	if (map) {
		int npix;
		char err[512];
		if (!(vec3_norm(view) > 0))
			usage_die("--view must not be zero");
		double *R = sphere_matrix_map(map, view, size, &sa.f.axis[1], &npix, err, sizeof err);
		if (!R)
			die("%s", err);
		metric_init_matrix(&m, kind, p, npix, &sa.f.axis[1], R);
	} else {
		if ((rc = metric_setup(&m, mname, p, angular, &sa.f.axis[1], argv[optind], emsg, sizeof emsg)) < 0)
			die_status(rc, emsg);
	}

	fa = xmalloc((size_t)sa.n * m.ns * 3 * sizeof *fa);
	fb = b == &sa ? fa : xmalloc((size_t)b->n * m.ns * 3 * sizeof *fb);
	for (i = 0; i < sa.n; i++)
		metric_feature(&m, sa.rho + (size_t)i * m.nh * 3, fa + (size_t)i * m.ns * 3);
	if (fb != fa)
		for (i = 0; i < b->n; i++)
			metric_feature(&m, b->rho + (size_t)i * m.nh * 3, fb + (size_t)i * m.ns * 3);
	D = xmalloc((size_t)sa.n * b->n * sizeof *D);
	#pragma omp parallel for private(j) schedule(dynamic)
	for (i = 0; i < sa.n; i++)
		for (j = 0; j < b->n; j++)
			D[(size_t)i * b->n + j] = fa == fb && j < i ? -1
				: metric_distance(&m, fa + (size_t)i * m.ns * 3, fb + (size_t)j * m.ns * 3);
	if (fa == fb)   /* symmetric by construction: compute each pair once */
		for (i = 0; i < sa.n; i++)
			for (j = 0; j < i; j++)
				D[(size_t)i * b->n + j] = D[(size_t)j * b->n + i];

	afs_frame_init(&out, "distance", AFS_F64);
	afs_add_axis(&out, "row", sa.n);
	afs_add_axis(&out, "col", b->n);
	if (sa.f.axis[0].labels)
		afs_axis_labels(&out.axis[0], sa.f.axis[0].labels);
	if (b->f.axis[0].labels)
		afs_axis_labels(&out.axis[1], b->f.axis[0].labels);
	afs_meta_set(&out, "metric", point ? "point" : metric_kind_name(kind));
	afs_meta_set(&out, "env", map ? map : angular ? angular : kind >= METRIC_L2TH ? "none" : point ? "point" : "1/f");
	afs_meta_provenance(&out, argc, argv);
	afs_open_output(&w, output);
	eafs_write_header(&w, &out);
	eafs_write_f64(&w, D, (size_t)sa.n * b->n);
	afs_close_output(&w);
	return EXIT_OK;
}
