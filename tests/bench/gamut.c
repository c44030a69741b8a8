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
#include "util.h"

static void load(const char *path, int model, struct afs_axis *th, double **rho, int *n)
{
	struct brdf_set set = {0};
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	int i, bad;
	char err[1024];
	if (brdf_table_read(path, model, &set, err, sizeof err) < 0)
		die("%s", err);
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

	/* The peers a user would pick, on the same problem at our accuracy (ftol_rel
	 * 1e-9, our stopping rule, and tighter where a peer needs it to match), each timed alone over the same materials from
	 * equal amounts of every ink, its answer checked against ours: SLSQP without
	 * the upper bounds the simplex implies, and NLopt's L-BFGS and preconditioned
	 * truncated Newton on the simplex reparametrised. The headline is the fastest
	 * peer whose answers are as good as ours (none worse by more than 0.01 Delta E
	 * on more than 5 of the materials). */
	struct peer {
		const char *name;
		int alg; /* -1: SLSQP */
		double tol, t, worst;
		int nworse;
	} peers[] = {{"slsqp_1e-9_no_upper_bounds", -1, 1e-9, 0, 0, 0},
	             {"lbfgs_reparametrised", NLOPT_LD_LBFGS, 1e-9, 0, 0, 0},
	             {"tnewton_precond_restart_reparametrised", NLOPT_LD_TNEWTON_PRECOND_RESTART, 1e-9, 0, 0, 0},
	             /* L-BFGS at 1e-9 stops short of our answers on some materials; at
	              * 1e-12 (and 1e-14, tried) on the same ones by as much: its
	              * reparametrisation, not its tolerance, holds it (an ink at y = 0
	              * has no gradient to come back by) */
	             {"lbfgs_reparametrised_1e-12", NLOPT_LD_LBFGS, 1e-12, 0, 0, 0}};
	int np = (int)(sizeof peers / sizeof *peers), best = -1, fastest = 0;
	for (int k = 0; k < np; k++) {
		static double fp[100];
		BENCH(3, peers[k].t, for (i = 0; i < nm; i++) {
			metric_render(&m, merl + (size_t)i * 270, I);
			gamut_target(&g, I, Y);
			for (int q = 0; q < nk; q++)
				xn[i][q] = 1.0 / nk;
			fp[i] = peers[k].alg < 0 ? nlopt_gamut_slsqp_bounds(&g, Y, xn[i], peers[k].tol, 0)
			                         : nlopt_gamut_simplex((nlopt_algorithm)peers[k].alg, &g, Y, xn[i], peers[k].tol);
		});
		for (i = 0; i < nm; i++) {
			double d = a[i] - pow(fmax(fp[i], 0), 0.25);
			peers[k].worst = fmax(peers[k].worst, -d);
			peers[k].nworse += -d > 0.01;
		}
		printf("nlopt_%s_57_inks %.3f ms\n", peers[k].name, peers[k].t / nm * 1e3);
		printf("project_speed_ratio_vs_%s %.1f x\n", peers[k].name, peers[k].t / t_ours);
		printf("%s_worse_than_project_materials %d of_%d\n", peers[k].name, peers[k].nworse, nm);
		printf("%s_worst_shortfall %.2e delta_e\n", peers[k].name, peers[k].worst);
		if (peers[k].nworse <= 5 && (best < 0 || peers[k].t < peers[best].t))
			best = k;
		if (peers[k].t < peers[fastest].t)
			fastest = k;
	}
	/* the peer's name in the line's name: NAME VALUE UNIT */
	printf("project_speed_ratio_vs_fastest_peer_%s %.1f x\n", peers[fastest].name, peers[fastest].t / t_ours);
	if (best >= 0)
		printf("project_speed_ratio_vs_fastest_equal_peer_%s %.1f x\n", peers[best].name, peers[best].t / t_ours);
	return 0;
}
