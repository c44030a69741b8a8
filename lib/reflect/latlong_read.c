/* latlong_read.c: lat-long maps from EXR files (kept apart from latlong.c, which
 * needs no image library). */
#include <math.h>
#include <stdlib.h>

#include "image_io.h"
#include "latlong.h"
#include "sphere.h"
#include "util.h"

float *latlong_read(const char *path, int *w, int *h)
{
	char err[256];
	float *rgb;
	size_t i;
	if (exr_read_rgb(path, w, h, &rgb, err, sizeof err) < 0)
		die("%s: %s", path, err);
	if (*w != 2 * *h)
		die("%s: %d x %d is not a lat-long map (width must be twice the height)", path, *w, *h);
	for (i = 0; i < 3 * (size_t)*w * *h; i++) {
		if (!isfinite(rgb[i]))
			die("%s: pixel %zu is not finite", path, i / 3);
		if (rgb[i] < 0)
			rgb[i] = 0;
	}
	return rgb;
}


double *sphere_matrix_map(const char *path, double view[3], int S, const struct afs_axis *theta_h,
                          int *npix)
{
	double len = sqrt(view[0] * view[0] + view[1] * view[1] + view[2] * view[2]), *R;
	int w, h;
	float *rgb;
	if (!(len > 0))
		usage_die("--view must not be zero");
	view[0] /= len, view[1] /= len, view[2] /= len;
	rgb = latlong_read(path, &w, &h);
	R = sphere_matrix_latlong(rgb, w, h, 256, view, S, theta_h, npix);
	free(rgb);
	return R;
}
