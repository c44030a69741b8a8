/* picture.c: tone curves and the atomic picture writer. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "icc_decode.h"
#include "image_io.h"
#include "ofile.h"
#include "picture.h"
#include "util.h"

int tonemap_parse(const char *s)
{
	if (!strcmp(s, "clamp")) return TONEMAP_CLAMP;
	if (!strcmp(s, "reinhard")) return TONEMAP_REINHARD;
	if (!strcmp(s, "filmic")) return TONEMAP_FILMIC;
	return -1;
}

static double srgb(double v)
{
	return srgb_encode(v < 0 ? 0 : v > 1 ? 1 : v);
}

static double curve(double v, int tm)
{
	if (tm == TONEMAP_REINHARD)
		return v / (1 + v);
	if (tm == TONEMAP_FILMIC) {   /* Hable's curve, white point 4 */
		const double A = 0.15, B = 0.5, C = 0.1, D = 0.2, E = 0.02, F = 0.3;
		double x = 2 * v, wp = 4;
#define HABLE(x) (((x) * (A * (x) + C * B) + D * E) / ((x) * (A * (x) + B) + D * F) - E / F)
		return HABLE(x) / HABLE(wp);
	}
	return v;
}

static const char *ext(const char *path)
{
	const char *d = strrchr(path, '.');
	return d ? d + 1 : "";
}

int image_write_atomic(const char *path, int w, int h, int nch, const float *img, int bits,
                       char *err, size_t errlen)
{
	/* staged with the program's other outputs (ofile.h); the temporary keeps the
	 * extension, by which the library picks the format */
	const char *tmp = ofile_path_try(path, err, errlen);
	int rc;
	if (!tmp)
		return -1;
	rc = image_write(tmp, w, h, nch, img, bits, err, errlen);
	if (rc)
		ofile_drop(tmp);
	return rc;
}

int image_write_tonemapped(const char *path, float *img, int w, int h, int tm, char *err, size_t errlen)
{
	const char *e = ext(path);
	int linear = !strcasecmp(e, "exr") || !strcasecmp(e, "hdr");
	int bits = !strcasecmp(e, "tif") || !strcasecmp(e, "tiff") ? 16 : 8;
	size_t i, n = (size_t)w * h * 3;
	if (!linear)
		for (i = 0; i < n; i++)
			img[i] = (float)srgb(curve(img[i], tm));
	return image_write_atomic(path, w, h, 3, img, linear ? 32 : bits, err, errlen);
}

void heat_panel(float *img, int W, int x0, int y0, int w, int h, const float *v, int rows, int cols, float vmax)
{
	int X, Y;
	for (Y = 0; Y < h; Y++)
		for (X = 0; X < w; X++) {
			float t = v[(size_t)(Y * rows / h) * cols + X * cols / w] / (vmax > 0 ? vmax : 1), *o;
			t = t < 0 ? 0 : t > 1 ? 1 : t;
			o = img + 3 * ((size_t)(y0 + Y) * W + x0 + X);
			/* black, red, yellow, white: brightness grows with the value */
			o[0] = fminf(1, 3 * t);
			o[1] = fminf(1, fmaxf(0, 3 * t - 1));
			o[2] = fmaxf(0, 3 * t - 2);
		}
}
