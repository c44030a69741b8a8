/* metric: distances between rho curves, or correlations between distance matrices. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "latlong.h"
#include "metric.h"
#include "metric_setup.h"
#include "sphere.h"
#include "correlation.h"
#include "util.h"

enum { O_METRIC = 256, O_ANGULAR, O_MAP, O_VIEW, O_SIZE, O_P, O_CORRELATE };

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

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"metric", required_argument, 0, O_METRIC}, {"angular", required_argument, 0, O_ANGULAR},
		{"map", required_argument, 0, O_MAP}, {"view", required_argument, 0, O_VIEW},
		{"size", required_argument, 0, O_SIZE}, {"p", required_argument, 0, O_P},
		{"correlate", no_argument, 0, O_CORRELATE}, {0}};
	const char *output = NULL, *mname = "thesis", *angular = NULL, *map = NULL;
	double view[3] = {1, 0, 0}, p = 4, *fa, *fb, *D;
	int c, kind, size = 48, corr = 0, i, j, point;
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
	read_set(argv[optind], &sa);
	if (argc - optind == 2) {
		read_set(argv[optind + 1], &sb);
		if (!afs_axis_same(&sa.f.axis[1], &sb.f.axis[1]))
			die("%s: frame 1: theta_h axis does not match %s's", argv[optind + 1], argv[optind]);
		b = &sb;
	}

	if (map) {
		int npix;
		double *R = sphere_matrix_map(map, view, size, &sa.f.axis[1], &npix);
		metric_init_matrix(&m, kind, p, npix, &sa.f.axis[1], R);
	} else {
		metric_setup(&m, mname, p, angular, &sa.f.axis[1], argv[optind]);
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
