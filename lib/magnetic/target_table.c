/* target_table.c: target tables and features. A tangent is a line, not an arrow
 * (phi and phi + 180 degrees are one target), hence its doubled angle; its weight of
 * 0.5 makes a stretched and a round lobe as far apart as normals 30 degrees apart. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "target_table.h"
#include "image_io.h"
#include "tsv.h"
#include "util.h"

#define TANGENT_WEIGHT 0.5

/* Widths are kept relative to the narrowest at each tilt, so that a cluster of
 * narrowest lobes at varied tilts stays the narrowest at its mean tilt. */
void target_feature(const struct flake_target *t, double reach, double *f)
{
	double lo, hi;
	target_width_range(target_tilt_deg(t->n), reach, t->aniso, &lo, &hi);
	memcpy(f, t->n, 3 * sizeof *f);
	f[3] = fmax(0, t->width - lo) * M_PI / 180;
	f[4] = t->aniso ? TANGENT_WEIGHT * cos(2 * t->phi) : 0;
	f[5] = t->aniso ? TANGENT_WEIGHT * sin(2 * t->phi) : 0;
}

void target_from_feature(const double *f, double reach, struct flake_target *t)
{
	double l = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]), lo, hi;
	t->n[0] = f[0] / l, t->n[1] = f[1] / l, t->n[2] = f[2] / l;
	/* a cluster is stretched when most of its weight is */
	t->aniso = hypot(f[4], f[5]) > TANGENT_WEIGHT / 2;
	target_width_range(target_tilt_deg(t->n), reach, t->aniso, &lo, &hi);
	t->width = lo + f[3] * 180 / M_PI;
	t->phi = atan2(f[5], f[4]) / 2;
}

/* One row (a number, or "-" for none: NAN) into tab; 0, or -1 with the reader closed. */
static int read_target(struct tsv *t, double max_tilt, double reach, struct target_table *tab)
{
	double lab, tilt, az, w, tg, lo, hi;
	struct flake_target *q = tab->t + tab->n;
	if (t->nf > 5)
		return tsv_fail(t, "more than 5 fields");
	if (tsv_num(t, 0, 0, &lab) < 0 || tsv_num(t, 1, 0, &tilt) < 0 || tsv_num(t, 2, 0, &az) < 0 ||
	    tsv_num(t, 3, 1, &w) < 0 || tsv_num(t, 4, 1, &tg) < 0)
		return -1;
	if (lab != floor(lab) || lab < 0 || lab > 255)
		return tsv_fail(t, "label %g is not an integer in 0..255", lab);
	for (int i = 0; i < tab->n; i++)
		if (tab->label[i] == (int)lab)
			return tsv_fail(t, "label %d appears twice", (int)lab);
	if (!(tilt >= 0 && tilt <= max_tilt))
		return tsv_fail(t, "tilt %g degrees is outside [0, %g] (--max-tilt)", tilt, max_tilt);
	target_width_range(tilt, reach, !isnan(tg), &lo, &hi);
	if (!isnan(w) && (w < lo - 1e-6 || w > hi + 1e-6))
		return tsv_fail(t, "lobe width %g degrees is out of reach at tilt %g (%.2f to %.2f)", w, tilt, lo, hi);
	tilt *= M_PI / 180, az *= M_PI / 180;
	q->n[0] = sin(tilt) * cos(az), q->n[1] = sin(tilt) * sin(az), q->n[2] = cos(tilt);
	q->width = isnan(w) ? 0 : w;
	q->aniso = !isnan(tg);
	q->phi = isnan(tg) ? 0 : tg * M_PI / 180;
	tab->label[tab->n++] = (int)lab;
	return 0;
}

