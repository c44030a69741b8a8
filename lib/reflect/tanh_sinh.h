/* tanh_sinh.h: tanh-sinh (double exponential) quadrature, which converges fast even with
 * integrable singularities at the interval's ends: the 1/f environment puts one at
 * theta_h = theta_o, and the horizon puts square-root kinks at other breakpoints. */
#ifndef APPFAB_QUAD_H
#define APPFAB_QUAD_H

#define QUAD_MAXN 161

struct quad_rule {
	int n;
	double x[QUAD_MAXN];    /* distance from the left end, as a fraction of the length */
	double xr[QUAD_MAXN];   /* distance from the right end, same units, exact near 0 */
	double w[QUAD_MAXN];    /* weights for an interval of length 1 */
};

/* A rule with step h and range |t| <= tmax (n = 2 tmax / h + 1 <= QUAD_MAXN). */
void quad_rule_init(struct quad_rule *q, double h, double tmax);

#endif
