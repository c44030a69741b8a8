/* color.c: the colour conversions of the metric; the test suite checks them against
 * Little CMS on a grid of colours. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "color.h"
#include "util.h"

const double d50_white[3] = {0.9642, 1.0, 0.8249};   /* the ICC PCS white */
double rgb_to_xyz_d50[9];

static void mat3_mul(const double *a, const double *b, double *c)
{
	int i, j, k;
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			c[3 * i + j] = 0;
			for (k = 0; k < 3; k++)
				c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
		}
}

static void mat3_inv(const double *m, double *r)
{
	double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
		     m[2] * (m[3] * m[7] - m[4] * m[6]);
	r[0] = (m[4] * m[8] - m[5] * m[7]) / det;
	r[1] = (m[2] * m[7] - m[1] * m[8]) / det;
	r[2] = (m[1] * m[5] - m[2] * m[4]) / det;
	r[3] = (m[5] * m[6] - m[3] * m[8]) / det;
	r[4] = (m[0] * m[8] - m[2] * m[6]) / det;
	r[5] = (m[2] * m[3] - m[0] * m[5]) / det;
	r[6] = (m[3] * m[7] - m[4] * m[6]) / det;
	r[7] = (m[1] * m[6] - m[0] * m[7]) / det;
	r[8] = (m[0] * m[4] - m[1] * m[3]) / det;
}

/* Built from the primaries rather than typed in, so the numbers say where they come
 * from; runs before main so that threads never race on it. */
__attribute__((constructor)) void color_init(void)
{
	static const double xy[4][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}, {0.3127, 0.3290}};
	static const double brad[9] = {0.8951, 0.2664, -0.1614, -0.7502, 1.7135, 0.0367,
				       0.0389, -0.0685, 1.0296};
	double P[9], Pi[9], S[3], W[3], M[9], bi[9], cw[3], cd[3], D[9] = {0}, T[9], A[9];
	int i, j;
	for (j = 0; j < 3; j++) {   /* columns: XYZ of each primary with Y = 1 */
		P[0 + j] = xy[j][0] / xy[j][1];
		P[3 + j] = 1;
		P[6 + j] = (1 - xy[j][0] - xy[j][1]) / xy[j][1];
	}
	W[0] = xy[3][0] / xy[3][1], W[1] = 1, W[2] = (1 - xy[3][0] - xy[3][1]) / xy[3][1];
	mat3_inv(P, Pi);
	for (i = 0; i < 3; i++)
		S[i] = Pi[3 * i] * W[0] + Pi[3 * i + 1] * W[1] + Pi[3 * i + 2] * W[2];
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++)
			M[3 * i + j] = P[3 * i + j] * S[j];
	/* Bradford: cone responses of both whites, scale, and back */
	for (i = 0; i < 3; i++) {
		cw[i] = brad[3 * i] * W[0] + brad[3 * i + 1] * W[1] + brad[3 * i + 2] * W[2];
		cd[i] = brad[3 * i] * d50_white[0] + brad[3 * i + 1] * d50_white[1] + brad[3 * i + 2] * d50_white[2];
		D[4 * i] = cd[i] / cw[i];
	}
	mat3_inv(brad, bi);
	mat3_mul(D, brad, T);
	mat3_mul(bi, T, A);
	mat3_mul(A, M, rgb_to_xyz_d50);
}

void xyz_from_rgb(const double rgb[3], double xyz[3])
{
	const double *m = rgb_to_xyz_d50;
	int i;
	for (i = 0; i < 3; i++)
		xyz[i] = m[3 * i] * rgb[0] + m[3 * i + 1] * rgb[1] + m[3 * i + 2] * rgb[2];
}

/* The cube root dominates the metric's cost (three per rendered sample) and libm's
 * is slow: a bit-level first guess and Halley steps give full double precision. */
static double fast_cbrt(double x)
{
	union { double d; uint64_t u; } v = {x};
	double y, y3;
	int i;
	v.u = v.u / 3 + UINT64_C(0x2A9F7893782DA1CE);   /* exponent / 3, about 5 bits */
	y = v.d;
	for (i = 0; i < 3; i++) {
		y3 = y * y * y;
		y = y * (y3 + 2 * x) / (2 * y3 + x);
	}
	return y;
}

static double lab_f(double t, double *dt)
{
	const double e = 216.0 / 24389, k = 24389.0 / 27;
	if (t > e) {
		double c = fast_cbrt(t);
		*dt = 1 / (3 * c * c);
		return c;
	}
	*dt = k / 116;
	return (k * t + 16) / 116;
}

void lab_from_xyz(const double xyz[3], double lab[3])
{
	double d, fx = lab_f(xyz[0] / d50_white[0], &d), fy = lab_f(xyz[1] / d50_white[1], &d),
	       fz = lab_f(xyz[2] / d50_white[2], &d);
	lab[0] = 116 * fy - 16;
	lab[1] = 500 * (fx - fy);
	lab[2] = 200 * (fy - fz);
}

