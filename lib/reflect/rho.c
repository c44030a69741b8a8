/* rho.c: the rho(theta_h) reduction, one code path for models and tables: both are
 * sampled at the same (theta_d, phi_d) grid points and weighted the same way. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "angular.h"
#include "rho.h"
#include "rusinkiewicz.h"

/* phi_d is smooth for isotropic BRDFs: every 4th MERL column (4 degrees) suffices */
#define PHI_STRIDE 4

int reduction_parse(const char *s, struct reduction *r)
{
	char *end;
	double deg;
	if (!strncmp(s, "mean:", 5))
		r->kind = REDUCE_MEAN;
	else if (!strncmp(s, "slice:", 6))
		r->kind = REDUCE_SLICE;
	else
		return -1;
	deg = strtod(strchr(s, ':') + 1, &end);
	if (*end || !(deg >= 0 && deg < 90))
		return -1;
	r->theta_d = deg * M_PI / 180;
	return 0;
}

void reduction_format(const struct reduction *r, char *buf, unsigned long len)
{
	snprintf(buf, len, "%s:%.17g", r->kind == REDUCE_MEAN ? "mean" : "slice", r->theta_d * 180 / M_PI);
}

/* The theta_d indices a reduction uses, and their weights. */
static int td_range(const struct reduction *r, int *j0, int *j1)
{
	int j = (int)lround(r->theta_d / (M_PI / 2) * MERL_NTD);
	if (j > MERL_NTD - 1)
		j = MERL_NTD - 1;
	if (r->kind == REDUCE_SLICE)
		*j0 = *j1 = j;
	else
		*j0 = 0, *j1 = j;
	return 0;
}

static double td_weight(const struct reduction *r, int j)
{
	/* solid angle of the theta_d ring, sin at the ring's centre */
	return r->kind == REDUCE_SLICE ? 1 : sin(merl_theta_d(j) + M_PI / 4 / MERL_NTD);
}

/* One sample of the reduction: theta_h with its sine and cosine, the MERL grid's
 * theta_d and phi_d indices, and the sines and cosines of the grid's angles, taken
 * once a reduction rather than at each of its 700,000 samples. */
struct rsample {
	double th, sth, cth;
	int j, k;
	const double *std, *ctd, *spd, *cpd;
};

typedef int (*sample_fn)(const void *ctx, const struct rsample *s, double f[3]);

/* Gauss-Legendre nodes and weights on [0, 1]: four per theta_h cell, so a highlight
 * narrower than a cell still adds its share to the cell's value. */
static const double gl_x[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263};
static const double gl_w[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269};

static int reduce(sample_fn fn, const void *ctx, const struct reduction *r,
                  const struct afs_axis *theta_h, double *rho, int *bad)
{
	int j0, j1, t, failed = -1, n = (int)theta_h->count;
	double std[MERL_NTD], ctd[MERL_NTD], wtd[MERL_NTD], spd[MERL_NPD], cpd[MERL_NPD];
	td_range(r, &j0, &j1);
	for (t = 0; t < MERL_NTD; t++)
		std[t] = sin(merl_theta_d(t)), ctd[t] = cos(merl_theta_d(t)), wtd[t] = td_weight(r, t);
	for (t = 0; t < MERL_NPD; t++)
		spd[t] = sin(merl_phi_d(t)), cpd[t] = cos(merl_phi_d(t));
	#pragma omp parallel for schedule(dynamic)
	for (t = 0; t < n; t++) {
		double acc[3] = {0, 0, 0}, wsum = 0, f[3], lo, hi;
		int g, j, k, c, k0 = r->kind == REDUCE_SLICE ? MERL_NPD / 2 : 0;
		int k1 = r->kind == REDUCE_SLICE ? MERL_NPD / 2 : MERL_NPD - 1;
		theta_cell(theta_h, t, &lo, &hi);
		for (g = 0; g < 4; g++) {
			double th = lo + gl_x[g] * (hi - lo), wg = gl_w[g] * sin(th);
			struct rsample sm = {th, sin(th), cos(th), 0, 0, std, ctd, spd, cpd};
			for (j = j0; j <= j1; j++)
				for (k = k0; k <= k1; k += PHI_STRIDE) {
					double w = wg * wtd[j];
					sm.j = j, sm.k = k;
					if (!fn(ctx, &sm, f))
						continue;
					for (c = 0; c < 3; c++)
						acc[c] += w * f[c];
					wsum += w;
				}
		}
		if (wsum == 0) {
			#pragma omp critical
			if (failed < 0 || t < failed)
				failed = t;
			continue;
		}
		for (c = 0; c < 3; c++)
			rho[3 * t + c] = acc[c] / wsum;
	}
	if (failed >= 0) {
		*bad = failed;
		return -1;
	}
	return 0;
}

static int sample_brdf(const void *ctx, const struct rsample *s, double f[3])
{
	double wi[3], wo[3];
	if (!rusink_dirs_sc(s->sth, s->cth, s->std[s->j], s->ctd[s->j], s->spd[s->k], s->cpd[s->k], wi, wo))
		return 0;
	brdf_eval(ctx, wi, wo, f);
	return 1;
}

int rho_from_brdf(const struct brdf *b, const struct reduction *r, const struct afs_axis *theta_h,
                  double *rho, int *bad)
{
	return reduce(sample_brdf, b, r, theta_h, rho, bad);
}

static int sample_merl(const void *ctx, const struct rsample *s, double f[3])
{
	const struct merl *m = ctx;
	double x = sqrt(s->th / (M_PI / 2)) * MERL_NTH, w;
	int j = s->j, k = s->k;
	int i = (int)floor(x), c;
	if (i >= MERL_NTH - 1)
		i = MERL_NTH - 1, x = i;
	w = x - i;
	for (c = 0; c < 3; c++) {
		double a = merl_at(m, c, i, j, k), b = w > 0 ? merl_at(m, c, i + 1, j, k) : a;
		if (a < 0 && b < 0)
			return 0;
		if (a < 0)
			f[c] = b;
		else if (b < 0)
			f[c] = a;
		else
			f[c] = (1 - w) * a + w * b;
	}
	return 1;
}

int rho_from_merl(const struct merl *m, const struct reduction *r, const struct afs_axis *theta_h,
                  double *rho, int *bad)
{
	return reduce(sample_merl, m, r, theta_h, rho, bad);
}
