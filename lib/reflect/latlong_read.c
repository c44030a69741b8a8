/* latlong_read.c: lat-long maps from EXR files (kept apart from latlong.c, which
 * needs no image library). */
#include <math.h>
#include <stdlib.h>

#include "image_io.h"
#include "latlong.h"
#include "sphere.h"
#include "util.h"

float *latlong_read(const char *path, int *w, int *h, char *err, size_t errlen)
{
	char why[256];
	float *rgb;
	size_t i;
	if (exr_read_rgb(path, w, h, &rgb, why, sizeof why) < 0)
		return snprintf(err, errlen, "%s: %s", path, why), NULL;
	if (*w != 2 * *h)
		return snprintf(err, errlen, "%s: %d x %d is not a lat-long map (width must be twice the height)", path,
		                *w, *h), free(rgb), NULL;
	for (i = 0; i < 3 * (size_t)*w * *h; i++) {
		if (!isfinite(rgb[i]))
			return snprintf(err, errlen, "%s: pixel %zu is not finite", path, i / 3), free(rgb), NULL;
		if (rgb[i] < 0)
			rgb[i] = 0;
	}
	return rgb;
}


double *sphere_matrix_map(const char *path, double view[3], int S, const struct afs_axis *theta_h, int *npix,
                          char *err, size_t errlen)
{
	double len = sqrt(view[0] * view[0] + view[1] * view[1] + view[2] * view[2]), *R;
	int w, h;
	float *rgb;
	view[0] /= len, view[1] /= len, view[2] /= len;
	if (!(rgb = latlong_read(path, &w, &h, err, errlen)))
		return NULL;
	R = sphere_matrix_latlong(rgb, w, h, 256, view, S, theta_h, npix);
	free(rgb);
	return R;
}
