/* target_cells.c: see target_cells.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dither.h"
#include "kmeans.h"
#include "lobe_inverse.h"
#include "target_cells.h"
#include "util.h"

static int cells_across(int n, int k) { return (n + k - 1) / k; }

void target_cells(const struct target_image *im, int k, struct target_image *cells, struct cell_detail *d)
{
	int cw = cells_across(im->w, k), ch = cells_across(im->h, k), cx, cy, x, y, j;
	memset(d, 0, sizeof *d);
	cells->w = cw, cells->h = ch;
	cells->f = xcalloc((size_t)cw * ch * TARGET_FEATURES, sizeof *cells->f);
	for (cy = 0; cy < ch; cy++)
		for (cx = 0; cx < cw; cx++) {
			double *m = cells->f + ((size_t)cy * cw + cx) * TARGET_FEATURES, l, worst = 0;
			int n = 0, wx = 0, wy = 0;
			for (y = cy * k; y < im->h && y < (cy + 1) * k; y++)
				for (x = cx * k; x < im->w && x < (cx + 1) * k; x++, n++)
					for (j = 0; j < TARGET_FEATURES; j++)
						m[j] += im->f[((size_t)y * im->w + x) * TARGET_FEATURES + j];
			for (j = 0; j < TARGET_FEATURES; j++)
				m[j] /= n;
			/* the features' first three are the unit normal */
			l = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
			for (y = cy * k; y < im->h && y < (cy + 1) * k; y++)
				for (x = cx * k; x < im->w && x < (cx + 1) * k; x++) {
					const double *f = im->f + ((size_t)y * im->w + x) * TARGET_FEATURES;
					double c = (f[0] * m[0] + f[1] * m[1] + f[2] * m[2]) / l, a = acos(fmax(-1, fmin(1, c))) * 180 / M_PI;
					if (a > worst)
						worst = a, wx = x, wy = y;
				}
			d->cells++;
			if (worst > CELL_DETAIL_DEG)
				d->detailed++;
			if (worst > d->worst_deg)
				d->worst_deg = worst, d->x = wx, d->y = wy;
		}
}

void cells_expand(const int *cell_label, int k, int w, int h, int *label)
{
	int x, y, cw = cells_across(w, k);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++)
			label[(size_t)y * w + x] = cell_label[(size_t)(y / k) * cw + x / k];
}

/* Runs of one label shorter than k along a row (dx = 1) or a column, not touching
 * the image's edge: regions narrower than the printable pitch. */
static void short_runs(const int *label, int w, int h, int k, int by_rows, struct cell_detail *d)
{
	int a, b, na = by_rows ? h : w, nb = by_rows ? w : h;
	for (a = 0; a < na; a++)
		for (b = 0; b < nb;) {
			int e = b;
#define AT(i) label[by_rows ? (size_t)a * w + (i) : (size_t)(i) * w + a]
			while (e < nb && AT(e) == AT(b))
				e++;
#undef AT
			if (b > 0 && e < nb && e - b < k) {
				if (!d->detailed)
					d->x = by_rows ? b : a, d->y = by_rows ? a : b;
				d->detailed += e - b;
			}
			b = e;
		}
}

void labels_detail(const int *label, int w, int h, int k, struct cell_detail *d)
{
	memset(d, 0, sizeof *d);
	d->cells = (long)w * h;
	short_runs(label, w, h, k, 1, d);
	short_runs(label, w, h, k, 0, d);
}

static void feature_at(const void *ctx, size_t i, double *f)
{
	memcpy(f, ((const struct target_image *)ctx)->f + TARGET_FEATURES * i, TARGET_FEATURES * sizeof *f);
}

int target_cells_plan(const struct target_image *im, int k, int levels, int dither, double level, int *label,
                      struct flake_target *tg, struct cell_detail *d)
{
	struct target_image cells;
	size_t n;
	double *centre;
	int *cell_label, nt, j;
	target_cells(im, k, &cells, d);
	n = (size_t)cells.w * cells.h;
	nt = levels < (int)n ? levels : (int)n;
	cell_label = xmalloc(n * sizeof *cell_label);
	centre = xmalloc((size_t)nt * TARGET_FEATURES * sizeof *centre);
	kmeans(feature_at, &cells, n, TARGET_FEATURES, nt, 1, 50, 50000, cell_label, centre);
	if (dither)
		dither_nearest(cells.w, cells.h, TARGET_FEATURES, cells.f, centre, nt, cell_label);
	cells_expand(cell_label, k, im->w, im->h, label);
	for (j = 0; j < nt; j++)
		target_from_feature(centre + (size_t)j * TARGET_FEATURES, level, tg + j);
	free(centre);
	free(cell_label);
	free(cells.f);
	return nt;
}
