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

/* A number, or "-" for none (NAN). */
void target_table_read(const char *path, double max_tilt, double reach, struct target_table *tab)
{
	struct tsv t;
	int i;
	tsv_open(&t, path);
	if (!t.nhead || strcmp(t.head[0], "label"))
		tsv_die(&t, "not a target table (header label tilt_deg azimuth_deg width_deg tangent_deg)");
	tab->n = 0;
	while (tsv_row(&t)) {
		double lab, tilt, az, w, tg, lo, hi;
		struct flake_target *q = tab->t + tab->n;
		if (t.nf > 5)
			tsv_die(&t, "more than 5 fields");
		lab = tsv_num(&t, 0, 0), tilt = tsv_num(&t, 1, 0), az = tsv_num(&t, 2, 0);
		w = tsv_num(&t, 3, 1), tg = tsv_num(&t, 4, 1);
		if (lab != floor(lab) || lab < 0 || lab > 255)
			tsv_die(&t, "label %g is not an integer in 0..255", lab);
		for (i = 0; i < tab->n; i++)
			if (tab->label[i] == (int)lab)
				tsv_die(&t, "label %d appears twice", (int)lab);
		if (!(tilt >= 0 && tilt <= max_tilt))
			tsv_die(&t, "tilt %g degrees is outside [0, %g] (--max-tilt)", tilt, max_tilt);
		target_width_range(tilt, reach, !isnan(tg), &lo, &hi);
		if (!isnan(w) && (w < lo - 1e-6 || w > hi + 1e-6))
			tsv_die(&t, "lobe width %g degrees is out of reach at tilt %g (%.2f to %.2f)", w, tilt, lo, hi);
		tilt *= M_PI / 180, az *= M_PI / 180;
		q->n[0] = sin(tilt) * cos(az), q->n[1] = sin(tilt) * sin(az), q->n[2] = cos(tilt);
		q->width = isnan(w) ? 0 : w;
		q->aniso = !isnan(tg);
		q->phi = isnan(tg) ? 0 : tg * M_PI / 180;
		tab->label[tab->n++] = (int)lab;
	}
	tsv_close(&t);
	if (!tab->n)
		die("%s: no targets", path);
}

static float *read_image(const char *path, int *w, int *h, int *ch)
{
	float *px;
	char err[256];
	if (image_read(path, w, h, ch, &px, err, sizeof err) < 0)
		die("%s: %s", path, err);
	return px;
}

static float *read_same_size(const char *path, const struct target_image *im, int *ch)
{
	int w, h;
	float *px = read_image(path, &w, &h, ch);
	if (w != im->w || h != im->h)
		die("%s: %d x %d, the normals are %d x %d", path, w, h, im->w, im->h);
	return px;
}

/* Per-pixel targets from a bump map (central differences of channel 0, bump = its
 * range in pixels) or a normal map (RGB = (n + 1) / 2), a spread map (0 the
 * narrowest lobe, 1 the widest the model reaches at the pixel's tilt) and a tangent
 * map (RG = (t + 1) / 2; shorter than 0.25: no anisotropy). */
