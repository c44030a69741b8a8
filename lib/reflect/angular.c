/* angular.c: numerical integration of A. The variables are the half vector's
 * (theta_h, phi_h) in the surface frame with the view at (theta_o, 0). Three things
 * make the integrand hard, and each sits at a breakpoint we integrate up to, never
 * across: the 1/f singularity at h = view (theta_h = theta_o, phi_h = 0, where
 * the inner integral grows like log|theta_h - theta_o|), and the horizon's kinks at
 * theta_h = pi/4 -+ theta_o/2, where the phi_h range starts to shrink and where it
 * closes. Tanh-sinh on each piece treats those ends with double-exponential
 * convergence. */
#include <math.h>
#include <string.h>

#include "angular.h"
#include "tanh_sinh.h"
#include "vec4.h"

static struct quad_rule rule;
static int rule_ready;

static void ensure_rule(void)
{
	if (!rule_ready) {
		quad_rule_init(&rule, 1.0 / 8, 3.0);
		rule_ready = 1;
	}
}

void theta_cell(const struct afs_axis *ax, int64_t h, double *lo, double *hi)
{
	double x = afs_axis_coord(ax, h);
	*lo = h == 0 ? 0 : 0.5 * (x + afs_axis_coord(ax, h - 1));
	*hi = h == ax->count - 1 ? M_PI / 2 : 0.5 * (x + afs_axis_coord(ax, h + 1));
	if (ax->sampling == AFS_MIDPOINT) {
		double step = (ax->b - ax->a) / (double)ax->count;
		/* each boundary computed one way for both its cells, so a theta_o on
		 * it falls in exactly one of them */
		*lo = ax->a + (double)h * step;
		*hi = h == ax->count - 1 ? ax->b : ax->a + (double)(h + 1) * step;
	}
}

/* sin and cos of x in [0, pi/2] by their Taylor series to x^23 and x^22 (the first
 * terms left out are under 1e-19), in a form compilers vectorise, where libm's
 * sincos is a call per node. The sine is x times a series in x^2, so it keeps its
 * relative precision at the tiny angles tanh-sinh puts next to the singular point. */
#define R2(n) (1.0 / ((n) * ((n) + 1)))
static const double sin_r[12] = {0, R2(2), R2(4), R2(6), R2(8), R2(10), R2(12), R2(14), R2(16), R2(18), R2(20), R2(22)};
static const double cos_r[12] = {0, R2(1), R2(3), R2(5), R2(7), R2(9), R2(11), R2(13), R2(15), R2(17), R2(19), R2(21)};
#undef R2

static inline __attribute__((always_inline)) void sincos_quadrant(double x, double *s, double *c)
{
	double x2 = x * x, ps = 1, pc = 1;
	int j;
	for (j = 11; j >= 1; j--) {
		ps = 1 - x2 * sin_r[j] * ps;
		pc = 1 - x2 * cos_r[j] * pc;
	}
	*s = x * ps;
	*c = pc;
}

void angular_sincos(double x, double *s, double *c)
{
	sincos_quadrant(x, s, c);
}

/* The integrand along one phi_h line, theta_h = to + delta, phi from 0 to pm:
 * int_0^pm E(2 td) cos_i cos_td dphi, td the angle between h and the view. td is
 * carried by s = sin(td / 2), half their chord, so cos td and sin td need no
 * transcendental and only a profile's E(2 td) needs td itself. The chord is formed
 * free of cancellation near the singular point h = view. For 1/f the E sin(td)
 * factor is scale cos td, so the loop has no call left and runs by vectors; the
 * 1/sin(td) left over is integrable, and the breakpoints take care of it. */
static inline __attribute__((always_inline)) double line_term(const struct env *e, int invf, const double *g,
								double sp, double cp)
{
	double dx = -2 * g[0] * sp * sp + g[3], dy = 2 * g[0] * sp * cp;
	double s = 0.5 * sqrt(dx * dx + dy * dy + g[4] * g[4]);
	s = s < 1 ? s : 1;
	double ctd = 1 - 2 * s * s, std = 2 * s * sqrt(1 - s * s), cos_i = 2 * ctd * g[1] - g[2];
	double es = invf ? e->scale * ctd : env_e_sin(e, s, std, ctd);
	return cos_i > 0 && ctd > 0 && std != 0 ? es / std * cos_i * ctd : 0;
}

