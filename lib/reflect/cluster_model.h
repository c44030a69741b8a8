/* cluster_model.h: the cluster method's model (formats/svbrdf.md, Cluster models):
 * the clusters of one image, each mapped onto the inks, and the displacement its
 * mapping gave. A pixel's print is a function of its own weights and the model, so
 * every tile of an image mapped with the image's model gets the whole print's bytes. */
#ifndef APPFAB_CLUSTER_MODEL_H
#define APPFAB_CLUSTER_MODEL_H

#include <stdint.h>

#include "afs.h"

struct cluster_model {
	int k, nn, K, n3;    /* clusters, clusters blended per pixel, inks, 3 x metric samples */
	double *centre;      /* k x (n3 + 2): appearance feature, then position */
	double *disp;        /* k x n3: f(W x_k) - f(y_k), CIELAB images */
	double *Xk;          /* k x K: each cluster's inks */
	uint32_t gamut;      /* CRC of the inks' rendered images: inks, metric, environment */
	uint32_t basis;      /* tile_basis_crc of the svBRDF's basis */
	int W, H, S;         /* the image the model is of, and the factor it was reduced by */
	uint32_t crc;        /* cluster_model_read: the CRC of the three frames' values, which
	                      * each tile mapped with it records (meta tile.model) */
};

void cluster_model_free(struct cluster_model *cm);
/* Three table frames (centres, displacements, inks; the last labelled with the
 * inks' names); -1 with the reason in w->err. */
int cluster_model_write(struct afs_writer *w, const struct cluster_model *cm, char *const *inks, int argc,
                        char **argv);
/* The model written above; -1 with "INPUT: frame N: what is wrong" in err. */
int cluster_model_read(struct afs_reader *r, struct cluster_model *cm, char *err, size_t errlen);

#endif
