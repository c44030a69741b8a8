/* simplex_qp.c: the active-set method. Each iteration solves the equality-
 * constrained problem on the free variables through its KKT system, by a Cholesky
 * factor of the free block kept up to date as variables are bound and released. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linsolve.h"
#include "simplex_qp.h"
#include "vec4.h"
#include "util.h"

/* The method runs in the variants of vec4.h, its helpers inlined: its inner products
 * are short, and a call into a separately cloned one cost more than the product */
#define INLINE static inline __attribute__((always_inline))

/* The Cholesky form. L (nf x nf, lower, row stride n) factors H_FF for the free
 * variables fr[0..nf) in the order they joined; a variable that becomes bound is
 * deleted from L by Givens rotations and one released is appended, so an iteration
 * costs O(nf^2) instead of the O(nf^3) of a new elimination. The KKT system
 * H_FF d_F + mu 1 = r, 1.d_F = c is solved through y = H_FF^-1 r, z = H_FF^-1 1. */
INLINE int chol_append(double *L, int n, int nf, const double *H, const int *fr, int v)
{
	double *row = L + (size_t)nf * n, s;
	int j;
	for (j = 0; j < nf; j++) {
		s = H[(size_t)v * n + fr[j]] - dot_v4(row, L + (size_t)j * n, j);
		row[j] = s / L[(size_t)j * n + j];
	}
	s = H[(size_t)v * n + v] - dot_v4(row, row, nf);
	/* a pivot lost to rounding against the diagonal means the block is not
	 * numerically positive definite: let elimination with pivoting take over */
	if (!(s > 1e-13 * H[(size_t)v * n + v]))
		return -1;
	row[nf] = sqrt(s);
	return 0;
}

INLINE void chol_delete(double *L, int n, int nf, int q)
{
	int i, j;
	for (i = q; i + 1 < nf; i++)
		memcpy(L + (size_t)i * n, L + (size_t)(i + 1) * n, (size_t)(i + 2) * sizeof *L);
	/* rows q.. now carry one entry right of the diagonal: rotate it away */
	for (j = q; j + 1 < nf; j++) {
		double a = L[(size_t)j * n + j], b = L[(size_t)j * n + j + 1], r = hypot(a, b), c = a / r, sn = b / r;
		for (i = j; i + 1 < nf; i++) {
			double u = L[(size_t)i * n + j], w = L[(size_t)i * n + j + 1];
			L[(size_t)i * n + j] = c * u + sn * w;
			L[(size_t)i * n + j + 1] = -sn * u + c * w;
		}
	}
}

/* L L^T y = y and L L^T z = z together; both sweeps read L by rows (the backward
 * one subtracts each solved entry from those above it), so the factor streams
 * through once per sweep */
INLINE void chol_solve2(const double *L, int n, int nf, double *restrict y, double *restrict z,
                        double *restrict inv)
{
	int i;
	/* reciprocals first: each sweep's divisions would lie on its chain of dependences */
	for (i = 0; i < nf; i++)
		inv[i] = 1 / L[(size_t)i * n + i];
	for (i = 0; i < nf; i++) {
		const double *r = L + (size_t)i * n;
		y[i] = (y[i] - dot_v4(r, y, i)) * inv[i], z[i] = (z[i] - dot_v4(r, z, i)) * inv[i];
	}
	for (i = nf - 1; i >= 0; i--) {
		const double *r = L + (size_t)i * n;
		double yi = y[i] *= inv[i], zi = z[i] *= inv[i];
		axpy_v4(y, -yi, r, i);
		axpy_v4(z, -zi, r, i);
	}
}

/* The KKT system of the free set by elimination with pivoting: the fallback when
 * the free block is not numerically positive definite. y gets d_F; returns mu. */
static int kkt_lu(int n, const double *H, const int *fr, int nf, double c, double *K, double *y, double *mu)
{
	int i, j;
	for (i = 0; i < nf; i++) {
		for (j = 0; j < nf; j++)
			K[i * (nf + 1) + j] = H[(size_t)fr[i] * n + fr[j]];
		K[i * (nf + 1) + nf] = 1;
		K[nf * (nf + 1) + i] = 1;
	}
	K[nf * (nf + 1) + nf] = 0;
	y[nf] = c;
	if (linsolve(K, y, nf + 1, 0) < 0)
		return -1;
	*mu = y[nf];
	return 0;
}

