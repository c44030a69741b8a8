/* svbrdf-gen: svBRDF test cases over basis materials.
 *
 * The thesis's svBRDF test cases (Figure 2.9) and svBRDFs whose weights come from a
 * photograph, over the basis materials of a rho stream. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "image_io.h"
#include "latlong.h"
#include "svbrdf.h"
#include "util.h"

/* the message of a library call that failed */
static char emsg[1024];

enum { O_CASE = 256, O_SIZE, O_SEED, O_IMAGE, O_NOISE };

static double uniform01(unsigned long long *s)
{
	*s ^= *s << 13, *s ^= *s >> 7, *s ^= *s << 17;
	return (double)(*s >> 11) * 0x1.0p-53;
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"case", required_argument, 0, O_CASE}, {"size", required_argument, 0, O_SIZE},
		{"seed", required_argument, 0, O_SEED}, {"image", required_argument, 0, O_IMAGE},
		{"noise", required_argument, 0, O_NOISE}, {0}};
	const char *output = NULL, *cs = NULL, *image = NULL;
	int c, W = 64, H = 32, x, y, j, M, iw = 0, ih = 0, inch = 0;
	long clipped = 0;
	unsigned long long seed = 1;
	double noise = 0.15;
	float *w, *px = NULL;
	struct afs_reader r;
	struct afs_writer wr;
	struct curves basis;
	char err[256];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_CASE: cs = optarg; break;
		case O_SIZE:
			if (sscanf(optarg, "%dx%d", &W, &H) != 2 || W < 2 || H < 1 || W > 16384 || H > 16384)
				usage_die("--size: '%s' is not WxH within 2..16384", optarg);
			break;
		case O_SEED: seed = (unsigned long long)parse_long(optarg, 1, 1L << 40, "--seed"); break;
		case O_IMAGE: image = optarg; break;
		case O_NOISE: noise = parse_double(optarg, "--noise"); break;
		default: args_common(c, &output);
		}
	}
	if (!cs || (strcmp(cs, "gradient") && strcmp(cs, "noisy-gradient") && strcmp(cs, "edge") && strcmp(cs, "photo")))
		usage_die("--case: gradient, noisy-gradient, edge or photo");
	if (!strcmp(cs, "photo") != !!image)
		usage_die("--image FILE goes with --case photo, and only with it");
	if (argc - optind > 1)
		usage_die("one basis at most");
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	if (curves_read(&r, &basis, emsg, sizeof emsg) < 0)
		die("%s", emsg);
	M = basis.n;
	if (M < 2 || (strcmp(cs, "photo") && M != 2) || M > 3)
		die("%s: frame 1: %d basis materials; the %s case takes %s", r.name, M, cs,
		    strcmp(cs, "photo") ? "2" : "2 or 3");
	if (image && image_read_srgb(image, &iw, &ih, &inch, &px, &clipped, err, sizeof err) < 0)
		die("%s: %s", image, err);
	if (clipped)
		warn("%s: %ld pixels lie outside sRGB's gamut in its ICC profile: clipped to it", image, clipped);
	w = xcalloc((size_t)W * H * M, sizeof *w);
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			float *p = w + ((size_t)y * W + x) * M;
			double t = (double)x / (W - 1);
			if (!strcmp(cs, "edge"))
				t = x < W / 2 ? 0 : 1;
			if (!strcmp(cs, "noisy-gradient"))
				t = fmin(1, fmax(0, t + noise * (2 * uniform01(&seed) - 1)));
			if (image) {
				/* nearest source pixel; the photo's luminance chooses the mix */
				int sx = (int)((x + 0.5) * iw / W), sy = (int)((y + 0.5) * ih / H);
				const float *q = px + ((size_t)sy * iw + sx) * inch;
				float rgb[3] = {q[0], q[inch > 2 ? 1 : 0], q[inch > 2 ? 2 : 0]};
				t = fmin(1, fmax(0, luminance(rgb)));
				if (M == 3) {
					p[0] = (float)fmax(0, 1 - 2 * t);
					p[2] = (float)fmax(0, 2 * t - 1);
					p[1] = 1 - p[0] - p[2];
					continue;
				}
			}
			p[0] = (float)(1 - t);
			p[1] = (float)t;
			for (j = 2; j < M; j++)
				p[j] = 0;
		}
	afs_open_output(&wr, output);
	if (svbrdf_write(&wr, &basis, H, W, w, argc, argv, NULL) < 0)
		afs_write_die(&wr);
	afs_close_output(&wr);
	return EXIT_OK;
}
