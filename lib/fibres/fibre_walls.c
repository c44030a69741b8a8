/* fibre_walls.c: sections kept inside the display solid's walls. A fibre at the
 * bundle's edge has no neighbour outwards, so its section there is mirrored from
 * the inner side and can reach past the wall that the cladding's side is cut
 * from: the core would stand proud of the print. The walls are vertical, so the
 * test is on the shadow polygon in (x, y). */
#include <math.h>

#include "fibre.h"

double polygon_edge_distance(const double *poly, int n, double x, double y)
{
	double best = INFINITY;
	for (int i = 0, j = n - 1; i < n; j = i++) {
		const double *a = poly + 2 * j, *b = poly + 2 * i;
		double dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy, t = 0;
		if (l2 > 0)
			t = fmin(fmax(((x - a[0]) * dx + (y - a[1]) * dy) / l2, 0), 1);
		best = fmin(best, hypot(x - a[0] - t * dx, y - a[1] - t * dy));
	}
	return best;
}

static int clear_of_wall(const double *poly, int n, double x, double y, double margin)
{
	return polygon_inside(poly, n, x, y) && polygon_edge_distance(poly, n, x, y) >= margin;
}

long fibre_sections_inside(struct fibre *fib, int nf, const double *poly, int n, double margin)
{
	long pulled = 0;
	#pragma omp parallel for schedule(dynamic, 16) reduction(+ : pulled)
	for (int i = 0; i < nf; i++) {
		struct fibre *f = &fib[i];
		if (!f->connected || !f->sec)
			continue;
		for (int j = 0; j < f->n; j++) {
			const double *p = f->p + 3 * j;
			double *sv = f->sec + 18 * j, R = 0, d, fmin_k = 1;
			if (!polygon_inside(poly, n, p[0], p[1]))
				continue;   /* a fibre outside the shadow: the cladding refuses those */
			for (int k = 0; k < 6; k++)
				R = fmax(R, hypot(sv[3 * k] - p[0], sv[3 * k + 1] - p[1]));
			d = polygon_edge_distance(poly, n, p[0], p[1]);
			if (R + margin <= d)
				continue;
			for (int k = 0; k < 6; k++) {
				double s = 1, *v = sv + 3 * k, o[3] = {v[0] - p[0], v[1] - p[1], v[2] - p[2]};
				/* towards the fibre, in steps of a twentieth, until clear */
				while (s > 0.05 && !clear_of_wall(poly, n, p[0] + s * o[0], p[1] + s * o[1], margin))
					s -= 0.05;
				if (s < 1) {
					for (int c = 0; c < 3; c++)
						v[c] = p[c] + s * o[c];
					fmin_k = fmin(fmin_k, s);
				}
			}
			if (fmin_k < 1) {
				f->core[j] *= fmin_k;
				pulled++;
			}
		}
	}
	return pulled;
}
