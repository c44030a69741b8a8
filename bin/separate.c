/* separate: ink separations and halftone masks of a printed svBRDF.
 *
 * Ink separations of a printed svBRDF for a print workflow: one contone image per
 * ink (16-bit TIFF) and halftoned masks whose local ink fractions match the weights
 * (vector error diffusion: every dot gets exactly one ink stack). The print may come
 * as tiles (project's outputs for tiles of one image); either way it is read,
 * diffused and written a row at a time, so a print of any size fits in memory. */
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "image_io.h"
#include "ofile.h"
#include "svbrdf_tile.h"
#include "util.h"

/* the message of a library call that failed */
static char emsg[1024];

enum { O_PREFIX = 256, O_NOHALFTONE, O_EXR, O_BASIS, O_PRINT, O_DPI };

static void out_row(struct image_out *o, const float *row, const char *path)
{
	char e[256];
	if (image_out_row(o, row, e, sizeof e) < 0)
		die("%s: %s", path, e);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"prefix", required_argument, 0, O_PREFIX}, {"no-halftone", no_argument, 0, O_NOHALFTONE},
		{"exr", required_argument, 0, O_EXR}, {"basis", required_argument, 0, O_BASIS},
		{"print", required_argument, 0, O_PRINT}, {"dpi", required_argument, 0, O_DPI}, {0}};
	const char *prefix = NULL, *exr = NULL, *basis = NULL, *print = NULL;
	char *stdin_only[] = {"-"};
	int c, halftone = 1, i, y, K, W, H;
	double dpi = 0;
	uint32_t expect = 0;
	struct curves inks;
	struct stitch *st;
	struct image_out **sep, **dots = NULL;
	struct exr_out *ex = NULL;
	struct afs_writer pw;
	float *w, *err0, *err1, *plane;
	char **path, e[256];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		if (c == O_PREFIX)
			prefix = optarg;
		else if (c == O_NOHALFTONE)
			halftone = 0;
		else if (c == O_EXR)
			exr = optarg;
		else if (c == O_BASIS)
			basis = optarg;
		else if (c == O_PRINT)
			print = optarg;
		else if (c == O_DPI) {
			dpi = parse_double(optarg, "--dpi");
			if (!(dpi > 0 && dpi <= 1e6))
				usage_die("--dpi: %s is not a resolution in (0, 1e6] pixels an inch", optarg);
		} else
			args_common(c, NULL);
	}
	if (!prefix)
		usage_die("--prefix PATH is needed (files PATH-INK.tif, PATH-INK-dots.png)");
	if (basis) {
		/* the basis the tiles must have been made over: an older tile is stale */
		struct afs_reader rb;
		struct curves b;
		afs_open_input(&rb, basis);
		if (curves_read(&rb, &b, emsg, sizeof emsg) < 0)
			die("%s", emsg);
		expect = tile_basis_crc(&b);
	}
	st = optind < argc ? stitch_open(argv + optind, argc - optind, expect, &W, &H, &inks, emsg, sizeof emsg)
	                   : stitch_open(stdin_only, 1, expect, &W, &H, &inks, emsg, sizeof emsg);
	if (!st)
		die("%s", emsg);
	K = inks.n;
	sep = xcalloc((size_t)K, sizeof *sep);
	path = xcalloc(2 * (size_t)K, sizeof *path);
	if (halftone)
		dots = xcalloc((size_t)K, sizeof *dots);
	for (i = 0; i < 2 * K; i++) {
		const char *ink = inks.f.axis[0].labels[i % K];
		if (i >= K && !halftone)
			break;
		path[i] = xmalloc(strlen(prefix) + strlen(ink) + 16);
		sprintf(path[i], i < K ? "%s-%s.tif" : "%s-%s-dots.png", prefix, ink);
		/* one grey channel, as a print workflow takes a plate; contone: the ink
		 * amount, linear (no sRGB curve: this is data, not a picture) */
		if (!((i < K ? sep : dots)[i % K] = image_out_open(ofile_path(path[i]), W, H, 1, i < K ? 16 : 8, dpi, e, sizeof e)))
			die("%s: %s", path[i], e);
	}
	if (exr && !(ex = exr_out_open(ofile_path(exr), W, H, K, (const char *const *)inks.f.axis[0].labels, e, sizeof e)))
		die("%s: %s", exr, e);
	if (print) {
		/* the stitched print as a stream: the inks, then the weights, row by row */
		afs_open_output(&pw, print);
		if (svbrdf_write_head(&pw, &inks, H, W, argc, argv, "stitched", NULL) < 0)
			afs_write_die(&pw);
	}
	w = xmalloc((size_t)W * K * sizeof *w);
	plane = xmalloc((size_t)W * sizeof *plane);
	/* Floyd-Steinberg on the weight vector: each pixel prints the ink with the
	 * largest wanted-plus-carried amount, and the difference moves on */
	err0 = xcalloc((size_t)(W + 2) * K, sizeof *err0);
	err1 = xcalloc((size_t)(W + 2) * K, sizeof *err1);
	{
		unsigned char *dot = xmalloc((size_t)W);
		for (y = 0; y < H; y++) {
			int serp = y & 1;
			if (stitch_row(st, y, w) < 0)
				die("%s", emsg);
			for (int xi = 0; xi < W && halftone; xi++) {
				int x0 = serp ? W - 1 - xi : xi, best = 0, dir = serp ? -1 : 1;
				float *cur = err0 + (size_t)(x0 + 1) * K, v[256];
				for (i = 0; i < K; i++) {
					v[i] = w[(size_t)x0 * K + i] + cur[i];
					if (v[i] > v[best])
						best = i;
				}
				dot[x0] = (unsigned char)best;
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
			for (i = 0; i < K; i++) {
				for (int x = 0; x < W; x++)
					plane[x] = w[(size_t)x * K + i];
				out_row(sep[i], plane, path[i]);
				if (!halftone)
					continue;
				for (int x = 0; x < W; x++)
					plane[x] = dot[x] == i;
				out_row(dots[i], plane, path[K + i]);
			}
			if (print)
				eafs_write_raw(&pw, w, (size_t)W * K);
			if (ex && exr_out_row(ex, w, e, sizeof e) < 0)
				die("%s: %s", exr, e);
			progress("separating rows", y + 1, H);
		}
		progress_end();
		free(dot);
	}
	if (stitch_close(st) < 0)
		die("%s", emsg);
	for (i = 0; i < K; i++) {
		if (image_out_close(sep[i], e, sizeof e) < 0)
			die("%s: %s", path[i], e);
		if (halftone && image_out_close(dots[i], e, sizeof e) < 0)
			die("%s: %s", path[K + i], e);
	}
	if (ex && exr_out_close(ex, e, sizeof e) < 0)
		die("%s: %s", exr, e);
	if (print)
		afs_close_output(&pw);
	/* every image is staged: all appear together at exit, or none */
	return EXIT_OK;
}
