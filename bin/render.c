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

enum { O_ENV = 256, O_ANGULAR, O_MAP, O_VIEW, O_SIZE, O_COLUMNS, O_EXPOSURE, O_TONEMAP, O_NOLABELS, O_SHAPE, O_ERRMAP, O_NAMES };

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

struct rd_opts {
	const char *output, *envname, *angular, *map, *names;
	double view[3], exposure;
	int size_px, cols, labels, tonemap, errmap, cylinder;
};

static void rd_options(int argc, char **argv, struct rd_opts *o)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"env", required_argument, 0, O_ENV}, {"angular", required_argument, 0, O_ANGULAR},
		{"map", required_argument, 0, O_MAP}, {"view", required_argument, 0, O_VIEW},
		{"size", required_argument, 0, O_SIZE}, {"columns", required_argument, 0, O_COLUMNS},
		{"exposure", required_argument, 0, O_EXPOSURE}, {"tonemap", required_argument, 0, O_TONEMAP},
		{"no-labels", no_argument, 0, O_NOLABELS}, {"shape", required_argument, 0, O_SHAPE},
		{"error-map", no_argument, 0, O_ERRMAP}, {"labels", required_argument, 0, O_NAMES}, {0}};
	struct env e;
	int c, rc;
	*o = (struct rd_opts){.view = {1, 0, 0}, .size_px = 128, .labels = 1, .tonemap = TONEMAP_CLAMP, .cylinder = 1};
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_ENV: o->envname = optarg; break;
		case O_ANGULAR: o->angular = optarg; break;
		case O_MAP: o->map = optarg; break;
		case O_VIEW:
			if (parse_doubles(optarg, o->view, 3, "--view") != 3)
				usage_die("--view needs x,y,z");
			break;
		case O_SIZE: o->size_px = (int)parse_long(optarg, 8, 4096, "--size"); break;
		case O_COLUMNS: o->cols = (int)parse_long(optarg, 1, 1000, "--columns"); break;
		case O_EXPOSURE: o->exposure = parse_double(optarg, "--exposure"); break;
		case O_TONEMAP:
			if ((o->tonemap = tonemap_parse(optarg)) < 0)
				usage_die("--tonemap: '%s' is not clamp, reinhard or filmic", optarg);
			break;
		case O_NOLABELS: o->labels = 0; break;
		case O_ERRMAP: o->errmap = 1; break;
		case O_NAMES: o->names = optarg; break;
		case O_SHAPE:
			if (strcmp(optarg, "cylinder") && strcmp(optarg, "flat"))
				usage_die("--shape: cylinder or flat, not '%s'", optarg);
			o->cylinder = !strcmp(optarg, "cylinder");
			break;
		default: args_common(c, &o->output);
		}
	}
	if (!o->output)
		usage_die("-o FILE is needed (the format follows its extension: png, exr, tif, ...)");
	if (!!o->envname + !!o->angular + !!o->map > 1)
		usage_die("give one of --env, --angular, --map");
	/* a name --env cannot take is refused here, before any work */
	if ((rc = env_setup(&e, o->envname, emsg, sizeof emsg)) < 0)
		die_status(rc, emsg);
}

/* A picture on a dark ground. */
static float *ground(int W, int H)
{
	float *img = xcalloc((size_t)W * H * 3, sizeof *img);
	for (size_t q = 0; q < (size_t)W * H * 3; q++)
		img[q] = 0.02f;
	return img;
}

/* Input k2 (0: the one already read) as an svBRDF. */
static void next_svbrdf(char **paths, int k2, struct afs_reader *r2s, struct svbrdf *sv)
{
	struct svbrdf s2 = {0};
	int got;
	afs_open_input(r2s, paths[k2]);
	if (curves_read(r2s, &s2.basis, emsg, sizeof emsg) < 0 || (got = svbrdf_read_weights(r2s, &s2, emsg, sizeof emsg)) < 0)
		die("%s", emsg);
	if (!got)
		die("%s: frame 2: missing (expected weights)", r2s->name);
	*sv = s2;
}