static inline __attribute__((always_inline)) double phi_line_body(const struct env *e, double to, double th, double pm)
{
	/* sin th, cos th, cos to, and the chord's two terms that are fixed along the line */
	double s2 = sin((th - to) / 2), sp[QUAD_MAXN], cp[QUAD_MAXN], t = 0;
	double g[5] = {sin(th), cos(th), cos(to), 2 * cos((th + to) / 2) * s2, -2 * sin((th + to) / 2) * s2};
	int k;
	#pragma omp simd
	for (k = 0; k < rule.n; k++)
		sincos_quadrant(rule.x[k] * pm / 2, &sp[k], &cp[k]);
	/* the terms by vectors, their sum in order, so no vector width changes it */
	if (e->kind == ENV_INVF) {
		#pragma omp simd
		for (k = 0; k < rule.n; k++)
			sp[k] = rule.w[k] * line_term(e, 1, g, sp[k], cp[k]);
	} else
		for (k = 0; k < rule.n; k++)
			sp[k] = rule.w[k] * line_term(e, 0, g, sp[k], cp[k]);
	for (k = 0; k < rule.n; k++)
		t += sp[k];
	return t;
}

FMA_VARIANTS_RET(double, phi_line, (const struct env *e, double to, double th, double pm), (e, to, th, pm))

static double phi_line(const struct env *e, double to, double th, double pm)
{
	return FMA_PICK(phi_line)(e, to, th, pm);
}

static double phi_max(double to, double th)
{
	double K;
	if (sin(to) == 0)
		return th < M_PI / 4 ? M_PI : 0;
	K = -cos(to) * cos(2 * th) / (sin(to) * sin(2 * th));
	if (K <= -1)
		return M_PI;
	if (K >= 1)
		return 0;
	return acos(K);
}

double env_kernel(const struct env *e, double to, double th)
{
	double pm;
	ensure_rule();
	pm = phi_max(to, th);
	if (pm <= 0)
		return 0;
	return 4 * sin(th) * 2 * pm * phi_line(e, to, th, pm);
}

/* int_a^b a(to, th) dth with the singular or kinked points only at a or b. */
static double piece(const struct env *e, double to, double a, double b)
{
	double s = 0, L = b - a;
	int i;
	for (i = 0; i < rule.n; i++) {
		/* take theta_h from the nearer end so delta keeps its precision */
		double th = rule.x[i] < 0.5 ? a + rule.x[i] * L : b - rule.xr[i] * L;
		double pm = phi_max(to, th);
		if (pm > 0)
			s += rule.w[i] * 4 * sin(th) * 2 * pm * phi_line(e, to, th, pm);
	}
	return s * L;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

#include <stdlib.h>

void env_matrix(const struct env *e, const struct afs_axis *theta_o,
                const struct afs_axis *theta_h, double *A)
{
	int64_t no = theta_o->count, nh = theta_h->count, o;
	ensure_rule();
	memset(A, 0, (size_t)(no * nh) * sizeof *A);
	#pragma omp parallel for schedule(dynamic)
	for (o = 0; o < no; o++) {
		double to = afs_axis_coord(theta_o, o), lo, hi;
		int64_t h;
		if (e->kind == ENV_POINT) {
			/* all light from the viewer: the half vector is the view, theta_h =
			 * theta_o, read from the curve between its two nearest samples (one
			 * cell's sample alone was 7% off a glossy curve on 360 cells seen on
			 * 90 rows); beyond the first or last sample, that sample */
			int64_t h1 = 0;
			double t = 0;
			while (h1 < nh && afs_axis_coord(theta_h, h1) <= to)
				h1++;
			if (h1 == 0)
				A[o * nh] = e->scale * cos(to);
			else if (h1 == nh)
				A[o * nh + nh - 1] = e->scale * cos(to);
			else {
				double a = afs_axis_coord(theta_h, h1 - 1), b = afs_axis_coord(theta_h, h1);
				t = (to - a) / (b - a);
				A[o * nh + h1 - 1] = e->scale * cos(to) * (1 - t);
				A[o * nh + h1] += e->scale * cos(to) * t;
			}
			continue;
		}
		for (h = 0; h < nh; h++) {
			theta_cell(theta_h, h, &lo, &hi);
			double br[5] = {lo, to, M_PI / 4 - to / 2, M_PI / 4 + to / 2, hi};
			int nb = 5, k;
			double s = 0;
			qsort(br, (size_t)nb, sizeof *br, cmp_double);
			for (k = 0; k + 1 < nb; k++) {
				double a = br[k] < lo ? lo : br[k], b = br[k + 1] > hi ? hi : br[k + 1];
				if (b > a)
					s += piece(e, to, a, b);
			}
			A[o * nh + h] = s;
		}
	}
}
