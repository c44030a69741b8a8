/* env.c: the environments of env-precompute. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "env.h"

void env_init_invf(struct env *e)
{
	memset(e, 0, sizeof *e);
	e->kind = ENV_INVF;
	/* 2 int_0^{pi/2} cos(t) sin(t) / tan(t/2) dt = 2 int cos(t) (1 + cos t) dt = 2 + pi/2 */
	e->scale = 1 / (2 + M_PI / 2);
	strcpy(e->name, "1/f");
}

void env_init_point(struct env *e)
{
	memset(e, 0, sizeof *e);
	e->kind = ENV_POINT;
	e->scale = M_PI;   /* a delta of power pi at the viewer: rho = 1/pi gives 1 */
	strcpy(e->name, "point");
}

double env_radiance(const struct env *e, double theta)
{
	int lo = 0, hi, mid;
	double w;
	if (e->kind == ENV_INVF)
		return theta <= 0 ? INFINITY : e->scale / tan(theta / 2);
	if (e->kind == ENV_POINT)
		return 0;
	if (theta <= e->theta[0])
		return e->scale * e->val[0];
	if (theta >= e->theta[e->n - 1])
		return e->scale * e->val[e->n - 1];
	hi = e->n - 1;
	while (hi - lo > 1) {
		mid = (lo + hi) / 2;
		if (e->theta[mid] <= theta)
			lo = mid;
		else
			hi = mid;
	}
	w = (theta - e->theta[lo]) / (e->theta[hi] - e->theta[lo]);
	return e->scale * ((1 - w) * e->val[lo] + w * e->val[hi]);
}

double env_e_sin(const struct env *e, double half_chord, double sin_td, double cos_td)
{
	if (e->kind == ENV_INVF)
		return e->scale * cos_td;   /* sin(td) / tan(td) */
	return env_radiance(e, 4 * asin(half_chord)) * sin_td;
}

int env_init_profile(struct env *e, int n, double *theta, double *val, const char *name)
{
	double s = 0;
	int i, steps = 20000;
	memset(e, 0, sizeof *e);
	e->kind = ENV_PROFILE;
	e->n = n;
	e->theta = theta;
	e->val = val;
	e->scale = 1;
	snprintf(e->name, sizeof e->name, "%s", name);
	for (i = 0; i < n; i++)
		if (!isfinite(theta[i]) || !isfinite(val[i]) || val[i] < 0 || (i && theta[i] <= theta[i - 1]))
			return -1;
	/* the midpoint rule on a fine grid: O(h^2) even across the profile's kinks */
	for (i = 0; i < steps; i++) {
		double t = (i + 0.5) * (M_PI / 2) / steps;
		s += 2 * env_radiance(e, t) * cos(t) * sin(t) * (M_PI / 2) / steps;
	}
	if (!(s > 0))
		return -1;
	e->scale = 1 / s;
	return 0;
}
