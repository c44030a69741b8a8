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

/* SLSQP from x (overwritten) on the simplex; returns the objective reached. With
 * upper set, every amount is also bounded by 1, which the simplex implies already
 * (the unit tests' form); without, SLSQP carries K fewer constraints. */
static double nlopt_gamut_slsqp_bounds(const struct gamut *g, const double *Y, double *x, double ftol, int upper)
{
	nlopt_opt o = nlopt_create(NLOPT_LD_SLSQP, (unsigned)g->K);
	struct nlopt_gamut c = {g, Y, 1};
	double lb[256], ub[256], f = 0;
	int q;
	for (q = 0; q < g->K; q++)
		lb[q] = 0, ub[q] = 1;
	nlopt_set_lower_bounds(o, lb);
	if (upper)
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

__attribute__((unused)) static double nlopt_gamut_slsqp(const struct gamut *g, const double *Y, double *x, double ftol)
{
	return nlopt_gamut_slsqp_bounds(g, Y, x, ftol, 1);
}

/* The simplex reparametrised for unconstrained methods: x_i = y_i^2 / sum y^2, so
 * any y is a mixture and an ink can reach exactly 0. dF/dy_k = 2 y_k / S (g_k - g.x). */
struct nlopt_simplex {
	const struct gamut *g;
	const double *Y;
	double scale, x[256], gx[256];
};

static double nlopt_simplex_objective(unsigned n, const double *y, double *grad, void *data)
{
	struct nlopt_simplex *c = data;
	double S = 0, gdot = 0, f;
	unsigned i;
	for (i = 0; i < n; i++)
		S += y[i] * y[i];
	for (i = 0; i < n; i++)
		c->x[i] = y[i] * y[i] / S;
	f = gamut_objective(c->g, c->x, c->Y, grad ? c->gx : NULL);
	if (grad) {
		for (i = 0; i < n; i++)
			gdot += c->gx[i] * c->x[i];
		for (i = 0; i < n; i++)
			grad[i] = c->scale * 2 * y[i] / S * (c->gx[i] - gdot);
	}
	return f * c->scale;
}

/* An unconstrained NLopt method (LD_LBFGS, LD_TNEWTON_PRECOND_RESTART) over the
 * reparametrised simplex from x (overwritten with the answer); returns the
 * objective reached. A start with zeros would stay there (dF/dy_k = 0 at y_k = 0):
 * every ink gets at least 1e-3 of the start. */
__attribute__((unused)) static double nlopt_gamut_simplex(nlopt_algorithm alg, const struct gamut *g, const double *Y, double *x, double ftol)
{
	nlopt_opt o = nlopt_create(alg, (unsigned)g->K);
	struct nlopt_simplex c = {g, Y, 1, {0}, {0}};
	double y[256], f = 0, S = 0;
	int q;
	for (q = 0; q < g->K; q++)
		S += x[q] + 1e-3;
	for (q = 0; q < g->K; q++)
		y[q] = sqrt((x[q] + 1e-3) / S);
	c.scale = 1;
	c.scale = 1 / fmax(nlopt_simplex_objective((unsigned)g->K, y, NULL, &c), 1e-300);
	nlopt_set_min_objective(o, nlopt_simplex_objective, &c);
	nlopt_set_ftol_rel(o, ftol);
	nlopt_set_maxeval(o, 20000);
	nlopt_optimize(o, y, &f);
	nlopt_destroy(o);
	nlopt_simplex_objective((unsigned)g->K, y, NULL, &c);
	for (q = 0; q < g->K; q++)
		x[q] = c.x[q];
	return f / c.scale;
}
