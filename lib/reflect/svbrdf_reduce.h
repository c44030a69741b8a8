/* svbrdf_reduce.h: an svBRDF box-averaged by a whole factor, the image a cluster
 * model is made from (formats/svbrdf.md, Cluster models). Averaging weights
 * averages the BRDFs, so each reduced pixel is the mean material of its block. */
#ifndef APPFAB_SVBRDF_REDUCE_H
#define APPFAB_SVBRDF_REDUCE_H

/* The cluster method clusters at most this many pixels: k-means over a larger
 * image is the same few regions at far more cost, and a tiled job's model must
 * come from the whole image in one process. */
#define REDUCE_MAX_PIXELS (512 * 512)

/* The least factor S with ceil(W / S) ceil(H / S) <= REDUCE_MAX_PIXELS. */
int reduce_factor(int W, int H);

/* Rows in, reduced rows out: the sums are taken row by row in image order, so a
 * streamed image and one in memory give the same floats. */
struct reducer {
	int W, H, S, M, rw, rh;  /* image, factor, weights per pixel, reduced size */
	double *acc;             /* rw x M: the block row being summed */
	float *out;              /* rw x M: the last reduced row */
};
void reducer_init(struct reducer *r, int W, int H, int M, int S);
/* Adds image row y (W x M weights, rows in order); 1 when it completes reduced row
 * y / S, which is then in r->out. */
int reducer_row(struct reducer *r, int y, const float *row);
void reducer_free(struct reducer *r);

#endif
