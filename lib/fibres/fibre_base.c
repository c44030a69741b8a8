/* fibre_base.c: is the base printable? The base layout's thin-plate map need not
 * be one-to-one (thesis 4.4.3): where its Jacobian changes sign the base folds
 * over itself and fibres from the two sheets cross; and where fibres start closer
 * than the cladding gap plus the printer's smallest core, no core fits between
 * their claddings. Both are found here, with where and how much, before the
 * meshing fails on them as crossing cores. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "util.h"

/* d(u, v)/d(x, y) of the base map at (x, y) */
static double jacobian(const struct fibre_field *F, double x, double y)
{
	double hx[TPS_COEF], hy[TPS_COEF], J[2][2] = {{0, 0}, {0, 0}};
	tps_basis_grad(&F->tps, x, y, hx, hy);
	for (int f = 0; f < 2; f++)
		for (int i = 0; i < TPS_COEF; i++)
			J[f][0] += F->alpha[f][i] * hx[i], J[f][1] += F->alpha[f][i] * hy[i];
	return J[0][0] * J[1][1] - J[0][1] * J[1][0];
}

void fibre_base_check(const struct fibre_field *F, const struct fibre *fib, int nf, const int *ij, double min_spacing,
                      struct base_check *b)
{
	enum { G = 200 };
	double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
	long pos = 0, neg = 0;
	memset(b, 0, sizeof *b);
	b->min_spacing = INFINITY;
	for (int i = 0; i < nf; i++)
		if (fib[i].connected)
			for (int d = 0; d < 2; d++)
				lo[d] = fmin(lo[d], fib[i].base[d]), hi[d] = fmax(hi[d], fib[i].base[d]);
	if (!(hi[0] > lo[0] && hi[1] > lo[1]))
		return;
	/* folds: the Jacobian's sign over the fibres' base rectangle; the sheet of
	 * the majority is the base, the other the fold */
	double cell = (hi[0] - lo[0]) * (hi[1] - lo[1]) / ((double)G * G), worst = 0;
	double *det = xmalloc(sizeof(double[G][G]));
	for (int j = 0; j < G; j++)
		for (int i = 0; i < G; i++) {
			double d = jacobian(F, lo[0] + (i + 0.5) * (hi[0] - lo[0]) / G, lo[1] + (j + 0.5) * (hi[1] - lo[1]) / G);
			det[j * G + i] = d;
			pos += d > 0, neg += d < 0;
		}
	double fold = pos >= neg ? -1 : 1;
	for (int j = 0; j < G; j++)
		for (int i = 0; i < G; i++) {
			double d = det[j * G + i] * fold;   /* > 0 on the fold */
			if (d < 0)
				continue;
			b->folded_mm2 += cell;
			b->fold_cells++;
			if (d >= worst)
				worst = d, b->fold_at[0] = lo[0] + (i + 0.5) * (hi[0] - lo[0]) / G,
				b->fold_at[1] = lo[1] + (j + 0.5) * (hi[1] - lo[1]) / G;
		}
	free(det);
	fibre_base_spacing(fib, nf, ij, min_spacing, b);
}

void fibre_base_spacing(const struct fibre *fib, int nf, const int *ij, double min_spacing, struct base_check *b)
{
	int *nb = xmalloc((size_t)(nf > 0 ? nf : 1) * 6 * sizeof *nb);
	fibre_neighbours(ij, nf, nb);
	b->crammed = 0;
	b->min_spacing = INFINITY;
	for (int i = 0; i < nf; i++) {
		int crammed = 0;
		if (!fibre_printed(&fib[i]))
			continue;
		for (int k = 0; k < 6; k++) {
			int q = nb[6 * i + k];
			if (q < 0 || !fibre_printed(&fib[q]))
				continue;
			double d = hypot(fib[q].base[0] - fib[i].base[0], fib[q].base[1] - fib[i].base[1]);
			crammed |= d < min_spacing;
			if (d < b->min_spacing)
				b->min_spacing = d, b->min_at[0] = 0.5 * (fib[q].base[0] + fib[i].base[0]),
				b->min_at[1] = 0.5 * (fib[q].base[1] + fib[i].base[1]);
		}
		b->crammed += crammed;
	}
	free(nb);
}
