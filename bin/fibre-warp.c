/* fibre-warp: projector images for fibre displays, and camera images back onto the
 * surface.
 *
 * The display's projector image (thesis 4.5.1): each pixel on the base takes the
 * colour of the texture at the (u, v) of the fibre whose core it enters; or, for
 * sensing (4.5.2), a camera image of the base back onto the surface's texture.
 * Optionally evens out the fibres' estimated transmission. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "image_io.h"
#include "correlation.h"
#include "picture.h"
#include "util.h"
#include "display_warp.h"
#include "fibre.h"

enum { O_TEXTURE = 256, O_CAMERA, O_SIZE, O_BASE, O_COMP };

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"texture", required_argument, 0, O_TEXTURE}, {"camera", required_argument, 0, O_CAMERA},
		{"size", required_argument, 0, O_SIZE}, {"base", required_argument, 0, O_BASE},
		{"compensate", no_argument, 0, O_COMP}, {0}};
	const char *output = NULL, *texture = NULL, *camera = NULL;
	int c, W = 0, H = 0, comp = 0, hasbase = 0;
	double rect[4];
	struct afs_reader r;
	struct afs_frame f;
	char err[512];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		if (c == O_TEXTURE)
			texture = optarg;
		else if (c == O_CAMERA)
			camera = optarg;
		else if (c == O_SIZE) {
			if (sscanf(optarg, "%dx%d", &W, &H) != 2 || W < 1 || H < 1 || W > 65536 || H > 65536)
				usage_die("--size is WxH");
		} else if (c == O_BASE) {
			if (parse_doubles(optarg, rect, 4, "--base") != 4 || !(rect[2] > rect[0]) || !(rect[3] > rect[1]))
				usage_die("--base is X0,Y0,X1,Y1 with X1 > X0 and Y1 > Y0");
			hasbase = 1;
		} else if (c == O_COMP)
			comp = 1;
		else
			args_common(c, &output);
	}
	if (!texture == !camera)
		usage_die("one of --texture (display) or --camera (sensing) is needed");
	if (!output)
		usage_die("-o IMAGE is needed");
	if (argc - optind > 1)
		usage_die("one input at most");
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	eafs_next(&r, &f, "polylines");
	{
		/* not needed here, but read so its values are checked like any input's */
		double buf[6 * 1024];
		for (uint64_t left = afs_frame_elements(&f); left > 0;) {
			size_t k = left < 6 * 1024 ? (size_t)left : 6 * 1024;
			eafs_read_f64(&r, buf, k);
			left -= k;
		}
	}
	afs_frame_free(&f);
	eafs_next(&r, &f, "table");
	if (!afs_meta_get(&f, "table") || strcmp(afs_meta_get(&f, "table"), "fibres"))
		afs_die(&r, "expected mesh-fibers' fibres table");
	static const char *const need[5] = {"printed", "base_x", "u", "transmission", "hex0_x"};
	int col[5];
	for (int k = 0; k < 5; k++)
		if ((col[k] = fibre_table_column(&f, need[k])) < 0)
			afs_die(&r, "the fibres table has no column %s (mesh-fibers --lattice hex writes it)", need[k]);
	int cc = col[0], cb = col[1], cu = col[2], ct = col[3], ch = col[4], nc = (int)f.axis[1].count;
	size_t nall;
	double *t = eafs_read_all_f64(&r, &f, &nall);
	int rows = (int)f.axis[0].count, n = 0;
	struct warp_fibre *fb = xmalloc((size_t)(rows > 0 ? rows : 1) * sizeof *fb);
	double *tr = xmalloc((size_t)(rows > 0 ? rows : 1) * sizeof *tr);
	for (int i = 0; i < rows; i++) {
		const double *q = t + (size_t)i * nc;
		if (!(q[cc] > 0.5))
			continue;
		struct warp_fibre *w = &fb[n];
		w->base[0] = q[cb], w->base[1] = q[cb + 1], w->uv[0] = q[cu], w->uv[1] = q[cu + 1];
		w->transmission = q[ct];
		for (int k = 0; k < 6; k++)
			w->hex[k][0] = q[ch + 2 * k], w->hex[k][1] = q[ch + 2 * k + 1];
		tr[n++] = q[ct];
	}
	free(t);
	if (n == 0)
		afs_die(&r, "no connected fibre to warp through");
	/* compensation: every fibre dimmed to the 5th percentile's transmission, so
	 * the surface is even; the dimmest 5% stay as they are */
	double tref = stats_quantile(tr, n, 0.05);
	free(tr);
	struct warp w;
	warp_init(&w, fb, n);
	if (!hasbase) {
		double m = 0.02 * fmax(w.hi[0] - w.lo[0], w.hi[1] - w.lo[1]) + 2 * w.cell;
		rect[0] = w.lo[0] - m, rect[1] = w.lo[1] - m, rect[2] = w.hi[0] + m, rect[3] = w.hi[1] + m;
	}
	int tw, th, tn;
	float *src;
	long clipped;
	if (image_read_srgb(texture ? texture : camera, &tw, &th, &tn, &src, &clipped, err, sizeof err) < 0)
		die("%s: %s", texture ? texture : camera, err);
	if (clipped)
		warn("%s: %ld pixels lie outside sRGB's gamut in its ICC profile: clipped to it", texture ? texture : camera,
		     clipped);
	int nch = tn >= 3 ? 3 : 1;
	if (!W) {
		/* the projector: 1024 pixels across the base; the texture: the input's size */
		W = texture ? 1024 : tw;
		H = texture ? (int)lround(1024 * (rect[3] - rect[1]) / (rect[2] - rect[0])) : th;
		if (H < 1)
			H = 1;
	}
	float *out = xcalloc((size_t)W * H * 3, sizeof *out), px[4];
	double reach = 0.75 * w.ucell * 1.2;
	#pragma omp parallel for schedule(static) private(px)
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			int k;
			float *o = out + ((size_t)y * W + x) * 3;
			float gain = 1;
			if (texture) {
				double bx = rect[0] + (x + 0.5) / W * (rect[2] - rect[0]), by = rect[3] - (y + 0.5) / H * (rect[3] - rect[1]);
				if ((k = warp_at_base(&w, bx, by)) < 0)
					continue;
				/* the texture's (u, v): u to the right, v up */
				warp_sample(src, tw, th, tn, fb[k].uv[0] * tw, (1 - fb[k].uv[1]) * th, px);
				if (comp)
					gain = (float)fmin(1, tref / fmax(fb[k].transmission, 1e-12));
			} else {
				double u = (x + 0.5) / W, v = 1 - (y + 0.5) / H;
				if ((k = warp_at_uv(&w, u, v, reach)) < 0)
					continue;
				double cx = (fb[k].base[0] - rect[0]) / (rect[2] - rect[0]) * tw, cy = (rect[3] - fb[k].base[1]) / (rect[3] - rect[1]) * th;
				warp_sample(src, tw, th, tn, cx, cy, px);
				if (comp)
					gain = (float)(tref / fmax(fb[k].transmission, 1e-12));
			}
			for (int c2 = 0; c2 < 3; c2++)
				o[c2] = gain * px[nch == 3 ? c2 : 0];
		}
	if (image_write_atomic(output, W, H, 3, out, 8, err, sizeof err) < 0)
		die("%s: %s", output, err);
	free(out), free(src), free(fb);
	warp_free(&w);
	afs_frame_free(&f);
	return 0;
}
