/* field-plan: magnetic-flake print passes from target maps or labels: schedules, UV
 * masks, currents.
 *
 * From a wanted appearance (a bump or normal map with optional lobe spread and
 * tangent maps, or a label image and a target table) to magnetic-flake print passes:
 * field schedules, UV masks, and the magnets' current matrix (formats/field-plan.md). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "image_io.h"
#include "lobe_model.h"
#include "plan_picture.h"
#include "target_cells.h"
#include "target_table.h"
#include "magnet.h"
#include "ofile.h"
#include "field_schedule.h"
#include "picture.h"
#include "util.h"

enum { O_CAL = 256, O_WCAL, O_HEIGHT, O_NORMALS, O_BUMP, O_LEVELS, O_INT, O_ALIGN, O_CURE, O_FINAL,
       O_FREQ, O_MASKS, O_HEADER, O_REPORT, O_IMAX, O_PREDICT, O_SPREAD, O_TANGENT, O_LABELS, O_TARGETS,
       O_DITHER, O_MAXTILT, O_PITCH, O_RES, O_BUMPUM, O_LOBES };
/* the tilt the lobe model's widths were fitted up to */
#define FITTED_TILT_DEG 30

/* Warnings about the plan, said once it is written: an error after them would
 * leave two lines for one failure. */
static char notes[4][512];
static int nnotes;

static void note(const char *fmt, ...)
{
	va_list ap;
	if (nnotes == 4)
		return;
	va_start(ap, fmt);
	vsnprintf(notes[nnotes++], sizeof notes[0], fmt, ap);
	va_end(ap);
}

struct fp_opts {
	const char *lobes, *output, *calpath, *wcal, *height, *normals, *masks, *header, *predicted, *report, *spread,
	           *tangent, *labels, *targets;
	double pitch_um, resolution_um, bump_um, bump, intensity, align_s, cure_s, final_s, freq_hz, imax_a, max_tilt_deg;
	int levels, dither, cell;
};

