/* angular.h: the matrix A(theta_o, theta_h) of thesis eq. 2.2: I = A rho renders a
 * sphere of one isotropic BRDF under a radially symmetric environment whose axis is
 * the (orthographic) viewer's direction. */
#ifndef APPFAB_ANGULAR_H
#define APPFAB_ANGULAR_H

#include "afs.h"
#include "env.h"

/* The cell of [0, pi/2] that sample h of a theta axis stands for: cells meet
 * halfway between samples (for midpoint sampling, the N equal cells). */
void theta_cell(const struct afs_axis *ax, int64_t h, double *lo, double *hi);
/* A[o * nh + h] = int over cell h of a(theta_o, theta_h) dtheta_h: rho is taken as
 * constant over each cell. */
void env_matrix(const struct env *e, const struct afs_axis *theta_o,
                const struct afs_axis *theta_h, double *A);
/* a(theta_o, theta_h) itself, the integrand over theta_h (for tests). */
double env_kernel(const struct env *e, double theta_o, double theta_h);
/* sin and cos of x in [0, pi/2] as the matrix's phi_h lines take them, by series
 * rather than libm (for tests). */
void angular_sincos(double x, double *s, double *c);

#endif
