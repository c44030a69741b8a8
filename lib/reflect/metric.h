/* metric.h: distances between rho curves (formats/rho.md, Metrics). Every metric
 * here maps a curve to a feature: n samples of a 3-vector with weights w (sum 1),
 * and the distance is (sum_s w_s |f1_s - f2_s|^p)^(1/p), |.| Euclidean. */
#ifndef APPFAB_METRIC_H
#define APPFAB_METRIC_H

#include "afs.h"

enum { METRIC_THESIS, METRIC_RGB, METRIC_L2TH, METRIC_COSINE };

struct metric {
	int kind;
	double p;
	int nh;            /* theta_h samples of the curves */
	int ns;            /* feature samples */
	double *w;         /* ns weights, summing to 1 */
	/* the render matrix for THESIS and RGB: ns x 3 x nh when coloured (a map), in R;
	 * otherwise one ns x nh for all channels (radially symmetric environment),
	 * kept transposed in RT (RT[h][s], rows padded to pairs of blocks of 12, each block
	 * zero past its hend) */
	double *R;
	int coloured;
	double *RT;
	int *hend;
	double *theta_h;   /* nh sample positions */
	double *cellw;     /* nh cell widths */
};

int metric_kind_parse(const char *s);   /* thesis, point, rgb, l2, cosine; -1 if not */
const char *metric_kind_name(int kind);
/* From an angular frame (A, no x nh) and the curves' theta_h axis. */
void metric_init_angular(struct metric *m, int kind, double p, const struct afs_axis *theta_o,
                         const struct afs_axis *theta_h, const double *A);
/* From a coloured sphere rendering matrix (npix x 3 x nh), equal pixel weights. */
void metric_init_matrix(struct metric *m, int kind, double p, int npix,
                        const struct afs_axis *theta_h, double *R);
/* L2TH and COSINE need no environment. */
void metric_init_curves(struct metric *m, int kind, const struct afs_axis *theta_h);
void metric_free(struct metric *m);
/* The rendered image I (ns x 3) of a curve rho (nh x 3). */
void metric_render(const struct metric *m, const double *rho, double *I);
/* feat: ns x 3. */
void metric_feature(const struct metric *m, const double *rho, double *feat);
double metric_distance(const struct metric *m, const double *f1, const double *f2);

#endif
