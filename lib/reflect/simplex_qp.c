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

/* The method's state: x, the point; d, the step so far; the working set (act,
 * fr: the nf free variables in L's order); the KKT solution y of the free set,
 * z = H_FF^-1 1 and cand, the candidate over fr and nz */
struct qp {
	int n;
	const double *H, *g, *x;
	double *d, *L, *y, *z, *cand, *inv, *hd, *K;
	int *fr, *nz, *px, npx, na, nf, chol;
	unsigned char *act;
};

/* One block: a Newton step solves this a few times per pixel. Every variable with
 * x > 0 starts free. */
INLINE void qp_start(struct qp *q)
{
	int n = q->n;
	q->L = xmalloc(((size_t)n * (n + 6) + 1) * sizeof *q->L + (size_t)n * (3 * sizeof(int) + 1));
	q->y = q->L + (size_t)n * (n + 1), q->z = q->y + n + 1, q->cand = q->z + n, q->inv = q->cand + n;
	q->hd = q->inv + n, q->K = NULL;
	q->fr = (int *)(q->hd + n), q->nz = q->fr + n, q->px = q->nz + n, q->npx = 0, q->nf = 0, q->chol = 1;
	q->act = (unsigned char *)(q->px + n);
	for (int i = 0; i < n; i++) {
		q->d[i] = 0;
		if (q->x[i] != 0)
			q->px[q->npx++] = i;
		q->act[i] = q->x[i] <= 0;
		if (!q->act[i]) {
			if (q->chol && chol_append(q->L, n, q->nf, q->H, q->fr, i) < 0)
				q->chol = 0;
			q->fr[q->nf++] = i;
		}
	}
}

/* KKT on the free set: H_FF d_F + mu 1 = -(g_F + H_FA d_A), 1.d_F = -1.d_A, with
 * d_A = -x_A; then the candidate over fr and nz. -1 where elimination fails. */
INLINE int qp_face(struct qp *q, double *mu)
{
	int i, j, n = q->n;
	double c = 0;
	/* d_A is nonzero only where a variable left a positive value, a few at most
	 * (px lists the variables whose x is not zero) */
	for (j = 0, q->na = 0; j < q->npx; j++)
		if (q->act[q->px[j]])
			q->nz[q->na++] = q->px[j], c += q->x[q->px[j]];
	for (i = 0; i < q->nf; i++) {
		const double *h = q->H + (size_t)q->fr[i] * n;
		double acc = 0;
		for (j = 0; j < q->na; j++)
			acc += h[q->nz[j]] * q->x[q->nz[j]];
		q->y[i] = acc - q->g[q->fr[i]], q->z[i] = 1;
	}
	if (q->chol) {
		double sy = 0, sz = 0;
		chol_solve2(q->L, n, q->nf, q->y, q->z, q->inv);
		for (i = 0; i < q->nf; i++)
			sy += q->y[i], sz += q->z[i];
		*mu = (sy - c) / sz;
		for (i = 0; i < q->nf; i++)
			q->y[i] -= *mu * q->z[i];
	} else {
		if (!q->K)
			q->K = xmalloc((size_t)(n + 1) * (n + 1) * sizeof *q->K);
		if (kkt_lu(n, q->H, q->fr, q->nf, c, q->K, q->y, mu) < 0)
			return -1;
	}
	/* the candidate and the step live on the free set and nz: every other
	 * variable is bound at zero with d = 0 */
	for (j = 0; j < q->na; j++)
		q->cand[q->nz[j]] = -q->x[q->nz[j]];
	for (i = 0; i < q->nf; i++)
		q->cand[q->fr[i]] = q->y[i];
	return 0;
}

/* From a start inside the simplex (every variable free), the first candidate
 * names most of the variables the face will bind; binding them one blocking step
 * at a time costs a solve each. Bind them all at once, still at d = 0 (a feasible
 * point for any working set), and let the method go on from there. The candidate
 * of the smaller set names most of the rest: a second round (on the bench's MERL
 * projections: 4% fewer QP iterations, 7% less time in the QP; a third round
 * gained nothing). 1 when it bound them. */
