/* icc_decode.c: see icc_decode.h. */
#include <lcms2.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "icc_decode.h"
#include "image_io.h"
#include "util.h"

struct icc_decode {
	cmsHTRANSFORM x;
	int grey;
};

double srgb_decode(double v) { return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4); }
double srgb_encode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055; }

/* The destination: linear values on sRGB's primaries and white (or a grey of
 * D65 white), so that relative colorimetry maps the file's white to 1, 1, 1. */
static cmsHPROFILE linear_srgb(int grey)
{
	cmsCIExyY d65 = {0.3127, 0.3290, 1.0};
	cmsCIExyYTRIPLE prim = {{0.64, 0.33, 1}, {0.30, 0.60, 1}, {0.15, 0.06, 1}};
	cmsToneCurve *lin = cmsBuildGamma(NULL, 1.0), *curves[3] = {lin, lin, lin};
	cmsHPROFILE p = grey ? cmsCreateGrayProfile(&d65, lin) : cmsCreateRGBProfile(&d65, &prim, curves);
	cmsFreeToneCurve(lin);
	return p;
}

/* What the transform does on a grid of 9^3 colours (9 greys), against the sRGB
 * curve and against nothing. */
static int probe(struct icc_decode *d)
{
	float in[729 * 3], out[729 * 3];
	double ds = 0, dl = 0;
	int n = d->grey ? 9 : 729;
	for (int i = 0; i < n; i++)
		for (int c = 0; c < 3; c++)
			in[3 * i + c] = (float)((d->grey ? i : c == 0 ? i % 9 : c == 1 ? i / 9 % 9 : i / 81) / 8.0);
	memcpy(out, in, sizeof in);
	icc_decode_apply(d, out, (size_t)n);
	for (int i = 0; i < 3 * n; i++) {
		ds = fmax(ds, fabs(out[i] - srgb_decode(in[i])));
		dl = fmax(dl, fabs(out[i] - in[i]));
	}
	return ds <= ICC_SAME_TOL ? ICC_SRGB : dl <= ICC_SAME_TOL ? ICC_LINEAR : ICC_OTHER;
}

/* The transform from src (closed here) to linear sRGB, probed; desc names src. */
static struct icc_decode *decode_from(cmsHPROFILE src, int grey, int *kind, const char *desc, char *err,
                                      size_t errlen)
{
	cmsHPROFILE dst = linear_srgb(grey);
	struct icc_decode *d = xcalloc(1, sizeof *d);
	d->grey = grey;
	d->x = cmsCreateTransform(src, grey ? TYPE_GRAY_FLT : TYPE_RGB_FLT, dst, grey ? TYPE_GRAY_FLT : TYPE_RGB_FLT,
	                          INTENT_RELATIVE_COLORIMETRIC, 0);
	cmsCloseProfile(src);
	cmsCloseProfile(dst);
	if (!d->x) {
		snprintf(err, errlen, "its colour space '%s' cannot be converted to sRGB by lcms2", desc);
		free(d);
		return NULL;
	}
	*kind = probe(d);
	return d;
}

struct icc_decode *icc_decode_open(const unsigned char *icc, size_t len, int nch, int *kind, char *desc,
                                   size_t desclen, char *err, size_t errlen)
{
	cmsHPROFILE src = cmsOpenProfileFromMem(icc, (cmsUInt32Number)len);
	int grey = nch < 3;
	if (!src) {
		snprintf(err, errlen, "its ICC profile (%zu bytes) cannot be read", len);
		return NULL;
	}
	if (cmsGetColorSpace(src) != (grey ? cmsSigGrayData : cmsSigRgbData)) {
		snprintf(err, errlen, "its ICC profile is not %s, but the image has %d channel%s", grey ? "grey" : "RGB",
		         nch, nch == 1 ? "" : "s");
		cmsCloseProfile(src);
		return NULL;
	}
	if (!cmsGetProfileInfoASCII(src, cmsInfoDescription, "en", "US", desc, (cmsUInt32Number)desclen))
		snprintf(desc, desclen, "unnamed");
	return decode_from(src, grey, kind, desc, err, errlen);
}

