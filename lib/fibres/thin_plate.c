/* thin_plate.c: the base layout's basis (thesis 4.4.3): thin-plate radial functions
 * r^2 log r on a TPS_N x TPS_N grid of centres plus the affine terms, and its
 * inversion from (u, v) back to a base position. Distances are divided by the base
 * rectangle's diagonal L so the basis does not depend on the model's units. */
#include <math.h>

#include "route.h"

void tps_init(struct tps *t, const double lo[2], const double hi[2])
{
	for (int k = 0; k < 2; k++)
		t->lo[k] = lo[k], t->hi[k] = hi[k];
	t->L = hypot(hi[0] - lo[0], hi[1] - lo[1]);
	for (int j = 0; j < TPS_N; j++)
		for (int i = 0; i < TPS_N; i++) {
			t->c[j * TPS_N + i][0] = lo[0] + (hi[0] - lo[0]) * i / (TPS_N - 1);
			t->c[j * TPS_N + i][1] = lo[1] + (hi[1] - lo[1]) * j / (TPS_N - 1);
		}
}

void tps_basis(const struct tps *t, double x, double y, double *h)
{
	for (int i = 0; i < TPS_N * TPS_N; i++) {
		double dx = (x - t->c[i][0]) / t->L, dy = (y - t->c[i][1]) / t->L, r2 = dx * dx + dy * dy;
		h[i] = r2 > 0 ? 0.5 * r2 * log(r2) : 0;       /* r^2 log r */
	}
	h[TPS_N * TPS_N] = 1;
	h[TPS_N * TPS_N + 1] = (x - 0.5 * (t->lo[0] + t->hi[0])) / t->L;
	h[TPS_N * TPS_N + 2] = (y - 0.5 * (t->lo[1] + t->hi[1])) / t->L;
}

void tps_basis_grad(const struct tps *t, double x, double y, double *hx, double *hy)
{
	for (int i = 0; i < TPS_N * TPS_N; i++) {
		double dx = (x - t->c[i][0]) / t->L, dy = (y - t->c[i][1]) / t->L, r2 = dx * dx + dy * dy;
		/* d/dx (r^2 log r) = x (2 log r + 1) = dx (log r2 + 1), over L */
		double g = r2 > 0 ? log(r2) + 1 : 0;
		hx[i] = dx * g / t->L;
		hy[i] = dy * g / t->L;
	}
	hx[TPS_N * TPS_N] = hy[TPS_N * TPS_N] = 0;
	hx[TPS_N * TPS_N + 1] = 1 / t->L, hy[TPS_N * TPS_N + 1] = 0;
	hx[TPS_N * TPS_N + 2] = 0, hy[TPS_N * TPS_N + 2] = 1 / t->L;
}

static double dot(const double *a, const double *b)
{
	double s = 0;
	for (int i = 0; i < TPS_COEF; i++)
		s += a[i] * b[i];
	return s;
}

int tps_invert(const struct tps *t, const double *au, const double *av, const double target[2],
               const double prefer[2], double xy[2])
{
	const int S = 7;        /* S x S starts: the map need not be a bijection */
	double best = INFINITY, span = t->L * 1e-9;
	int found = -1;
	for (int s = 0; s < S * S; s++) {
		double x = t->lo[0] + (t->hi[0] - t->lo[0]) * (s % S) / (S - 1);
		double y = t->lo[1] + (t->hi[1] - t->lo[1]) * (s / S) / (S - 1);
		if (s == S * S - 1)
			x = prefer[0], y = prefer[1];
		for (int it = 0; it < 50; it++) {
			double h[TPS_COEF], hx[TPS_COEF], hy[TPS_COEF];
			tps_basis(t, x, y, h);
			tps_basis_grad(t, x, y, hx, hy);
			double ru = dot(au, h) - target[0], rv = dot(av, h) - target[1];
			double J00 = dot(au, hx), J01 = dot(au, hy), J10 = dot(av, hx), J11 = dot(av, hy);
			double det = J00 * J11 - J01 * J10;
			if (fabs(det) < 1e-300)
				break;
			double dx = (J11 * ru - J01 * rv) / det, dy = (-J10 * ru + J00 * rv) / det;
			/* damped: never jump more than a tenth of the base at once */
			double l = hypot(dx, dy), cap = 0.1 * t->L;
			if (l > cap)
				dx *= cap / l, dy *= cap / l;
			x -= dx, y -= dy;
			if (l < span) {
				tps_basis(t, x, y, h);
				if (fabs(dot(au, h) - target[0]) + fabs(dot(av, h) - target[1]) < 1e-9) {
					double pad = 1e-6 * t->L;
					if (x >= t->lo[0] - pad && x <= t->hi[0] + pad && y >= t->lo[1] - pad &&
					    y <= t->hi[1] + pad) {
						double d = hypot(x - prefer[0], y - prefer[1]);
						if (d < best - 1e-9 * t->L)
							best = d, xy[0] = x, xy[1] = y, found = 0;
					}
				}
				break;
			}
		}
	}
	return found;
}