INLINE int simplex_qp_body(int n, const double *H, const double *g, const double *x, double *d, double *mu_out)
{
	/* one block: a Newton step solves this a few times per pixel */
	double *L = xmalloc(((size_t)n * (n + 6) + 1) * sizeof *L + (size_t)n * (3 * sizeof(int) + 1));
	double *y = L + (size_t)n * (n + 1), *z = y + n + 1, *cand = z + n, *inv = cand + n, *hd = inv + n, *K = NULL;
	int *fr = (int *)(hd + n), *nz = fr + n, *px = nz + n, npx = 0, it, i, j, na, nf = 0, ret = -1, chol = 1, bulk = 2;
	unsigned char *act = (unsigned char *)(px + n);
	for (i = 0; i < n; i++) {
		d[i] = 0;
		if (x[i] != 0)
			px[npx++] = i;
		act[i] = x[i] <= 0;
		if (!act[i]) {
			if (chol && chol_append(L, n, nf, H, fr, i) < 0)
				chol = 0;
			fr[nf++] = i;
		}
	}
	for (it = 0; it < 4 * n + 10; it++) {
		double mu, c = 0, alpha = 1;
		int block = -1;
		if (!nf)
			goto out;
		/* KKT on the free set: H_FF d_F + mu 1 = -(g_F + H_FA d_A), 1.d_F = -1.d_A,
		 * with d_A = -x_A */
		/* d_A is nonzero only where a variable left a positive value, a few at most
		 * (px lists the variables whose x is not zero) */
		for (j = 0, na = 0; j < npx; j++)
			if (act[px[j]])
				nz[na++] = px[j], c += x[px[j]];
		for (i = 0; i < nf; i++) {
			const double *h = H + (size_t)fr[i] * n;
			double acc = 0;
			for (j = 0; j < na; j++)
				acc += h[nz[j]] * x[nz[j]];
			y[i] = acc - g[fr[i]], z[i] = 1;
		}
		if (chol) {
			double sy = 0, sz = 0;
			chol_solve2(L, n, nf, y, z, inv);
			for (i = 0; i < nf; i++)
				sy += y[i], sz += z[i];
			mu = (sy - c) / sz;
			for (i = 0; i < nf; i++)
				y[i] -= mu * z[i];
		} else {
			if (!K)
				K = xmalloc((size_t)(n + 1) * (n + 1) * sizeof *K);
			if (kkt_lu(n, H, fr, nf, c, K, y, &mu) < 0)
				goto out;
		}
		/* the candidate and the step live on the free set and nz: every other
		 * variable is bound at zero with d = 0 */
		for (j = 0; j < na; j++)
			cand[nz[j]] = -x[nz[j]];
		for (i = 0; i < nf; i++)
			cand[fr[i]] = y[i];
		/* From a start inside the simplex (every variable free), the first candidate
		 * names most of the variables the face will bind; binding them one blocking
		 * step at a time costs a solve each. Bind them all at once, still at d = 0 (a
		 * feasible point for any working set), and let the method go on from there.
		 * The candidate of the smaller set names most of the rest: a second round
		 * (on the bench's MERL projections: 4% fewer QP iterations, 7% less time in
		 * the QP; a third round gained nothing). */
		if (bulk > 0 && nf > 8) {
			int nb = 0, k = 0;
			for (i = 0; i < nf; i++)
				nb += x[fr[i]] + cand[fr[i]] < 0;
			if (nb > 1 && nb < nf) {
				for (i = 0; i < nf; i++)
					if (x[fr[i]] + cand[fr[i]] < 0)
						act[fr[i]] = 1;
					else
						fr[k++] = fr[i];
				nf = k;
				chol = 1;
				for (i = 0; i < nf && chol; i++)
					if (chol_append(L, n, i, H, fr, fr[i]) < 0)
						chol = 0;
				bulk--;
				continue;
			}
		}
		bulk = 0;
		/* the longest step towards the candidate that stays feasible */
		for (i = 0; i < nf; i++) {
			int v = fr[i];
			if (x[v] + cand[v] < 0) {
				double a = (x[v] + d[v]) / (d[v] - cand[v]);
				if (a < alpha)
					alpha = a, block = i;
			}
		}
		for (j = 0; j < na; j++)
			d[nz[j]] += alpha * (cand[nz[j]] - d[nz[j]]);
		for (i = 0; i < nf; i++)
			d[fr[i]] += alpha * (cand[fr[i]] - d[fr[i]]);
		if (block >= 0) {
			int v = fr[block];
			act[v] = 1;
			d[v] = -x[v];
			if (chol)
				chol_delete(L, n, nf, block);
			memmove(fr + block, fr + block + 1, (size_t)(nf - block - 1) * sizeof *fr);
			nf--;
			continue;
		}
		/* feasible optimum of this face: release the worst bound with a negative
		 * multiplier, if any */
		{
			int worst = -1;
			double wl = -1e-14;
			/* H d over d's nonzeros only, the free variables and the few bound ones
			 * that left a positive value, by H's rows (it is symmetric) and in
			 * vector lanes: each entry sums the same products in the same order */
			memset(hd, 0, (size_t)n * sizeof *hd);
			for (j = 0; j < nf; j++)
				axpy_v4(hd, d[fr[j]], H + (size_t)fr[j] * n, n);
			for (j = 0; j < na; j++)
				axpy_v4(hd, d[nz[j]], H + (size_t)nz[j] * n, n);
			for (i = 0; i < n; i++) {
				double l;
				if (!act[i])
					continue;
				l = g[i] + mu + hd[i];
				if (l < wl)
					wl = l, worst = i;
			}
			if (worst < 0) {
				ret = it + 1;
				if (mu_out)
					*mu_out = mu;
				goto out;
			}
			if (chol && chol_append(L, n, nf, H, fr, worst) < 0)
				chol = 0;
			act[worst] = 0;
			fr[nf++] = worst;
		}
	}
	ret = it;
out:
	free(L);
	free(K);
	return ret;
}
FMA_VARIANTS_RET(int, simplex_qp, (int n, const double *H, const double *g, const double *x, double *d, double *mu),
                 (n, H, g, x, d, mu))

int simplex_qp(int n, const double *H, const double *g, const double *x, double *d, double *mu)
{
	return FMA_PICK(simplex_qp)(n, H, g, x, d, mu);
}
