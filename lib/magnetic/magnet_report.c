/* magnet_report.c: the solve's angle errors, as field-plan --report writes them
 * (formats/field-plan.md, The report). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "magnet.h"

/* The thesis's validation: x, y, z and 45 degrees between z and each of x, y. */
const double field_protocol_targets[5][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {M_SQRT1_2, 0, M_SQRT1_2}, {0, M_SQRT1_2, M_SQRT1_2}};

/* Tolerances of a build (each face within 1 mm per axis, strength within 5%, axis
 * within 2 degrees): the currents solved on the nominal magnets, the field made by
 * perturbed ones. */
#define TOL_DRAWS 100
#define TOL_SEED 20261224ULL

struct tolerance_error {
	double mean, max_mean, max_worst;   /* degrees: of the draws' means, their maxima, the worst */
};

static void tolerance_add(struct tolerance_error *t, const struct field_error *e)
{
	t->mean += e->mean / TOL_DRAWS, t->max_mean += e->max / TOL_DRAWS;
	t->max_worst = fmax(t->max_worst, e->max);
}

/* t[0], t[1]: the protocol at the built magnets' corners, solved and naive; t[2], t[3]:
 * the hemisphere over an 8 x 8 grid offset from every solve position. One simulated
 * build serves all four. */
static void tolerance_study(const struct calibration *solve, const struct field_fit *fit, struct tolerance_error t[4])
{
	static struct field_error e[TOL_DRAWS][4];
	struct magnet_set s[TOL_DRAWS];
	unsigned long long seed = TOL_SEED;
	int d, k;
	/* the builds drawn in order, evaluated in parallel, summed in order: the same
	 * bytes on any number of threads */
	for (d = 0; d < TOL_DRAWS; d++) {
		magnets_nominal(&s[d]);
		magnets_perturb(&s[d], TOL_POSITION_MM, TOL_STRENGTH_FRAC, TOL_TILT_DEG, &seed);
	}
#pragma omp parallel for schedule(dynamic)
	for (d = 0; d < TOL_DRAWS; d++) {
		struct calibration corners, grid;
		int j;
		calibration_simulate_set(&corners, &s[d], 4, 8);
		calibration_simulate_set(&grid, &s[d], 3.5, 1);
		for (j = 0; j < 2; j++) {
			field_angle_error(solve, &corners, fit, j, field_protocol_targets, 5, &e[d][j]);
			field_angle_error(solve, &grid, fit, j, NULL, 0, &e[d][2 + j]);
		}
		calibration_free(&corners);
		calibration_free(&grid);
	}
	memset(t, 0, 4 * sizeof *t);
	for (d = 0; d < TOL_DRAWS; d++)
		for (k = 0; k < 4; k++)
			tolerance_add(&t[k], &e[d][k]);
}

static void tolerance_print(FILE *fp, const char *name, const struct tolerance_error *t)
{
	fprintf(fp, "%s_mean_deg\t%.2f\n%s_max_mean_deg\t%.2f\n%s_max_worst_deg\t%.2f\n", name, t->mean, name, t->max_mean,
	        name, t->max_worst);
}

