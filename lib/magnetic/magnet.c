/* magnet.c: magnet responses, current solves and the current map. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_protocol.h"
#include "linsolve.h"
#include "magnet.h"
#include "tsv.h"
#include "util.h"
#include "vec3.h"

/* The magnets of thesis 3.5.1: iron-core electromagnets, 40 mm across on x and z,
 * 50 mm on y, packed so the four side faces are 20 mm from the centre (the medium
 * magnet's radius) and the z face 16 mm below the printing plane. Lengths are not in
 * the thesis: 25 and 27 mm, the catalogue proportions of such magnets. Each is a
 * cylinder magnetised along its axis in proportion to the current, the same per
 * ampere for both sizes (equal coils, 20 ohm each), fixed so that the full field at
 * 0.7 A is the thesis's 9 mT (magnet_strength_per_A). Nothing here is fitted to the
 * errors the report prints. */
struct magnet_shape {
	double face[3];   /* centre of the face towards the print, mm */
	double axis[3];   /* unit, from the face towards the centre: the field's sign at 1 A */
	double radius, length;   /* mm */
};

static const struct magnet_shape magnets[NMAG] = {
	{{20, 0, 0}, {-1, 0, 0}, 20, 25}, {{-20, 0, 0}, {1, 0, 0}, 20, 25},
	{{0, 20, 0}, {0, -1, 0}, 25, 27}, {{0, -20, 0}, {0, 1, 0}, 25, 27},
	{{0, 0, -16}, {0, 0, 1}, 20, 25}};

void perpendicular_basis(const double n[3], double u[3], double v[3])
{
	/* a helper axis far from n, so the projection never comes out near zero */
	double t[3] = {fabs(n[0]) < 0.9 ? 1 : 0, fabs(n[0]) < 0.9 ? 0 : 1, 0}, d, l;
	d = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
	u[0] = t[0] - d * n[0], u[1] = t[1] - d * n[1], u[2] = t[2] - d * n[2];
	l = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
	u[0] /= l, u[1] /= l, u[2] /= l;
	vec3_cross(n, u, v);
}

/* B (T) at x (mm) of the cylinder magnetised at 1 A/m: two end discs of magnetic
 * surface charge +-1 (the face towards the print positive), by a midpoint rule over
 * equal-area rings, fine enough at the 16 mm and more the print lies from any face. */
static void cylinder(const struct magnet_shape *g, const double x[3], double B[3])
{
	enum { NR = 32, NA = 64 };
	double u[3], v[3];
	int end, i, j, c;
	perpendicular_basis(g->axis, u, v);
	B[0] = B[1] = B[2] = 0;
	for (end = 0; end < 2; end++) {
		/* the back face lies a length behind the front, away from the centre */
		double sign = end ? -1 : 1, back = end ? g->length : 0, w = M_PI * g->radius * g->radius / (NR * NA) * 1e-6;
		for (i = 0; i < NR; i++)
			for (j = 0; j < NA; j++) {
				double r = g->radius * sqrt((i + 0.5) / NR), ph = 2 * M_PI * (j + 0.5) / NA, d[3], dd;
				for (c = 0; c < 3; c++)
					d[c] = (x[c] - (g->face[c] - back * g->axis[c] + r * (cos(ph) * u[c] + sin(ph) * v[c]))) * 1e-3;
				dd = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
				for (c = 0; c < 3; c++)
					B[c] += 1e-7 * sign * w * d[c] / (dd * dd * dd);   /* mu0 / 4 pi */
			}
	}
}

void magnets_nominal(struct magnet_set *s)
{
	int m;
	for (m = 0; m < NMAG; m++) {
		memcpy(s->face_mm[m], magnets[m].face, sizeof magnets[m].face);
		memcpy(s->axis[m], magnets[m].axis, sizeof magnets[m].axis);
		s->radius_mm[m] = magnets[m].radius, s->length_mm[m] = magnets[m].length;
		s->strength[m] = 1;
	}
}