static void fp_options(int argc, char **argv, struct fp_opts *o)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"calibration", required_argument, 0, O_CAL}, {"write-calibration", required_argument, 0, O_WCAL},
		{"lobes", required_argument, 0, O_LOBES},
		{"height", required_argument, 0, O_HEIGHT}, {"normals", required_argument, 0, O_NORMALS},
		{"bump", required_argument, 0, O_BUMP}, {"levels", required_argument, 0, O_LEVELS},
		{"intensity", required_argument, 0, O_INT}, {"align", required_argument, 0, O_ALIGN},
		{"cure", required_argument, 0, O_CURE}, {"final-cure", required_argument, 0, O_FINAL},
		{"freq", required_argument, 0, O_FREQ}, {"masks", required_argument, 0, O_MASKS},
		{"header", required_argument, 0, O_HEADER}, {"report", required_argument, 0, O_REPORT},
		{"imax", required_argument, 0, O_IMAX}, {"predict", required_argument, 0, O_PREDICT},
		{"spread", required_argument, 0, O_SPREAD}, {"tangent", required_argument, 0, O_TANGENT},
		{"labels", required_argument, 0, O_LABELS}, {"targets", required_argument, 0, O_TARGETS},
		{"dither", no_argument, 0, O_DITHER}, {"max-tilt", required_argument, 0, O_MAXTILT},
		{"pitch", required_argument, 0, O_PITCH}, {"resolution", required_argument, 0, O_RES},
		{"bump-um", required_argument, 0, O_BUMPUM}, {0}};
	int c;
	*o = (struct fp_opts){.pitch_um = 250, .resolution_um = 250, .bump_um = -1, .bump = -1, .intensity = 1,
	                      .align_s = 45, .cure_s = 20, .final_s = 30, .freq_hz = 2, .imax_a = THESIS_IMAX_A,
	                      .max_tilt_deg = 60, .levels = 8};
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_CAL: o->calpath = optarg; break;
		case O_LOBES: o->lobes = optarg; break;
		case O_WCAL: o->wcal = optarg; break;
		case O_HEIGHT: o->height = optarg; break;
		case O_NORMALS: o->normals = optarg; break;
		case O_BUMP: o->bump = parse_double(optarg, "--bump"); if (!(o->bump >= 0)) usage_die("--bump must be >= 0"); break;
		case O_LEVELS: o->levels = (int)parse_long(optarg, 1, 64, "--levels"); break;
		case O_INT: o->intensity = parse_double(optarg, "--intensity"); break;
		case O_ALIGN: o->align_s = parse_double(optarg, "--align"); break;
		case O_CURE: o->cure_s = parse_double(optarg, "--cure"); break;
		case O_FINAL: o->final_s = parse_double(optarg, "--final-cure"); break;
		case O_FREQ: o->freq_hz = parse_double(optarg, "--freq"); break;
		case O_MASKS: o->masks = optarg; break;
		case O_HEADER: o->header = optarg; break;
		case O_REPORT: o->report = optarg; break;
		case O_IMAX: o->imax_a = parse_double(optarg, "--imax"); break;
		case O_PREDICT: o->predicted = optarg; break;
		case O_SPREAD: o->spread = optarg; break;
		case O_TANGENT: o->tangent = optarg; break;
		case O_LABELS: o->labels = optarg; break;
		case O_TARGETS: o->targets = optarg; break;
		case O_DITHER: o->dither = 1; break;
		case O_MAXTILT: o->max_tilt_deg = parse_double(optarg, "--max-tilt"); break;
		case O_PITCH: o->pitch_um = parse_double(optarg, "--pitch"); break;
		case O_RES: o->resolution_um = parse_double(optarg, "--resolution"); break;
		case O_BUMPUM: o->bump_um = parse_double(optarg, "--bump-um"); break;
		default: args_common(c, &o->output);
		}
	}
	if (!(o->intensity > 0 && o->intensity <= 1))
		usage_die("--intensity %g is outside (0, 1] (a fraction of the full field)", o->intensity);
	if (!(o->freq_hz > 0 && o->freq_hz <= 50) || o->align_s < 0 || o->cure_s < 0 || o->final_s < 0 || !(o->imax_a > 0))
		usage_die("frequency in (0, 50] Hz, times >= 0 and --imax > 0 are needed");
	if (!(o->max_tilt_deg > 0 && o->max_tilt_deg < 90))
		usage_die("--max-tilt %g is outside (0, 90) degrees", o->max_tilt_deg);
	if (o->masks) {
		int len;
		unsigned code;
		if (text_control_at(o->masks, &len, &code) >= 0)
			usage_die("--masks holds the control character 0x%02x: give a plain path prefix", code);
		if (!*o->masks)
			usage_die("--masks is empty: give a path prefix");
	}
	if (!(o->pitch_um > 0 && o->pitch_um <= 1e4) || !(o->resolution_um > 0 && o->resolution_um <= 1e5))
		usage_die("--pitch in (0, 10000] um and --resolution in (0, 100000] um");
	if (o->bump >= 0 && o->bump_um >= 0)
		usage_die("--bump (pixels) or --bump-um (micrometres), not both");
	o->bump = o->bump_um >= 0 ? o->bump_um / o->pitch_um : o->bump >= 0 ? o->bump : 4;
	o->cell = (int)fmax(1, lround(o->resolution_um / o->pitch_um));
	if (!o->labels != !o->targets)
		usage_die("--labels IMG and --targets TSV go together");
	if (o->labels && (o->spread || o->tangent || o->dither))
		usage_die("--spread, --tangent and --dither go with --height or --normals (a target table holds its own)");
}

/* The lobe constants and the magnets' calibration (read, or the thesis's
 * simulated), fitted into fit; the calibration, report and header written when
 * asked. Returns 1 when that was all the run was asked for. */
