/* svbrdf.c: reading and writing svBRDF streams. Readers return -1 with the whole
 * message (input, frame, what) in the caller's err; writers return -1 with the
 * reason in the writer's err, as afs_write_* do (afs_write_die reports it). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "svbrdf.h"
#include "svbrdf_tile.h"
#include "util.h"

int curves_read(struct afs_reader *r, struct curves *c, char *err, size_t errlen)
{
	size_t n;
	if (afs_next(r, &c->f, NULL, err, errlen) < 0)
		return -1;
	if (strcmp(c->f.kind, "rho") && strcmp(c->f.kind, "inks"))
		return afs_errf(r, err, errlen, "kind %s, expected rho or inks", c->f.kind);
	if (!(c->rho = afs_read_all_f64(r, &c->f, &n, err, errlen)))
		return -1;
	c->n = (int)c->f.axis[0].count;
	c->nh = (int)c->f.axis[1].count;
	return 0;
}

int svbrdf_read_weights(struct afs_reader *r, struct svbrdf *s, char *err, size_t errlen)
{
	return svbrdf_read_weights_max(r, s, 0, INFINITY, err, errlen);
}

int svbrdf_check_head(const struct afs_reader *r, const struct afs_frame *f, const struct curves *basis, char *err,
                      size_t errlen)
{
	const struct afs_axis *ch;
	const char *role = afs_meta_get(f, "role");
	if (strcmp(f->kind, "image"))
		return afs_errf(r, err, errlen, "kind %s, expected an image of weights", f->kind);
	if (!role || strcmp(role, "weights"))
		return afs_errf(r, err, errlen, "image role is '%s', expected weights", role ? role : "(none)");
	ch = &f->axis[2];
	if (ch->count != basis->n)
		return afs_errf(r, err, errlen, "%lld weight channels for %d basis materials", (long long)ch->count,
		                basis->n);
	if (ch->labels && basis->f.axis[0].labels)
		for (int j = 0; j < basis->n; j++)
			if (strcmp(ch->labels[j], basis->f.axis[0].labels[j]))
				return afs_errf(r, err, errlen, "weight channel %d is '%s' but basis material %d is '%s'", j + 1,
				                ch->labels[j], j + 1, basis->f.axis[0].labels[j]);
	return 0;
}

int svbrdf_check_row(const struct afs_reader *r, const double *in, int cols, int M, long row, long col0, float *out,
                     char *err, size_t errlen)
{
	for (int k = 0; k < cols; k++) {
		double sum = 0;
		for (int j = 0; j < M; j++) {
			double v = in[(size_t)k * M + j];
			if (v < -1e-6)
				return afs_errf(r, err, errlen, "pixel (%ld, %ld): weight %d is negative (%g)", row, col0 + k,
				                j + 1, v);
			sum += v;
			out[(size_t)k * M + j] = (float)fmax(0, v);
		}
		if (fabs(sum - 1) > 1e-4)
			return afs_errf(r, err, errlen, "pixel (%ld, %ld): weights sum to %.6g, not 1", row, col0 + k, sum);
	}
	return 0;
}

static int read_rows(struct afs_reader *r, struct svbrdf *s, char *err, size_t errlen)
{
	size_t n = (size_t)s->cols * s->M;
	double *buf = xmalloc(n * sizeof *buf);
	int rc = 0;
	s->w = xmalloc((size_t)s->rows * n * sizeof *s->w);
	for (size_t row = 0; row < (size_t)s->rows && !rc; row++) {
		if (afs_read_f64(r, buf, n) < 0)
			rc = afs_errf(r, err, errlen, "%s", r->err);
		else
			rc = svbrdf_check_row(r, buf, s->cols, s->M, (long)row, 0, s->w + row * n, err, errlen);
	}
	free(buf);
	if (rc < 0) {
		free(s->w);
		s->w = NULL;
	}
	return rc;
}

int svbrdf_read_weights_max(struct afs_reader *r, struct svbrdf *s, double extra, double max_bytes, char *err,
                            size_t errlen)
{
	double need;
	int got = afs_read_header(r, &s->wf);
	if (got < 0)
		return afs_errf(r, err, errlen, "%s", r->err);
	if (!got)
		return 0;
	if (svbrdf_check_head(r, &s->wf, &s->basis, err, errlen) < 0)
		return -1;
	s->rows = (int)s->wf.axis[0].count;
	s->cols = (int)s->wf.axis[1].count;
	s->M = s->basis.n;
	need = (double)s->rows * s->cols * (4.0 * s->M + extra);
	if (need > max_bytes)
		return afs_errf(r, err, errlen,
		                "%d x %d pixels over %d basis materials need about %.3g GiB, above --max-memory %.3g GiB",
		                s->cols, s->rows, s->M, need / (1 << 30), max_bytes / (1 << 30));
	return read_rows(r, s, err, errlen) < 0 ? -1 : 1;
}

int curves_write(struct afs_writer *w, const struct curves *c, int argc, char **argv)
{
	struct afs_frame f;
	int rc;
	afs_frame_copy(&f, &c->f);
	afs_meta_provenance(&f, argc, argv);
	rc = afs_write_header(w, &f) < 0 || afs_write_f64(w, c->rho, (size_t)c->n * c->nh * 3) < 0 ? -1 : 0;
	afs_frame_free(&f);
	return rc;
}

int svbrdf_write_head(struct afs_writer *w, const struct curves *basis, int rows, int cols, int argc, char **argv,
                      const char *method, const struct afs_frame *meta)
{
	struct afs_frame f;
	int rc;
	if (curves_write(w, basis, argc, argv) < 0)
		return -1;
	afs_frame_init(&f, "image", AFS_F32);
	afs_add_axis(&f, "row", rows);
	afs_add_axis(&f, "col", cols);
	afs_add_axis(&f, "channel", basis->n);
	if (basis->f.axis[0].labels)
		afs_axis_labels(&f.axis[2], basis->f.axis[0].labels);
	afs_meta_set(&f, "role", "weights");
	if (method)
		afs_meta_set(&f, "method", method);
	if (meta)
		tile_meta_copy(&f, meta);
	afs_meta_provenance(&f, argc, argv);
	rc = afs_write_header(w, &f);
	afs_frame_free(&f);
	return rc;
}

int svbrdf_write(struct afs_writer *w, const struct curves *basis, int rows, int cols, const float *weights, int argc,
                 char **argv, const char *method)
{
	if (svbrdf_write_head(w, basis, rows, cols, argc, argv, method, NULL) < 0)
		return -1;
	return afs_write_raw(w, weights, (size_t)rows * cols * basis->n);
}

int svbrdf_write_error(struct afs_writer *w, int rows, int cols, const float *err, long iterations, int argc,
                       char **argv)
{
	struct afs_frame f;
	int rc;
	afs_frame_init(&f, "image", AFS_F32);
	afs_add_axis(&f, "row", rows);
	afs_add_axis(&f, "col", cols);
	afs_axis_labels(afs_add_axis(&f, "channel", 1), (char *[]){"delta_e"});
	afs_meta_set(&f, "role", "error");
	afs_meta_setf(&f, "iterations", "%ld", iterations);
	afs_meta_provenance(&f, argc, argv);
	rc = afs_write_header(w, &f) < 0 || afs_write_raw(w, err, (size_t)rows * cols) < 0 ? -1 : 0;
	afs_frame_free(&f);
	return rc;
}

float *svbrdf_read_error(struct afs_reader *r, const struct svbrdf *s, char *err, size_t errlen)
{
	struct afs_frame f;
	const char *role;
	double *d;
	float *e;
	size_t n, i;
	int got = afs_read_header(r, &f);
	if (got <= 0) {
		afs_errf(r, err, errlen, "%s", got < 0 ? r->err : "no error image after the weights (a print from project has one)");
		return NULL;
	}
	role = afs_meta_get(&f, "role");
	if (strcmp(f.kind, "image") || !role || strcmp(role, "error") || f.naxes != 3 || f.axis[0].count != s->rows ||
	    f.axis[1].count != s->cols || f.axis[2].count != 1) {
		afs_errf(r, err, errlen, "expected an error image (role=error) of %d x %d x 1", s->rows, s->cols);
		afs_frame_free(&f);
		return NULL;
	}
	d = afs_read_all_f64(r, &f, &n, err, errlen);
	afs_frame_free(&f);
	if (!d)
		return NULL;
	e = xmalloc(n * sizeof *e);
	for (i = 0; i < n; i++)
		e[i] = (float)d[i];
	free(d);
	return e;
}