void field_report_write(FILE *fp, const struct calibration *cal, int simulated, double imax, double max_tilt,
                        const struct field_fit *fit)
{
	struct field_error e, en;
	fprintf(fp, "key\tvalue\n");
	fprintf(fp, "solve_positions\t%d\nfull_field_mT\t%.3f\nimax_A\t%.3f\n", cal->np, fit->scale, imax);
	{
		/* what one pair alone makes at the position nearest the centre: the
		 * scaling that lets every direction stay within imax loses the rest */
		double pair = 0, best = 1e300, cur[NMAG] = {0}, B[3];
		int p, q = 0, sg;
		for (p = 0; p < cal->np; p++) {
			double d = hypot(hypot(cal->pos[3 * p], cal->pos[3 * p + 1]), cal->pos[3 * p + 2]);
			if (d < best)
				best = d, q = p;
		}
		for (sg = -1; sg <= 1; sg += 2) {
			cur[0] = imax, cur[1] = sg * imax;
			field_at(cal, q, cur, B);
			pair = fmax(pair, hypot(hypot(B[0], B[1]), B[2]));
		}
		fprintf(fp, "pair_field_mT\t%.3f\nfull_field_loss_percent\t%.1f\n", pair, 100 * (1 - fit->scale / pair));
	}
	field_angle_error(cal, cal, fit, 0, NULL, 0, &e);
	field_angle_error(cal, cal, fit, 1, NULL, 0, &en);
	fprintf(fp, "in_sample_angle_error_mean_deg\t%.2f\nin_sample_angle_error_max_deg\t%.2f\n"
		    "in_sample_naive_angle_error_mean_deg\t%.2f\nin_sample_naive_angle_error_max_deg\t%.2f\n",
		e.mean, e.max, en.mean, en.max);
	if (simulated) {
		/* out of sample: grids offset by half a step from every solve position (the
		 * solve's grid is every 2 mm from -4 to 4) */
		static const struct { const char *name; double half, step; } areas[] = {{"out_of_sample", 3.75, 0.5},
		                                                                        {"centre", 0.875, 0.25}};
		struct tolerance_error t[4];
		struct calibration g;
		int a;
		for (a = 0; a < 2; a++) {
			calibration_simulate_grid(&g, areas[a].half, areas[a].step);
			field_angle_error(cal, &g, fit, 0, NULL, 0, &e);
			field_angle_error(cal, &g, fit, 1, NULL, 0, &en);
			fprintf(fp, "%s_area_mm\t%g\n%s_positions\t%d\n%s_angle_error_mean_deg\t%.2f\n%s_angle_error_max_deg\t%.2f\n"
				    "%s_naive_angle_error_mean_deg\t%.2f\n%s_naive_angle_error_max_deg\t%.2f\n",
				areas[a].name, 2 * areas[a].half, areas[a].name, g.np, areas[a].name, e.mean, areas[a].name, e.max,
				areas[a].name, en.mean, areas[a].name, en.max);
			field_normal_error(&g, fit, max_tilt, &e);
			fprintf(fp, "%s_normal_error_mean_deg\t%.2f\n%s_normal_error_max_deg\t%.2f\n", areas[a].name, e.mean,
				areas[a].name, e.max);
			calibration_free(&g);
		}
		/* the corners of the 8 x 8 mm square: solve positions, so in sample */
		calibration_simulate_grid(&g, 4, 8);
		field_angle_error(cal, &g, fit, 0, field_protocol_targets, 5, &e);
		field_angle_error(cal, &g, fit, 1, field_protocol_targets, 5, &en);
		fprintf(fp, "protocol_angle_error_mean_deg\t%.2f\nprotocol_angle_error_max_deg\t%.2f\n"
			    "protocol_naive_angle_error_mean_deg\t%.2f\nprotocol_naive_angle_error_max_deg\t%.2f\n",
			e.mean, e.max, en.mean, en.max);
		calibration_free(&g);
		fprintf(fp, "tolerance_draws\t%d\ntolerance_position_mm\t%g\ntolerance_strength_percent\t%g\n"
			    "tolerance_tilt_deg\t%g\n", TOL_DRAWS, TOL_POSITION_MM, 100 * TOL_STRENGTH_FRAC, TOL_TILT_DEG);
		/* the protocol at the corners of built magnets, and the hemisphere over an
		 * 8 x 8 grid offset from the solve positions */
		tolerance_study(cal, fit, t);
		tolerance_print(fp, "protocol_tolerance_angle_error", &t[0]);
		tolerance_print(fp, "protocol_tolerance_naive_angle_error", &t[1]);
		tolerance_print(fp, "tolerance_angle_error", &t[2]);
		tolerance_print(fp, "tolerance_naive_angle_error", &t[3]);
	} else if (field_error_leave_one_out(cal, imax, &e) == 0) {
		fprintf(fp, "leave_one_out_angle_error_mean_deg\t%.2f\nleave_one_out_angle_error_max_deg\t%.2f\n", e.mean, e.max);
	}
}
