/* svbrdf_map.h: gamut mapping of svBRDFs (thesis 2.5): clip, convex, gradient, cluster. */
#ifndef APPFAB_SVMAP_H
#define APPFAB_SVMAP_H

#include "gamut.h"
#include "svbrdf.h"

enum { SV_CLIP, SV_CONVEX, SV_GRADIENT, SV_CLUSTER };

struct svmap_opts {
	int method;
	double alpha;        /* weight of the difference terms (gradient, cluster) */
	int k;               /* clusters (cluster) */
	double spatial;      /* weight of the image position in the clustering features */
	int neighbours;      /* clusters interpolated per pixel (cluster) */
	int quantise;        /* 0: project every pixel; N: only N k-means centres */
	unsigned long long seed;
	int cold;            /* clip: every pixel from its nearest ink, not its neighbour's answer */
};

/* X (pixels x K ink weights) and err (pixels: the metric from the printed to the
 * target pixel). Returns the number of projections run. */
long svmap_run(const struct gamut *g, const struct svbrdf *sv, const struct svmap_opts *o,
               float *X, float *err);
int svmap_method_parse(const char *s);
/* The clustering alone (cluster(1)): label per pixel, mean basis weights (k x M) and
 * member count per cluster, and the pairs of touching clusters with the length of
 * their boundary in pixel pairs. */
void svbrdf_cluster(const struct metric *m, const struct svbrdf *sv, int k, double spatial,
                    unsigned long long seed, int *label, double *meanw, double *count, int **edges,
                    int **border, int *nedges);

#endif
