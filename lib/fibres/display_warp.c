/* display_warp.c: bucket grids over the fibres' base positions and (u, v), and the
 * point-in-hexagon test that decides whether a projector pixel enters a core. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"
#include "display_warp.h"

static void buckets(const double *pts, int stride, int n, double lo[2], double hi[2], double *cell, int *bw, int *bh,
                    int **start, int **list)
{
	lo[0] = lo[1] = INFINITY, hi[0] = hi[1] = -INFINITY;
	for (int i = 0; i < n; i++)
		for (int d = 0; d < 2; d++)
			lo[d] = fmin(lo[d], pts[stride * i + d]), hi[d] = fmax(hi[d], pts[stride * i + d]);
	/* about one fibre per bucket */
	*cell = fmax(sqrt((hi[0] - lo[0]) * (hi[1] - lo[1]) / (n > 0 ? n : 1)), 1e-9);
	*bw = (int)((hi[0] - lo[0]) / *cell) + 1, *bh = (int)((hi[1] - lo[1]) / *cell) + 1;
	*start = xcalloc((size_t)*bw * *bh + 1, sizeof **start);
	*list = xmalloc((size_t)(n > 0 ? n : 1) * sizeof **list);
	int *pos = xmalloc(((size_t)*bw * *bh + 1) * sizeof *pos);
	for (int i = 0; i < n; i++)
		(*start)[(int)((pts[stride * i + 1] - lo[1]) / *cell) * *bw + (int)((pts[stride * i] - lo[0]) / *cell) + 1]++;
	for (int b = 1; b <= *bw * *bh; b++)
		(*start)[b] += (*start)[b - 1];
	memcpy(pos, *start, ((size_t)*bw * *bh + 1) * sizeof *pos);
	for (int i = 0; i < n; i++)
		(*list)[pos[(int)((pts[stride * i + 1] - lo[1]) / *cell) * *bw + (int)((pts[stride * i] - lo[0]) / *cell)]++] = i;
	free(pos);
}

void warp_init(struct warp *w, struct warp_fibre *f, int n)
{
	double *b = xmalloc((size_t)(n > 0 ? n : 1) * 4 * sizeof *b);
	memset(w, 0, sizeof *w);
	w->f = f, w->n = n;
	for (int i = 0; i < n; i++)
		b[4 * i] = f[i].base[0], b[4 * i + 1] = f[i].base[1], b[4 * i + 2] = f[i].uv[0], b[4 * i + 3] = f[i].uv[1];
	buckets(b, 4, n, w->lo, w->hi, &w->cell, &w->bw, &w->bh, &w->start, &w->list);
	buckets(b + 2, 4, n, w->ulo, w->uhi, &w->ucell, &w->uw, &w->uh, &w->ustart, &w->ulist);
	free(b);
}

void warp_free(struct warp *w)
{
	free(w->start), free(w->list), free(w->ustart), free(w->ulist);
}

static int inside(const struct warp_fibre *f, double x, double y)
{
	/* the section runs counter-clockwise about the fibre, which leaves the base
	 * along +z: counter-clockwise in (x, y) */
	for (int k = 0; k < 6; k++) {
		const double *a = f->hex[k], *b = f->hex[(k + 1) % 6];
		if ((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) < 0)
			return 0;
	}
	return 1;
}

int warp_at_base(const struct warp *w, double x, double y)
{
	int bi = (int)floor((x - w->lo[0]) / w->cell), bj = (int)floor((y - w->lo[1]) / w->cell);
	/* a core is narrower than the spacing: the 5 x 5 buckets around hold it */
	for (int dj = -2; dj <= 2; dj++)
		for (int di = -2; di <= 2; di++) {
			int i = bi + di, j = bj + dj;
			if (i < 0 || j < 0 || i >= w->bw || j >= w->bh)
				continue;
			for (int k = w->start[j * w->bw + i]; k < w->start[j * w->bw + i + 1]; k++)
				if (inside(&w->f[w->list[k]], x, y))
					return w->list[k];
		}
	return -1;
}

int warp_at_uv(const struct warp *w, double u, double v, double reach)
{
	int r = (int)ceil(reach / w->ucell), bi = (int)floor((u - w->ulo[0]) / w->ucell), bj = (int)floor((v - w->ulo[1]) / w->ucell);
	int best = -1;
	double bd = reach * reach;
	for (int j = bj - r; j <= bj + r; j++)
		for (int i = bi - r; i <= bi + r; i++) {
			if (i < 0 || j < 0 || i >= w->uw || j >= w->uh)
				continue;
			for (int k = w->ustart[j * w->uw + i]; k < w->ustart[j * w->uw + i + 1]; k++) {
				const struct warp_fibre *f = &w->f[w->ulist[k]];
				double d = (f->uv[0] - u) * (f->uv[0] - u) + (f->uv[1] - v) * (f->uv[1] - v);
				if (d < bd || (d == bd && w->ulist[k] < best))
					bd = d, best = w->ulist[k];
			}
		}
	return best;
}

void warp_sample(const float *img, int W, int H, int nch, double x, double y, float *out)
{
	double fx = fmin(fmax(x - 0.5, 0), W - 1), fy = fmin(fmax(y - 0.5, 0), H - 1);
	int x0 = (int)fx, y0 = (int)fy, x1 = x0 + 1 < W ? x0 + 1 : x0, y1 = y0 + 1 < H ? y0 + 1 : y0;
	double tx = fx - x0, ty = fy - y0;
	for (int c = 0; c < nch; c++)
		out[c] = (float)((1 - ty) * ((1 - tx) * img[((size_t)y0 * W + x0) * nch + c] + tx * img[((size_t)y0 * W + x1) * nch + c]) +
		                 ty * ((1 - tx) * img[((size_t)y1 * W + x0) * nch + c] + tx * img[((size_t)y1 * W + x1) * nch + c]));
}
