/* magnet_report.c: the solve's angle errors, as field-plan --report writes them
 * (formats/field-plan.md, The report). */
#include <math.h>
#include <stdio.h>

#include "magnet.h"
#include "ofile.h"

/* The thesis's validation: x, y, z and 45 degrees between z and each of x, y. */
void field_report_write(const char *path, const struct calibration *cal, int simulated, double imax, double max_tilt,
                        const struct field_fit *fit)
{
	static const double targets[5][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {M_SQRT1_2, 0, M_SQRT1_2}, {0, M_SQRT1_2, M_SQRT1_2}};
	FILE *fp = ofile_open(path);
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
		static const struct { const char *name; double half, step; } areas[] = {{"dense", 4, 0.5}, {"centre", 1, 0.25}};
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
		/* the corners of the 8 x 8 mm square */
		calibration_simulate_grid(&g, 4, 8);
		field_angle_error(cal, &g, fit, 0, targets, 5, &e);
		field_angle_error(cal, &g, fit, 1, targets, 5, &en);
		fprintf(fp, "protocol_angle_error_mean_deg\t%.2f\nprotocol_angle_error_max_deg\t%.2f\n"
			    "protocol_naive_angle_error_mean_deg\t%.2f\nprotocol_naive_angle_error_max_deg\t%.2f\n",
			e.mean, e.max, en.mean, en.max);
		calibration_free(&g);
	} else if (field_error_leave_one_out(cal, imax, &e) == 0) {
		fprintf(fp, "leave_one_out_angle_error_mean_deg\t%.2f\nleave_one_out_angle_error_max_deg\t%.2f\n", e.mean, e.max);
	}
	ofile_close(fp);
}
