/* cluster: k-means of an svBRDF's pixels in the metric's perceptual space.
 *
 * K-means of an svBRDF's pixels in the metric's perceptual space plus position: the
 * label image, the cluster means and the graph of touching clusters. */
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "metric_setup.h"
#include "svbrdf_map.h"
#include "util.h"

/* the message of a library call that failed */
static char emsg[1024];

enum { O_K = 256, O_SPATIAL, O_SEED, O_METRIC, O_ANGULAR };

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"k", required_argument, 0, O_K}, {"spatial", required_argument, 0, O_SPATIAL},
		{"seed", required_argument, 0, O_SEED}, {"metric", required_argument, 0, O_METRIC},
		{"angular", required_argument, 0, O_ANGULAR}, {0}};
	const char *output = NULL, *mname = "thesis", *angular = NULL;
	int got, rc, c, k = 25, i, j, ne, *edges, *border, M;
	double spatial = 50, *meanw, *count, *row;
	unsigned long long seed = 1;
	struct afs_reader r;
	struct afs_writer w;
	struct afs_frame f;
	struct svbrdf sv = {0};
	struct metric m;
	int *label;
	size_t n;
	char **names;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS "k:", longopts, NULL)) != -1) {
		switch (c) {
		case 'k': case O_K: k = (int)parse_long(optarg, 1, 100000, "-k"); break;
		case O_SPATIAL: spatial = parse_double(optarg, "--spatial"); break;
		case O_SEED: seed = (unsigned long long)parse_long(optarg, 1, 1L << 40, "--seed"); break;
		case O_METRIC: mname = optarg; break;
		case O_ANGULAR: angular = optarg; break;
		default: args_common(c, &output);
		}
	}
	if (argc - optind > 1)
		usage_die("one input at most");
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	if (curves_read(&r, &sv.basis, emsg, sizeof emsg) < 0 || (got = svbrdf_read_weights(&r, &sv, emsg, sizeof emsg)) < 0)
		die("%s", emsg);
	if (!got)
		die("%s: frame 2: missing (expected the weights of an svBRDF)", r.name);
	if ((rc = metric_setup(&m, mname, 4, angular, &sv.basis.f.axis[1], r.name, emsg, sizeof emsg)) < 0)
		die_status(rc, emsg);
	if (m.kind != METRIC_THESIS && m.kind != METRIC_RGB)
		usage_die("--metric %s: clustering needs a rendered metric (thesis, point or rgb)", mname);
	n = (size_t)sv.rows * sv.cols;
	M = sv.M;
	label = xmalloc(n * sizeof *label);
	meanw = xmalloc((size_t)k * M * sizeof *meanw);
	count = xmalloc((size_t)k * sizeof *count);
	{
		struct cluster_opts co = {k, spatial, seed};
		struct cluster_result cr = {label, meanw, count, NULL, NULL, 0};
		if (svbrdf_cluster(&m, &sv, &co, &cr, emsg, sizeof emsg) < 0)
			die("%s", emsg);
		edges = cr.edges, border = cr.border, ne = cr.nedges;
	}

	afs_open_output(&w, output);
	afs_frame_init(&f, "image", AFS_I32);
	afs_add_axis(&f, "row", sv.rows);
	afs_add_axis(&f, "col", sv.cols);
	afs_axis_labels(afs_add_axis(&f, "channel", 1), (char *[]){"cluster"});
	afs_meta_set(&f, "role", "labels");
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(&w, &f);
	eafs_write_raw(&w, label, n);
	afs_frame_free(&f);

	/* the means: basis weights and member count per cluster */
	names = xmalloc(((size_t)M + 1) * sizeof *names);
	for (j = 0; j < M; j++)
		names[j] = sv.basis.f.axis[0].labels ? sv.basis.f.axis[0].labels[j] : "w";
	names[M] = "pixels";
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", k);
	afs_axis_labels(afs_add_axis(&f, "col", M + 1), names);
	afs_meta_set(&f, "role", "cluster-means");
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(&w, &f);
	row = xmalloc(((size_t)M + 1) * sizeof *row);
	for (i = 0; i < k; i++) {
		memcpy(row, meanw + (size_t)i * M, (size_t)M * sizeof *row);
		row[M] = count[i];
		eafs_write_f64(&w, row, (size_t)M + 1);
	}
	afs_frame_free(&f);

	/* the region graph; a picture with one region has no edges, so one row says so */
	afs_frame_init(&f, "table", AFS_I32);
	afs_add_axis(&f, "row", ne ? ne : 1);
	afs_axis_labels(afs_add_axis(&f, "col", 3), (char *[]){"a", "b", "boundary"});
	afs_meta_set(&f, "role", "cluster-adjacency");
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(&w, &f);
	for (i = 0; i < (ne ? ne : 1); i++) {
		int32_t e3[3] = {ne ? edges[2 * i] : -1, ne ? edges[2 * i + 1] : -1, ne ? border[i] : 0};
		eafs_write_raw(&w, e3, 3);
	}
	afs_frame_free(&f);
	afs_close_output(&w);
	return EXIT_OK;
}