void lab_from_rgb(const double rgb[3], double lab[3])
{
	double xyz[3];
	xyz_from_rgb(rgb, xyz);
	lab_from_xyz(xyz, lab);
}

void lab_from_rgb_jac(const double rgb[3], double lab[3], double jac[9])
{
	double xyz[3], f[3], df[3], J[9];
	const double *m = rgb_to_xyz_d50;
	int i, j;
	xyz_from_rgb(rgb, xyz);
	for (i = 0; i < 3; i++)
		f[i] = lab_f(xyz[i] / d50_white[i], &df[i]), df[i] /= d50_white[i];
	lab[0] = 116 * f[1] - 16;
	lab[1] = 500 * (f[0] - f[1]);
	lab[2] = 200 * (f[1] - f[2]);
	/* d lab / d xyz is diagonal in f, then the RGB matrix */
	memset(J, 0, sizeof J);
	J[1] = 116 * df[1];
	J[3] = 500 * df[0], J[4] = -500 * df[1];
	J[7] = 200 * df[1], J[8] = -200 * df[2];
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++)
			jac[3 * i + j] = J[3 * i] * m[j] + J[3 * i + 1] * m[3 + j] + J[3 * i + 2] * m[6 + j];
}

/* CIELAB's f(t) and f'(t) over a flat array, in the form compilers vectorise: the
 * cube root by a division-free Newton iteration on t^(-1/3) from a bit-level guess
 * (4 steps: 5 -> 80 bits), the linear toe selected afterwards. */
__attribute__((target_clones("avx2", "default")))
static void lab_f_n(const double *t, double *f, double *df, int n)
{
	const double e = 216.0 / 24389, k = 24389.0 / 27;
	int i;
	for (i = 0; i < n; i++) {
		double tt = t[i] > e ? t[i] : 1, r;
		uint64_t u;
		memcpy(&u, &tt, 8);
		u = UINT64_C(0x553EF0FF289DD796) - u / 3;
		memcpy(&r, &u, 8);
		r = r * (4 - tt * r * r * r) * (1.0 / 3);
		r = r * (4 - tt * r * r * r) * (1.0 / 3);
		r = r * (4 - tt * r * r * r) * (1.0 / 3);
		r = r * (4 - tt * r * r * r) * (1.0 / 3);
		f[i] = t[i] > e ? tt * r * r : (k * t[i] + 16) / 116;
		if (df)
			df[i] = t[i] > e ? r * r * (1.0 / 3) : k / 116;
	}
}

/* t = XYZ / white for n colours, as a flat 3n array. */
static void white_relative_n(const double *rgb, double *t, int n)
{
	const double *m = rgb_to_xyz_d50;
	int i, c;
	for (i = 0; i < n; i++)
		for (c = 0; c < 3; c++)
			t[3 * i + c] = (m[3 * c] * rgb[3 * i] + m[3 * c + 1] * rgb[3 * i + 1] + m[3 * c + 2] * rgb[3 * i + 2]) /
				       d50_white[c];
}

void lab_from_rgb_n(const double *rgb, double *lab, int n)
{
	double buf[2 * 3 * 256], *t = n <= 256 ? buf : xmalloc(6 * (size_t)n * sizeof *t), *f = t + 3 * n;
	int i;
	white_relative_n(rgb, t, n);
	lab_f_n(t, f, NULL, 3 * n);
	for (i = 0; i < n; i++) {
		lab[3 * i] = 116 * f[3 * i + 1] - 16;
		lab[3 * i + 1] = 500 * (f[3 * i] - f[3 * i + 1]);
		lab[3 * i + 2] = 200 * (f[3 * i + 1] - f[3 * i + 2]);
	}
	if (t != buf)
		free(t);
}

void lab_from_rgb_jac_n(const double *rgb, double *lab, double *jac, int n)
{
	const double *m = rgb_to_xyz_d50;
	double buf[3 * 3 * 256], *t = n <= 256 ? buf : xmalloc(9 * (size_t)n * sizeof *t), *f = t + 3 * n, *df = f + 3 * n;
	int i, j;
	white_relative_n(rgb, t, n);
	lab_f_n(t, f, df, 3 * n);
	for (i = 0; i < n; i++) {
		lab[3 * i] = 116 * f[3 * i + 1] - 16;
		lab[3 * i + 1] = 500 * (f[3 * i] - f[3 * i + 1]);
		lab[3 * i + 2] = 200 * (f[3 * i + 1] - f[3 * i + 2]);
		for (j = 0; j < 3; j++) {
			double dx = df[3 * i] / d50_white[0] * m[j], dy = df[3 * i + 1] / d50_white[1] * m[3 + j];
			double dz = df[3 * i + 2] / d50_white[2] * m[6 + j];
			jac[9 * i + j] = 116 * dy;
			jac[9 * i + 3 + j] = 500 * (dx - dy);
			jac[9 * i + 6 + j] = 200 * (dy - dz);
		}
	}
	if (t != buf)
		free(t);
}
