/* rho.h: reducing a full isotropic BRDF to a rho(theta_h) curve (formats/rho.md). */
#ifndef APPFAB_RHO_H
#define APPFAB_RHO_H

#include "afs.h"
#include "brdf.h"
#include "merl.h"

enum { REDUCE_MEAN, REDUCE_SLICE };

/* Which difference angles a rho value stands for. MEAN averages over the MERL grid's
 * theta_d samples up to theta_d (solid-angle weights) and all phi_d; SLICE takes the
 * one theta_d sample nearest theta_d, at phi_d = 90 degrees. Configurations below
 * the horizon are left out of both. */
struct reduction {
	int kind;
	double theta_d;   /* radians */
};

/* "mean:45" or "slice:10" (degrees); 0 or -1 if malformed. */
int reduction_parse(const char *s, struct reduction *r);
void reduction_format(const struct reduction *r, char *buf, unsigned long len);

/* rho[3 * t + c] for each sample t of the theta_h axis: the sin(theta_h)-weighted
 * mean over the sample's cell (lib/reflect/angular.h), which is what I = A rho assumes.
 * Returns -1 when a cell has no configuration above the horizon in the reduction
 * (its index in *bad). */
int rho_from_brdf(const struct brdf *b, const struct reduction *r, const struct afs_axis *theta_h,
                  double *rho, int *bad);
/* The same reduction of tabulated MERL data; theta_h between grid samples is
 * interpolated linearly in the sqrt-mapped index, as the grid was laid out. */
int rho_from_merl(const struct merl *m, const struct reduction *r, const struct afs_axis *theta_h,
                  double *rho, int *bad);

#endif