unsigned long long splitmix64(unsigned long long *seed)
{
	unsigned long long z = (*seed += 0x9E3779B97F4A7C15ULL);
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
	return z ^ (z >> 31);
}

static double uniform(unsigned long long *seed) { return (splitmix64(seed) >> 11) * 0x1p-53; }

void magnets_perturb(struct magnet_set *s, double pos_mm, double strength_frac, double tilt_deg,
                     unsigned long long *seed)
{
	int m, c;
	for (m = 0; m < NMAG; m++) {
		double u[3], v[3], t = tilt_deg * M_PI / 180 * uniform(seed), ph = 2 * M_PI * uniform(seed), a[3];
		for (c = 0; c < 3; c++)
			s->face_mm[m][c] += pos_mm * (2 * uniform(seed) - 1);
		s->strength[m] *= 1 + strength_frac * (2 * uniform(seed) - 1);
		perpendicular_basis(s->axis[m], u, v);
		for (c = 0; c < 3; c++)
			a[c] = cos(t) * s->axis[m][c] + sin(t) * (cos(ph) * u[c] + sin(ph) * v[c]);
		memcpy(s->axis[m], a, sizeof a);
	}
}

/* The strength per ampere is the one at which the full field of the nominal
 * magnets at THESIS_IMAX_A is THESIS_FULL_FIELD_MT (magnet.h); the x pair alone
 * then makes more. */

static void simulate_at(struct calibration *cal, const struct magnet_set *s, double mpa, double half, double step);

double magnet_strength_per_A(void)
{
	/* computed on the first call, which comes before any thread's */
	static double mpa;
	if (!mpa) {
		struct magnet_set nom;
		struct calibration cal;
		struct field_fit fit;
		magnets_nominal(&nom);
		simulate_at(&cal, &nom, 1, 4, 2);
		if (field_fit(&cal, THESIS_IMAX_A, &fit) < 0)
			die("the nominal magnets' response is singular");
		mpa = THESIS_FULL_FIELD_MT / fit.scale;
		calibration_free(&cal);
	}
	return mpa;
}

void magnet_field(const struct magnet_set *s, int m, double mpa, const double x[3], double B_mT[3])
{
	struct magnet_shape g;
	int c;
	memcpy(g.face, s->face_mm[m], sizeof g.face);
	memcpy(g.axis, s->axis[m], sizeof g.axis);
	g.radius = s->radius_mm[m], g.length = s->length_mm[m];
	cylinder(&g, x, B_mT);
	for (c = 0; c < 3; c++)
		B_mT[c] *= mpa * s->strength[m] * 1e3;
}

static void simulate_at(struct calibration *cal, const struct magnet_set *s, double mpa, double half, double step)
{
	int k = (int)lround(2 * half / step) + 1, i, j, m, p = 0;
	cal->np = k * k;
	cal->pos = xmalloc((size_t)cal->np * 3 * sizeof *cal->pos);
	cal->R = xmalloc((size_t)cal->np * NMAG * 3 * sizeof *cal->R);
	for (j = 0; j < k; j++)
		for (i = 0; i < k; i++, p++) {
			double x[3] = {-half + step * i, -half + step * j, 0};
			memcpy(cal->pos + 3 * p, x, sizeof x);
			for (m = 0; m < NMAG; m++)
				magnet_field(s, m, mpa, x, cal->R + (p * NMAG + m) * 3);
		}
}

void calibration_simulate_set(struct calibration *cal, const struct magnet_set *s, double half, double step)
{
	simulate_at(cal, s, magnet_strength_per_A(), half, step);
}

void calibration_simulate_grid(struct calibration *cal, double half, double step)
{
	struct magnet_set s;
	magnets_nominal(&s);
	calibration_simulate_set(cal, &s, half, step);
}

void calibration_simulate(struct calibration *cal) { calibration_simulate_grid(cal, 4, 2); }

