/* magnet.c: magnet responses, current solves and the current map. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_protocol.h"
#include "linsolve.h"
#include "magnet.h"
#include "ofile.h"
#include "tsv.h"
#include "util.h"

static void dipole(const double at[3], const double m[3], const double x[3], double B[3])
{
	/* B = mu0 / 4 pi (3 (m.r^) r^ - m) / r^3, in mT for m in A m^2 and r in mm */
	double r[3] = {x[0] - at[0], x[1] - at[1], x[2] - at[2]};
	double d = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), mr, k;
	int c;
	for (c = 0; c < 3; c++)
		r[c] /= d;
	mr = m[0] * r[0] + m[1] * r[1] + m[2] * r[2];
	k = 1e-7 / pow(d * 1e-3, 3) * 1e3;
	for (c = 0; c < 3; c++)
		B[c] = k * (3 * mr * r[c] - m[c]);
}

void calibration_simulate(struct calibration *cal)
{
	/* magnet centres (mm) and axes; a moment of 0.52 A m^2 per ampere (iron core) */
	static const double at[NMAG][3] = {{20, 0, 0}, {-20, 0, 0}, {0, 20, 0}, {0, -20, 0}, {0, 0, -16}};
	static const double ax[NMAG][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, 1}};
	int i, j, m, p = 0;
	cal->np = 25;
	cal->pos = xmalloc(25 * 3 * sizeof *cal->pos);
	cal->R = xmalloc(25 * NMAG * 3 * sizeof *cal->R);
	for (j = 0; j < 5; j++)
		for (i = 0; i < 5; i++, p++) {
			double x[3] = {-4 + 2 * i, -4 + 2 * j, 0};
			memcpy(cal->pos + 3 * p, x, sizeof x);
			for (m = 0; m < NMAG; m++) {
				double mm[3] = {0.52 * ax[m][0], 0.52 * ax[m][1], 0.52 * ax[m][2]};
				dipole(at[m], mm, x, cal->R + (p * NMAG + m) * 3);
			}
		}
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

void calibration_read(const char *path, struct calibration *cal)
{
	struct tsv t;
	int k;
	tsv_open(&t, path);
	if (t.nhead < 3 || strcmp(t.head[0], "x_mm") || strcmp(t.head[1], "y_mm") || strcmp(t.head[2], "z_mm"))
		tsv_die(&t, "not a calibration table (header x_mm y_mm z_mm m0_bx ...)");
	cal->np = 0;
	cal->pos = NULL;
	cal->R = NULL;
	while (tsv_row(&t)) {
		double v[3 + 3 * NMAG];
		for (k = 0; k < 3 + 3 * NMAG; k++)
			v[k] = tsv_num(&t, k, 0);
		if (t.nf > 3 + 3 * NMAG)
			tsv_die(&t, "more than %d fields", 3 + 3 * NMAG);
		cal->pos = xreallocarray(cal->pos, (size_t)cal->np + 1, 3 * sizeof *cal->pos);
		cal->R = xreallocarray(cal->R, (size_t)cal->np + 1, NMAG * 3 * sizeof *cal->R);
		memcpy(cal->pos + 3 * cal->np, v, 3 * sizeof *v);
		memcpy(cal->R + cal->np * NMAG * 3, v + 3, NMAG * 3 * sizeof *v);
		cal->np++;
	}
	tsv_close(&t);
	if (cal->np < 2)
		die("%s: %d positions: at least 2 are needed to solve 5 currents (3 equations each)", path, cal->np);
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

void field_angle_error(const struct calibration *cal, const struct field_fit *fit, int naive,
                       double *mean, double *max)
{
	static double dirs[1024][3];
	int n = hemisphere(dirs, 1024), k, p, m, c, cnt = 0;
	double sum = 0, worst = 0;
	for (k = 0; k < n; k++) {
		double cur[NMAG];
		if (naive)
			currents_naive(cal, dirs[k], cur);
		else
			field_currents(fit, dirs[k], cur);
		for (p = 0; p < cal->np; p++) {
			double B[3] = {0, 0, 0}, len, dot;
			for (m = 0; m < NMAG; m++)
				for (c = 0; c < 3; c++)
					B[c] += cal->R[(p * NMAG + m) * 3 + c] * cur[m];
			len = sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]);
			dot = (B[0] * dirs[k][0] + B[1] * dirs[k][1] + B[2] * dirs[k][2]) / len;
			dot = acos(fmax(-1, fmin(1, dot))) * 180 / M_PI;
			sum += dot;
			worst = fmax(worst, dot);
			cnt++;
		}
	}
	*mean = sum / cnt;
	*max = worst;
}

void field_fit_write_header(const char *path, const struct field_fit *fit)
{
	FILE *fp = ofile_open(path);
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
	ofile_close(fp);
}