int target_table_read(const char *path, double max_tilt, double reach, struct target_table *tab, char *err,
                      size_t errlen)
{
	struct tsv t;
	int got;
	tab->n = 0;
	if (tsv_open(&t, path, err, errlen) < 0)
		return -1;
	if (!t.nhead || strcmp(t.head[0], "label"))
		return tsv_fail(&t, "not a target table (header label tilt_deg azimuth_deg width_deg tangent_deg)");
	while ((got = tsv_row(&t)) > 0)
		if (read_target(&t, max_tilt, reach, tab) < 0)
			return -1;
	tsv_close(&t);
	if (got < 0)
		return -1;
	ERRF_UNLESS(tab->n, "%s: no targets", path);
	return 0;
}

static float *read_image(const char *path, int *w, int *h, int *ch, char *err, size_t errlen)
{
	float *px;
	char why[256];
	if (image_read(path, w, h, ch, &px, why, sizeof why) < 0) {
		snprintf(err, errlen, "%s: %s", path, why);
		return NULL;
	}
	return px;
}

static float *read_same_size(const char *path, const struct target_image *im, int *ch, char *err, size_t errlen)
{
	int w, h;
	float *px = read_image(path, &w, &h, ch, err, errlen);
	if (px && (w != im->w || h != im->h)) {
		snprintf(err, errlen, "%s: %d x %d, the normals are %d x %d", path, w, h, im->w, im->h);
		free(px);
		return NULL;
	}
	return px;
}

struct target_maps {
	const char *src, *normals;
	int height, ch, sch, tch;
	float *px, *sp, *tg;
	double bump, max_tilt, reach;
};

/* Pixel (x, y)'s unit normal: central differences of a bump map's channel 0 (bump
 * = its range in pixels), or a normal map's RGB = (n + 1) / 2. */
static int pixel_normal(const struct target_maps *m, const struct target_image *im, int x, int y, double *n,
                        char *err, size_t errlen)
{
	const float *px = m->px;
	int ch = m->ch;
	double l;
	if (m->height) {
		int xl = x > 0 ? x - 1 : x, xr = x + 1 < im->w ? x + 1 : x, yu = y > 0 ? y - 1 : y, yd = y + 1 < im->h ? y + 1 : y;
		double dx = (px[((size_t)y * im->w + xr) * ch] - px[((size_t)y * im->w + xl) * ch]) / (xr - xl ? xr - xl : 1);
		double dy = (px[((size_t)yd * im->w + x) * ch] - px[((size_t)yu * im->w + x) * ch]) / (yd - yu ? yd - yu : 1);
		n[0] = -m->bump * dx, n[1] = m->bump * dy, n[2] = 1;
	} else {
		const float *q = px + ((size_t)y * im->w + x) * ch;
		n[0] = 2 * q[0] - 1, n[1] = 2 * q[1] - 1, n[2] = 2 * q[2] - 1;
		ERRF_UNLESS(n[2] > 0, "%s: pixel (%d, %d): the normal points below the surface", m->normals, x, y);
	}
	l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
	n[0] /= l, n[1] /= l, n[2] /= l;
	ERRF_UNLESS(target_tilt_deg(n) <= m->max_tilt, "%s: pixel (%d, %d): tilt %.1f degrees is beyond --max-tilt %g%s",
	            m->src, x, y, target_tilt_deg(n), m->max_tilt, m->height ? " (lower --bump)" : "");
	return 0;
}

static int pixel_features(const struct target_maps *m, struct target_image *im, char *err, size_t errlen)
{
	im->f = xmalloc((size_t)TARGET_FEATURES * im->w * im->h * sizeof *im->f);
	for (int y = 0; y < im->h; y++)
		for (int x = 0; x < im->w; x++) {
			size_t i = (size_t)y * im->w + x;
			struct flake_target t = {0};
			double lo, hi;
			if (pixel_normal(m, im, x, y, t.n, err, errlen) < 0) {
				free(im->f);
				im->f = NULL;
				return -1;
			}
			if (m->tg) {
				double a = 2 * m->tg[i * m->tch] - 1, b = 2 * m->tg[i * m->tch + 1] - 1;
				t.aniso = hypot(a, b) >= 0.25;
				t.phi = atan2(b, a);
			}
			if (m->sp) {
				double v = fmin(fmax(m->sp[i * m->sch], 0), 1);
				target_width_range(target_tilt_deg(t.n), m->reach, t.aniso, &lo, &hi);
				t.width = lo + v * (hi - lo);
			}
			target_feature(&t, m->reach, im->f + i * TARGET_FEATURES);
		}
	return 0;
}

