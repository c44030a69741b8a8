/* field-plan: from a wanted appearance (a bump or normal map with optional lobe
 * spread and tangent maps, or a label image and a target table) to magnetic-flake
 * print passes: field schedules, UV masks, and the magnets' current polynomials
 * (formats/field-plan.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "image_io.h"
#include "dither.h"
#include "kmeans.h"
#include "lobe_model.h"
#include "target_table.h"
#include "magnet.h"
#include "ofile.h"
#include "field_schedule.h"
#include "picture.h"
#include "util.h"

enum { O_CAL = 256, O_WCAL, O_HEIGHT, O_NORMALS, O_BUMP, O_LEVELS, O_INT, O_ALIGN, O_CURE, O_FINAL,
       O_FREQ, O_MASKS, O_HEADER, O_REPORT, O_IMAX, O_PREDICT, O_SPREAD, O_TANGENT, O_LABELS, O_TARGETS,
       O_DITHER, O_MAXTILT };

struct img {
	int w, h;
	double *f;   /* w x h x TARGET_FEATURES */
};

static float *read_image(const char *path, int *w, int *h, int *ch)
{
	float *px;
	char err[256];
	if (image_read(path, w, h, ch, &px, err, sizeof err) < 0)
		die("%s: %s", path, err);
	return px;
}

static float *read_same_size(const char *path, const struct img *im, int *ch)
{
	int w, h;
	float *px = read_image(path, &w, &h, ch);
	if (w != im->w || h != im->h)
		die("%s: %d x %d, the normals are %d x %d", path, w, h, im->w, im->h);
	return px;
}

/* Per-pixel targets from a bump map (central differences of channel 0, bump = its
 * range in pixels) or a normal map (RGB = (n + 1) / 2), a spread map (0 the
 * narrowest lobe, 1 the widest the model reaches at the pixel's tilt) and a tangent
 * map (RG = (t + 1) / 2; shorter than 0.25: no anisotropy). */
static void targets_from_images(const char *height, const char *normals, const char *spread, const char *tangent,
                                double bump, double max_tilt, double imax, struct img *im)
{
	const char *src = height ? height : normals;
	int ch, sch = 0, tch = 0, x, y;
	float *px = read_image(src, &im->w, &im->h, &ch), *sp = NULL, *tg = NULL;
	if (normals && ch < 3)
		die("%s: a normal map needs three channels", normals);
	if (spread)
		sp = read_same_size(spread, im, &sch);
	if (tangent && (tg = read_same_size(tangent, im, &tch)) && tch < 2)
		die("%s: a tangent map needs two channels", tangent);
	im->f = xmalloc((size_t)TARGET_FEATURES * im->w * im->h * sizeof *im->f);
	for (y = 0; y < im->h; y++)
		for (x = 0; x < im->w; x++) {
			size_t i = (size_t)y * im->w + x;
			struct flake_target t;
			double *n = t.n, l, lo, hi;
			if (height) {
				int xl = x > 0 ? x - 1 : x, xr = x + 1 < im->w ? x + 1 : x, yu = y > 0 ? y - 1 : y, yd = y + 1 < im->h ? y + 1 : y;
				double dx = (px[((size_t)y * im->w + xr) * ch] - px[((size_t)y * im->w + xl) * ch]) / (xr - xl ? xr - xl : 1);
				double dy = (px[((size_t)yd * im->w + x) * ch] - px[((size_t)yu * im->w + x) * ch]) / (yd - yu ? yd - yu : 1);
				n[0] = -bump * dx, n[1] = bump * dy, n[2] = 1;
			} else {
				const float *q = px + i * ch;
				n[0] = 2 * q[0] - 1, n[1] = 2 * q[1] - 1, n[2] = 2 * q[2] - 1;
				if (!(n[2] > 0))
					die("%s: pixel (%d, %d): the normal points below the surface", normals, x, y);
			}
			l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
			n[0] /= l, n[1] /= l, n[2] /= l;
			if (target_tilt_deg(n) > max_tilt)
				die("%s: pixel (%d, %d): tilt %.1f degrees is beyond --max-tilt %g%s", src, x, y,
				    target_tilt_deg(n), max_tilt, height ? " (lower --bump)" : "");
			t.width = 0, t.aniso = 0, t.phi = 0;
			if (sp) {
				double v = fmin(fmax(sp[i * sch], 0), 1);
				target_width_range(target_tilt_deg(n), imax, &lo, &hi);
				t.width = lo + v * (hi - lo);
			}
			if (tg) {
				double a = 2 * tg[i * tch] - 1, b = 2 * tg[i * tch + 1] - 1;
				t.aniso = hypot(a, b) >= 0.25;
				t.phi = atan2(b, a);
			}
			target_feature(&t, imax, im->f + i * TARGET_FEATURES);
		}
	free(px), free(sp), free(tg);
}

