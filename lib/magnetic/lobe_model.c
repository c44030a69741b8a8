/* lobe_model.c: the empirical lobe model (see lobe_model.h for where each number
 * comes from). */
#include <math.h>
#include <string.h>

#include "lobe_model.h"

double lobe_spiral_step(double tau) { return 1 / (1 + exp(-(tau - 0.3) / 0.03)); }

double lobe_level(double intensity, double full_mt) { return fmin(1, intensity * full_mt / LOBE_B_FULL_MT); }

void lobe_from_pass(const struct pass *p, double full_mt, struct lobe *l)
{
	double tilt, s;
	memset(l, 0, sizeof *l);
	memcpy(l->n, p->n, sizeof l->n);
	if (p->kind == SCHED_RESET || p->kind == SCHED_CURE)
		l->n[0] = l->n[1] = 0, l->n[2] = 1;
	tilt = acos(fmin(1, l->n[2])) * 180 / M_PI;
	l->width = LOBE_W_UNALIGNED - LOBE_W_DROP * lobe_level(p->intensity, full_mt) + LOBE_W_TILT * tilt;
	l->ratio = 1;
	l->radius = 0.2 * tilt;
	if (p->kind == SCHED_SPIRAL || p->kind == SCHED_LINE) {
		s = lobe_spiral_step(p->tau);
		l->width += LOBE_W_SPIRAL * s;
	}
	if (p->kind == SCHED_LINE) {
		/* after a circular field (no spiral) the flakes are already planar and the
		 * line field does nothing (thesis 3.6.4); after a spiral the thesis's polar
		 * plot (3.7.3: camera on the normal, light at 45 degrees elevation, so the
		 * half vector 22.5 degrees off) has axes 2.5 : 1. The lobe's widths take
		 * the ratio that makes that plot's: along the tangent the lobe at X falls
		 * by exp(-X / (R b)), across by exp(-X / b), and their quotient is P. */
		double P = 1 + (LOBE_LINE_RATIO - 1) * lobe_spiral_step(p->tau), r = 0.2 * tilt;
		double X = sqrt(LOBE_POLAR_HALF_DEG * LOBE_POLAR_HALF_DEG + r * r) - r, q = 1 - l->width * log(P) / X;
		l->ratio = q > 1 / LOBE_MAX_RATIO ? 1 / q : LOBE_MAX_RATIO;
		memcpy(l->t, p->a, sizeof l->t);
	}
	/* the same energy in a wider lobe is dimmer */
	l->amplitude = 9.5 * 9.5 / (l->width * l->width * l->ratio);
	if (p->kind == SCHED_SPIRAL || p->kind == SCHED_LINE)
		l->amplitude *= 1 - 0.7 * lobe_spiral_step(p->tau);
}

double lobe_eval(const struct lobe *l, const double h[3])
{
	double c = h[0] * l->n[0] + h[1] * l->n[1] + h[2] * l->n[2];
	double x = acos(fmax(-1, fmin(1, c))) * 180 / M_PI, b = l->width, r = l->radius;
	if (l->ratio != 1) {
		/* elliptical: the offset's part along the tangent sees the major width */
		double d[3] = {h[0] - c * l->n[0], h[1] - c * l->n[1], h[2] - c * l->n[2]};
		double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), ct = 0;
		if (len > 0)
			ct = (d[0] * l->t[0] + d[1] * l->t[1] + d[2] * l->t[2]) / len;
		b = l->width / sqrt(ct * ct / (l->ratio * l->ratio) + (1 - ct * ct));
	}
	return l->amplitude * exp(-(sqrt(x * x + r * r) - r) / b);
}