void calibration_free(struct calibration *cal)
{
	free(cal->pos);
	free(cal->R);
	cal->pos = cal->R = NULL;
	cal->np = 0;
}

void calibration_write(FILE *fp, const struct calibration *cal)
{
	int p, m;
	fprintf(fp, "x_mm\ty_mm\tz_mm");
	for (m = 0; m < NMAG; m++)
		fprintf(fp, "\tm%d_bx\tm%d_by\tm%d_bz", m, m, m);
	fputc('\n', fp);
	for (p = 0; p < cal->np; p++) {
		fprintf(fp, "%.17g\t%.17g\t%.17g", cal->pos[3 * p], cal->pos[3 * p + 1], cal->pos[3 * p + 2]);
		for (m = 0; m < NMAG * 3; m++)
			fprintf(fp, "\t%.17g", cal->R[p * NMAG * 3 + m]);
		fputc('\n', fp);
	}
}

int calibration_read(const char *path, struct calibration *cal, char *err, size_t errlen)
{
	struct tsv t;
	int k, got;
	cal->np = 0;
	cal->pos = NULL;
	cal->R = NULL;
	if (tsv_open(&t, path, err, errlen) < 0)
		return -1;
	if (t.nhead < 3 || strcmp(t.head[0], "x_mm") || strcmp(t.head[1], "y_mm") || strcmp(t.head[2], "z_mm"))
		return tsv_fail(&t, "not a calibration table (header x_mm y_mm z_mm m0_bx ...)");
	while ((got = tsv_row(&t)) > 0) {
		double v[3 + 3 * NMAG];
		for (k = 0; k < 3 + 3 * NMAG; k++)
			if (tsv_num(&t, k, 0, &v[k]) < 0)
				return -1;
		if (t.nf > 3 + 3 * NMAG)
			return tsv_fail(&t, "more than %d fields", 3 + 3 * NMAG);
		cal->pos = xreallocarray(cal->pos, (size_t)cal->np + 1, 3 * sizeof *cal->pos);
		cal->R = xreallocarray(cal->R, (size_t)cal->np + 1, NMAG * 3 * sizeof *cal->R);
		memcpy(cal->pos + 3 * cal->np, v, 3 * sizeof *v);
		memcpy(cal->R + cal->np * NMAG * 3, v + 3, NMAG * 3 * sizeof *v);
		cal->np++;
	}
	tsv_close(&t);
	if (got < 0)
		return -1;
	ERRF_UNLESS(cal->np >= 2, "%s: %d positions: at least 2 are needed to solve 5 currents (3 equations each)", path,
	            cal->np);
	return 0;
}

int currents_solve(const struct calibration *cal, const double d[3], double cur[NMAG])
{
	/* normal equations of min sum_p |R_p c - d|^2 (5 unknowns, 3 np equations) */
	double A[NMAG * NMAG] = {0}, b[NMAG] = {0};
	int p, i, j, c;
	for (p = 0; p < cal->np; p++)
		for (c = 0; c < 3; c++)
			for (i = 0; i < NMAG; i++) {
				double ri = cal->R[(p * NMAG + i) * 3 + c];
				b[i] += ri * d[c];
				for (j = 0; j < NMAG; j++)
					A[i * NMAG + j] += ri * cal->R[(p * NMAG + j) * 3 + c];
			}
	if (linsolve(A, b, NMAG, 1e-12) < 0)
		return -1;
	memcpy(cur, b, sizeof b);
	return 0;
}

