/* route_solve.c: the equality-constrained quadratic program of eq. 4.5, exactly.
 * The shared constraints are added to the energy as rho |A_c x - b_c|^2 (the
 * augmented Lagrangian), which leaves the optimum unchanged and makes the matrix
 * K = H + rho A_c^T A_c positive definite; K is factored once by CHOLMOD
 * (supernodal, on OpenBLAS) for both fields. The multipliers then solve the Schur
 * system A K^-1 A^T lambda = A K^-1 F - b by conjugate gradients, two solves with
 * the factor per step; with the augmentation its spectrum clusters at 1/rho, so
 * few steps are needed. Iterative refinement on the full KKT system follows. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <suitesparse/cholmod.h>

#include "route.h"
#include "util.h"

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int row_active(const struct route_row *r, int fld)
{
	return r->op == ROW_EQ && (r->field == FIELD_BOTH || r->field == fld + 1);
}

static int find_off(const struct route_energy *e, long d)
{
	for (int o = 0; o < e->noff; o++)
		if (e->loff[o] == d)
			return o;
	return -1;
}

/* K = H + rho A_c^T A_c as CHOLMOD's upper-triangular CSC. */
static cholmod_sparse *assemble(const struct route_problem *p, const struct route_energy *e, double rho,
                                cholmod_common *cc)
{
	size_t N = route_nodes(&p->g), nv = p->nvar, na = nv - N, nnz = 0;
	double *kv = xmalloc(N * e->noff * sizeof *kv), *ka = na ? xcalloc(nv * na, sizeof *ka) : NULL;
	memcpy(kv, e->val, N * e->noff * sizeof *kv);
	for (size_t r = 0; r < p->nrows; r++) {
		const struct route_row *w = &p->rows[r];
		if (!w->augment)
			continue;
		for (int a = 0; a < w->n; a++)
			for (int b = 0; b < w->n; b++) {
				size_t i = w->idx[a], j = w->idx[b];
				double v = rho * w->c[a] * w->c[b];
				if (i < N && j < N) {
					int o = find_off(e, (long)j - (long)i);
					if (o < 0)
						die("internal: constraint couples nodes beyond the stencil");
					kv[i * e->noff + o] += v;
				} else if (j >= N)
					ka[(j - N) * nv + i] += v;
			}
	}
	for (size_t j = 0; j < N; j++)
		for (int o = 0; o < e->noff && e->loff[o] <= 0; o++)
			nnz += kv[j * e->noff + o] != 0;
	for (size_t a = 0; a < na; a++)
		for (size_t i = 0; i <= N + a; i++)
			nnz += ka[a * nv + i] != 0;
	cholmod_sparse *K = cholmod_allocate_sparse(nv, nv, nnz, 1, 1, 1, CHOLMOD_REAL, cc);
	if (!K)
		die("out of memory for the routing matrix (%zu nonzeros)", nnz);
	int *Kp = K->p, *Ki = K->i;
	double *Kx = K->x;
	size_t t = 0;
	for (size_t j = 0; j < N; j++) {
		Kp[j] = (int)t;
		/* offsets ascend, so row indices j + loff ascend too */
		for (int o = 0; o < e->noff && e->loff[o] <= 0; o++) {
			double v = kv[j * e->noff + o];
			if (v != 0)
				Ki[t] = (int)((long)j + e->loff[o]), Kx[t++] = v;
		}
	}
	for (size_t a = 0; a < na; a++) {
		Kp[N + a] = (int)t;
		for (size_t i = 0; i <= N + a; i++)
			if (ka[a * nv + i] != 0)
				Ki[t] = (int)i, Kx[t++] = ka[a * nv + i];
	}
	Kp[nv] = (int)t;
	free(kv);
	free(ka);
	return K;
}

struct ctx {
	const struct route_problem *p;
	const struct route_energy *e;
	cholmod_factor *L;
	cholmod_common *cc;
	double rho;
};

/* y = K x for both columns (x, y: nvar x 2). */
static void apply_K(const struct ctx *c, const double *x, double *y)
{
	const struct route_problem *p = c->p;
	size_t N = route_nodes(&p->g), nv = p->nvar;
	for (int f = 0; f < 2; f++) {
		route_energy_apply(c->e, &p->g, x + f * nv, y + f * nv);
		for (size_t i = N; i < nv; i++)
			y[f * nv + i] = 0;
	}
	for (size_t r = 0; r < p->nrows; r++) {
		const struct route_row *w = &p->rows[r];
		if (!w->augment)
			continue;
		for (int f = 0; f < 2; f++) {
			double s = 0;
			for (int a = 0; a < w->n; a++)
				s += w->c[a] * x[f * nv + w->idx[a]];
			for (int a = 0; a < w->n; a++)
				y[f * nv + w->idx[a]] += c->rho * w->c[a] * s;
		}
	}
}

