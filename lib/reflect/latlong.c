/* latlong.c: lat-long maps: radial profiles and spherical-harmonic spectra. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "latlong.h"
#include "util.h"

void latlong_dir(int x, int y, int w, int h, double d[3])
{
	double th = M_PI * (y + 0.5) / h, ph = 2 * M_PI * (x + 0.5) / w;
	d[0] = sin(th) * cos(ph);
	d[1] = sin(th) * sin(ph);
	d[2] = cos(th);
}

double latlong_solid_angle(int y, int w, int h)
{
	/* exact area of the pixel's latitude band slice */
	double t0 = M_PI * y / h, t1 = M_PI * (y + 1) / h;
	return 2 * M_PI / w * (cos(t0) - cos(t1));
}

double luminance(const float *rgb)
{
	return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

void latlong_profile(const float *rgb, int w, int h, const double axis[3], int nbins,
                     double *theta, double *val)
{
	double *wsum = xcalloc((size_t)nbins, sizeof *wsum);
	int x, y, i;
	memset(val, 0, (size_t)nbins * sizeof *val);
	for (y = 0; y < h; y++) {
		double dw = latlong_solid_angle(y, w, h);
		for (x = 0; x < w; x++) {
			double d[3], c, a;
			latlong_dir(x, y, w, h, d);
			c = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2];
			a = acos(fmax(-1, fmin(1, c)));
			i = (int)(a / M_PI * nbins);
			if (i >= nbins)
				i = nbins - 1;
			val[i] += dw * luminance(rgb + 3 * ((size_t)y * w + x));
			wsum[i] += dw;
		}
	}
	for (i = 0; i < nbins; i++) {
		theta[i] = (i + 0.5) * M_PI / nbins;
		if (wsum[i] > 0)
			val[i] /= wsum[i];
		else
			val[i] = -1;
	}
	for (i = 1; i < nbins; i++)
		if (val[i] < 0)
			val[i] = val[i - 1];
	for (i = nbins - 2; i >= 0; i--)
		if (val[i] < 0)
			val[i] = val[i + 1];
	free(wsum);
}

void latlong_sh_energy(const float *rgb, int w, int h, int lmax, double *energy)
{
	int L = lmax + 1, x, y, l, m;
	double *c = xcalloc((size_t)L * L * 2, sizeof *c);  /* [l][m][cos|sin] */
	double *rc = xmalloc((size_t)L * sizeof *rc), *rs = xmalloc((size_t)L * sizeof *rs);
	double *P = xmalloc((size_t)L * L * sizeof *P);
	for (y = 0; y < h; y++) {
		double th = M_PI * (y + 0.5) / h, ct = cos(th), st = sin(th);
		double dw = latlong_solid_angle(y, w, h) * w;  /* the whole row's solid angle */
		/* the row's Fourier sums over azimuth */
		for (m = 0; m < L; m++) {
			rc[m] = rs[m] = 0;
			for (x = 0; x < w; x++) {
				double ph = 2 * M_PI * (x + 0.5) / w, v = luminance(rgb + 3 * ((size_t)y * w + x));
				rc[m] += v * cos(m * ph);
				rs[m] += v * sin(m * ph);
			}
			rc[m] /= w;
			rs[m] /= w;
		}
		/* fully normalised associated Legendre functions, stable recurrences */
		P[0] = sqrt(1 / (4 * M_PI));
		for (m = 1; m < L; m++)
			P[m * L + m] = -sqrt((2.0 * m + 1) / (2.0 * m)) * st * P[(m - 1) * L + m - 1];
		for (m = 0; m < L; m++) {
			if (m + 1 < L)
				P[(m + 1) * L + m] = sqrt(2.0 * m + 3) * ct * P[m * L + m];
			for (l = m + 2; l < L; l++) {
				double a = sqrt((4.0 * l * l - 1) / ((double)l * l - (double)m * m));
				double b = sqrt((((double)l - 1) * (l - 1) - (double)m * m) / (4.0 * (l - 1) * (l - 1) - 1));
				P[l * L + m] = a * (ct * P[(l - 1) * L + m] - b * P[(l - 2) * L + m]);
			}
		}
		for (l = 0; l < L; l++)
			for (m = 0; m <= l; m++) {
				double k = m ? sqrt(2.0) : 1;
				c[2 * (l * L + m)] += dw * k * P[l * L + m] * rc[m];
				c[2 * (l * L + m) + 1] += dw * k * P[l * L + m] * rs[m];
			}
	}
	for (l = 0; l < L; l++) {
		energy[l] = 0;
		for (m = 0; m <= l; m++)
			energy[l] += c[2 * (l * L + m)] * c[2 * (l * L + m)] +
				     (m ? c[2 * (l * L + m) + 1] * c[2 * (l * L + m) + 1] : 0);
	}
	free(c);
	free(rc);
	free(rs);
	free(P);
}

double sh_exponent(const double *energy, int l0, int l1)
{
	double sx = 0, sy = 0, sxx = 0, sxy = 0;
	int l, n = 0;
	for (l = l0; l <= l1; l++) {
		double x, y;
		if (!(energy[l] > 0))
			continue;
		x = log(l);
		y = log(energy[l] / (2 * l + 1));
		sx += x, sy += y, sxx += x * x, sxy += x * y;
		n++;
	}
	if (n < 2)
		return NAN;
	return -(n * sxy - sx * sy) / (n * sxx - sx * sx);
}