/* Panel k's label: the k-th of --labels (comma separated), else the method. */
static const char *panel_label(const char *names, int k, const char *meth)
{
	static char t[64];
	const char *p = names;
	size_t n;
	for (int i = 0; p && i < k; i++)
		p = strchr(p, ',') ? strchr(p, ',') + 1 : NULL;
	if (!p)
		return meth ? meth : "target";
	n = strcspn(p, ",");
	snprintf(t, sizeof t, "%.*s", (int)(n < sizeof t ? n : sizeof t - 1), p);
	return t;
}

/* svBRDFs (curves then weights) side by side, one panel per input, labelled with
 * their method; with --error-map a second row, each print's error under it. */
static void render_prints(const struct rd_opts *o, struct afs_reader *r, struct svbrdf *sv, char **paths, int ninp)
{
	const char *envname_metric = o->envname && !strcmp(o->envname, "point") ? "point" : "thesis";
	int pw, ph = o->size_px, k2, ypad = o->labels ? 14 : 0, pad = 8, W, H, rc;
	float **errs = xcalloc((size_t)ninp, sizeof *errs), emax = 0, *img, white[3] = {0.9f, 0.9f, 0.9f};
	int *erows = xcalloc((size_t)ninp, sizeof *erows), *ecols = xcalloc((size_t)ninp, sizeof *ecols);
	struct afs_reader r2s;
	struct metric m = {0};
	char err[256];
	if (o->map)
		usage_die("svBRDFs render under radially symmetric environments (--env, --angular)");
	pw = (int)lround((double)o->size_px * sv->cols / sv->rows * (o->cylinder ? 2 / M_PI : 1));
	W = ninp * (pw + pad) + pad;
	H = (o->errmap ? 2 : 1) * (ph + pad + ypad) + pad;
	img = ground(W, H);
	for (k2 = 0; k2 < ninp; k2++) {
		const char *meth;
		if (k2 > 0)
			next_svbrdf(paths, k2, &r2s, sv);
		if ((rc = metric_setup(&m, envname_metric, 4, o->angular, &sv->basis.f.axis[1], "the svBRDF", emsg,
		                       sizeof emsg)) < 0)
			die_status(rc, emsg);
		render_svbrdf(&m, sv, o->cylinder, pow(2, o->exposure), img, W, pad + k2 * (pw + pad), pad, pw, ph);
		meth = afs_meta_get(&sv->wf, "method");
		if (o->labels)
			font_draw(img, W, H, 3, pad + k2 * (pw + pad), pad + ph + 4, 2, panel_label(o->names, k2, meth), white);
		metric_free(&m);
		if (o->errmap && meth) {
			if (!(errs[k2] = svbrdf_read_error(k2 ? &r2s : r, sv, emsg, sizeof emsg)))
				die("%s", emsg);
			erows[k2] = sv->rows, ecols[k2] = sv->cols;
			for (size_t q = 0; q < (size_t)sv->rows * sv->cols; q++)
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
		if (o->labels)
			font_draw(img, W, H, 3, pad + k2 * (pw + pad), y0 + ph + 4, 2, t, white);
		free(errs[k2]);
	}
	free(errs), free(erows), free(ecols);
	if (image_write_tonemapped(o->output, img, W, H, o->tonemap, err, sizeof err) < 0)
		die("%s: %s", o->output, err);
}

/* The metric the spheres render by: a lat-long map's per-pixel matrix, or the
 * radially symmetric rows looked up per pixel. */
static void sphere_metric(const struct rd_opts *o, const struct afs_axis *theta_h, struct metric *m)
{
	char err[256];
	int npix, rc;
	if (o->map) {
		if (!(vec3_norm(o->view) > 0))
			usage_die("--view must not be zero");
		double view[3] = {o->view[0], o->view[1], o->view[2]};
		double *R = sphere_matrix_map(o->map, view, o->size_px, theta_h, &npix, err, sizeof err);
		if (!R)
			die("%s", err);
		metric_init_matrix(m, METRIC_THESIS, 4, npix, theta_h, R);
	} else {
		struct afs_frame af;
		struct angular_opts ao = {o->envname, o->angular, 256, "the curves"};
		double *A = angular_setup(&af, &ao, theta_h, &rc, emsg, sizeof emsg);
		if (!A)
			die_status(rc, emsg);
		metric_init_angular(m, METRIC_THESIS, 4, &af.axis[0], &af.axis[1], A);
		free(A);
	}
}

/* One sphere's pixels at (x0, y0). */
static void draw_sphere(const struct rd_opts *o, const struct metric *m, const double *I, const int *cr, int npix,
                        const double *frame, float *img, int W, int x0, int y0)
{
	int S = o->size_px;
	for (int s = 0; s < npix; s++) {
		double px[3];
		float *q = img + 3 * ((size_t)(y0 + cr[2 * s + 1]) * W + x0 + cr[2 * s]);
		if (o->map) {
			memcpy(px, I + 3 * s, sizeof px);
		} else {
			double nrm[3], to, x;
			int k;
			sphere_normal(S, cr[2 * s], cr[2 * s + 1], frame, nrm);
			to = acos(fmin(1, nrm[0] * o->view[0] + nrm[1] * o->view[1] + nrm[2] * o->view[2]));
			x = to / (M_PI / 2) * m->ns - 0.5;
			k = x < 0 ? 0 : (int)x;
			if (k >= m->ns - 1)
				k = m->ns - 2;
			x = fmin(1, fmax(0, x - k));
			for (int ch = 0; ch < 3; ch++)
				px[ch] = (1 - x) * I[3 * k + ch] + x * I[3 * (k + 1) + ch];
		}
		for (int ch = 0; ch < 3; ch++)
			q[ch] = (float)(px[ch] * pow(2, o->exposure));
	}
}

/* Each material of the curves as a sphere, in a grid, labelled with its name. */
static void render_spheres(const struct rd_opts *o, const struct curves *c)
{
	int S = o->size_px, n = c->n, cols = o->cols ? o->cols : n < 8 ? n : 8, rows = (n + cols - 1) / cols;
	int pad = S / 8, lab = o->labels ? 5 * (S >= 96 ? 2 : 1) + pad : 0, W = cols * (S + pad) + pad;
	int H = rows * (S + pad + lab) + pad, npix, *cr;
	float *img = ground(W, H), white[3] = {0.9f, 0.9f, 0.9f};
	double *I, frame[9];
	struct metric m = {0};
	char err[256];
	sphere_metric(o, &c->f.axis[1], &m);
	I = xmalloc((size_t)m.ns * 3 * sizeof *I);
	npix = sphere_pixels(S, NULL);
	cr = xmalloc(2 * (size_t)npix * sizeof *cr);
	sphere_pixels(S, cr);
	camera_frame(o->view, frame);
	for (int i = 0; i < n; i++) {
		int x0 = pad + (i % cols) * (S + pad), y0 = pad + (i / cols) * (S + pad + lab);
		metric_render(&m, c->rho + (size_t)i * m.nh * 3, I);
		draw_sphere(o, &m, I, cr, npix, frame, img, W, x0, y0);
		if (o->labels) {
			int sc = S >= 96 ? 2 : 1, fit = (S + pad) / (4 * sc);
			char t[AFS_LABEL_MAX + 1];
			/* cut long names to the cell, so neighbours stay readable */
			snprintf(t, sizeof t, "%.*s", fit, c->f.axis[0].labels ? c->f.axis[0].labels[i] : "");
			font_draw(img, W, H, 3, x0 + (S - font_width(t, sc)) / 2, y0 + S + pad / 2, sc, t, white);
		}
		progress("rendering", i + 1, n);
	}
	progress_end();
	if (image_write_tonemapped(o->output, img, W, H, o->tonemap, err, sizeof err) < 0)
		die("%s: %s", o->output, err);
}

int main(int argc, char **argv)
{
	struct rd_opts o;
	struct afs_reader r;
	struct svbrdf sv = {0};
	int got;

	args_init(argc, argv);
	rd_options(argc, argv, &o);
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	/* every input is read one way: curves, then weights when it is an svBRDF */
	if (curves_read(&r, &sv.basis, emsg, sizeof emsg) < 0 || (got = svbrdf_read_weights(&r, &sv, emsg, sizeof emsg)) < 0)
		die("%s", emsg);
	if (got) {
		render_prints(&o, &r, &sv, argv + optind, argc - optind > 0 ? argc - optind : 1);
		return EXIT_OK;
	}
	if (argc - optind > 1)
		usage_die("one input at most (several only for svBRDFs)");
	render_spheres(&o, &sv.basis);
	return EXIT_OK;
}
