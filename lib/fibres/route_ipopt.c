/* route_ipopt.c: routing with inequality path constraints (thesis 4.4.4: walls,
 * obstacles with a chosen side) is a sparse convex QP; IPOPT solves it (its
 * interior point method on MUMPS), one field at a time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <IpStdCInterface.h>

#include "route.h"
#include "util.h"

struct qp {
	const struct route_problem *p;
	const struct route_energy *e;
	int fld;
	size_t *rows;   /* the constraint rows this field uses */
	int m;
	double *hx;
};

static int uses(const struct route_row *r, int fld)
{
	return r->field == FIELD_BOTH || r->field == fld + 1;
}

static Bool eval_f(Index n, Number *x, Bool new_x, Number *obj, UserDataPtr ud)
{
	struct qp *q = ud;
	size_t N = route_nodes(&q->p->g);
	double s = 0;
	route_energy_apply(q->e, &q->p->g, x, q->hx);
	for (size_t i = 0; i < N; i++)
		s += 0.5 * x[i] * q->hx[i];
	for (Index i = 0; i < n; i++)
		s -= q->e->f[q->fld * q->p->nvar + i] * x[i];
	*obj = s;
	return 1;
}

static Bool eval_grad_f(Index n, Number *x, Bool new_x, Number *g, UserDataPtr ud)
{
	struct qp *q = ud;
	size_t N = route_nodes(&q->p->g);
	route_energy_apply(q->e, &q->p->g, x, g);
	for (Index i = (Index)N; i < n; i++)
		g[i] = 0;
	for (Index i = 0; i < n; i++)
		g[i] -= q->e->f[q->fld * q->p->nvar + i];
	return 1;
}

static Bool eval_g(Index n, Number *x, Bool new_x, Index m, Number *g, UserDataPtr ud)
{
	struct qp *q = ud;
	for (Index r = 0; r < m; r++) {
		const struct route_row *w = &q->p->rows[q->rows[r]];
		double s = 0;
		for (int a = 0; a < w->n; a++)
			s += w->c[a] * x[w->idx[a]];
		g[r] = s;
	}
	return 1;
}

static Bool eval_jac(Index n, Number *x, Bool new_x, Index m, Index nj, Index *ir, Index *jc,
                     Number *v, UserDataPtr ud)
{
	struct qp *q = ud;
	Index t = 0;
	for (Index r = 0; r < m; r++) {
		const struct route_row *w = &q->p->rows[q->rows[r]];
		for (int a = 0; a < w->n; a++, t++)
			if (v)
				v[t] = w->c[a];
			else
				ir[t] = r, jc[t] = (Index)w->idx[a];
	}
	return 1;
}

static Bool eval_h(Index n, Number *x, Bool new_x, Number of, Index m, Number *lam, Bool new_lam,
                   Index nh, Index *ir, Index *jc, Number *v, UserDataPtr ud)
{
	struct qp *q = ud;
	const struct route_energy *e = q->e;
	size_t N = route_nodes(&q->p->g);
	Index t = 0;
	for (size_t i = 0; i < N; i++)
		for (int o = 0; o < e->noff && e->loff[o] <= 0; o++) {
			double h = e->val[i * e->noff + o];
			if (h == 0)
				continue;
			if (v)
				v[t] = of * h;
			else
				ir[t] = (Index)i, jc[t] = (Index)((long)i + e->loff[o]);
			t++;
		}
	return 1;
}

/* The problem as IPOPT takes it: variable bounds, the rows' bounds, its
 * answers (rows' values, their multipliers, the bounds' multipliers) and the
 * Jacobian's and Hessian's nonzeros */
struct ip_arrays {
	double *xl, *xu, *gl, *gu, *g, *mg, *zl, *zu;
	Index nj, nh;
};

/* Rows that are walls at one node become bounds on it (IPOPT treats bounds
 * natively, and contradictory ones are caught here); the rest are q's rows. */
static int ip_rows(struct qp *q, struct ip_arrays *a, char *err, size_t errlen)
{
	const struct route_problem *p = q->p;
	int fld = q->fld;
	size_t nv = p->nvar;
	a->xl = xmalloc(nv * sizeof *a->xl), a->xu = xmalloc(nv * sizeof *a->xu);
	for (size_t i = 0; i < nv; i++)
		a->xl[i] = -1e20, a->xu[i] = 1e20;
	q->rows = xmalloc((p->nrows + 1) * sizeof *q->rows);
	for (size_t r = 0; r < p->nrows; r++) {
		const struct route_row *w = &p->rows[r];
		if (!uses(w, fld))
			continue;
		if (w->op != ROW_EQ && w->n == 1 && w->c[0] > 0) {
			double v = w->b[fld] / w->c[0];
			size_t i = w->idx[0];
			if (w->op == ROW_LE)
				a->xu[i] = fmin(a->xu[i], v);
			else
				a->xl[i] = fmax(a->xl[i], v);
			if (a->xl[i] > a->xu[i]) {
				snprintf(err, errlen, "the path constraints are infeasible: field %c must be at least %g "
				         "and at most %g at one node", "uv"[fld], a->xl[i], a->xu[i]);
				return -1;
			}
			continue;
		}
		q->rows[q->m++] = r, a->nj += w->n;
	}
	a->gl = xmalloc((q->m + 1) * sizeof *a->gl), a->gu = xmalloc((q->m + 1) * sizeof *a->gu);
	for (int r = 0; r < q->m; r++) {
		const struct route_row *w = &p->rows[q->rows[r]];
		a->gl[r] = w->op == ROW_LE ? -1e20 : w->b[fld];
		a->gu[r] = w->op == ROW_GE ? 1e20 : w->b[fld];
	}
	return 0;
}

