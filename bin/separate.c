/* separate: ink separations of a printed svBRDF for a print workflow: one contone
 * image per ink (16-bit TIFF) and halftoned masks whose local ink fractions match the
 * weights (vector error diffusion: every dot gets exactly one ink stack). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "afs_io.h"
#include "args.h"
#include "image_io.h"
#include "svbrdf.h"
#include "picture.h"
#include "util.h"

enum { O_PREFIX = 256, O_NOHALFTONE };

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"prefix", required_argument, 0, O_PREFIX}, {"no-halftone", no_argument, 0, O_NOHALFTONE}, {0}};
	const char *prefix = NULL;
	int c, halftone = 1, i, y, K, W, H;
	struct afs_reader r;
	struct svbrdf sv = {0};
	float *plane, *err0, *err1;
	unsigned char *dot;
	char path[4096], e[256];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		if (c == O_PREFIX)
			prefix = optarg;
		else if (c == O_NOHALFTONE)
			halftone = 0;
		else
			args_common(c, NULL);
	}
	if (!prefix)
		usage_die("--prefix PATH is needed (files PATH-INK.tif, PATH-INK-dots.png)");
	if (argc - optind > 1)
		usage_die("one input at most");
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	curves_read(&r, &sv.basis);
	if (!sv.basis.f.axis[0].labels)
		afs_die(&r, "the inks need names");
	if (!svbrdf_read_weights(&r, &sv))
		die("%s: frame 2: missing (expected the ink weights)", r.name);
	K = sv.M, W = sv.cols, H = sv.rows;
	plane = xmalloc((size_t)W * H * 3 * sizeof *plane);
	dot = xcalloc((size_t)W * H, 1);
	if (halftone) {
		/* Floyd-Steinberg on the weight vector: each pixel prints the ink with the
		 * largest wanted-plus-carried amount, and the difference moves on */
		err0 = xcalloc((size_t)(W + 2) * K, sizeof *err0);
		err1 = xcalloc((size_t)(W + 2) * K, sizeof *err1);
		for (y = 0; y < H; y++) {
			int serp = y & 1;
			for (int xi = 0; xi < W; xi++) {
				int x0 = serp ? W - 1 - xi : xi, best = 0, dir = serp ? -1 : 1;
				float *cur = err0 + (size_t)(x0 + 1) * K, v[256];
				for (i = 0; i < K; i++) {
					v[i] = sv.w[((size_t)y * W + x0) * K + i] + cur[i];
					if (v[i] > v[best])
						best = i;
				}
				dot[(size_t)y * W + x0] = (unsigned char)best;
				for (i = 0; i < K; i++) {
					float q = v[i] - (i == best);
					err0[(size_t)(x0 + 1 + dir) * K + i] += q * 7 / 16;
					err1[(size_t)(x0 + 1 - dir) * K + i] += q * 3 / 16;
					err1[(size_t)(x0 + 1) * K + i] += q * 5 / 16;
					err1[(size_t)(x0 + 1 + dir) * K + i] += q * 1 / 16;
				}
			}
			memcpy(err0, err1, (size_t)(W + 2) * K * sizeof *err0);
			memset(err1, 0, (size_t)(W + 2) * K * sizeof *err1);
		}
		free(err0);
		free(err1);
	}
	for (i = 0; i < K; i++) {
		const char *ink = sv.basis.f.axis[0].labels[i];
		for (size_t p = 0; p < (size_t)W * H; p++)
			plane[3 * p] = plane[3 * p + 1] = plane[3 * p + 2] = sv.w[p * K + i];
		snprintf(path, sizeof path, "%s-%s.tif", prefix, ink);
		/* contone: the ink amount, linear (no sRGB curve: this is data, not a picture) */
		if (image_write_atomic(path, W, H, 3, plane, 16, e, sizeof e) < 0)
			die("%s: %s", path, e);
		if (!halftone)
			continue;
		for (size_t p = 0; p < (size_t)W * H; p++)
			plane[3 * p] = plane[3 * p + 1] = plane[3 * p + 2] = dot[p] == i;
		snprintf(path, sizeof path, "%s-%s-dots.png", prefix, ink);
		if (image_write_atomic(path, W, H, 3, plane, 8, e, sizeof e) < 0)
			die("%s: %s", path, e);
	}
	return EXIT_OK;
}
