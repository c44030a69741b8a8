/* nlopt_gamut.h: the gamut projection's objective in NLopt's form, the peer that the
 * unit tests and the benchmark run beside ours (the same objective and gradient). */
#include <nlopt.h>

#include "gamut.h"

struct nlopt_gamut {
	const struct gamut *g;
	const double *Y;
};

static double nlopt_gamut_objective(unsigned n, const double *x, double *grad, void *data)
{
	struct nlopt_gamut *c = data;
	(void)n;
	return gamut_objective(c->g, x, c->Y, grad);
}

static double nlopt_sum_one(unsigned n, const double *x, double *grad, void *data)
{
	double s = -1;
	unsigned i;
	(void)data;
	for (i = 0; i < n; i++) {
		s += x[i];
		if (grad)
			grad[i] = 1;
	}
	return s;
}

/* SLSQP from x (overwritten) on the simplex; returns the objective reached. */
static double nlopt_gamut_slsqp(const struct gamut *g, const double *Y, double *x, double ftol)
{
	nlopt_opt o = nlopt_create(NLOPT_LD_SLSQP, (unsigned)g->K);
	struct nlopt_gamut c = {g, Y};
	double lb[256], ub[256], f = 0;
	int q;
	for (q = 0; q < g->K; q++)
		lb[q] = 0, ub[q] = 1;
	nlopt_set_lower_bounds(o, lb);
	nlopt_set_upper_bounds(o, ub);
	nlopt_set_min_objective(o, nlopt_gamut_objective, &c);
	nlopt_add_equality_constraint(o, nlopt_sum_one, NULL, 1e-12);
	nlopt_set_ftol_rel(o, ftol);
	nlopt_set_maxeval(o, 20000);
	nlopt_optimize(o, x, &f);
	nlopt_destroy(o);
	return f;
}
