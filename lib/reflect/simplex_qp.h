/* simplex_qp.h: min g.d + d.H.d/2 subject to sum d = 0 and x + d >= 0, by a primal
 * active-set method: the step a Newton method takes on the ink simplex. */
#ifndef APPFAB_SIMPLEX_QP_H
#define APPFAB_SIMPLEX_QP_H

/* H is n x n symmetric positive definite (row-major), x feasible (on the simplex).
 * Writes the step into d and, when mu is not NULL, the multiplier of sum d = 0 (the
 * bound multipliers are then g + mu + H d, zero on the free variables); returns the
 * active-set iterations, or -1 when the equality systems were singular. */
int simplex_qp(int n, const double *H, const double *g, const double *x, double *d, double *mu);

#endif
