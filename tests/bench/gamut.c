/* gamut.c: projection onto 57 inks (issue target 0.5 ms), against NLopt's SLSQP on
 * the same objective, gradient and start, side by side. */
#include <math.h>
#include <string.h>

#include "angular.h"
#include "bench.h"
#include "brdf_table.h"
#include "env.h"
#include "gamut.h"
#include "../nlopt_gamut.h"
#include "rho.h"

static void load(const char *path, int model, struct afs_axis *th, double **rho, int *n)
{
	struct brdf_set set = {0};
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	int i, bad;
	brdf_table_read(path, model, &set);
	*n = set.n;
	*rho = malloc((size_t)set.n * 270 * sizeof **rho);
	for (i = 0; i < set.n; i++)
		rho_from_brdf(&set.b[i], &red, th, *rho + (size_t)i * 270, &bad);
}

int main(void)
{
	struct afs_axis to = {.count = 90}, th = {.count = 90};
	struct env e;
	struct metric m;
	struct gamut g;
	static double A[8100];
	double *inks, *merl, t_ours, t_nl, Y[270], I[270], x[57], F, worse = 0, better = 0;
	int nk, nm, i, nworse = 0, nbetter = 0, steps = 0;
	strcpy(to.name, "theta_o");
	strcpy(th.name, "theta_h");
	afs_axis_sampling(&to, AFS_MIDPOINT, 0, M_PI / 2);
	afs_axis_sampling(&th, AFS_MIDPOINT, 0, M_PI / 2);
	env_init_invf(&e);
	env_matrix(&e, &to, &th, A);
	metric_init_angular(&m, METRIC_THESIS, 4, &to, &th, A);
	load("examples/inks/inks-57.tsv", -1, &th, &inks, &nk);
	load("examples/merl/merl-abc.tsv", BRDF_ABC, &th, &merl, &nm);
	/* tests/0120 runs every step on the first 10 materials */
	if (getenv("APPFAB_BENCH_TINY") && nm > 10)
		nm = 10;
	gamut_init(&g, &m, nk, inks);
	/* ours: every MERL material once per run, from gamut_start's ink (its search
	 * timed with the projection) */
	BENCH(5, t_ours, for (i = 0; i < nm; i++) {
		metric_render(&m, merl + (size_t)i * 270, I);
		gamut_target(&g, I, Y);
		gamut_start(&g, Y, x);
		gamut_project(&g, Y, x, NULL, &F);
	});
	/* ours from equal amounts of every ink, the thesis's start (and ours until
	 * gamut_start) */
	double t_uni;
	int steps_uni = 0;
	BENCH(5, t_uni, for (i = 0; i < nm; i++) {
		metric_render(&m, merl + (size_t)i * 270, I);
		gamut_target(&g, I, Y);
		for (int q = 0; q < nk; q++)
			x[q] = 1.0 / nk;
		steps_uni += gamut_project(&g, Y, x, NULL, &F);
	});
	/* SLSQP from the same start; and from all inks alike, the start that serves it
	 * best (from a single ink it stops short on some materials), so that the ratio
	 * is not won by handicapping the peer */
	static double xn[100][57], fn[100], fu[100];
	double t_nu;
	BENCH(3, t_nl, for (i = 0; i < nm; i++) {
		metric_render(&m, merl + (size_t)i * 270, I);
		gamut_target(&g, I, Y);
		gamut_start(&g, Y, xn[i]);
		fn[i] = nlopt_gamut_slsqp(&g, Y, xn[i], 1e-12);
	});
	BENCH(3, t_nu, for (i = 0; i < nm; i++) {
		metric_render(&m, merl + (size_t)i * 270, I);
		gamut_target(&g, I, Y);
		for (int q = 0; q < nk; q++)
			xn[i][q] = 1.0 / nk;
		fu[i] = nlopt_gamut_slsqp(&g, Y, xn[i], 1e-12);
	});
	/* the optima, as distances (the p-th root of F) */
	double a[100], worse_u = 0;
	int nworse_u = 0, nbetter_u = 0;
	for (i = 0; i < nm; i++) {
		double b, c;
		metric_render(&m, merl + (size_t)i * 270, I);
		gamut_target(&g, I, Y);
		gamut_start(&g, Y, x);
		steps += gamut_project(&g, Y, x, NULL, &F);
		a[i] = pow(F, 0.25), b = pow(fmax(fn[i], 0), 0.25), c = pow(fmax(fu[i], 0), 0.25);
		worse = fmax(worse, a[i] - b), better = fmax(better, b - a[i]), worse_u = fmax(worse_u, a[i] - c);
		nworse += a[i] - b > 0.01, nbetter += b - a[i] > 0.01;
		nworse_u += a[i] - c > 0.01, nbetter_u += c - a[i] > 0.01;
	}
	printf("project_57_inks %.3f ms\n", t_ours / nm * 1e3);
	/* Newton steps (gamut_project's count, the last one the step that stopped) */
	printf("project_57_inks_newton_steps %.2f mean\n", (double)steps / nm);
	printf("project_57_inks_uniform_start %.3f ms\n", t_uni / nm * 1e3);
	printf("project_57_inks_uniform_start_newton_steps %.2f mean\n", (double)steps_uni / (5.0 * nm));
	printf("nlopt_slsqp_57_inks %.3f ms\n", t_nl / nm * 1e3);
	printf("project_speed_ratio_vs_slsqp %.1f x\n", t_nl / t_ours);
	printf("project_worst_excess_over_slsqp %.2e delta_e\n", worse);
	printf("project_best_gain_over_slsqp %.2e delta_e\n", better);
	/* materials where one optimum is worse than the other by more than 0.01 Delta E */
	printf("project_worse_than_slsqp_materials %d of_%d\n", nworse, nm);
	printf("slsqp_worse_than_project_materials %d of_%d\n", nbetter, nm);
	printf("nlopt_slsqp_uniform_start_57_inks %.3f ms\n", t_nu / nm * 1e3);
	printf("project_speed_ratio_vs_slsqp_uniform_start %.1f x\n", t_nu / t_ours);
	printf("project_worst_excess_over_slsqp_uniform_start %.2e delta_e\n", worse_u);
	printf("project_worse_than_slsqp_uniform_start_materials %d of_%d\n", nworse_u, nm);
	printf("slsqp_uniform_start_worse_than_project_materials %d of_%d\n", nbetter_u, nm);
	return 0;
}