static int fp_calibration(const struct fp_opts *o, struct calibration *cal, struct field_fit *fit)
{
	char err[1024];
	if (o->lobes) {
		struct lobe_constants lk;
		if (lobe_constants_read(o->lobes, &lk, err, sizeof err) < 0)
			die("%s", err);
		lobe_use(&lk);
	}
	if (o->calpath) {
		if (calibration_read(o->calpath, cal, err, sizeof err) < 0)
			die("%s", err);
	} else
		calibration_simulate(cal);
	if (o->wcal) {
		FILE *fp = ofile_open(o->wcal);
		calibration_write(fp, cal);
		ofile_close(fp);
		if (!o->height && !o->normals && !o->report && !o->header)
			return 1;
	}
	if (field_fit(cal, o->imax_a, fit) < 0)
		die("%s: the magnets' response is singular: no currents make every field",
		    o->calpath ? o->calpath : "simulated calibration");
	if (o->report) {
		FILE *fp = ofile_open(o->report);
		field_report_write(fp, cal, !o->calpath, o->imax_a, o->max_tilt_deg, fit);
		ofile_close(fp);
	}
	if (o->header) {
		FILE *fp = ofile_open(o->header);
		field_fit_write_header(fp, fit);
		ofile_close(fp);
	}
	if (!!o->height + !!o->normals + !!o->labels != 1) {
		if ((o->report || o->header) && !o->height && !o->normals && !o->labels)
			return 1;
		usage_die("give one target: --height IMG (a bump map), --normals IMG, or --labels IMG with --targets TSV");
	}
	return 0;
}

/* The targets, one per pass, and each pixel's (label): from the label image and its
 * table, or clustered from the maps one cell of the printer's resolution at a time. */
static int fp_targets(const struct fp_opts *o, double full_mt, struct target_image *im, int **label,
                      struct flake_target *tg)
{
	struct cell_detail cd;
	double reach = lobe_level(o->intensity, full_mt);
	char err[1024];
	int nt;
	if (o->labels) {
		if ((nt = target_labels_read(o->labels, o->targets, o->max_tilt_deg, reach, im, label, tg, err,
		                             sizeof err)) < 0)
			die("%s", err);
		labels_detail(*label, im->w, im->h, o->cell, &cd);
		if (cd.detailed)
			note("%s: %ld pixels lie in regions narrower than the printable %g um (the first at pixel (%d, "
			     "%d)): they blur (--resolution)", o->labels, cd.detailed, o->resolution_um, cd.x, cd.y);
		return nt;
	}
	struct target_maps_opts tm = {o->height, o->normals, o->spread, o->tangent, o->bump, o->max_tilt_deg, reach};
	if (target_maps_read(&tm, im, err, sizeof err) < 0)
		die("%s", err);
	*label = xmalloc((size_t)im->w * im->h * sizeof **label);
	/* one pass per printable cell */
	nt = target_cells_plan(im, o->cell, o->levels, o->dither, reach, *label, tg, &cd);
	if (cd.detailed)
		note("%s: %ld of %ld cells of %g um hold detail below the printable pitch (normals %.1f degrees apart, "
		     "the most at pixel (%d, %d)): each prints as its mean", o->height ? o->height : o->normals, cd.detailed,
		     cd.cells, o->resolution_um, cd.worst_deg, cd.x, cd.y);
	return nt;
}

/* What the plan cannot promise: tilts beyond the fitted model, a print wider than
 * the calibrated field. */
static void fp_reach_notes(const struct fp_opts *o, const struct calibration *cal, const struct target_image *im,
                           const struct flake_target *tg, int nt)
{
	double worst = 0, span = 0;
	for (int k = 0; k < nt; k++)
		worst = fmax(worst, target_tilt_deg(tg[k].n));
	if (worst > FITTED_TILT_DEG)
		note("a target tilts %.1f degrees: the lobe model is fitted up to %d (thesis 3.7.1); beyond, its "
		     "widths are extrapolated", worst, FITTED_TILT_DEG);
	for (int k = 0; k < cal->np; k++)
		span = fmax(span, 2 * fmax(fabs(cal->pos[3 * k]), fabs(cal->pos[3 * k + 1])));
	if (fmax(im->w, im->h) * o->pitch_um / 1e3 > span + 1e-9)
		note("the print is %.2f x %.2f mm (%g um a pixel); the calibration covers %.2g x %.2g mm, where "
		     "the currents were solved", im->w * o->pitch_um / 1e3, im->h * o->pitch_um / 1e3, o->pitch_um, span,
		     span);
}

/* The passes: the circular reset, one per target with its UV mask, the final cure;
 * and the predicted picture when asked. */
