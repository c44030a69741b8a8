/* color.c: the colour conversions of the metric; the test suite checks them against
 * Little CMS on a grid of colours. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "color.h"
#include "vec4.h"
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

/* CIELAB's f(t) and f'(t) over a flat array, in the form compilers vectorise: the
 * cube root by a division-free iteration on r = t^(-1/3) from a bit-level guess
 * (under 4% off), each step the series of (1 - e)^(-1/3) to e^3 with e = 1 - t r^3,
 * so the error goes as e^4: two steps reach 7e-16. The guess is taken in single
 * precision: a 32-bit division by 3 vectorises, a 64-bit one does not. The linear
 * toe is selected afterwards. */
static inline __attribute__((always_inline)) double cbrt_inv(double tt)
{
	float g = (float)(tt < 1e30 ? tt : 1e30);
	uint32_t u;
	double r, e;
	memcpy(&u, &g, 4);
	u = UINT32_C(0x54A2FA8C) - u / 3;
	memcpy(&g, &u, 4);
	r = g;
	e = 1 - tt * r * r * r;
	r += r * e * (1.0 / 3 + e * (2.0 / 9 + e * (14.0 / 81)));
	e = 1 - tt * r * r * r;
	r += r * e * (1.0 / 3 + e * (2.0 / 9 + e * (14.0 / 81)));
	return r;
}

static inline __attribute__((always_inline)) void lab_f_body(const double *t, double *f, double *df, int n)
{
	const double e = 216.0 / 24389, k = 24389.0 / 27;
	int i;
	if (!df) {
		#pragma omp simd
		for (i = 0; i < n; i++) {
			double tt = t[i] > e ? t[i] : e, r = cbrt_inv(tt), cube = tt * r * r, lin = (k * t[i] + 16) * (1.0 / 116);
			f[i] = t[i] > e ? cube : lin;
		}
		return;
	}
	#pragma omp simd
	for (i = 0; i < n; i++) {
		double tt = t[i] > e ? t[i] : e, r = cbrt_inv(tt), cube = tt * r * r, lin = (k * t[i] + 16) * (1.0 / 116);
		f[i] = t[i] > e ? cube : lin;
		df[i] = t[i] > e ? r * r * (1.0 / 3) : k * (1.0 / 116);
	}
}

/* t = XYZ / white for n colours, as a flat 3n array. */
static inline __attribute__((always_inline)) void white_relative_body(const double *rgb, double *t, int n)
{
	const double *m = rgb_to_xyz_d50;
	double w[9];
	int i, c;
	/* the white folded into the matrix: no division per colour */
	for (c = 0; c < 9; c++)
		w[c] = m[c] / d50_white[c / 3];
	#pragma omp simd
	for (i = 0; i < n; i++) {
		double r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
		t[3 * i] = w[0] * r + w[1] * g + w[2] * b;
		t[3 * i + 1] = w[3] * r + w[4] * g + w[5] * b;
		t[3 * i + 2] = w[6] * r + w[7] * g + w[8] * b;
	}
}

/* L*, a*, b* of colour i from its f(X/Xn), f(Y/Yn), f(Z/Zn). */
static inline __attribute__((always_inline)) void lab_from_f(const double *f, double *lab, int i)
{
	lab[3 * i] = 116 * f[3 * i + 1] - 16;
	lab[3 * i + 1] = 500 * (f[3 * i] - f[3 * i + 1]);
	lab[3 * i + 2] = 200 * (f[3 * i + 1] - f[3 * i + 2]);
}

/* n colours from RGB to Lab through the scratch t and f (3n each), with the
 * Jacobians in jac through the scratch df (3n) unless jac is null: one variant for
 * the whole chain, so all of it runs at the machine's width. */
static inline __attribute__((always_inline)) void lab_body(const double *rgb, double *t, double *f, double *df,
							   double *lab, double *jac, int n)
{
	const double *m = rgb_to_xyz_d50;
	double w[9];
	int i, c;
	white_relative_body(rgb, t, n);
	lab_f_body(t, f, jac ? df : NULL, 3 * n);
	#pragma omp simd
	for (i = 0; i < n; i++)
		lab_from_f(f, lab, i);
	if (!jac)
		return;
	for (c = 0; c < 9; c++)
		w[c] = m[c] / d50_white[c / 3];
	/* d Lab / d RGB = the rows of Lab's matrix times f' times the white-relative matrix */
	/* by planes, each its own loop: one loop writing all nine leaves it scalar */
	for (c = 0; c < 3; c++) {
		double *l = jac + (size_t)c * n, *a = jac + (size_t)(3 + c) * n, *b = jac + (size_t)(6 + c) * n;
		const double wx = w[c], wy = w[3 + c], wz = w[6 + c];
		#pragma omp simd
		for (i = 0; i < n; i++) {
			double dx = df[3 * i] * wx, dy = df[3 * i + 1] * wy, dz = df[3 * i + 2] * wz;
			l[i] = 116 * dy;
			a[i] = 500 * (dx - dy);
			b[i] = 200 * (dy - dz);
		}
	}
}

FMA_VARIANTS(lab, (const double *rgb, double *t, double *f, double *df, double *lab, double *jac, int n),
	     (rgb, t, f, df, lab, jac, n))

void lab_from_rgb_n(const double *rgb, double *lab, int n)
{
	double buf[2 * 3 * 256], *t = n <= 256 ? buf : xmalloc(6 * (size_t)n * sizeof *t);
	FMA_PICK(lab)(rgb, t, t + 3 * n, NULL, lab, NULL, n);
	if (t != buf)
		free(t);
}

void lab_from_rgb_jac_n(const double *rgb, double *lab, double *jac, int n)
{
	double buf[3 * 3 * 256], *t = n <= 256 ? buf : xmalloc(9 * (size_t)n * sizeof *t);
	FMA_PICK(lab)(rgb, t, t + 3 * n, t + 6 * n, lab, jac, n);
	if (t != buf)
		free(t);
}

/* The single-colour forms are the n = 1 case, so there is one cube root and one
 * formula to trust. */
void lab_from_rgb(const double rgb[3], double lab[3])
{
	lab_from_rgb_n(rgb, lab, 1);
}

void lab_from_rgb_jac(const double rgb[3], double lab[3], double jac[9])
{
	lab_from_rgb_jac_n(rgb, lab, jac, 1);
}
