/* fibre_picture.c: routed fibres to look at (thesis Figure 4.14): an orthographic
 * view of a sample of fibres coloured by curvature over the surface's edges (black: fibres that do not
 * connect), and the base parameterisation, each fibre's start coloured by its (u, v). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "font.h"
#include "correlation.h"
#include "picture.h"
#include "util.h"

#define PW 600

static void plot(float *img, int W, int H, int x, int y, const float c[3])
{
	if (x >= 0 && y >= 0 && x < W && y < H)
		memcpy(img + 3 * ((size_t)y * W + x), c, 3 * sizeof *c);
}

static void line(float *img, int W, int H, double x0, double y0, double x1, double y1, const float c[3])
{
	int n = (int)ceil(fmax(fabs(x1 - x0), fabs(y1 - y0))) + 1;
	for (int i = 0; i <= n; i++)
		plot(img, W, H, (int)lround(x0 + (x1 - x0) * i / n), (int)lround(y0 + (y1 - y0) * i / n), c);
}

/* blue, cyan, green, yellow, red for t in [0, 1] */
static void ramp(double t, float c[3])
{
	static const float k[5][3] = {{0.1f, 0.2f, 0.9f}, {0.0f, 0.75f, 0.9f}, {0.1f, 0.75f, 0.2f}, {0.95f, 0.8f, 0.1f}, {0.9f, 0.1f, 0.1f}};
	t = fmin(fmax(t, 0), 1) * 4;
	int i = (int)fmin(t, 3);
	double f = t - i;
	for (int d = 0; d < 3; d++)
		c[d] = (float)((1 - f) * k[i][d] + f * k[i + 1][d]);
}

int fibre_picture(const char *path, const struct fibre *fib, int nf, const struct fibre_field *F, char *err, size_t errlen)
{
	const int W = 2 * PW, H = PW + 40;
	const double az = 35 * M_PI / 180, el = 25 * M_PI / 180;
	/* screen axes of the view from azimuth az, elevation el */
	const double e1[3] = {-sin(az), cos(az), 0}, e2[3] = {-sin(el) * cos(az), -sin(el) * sin(az), cos(el)};
	float *img = xmalloc((size_t)W * H * 3 * sizeof *img), grey[3] = {0.72f, 0.72f, 0.72f}, ink[3] = {0, 0, 0};
	double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY}, *kc, kmax;
	int step = nf > 300 ? (nf + 299) / 300 : 1, nk = 0;
	char s[128];
	for (size_t i = 0; i < (size_t)W * H * 3; i++)
		img[i] = 0.97f;
#define PROJ(p, a, b) (a = (p)[0] * e1[0] + (p)[1] * e1[1] + (p)[2] * e1[2], b = (p)[0] * e2[0] + (p)[1] * e2[1] + (p)[2] * e2[2])
	for (int i = 0; i < F->m.nv; i++) {
		double a, b;
		PROJ(F->m.xyz + 3 * i, a, b);
		lo[0] = fmin(lo[0], a), hi[0] = fmax(hi[0], a), lo[1] = fmin(lo[1], b), hi[1] = fmax(hi[1], b);
	}
	for (int i = 0; i < nf; i += step)
		for (int k = 0; k < fib[i].n; k++) {
			double a, b;
			PROJ(fib[i].p + 3 * k, a, b);
			lo[0] = fmin(lo[0], a), hi[0] = fmax(hi[0], a), lo[1] = fmin(lo[1], b), hi[1] = fmax(hi[1], b);
			nk++;
		}
	/* curvature scaled to its 99th percentile among drawn points */
	kc = xmalloc((nk + 1) * sizeof *kc);
	nk = 0;
	for (int i = 0; i < nf; i += step)
		for (int k = 0; k < fib[i].n; k++)
			kc[nk++] = fib[i].curv[k];
	kmax = nk ? stats_quantile(kc, nk, 0.99) : 0;
	free(kc);
	double sc = (PW - 40) / fmax(hi[0] - lo[0], hi[1] - lo[1]), ox = 20 + 0.5 * ((PW - 40) - sc * (hi[0] - lo[0])),
	       oy = 40 + 0.5 * ((PW - 40) - sc * (hi[1] - lo[1]));
#define SX(a) (ox + sc * ((a) - lo[0]))
#define SY(b) (H - (oy + sc * ((b) - lo[1])))
	for (int f = 0; f < F->m.nf; f++)
		for (int k = 0; k < 3; k++) {
			double a0, b0, a1, b1;
			PROJ(F->m.xyz + 3 * F->m.tri[3 * f + k], a0, b0);
			PROJ(F->m.xyz + 3 * F->m.tri[3 * f + (k + 1) % 3], a1, b1);
			line(img, W, H, SX(a0), SY(b0), SX(a1), SY(b1), grey);
		}
	for (int i = 0; i < nf; i += step)
		for (int k = 0; k + 1 < fib[i].n; k++) {
			double a0, b0, a1, b1;
			float c[3];
			PROJ(fib[i].p + 3 * k, a0, b0);
			PROJ(fib[i].p + 3 * k + 3, a1, b1);
			ramp(kmax > 0 ? fib[i].curv[k] / kmax : 0, c);
			if (!fib[i].connected)
				memcpy(c, ink, sizeof c);
			line(img, W, H, SX(a0), SY(b0), SX(a1), SY(b1), c);
		}
	snprintf(s, sizeof s, "FIBRES BY CURVATURE, 0 TO %.3f/MM", kmax);
	font_draw(img, W, H, 3, 20, 12, 2, s, ink);
	/* the base: each fibre's start coloured (u, v, 0.3) */
	double bl[2] = {INFINITY, INFINITY}, bh[2] = {-INFINITY, -INFINITY};
	for (int i = 0; i < nf; i++)
		if (isfinite(fib[i].base[0]))
			for (int d = 0; d < 2; d++)
				bl[d] = fmin(bl[d], fib[i].base[d]), bh[d] = fmax(bh[d], fib[i].base[d]);
	double bs = (PW - 60) / fmax(fmax(bh[0] - bl[0], bh[1] - bl[1]), 1e-9);
	for (int i = 0; i < nf; i++) {
		if (!isfinite(fib[i].base[0]))
			continue;
		float c[3] = {(float)fib[i].uv[0], (float)fib[i].uv[1], 0.3f};
		int x = (int)lround(PW + 30 + bs * (fib[i].base[0] - bl[0])), y = (int)lround(H - 30 - bs * (fib[i].base[1] - bl[1]));
		for (int dy = -1; dy <= 1; dy++)
			for (int dx = -1; dx <= 1; dx++)
				plot(img, W, H, x + dx, y + dy, fib[i].connected ? c : ink);
	}
	snprintf(s, sizeof s, "BASE: (U, V) AS RED, GREEN; %.1f X %.1f MM", bh[0] - bl[0], bh[1] - bl[1]);
	font_draw(img, W, H, 3, PW + 20, 12, 2, s, ink);
	int rc = image_write_atomic(path, W, H, 3, img, 8, err, errlen);
	free(img);
	return rc;
}