static double *fp_passes(const struct fp_opts *o, double full_mt, const struct target_image *im, const int *label,
                         const struct flake_target *tg, int nt)
{
	size_t n = (size_t)im->w * im->h;
	double *plan = xmalloc((size_t)(nt + 2) * PLAN_CHANNELS * sizeof *plan);
	struct pass p;
	char err[1024];
	memset(&p, 0, sizeof p);
	/* first the circular reset (cleans the deposition), no curing */
	p.kind = SCHED_RESET, p.intensity = 1, p.freq = o->freq_hz, p.align_s = o->align_s, p.cure_s = 0;
	p.n[2] = 1;
	pass_to_row(&p, plan);
	for (int k = 0; k < nt; k++) {
		pass_for_target(tg + k, o->intensity, full_mt, &p);
		p.freq = o->freq_hz, p.align_s = o->align_s, p.cure_s = o->cure_s;
		pass_to_row(&p, plan + (size_t)(k + 1) * PLAN_CHANNELS);
		if (o->masks) {
			float *mk = xmalloc(3 * n * sizeof *mk);
			char path[4096];
			for (size_t q = 0; q < n; q++)
				mk[3 * q] = mk[3 * q + 1] = mk[3 * q + 2] = label[q] == k;
			snprintf(path, sizeof path, "%s-%02d.png", o->masks, k + 1);
			if (image_write_atomic(path, im->w, im->h, 3, mk, 8, err, sizeof err) < 0)
				die("%s: %s", path, err);
			free(mk);
		}
	}
	memset(&p, 0, sizeof p);
	p.kind = SCHED_CURE, p.cure_s = o->final_s, p.freq = o->freq_hz;
	pass_to_row(&p, plan + (size_t)(nt + 1) * PLAN_CHANNELS);
	if (o->predicted && plan_predict_picture(o->predicted, im, label, plan, full_mt, err, sizeof err) < 0)
		die("%s", err);
	return plan;
}

/* The plan frame, then the current matrix (formats/field-plan.md). */
static void fp_write(struct afs_writer *w, const struct fp_opts *o, const double *plan, int np,
                     const struct field_fit *fit, const struct target_image *im, int argc, char **argv)
{
	struct afs_frame f;
	double coef[NMAG * 3];
	afs_frame_init(&f, "field-plan", AFS_F64);
	afs_add_axis(&f, "pass", np);
	afs_axis_labels(afs_add_axis(&f, "channel", PLAN_CHANNELS), (char **)plan_channels);
	afs_meta_setf(&f, "full_field_mt", "%.9g", fit->scale);
	afs_meta_setf(&f, "imax_a", "%.9g", o->imax_a);
	afs_meta_setf(&f, "width_mm", "%.9g", im->w * o->pitch_um / 1e3);
	afs_meta_setf(&f, "height_mm", "%.9g", im->h * o->pitch_um / 1e3);
	afs_meta_setf(&f, "pitch_um", "%.9g", o->pitch_um);
	afs_meta_setf(&f, "resolution_um", "%.9g", o->resolution_um);
	if (o->masks)
		afs_meta_set(&f, "masks", o->masks);
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(w, &f);
	eafs_write_f64(w, plan, (size_t)np * PLAN_CHANNELS);
	afs_frame_free(&f);
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", NMAG);
	afs_add_axis(&f, "col", 3);
	afs_meta_set(&f, "role", "current-matrix");
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(w, &f);
	for (int k = 0; k < NMAG * 3; k++)
		coef[k] = fit->M[k / 3][k % 3];
	eafs_write_f64(w, coef, NMAG * 3);
	afs_frame_free(&f);
}

int main(int argc, char **argv)
{
	static struct flake_target tg[256];
	struct fp_opts o;
	struct calibration cal;
	struct field_fit fit;
	struct target_image im = {0};
	struct afs_writer w;
	double *plan;
	int *label, nt, k;

	args_init(argc, argv);
	fp_options(argc, argv, &o);
	if (fp_calibration(&o, &cal, &fit))
		return EXIT_OK;
	nt = fp_targets(&o, fit.scale, &im, &label, tg);
	fp_reach_notes(&o, &cal, &im, tg, nt);
	/* an output that cannot be made fails before any mask is written */
	afs_open_output(&w, o.output);
	plan = fp_passes(&o, fit.scale, &im, label, tg, nt);
	fp_write(&w, &o, plan, nt + 2, &fit, &im, argc, argv);
	afs_close_output(&w);
	if (!quiet)
		schedule_summary(plan, nt + 2);
	for (k = 0; k < nnotes; k++)
		warn("%s", notes[k]);
	return EXIT_OK;
}
