/* sphere.c: the full-integration sphere renderer. It sums every (filtered) texel of
 * the map for every pixel, binning by the half angle that texel makes, so a curve
 * renders with one matrix-vector product. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "angular.h"
#include "latlong.h"
#include "sphere.h"
#include "util.h"
#include "vec3.h"

void camera_frame(const double v[3], double f[9])
{
	double up[3] = {0, 0, 1}, r[3], u[3], len, d;
	if (fabs(v[2]) > 0.999)
		up[0] = 1, up[2] = 0;
	d = up[0] * v[0] + up[1] * v[1] + up[2] * v[2];
	u[0] = up[0] - d * v[0], u[1] = up[1] - d * v[1], u[2] = up[2] - d * v[2];
	len = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
	u[0] /= len, u[1] /= len, u[2] /= len;
	vec3_cross(u, v, r);
	memcpy(f, r, sizeof r);
	memcpy(f + 3, u, sizeof u);
	memcpy(f + 6, v, 3 * sizeof *v);
}

int sphere_pixels(int S, int *cr)
{
	int n = 0, x, y;
	for (y = 0; y < S; y++)
		for (x = 0; x < S; x++) {
			double u = (x + 0.5) / S * 2 - 1, v = 1 - (y + 0.5) / S * 2;
			if (u * u + v * v < 1) {
				if (cr)
					cr[2 * n] = x, cr[2 * n + 1] = y;
				n++;
			}
		}
	return n;
}

void sphere_normal(int S, int col, int row, const double f[9], double n[3])
{
	double u = (col + 0.5) / S * 2 - 1, v = 1 - (row + 0.5) / S * 2, z = sqrt(fmax(0, 1 - u * u - v * v));
	int i;
	for (i = 0; i < 3; i++)
		n[i] = u * f[i] + v * f[3 + i] + z * f[6 + i];
}

static int cell_of(const struct afs_axis *ax, double th)
{
	/* cells are equal for midpoint sampling; otherwise search */
	int64_t h;
	double lo, hi;
	if (ax->sampling == AFS_MIDPOINT) {
		h = (int64_t)floor((th - ax->a) / (ax->b - ax->a) * (double)ax->count);
		return (int)(h < 0 ? 0 : h >= ax->count ? ax->count - 1 : h);
	}
	for (h = 0; h < ax->count; h++) {
		theta_cell(ax, h, &lo, &hi);
		if (th < hi)
			return (int)h;
	}
	return (int)ax->count - 1;
}

double *sphere_matrix_latlong(const float *rgb, int w, int h, int maxw, const double view[3],
                              int S, const struct afs_axis *theta_h, int *npix)
{
	int f = 1, W, H, x, y, s, n, nh = (int)theta_h->count, *cr;
	float *small;
	double frame[9], *R, *dir, centre = 0;
	while (w / f > maxw)
		f *= 2;
	W = w / f, H = h / f;
	small = xcalloc(3 * (size_t)W * H, sizeof *small);
	for (y = 0; y < H * f; y++)
		for (x = 0; x < W * f; x++) {
			const float *p = rgb + 3 * ((size_t)y * w + x);
			/* weight by the true solid angle of each fine texel */
			double sa = latlong_solid_angle(y, w, h);
			float *q = small + 3 * ((size_t)(y / f) * W + x / f);
			q[0] += (float)(p[0] * sa), q[1] += (float)(p[1] * sa), q[2] += (float)(p[2] * sa);
		}
	dir = xmalloc(3 * (size_t)W * H * sizeof *dir);
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++)
			latlong_dir(x, y, W, H, dir + 3 * ((size_t)y * W + x));
	camera_frame(view, frame);
	n = sphere_pixels(S, NULL);
	cr = xmalloc(2 * (size_t)n * sizeof *cr);
	sphere_pixels(S, cr);
	R = xcalloc((size_t)n * 3 * nh, sizeof *R);
	#pragma omp parallel for schedule(dynamic, 16)
	for (s = 0; s < n; s++) {
		double nrm[3], *r = R + (size_t)s * 3 * nh;
		size_t t;
		sphere_normal(S, cr[2 * s], cr[2 * s + 1], frame, nrm);
		for (t = 0; t < (size_t)W * H; t++) {
			const double *d = dir + 3 * t;
			double ci = d[0] * nrm[0] + d[1] * nrm[1] + d[2] * nrm[2], hv[3], len, ch;
			const float *L = small + 3 * t;
			int b;
			if (ci <= 0)
				continue;
			hv[0] = d[0] + view[0], hv[1] = d[1] + view[1], hv[2] = d[2] + view[2];
			len = sqrt(hv[0] * hv[0] + hv[1] * hv[1] + hv[2] * hv[2]);
			if (len < 1e-12)
				continue;
			ch = (hv[0] * nrm[0] + hv[1] * nrm[1] + hv[2] * nrm[2]) / len;
			b = cell_of(theta_h, acos(fmax(-1, fmin(1, ch))));
			r[b] += L[0] * ci;
			r[nh + b] += L[1] * ci;
			r[2 * nh + b] += L[2] * ci;
		}
	}
	for (size_t t = 0; t < (size_t)W * H; t++) {
		const double *d = dir + 3 * t;
		double ci = d[0] * view[0] + d[1] * view[1] + d[2] * view[2];
		if (ci > 0)
			centre += luminance(small + 3 * t) * ci / M_PI;
	}
	if (centre > 0)
		for (size_t i = 0; i < (size_t)n * 3 * nh; i++)
			R[i] /= centre;
	free(small);
	free(dir);
	free(cr);
	*npix = n;
	return R;
}
