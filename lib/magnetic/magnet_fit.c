/* magnet_fit.c: see magnet_fit.h. Each magnet is fitted alone, from the readings
 * taken with only it on: six parameters against three components a reading. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linsolve.h"
#include "magnet_fit.h"
#include "tsv.h"
#include "util.h"

static const char *const hall_head[8] = {"x_mm", "y_mm", "z_mm", "magnet", "current_A", "bx_mT", "by_mT", "bz_mT"};
/* a point read twice must agree to this, per ampere: a probe's noise and drift */
#define SAME_POINT_MM 1e-6
#define AGREE_MT_PER_A 0.5
#define AGREE_FRAC 0.05
#define MAX_FIELD_MT 500.0
#define MAX_POSITION_MM 100.0
#define MAX_CURRENT_A 5.0
#define MIN_CURRENT_A 0.01

/* One row into *r; 0, or -1 with the reader closed. */
static int read_reading(struct tsv *t, struct hall_reading *r)
{
	double v[8], b;
	int k;
	if (t->nf != 8)
		return tsv_fail(t, "%d fields, a reading has 8", t->nf);
	for (k = 0; k < 8; k++)
		if (tsv_num(t, k, 0, &v[k]) < 0)
			return -1;
	if (v[3] != floor(v[3]) || v[3] < 0 || v[3] >= NMAG)
		return tsv_fail(t, "magnet %g is not one of 0 to %d", v[3], NMAG - 1);
	if (!(fabs(v[4]) >= MIN_CURRENT_A && fabs(v[4]) <= MAX_CURRENT_A))
		return tsv_fail(t, "current %g A is outside %g to %g A (either sign)", v[4], MIN_CURRENT_A, MAX_CURRENT_A);
	for (k = 0; k < 3; k++)
		if (fabs(v[k]) > MAX_POSITION_MM)
			return tsv_fail(t, "position %g mm is more than %g mm from the centre", v[k], MAX_POSITION_MM);
	b = sqrt(v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
	if (b > MAX_FIELD_MT)
		return tsv_fail(t, "field %g mT is beyond what these magnets make (%g mT): not millitesla?", b, MAX_FIELD_MT);
	memcpy(r->x_mm, v, sizeof r->x_mm);
	r->magnet = (int)v[3], r->current_A = v[4];
	memcpy(r->B_mT, v + 5, sizeof r->B_mT);
	r->line = t->lineno;
	return 0;
}

/* Enough readings of each magnet, and a point read twice reads alike. */
static int check_readings(const char *path, const struct hall_readings *h, char *err, size_t errlen)
{
	int k, count[NMAG] = {0}, i, j;
	for (i = 0; i < h->n; i++)
		count[h->r[i].magnet]++;
	for (k = 0; k < NMAG; k++)
		ERRF_UNLESS(count[k] >= HALL_PARAMS,
		            "%s: magnet %d has %d readings: at least %d are needed to fit its %d parameters", path, k,
		            count[k], HALL_PARAMS, HALL_PARAMS);
	for (i = 0; i < h->n; i++)
		for (j = i + 1; j < h->n; j++) {
			const struct hall_reading *a = &h->r[i], *c = &h->r[j];
			double d = 0, big = 0;
			if (a->magnet != c->magnet || fabs(a->x_mm[0] - c->x_mm[0]) > SAME_POINT_MM ||
			    fabs(a->x_mm[1] - c->x_mm[1]) > SAME_POINT_MM || fabs(a->x_mm[2] - c->x_mm[2]) > SAME_POINT_MM)
				continue;
			for (k = 0; k < 3; k++) {
				double pa = a->B_mT[k] / a->current_A, pc = c->B_mT[k] / c->current_A;
				d = fmax(d, fabs(pa - pc)), big = fmax(big, fmax(fabs(pa), fabs(pc)));
			}
			ERRF_UNLESS(d <= AGREE_MT_PER_A + AGREE_FRAC * big,
			            "%s: lines %ld and %ld: magnet %d reads %.3g mT/A apart at the same point: the readings "
			            "are inconsistent", path, a->line, c->line, a->magnet, d);
		}
	return 0;
}

int hall_read(const char *path, struct hall_readings *h, char *err, size_t errlen)
{
	struct tsv t;
	int got;
	h->n = 0, h->r = NULL;
	if (tsv_open(&t, path, err, errlen) < 0)
		return -1;
	if (!tsv_header_is(&t, hall_head, 8))
		return tsv_fail(&t, "not a Hall-probe reading table (header x_mm y_mm z_mm magnet current_A bx_mT by_mT bz_mT)");
	while ((got = tsv_row(&t)) > 0) {
		h->r = xreallocarray(h->r, (size_t)h->n + 1, sizeof *h->r);
		if (read_reading(&t, &h->r[h->n]) < 0)
			break;
		h->n++;
	}
	tsv_close(&t);
	if (got != 0)
		return -1;
	ERRF_UNLESS(h->n, "%s: no readings", path);
	return check_readings(path, h, err, errlen);
}

void hall_write(FILE *fp, const struct hall_readings *h)
{
	int i, k;
	for (k = 0; k < 8; k++)
		fprintf(fp, "%s%c", hall_head[k], k < 7 ? '\t' : '\n');
	for (i = 0; i < h->n; i++) {
		const struct hall_reading *r = &h->r[i];
		fprintf(fp, "%.6g\t%.6g\t%.6g\t%d\t%.6g\t%.6f\t%.6f\t%.6f\n", r->x_mm[0], r->x_mm[1], r->x_mm[2], r->magnet,
		        r->current_A, r->B_mT[0], r->B_mT[1], r->B_mT[2]);
	}
}

void hall_free(struct hall_readings *h)
{
	free(h->r);
	h->r = NULL, h->n = 0;
}

/* in (0, 1), never 0: Box-Muller takes its logarithm */
static double uniform01(unsigned long long *seed) { return ((splitmix64(seed) >> 11) + 0.5) * 0x1p-53; }

void hall_simulate(const struct magnet_set *s, double half, double step, double current_A, double noise_mT,
                   unsigned long long seed, struct hall_readings *h)
{
	double mpa = magnet_strength_per_A();
	int k = (int)lround(2 * half / step) + 1, i, j, m, c;
	h->n = 0;
	h->r = xmalloc((size_t)k * k * NMAG * sizeof *h->r);
	for (m = 0; m < NMAG; m++)
		for (j = 0; j < k; j++)
			for (i = 0; i < k; i++) {
				struct hall_reading *r = &h->r[h->n++];
				r->x_mm[0] = -half + step * i, r->x_mm[1] = -half + step * j, r->x_mm[2] = 0;
				r->magnet = m, r->current_A = current_A, r->line = h->n + 1;
				magnet_field(s, m, mpa, r->x_mm, r->B_mT);
				for (c = 0; c < 3; c++) {
					/* Box-Muller: one normal deviate a pair of uniforms */
					double u1 = uniform01(&seed), u2 = uniform01(&seed);
					r->B_mT[c] = r->B_mT[c] * current_A + noise_mT * sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
				}
			}
}

/* Magnet m of the nominal set moved by q: face + q[0..2], axis tilted by q[3], q[4]
 * along the two directions across it, strength q[5]. */
static void apply(const struct magnet_set *nominal, int m, const double q[HALL_PARAMS], struct magnet_set *out)
{
	double u[3], v[3], a[3], l;
	int c;
	*out = *nominal;
	perpendicular_basis(nominal->axis[m], u, v);
	for (c = 0; c < 3; c++) {
		out->face_mm[m][c] = nominal->face_mm[m][c] + q[c];
		a[c] = nominal->axis[m][c] + q[3] * u[c] + q[4] * v[c];
	}
	l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
	for (c = 0; c < 3; c++)
		out->axis[m][c] = a[c] / l;
	out->strength[m] = q[5];
}

/* Residuals (model - reading, mT) of magnet m's readings; returns their sum of squares. */
static double residuals(const struct hall_readings *h, int m, const struct magnet_set *nominal, double mpa,
                        const double q[HALL_PARAMS], double *res)
{
	struct magnet_set s;
	double ss = 0;
	int i, c, n = 0;
	apply(nominal, m, q, &s);
	for (i = 0; i < h->n; i++) {
		double B[3];
		if (h->r[i].magnet != m)
			continue;
		magnet_field(&s, m, mpa, h->r[i].x_mm, B);
		for (c = 0; c < 3; c++, n++) {
			res[n] = B[c] * h->r[i].current_A - h->r[i].B_mT[c];
			ss += res[n] * res[n];
		}
	}
	return ss;
}

/* Levenberg-Marquardt from q = 0 offsets, the nominal strength. */
#define LM_ITERATIONS 60
#define LM_TOLERANCE 1e-12
static const double lm_step[HALL_PARAMS] = {1e-4, 1e-4, 1e-4, 1e-6, 1e-6, 1e-6};   /* mm, rad, share */

static int fit_one(const struct hall_readings *h, int m, const struct magnet_set *nominal, double mpa,
                   double q[HALL_PARAMS], double *rms)
{
	int n = 0, i, j, k, it;
	double *r, *r2, *J, lambda = 1e-3, ss;
	for (i = 0; i < h->n; i++)
		n += 3 * (h->r[i].magnet == m);
	r = xmalloc((size_t)n * sizeof *r), r2 = xmalloc((size_t)n * sizeof *r2);
	J = xmalloc((size_t)n * HALL_PARAMS * sizeof *J);
	ss = residuals(h, m, nominal, mpa, q, r);
	for (it = 0; it < LM_ITERATIONS; it++) {
		double A[HALL_PARAMS * HALL_PARAMS], g[HALL_PARAMS], qn[HALL_PARAMS], ssn;
		for (j = 0; j < HALL_PARAMS; j++) {
			double qq[HALL_PARAMS];
			memcpy(qq, q, sizeof qq);
			qq[j] += lm_step[j];
			residuals(h, m, nominal, mpa, qq, r2);
			for (i = 0; i < n; i++)
				J[i * HALL_PARAMS + j] = (r2[i] - r[i]) / lm_step[j];
		}
		for (;;) {
			for (j = 0; j < HALL_PARAMS; j++) {
				g[j] = 0;
				for (i = 0; i < n; i++)
					g[j] -= J[i * HALL_PARAMS + j] * r[i];
				for (k = 0; k < HALL_PARAMS; k++) {
					double a = 0;
					for (i = 0; i < n; i++)
						a += J[i * HALL_PARAMS + j] * J[i * HALL_PARAMS + k];
					A[j * HALL_PARAMS + k] = a * (j == k ? 1 + lambda : 1);
				}
			}
			if (linsolve(A, g, HALL_PARAMS, 1e-15) < 0) {
				lambda *= 10;
				continue;
			}
			for (j = 0; j < HALL_PARAMS; j++)
				qn[j] = q[j] + g[j];
			ssn = residuals(h, m, nominal, mpa, qn, r2);
			if (ssn < ss || lambda > 1e12)
				break;
			lambda *= 10;
		}
		if (!(ssn < ss))
			break;
		memcpy(q, qn, sizeof qn);
		memcpy(r, r2, (size_t)n * sizeof *r);
		if (ss - ssn < LM_TOLERANCE * ss) {
			ss = ssn;
			break;
		}
		ss = ssn;
		lambda = fmax(lambda / 10, 1e-9);
	}
	*rms = sqrt(ss / n);
	free(r), free(r2), free(J);
	return it + 1;
}

void magnets_fit(const struct hall_readings *h, struct magnet_set *s, struct magnet_fit_stats *st)
{
	struct magnet_set nominal = *s;
	double mpa = magnet_strength_per_A();
	int m;
	for (m = 0; m < NMAG; m++) {
		double q[HALL_PARAMS] = {0, 0, 0, 0, 0, nominal.strength[m]};
		struct magnet_set one;
		st->iterations[m] = fit_one(h, m, &nominal, mpa, q, &st->rms_mT[m]);
		apply(&nominal, m, q, &one);
		memcpy(s->face_mm[m], one.face_mm[m], sizeof one.face_mm[m]);
		memcpy(s->axis[m], one.axis[m], sizeof one.axis[m]);
		s->strength[m] = one.strength[m];
	}
}
