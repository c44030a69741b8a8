/* lobe_inverse.c: the empirical lobe model run backwards. */
#include <math.h>
#include <string.h>

#include "lobe_model.h"
#include "lobe_inverse.h"

/* the width constants in use (lobe_model.h) */
#define K (lobe_k()->v)

double target_tilt_deg(const double n[3]) { return acos(fmax(-1, fmin(1, n[2]))) * 180 / M_PI; }

void target_width_range(double tilt, double reach, int aniso, double *lo, double *hi)
{
	*lo = K[LOBE_K_UNALIGNED] - K[LOBE_K_DROP] * reach + K[LOBE_K_TILT] * tilt;
	*hi = *lo + K[LOBE_K_SPIRAL] * lobe_spiral_step(1);
	if (aniso)
		*lo += K[LOBE_K_SPIRAL] * lobe_spiral_step(LOBE_LINE_MIN_TAU);
}

/* The spiral threshold whose widening is s of the full spiral widening. */
static double tau_for_step(double s)
{
	double s0 = lobe_spiral_step(0), s1 = lobe_spiral_step(1), tau;
	s = fmin(fmax(s, s0), s1);
	tau = LOBE_SPIRAL_STEP_TAU + LOBE_SPIRAL_STEP_WIDTH * log(s / (1 - s));
	return fmin(fmax(tau, 0), 1);
}

int pass_for_target(const struct flake_target *t, double imax, double full_mt, struct pass *p)
{
	double reach = lobe_level(imax, full_mt);
	double tilt = target_tilt_deg(t->n), lo, hi, w = t->width, top;
	int clipped = 0;
	target_width_range(tilt, reach, t->aniso, &lo, &hi);
	if (w > 0 && (w < lo - 1e-9 || w > hi + 1e-9))
		clipped = 1;
	w = fmin(fmax(w, lo), hi);
	memcpy(p->n, t->n, sizeof p->n);
	p->intensity = imax, p->tau = 0;
	memset(p->a, 0, sizeof p->a);
	/* the widest a circular field makes: at the weakest intensity used */
	top = K[LOBE_K_UNALIGNED] - K[LOBE_K_DROP] * TARGET_MIN_INTENSITY + K[LOBE_K_TILT] * tilt;
	if (t->aniso) {
		double a[3] = {cos(t->phi), sin(t->phi), 0};
		/* a line field acts only on flakes a spiral has freed (thesis 3.6.4): at
		 * least the logo's tau = 0.45 (thesis 3.8), more for a wider lobe; the
		 * tangent stays in the print plane, the only one measured (3.7.3) */
		p->kind = SCHED_LINE;
		target_width_range(tilt, reach, 0, &lo, &hi);
		p->tau = fmax(LOBE_LINE_MIN_TAU, tau_for_step((w - lo) / K[LOBE_K_SPIRAL]));
		memcpy(p->a, a, sizeof a);
	} else if (w <= top) {
		p->kind = SCHED_CIRCULAR;
		/* the level the width needs, as a fraction of this plan's full field; the
		 * narrowest lobe takes the whole field even where it saturates */
		double level = fmin(reach, (K[LOBE_K_UNALIGNED] + K[LOBE_K_TILT] * tilt - w) / K[LOBE_K_DROP]);
		p->intensity = level >= reach - 1e-12 ? imax : level * LOBE_B_FULL_MT / full_mt;
	} else {
		p->kind = SCHED_SPIRAL;
		p->tau = tau_for_step((w - lo) / K[LOBE_K_SPIRAL]);
	}
	return clipped;
}
