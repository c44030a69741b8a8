/* nlopt_gamut.h: the gamut projection's objective in NLopt's form, the peer that the
 * unit tests and the benchmark run beside ours (the same objective and gradient). */
#include <math.h>
#include <nlopt.h>

#include "gamut.h"

struct nlopt_gamut {
	const struct gamut *g;
	const double *Y;
	double scale;
};

static double nlopt_gamut_objective(unsigned n, const double *x, double *grad, void *data)
{
	struct nlopt_gamut *c = data;
	double f = gamut_objective(c->g, x, c->Y, grad);
	unsigned i;
	for (i = 0; grad && i < n; i++)
		grad[i] *= c->scale;
	return f * c->scale;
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
	struct nlopt_gamut c = {g, Y, 1};
	double lb[256], ub[256], f = 0;
	int q;
	for (q = 0; q < g->K; q++)
		lb[q] = 0, ub[q] = 1;
	nlopt_set_lower_bounds(o, lb);
	nlopt_set_upper_bounds(o, ub);
	/* SLSQP's first quasi-Newton step is the gradient itself: at F ~ 1e5 (Delta E
	 * to the 4th power) it leaves the box, and SLSQP stopped where it began, with
	 * "ftol reached". The objective divided by its value at the start has the same
	 * minimiser and steps of a sensible size; the value returned is unscaled. */
	c.scale = 1 / fmax(gamut_objective(g, x, Y, NULL), 1e-300);
	nlopt_set_min_objective(o, nlopt_gamut_objective, &c);
	nlopt_add_equality_constraint(o, nlopt_sum_one, NULL, 1e-12);
	nlopt_set_ftol_rel(o, ftol);
	nlopt_set_maxeval(o, 20000);
	nlopt_optimize(o, x, &f);
	nlopt_destroy(o);
	return f / c.scale;
}