static void solveK(const struct ctx *c, double *b)
{
	size_t nv = c->p->nvar;
	cholmod_dense B = {0};
	B.nrow = nv, B.ncol = 2, B.nzmax = 2 * nv, B.d = nv, B.x = b, B.xtype = CHOLMOD_REAL, B.dtype = CHOLMOD_DOUBLE;
	cholmod_dense *X = cholmod_solve(CHOLMOD_A, c->L, &B, c->cc);
	/* with the factor made, a solve fails only out of memory: ended as xmalloc ends */
	if (!X)
		die("CHOLMOD solve failed (status %d)", c->cc->status);
	memcpy(b, X->x, 2 * nv * sizeof *b);
	cholmod_free_dense(&X, c->cc);
}

/* A^T lam (per field, only its active rows) into y; A x into lam-shaped out. */
static void apply_At(const struct route_problem *p, const double *lam, double *y)
{
	size_t nv = p->nvar;
	memset(y, 0, 2 * nv * sizeof *y);
	for (size_t r = 0; r < p->nrows; r++)
		for (int f = 0; f < 2; f++)
			if (row_active(&p->rows[r], f))
				for (int a = 0; a < p->rows[r].n; a++)
					y[f * nv + p->rows[r].idx[a]] += p->rows[r].c[a] * lam[f * p->nrows + r];
}

static void apply_A(const struct route_problem *p, const double *x, double *out)
{
	size_t nv = p->nvar;
	for (size_t r = 0; r < p->nrows; r++)
		for (int f = 0; f < 2; f++) {
			double s = 0;
			if (row_active(&p->rows[r], f))
				for (int a = 0; a < p->rows[r].n; a++)
					s += p->rows[r].c[a] * x[f * nv + p->rows[r].idx[a]];
			out[f * p->nrows + r] = s;
		}
}

static double amax(const double *x, size_t n)
{
	double m = 0;
	for (size_t i = 0; i < n; i++)
		m = fmax(m, fabs(x[i]));
	return m;
}

/* [K A^T; A 0] [x; lam] = [F; b] for both fields; returns CG steps (max of two). */
static int kkt(const struct ctx *c, const double *F, const double *b, double *x, double *lam, double tol)
{
	const struct route_problem *p = c->p;
	size_t nv = p->nvar, m = p->nrows;
	double *r = xmalloc(2 * m * sizeof *r), *d = xmalloc(2 * m * sizeof *d), *q = xmalloc(2 * m * sizeof *q);
	double *w = xmalloc(2 * nv * sizeof *w);
	double rr[2], xs[2];
	int it, done[2] = {0, 0}, steps = 0;
	memcpy(x, F, 2 * nv * sizeof *x);
	solveK(c, x);
	memset(lam, 0, 2 * m * sizeof *lam);
	apply_A(p, x, r);
	for (size_t i = 0; i < 2 * m; i++)
		r[i] = (i < m ? row_active(&p->rows[i], 0) : row_active(&p->rows[i - m], 1)) ? r[i] - b[i] : 0;
	/* r is the constraint violation A x - b; CG drives it to zero */
	memcpy(d, r, 2 * m * sizeof *d);
	for (int f = 0; f < 2; f++) {
		rr[f] = 0;
		for (size_t i = 0; i < m; i++)
			rr[f] += r[f * m + i] * r[f * m + i];
	}
	double mark[2] = {INFINITY, INFINITY};
	for (it = 0; it < 1000; it++) {
		for (int f = 0; f < 2; f++) {
			double ra = amax(r + f * m, m);
			xs[f] = fmax(amax(x + f * nv, nv), 1e-300);
			if (ra <= tol * xs[f])
				done[f] = 1;
			/* stalled: inconsistent rows leave a violation CG cannot remove */
			if (it % 25 == 0) {
				if (it > 0 && ra > 0.9 * mark[f])
					done[f] = 1;
				mark[f] = ra;
			}
		}
		if (done[0] && done[1])
			break;
		steps++;
		for (int f = 0; f < 2; f++)
			if (done[f])
				memset(d + f * m, 0, m * sizeof *d);
		apply_At(p, d, w);
		solveK(c, w);
		apply_A(p, w, q);
		for (int f = 0; f < 2; f++) {
			if (done[f])
				continue;
			double dq = 0, rn = 0;
			for (size_t i = 0; i < m; i++)
				dq += d[f * m + i] * q[f * m + i];
			if (!(dq > 0)) {
				done[f] = 1;
				continue;
			}
			double al = rr[f] / dq;
			for (size_t i = 0; i < m; i++) {
				lam[f * m + i] += al * d[f * m + i];
				r[f * m + i] -= al * q[f * m + i];
				rn += r[f * m + i] * r[f * m + i];
			}
			for (size_t i = 0; i < nv; i++)
				x[f * nv + i] -= al * w[f * nv + i];
			for (size_t i = 0; i < m; i++)
				d[f * m + i] = r[f * m + i] + rn / rr[f] * d[f * m + i];
			rr[f] = rn;
		}
	}
	free(r), free(d), free(q), free(w);
	return steps;
}

