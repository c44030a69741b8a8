/* simplex_qp.c: the active-set method. Each iteration solves the equality-
 * constrained problem on the free variables through its KKT system. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linsolve.h"
#include "simplex_qp.h"
#include "util.h"

int simplex_qp(int n, const double *H, const double *g, const double *x, double *d)
{
	unsigned char *act = xcalloc((size_t)n, 1);
	int *fr = xmalloc((size_t)n * sizeof *fr), it, i, j, nf, ret = -1;
	double *K = xmalloc((size_t)(n + 1) * (n + 1) * sizeof *K), *rhs = xmalloc((size_t)(n + 1) * sizeof *rhs);
	double *cand = xmalloc((size_t)n * sizeof *cand);
	for (i = 0; i < n; i++) {
		d[i] = 0;
		act[i] = x[i] <= 0;
	}
	for (it = 0; it < 4 * n + 10; it++) {
		double mu, fixsum = 0, alpha = 1;
		int block = -1;
		for (nf = 0, i = 0; i < n; i++)
			if (!act[i])
				fr[nf++] = i;
		if (!nf)
			goto out;
		/* KKT on the free set: H_FF d_F + mu 1 = -(g_F + H_FA d_A), 1.d_F = -1.d_A */
		for (i = 0; i < nf; i++) {
			double r = -g[fr[i]];
			for (j = 0; j < n; j++)
				if (act[j])
					r -= H[fr[i] * n + j] * (-x[j]);
			rhs[i] = r;
			for (j = 0; j < nf; j++)
				K[i * (nf + 1) + j] = H[fr[i] * n + fr[j]];
			K[i * (nf + 1) + nf] = 1;
			K[nf * (nf + 1) + i] = 1;
		}
		K[nf * (nf + 1) + nf] = 0;
		for (j = 0; j < n; j++)
			if (act[j])
				fixsum += -x[j];
		rhs[nf] = -fixsum;
		if (linsolve(K, rhs, nf + 1, 0) < 0)
			goto out;
		mu = rhs[nf];
		for (i = 0; i < n; i++)
			cand[i] = act[i] ? -x[i] : 0;
		for (i = 0; i < nf; i++)
			cand[fr[i]] = rhs[i];
		/* the longest step towards the candidate that stays feasible */
		for (i = 0; i < nf; i++) {
			int v = fr[i];
			if (x[v] + cand[v] < 0) {
				double a = (x[v] + d[v]) / (d[v] - cand[v]);
				if (a < alpha)
					alpha = a, block = v;
			}
		}
		for (i = 0; i < n; i++)
			d[i] += alpha * (cand[i] - d[i]);
		if (block >= 0) {
			act[block] = 1;
			d[block] = -x[block];
			continue;
		}
		/* feasible optimum of this face: release the worst bound with a negative
		 * multiplier, if any */
		{
			int worst = -1;
			double wl = -1e-14;
			for (i = 0; i < n; i++) {
				double l;
				if (!act[i])
					continue;
				l = g[i] + mu;
				for (j = 0; j < n; j++)
					l += H[i * n + j] * d[j];
				if (l < wl)
					wl = l, worst = i;
			}
			if (worst < 0) {
				ret = it + 1;
				goto out;
			}
			act[worst] = 0;
		}
	}
	ret = it;
out:
	free(act);
	free(fr);
	free(K);
	free(rhs);
	free(cand);
	return ret;
}
