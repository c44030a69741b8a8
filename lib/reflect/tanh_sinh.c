/* tanh_sinh.c: tanh-sinh nodes kept as distances from both ends, so that points
 * crowding an endpoint keep their full relative precision. */
#include <math.h>

#include "tanh_sinh.h"

void quad_rule_init(struct quad_rule *q, double h, double tmax)
{
	int k, K = (int)floor(tmax / h);
	q->n = 0;
	for (k = -K; k <= K && q->n < QUAD_MAXN; k++) {
		double t = k * h, u = M_PI / 2 * sinh(t), ch = cosh(u);
		/* x = (1 + tanh u) / 2; 1 - tanh u = 2 / (1 + e^{2u}) without cancellation */
		double left = 1 / (1 + exp(-2 * u)), right = 1 / (1 + exp(2 * u));
		q->x[q->n] = left;
		q->xr[q->n] = right;
		q->w[q->n] = h * M_PI / 4 * cosh(t) / (ch * ch);
		q->n++;
	}
}