/* A label image (grey levels k / 255 name the table's labels) and its table: one
 * target per label used, in the table's order. Returns their number. */
static int targets_from_labels(const char *labels, const char *table, double max_tilt, double imax,
                               struct img *im, int **label, struct flake_target *tg)
{
	static struct target_table tab;
	int ch, x, y, row[256], nt = 0, k;
	float *px = read_image(labels, &im->w, &im->h, &ch);
	size_t n = (size_t)im->w * im->h;
	target_table_read(table, max_tilt, imax, &tab);
	for (k = 0; k < 256; k++)
		row[k] = -1;
	for (k = 0; k < tab.n; k++)
		row[tab.label[k]] = k;
	*label = xmalloc(n * sizeof **label);
	for (y = 0; y < im->h; y++)
		for (x = 0; x < im->w; x++) {
			double v = px[((size_t)y * im->w + x) * ch] * 255;
			long lab = lround(v);
			if (fabs(v - lab) > 0.02 || lab < 0 || lab > 255)
				die("%s: pixel (%d, %d): %g is not a label (grey levels k / 255)", labels, x, y, v / 255);
			if (row[lab] < 0)
				die("%s: pixel (%d, %d): label %ld is not in %s", labels, x, y, lab, table);
			(*label)[(size_t)y * im->w + x] = row[lab];
		}
	/* number the used labels in table order */
	{
		int used[256] = {0}, idx[256];
		for (size_t i = 0; i < n; i++)
			used[(*label)[i]] = 1;
		for (k = 0; k < tab.n; k++)
			if (used[k])
				idx[k] = nt, tg[nt++] = tab.t[k];
		for (size_t i = 0; i < n; i++)
			(*label)[i] = idx[(*label)[i]];
	}
	free(px);
	return nt;
}

/* The planned print under point lights (elevations 30, 50, 70 degrees down the rows,
 * azimuths 0, 90, 180, 270 across), seen from above: a picture of the model of
 * lib/magnetic/lobe_model.h, fitted to reported figures, not a measurement. */
static void predict(const char *path, const struct img *im, const int *label, const double *plan)
{
	static const double elev[3] = {30, 50, 70}, azim[4] = {0, 90, 180, 270};
	int W = im->w, H = im->h, pad = 4, GW = 4 * (W + pad) + pad, GH = 3 * (H + pad) + pad, i, j, x, y;
	float *px = xcalloc((size_t)GW * GH * 3, sizeof *px);
	char err[256];
	for (i = 0; i < 3; i++)
		for (j = 0; j < 4; j++) {
			double e = elev[i] * M_PI / 180, a = azim[j] * M_PI / 180;
			double l[3] = {cos(e) * cos(a), cos(e) * sin(a), sin(e)}, h[3] = {l[0], l[1], l[2] + 1}, len;
			len = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
			h[0] /= len, h[1] /= len, h[2] /= len;
			for (y = 0; y < H; y++)
				for (x = 0; x < W; x++) {
					struct pass ps;
					struct lobe lb;
					char why[64];
					float *o = px + 3 * ((size_t)(pad + i * (H + pad) + y) * GW + pad + j * (W + pad) + x);
					pass_from_row(plan + (size_t)(label[(size_t)y * W + x] + 1) * PLAN_CHANNELS, &ps, why, sizeof why);
					lobe_from_pass(&ps, &lb);
					o[0] = o[1] = o[2] = (float)(0.03 + 0.9 * lobe_eval(&lb, h));
				}
		}
	if (image_write_atomic(path, GW, GH, 3, px, 8, err, sizeof err) < 0)
		die("%s: %s", path, err);
	free(px);
}

static void target_feature_at(const void *ctx, size_t i, double *f)
{
	memcpy(f, ((const struct img *)ctx)->f + TARGET_FEATURES * i, TARGET_FEATURES * sizeof *f);
}