int target_maps_read(const struct target_maps_opts *o, struct target_image *im, char *err, size_t errlen)
{
	struct target_maps m = {.src = o->height ? o->height : o->normals, .normals = o->normals, .height = !!o->height,
	                        .bump = o->bump, .max_tilt = o->max_tilt, .reach = o->reach};
	int rc = -1;
	if (!(m.px = read_image(m.src, &im->w, &im->h, &m.ch, err, errlen)))
		return -1;
	if (o->normals && m.ch < 3)
		ERRF_GOTO(done, "%s: a normal map needs three channels", o->normals);
	if (o->spread && !(m.sp = read_same_size(o->spread, im, &m.sch, err, errlen)))
		goto done;
	if (o->tangent && !(m.tg = read_same_size(o->tangent, im, &m.tch, err, errlen)))
		goto done;
	if (o->tangent && m.tch < 2)
		ERRF_GOTO(done, "%s: a tangent map needs two channels", o->tangent);
	rc = pixel_features(&m, im, err, errlen);
done:
	free(m.px), free(m.sp), free(m.tg);
	return rc;
}

/* Each pixel's row of the table, from its grey level k / 255. */
static int pixel_rows(const float *px, int ch, const char *labels, const char *table, const int *row,
                      const struct target_image *im, int *label, char *err, size_t errlen)
{
	for (int y = 0; y < im->h; y++)
		for (int x = 0; x < im->w; x++) {
			double v = px[((size_t)y * im->w + x) * ch] * 255;
			long lab = lround(v);
			ERRF_UNLESS(fabs(v - lab) <= 0.02 && lab >= 0 && lab <= 255,
			            "%s: pixel (%d, %d): %g is not a label (grey levels k / 255)", labels, x, y, v / 255);
			ERRF_UNLESS(row[lab] >= 0, "%s: pixel (%d, %d): label %ld is not in %s", labels, x, y, lab, table);
			label[(size_t)y * im->w + x] = row[lab];
		}
	return 0;
}

/* A label image (grey levels k / 255 name the table's labels) and its table: one
 * target per label used, in the table's order. Returns their number. */
int target_labels_read(const char *labels, const char *table, double max_tilt, double reach,
                       struct target_image *im, int **label, struct flake_target *tg, char *err, size_t errlen)
{
	struct target_table tab;
	int ch, row[256], nt = 0, k, used[256] = {0}, idx[256];
	float *px = read_image(labels, &im->w, &im->h, &ch, err, errlen);
	size_t n = (size_t)im->w * im->h;
	*label = NULL;
	if (!px)
		return -1;
	if (target_table_read(table, max_tilt, reach, &tab, err, errlen) < 0)
		goto fail;
	for (k = 0; k < 256; k++)
		row[k] = -1;
	for (k = 0; k < tab.n; k++)
		row[tab.label[k]] = k;
	*label = xmalloc(n * sizeof **label);
	if (pixel_rows(px, ch, labels, table, row, im, *label, err, errlen) < 0)
		goto fail;
	/* number the used labels in table order */
	for (size_t i = 0; i < n; i++)
		used[(*label)[i]] = 1;
	for (k = 0; k < tab.n; k++)
		if (used[k])
			idx[k] = nt, tg[nt++] = tab.t[k];
	for (size_t i = 0; i < n; i++)
		(*label)[i] = idx[(*label)[i]];
	free(px);
	return nt;
fail:
	free(px), free(*label);
	*label = NULL;
	return -1;
}
