/* latlong_read.c: lat-long maps from EXR files (kept apart from latlong.c, which
 * needs no image library). */
#include <math.h>
#include <stdlib.h>

#include "image.h"
#include "latlong.h"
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