/* K's factor into c->L, the peak memory estimated first; -1 and why where the
 * ordering fails, the peak would pass max_bytes or K is not positive definite */
static int factor(struct ctx *c, cholmod_sparse *K, struct route_report *rep, double max_bytes, char *err,
                  size_t errlen)
{
	size_t N = route_nodes(&c->p->g), nv = c->p->nvar;
	progress("ordering and factorising", 0, 1);
	c->L = cholmod_analyze(K, c->cc);
	if (!c->L) {
		snprintf(err, errlen, "CHOLMOD could not order the matrix (status %d)", c->cc->status);
		return -1;
	}
	rep->lnz = c->cc->lnz;
	/* the peak, measured on the face and the domes to within 5%: the supernodal
	 * factor and CHOLMOD's largest update block, its integer pattern, the energy
	 * rows, K, the solve's vectors and the program itself */
	rep->mem_estimate = 8.0 * ((double)c->L->xsize + (double)c->L->maxcsize) + 4.0 * (double)c->L->ssize +
	                    8.0 * (double)N * c->e->noff + 12.0 * (double)cholmod_nnz(K, c->cc) + 8.0 * 16 * (double)nv +
	                    ROUTE_BASE_BYTES;
	if (rep->mem_estimate > max_bytes) {
		snprintf(err, errlen, "the factor would need %.1f GiB in all (limit %.1f GiB): use a coarser --spacing",
		         rep->mem_estimate / (1 << 30), max_bytes / (1 << 30));
		return -1;
	}
	cholmod_factorize(K, c->L, c->cc);
	progress("ordering and factorising", 1, 1);
	progress_end();
	if (c->cc->status != CHOLMOD_OK) {
		snprintf(err, errlen, "the routing matrix is not positive definite: the constraints do not "
		         "pin the fields down (CHOLMOD status %d)", c->cc->status);
		return -1;
	}
	return 0;
}

/* the KKT system's vectors: its right-hand sides F (2 nvar) and b (2 m), the
 * multipliers, and the refinement's residuals and steps */
struct kkt_vecs {
	double *F, *b, *lam, *res, *dx, *dl, *ax, *bres;
};

/* the right-hand sides: the energy's linear term with the augmentation's
 * rho A_c^T b_c added, and each active row's target */
static void kkt_rhs(const struct ctx *c, struct kkt_vecs *v)
{
	const struct route_problem *p = c->p;
	size_t nv = p->nvar, m = p->nrows;
	memcpy(v->F, c->e->f, 2 * nv * sizeof *v->F);
	for (size_t r = 0; r < m; r++) {
		const struct route_row *w = &p->rows[r];
		for (int f = 0; f < 2; f++)
			if (row_active(w, f))
				v->b[f * m + r] = w->b[f];
		if (w->augment)
			for (int f = 0; f < 2; f++)
				for (int a = 0; a < w->n; a++)
					v->F[f * nv + w->idx[a]] += c->rho * w->c[a] * w->b[f];
	}
}

/* the solve, then three rounds of refinement: the residuals of the true KKT
 * system, solved for again */
static void kkt_refined(const struct ctx *c, struct kkt_vecs *v, double *x, struct route_report *rep)
{
	size_t nv = c->p->nvar, m = c->p->nrows;
	progress("solving", 0, 4);
	rep->iters[0] = rep->iters[1] = kkt(c, v->F, v->b, x, v->lam, 1e-13);
	for (int round = 0; round < 3; round++) {
		progress("solving", 1 + round, 4);
		apply_K(c, x, v->res);
		apply_At(c->p, v->lam, v->dx);
		for (size_t i = 0; i < 2 * nv; i++)
			v->res[i] = v->F[i] - v->res[i] - v->dx[i];
		apply_A(c->p, x, v->ax);
		for (size_t i = 0; i < 2 * m; i++)
			v->bres[i] = v->b[i] - v->ax[i];
		rep->iters[0] += kkt(c, v->res, v->bres, v->dx, v->dl, 1e-3);
		for (size_t i = 0; i < 2 * nv; i++)
			x[i] += v->dx[i];
		for (size_t i = 0; i < 2 * m; i++)
			v->lam[i] += v->dl[i];
	}
	progress("solving", 4, 4);
	progress_end();
	rep->iters[1] = rep->iters[0];
}