void currents_naive(const struct calibration *cal, const double d[3], double cur[NMAG])
{
	/* the centre response of each magnet along its own axis sets its gain */
	int p0 = 0, p;
	double best = INFINITY;
	for (p = 0; p < cal->np; p++) {
		double r2 = cal->pos[3 * p] * cal->pos[3 * p] + cal->pos[3 * p + 1] * cal->pos[3 * p + 1];
		if (r2 < best)
			best = r2, p0 = p;
	}
	cur[0] = d[0] / (2 * cal->R[(p0 * NMAG + 0) * 3 + 0]);
	cur[1] = d[0] / (2 * cal->R[(p0 * NMAG + 1) * 3 + 0]);
	cur[2] = d[1] / (2 * cal->R[(p0 * NMAG + 2) * 3 + 1]);
	cur[3] = d[1] / (2 * cal->R[(p0 * NMAG + 3) * 3 + 1]);
	cur[4] = d[2] / cal->R[(p0 * NMAG + 4) * 3 + 2];
}

/* A grid of upper-hemisphere directions: rings of equal polar step. */
static int hemisphere(double (*dirs)[3], int max)
{
	int n = 0, i, j;
	for (i = 0; i <= 18 && n < max; i++) {
		double th = i * (M_PI / 2) / 18;
		int na = i ? 4 * i : 1;
		for (j = 0; j < na && n < max; j++) {
			double ph = 2 * M_PI * j / na;
			dirs[n][0] = sin(th) * cos(ph), dirs[n][1] = sin(th) * sin(ph), dirs[n][2] = cos(th);
			n++;
		}
	}
	return n;
}

int field_fit(const struct calibration *cal, double imax, struct field_fit *fit)
{
	/* the least-squares currents are linear in the wanted direction, so three solves
	 * give the whole map; the largest current over all unit directions is the
	 * largest row norm, which sets the one scale */
	double big = 0;
	int m, c;
	for (c = 0; c < 3; c++) {
		double d[3] = {c == 0, c == 1, c == 2}, cur[NMAG];
		if (currents_solve(cal, d, cur) < 0)
			return -1;
		for (m = 0; m < NMAG; m++)
			fit->M[m][c] = cur[m];
	}
	for (m = 0; m < NMAG; m++)
		big = fmax(big, sqrt(fit->M[m][0] * fit->M[m][0] + fit->M[m][1] * fit->M[m][1] + fit->M[m][2] * fit->M[m][2]));
	if (!(big > 0))
		return -1;
	fit->scale = imax / big;
	fit->imax = imax;
	for (m = 0; m < NMAG; m++)
		for (c = 0; c < 3; c++)
			fit->M[m][c] *= fit->scale;
	return 0;
}

void field_currents(const struct field_fit *fit, const double d[3], double cur[NMAG])
{
	int m;
	for (m = 0; m < NMAG; m++)
		cur[m] = fit->M[m][0] * d[0] + fit->M[m][1] * d[1] + fit->M[m][2] * d[2];
}

void field_at(const struct calibration *cal, int p, const double cur[NMAG], double B[3])
{
	int m, c;
	B[0] = B[1] = B[2] = 0;
	for (m = 0; m < NMAG; m++)
		for (c = 0; c < 3; c++)
			B[c] += cal->R[(p * NMAG + m) * 3 + c] * cur[m];
}

static double angle_deg(const double a[3], const double b[3])
{
	double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
	double dot = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb);
	return acos(fmax(-1, fmin(1, dot))) * 180 / M_PI;
}

void field_angle_error(const struct calibration *solve, const struct calibration *eval, const struct field_fit *fit,
                       int naive, const double (*dirs)[3], int ndirs, struct field_error *e)
{
	double grid[1024][3];   /* on the stack: the tolerance study calls this from threads */
	int k, p;
	double sum = 0;
	if (!dirs)
		ndirs = hemisphere(grid, 1024), dirs = (const double (*)[3])grid;
	e->mean = e->max = 0, e->n = 0;
	for (k = 0; k < ndirs; k++) {
		double cur[NMAG], B[3];
		if (naive)
			currents_naive(solve, dirs[k], cur);
		else
			field_currents(fit, dirs[k], cur);
		for (p = 0; p < eval->np; p++) {
			double a;
			field_at(eval, p, cur, B);
			a = angle_deg(B, dirs[k]);
			sum += a;
			e->max = fmax(e->max, a);
			e->n++;
		}
	}
	e->mean = sum / e->n;
}

