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

/* The inner integrand at phi (radians), given theta_h = to + delta exactly. */
static double inner(const struct env *e, double to, double th, double delta, double phi)
{
	double sto = sin(to), cto = cos(to), sth = sin(th), cth = cos(th);
	double sp2 = sin(phi / 2), s2 = sin(delta / 2), c2 = cos(to + delta / 2), sm = sin(to + delta / 2);
	/* |h - view|, free of cancellation near the singular point */
	double dx = -2 * sth * sp2 * sp2 + 2 * c2 * s2, dy = sth * sin(phi), dz = -2 * sm * s2;
	double chord = sqrt(dx * dx + dy * dy + dz * dz);
	double td = 2 * asin(fmin(1, chord / 2)), std = sin(td), ctd = cos(td);
	double cos_i = 2 * ctd * cth - cto;
	(void)sto;
	if (cos_i <= 0 || ctd <= 0)
		return 0;
	/* E(2 td) cos_i cos_td, with E sin(td) / sin(td) split so 1/f stays finite:
	 * the 1/sin(td) left over is integrable and taken care of by the breakpoints */
	if (std == 0)
		return 0;
	return env_e_sin(e, td, std, ctd) / std * cos_i * ctd;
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
	double pm, s = 0;
	int i;
	ensure_rule();
	pm = phi_max(to, th);
	if (pm <= 0)
		return 0;
	for (i = 0; i < rule.n; i++)
		s += rule.w[i] * inner(e, to, th, th - to, rule.x[i] * pm);
	return 4 * sin(th) * 2 * pm * s;
}

/* int_a^b a(to, th) dth with the singular or kinked points only at a or b. */
static double piece(const struct env *e, double to, double a, double b)
{
	double s = 0, L = b - a;
	int i;
	for (i = 0; i < rule.n; i++) {
		/* take theta_h from the nearer end so delta keeps its precision */
		double th = rule.x[i] < 0.5 ? a + rule.x[i] * L : b - rule.xr[i] * L;
		double pm = phi_max(to, th), t = 0;
		int k;
		if (pm <= 0)
			continue;
		for (k = 0; k < rule.n; k++)
			t += rule.w[k] * inner(e, to, th, th - to, rule.x[k] * pm);
		s += rule.w[i] * 4 * sin(th) * 2 * pm * t;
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
		for (h = 0; h < nh; h++) {
			theta_cell(theta_h, h, &lo, &hi);
			if (e->kind == ENV_POINT) {
				/* all light from the viewer: the mirror half vector is the view,
				 * in the one cell [lo, hi) that holds theta_o (the last one closed) */
				if (to >= lo && (to < hi || (h == nh - 1 && to <= hi)))
					A[o * nh + h] = e->scale * cos(to);
				continue;
			}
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
