/* svbrdf.h: spatially varying BRDFs as basis curves plus per-pixel weights: a rho
 * (or inks) frame, then an image frame with role=weights whose channel labels name
 * the basis materials (formats/svbrdf.md). 270 floats per pixel are never held. */
#ifndef APPFAB_SVBRDF_H
#define APPFAB_SVBRDF_H

#include "afs_io.h"

struct curves {
	struct afs_frame f;
	double *rho;   /* n x nh x 3 */
	int n, nh;
};

struct svbrdf {
	struct curves basis;
	struct afs_frame wf;
	int rows, cols, M;
	float *w;      /* rows x cols x M */
};

/* Readers return -1 with the message, naming input and frame, in err. */
/* The first frame of a stream: rho or inks curves. */
int curves_read(struct afs_reader *r, struct curves *c, char *err, size_t errlen);
/* The weights frame that follows basis curves; checks labels and that every pixel
 * is on the simplex (within 1e-4). 1, 0 when the stream has no further frame, -1. */
int svbrdf_read_weights(struct afs_reader *r, struct svbrdf *s, char *err, size_t errlen);
/* The same, refusing before it allocates when the weights and extra bytes per
 * pixel (what the caller will hold) would need more than max_bytes. */
int svbrdf_read_weights_max(struct afs_reader *r, struct svbrdf *s, double extra, double max_bytes, char *err,
                            size_t errlen);
/* The checks of a weights frame's head against its basis (kind, role, channels and
 * their labels), and of one row of cols pixels read as doubles (each on the simplex
 * within 1e-4), copied into out as floats; the latter names the pixel (row, col). */
int svbrdf_check_head(const struct afs_reader *r, const struct afs_frame *f, const struct curves *basis, char *err,
                      size_t errlen);
int svbrdf_check_row(const struct afs_reader *r, const double *in, int cols, int M, long row, long col0, float *out,
                     char *err, size_t errlen);
/* A print's third frame, after s's weights: the metric from each printed pixel to
 * its target; NULL unless it is one, of s's size. */
float *svbrdf_read_error(struct afs_reader *r, const struct svbrdf *s, char *err, size_t errlen);

/* Writers return -1 with the reason in w->err (afs_write_die in programs). */
/* Writes curves as a frame, with this program's provenance. */
int curves_write(struct afs_writer *w, const struct curves *c, int argc, char **argv);
/* Writes curves then a weights image (role=weights, f32) as an svBRDF. */
int svbrdf_write(struct afs_writer *w, const struct curves *basis, int rows, int cols, const float *weights, int argc,
                 char **argv, const char *method);
/* The same, without the weights (the caller writes rows x cols x basis->n floats
 * next); the weights frame takes the tile meta of meta (svbrdf_tile.h) and its
 * reduced, reduced.image (pbr-svbrdf --cluster-image) if given. */
int svbrdf_write_head(struct afs_writer *w, const struct curves *basis, int rows, int cols, int argc, char **argv,
                      const char *method, const struct afs_frame *meta);
/* A print's third frame: the metric from each printed pixel to its target. */
int svbrdf_write_error(struct afs_writer *w, int rows, int cols, const float *err, long iterations, int argc,
                       char **argv);

#endif