struct icc_decode *icc_decode_chroma(const float c[8], int *kind, char *desc, size_t desclen, char *err,
                                     size_t errlen)
{
	cmsCIExyY white = {c[6], c[7], 1};
	cmsCIExyYTRIPLE prim = {{c[0], c[1], 1}, {c[2], c[3], 1}, {c[4], c[5], 1}};
	cmsToneCurve *lin = cmsBuildGamma(NULL, 1.0), *curves[3] = {lin, lin, lin};
	cmsHPROFILE src;
	for (int i = 0; i < 8; i++)
		if (!(c[i] > 0 && c[i] < 1)) {
			snprintf(err, errlen, "its chromaticities (%g, %g; %g, %g; %g, %g; white %g, %g) are not CIE xy "
			         "coordinates", c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]);
			cmsFreeToneCurve(lin);
			return NULL;
		}
	src = cmsCreateRGBProfile(&white, &prim, curves);
	cmsFreeToneCurve(lin);
	snprintf(desc, desclen, "chromaticities %.4g,%.4g %.4g,%.4g %.4g,%.4g white %.4g,%.4g", c[0], c[1], c[2], c[3],
	         c[4], c[5], c[6], c[7]);
	if (!src) {
		snprintf(err, errlen, "its chromaticities (%s) are not a colour space lcms2 can build", desc);
		return NULL;
	}
	return decode_from(src, 0, kind, desc, err, errlen);
}

long icc_decode_apply(struct icc_decode *d, float *rgb, size_t n)
{
	long clipped = 0;
	if (d->grey) {
		float *g = xmalloc((n ? n : 1) * sizeof *g);
		for (size_t i = 0; i < n; i++)
			g[i] = rgb[3 * i];
		cmsDoTransform(d->x, g, g, (cmsUInt32Number)n);
		for (size_t i = 0; i < n; i++)
			rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = g[i];
		free(g);
	} else {
		cmsDoTransform(d->x, rgb, rgb, (cmsUInt32Number)n);
	}
	for (size_t i = 0; i < n; i++) {
		int out = 0;
		for (int c = 0; c < 3; c++) {
			float v = rgb[3 * i + c];
			/* a wider gamut's saturated colours come out below 0 or above 1 */
			if (!(v >= -1e-6f && v <= 1 + 1e-6f))
				out = 1;
			rgb[3 * i + c] = v < 0 ? 0 : v > 1 ? 1 : v;
		}
		clipped += out;
	}
	return clipped;
}

void icc_decode_free(struct icc_decode *d)
{
	if (d)
		cmsDeleteTransform(d->x);
	free(d);
}

int image_read_srgb(const char *path, int *w, int *h, int *nch, float **px, long *clipped, char *err,
                    size_t errlen)
{
	unsigned char *icc = NULL;
	size_t len = 0, n, i0;
	int kind, c;
	char desc[128], why[256];
	struct icc_decode *d;
	*clipped = 0;
	if (image_read_icc(path, w, h, nch, px, NULL, &icc, &len, err, errlen) < 0)
		return -1;
	if (!icc)
		return 0;
	d = icc_decode_open(icc, len, *nch, &kind, desc, sizeof desc, why, sizeof why);
	free(icc);
	if (!d) {
		snprintf(err, errlen, "%s", why);
		free(*px), *px = NULL;
		return -1;
	}
	n = (size_t)*w * *h;
	for (i0 = 0; i0 < n && kind != ICC_SRGB; i0 += 256) {
		float rgb[3 * 256], *p = *px + i0 * *nch;
		size_t m = n - i0 < 256 ? n - i0 : 256, i;
		int nc = *nch >= 3 ? 3 : 1;
		/* lcms2 meets only values in [0, 1]: a float image's NaN could index a
		 * profile's tables */
		for (i = 0; i < m; i++)
			for (c = 0; c < 3; c++) {
				float q = p[i * *nch + (nc == 3 ? c : 0)];
				rgb[3 * i + c] = q >= 0 && q <= 1 ? q : q > 1 ? 1 : 0;
			}
		if (kind == ICC_OTHER)
			*clipped += icc_decode_apply(d, rgb, m);
		for (i = 0; i < m; i++)
			for (c = 0; c < nc; c++)
				p[i * *nch + c] = (float)srgb_encode(fmin(1, fmax(0, rgb[3 * i + c])));
	}
	icc_decode_free(d);
	return 0;
}