static void write_header(const char *path, const struct field_fit *fit)
{
	FILE *fp = ofile_open(path);
	int m, i;
	fprintf(fp, "/* generated by field-plan: currents (A) of the five magnets as 4th-degree\n"
		    " * polynomials in the stereographic (u, v) of the wanted field direction,\n"
		    " * monomials u^i v^j in the order i = 0..4, j = 0..4-i. Negate for z < 0. */\n");
	fprintf(fp, "#define FIELD_SCALE_MT %.9g\n#define FIELD_IMAX_A %.9g\n", fit->scale, fit->imax);
	fprintf(fp, "static const float field_coef[5][15] = {\n");
	for (m = 0; m < NMAG; m++) {
		fprintf(fp, "\t{");
		for (i = 0; i < NPOLY; i++)
			fprintf(fp, "%s%.9gf", i ? ", " : "", fit->coef[m][i] * fit->scale);
		fprintf(fp, "},\n");
	}
	fprintf(fp, "};\n");
	ofile_close(fp);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"calibration", required_argument, 0, O_CAL}, {"write-calibration", required_argument, 0, O_WCAL},
		{"height", required_argument, 0, O_HEIGHT}, {"normals", required_argument, 0, O_NORMALS},
		{"bump", required_argument, 0, O_BUMP}, {"levels", required_argument, 0, O_LEVELS},
		{"intensity", required_argument, 0, O_INT}, {"align", required_argument, 0, O_ALIGN},
		{"cure", required_argument, 0, O_CURE}, {"final-cure", required_argument, 0, O_FINAL},
		{"freq", required_argument, 0, O_FREQ}, {"masks", required_argument, 0, O_MASKS},
		{"header", required_argument, 0, O_HEADER}, {"report", no_argument, 0, O_REPORT},
		{"imax", required_argument, 0, O_IMAX}, {"predict", required_argument, 0, O_PREDICT},
		{"spread", required_argument, 0, O_SPREAD}, {"tangent", required_argument, 0, O_TANGENT},
		{"labels", required_argument, 0, O_LABELS}, {"targets", required_argument, 0, O_TARGETS},
		{"dither", no_argument, 0, O_DITHER}, {"max-tilt", required_argument, 0, O_MAXTILT}, {0}};
	const char *output = NULL, *calpath = NULL, *wcal = NULL, *height = NULL, *normals = NULL, *masks = NULL, *header = NULL;
	const char *predicted = NULL, *spread = NULL, *tangent = NULL, *labels = NULL, *targets = NULL;
	double bump = 4, intensity = 1, align = 45, cure = 20, final = 30, freq = 2, imax = 0.7, max_tilt = 60, *plan, *coef;
	int c, levels = 8, report = 0, k, np, dither = 0, nt;
	struct calibration cal;
	struct field_fit fit;
	struct img im = {0};
	struct afs_frame f;
	struct afs_writer w;
	static struct flake_target tg[256];
	int *label;
	char err[256];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_CAL: calpath = optarg; break;
		case O_WCAL: wcal = optarg; break;
		case O_HEIGHT: height = optarg; break;
		case O_NORMALS: normals = optarg; break;
		case O_BUMP: bump = parse_double(optarg, "--bump"); break;
		case O_LEVELS: levels = (int)parse_long(optarg, 1, 64, "--levels"); break;
		case O_INT: intensity = parse_double(optarg, "--intensity"); break;
		case O_ALIGN: align = parse_double(optarg, "--align"); break;
		case O_CURE: cure = parse_double(optarg, "--cure"); break;
		case O_FINAL: final = parse_double(optarg, "--final-cure"); break;
		case O_FREQ: freq = parse_double(optarg, "--freq"); break;
		case O_MASKS: masks = optarg; break;
		case O_HEADER: header = optarg; break;
		case O_REPORT: report = 1; break;
		case O_IMAX: imax = parse_double(optarg, "--imax"); break;
		case O_PREDICT: predicted = optarg; break;
		case O_SPREAD: spread = optarg; break;
		case O_TANGENT: tangent = optarg; break;
		case O_LABELS: labels = optarg; break;
		case O_TARGETS: targets = optarg; break;
		case O_DITHER: dither = 1; break;
		case O_MAXTILT: max_tilt = parse_double(optarg, "--max-tilt"); break;
		default: args_common(c, &output);
		}
	}
	if (!(intensity > 0 && intensity <= 1))
		usage_die("--intensity %g is outside (0, 1] (a fraction of the full field)", intensity);
	if (!(freq > 0 && freq <= 50) || align < 0 || cure < 0 || final < 0 || !(imax > 0))
		usage_die("frequency in (0, 50] Hz, times >= 0 and --imax > 0 are needed");
	if (!(max_tilt > 0 && max_tilt < 90))
		usage_die("--max-tilt %g is outside (0, 90) degrees", max_tilt);
	if (!labels != !targets)
		usage_die("--labels IMG and --targets TSV go together");
	if (labels && (spread || tangent || dither))
		usage_die("--spread, --tangent and --dither go with --height or --normals (a target table holds its own)");
	if (calpath)
		calibration_read(calpath, &cal);
	else
		calibration_simulate(&cal);
	if (wcal) {
		FILE *fp = ofile_open(wcal);
		calibration_write(fp, &cal);
		ofile_close(fp);
		if (!height && !normals && !report && !header)
			return EXIT_OK;
	}
	if (field_fit(&cal, imax, &fit) < 0)
		die("%s: the magnets' response is singular: no currents make every field", calpath ? calpath : "simulated calibration");
	if (report) {
		double m1, M1, m2, M2;
		field_angle_error(&cal, &fit, 0, &m1, &M1);
		field_angle_error(&cal, &fit, 1, &m2, &M2);
		printf("positions\t%d\nfull_field_mT\t%.3f\nangle_error_mean_deg\t%.2f\nangle_error_max_deg\t%.2f\n"
		       "naive_angle_error_mean_deg\t%.2f\nnaive_angle_error_max_deg\t%.2f\n", cal.np, fit.scale, m1, M1, m2, M2);
		fshut(stdout, "<stdout>");
	}
	if (header)
		write_header(header, &fit);
	if (!!height + !!normals + !!labels != 1) {
		if ((report || header) && !height && !normals && !labels)
			return EXIT_OK;
		usage_die("give one target: --height IMG (a bump map), --normals IMG, or --labels IMG with --targets TSV");
	}
	if (labels) {
		nt = targets_from_labels(labels, targets, max_tilt, intensity, &im, &label, tg);
	} else {
		size_t n;
		double *centre;
		targets_from_images(height, normals, spread, tangent, bump, max_tilt, intensity, &im);
		n = (size_t)im.w * im.h;
		nt = levels < (int)n ? levels : (int)n;
		label = xmalloc(n * sizeof *label);
		centre = xmalloc((size_t)nt * TARGET_FEATURES * sizeof *centre);
		kmeans(target_feature_at, &im, n, TARGET_FEATURES, nt, 1, 50, 50000, label, centre);
		if (dither)
			dither_nearest(im.w, im.h, TARGET_FEATURES, im.f, centre, nt, label);
		for (k = 0; k < nt; k++)
			target_from_feature(centre + (size_t)k * TARGET_FEATURES, intensity, tg + k);
		free(centre);
	}
	/* an output that cannot be made fails before any mask is written */
	afs_open_output(&w, output);
	{
		size_t n = (size_t)im.w * im.h;
		struct pass p;
		np = nt + 2;
		plan = xmalloc((size_t)np * PLAN_CHANNELS * sizeof *plan);
		memset(&p, 0, sizeof p);
		/* first the circular reset (cleans the deposition), no curing */
		p.kind = SCHED_RESET, p.intensity = 1, p.freq = freq, p.align_s = align, p.cure_s = 0;
		p.n[2] = 1;
		pass_to_row(&p, plan);
		for (k = 0; k < nt; k++) {
			pass_for_target(tg + k, intensity, &p);
			p.freq = freq, p.align_s = align, p.cure_s = cure;
			pass_to_row(&p, plan + (size_t)(k + 1) * PLAN_CHANNELS);
			if (masks) {
				float *mk = xmalloc(3 * n * sizeof *mk);
				char path[4096];
				for (size_t q = 0; q < n; q++)
					mk[3 * q] = mk[3 * q + 1] = mk[3 * q + 2] = label[q] == k;
				snprintf(path, sizeof path, "%s-%02d.png", masks, k + 1);
				if (image_write_atomic(path, im.w, im.h, 3, mk, 8, err, sizeof err) < 0)
					die("%s: %s", path, err);
				free(mk);
			}
		}
		memset(&p, 0, sizeof p);
		p.kind = SCHED_CURE, p.cure_s = final, p.freq = freq;
		pass_to_row(&p, plan + (size_t)(nt + 1) * PLAN_CHANNELS);
		if (predicted)
			predict(predicted, &im, label, plan);
	}
	afs_frame_init(&f, "field-plan", AFS_F64);
	afs_add_axis(&f, "pass", np);
	afs_axis_labels(afs_add_axis(&f, "channel", PLAN_CHANNELS), (char **)plan_channels);
	afs_meta_setf(&f, "full_field_mt", "%.9g", fit.scale);
	afs_meta_setf(&f, "imax_a", "%.9g", imax);
	if (masks)
		afs_meta_set(&f, "masks", masks);
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(&w, &f);
	eafs_write_f64(&w, plan, (size_t)np * PLAN_CHANNELS);
	afs_frame_free(&f);
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", NMAG);
	afs_add_axis(&f, "col", NPOLY);
	afs_meta_set(&f, "role", "current-polynomials");
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(&w, &f);
	coef = xmalloc(NMAG * NPOLY * sizeof *coef);
	for (k = 0; k < NMAG * NPOLY; k++)
		coef[k] = fit.coef[k / NPOLY][k % NPOLY] * fit.scale;
	eafs_write_f64(&w, coef, NMAG * NPOLY);
	afs_close_output(&w);
	return EXIT_OK;
}
