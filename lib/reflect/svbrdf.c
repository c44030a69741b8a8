/* svbrdf.c: reading and writing svBRDF streams. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "svbrdf.h"
#include "svbrdf_tile.h"
#include "util.h"

void curves_read(struct afs_reader *r, struct curves *c)
{
	size_t n;
	eafs_next(r, &c->f, NULL);
	if (strcmp(c->f.kind, "rho") && strcmp(c->f.kind, "inks"))
		afs_die(r, "kind %s, expected rho or inks", c->f.kind);
	c->rho = eafs_read_all_f64(r, &c->f, &n);
	c->n = (int)c->f.axis[0].count;
	c->nh = (int)c->f.axis[1].count;
}

int svbrdf_read_weights(struct afs_reader *r, struct svbrdf *s) { return svbrdf_read_weights_max(r, s, 0, INFINITY); }

void svbrdf_check_head(const struct afs_reader *r, const struct afs_frame *f, const struct curves *basis)
{
	const struct afs_axis *ch;
	const char *role = afs_meta_get(f, "role");
	int j;
	if (strcmp(f->kind, "image"))
		afs_die(r, "kind %s, expected an image of weights", f->kind);
	if (!role || strcmp(role, "weights"))
		afs_die(r, "image role is '%s', expected weights", role ? role : "(none)");
	ch = &f->axis[2];
	if (ch->count != basis->n)
		afs_die(r, "%lld weight channels for %d basis materials", (long long)ch->count, basis->n);
	if (ch->labels && basis->f.axis[0].labels)
		for (j = 0; j < basis->n; j++)
			if (strcmp(ch->labels[j], basis->f.axis[0].labels[j]))
				afs_die(r, "weight channel %d is '%s' but basis material %d is '%s'", j + 1, ch->labels[j], j + 1,
				        basis->f.axis[0].labels[j]);
}

void svbrdf_check_row(const struct afs_reader *r, const double *in, int cols, int M, long row, long col0, float *out)
{
	for (int k = 0; k < cols; k++) {
		double sum = 0;
		for (int j = 0; j < M; j++) {
			double v = in[(size_t)k * M + j];
			if (v < -1e-6)
				afs_die(r, "pixel (%ld, %ld): weight %d is negative (%g)", row, col0 + k, j + 1, v);
			sum += v;
			out[(size_t)k * M + j] = (float)fmax(0, v);
		}
		if (fabs(sum - 1) > 1e-4)
			afs_die(r, "pixel (%ld, %ld): weights sum to %.6g, not 1", row, col0 + k, sum);
	}
}

int svbrdf_read_weights_max(struct afs_reader *r, struct svbrdf *s, double extra, double max_bytes)
{
	size_t row, n;
	if (!eafs_read_header(r, &s->wf))
		return 0;
	svbrdf_check_head(r, &s->wf, &s->basis);
	s->rows = (int)s->wf.axis[0].count;
	s->cols = (int)s->wf.axis[1].count;
	s->M = s->basis.n;
	{
		double need = (double)s->rows * s->cols * (4.0 * s->M + extra);
		if (need > max_bytes)
			afs_die(r, "%d x %d pixels over %d basis materials need about %.3g GiB, above --max-memory %.3g GiB",
			        s->cols, s->rows, s->M, need / (1 << 30), max_bytes / (1 << 30));
	}
	n = (size_t)s->cols * s->M;
	s->w = xmalloc((size_t)s->rows * n * sizeof *s->w);
	{
		double *buf = xmalloc(n * sizeof *buf);
		for (row = 0; row < (size_t)s->rows; row++) {
			eafs_read_f64(r, buf, n);
			svbrdf_check_row(r, buf, s->cols, s->M, (long)row, 0, s->w + row * n);
		}
		free(buf);
	}
	return 1;
}

void curves_write(struct afs_writer *w, const struct curves *c, int argc, char **argv)
{
	struct afs_frame f;
	afs_frame_copy(&f, &c->f);
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(w, &f);
	eafs_write_f64(w, c->rho, (size_t)c->n * c->nh * 3);
	afs_frame_free(&f);
}

void svbrdf_write_head(struct afs_writer *w, const struct curves *basis, int rows, int cols, int argc, char **argv,
                       const char *method, const struct afs_frame *meta)
{
	struct afs_frame f;
	curves_write(w, basis, argc, argv);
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
	eafs_write_header(w, &f);
	afs_frame_free(&f);
}

void svbrdf_write(struct afs_writer *w, const struct curves *basis, int rows, int cols,
                  const float *weights, int argc, char **argv, const char *method)
{
	svbrdf_write_head(w, basis, rows, cols, argc, argv, method, NULL);
	eafs_write_raw(w, weights, (size_t)rows * cols * basis->n);
}

void svbrdf_write_error(struct afs_writer *w, int rows, int cols, const float *err, long iterations, int argc,
                        char **argv)
{
	struct afs_frame f;
	afs_frame_init(&f, "image", AFS_F32);
	afs_add_axis(&f, "row", rows);
	afs_add_axis(&f, "col", cols);
	afs_axis_labels(afs_add_axis(&f, "channel", 1), (char *[]){"delta_e"});
	afs_meta_set(&f, "role", "error");
	afs_meta_setf(&f, "iterations", "%ld", iterations);
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(w, &f);
	eafs_write_raw(w, err, (size_t)rows * cols);
	afs_frame_free(&f);
}

float *svbrdf_read_error(struct afs_reader *r, const struct svbrdf *s)
{
	struct afs_frame f;
	const char *role;
	double *d;
	float *e;
	size_t n, i;
	if (!eafs_read_header(r, &f))
		afs_die(r, "no error image after the weights (a print from project has one)");
	role = afs_meta_get(&f, "role");
	if (strcmp(f.kind, "image") || !role || strcmp(role, "error") || f.naxes != 3 || f.axis[0].count != s->rows ||
	    f.axis[1].count != s->cols || f.axis[2].count != 1)
		afs_die(r, "expected an error image (role=error) of %d x %d x 1", s->rows, s->cols);
	d = eafs_read_all_f64(r, &f, &n);
	e = xmalloc(n * sizeof *e);
	for (i = 0; i < n; i++)
		e[i] = (float)d[i];
	free(d);
	afs_frame_free(&f);
	return e;
}
