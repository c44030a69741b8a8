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

int main(int argc, char **argv)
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
	const char *lobes = NULL;
	const char *output = NULL, *calpath = NULL, *wcal = NULL, *height = NULL, *normals = NULL, *masks = NULL, *header = NULL;
	const char *predicted = NULL, *report = NULL, *spread = NULL, *tangent = NULL, *labels = NULL, *targets = NULL;
	double pitch = 250, resolution = 250, bump_um = -1, bump = -1, intensity = 1, align = 45, cure = 20, final = 30, freq = 2, imax = THESIS_IMAX_A, max_tilt = 60, *plan, *coef;
	int c, levels = 8, k, np, dither = 0, nt, cell;
	struct cell_detail cd;
	struct calibration cal;
	struct field_fit fit;
	struct target_image im = {0};
	struct afs_frame f;
	struct afs_writer w;
	static struct flake_target tg[256];
	int *label;
	char err[1024];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_CAL: calpath = optarg; break;
		case O_LOBES: lobes = optarg; break;
		case O_WCAL: wcal = optarg; break;
		case O_HEIGHT: height = optarg; break;
		case O_NORMALS: normals = optarg; break;
		case O_BUMP: bump = parse_double(optarg, "--bump"); if (!(bump >= 0)) usage_die("--bump must be >= 0"); break;
		case O_LEVELS: levels = (int)parse_long(optarg, 1, 64, "--levels"); break;
		case O_INT: intensity = parse_double(optarg, "--intensity"); break;
		case O_ALIGN: align = parse_double(optarg, "--align"); break;
		case O_CURE: cure = parse_double(optarg, "--cure"); break;
		case O_FINAL: final = parse_double(optarg, "--final-cure"); break;
		case O_FREQ: freq = parse_double(optarg, "--freq"); break;
		case O_MASKS: masks = optarg; break;
		case O_HEADER: header = optarg; break;
		case O_REPORT: report = optarg; break;
		case O_IMAX: imax = parse_double(optarg, "--imax"); break;
		case O_PREDICT: predicted = optarg; break;
		case O_SPREAD: spread = optarg; break;
		case O_TANGENT: tangent = optarg; break;
		case O_LABELS: labels = optarg; break;
		case O_TARGETS: targets = optarg; break;
		case O_DITHER: dither = 1; break;
		case O_MAXTILT: max_tilt = parse_double(optarg, "--max-tilt"); break;
		case O_PITCH: pitch = parse_double(optarg, "--pitch"); break;
		case O_RES: resolution = parse_double(optarg, "--resolution"); break;
		case O_BUMPUM: bump_um = parse_double(optarg, "--bump-um"); break;
		default: args_common(c, &output);
		}
	}
	if (!(intensity > 0 && intensity <= 1))
		usage_die("--intensity %g is outside (0, 1] (a fraction of the full field)", intensity);
	if (!(freq > 0 && freq <= 50) || align < 0 || cure < 0 || final < 0 || !(imax > 0))
		usage_die("frequency in (0, 50] Hz, times >= 0 and --imax > 0 are needed");
	if (!(max_tilt > 0 && max_tilt < 90))
		usage_die("--max-tilt %g is outside (0, 90) degrees", max_tilt);
	if (masks) {
		int len;
		unsigned code;
		if (text_control_at(masks, &len, &code) >= 0)
			usage_die("--masks holds the control character 0x%02x: give a plain path prefix", code);
		if (!*masks)
			usage_die("--masks is empty: give a path prefix");
	}
	if (!(pitch > 0 && pitch <= 1e4) || !(resolution > 0 && resolution <= 1e5))
		usage_die("--pitch in (0, 10000] um and --resolution in (0, 100000] um");
	if (bump >= 0 && bump_um >= 0)
		usage_die("--bump (pixels) or --bump-um (micrometres), not both");
	bump = bump_um >= 0 ? bump_um / pitch : bump >= 0 ? bump : 4;
	cell = (int)fmax(1, lround(resolution / pitch));
	if (!labels != !targets)
		usage_die("--labels IMG and --targets TSV go together");
	if (labels && (spread || tangent || dither))
		usage_die("--spread, --tangent and --dither go with --height or --normals (a target table holds its own)");
	if (lobes) {
		struct lobe_constants lk;
		if (lobe_constants_read(lobes, &lk, err, sizeof err) < 0)
			die("%s", err);
		lobe_use(&lk);
	}
	if (calpath) {
		if (calibration_read(calpath, &cal, err, sizeof err) < 0)
			die("%s", err);
	} else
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
	if (report)
		field_report_write(report, &cal, !calpath, imax, max_tilt, &fit);
	if (header)
		field_fit_write_header(header, &fit);
	if (!!height + !!normals + !!labels != 1) {
		if ((report || header) && !height && !normals && !labels)
			return EXIT_OK;
		usage_die("give one target: --height IMG (a bump map), --normals IMG, or --labels IMG with --targets TSV");
	}
	if (labels) {
		if ((nt = target_labels_read(labels, targets, max_tilt, lobe_level(intensity, fit.scale), &im, &label, tg,
		                             err, sizeof err)) < 0)
			die("%s", err);
		labels_detail(label, im.w, im.h, cell, &cd);
		if (cd.detailed)
			note("%s: %ld pixels lie in regions narrower than the printable %g um (the first at pixel (%d, "
			     "%d)): they blur (--resolution)", labels, cd.detailed, resolution, cd.x, cd.y);
	} else {
		struct target_maps_opts tm = {height, normals, spread, tangent, bump, max_tilt, lobe_level(intensity, fit.scale)};
		if (target_maps_read(&tm, &im, err, sizeof err) < 0)
			die("%s", err);
		label = xmalloc((size_t)im.w * im.h * sizeof *label);
		/* one pass per printable cell */
		nt = target_cells_plan(&im, cell, levels, dither, lobe_level(intensity, fit.scale), label, tg, &cd);
		if (cd.detailed)
			note("%s: %ld of %ld cells of %g um hold detail below the printable pitch (normals %.1f degrees apart, "
			     "the most at pixel (%d, %d)): each prints as its mean", height ? height : normals, cd.detailed,
			     cd.cells, resolution, cd.worst_deg, cd.x, cd.y);
	}
	{
		double worst = 0, span = 0;
		for (k = 0; k < nt; k++)
			worst = fmax(worst, target_tilt_deg(tg[k].n));
		if (worst > FITTED_TILT_DEG)
			note("a target tilts %.1f degrees: the lobe model is fitted up to %d (thesis 3.7.1); beyond, its "
			     "widths are extrapolated", worst, FITTED_TILT_DEG);
		for (k = 0; k < cal.np; k++)
			span = fmax(span, 2 * fmax(fabs(cal.pos[3 * k]), fabs(cal.pos[3 * k + 1])));
		if (fmax(im.w, im.h) * pitch / 1e3 > span + 1e-9)
			note("the print is %.2f x %.2f mm (%g um a pixel); the calibration covers %.2g x %.2g mm, where "
			     "the currents were solved", im.w * pitch / 1e3, im.h * pitch / 1e3, pitch, span, span);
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
			pass_for_target(tg + k, intensity, fit.scale, &p);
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
		if (predicted && plan_predict_picture(predicted, &im, label, plan, fit.scale, err, sizeof err) < 0)
			die("%s", err);
	}
	afs_frame_init(&f, "field-plan", AFS_F64);
	afs_add_axis(&f, "pass", np);
	afs_axis_labels(afs_add_axis(&f, "channel", PLAN_CHANNELS), (char **)plan_channels);
	afs_meta_setf(&f, "full_field_mt", "%.9g", fit.scale);
	afs_meta_setf(&f, "imax_a", "%.9g", imax);
	afs_meta_setf(&f, "width_mm", "%.9g", im.w * pitch / 1e3);
	afs_meta_setf(&f, "height_mm", "%.9g", im.h * pitch / 1e3);
	afs_meta_setf(&f, "pitch_um", "%.9g", pitch);
	afs_meta_setf(&f, "resolution_um", "%.9g", resolution);
	if (masks)
		afs_meta_set(&f, "masks", masks);
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(&w, &f);
	eafs_write_f64(&w, plan, (size_t)np * PLAN_CHANNELS);
	afs_frame_free(&f);
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", NMAG);
	afs_add_axis(&f, "col", 3);
	afs_meta_set(&f, "role", "current-matrix");
	afs_meta_provenance(&f, argc, argv);
	eafs_write_header(&w, &f);
	coef = xmalloc(NMAG * 3 * sizeof *coef);
	for (k = 0; k < NMAG * 3; k++)
		coef[k] = fit.M[k / 3][k % 3];
	eafs_write_f64(&w, coef, NMAG * 3);
	afs_close_output(&w);
	if (!quiet)
		schedule_summary(plan, np);
	for (k = 0; k < nnotes; k++)
		warn("%s", notes[k]);
	return EXIT_OK;
}
