/* reflect.c: the reflectance core's figures (issue targets: one metric evaluation
 * under 5 us, a 100 x 100 matrix under 20 ms, the 1/f matrix A under 1 s). */
#include <math.h>
#include <string.h>

#include "angular.h"
#include "bench.h"
#include "brdf_table.h"
#include "env.h"
#include "metric.h"
#include "rho.h"
#include "util.h"

static char table_err[1024];

int main(void)
{
	struct afs_axis to = {.count = 90}, th = {.count = 90};
	struct env e;
	struct metric m;
	struct brdf_set set = {0};
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	static double A[90 * 90], rho[100][270], feat[100][270], D[100 * 100];
	double t, f1[270], f2[270];
	volatile double sink = 0;
	int i, j, bad, reps = 20000;

	strcpy(to.name, "theta_o");
	strcpy(th.name, "theta_h");
	afs_axis_sampling(&to, AFS_MIDPOINT, 0, M_PI / 2);
	afs_axis_sampling(&th, AFS_MIDPOINT, 0, M_PI / 2);
	env_init_invf(&e);
	BENCH(5, t, env_matrix(&e, &to, &th, A));
	printf("angular_matrix_1f_90x90 %.3f s\n", t);

	if (brdf_table_read("examples/merl/merl-abc.tsv", BRDF_ABC, &set, table_err, sizeof table_err) < 0)
		die("%s", table_err);
	for (i = 0; i < set.n && i < 100; i++)
		rho_from_brdf(&set.b[i], &red, &th, rho[i], &bad);
	metric_init_angular(&m, METRIC_THESIS, 4, &to, &th, A);
	BENCH(7, t, for (i = 0; i < reps; i++) {
		metric_feature(&m, rho[i % 100], f1);
		metric_feature(&m, rho[(i + 1) % 100], f2);
		sink += metric_distance(&m, f1, f2);
	});
	printf("metric_eval_two_curves %.2f us\n", t / reps * 1e6);
	BENCH(7, t, for (i = 0; i < reps; i++) {
		metric_feature(&m, rho[i % 100], f1);
		sink += metric_distance(&m, f1, feat[0]);
	});
	printf("metric_eval_against_fixed_target %.2f us\n", t / reps * 1e6);
	BENCH(7, t, {
		for (i = 0; i < 100; i++)
			metric_feature(&m, rho[i], feat[i]);
		for (i = 0; i < 100; i++)
			for (j = i + 1; j < 100; j++)
				D[i * 100 + j] = D[j * 100 + i] = metric_distance(&m, feat[i], feat[j]);
	});
	printf("metric_pairwise_100x100 %.2f ms\n", t * 1e3);
	return sink == 1234.5;
}