static enum ApplicationReturnStatus ip_solve(struct qp *q, struct ip_arrays *a, double *xf)
{
	const struct route_energy *e = q->e;
	size_t N = route_nodes(&q->p->g), nv = q->p->nvar;
	double obj;
	for (size_t i = 0; i < N; i++)
		for (int o = 0; o < e->noff && e->loff[o] <= 0; o++)
			a->nh += e->val[i * e->noff + o] != 0;
	q->hx = xmalloc(nv * sizeof *q->hx);
	IpoptProblem ip = CreateIpoptProblem((Index)nv, a->xl, a->xu, q->m, a->gl, a->gu, a->nj, a->nh, 0, eval_f,
	                                     eval_g, eval_grad_f, eval_jac, eval_h);
	AddIpoptIntOption(ip, "print_level", 0);
	AddIpoptStrOption(ip, "sb", "yes");
	AddIpoptStrOption(ip, "hessian_constant", "yes");
	AddIpoptStrOption(ip, "jac_c_constant", "yes");
	AddIpoptStrOption(ip, "jac_d_constant", "yes");
	AddIpoptStrOption(ip, "mehrotra_algorithm", "yes");
	AddIpoptNumOption(ip, "tol", 1e-12);
	AddIpoptIntOption(ip, "max_iter", 300);
	a->g = xmalloc((q->m + 1) * sizeof *a->g), a->mg = xmalloc((q->m + 1) * sizeof *a->mg);
	memset(xf, 0, nv * sizeof *xf);
	a->zl = xcalloc(nv, sizeof *a->zl), a->zu = xcalloc(nv, sizeof *a->zu);
	enum ApplicationReturnStatus st = IpoptSolve(ip, xf, a->g, &obj, a->mg, a->zl, a->zu, q);
	FreeIpoptProblem(ip);
	return st;
}

/* the report: worst violation of any row, and stationarity with IPOPT's
 * multipliers (its sign convention: grad f + J^T mult_g = 0) */
static void ip_report(struct qp *q, const struct ip_arrays *a, const double *xf, struct route_report *rep)
{
	const struct route_problem *p = q->p;
	size_t N = route_nodes(&p->g), nv = p->nvar;
	double fe = 0, xs = 1e-300, sm = 0, sc = 1e-300;
	for (size_t i = 0; i < N; i++)
		xs = fmax(xs, fabs(xf[i]));
	for (int r = 0; r < q->m; r++) {
		double v = fmax(a->gl[r] - a->g[r], a->g[r] - a->gu[r]);
		fe = fmax(fe, fmax(v, 0));
	}
	for (size_t i = 0; i < nv; i++)
		fe = fmax(fe, fmax(a->xl[i] - xf[i], xf[i] - a->xu[i]));
	double *gr = xmalloc(nv * sizeof *gr);
	eval_grad_f((Index)nv, (double *)xf, 1, gr, q);
	sc = route_kkt_scale(q->e, &p->g, xf, q->e->f + q->fld * nv, nv);
	for (int r = 0; r < q->m; r++) {
		const struct route_row *w = &p->rows[q->rows[r]];
		for (int k = 0; k < w->n; k++)
			gr[w->idx[k]] += a->mg[r] * w->c[k];
	}
	for (size_t i = 0; i < nv; i++)
		sm = fmax(sm, fabs(gr[i] - a->zl[i] + a->zu[i]));
	rep->feas[q->fld] = fe / xs;
	rep->kkt[q->fld] = sm / sc;
	free(gr);
}

int route_solve_ipopt(const struct route_problem *p, const struct route_energy *e, int fld,
                      double *x, struct route_report *rep, char *err, size_t errlen)
{
	struct qp q = {p, e, fld, NULL, 0, NULL};
	struct ip_arrays a = {0};
	struct timespec t0, t1;
	int rc = -1;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	if (ip_rows(&q, &a, err, errlen) < 0)
		goto out;
	double *xf = x + fld * p->nvar;
	enum ApplicationReturnStatus st = ip_solve(&q, &a, xf);
	clock_gettime(CLOCK_MONOTONIC, &t1);
	rep->t_solve += t1.tv_sec - t0.tv_sec + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
	rep->solver[fld] = "ipopt";
	rep->iters[fld] = -1;
	ip_report(&q, &a, xf, rep);
	if (st == Infeasible_Problem_Detected)
		snprintf(err, errlen, "the path constraints are infeasible for field %c (IPOPT)", "uv"[fld]);
	else if (st != Solve_Succeeded && st != Solved_To_Acceptable_Level)
		snprintf(err, errlen, "IPOPT did not solve field %c (status %d%s)", "uv"[fld], (int)st,
		         st == Maximum_Iterations_Exceeded ? ": the path constraints may be infeasible" : "");
	else
		rc = 0;
out:
	free(a.g), free(a.mg), free(a.zl), free(a.zu), free(a.xl), free(a.xu), free(a.gl), free(a.gu), free(q.hx),
	        free(q.rows);
	return rc;
}