INLINE int qp_bind_bulk(struct qp *q)
{
	int nb = 0, k = 0, i;
	for (i = 0; i < q->nf; i++)
		nb += q->x[q->fr[i]] + q->cand[q->fr[i]] < 0;
	if (nb <= 1 || nb >= q->nf)
		return 0;
	for (i = 0; i < q->nf; i++)
		if (q->x[q->fr[i]] + q->cand[q->fr[i]] < 0)
			q->act[q->fr[i]] = 1;
		else
			q->fr[k++] = q->fr[i];
	q->nf = k;
	q->chol = 1;
	for (i = 0; i < q->nf && q->chol; i++)
		if (chol_append(q->L, q->n, i, q->H, q->fr, q->fr[i]) < 0)
			q->chol = 0;
	return 1;
}

/* The longest step towards the candidate that stays feasible; a variable that
 * blocks it is bound. 1 when one blocked. */
INLINE int qp_step(struct qp *q)
{
	double alpha = 1;
	int block = -1, i, j;
	for (i = 0; i < q->nf; i++) {
		int v = q->fr[i];
		if (q->x[v] + q->cand[v] < 0) {
			double a = (q->x[v] + q->d[v]) / (q->d[v] - q->cand[v]);
			if (a < alpha)
				alpha = a, block = i;
		}
	}
	for (j = 0; j < q->na; j++)
		q->d[q->nz[j]] += alpha * (q->cand[q->nz[j]] - q->d[q->nz[j]]);
	for (i = 0; i < q->nf; i++)
		q->d[q->fr[i]] += alpha * (q->cand[q->fr[i]] - q->d[q->fr[i]]);
	if (block < 0)
		return 0;
	int v = q->fr[block];
	q->act[v] = 1;
	q->d[v] = -q->x[v];
	if (q->chol)
		chol_delete(q->L, q->n, q->nf, block);
	memmove(q->fr + block, q->fr + block + 1, (size_t)(q->nf - block - 1) * sizeof *q->fr);
	q->nf--;
	return 1;
}

/* At the feasible optimum of this face: release the worst bound with a negative
 * multiplier. 0 when there is none: the optimum. */
INLINE int qp_release(struct qp *q, double mu)
{
	int worst = -1, i, j, n = q->n;
	double wl = -1e-14;
	/* H d over d's nonzeros only, the free variables and the few bound ones that
	 * left a positive value, by H's rows (it is symmetric) and in vector lanes:
	 * each entry sums the same products in the same order */
	memset(q->hd, 0, (size_t)n * sizeof *q->hd);
	for (j = 0; j < q->nf; j++)
		axpy_v4(q->hd, q->d[q->fr[j]], q->H + (size_t)q->fr[j] * n, n);
	for (j = 0; j < q->na; j++)
		axpy_v4(q->hd, q->d[q->nz[j]], q->H + (size_t)q->nz[j] * n, n);
	for (i = 0; i < n; i++) {
		double l;
		if (!q->act[i])
			continue;
		l = q->g[i] + mu + q->hd[i];
		if (l < wl)
			wl = l, worst = i;
	}
	if (worst < 0)
		return 0;
	if (q->chol && chol_append(q->L, n, q->nf, q->H, q->fr, worst) < 0)
		q->chol = 0;
	q->act[worst] = 0;
	q->fr[q->nf++] = worst;
	return 1;
}

INLINE int simplex_qp_body(int n, const double *H, const double *g, const double *x, double *d, double *mu_out)
{
	struct qp q = {.n = n, .H = H, .g = g, .x = x, .d = d};
	int it, ret = -1, bulk = 2;
	qp_start(&q);
	for (it = 0; it < 4 * n + 10; it++) {
		double mu;
		if (!q.nf || qp_face(&q, &mu) < 0)
			goto out;
		if (bulk > 0 && q.nf > 8 && qp_bind_bulk(&q)) {
			bulk--;
			continue;
		}
		bulk = 0;
		if (qp_step(&q))
			continue;
		if (!qp_release(&q, mu)) {
			ret = it + 1;
			if (mu_out)
				*mu_out = mu;
			goto out;
		}
	}
	ret = it;
out:
	free(q.L);
	free(q.K);
	return ret;
}
FMA_VARIANTS_RET(int, simplex_qp, (int n, const double *H, const double *g, const double *x, double *d, double *mu),
                 (n, H, g, x, d, mu))

int simplex_qp(int n, const double *H, const double *g, const double *x, double *d, double *mu)
{
	return FMA_PICK(simplex_qp)(n, H, g, x, d, mu);
}