void target_maps_read(const char *height, const char *normals, const char *spread, const char *tangent,
                                double bump, double max_tilt, double reach, struct target_image *im)
{
	const char *src = height ? height : normals;
	int ch, sch = 0, tch = 0, x, y;
	float *px = read_image(src, &im->w, &im->h, &ch), *sp = NULL, *tg = NULL;
	if (normals && ch < 3)
		die("%s: a normal map needs three channels", normals);
	if (spread)
		sp = read_same_size(spread, im, &sch);
	if (tangent && (tg = read_same_size(tangent, im, &tch)) && tch < 2)
		die("%s: a tangent map needs two channels", tangent);
	im->f = xmalloc((size_t)TARGET_FEATURES * im->w * im->h * sizeof *im->f);
	for (y = 0; y < im->h; y++)
		for (x = 0; x < im->w; x++) {
			size_t i = (size_t)y * im->w + x;
			struct flake_target t;
			double *n = t.n, l, lo, hi;
			if (height) {
				int xl = x > 0 ? x - 1 : x, xr = x + 1 < im->w ? x + 1 : x, yu = y > 0 ? y - 1 : y, yd = y + 1 < im->h ? y + 1 : y;
				double dx = (px[((size_t)y * im->w + xr) * ch] - px[((size_t)y * im->w + xl) * ch]) / (xr - xl ? xr - xl : 1);
				double dy = (px[((size_t)yd * im->w + x) * ch] - px[((size_t)yu * im->w + x) * ch]) / (yd - yu ? yd - yu : 1);
				n[0] = -bump * dx, n[1] = bump * dy, n[2] = 1;
			} else {
				const float *q = px + i * ch;
				n[0] = 2 * q[0] - 1, n[1] = 2 * q[1] - 1, n[2] = 2 * q[2] - 1;
				if (!(n[2] > 0))
					die("%s: pixel (%d, %d): the normal points below the surface", normals, x, y);
			}
			l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
			n[0] /= l, n[1] /= l, n[2] /= l;
			if (target_tilt_deg(n) > max_tilt)
				die("%s: pixel (%d, %d): tilt %.1f degrees is beyond --max-tilt %g%s", src, x, y,
				    target_tilt_deg(n), max_tilt, height ? " (lower --bump)" : "");
			t.width = 0, t.aniso = 0, t.phi = 0;
			if (tg) {
				double a = 2 * tg[i * tch] - 1, b = 2 * tg[i * tch + 1] - 1;
				t.aniso = hypot(a, b) >= 0.25;
				t.phi = atan2(b, a);
			}
			if (sp) {
				double v = fmin(fmax(sp[i * sch], 0), 1);
				target_width_range(target_tilt_deg(n), reach, t.aniso, &lo, &hi);
				t.width = lo + v * (hi - lo);
			}
			target_feature(&t, reach, im->f + i * TARGET_FEATURES);
		}
	free(px), free(sp), free(tg);
}

/* A label image (grey levels k / 255 name the table's labels) and its table: one
 * target per label used, in the table's order. Returns their number. */
int target_labels_read(const char *labels, const char *table, double max_tilt, double reach,
                               struct target_image *im, int **label, struct flake_target *tg)
{
	static struct target_table tab;
	int ch, x, y, row[256], nt = 0, k;
	float *px = read_image(labels, &im->w, &im->h, &ch);
	size_t n = (size_t)im->w * im->h;
	target_table_read(table, max_tilt, reach, &tab);
	for (k = 0; k < 256; k++)
		row[k] = -1;
	for (k = 0; k < tab.n; k++)
		row[tab.label[k]] = k;
	*label = xmalloc(n * sizeof **label);
	for (y = 0; y < im->h; y++)
		for (x = 0; x < im->w; x++) {
			double v = px[((size_t)y * im->w + x) * ch] * 255;
			long lab = lround(v);
			if (fabs(v - lab) > 0.02 || lab < 0 || lab > 255)
				die("%s: pixel (%d, %d): %g is not a label (grey levels k / 255)", labels, x, y, v / 255);
			if (row[lab] < 0)
				die("%s: pixel (%d, %d): label %ld is not in %s", labels, x, y, lab, table);
			(*label)[(size_t)y * im->w + x] = row[lab];
		}
	/* number the used labels in table order */
	{
		int used[256] = {0}, idx[256];
		for (size_t i = 0; i < n; i++)
			used[(*label)[i]] = 1;
		for (k = 0; k < tab.n; k++)
			if (used[k])
				idx[k] = nt, tg[nt++] = tab.t[k];
		for (size_t i = 0; i < n; i++)
			(*label)[i] = idx[(*label)[i]];
	}
	free(px);
	return nt;
}
