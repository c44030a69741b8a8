/* field_schedule.c: circular, spiral and line fields, the circular reset and the cure. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "field_schedule.h"
#include "magnet.h"
#include "util.h"

const char *const plan_channels[PLAN_CHANNELS] = {"schedule", "nx", "ny", "nz", "intensity", "tau", "ax",
						  "ay", "az", "freq_hz", "align_s", "cure_s"};
static const char *names[] = {"reset", "circular", "spiral", "line", "cure"};

const char *schedule_name(int kind) { return names[kind]; }

void schedule_field(const struct pass *p, double t, double B[3])
{
	static const double z[3] = {0, 0, 1};
	double w = 2 * M_PI * p->freq, u[3], v[3], c[3], f, l;
	int k;
	const double *n = p->kind == SCHED_RESET ? z : p->n;
	if (p->kind == SCHED_CURE) {
		B[0] = B[1] = B[2] = 0;
		return;
	}
	perpendicular_basis(n, u, v);
	for (k = 0; k < 3; k++)
		c[k] = u[k] * sin(w * t) + v[k] * cos(w * t);
	if (p->kind == SCHED_RESET || p->kind == SCHED_CIRCULAR) {
		for (k = 0; k < 3; k++)
			B[k] = p->intensity * c[k];
		return;
	}
	if (p->kind == SCHED_LINE && t >= p->align_s / 2) {
		/* the second half of a line pass: oscillate along the tangent */
		for (k = 0; k < 3; k++)
			B[k] = p->intensity * p->a[k] * sin(w * t);
		return;
	}
	/* spiral (and the first half of a line pass): a thresholded Gaussian from the
	 * circular field towards the normal, renormalised. The thesis measured spirals
	 * about z only and conjectures that a tilted one moves towards its normal
	 * (3.6.3): unmeasured (formats/field-plan.md). */
	{
		double span = p->kind == SCHED_LINE ? p->align_s / 2 : p->align_s, s = span / 3;
		f = fmax(exp(-(t / s) * (t / s)), 1 - p->tau);
	}
	for (k = 0; k < 3; k++)
		B[k] = f * c[k] + (1 - f) * n[k];
	l = sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]);
	for (k = 0; k < 3; k++)
		B[k] *= p->intensity / l;
}

void pass_to_row(const struct pass *p, double *r)
{
	r[0] = p->kind;
	memcpy(r + 1, p->n, 3 * sizeof *r);
	r[4] = p->intensity, r[5] = p->tau;
	memcpy(r + 6, p->a, 3 * sizeof *r);
	r[9] = p->freq, r[10] = p->align_s, r[11] = p->cure_s;
}

int pass_from_row(const double *r, struct pass *p, char *err, unsigned long errlen)
{
	double ln, la;
	p->kind = (int)r[0];
	ERRF_UNLESS(r[0] == p->kind && p->kind >= SCHED_RESET && p->kind <= SCHED_CURE, "unknown schedule %g", r[0]);
	memcpy(p->n, r + 1, 3 * sizeof *r);
	p->intensity = r[4], p->tau = r[5];
	memcpy(p->a, r + 6, 3 * sizeof *r);
	p->freq = r[9], p->align_s = r[10], p->cure_s = r[11];
	ln = sqrt(p->n[0] * p->n[0] + p->n[1] * p->n[1] + p->n[2] * p->n[2]);
	la = sqrt(p->a[0] * p->a[0] + p->a[1] * p->a[1] + p->a[2] * p->a[2]);
	ERRF_UNLESS(p->kind == SCHED_CURE || (p->intensity > 0 && p->intensity <= 1), "intensity %g is outside (0, 1]", p->intensity);
	ERRF_UNLESS(p->tau >= 0 && p->tau <= 1, "tau %g is outside [0, 1]", p->tau);
	ERRF_UNLESS(p->kind == SCHED_CURE || p->kind == SCHED_RESET || fabs(ln - 1) < 1e-6, "the normal is not a unit vector");
	ERRF_UNLESS(p->kind != SCHED_LINE || fabs(la - 1) < 1e-6, "the tangent is not a unit vector");
	ERRF_UNLESS(p->kind == SCHED_CURE || (p->freq > 0 && p->freq <= 50), "frequency %g Hz is outside (0, 50]", p->freq);
	ERRF_UNLESS(p->align_s >= 0 && p->cure_s >= 0 && p->align_s + p->cure_s <= 3600, "times must be in [0, 3600] s");
	return 0;
}

/* For the person at the printer: passes by schedule, tilt range, printing time. */
void schedule_summary(const double *plan, int np)
{
	int count[5] = {0}, p;
	double lo = 90, hi = 0, t = 0;
	char err[256];
	for (p = 0; p < np; p++) {
		struct pass ps;
		pass_from_row(plan + (size_t)p * PLAN_CHANNELS, &ps, err, sizeof err);
		count[ps.kind]++;
		t += ps.align_s + ps.cure_s;
		if (ps.kind == SCHED_CIRCULAR || ps.kind == SCHED_SPIRAL) {
			double tilt = acos(fmin(1, ps.n[2])) * 180 / M_PI;
			lo = fmin(lo, tilt), hi = fmax(hi, tilt);
		}
	}
	warn("%d passes (%d reset, %d circular, %d spiral, %d line, %d final cure), tilt %.0f to %.0f degrees, "
	     "%ld s of printing (%ld min %02ld s)", np, count[SCHED_RESET], count[SCHED_CIRCULAR], count[SCHED_SPIRAL],
	     count[SCHED_LINE], count[SCHED_CURE], lo > hi ? 0 : lo, lo > hi ? 0 : hi, lround(t), lround(t) / 60, lround(t) % 60);
}