/* the report, in the original (unaugmented) problem: feasibility, and
 * stationarity H x - f + A^T lambda' with lambda' = lambda + rho (A_c x - b_c) */
static void kkt_report(const struct ctx *c, struct kkt_vecs *v, const double *x, struct route_report *rep)
{
	const struct route_problem *p = c->p;
	const struct route_energy *e = c->e;
	size_t N = route_nodes(&p->g), nv = p->nvar, m = p->nrows;
	apply_A(p, x, v->ax);
	for (size_t r = 0; r < m; r++)
		for (int f = 0; f < 2; f++)
			v->dl[f * m + r] = v->lam[f * m + r] + (p->rows[r].augment ? c->rho * (v->ax[f * m + r] - v->b[f * m + r]) : 0);
	apply_At(p, v->dl, v->dx);
	for (int f = 0; f < 2; f++) {
		double fe = 0, sm = 0, sc = route_kkt_scale(e, &p->g, x + f * nv, e->f + f * nv, nv);
		route_energy_apply(e, &p->g, x + f * nv, v->res + f * nv);
		for (size_t i = N; i < nv; i++)
			v->res[f * nv + i] = 0;
		for (size_t r = 0; r < m; r++)
			if (row_active(&p->rows[r], f))
				fe = fmax(fe, fabs(v->ax[f * m + r] - v->b[f * m + r]));
		for (size_t i = 0; i < nv; i++) {
			double hx = v->res[f * nv + i], s = hx - e->f[f * nv + i] + v->dx[f * nv + i];
			sm = fmax(sm, fabs(s));
		}
		rep->feas[f] = fe / fmax(amax(x + f * nv, N), 1e-300);
		rep->kkt[f] = sm / sc;
		rep->solver[f] = "cholmod";
	}
}

int route_solve(const struct route_problem *p, const struct route_energy *e, double *x,
                struct route_report *rep, double max_bytes, char *err, size_t errlen)
{
	size_t N = route_nodes(&p->g), nv = p->nvar, m = p->nrows;
	cholmod_common cc;
	struct ctx c = {p, e, NULL, &cc, 0};
	double hd = 0, t0;
	for (size_t i = 0; i < N; i++)
		hd = fmax(hd, e->val[i * e->noff + e->noff / 2]);
	/* the augmentation weight: large enough to cluster the Schur spectrum, small
	 * enough to keep K's conditioning within what double precision refines */
	c.rho = 1e3 * (hd > 0 ? hd : 1);
	cholmod_start(&cc);
	cc.supernodal = CHOLMOD_SUPERNODAL;
	cc.print = 0;
	t0 = now();
	cholmod_sparse *K = assemble(p, e, c.rho, &cc);
	if (factor(&c, K, rep, max_bytes, err, errlen) < 0) {
		cholmod_free_factor(&c.L, &cc), cholmod_free_sparse(&K, &cc), cholmod_finish(&cc);
		return -1;
	}
	rep->t_factor = now() - t0;
	t0 = now();
	struct kkt_vecs v = {.F = xmalloc(2 * nv * sizeof *v.F), .b = xcalloc(2 * m, sizeof *v.b),
	                     .lam = xmalloc(2 * m * sizeof *v.lam), .res = xmalloc(2 * nv * sizeof *v.res),
	                     .dx = xmalloc(2 * nv * sizeof *v.dx), .dl = xmalloc(2 * m * sizeof *v.dl),
	                     .ax = xmalloc(2 * m * sizeof *v.ax), .bres = xmalloc(2 * m * sizeof *v.bres)};
	kkt_rhs(&c, &v);
	kkt_refined(&c, &v, x, rep);
	rep->t_solve = now() - t0;
	kkt_report(&c, &v, x, rep);
	free(v.F), free(v.b), free(v.lam), free(v.res), free(v.dx), free(v.dl), free(v.ax), free(v.bres);
	cholmod_free_factor(&c.L, &cc);
	cholmod_free_sparse(&K, &cc);
	cholmod_finish(&cc);
	for (int f = 0; f < 2; f++)
		if (!(rep->feas[f] <= 1e-8)) {
			snprintf(err, errlen, "the constraints are infeasible: field %c cannot meet them (violation "
			         "%.3g, relative; 1e-8 is the tolerance)", "uv"[f], rep->feas[f]);
			return -1;
		}
	return 0;
}
