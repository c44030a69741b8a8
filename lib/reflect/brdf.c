/* brdf.c: the analytic models of formats/rho.md. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "brdf.h"
#include "util.h"

static const char *names[] = {"lambert", "ward", "phong", "ggx", "abc"};

int brdf_model_parse(const char *s)
{
	int i;
	for (i = 0; i < 5; i++)
		if (!strcmp(s, names[i]))
			return i;
	return -1;
}

const char *brdf_model_name(int model) { return names[model]; }

double fresnel_dielectric(double c, double ior)
{
	double g2 = ior * ior - 1 + c * c, g, a, b;
	if (g2 < 0)
		return 1;   /* total internal reflection */
	g = sqrt(g2);
	a = (g - c) / (g + c);
	b = (c * (g + c) - 1) / (c * (g - c) + 1);
	return 0.5 * a * a * (1 + b * b);
}

int brdf_check(const struct brdf *b, char *err, unsigned long errlen)
{
	int c;
	for (c = 0; c < 3; c++) {
		ERRF_UNLESS(isfinite(b->kd[c]) && b->kd[c] >= 0, "kd must be finite and >= 0");
		ERRF_UNLESS(isfinite(b->ks[c]) && b->ks[c] >= 0, "ks must be finite and >= 0");
		ERRF_UNLESS(isfinite(b->f0[c]) && b->f0[c] >= 0 && b->f0[c] <= 1, "f0 must be in [0, 1]");
		ERRF_UNLESS(isfinite(b->A[c]) && b->A[c] >= 0, "A must be finite and >= 0");
	}
	if (b->model == BRDF_WARD || b->model == BRDF_GGX)
		ERRF_UNLESS(isfinite(b->alpha) && b->alpha > 0, "roughness alpha must be finite and > 0 (got %g)", b->alpha);
	if (b->model == BRDF_PHONG)
		ERRF_UNLESS(isfinite(b->n) && b->n >= 0, "Phong exponent n must be finite and >= 0");
	if (b->model == BRDF_ABC) {
		ERRF_UNLESS(isfinite(b->B) && b->B >= 0, "B must be finite and >= 0");
		ERRF_UNLESS(isfinite(b->C) && b->C > 0, "C must be finite and > 0");
	}
	if (b->model == BRDF_ABC || (b->model == BRDF_GGX && b->fresnel == FRESNEL_EXACT))
		ERRF_UNLESS(isfinite(b->ior) && b->ior > 1, "index of refraction must be > 1");
	return 0;
}

static double smith_ggx_g1(double cos_v, double a2)
{
	double t2 = (1 - cos_v * cos_v) / (cos_v * cos_v);
	return 2 / (1 + sqrt(1 + a2 * t2));
}

void brdf_eval(const struct brdf *b, const double i[3], const double o[3], double f[3])
{
	double h[3] = {i[0] + o[0], i[1] + o[1], i[2] + o[2]}, len, ch, cd, spec[3] = {0, 0, 0};
	int c;
	len = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
	h[0] /= len, h[1] /= len, h[2] /= len;
	ch = h[2];                                    /* cos theta_h */
	cd = i[0] * h[0] + i[1] * h[1] + i[2] * h[2]; /* cos theta_d */
	switch (b->model) {
	case BRDF_WARD: {
		double t2 = (1 - ch * ch) / (ch * ch), a2 = b->alpha * b->alpha;
		double s = exp(-t2 / a2) / (4 * M_PI * a2 * sqrt(i[2] * o[2]));
		for (c = 0; c < 3; c++)
			spec[c] = b->ks[c] * s;
		break;
	}
	case BRDF_PHONG: {
		double s = (b->n + 2) / (2 * M_PI) * pow(ch, b->n);
		for (c = 0; c < 3; c++)
			spec[c] = b->ks[c] * s;
		break;
	}
	case BRDF_GGX: {
		double a2 = b->alpha * b->alpha, c2 = ch * ch, t = c2 * (a2 - 1) + 1;
		double D = a2 / (M_PI * t * t);
		double G = smith_ggx_g1(i[2], a2) * smith_ggx_g1(o[2], a2);
		double s = D * G / (4 * i[2] * o[2]);
		for (c = 0; c < 3; c++) {
			double F = b->fresnel == FRESNEL_EXACT ? b->ks[c] * fresnel_dielectric(cd, b->ior)
				   : b->f0[c] + (1 - b->f0[c]) * pow(1 - cd, 5);
			spec[c] = F * s;
		}
		break;
	}
	case BRDF_ABC: {
		double G = fmin(1, fmin(2 * ch * i[2] / cd, 2 * ch * o[2] / cd));
		double F = fresnel_dielectric(cd, b->ior);
		double s = F * G / (M_PI * i[2] * o[2]);
		for (c = 0; c < 3; c++)
			spec[c] = s * b->A[c] / pow(1 + b->B * (1 - ch), b->C);
		break;
	}
	}
	for (c = 0; c < 3; c++)
		f[c] = b->kd[c] / M_PI + spec[c];
}
