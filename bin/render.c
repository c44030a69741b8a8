/* render: pictures of materials as spheres, and of svBRDFs.
 *
 * Spheres under an environment; svBRDFs, targets and prints, on cylinders or flat. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "angular.h"
#include "args.h"
#include "env.h"
#include "font.h"
#include "image_io.h"
#include "latlong.h"
#include "metric.h"
#include "metric_setup.h"
#include "svbrdf.h"
#include "sphere.h"
#include "picture.h"
#include "util.h"
#include "vec3.h"

/* the message of a library call that failed */
static char emsg[1024];

enum { O_ENV = 256, O_ANGULAR, O_MAP, O_VIEW, O_SIZE, O_COLUMNS, O_EXPOSURE, O_TONEMAP, O_NOLABELS, O_SHAPE, O_ERRMAP };

/* An svBRDF as a flat print seen from the front, or wrapped on a cylinder whose axis
 * runs along the rows (thesis Figure 2.9): left to right is the print's columns,
 * top to bottom the normal turning away from the view. */
static void render_svbrdf(const struct metric *m, const struct svbrdf *sv, int cylinder, double gain,
                          float *img, int W, int x0, int y0, int w, int h)
{
	int n3 = 3 * m->ns, j, X, Y, c;
	double *BI = xmalloc((size_t)sv->M * n3 * sizeof *BI);
	for (j = 0; j < sv->M; j++)
		metric_render(m, sv->basis.rho + (size_t)j * sv->basis.nh * 3, BI + (size_t)j * n3);
	for (Y = 0; Y < h; Y++)
		for (X = 0; X < w; X++) {
			double yy = 1 - 2 * (Y + 0.5) / h, th = cylinder ? asin(yy) : 0, t, px[3] = {0, 0, 0};
			int col = (int)((X + 0.5) * sv->cols / w), row, k;
			/* the top of the picture shows row 0 */
			row = cylinder ? (int)((M_PI / 2 - th) / M_PI * sv->rows) : (int)((Y + 0.5) * sv->rows / h);
			row = row < 0 ? 0 : row >= sv->rows ? sv->rows - 1 : row;
			t = fabs(th) / (M_PI / 2) * m->ns - 0.5;
			k = t < 0 ? 0 : (int)t;
			if (k >= m->ns - 1)
				k = m->ns - 2;
			t = fmin(1, fmax(0, t - k));
			for (j = 0; j < sv->M; j++) {
				float wj = sv->w[((size_t)row * sv->cols + col) * sv->M + j];
				if (wj == 0)
					continue;
				for (c = 0; c < 3; c++)
					px[c] += wj * ((1 - t) * BI[(size_t)j * n3 + 3 * k + c] + t * BI[(size_t)j * n3 + 3 * (k + 1) + c]);
			}
			for (c = 0; c < 3; c++)
				img[3 * ((size_t)(y0 + Y) * W + x0 + X) + c] = (float)(px[c] * gain);
		}
	free(BI);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"env", required_argument, 0, O_ENV}, {"angular", required_argument, 0, O_ANGULAR},
		{"map", required_argument, 0, O_MAP}, {"view", required_argument, 0, O_VIEW},
		{"size", required_argument, 0, O_SIZE}, {"columns", required_argument, 0, O_COLUMNS},
		{"exposure", required_argument, 0, O_EXPOSURE}, {"tonemap", required_argument, 0, O_TONEMAP},
		{"no-labels", no_argument, 0, O_NOLABELS}, {"shape", required_argument, 0, O_SHAPE},
		{"error-map", no_argument, 0, O_ERRMAP}, {0}};
	const char *output = NULL, *envname = NULL, *angular = NULL, *map = NULL;
	double view[3] = {1, 0, 0}, exposure = 0, *rho, *I, frame[9];
	int got, rc, errmap = 0, c, S = 128, cols = 0, labels = 1, tm = TONEMAP_CLAMP, i, s, n, npix, rows, W, H, pad, lab, cyl = 1;
	struct afs_reader r;
	struct afs_frame f;
	struct metric m = {0};
	float *img, white[3] = {0.9f, 0.9f, 0.9f};
	int *cr;
	char err[256];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_ENV: envname = optarg; break;
		case O_ANGULAR: angular = optarg; break;
		case O_MAP: map = optarg; break;
		case O_VIEW:
			if (parse_doubles(optarg, view, 3, "--view") != 3)
				usage_die("--view needs x,y,z");
			break;
		case O_SIZE: S = (int)parse_long(optarg, 8, 4096, "--size"); break;
		case O_COLUMNS: cols = (int)parse_long(optarg, 1, 1000, "--columns"); break;
		case O_EXPOSURE: exposure = parse_double(optarg, "--exposure"); break;
		case O_TONEMAP:
			if ((tm = tonemap_parse(optarg)) < 0)
				usage_die("--tonemap: '%s' is not clamp, reinhard or filmic", optarg);
			break;
		case O_NOLABELS: labels = 0; break;
		case O_ERRMAP: errmap = 1; break;
		case O_SHAPE:
			if (strcmp(optarg, "cylinder") && strcmp(optarg, "flat"))
				usage_die("--shape: cylinder or flat, not '%s'", optarg);
			cyl = !strcmp(optarg, "cylinder");
			break;
		default: args_common(c, &output);
		}
	}
	if (!output)
		usage_die("-o FILE is needed (the format follows its extension: png, exr, tif, ...)");
	if (!!envname + !!angular + !!map > 1)
		usage_die("give one of --env, --angular, --map");
	{
		struct env e;
		/* a name --env cannot take is refused here, before any work */
		if ((rc = env_setup(&e, envname, emsg, sizeof emsg)) < 0)
			die_status(rc, emsg);
	}
	const char *envname_metric = envname && !strcmp(envname, "point") ? "point" : "thesis";
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	/* every input is read one way: curves, then weights when it is an svBRDF */
	struct svbrdf sv = {0};
	struct afs_reader r2s;
	if (curves_read(&r, &sv.basis, emsg, sizeof emsg) < 0 || (got = svbrdf_read_weights(&r, &sv, emsg, sizeof emsg)) < 0)
		die("%s", emsg);
	f = sv.basis.f, rho = sv.basis.rho, n = sv.basis.n;
	{
		/* svBRDFs (curves then weights): side by side, one panel per input */
		if (got) {
			int ninp = argc - optind > 0 ? argc - optind : 1, pw, ph = S, k2, ypad = labels ? 14 : 0;
			float **errs = xcalloc((size_t)ninp, sizeof *errs), emax = 0;
			int *erows = xcalloc((size_t)ninp, sizeof *erows), *ecols = xcalloc((size_t)ninp, sizeof *ecols);
			if (map)
				usage_die("svBRDFs render under radially symmetric environments (--env, --angular)");
			pw = (int)lround((double)S * sv.cols / sv.rows * (cyl ? 2 / M_PI : 1));
			pad = 8;
			W = ninp * (pw + pad) + pad;
			/* --error-map: a second row, each print's error under it */
			H = (errmap ? 2 : 1) * (ph + pad + ypad) + pad;
			img = xcalloc((size_t)W * H * 3, sizeof *img);
			for (size_t q = 0; q < (size_t)W * H * 3; q++)
				img[q] = 0.02f;
			for (k2 = 0; k2 < ninp; k2++) {
				const char *meth;
				if (k2 > 0) {
					struct svbrdf s2 = {0};
					afs_open_input(&r2s, argv[optind + k2]);
					if (curves_read(&r2s, &s2.basis, emsg, sizeof emsg) < 0 ||
					    (got = svbrdf_read_weights(&r2s, &s2, emsg, sizeof emsg)) < 0)
						die("%s", emsg);
					if (!got)
						die("%s: frame 2: missing (expected weights)", r2s.name);
					sv = s2;
				}
				if ((rc = metric_setup(&m, envname_metric, 4, angular, &sv.basis.f.axis[1], "the svBRDF", emsg, sizeof emsg)) < 0)
					die_status(rc, emsg);
				render_svbrdf(&m, &sv, cyl, pow(2, exposure), img, W, pad + k2 * (pw + pad), pad, pw, ph);
				meth = afs_meta_get(&sv.wf, "method");
				if (labels)
					font_draw(img, W, H, 3, pad + k2 * (pw + pad), pad + ph + 4, 2,
						  meth ? meth : "target", white);
				metric_free(&m);
				if (errmap && meth) {
					if (!(errs[k2] = svbrdf_read_error(k2 ? &r2s : &r, &sv, emsg, sizeof emsg)))
						die("%s", emsg);
					erows[k2] = sv.rows, ecols[k2] = sv.cols;
					for (size_t q = 0; q < (size_t)sv.rows * sv.cols; q++)
						emax = fmaxf(emax, errs[k2][q]);
				}
			}
			for (k2 = 0; k2 < ninp; k2++) {
				char t[64];
				int y0 = 2 * pad + ph + ypad;
				if (!errs[k2])
					continue;
				heat_panel(img, W, pad + k2 * (pw + pad), y0, pw, ph, errs[k2], erows[k2], ecols[k2], emax);
				snprintf(t, sizeof t, "dE 0-%.0f", emax);
				if (labels)
					font_draw(img, W, H, 3, pad + k2 * (pw + pad), y0 + ph + 4, 2, t, white);
				free(errs[k2]);
			}
			free(errs), free(erows), free(ecols);
			if (image_write_tonemapped(output, img, W, H, tm, err, sizeof err) < 0)
				die("%s: %s", output, err);
			return EXIT_OK;
		}
		if (argc - optind > 1)
			usage_die("one input at most (several only for svBRDFs)");
	}

	if (map) {
		if (!(vec3_norm(view) > 0))
			usage_die("--view must not be zero");
		double *R = sphere_matrix_map(map, view, S, &f.axis[1], &npix, err, sizeof err);
		if (!R)
			die("%s", err);
		metric_init_matrix(&m, METRIC_THESIS, 4, npix, &f.axis[1], R);
	} else {
		/* the radially symmetric case renders theta_o rows, looked up per pixel */
		struct afs_frame af;
		struct angular_opts ao = {envname, angular, 256, "the curves"};
		double *A = angular_setup(&af, &ao, &f.axis[1], &rc, emsg, sizeof emsg);
		if (!A)
			die_status(rc, emsg);
		metric_init_angular(&m, METRIC_THESIS, 4, &af.axis[0], &af.axis[1], A);
		free(A);
	}

	if (!cols)
		cols = n < 8 ? n : 8;
	rows = (n + cols - 1) / cols;
	pad = S / 8;
	lab = labels ? 5 * (S >= 96 ? 2 : 1) + pad : 0;
	W = cols * (S + pad) + pad;
	H = rows * (S + pad + lab) + pad;
	img = xcalloc((size_t)W * H * 3, sizeof *img);
	for (size_t k = 0; k < (size_t)W * H * 3; k++)
		img[k] = 0.02f;
	I = xmalloc((size_t)m.ns * 3 * sizeof *I);
	npix = sphere_pixels(S, NULL);
	cr = xmalloc(2 * (size_t)npix * sizeof *cr);
	sphere_pixels(S, cr);
	camera_frame(view, frame);
	for (i = 0; i < n; i++) {
		int x0 = pad + (i % cols) * (S + pad), y0 = pad + (i / cols) * (S + pad + lab);
		metric_render(&m, rho + (size_t)i * m.nh * 3, I);
		for (s = 0; s < npix; s++) {
			double px[3];
			float *o = img + 3 * ((size_t)(y0 + cr[2 * s + 1]) * W + x0 + cr[2 * s]);
			if (map) {
				memcpy(px, I + 3 * s, sizeof px);
			} else {
				double nrm[3], to, x;
				int k;
				sphere_normal(S, cr[2 * s], cr[2 * s + 1], frame, nrm);
				to = acos(fmin(1, nrm[0] * view[0] + nrm[1] * view[1] + nrm[2] * view[2]));
				x = to / (M_PI / 2) * m.ns - 0.5;
				k = x < 0 ? 0 : (int)x;
				if (k >= m.ns - 1)
					k = m.ns - 2;
				x = fmin(1, fmax(0, x - k));
				for (int ch = 0; ch < 3; ch++)
					px[ch] = (1 - x) * I[3 * k + ch] + x * I[3 * (k + 1) + ch];
			}
			for (int ch = 0; ch < 3; ch++)
				o[ch] = (float)(px[ch] * pow(2, exposure));
		}
		if (labels) {
			int sc = S >= 96 ? 2 : 1, fit = (S + pad) / (4 * sc);
			char t[AFS_LABEL_MAX + 1];
			/* cut long names to the cell, so neighbours stay readable */
			snprintf(t, sizeof t, "%.*s", fit, f.axis[0].labels ? f.axis[0].labels[i] : "");
			font_draw(img, W, H, 3, x0 + (S - font_width(t, sc)) / 2, y0 + S + pad / 2, sc, t, white);
		}
		progress("rendering", i + 1, n);
	}
	progress_end();
	if (image_write_tonemapped(output, img, W, H, tm, err, sizeof err) < 0)
		die("%s: %s", output, err);
	return EXIT_OK;
}
