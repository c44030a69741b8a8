/* dither.c: Floyd-Steinberg in feature space. Serpentine rows keep the error from
 * drifting one way across the image. */
#include <stdlib.h>
#include <string.h>

#include "dither.h"
#include "kmeans.h"
#include "util.h"

void dither_nearest(int w, int h, int d, const double *feat, const double *centre, int k, int *label)
{
	/* error rows padded by one pixel each side */
	double *cur = xcalloc((size_t)(w + 2) * d, sizeof *cur), *nxt = xcalloc((size_t)(w + 2) * d, sizeof *nxt);
	double *f = xmalloc((size_t)d * sizeof *f), *tmp;
	int x, y, j, i, dir;
	for (y = 0; y < h; y++) {
		dir = y % 2 ? -1 : 1;
		memset(nxt, 0, (size_t)(w + 2) * d * sizeof *nxt);
		for (i = 0; i < w; i++) {
			x = dir > 0 ? i : w - 1 - i;
			double *e = cur + (size_t)(x + 1) * d;
			const double *c;
			int best;
			for (j = 0; j < d; j++)
				f[j] = feat[((size_t)y * w + x) * d + j] + e[j];
			best = kmeans_nearest(centre, k, d, f, NULL);
			label[(size_t)y * w + x] = best;
			c = centre + (size_t)best * d;
			for (j = 0; j < d; j++) {
				double r = f[j] - c[j];
				cur[(size_t)(x + 1 + dir) * d + j] += r * 7 / 16;
				nxt[(size_t)(x + 1 - dir) * d + j] += r * 3 / 16;
				nxt[(size_t)(x + 1) * d + j] += r * 5 / 16;
				nxt[(size_t)(x + 1 + dir) * d + j] += r * 1 / 16;
			}
		}
		tmp = cur, cur = nxt, nxt = tmp;
	}
	free(cur), free(nxt), free(f);
}