void field_normal_error(const struct calibration *eval, const struct field_fit *fit, double max_tilt_deg,
                        struct field_error *e)
{
	static double grid[1024][3];
	int n = hemisphere(grid, 1024), k, p;
	double sum = 0;
	e->mean = e->max = 0, e->n = 0;
	for (k = 0; k < n; k++) {
		const double *nn = grid[k];
		double u[3], v[3], cu[NMAG], cv[NMAG];
		if (acos(nn[2]) * 180 / M_PI > max_tilt_deg + 1e-9)
			continue;
		/* u, v span the plane the circular field turns in */
		perpendicular_basis(nn, u, v);
		field_currents(fit, u, cu);
		field_currents(fit, v, cv);
		for (p = 0; p < eval->np; p++) {
			/* currents are linear in the direction: the achieved field sweeps the
			 * plane of its images of u and v, and the flakes lie in that plane */
			double a[3], b[3], w[3], err;
			field_at(eval, p, cu, a);
			field_at(eval, p, cv, b);
			vec3_cross(a, b, w);
			err = angle_deg(w, nn);
			err = fmin(err, 180 - err);
			sum += err;
			e->max = fmax(e->max, err);
			e->n++;
		}
	}
	e->mean = sum / e->n;
}

int field_error_leave_one_out(const struct calibration *cal, double imax, struct field_error *e)
{
	struct calibration sub, one;
	struct field_fit f;
	double sum = 0;
	int p, q, k;
	if (cal->np < 3)
		return -1;
	sub.np = cal->np - 1;
	sub.pos = xmalloc((size_t)sub.np * 3 * sizeof *sub.pos);
	sub.R = xmalloc((size_t)sub.np * NMAG * 3 * sizeof *sub.R);
	e->mean = e->max = 0, e->n = 0;
	for (p = 0; p < cal->np; p++) {
		struct field_error ep;
		for (q = 0, k = 0; q < cal->np; q++)
			if (q != p) {
				memcpy(sub.pos + 3 * k, cal->pos + 3 * q, 3 * sizeof *sub.pos);
				memcpy(sub.R + k * NMAG * 3, cal->R + q * NMAG * 3, NMAG * 3 * sizeof *sub.R);
				k++;
			}
		if (field_fit(&sub, imax, &f) < 0)
			return free(sub.pos), free(sub.R), -1;
		one.np = 1, one.pos = cal->pos + 3 * p, one.R = cal->R + p * NMAG * 3;
		field_angle_error(&sub, &one, &f, 0, NULL, 0, &ep);
		sum += ep.mean * ep.n;
		e->max = fmax(e->max, ep.max);
		e->n += ep.n;
	}
	e->mean = sum / e->n;
	free(sub.pos);
	free(sub.R);
	return 0;
}

void field_fit_write_header(FILE *fp, const struct field_fit *fit)
{
	int m;
	fprintf(fp, "/* generated by field-plan: the five magnets' currents (A) at full intensity\n"
		    " * for a unit field direction d are field_matrix d (formats/field-plan.md).\n"
		    " * FIELD_PLAN_IMAX_MA is the largest current the matrix asks for; the\n"
		    " * driver's own limit is the firmware's, not this file's. */\n");
	fprintf(fp, "#define FIELD_PROTOCOL_VERSION %d\n#define FIELD_SCALE_MT %.9g\n#define FIELD_PLAN_IMAX_MA %ld\n",
		FIELD_PROTOCOL_VERSION, fit->scale, lround(fit->imax * 1e3));
	fprintf(fp, "static const float field_matrix[5][3] = {\n");
	for (m = 0; m < NMAG; m++)
		fprintf(fp, "\t{%.9gf, %.9gf, %.9gf},\n", fit->M[m][0], fit->M[m][1], fit->M[m][2]);
	fprintf(fp, "};\n");
}
