/* svbrdf_map.h: gamut mapping of svBRDFs (thesis 2.5): clip, convex, gradient, cluster. */
#ifndef APPFAB_SVMAP_H
#define APPFAB_SVMAP_H

#include "cluster_model.h"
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
	const struct cluster_model *model; /* cluster: the image's model, not one made of this input */
};

/* X (pixels x K ink weights) and delta_e (pixels: the metric from the printed to
 * the target pixel). Returns the number of projections run, or -1 with err when
 * the method cannot take the problem (a metric of over 512 samples, the gradient
 * method over 65536 pixels, more clusters than pixels). */
long svmap_run(const struct gamut *g, const struct svbrdf *sv, const struct svmap_opts *o, float *X, float *delta_e,
               char *err, size_t errlen);
int svmap_method_parse(const char *s);
/* The cluster method's model of sv: made of sv box-averaged to at most
 * REDUCE_MAX_PIXELS (svbrdf_reduce.h), or of sv as it is when it is such an image
 * (meta reduced, pbr-svbrdf --cluster-image). The projections run, or -1 with err. */
long svbrdf_cluster_model(const struct gamut *g, const struct svbrdf *sv, const struct svmap_opts *o,
                          struct cluster_model *cm, char *err, size_t errlen);
/* The inks' rendered images' CRC (what a model's model.gamut records). */
uint32_t gamut_crc(const struct gamut *g);
struct cluster_opts {
	int k;               /* clusters */
	double spatial;      /* weight of the image position in the features */
	unsigned long long seed;
};
/* Filled by svbrdf_cluster: label (a pixel each), meanw (k x M) and count (k) are
 * the caller's; edges and border are allocated: nedges pairs of touching clusters
 * and the length of their boundary in pixel pairs. */
struct cluster_result {
	int *label;
	double *meanw, *count;
	int *edges, *border, nedges;
};
/* The clustering alone (cluster(1)); 0, or -1 with err (more clusters than pixels,
 * a metric of over 512 samples). */
int svbrdf_cluster(const struct metric *m, const struct svbrdf *sv, const struct cluster_opts *o,
                   struct cluster_result *res, char *err, size_t errlen);

#endif
