/* magnet-fit: fit the five magnets as built to Hall-probe readings, into a
 * calibration field-plan takes; or simulate the readings of a build. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "magnet.h"
#include "magnet_fit.h"
#include "ofile.h"
#include "util.h"

enum { O_SIM = 256, O_NOISE, O_CURRENT, O_GRID, O_REPORT, O_TRUTH, O_MAXRMS };

/* The build a seed stands for: 0 the nominal magnets, else one drawn within the
 * report's tolerances (magnet.h). */
static void build(unsigned long long seed, struct magnet_set *s)
{
	magnets_nominal(s);
	if (seed)
		magnets_perturb(s, TOL_POSITION_MM, TOL_STRENGTH_FRAC, TOL_TILT_DEG, &seed);
}

/* The thesis's protocol (5 targets at the 4 corners) on build truth, with currents
 * solved on cal. */
static void protocol_error(const struct calibration *cal, const struct magnet_set *truth, struct field_error *e)
{
	struct calibration g;
	struct field_fit fit;
	if (field_fit(cal, 0.7, &fit) < 0)
		die("the fitted magnets' response is singular");
	calibration_simulate_set(&g, truth, 4, 8);
	field_angle_error(cal, &g, &fit, 0, field_protocol_targets, 5, e);
	calibration_free(&g);
}

/* rounded as printed, so a zero never prints as -0.000 */
static double r3(double v) { return round(v * 1e3) / 1e3 + 0.0; }

static void report(const char *path, const struct magnet_set *s, const struct magnet_fit_stats *st,
                   const struct calibration *cal, long truth_seed)
{
	FILE *fp = ofile_open(path);
	struct magnet_set nom;
	int m;
	magnets_nominal(&nom);
	fprintf(fp, "key\tvalue\n");
	for (m = 0; m < NMAG; m++)
		fprintf(fp, "m%d_dx_mm\t%.3f\nm%d_dy_mm\t%.3f\nm%d_dz_mm\t%.3f\nm%d_tilt_deg\t%.3f\nm%d_strength\t%.4f\n"
		        "m%d_rms_mT\t%.4f\nm%d_iterations\t%d\n", m, r3(s->face_mm[m][0] - nom.face_mm[m][0]), m,
		        r3(s->face_mm[m][1] - nom.face_mm[m][1]), m, r3(s->face_mm[m][2] - nom.face_mm[m][2]), m,
		        acos(fmin(1, s->axis[m][0] * nom.axis[m][0] + s->axis[m][1] * nom.axis[m][1] +
		                     s->axis[m][2] * nom.axis[m][2])) * 180 / M_PI,
		        m, s->strength[m], m, st->rms_mT[m], m, st->iterations[m]);
	if (truth_seed >= 0) {
		struct magnet_set truth;
		struct calibration ncal;
		struct field_error e;
		build((unsigned long long)truth_seed, &truth);
		protocol_error(cal, &truth, &e);
		fprintf(fp, "truth_seed\t%ld\nfitted_protocol_angle_error_mean_deg\t%.2f\nfitted_protocol_angle_error_max_deg\t%.2f\n",
		        truth_seed, e.mean, e.max);
		calibration_simulate(&ncal);
		protocol_error(&ncal, &truth, &e);
		fprintf(fp, "nominal_protocol_angle_error_mean_deg\t%.2f\nnominal_protocol_angle_error_max_deg\t%.2f\n", e.mean, e.max);
		calibration_free(&ncal);
	}
	ofile_close(fp);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"simulate", required_argument, 0, O_SIM}, {"noise-mt", required_argument, 0, O_NOISE},
		{"current", required_argument, 0, O_CURRENT}, {"grid", required_argument, 0, O_GRID},
		{"report", required_argument, 0, O_REPORT}, {"truth", required_argument, 0, O_TRUTH},
		{"max-rms", required_argument, 0, O_MAXRMS}, {0}};
	const char *out = "-", *rep = NULL;
	long sim = -1, truth = -1;
	double noise = 0.05, current = 0.5, grid[2] = {4, 2}, max_rms = 1;
	int c, m;
	struct magnet_set s;
	struct hall_readings h;
	struct magnet_fit_stats st;
	struct calibration cal;
	FILE *fp;
	char err[1024];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_SIM: sim = parse_long(optarg, 0, 1L << 30, "--simulate"); break;
		case O_NOISE: noise = parse_double(optarg, "--noise-mt"); break;
		case O_CURRENT: current = parse_double(optarg, "--current"); break;
		case O_GRID:
			if (parse_doubles(optarg, grid, 2, "--grid") != 2)
				usage_die("--grid HALF,STEP (mm)");
			break;
		case O_REPORT: rep = optarg; break;
		case O_TRUTH: truth = parse_long(optarg, 0, 1L << 30, "--truth"); break;
		case O_MAXRMS: max_rms = parse_double(optarg, "--max-rms"); break;
		default: args_common(c, &out);
		}
	}
	if (!(noise >= 0 && noise <= 10) || !(fabs(current) >= 0.01 && fabs(current) <= 5) || !(max_rms > 0))
		usage_die("--noise-mt in [0, 10], --current within 0.01 to 5 A, --max-rms > 0");
	if (!(grid[0] > 0 && grid[0] <= 50 && grid[1] > 0 && grid[1] <= 2 * grid[0] && 2 * grid[0] / grid[1] <= 100))
		usage_die("--grid HALF,STEP: half in (0, 50] mm, at most 101 steps across");
	if (sim >= 0) {
		if (optind != argc || rep || truth >= 0)
			usage_die("--simulate takes no readings, --report or --truth");
		build((unsigned long long)sim, &s);
		hall_simulate(&s, grid[0], grid[1], current, noise, (unsigned long long)sim ^ 0x5eedULL, &h);
		fp = ofile_open(out);
		hall_write(fp, &h);
		ofile_close(fp);
		hall_free(&h);
		return EXIT_OK;
	}
	if (argc - optind != 1)
		usage_die("one reading table");
	if (hall_read(argv[optind], &h, err, sizeof err) < 0)
		die("%s", err);
	magnets_nominal(&s);
	magnets_fit(&h, &s, &st);
	for (m = 0; m < NMAG; m++)
		if (!(st.rms_mT[m] <= max_rms))
			die("%s: magnet %d does not fit a magnet of the model: %.3g mT rms left after the fit (--max-rms %g)",
			    argv[optind], m, st.rms_mT[m], max_rms);
	calibration_simulate_set(&cal, &s, grid[0], grid[1]);
	fp = ofile_open(out);
	calibration_write(fp, &cal);
	ofile_close(fp);
	if (rep)
		report(rep, &s, &st, &cal, truth);
	calibration_free(&cal);
	hall_free(&h);
	return EXIT_OK;
}
