/* check_gamut.c: gamut mapping. Projections against NLopt's SLSQP; in-gamut targets
 * kept; and quantitative versions of thesis Figure 2.9: contrast across an edge
 * between two out-of-gamut metals, variation along a gradient, and halo. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "angular.h"
#include "brdf_table.h"
#include "env.h"
#include "gamut.h"
#include "rho.h"
#include "svbrdf_map.h"
#include "svbrdf_reduce.h"
#include "unit.h"
#include "vec4.h"
#include "../nlopt_gamut.h"
#include "util.h"

/* brdf_table_read's message, should a table fail */
static char table_err[1024];

static struct afs_axis th, to;
static struct metric m;
static double A[8100];

static void setup(void)
{
	struct env e;
	memset(&th, 0, sizeof th);
	memset(&to, 0, sizeof to);
	strcpy(th.name, "theta_h");
	strcpy(to.name, "theta_o");
	th.count = to.count = 90;
	afs_axis_sampling(&th, AFS_MIDPOINT, 0, M_PI / 2);
	afs_axis_sampling(&to, AFS_MIDPOINT, 0, M_PI / 2);
	env_init_invf(&e);
	env_matrix(&e, &to, &th, A);
	metric_init_angular(&m, METRIC_THESIS, 4, &to, &th, A);
}

static double *curves(const char *rows[], int n)
{
	double *rho = malloc((size_t)n * 270 * sizeof *rho);
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	int i, bad;
	char err[256];
	for (i = 0; i < n; i++) {
		struct brdf b;
		char *spec = strdup(rows[i]), *save = NULL, *kv;
		brdf_defaults(&b, brdf_model_parse(strtok_r(spec, " ", &save)));
		while ((kv = strtok_r(NULL, " ", &save))) {
			char *eq = strchr(kv, '=');
			*eq = '\0';
			ck_assert_int_eq(brdf_set_param(&b, kv, eq + 1, err, sizeof err), 0);
		}
		rho_from_brdf(&b, &red, &th, rho + (size_t)i * 270, &bad);
		free(spec);
	}
	return rho;
}

static const char *fig29_inks[] = {"lambert kd=0.5", "ggx kd=0.05 ks=1 alpha=0.08 fresnel=exact"};
/* two out-of-gamut whites: brighter than any ink, and different from each other */
static const char *whites[] = {"lambert kd=0.95", "lambert kd=0.7"};

START_TEST(projection_agrees_with_slsqp)
{
	struct brdf_set inks = {0}, merl = {0};
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	struct gamut g;
	double *W, rho[270], I[270], Y[270], x[12], xs[12], F, Fs;
	int i, q, bad, worse = 0, peer_off = 0;
	setup();
	if (brdf_table_read("examples/inks/inks-12.tsv", -1, &inks, table_err, sizeof table_err) < 0)
		die("%s", table_err);
	if (brdf_table_read("examples/merl/merl-abc.tsv", BRDF_ABC, &merl, table_err, sizeof table_err) < 0)
		die("%s", table_err);
	W = malloc(12 * 270 * sizeof *W);
	for (i = 0; i < 12; i++)
		rho_from_brdf(&inks.b[i], &red, &th, W + i * 270, &bad);
	gamut_init(&g, &m, 12, W);
	for (i = 0; i < 100; i += 9) {
		rho_from_brdf(&merl.b[i], &red, &th, rho, &bad);
		metric_render(&m, rho, I);
		gamut_target(&g, I, Y);
		for (q = 0; q < 12; q++)
			x[q] = xs[q] = 1.0 / 12;
		gamut_project(&g, Y, x, NULL, &F);
		Fs = nlopt_gamut_slsqp(&g, Y, xs, 1e-14);
		/* never worse than SLSQP by more than 1e-6 Delta E, and on the simplex */
		if (pow(F, 0.25) > pow(fmax(Fs, 0), 0.25) + 1e-6)
			worse++;
		/* the programs' start, a single ink, meets the same optimum */
		{
			double xv[12], Fv;
			gamut_start(&g, Y, xv);
			gamut_project(&g, Y, xv, NULL, &Fv);
			ck_assert_double_eq_tol(pow(Fv, 0.25), pow(F, 0.25), 1e-6);
		}
		/* and the peer converged: the same optimum within 0.01 Delta E */
		if (pow(fmax(Fs, 0), 0.25) > pow(F, 0.25) + 0.01)
			peer_off++;
		{
			double s = 0;
			for (q = 0; q < 12; q++) {
				ck_assert_double_ge(x[q], 0);
				s += x[q];
			}
			ck_assert_double_eq_tol(s, 1, 1e-12);
		}
	}
	ck_assert_int_eq(worse, 0);
	ck_assert_int_eq(peer_off, 0);
	/* gamut_start takes the ink nearest the target: each ink's own image, itself */
	for (i = 0; i < 12; i++) {
		metric_render(&m, W + i * 270, I);
		gamut_target(&g, I, Y);
		gamut_start(&g, Y, x);
		for (q = 0; q < 12; q++)
			ck_assert_double_eq(x[q], q == i);
	}
	/* a mixture of inks is in gamut: found again, at distance ~0 */
	{
		double y[270] = {0};
		int k;
		for (k = 0; k < 270; k++)
			y[k] = 0.3 * W[k] + 0.7 * W[7 * 270 + k];
		metric_render(&m, y, I);
		gamut_target(&g, I, Y);
		for (q = 0; q < 12; q++)
			x[q] = 1.0 / 12;
		gamut_project(&g, Y, x, NULL, &F);
		ck_assert_double_lt(pow(F, 0.25), 1e-3);
	}
	gamut_free(&g);
	free(W);
}
END_TEST

/* The Newton system through the images' span (gamut.h) against the direct one. The
 * 57-ink set's images have rank 13; formed either way the steps meet one optimum in
 * as many steps (a Hessian off by more than rounding would take more, or stop
 * elsewhere). */
START_TEST(span_form_agrees_with_direct)
{
	struct brdf_set inks = {0}, merl = {0};
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	struct gamut g;
	double *W, rho[270], I[270], Y[270], x[57], F[2], worst = 0, big = 0;
	int i, k, bad, r, steps[2] = {0, 0};
	setup();
	if (brdf_table_read("examples/inks/inks-57.tsv", -1, &inks, table_err, sizeof table_err) < 0)
		die("%s", table_err);
	if (brdf_table_read("examples/merl/merl-abc.tsv", BRDF_ABC, &merl, table_err, sizeof table_err) < 0)
		die("%s", table_err);
	ck_assert_int_eq(inks.n, 57);
	W = malloc(57 * 270 * sizeof *W);
	for (i = 0; i < 57; i++)
		rho_from_brdf(&inks.b[i], &red, &th, W + i * 270, &bad);
	gamut_init(&g, &m, 57, W);
	ck_assert_int_eq(g.r, 13);
	r = g.r;
	/* the span reproduces every ink's image */
	for (i = 0; i < 57; i++)
		for (k = 0; k < 3 * g.nsp; k++) {
			double v = 0;
			for (int j = 0; j < r; j++)
				v += g.C[i * g.rp + j] * g.U[(size_t)j * 3 * g.nsp + k];
			worst = fmax(worst, fabs(v - g.GP[(size_t)i * 3 * g.nsp + k]));
			big = fmax(big, fabs(g.GP[(size_t)i * 3 * g.nsp + k]));
		}
	ck_assert_double_lt(worst, 1e-14 * big);
	for (i = 0; i < 100; i += 5) {
		rho_from_brdf(&merl.b[i], &red, &th, rho, &bad);
		metric_render(&m, rho, I);
		gamut_target(&g, I, Y);
		for (k = 0; k < 2; k++) {
			g.r = k ? 0 : r;      /* r = 0: the direct form */
			gamut_start(&g, Y, x);
			steps[k] += gamut_project(&g, Y, x, NULL, &F[k]);
		}
		g.r = r;
		ck_assert_double_eq_tol(pow(F[0], 0.25), pow(F[1], 0.25), 1e-9);
	}
	ck_assert_int_le(abs(steps[0] - steps[1]), 2);
	gamut_free(&g);
	free(W);
}
END_TEST

/* The variants FMA_PICK chooses (vec4.h): AVX-512 and AVX2 with FMA give the same
 * bytes, the plain x86-64 one the same values within rounding. */
START_TEST(instruction_set_variants_agree)
{
	struct brdf_set inks = {0}, merl = {0};
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	struct gamut g;
	double W[12 * 270], rho[270], I[270], Y[270], f[3][270], x[3][12], F[3];
	int i, q, c, bad, cap = simd_cap;
	setup();
	if (brdf_table_read("examples/inks/inks-12.tsv", -1, &inks, table_err, sizeof table_err) < 0)
		die("%s", table_err);
	if (brdf_table_read("examples/merl/merl-abc.tsv", BRDF_ABC, &merl, table_err, sizeof table_err) < 0)
		die("%s", table_err);
	for (i = 0; i < 12; i++)
		rho_from_brdf(&inks.b[i], &red, &th, W + i * 270, &bad);
	gamut_init(&g, &m, 12, W);
	for (i = 0; i < 100; i += 7) {
		rho_from_brdf(&merl.b[i], &red, &th, rho, &bad);
		for (c = SIMD_ANY; c <= SIMD_AVX512; c++) {
			simd_cap = c;
			metric_feature(&m, rho, f[c]);
			metric_render(&m, rho, I);
			gamut_target(&g, I, Y);
			for (q = 0; q < 12; q++)
				x[c][q] = 1.0 / 12;
			gamut_project(&g, Y, x[c], NULL, &F[c]);
		}
		simd_cap = cap;
		ck_assert_mem_eq(f[SIMD_FMA], f[SIMD_AVX512], sizeof f[0]);
		ck_assert_mem_eq(x[SIMD_FMA], x[SIMD_AVX512], sizeof x[0]);
		ck_assert(F[SIMD_FMA] == F[SIMD_AVX512]);
		ck_assert_double_le(metric_distance(&m, f[SIMD_ANY], f[SIMD_AVX512]), 1e-12);
		ck_assert_double_le(fabs(pow(F[SIMD_ANY], 0.25) - pow(F[SIMD_AVX512], 0.25)), 1e-9);
	}
	gamut_free(&g);
}
END_TEST

struct fig {
	struct gamut g;
	struct svbrdf sv;
	int K;
};

/* A W x H svBRDF over two basis materials, weight of the second by column. */
static void make_case(struct fig *f, const char *const *basis, int W, int H, int edge)
{
	static double *inks;
	int x, y;
	setup();
	inks = curves(fig29_inks, 2);
	gamut_init(&f->g, &m, 2, inks);
	memset(&f->sv, 0, sizeof f->sv);
	f->sv.basis.rho = curves((const char **)basis, 2);
	f->sv.basis.n = 2, f->sv.basis.nh = 90;
	f->sv.rows = H, f->sv.cols = W, f->sv.M = 2;
	f->sv.w = malloc(sizeof(float) * 2 * W * H);
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			float t = edge ? (x < W / 2 ? 0.f : 1.f) : (float)x / (W - 1);
			f->sv.w[2 * (y * W + x)] = 1 - t;
			f->sv.w[2 * (y * W + x) + 1] = t;
		}
}

/* The metric between two printed pixels, and between two target pixels. */
static double printed(const struct fig *f, const float *X, int a, int b)
{
	double xa[2] = {X[2 * a], X[2 * a + 1]}, xb[2] = {X[2 * b], X[2 * b + 1]}, Ia[270], Ib[270], fa[270], fb[270];
	gamut_render(&f->g, xa, Ia);
	gamut_render(&f->g, xb, Ib);
	gamut_target(&f->g, Ia, fa);
	gamut_target(&f->g, Ib, fb);
	return metric_distance(&m, fa, fb);
}

static double target(const struct fig *f, int a, int b)
{
	double ra[270], rb[270], fa[270], fb[270];
	int k;
	for (k = 0; k < 270; k++) {
		ra[k] = f->sv.w[2 * a] * f->sv.basis.rho[k] + f->sv.w[2 * a + 1] * f->sv.basis.rho[270 + k];
		rb[k] = f->sv.w[2 * b] * f->sv.basis.rho[k] + f->sv.w[2 * b + 1] * f->sv.basis.rho[270 + k];
	}
	metric_feature(&m, ra, fa);
	metric_feature(&m, rb, fb);
	return metric_distance(&m, fa, fb);
}

static double run(struct fig *f, int method, double alpha, int k, float *X)
{
	struct svmap_opts o = {method, alpha, k, 50, 4, 0, 1, 0, NULL};
	char msg[256];
	float *err = malloc(sizeof(float) * f->sv.rows * f->sv.cols);
	ck_assert_int_ge(svmap_run(&f->g, &f->sv, &o, X, err, msg, sizeof msg), 0);
	free(err);
	return 0;
}

START_TEST(edge_contrast_and_halo)
{
	struct fig f;
	int W = 24, H = 4, row = 2 * 24, meth;
	float X[2 * 24 * 4];
	double want, got[4], halo[4];
	make_case(&f, whites, W, H, 1);
	want = target(&f, row + W / 2 - 1, row + W / 2);
	for (meth = 0; meth < 4; meth++) {
		int c;
		run(&f, meth, meth == SV_GRADIENT ? 20 : 50, 2, X);
		/* contrast across the edge: the two pixels that meet there */
		got[meth] = printed(&f, X, row + W / 2 - 1, row + W / 2) / want;
		/* halo: how far pixels next to the edge stray from their side's far field */
		halo[meth] = 0;
		for (c = W / 2 - 3; c < W / 2 + 3; c++)
			halo[meth] = fmax(halo[meth], printed(&f, X, row + c, row + (c < W / 2 ? 2 : W - 3)));
		for (c = 0; c < 2 * W * H; c += 2)
			ck_assert_float_eq_tol(X[c] + X[c + 1], 1, 1e-5);
	}
	ck_assert_msg(got[SV_CLUSTER] > 0.5 && got[SV_GRADIENT] > 0.3,
		      "contrast kept: cluster %.2f, gradient %.2f of the target's", got[SV_CLUSTER], got[SV_GRADIENT]);
	ck_assert_msg(got[SV_CLIP] < 0.1 && got[SV_CONVEX] < 0.1,
		      "contrast lost: clip %.2f, convex %.2f", got[SV_CLIP], got[SV_CONVEX]);
	ck_assert_msg(halo[SV_GRADIENT] > halo[SV_CLUSTER] + 0.5,
		      "halo: gradient %.2f, cluster %.2f Delta E", halo[SV_GRADIENT], halo[SV_CLUSTER]);
	fprintf(stderr, "# edge contrast (fraction of the target's %.1f Delta E): clip %.3f convex %.3f gradient %.3f cluster %.3f; "
		"halo clip %.2f convex %.2f gradient %.2f cluster %.2f Delta E\n", want,
		got[0], got[1], got[2], got[3], halo[0], halo[1], halo[2], halo[3]);
}
END_TEST

START_TEST(gradient_variation_survives_clustering)
{
	struct fig f;
	int W = 24, H = 4, row = 24, c;
	float X[2 * 24 * 4];
	double top = 0, span_clip, span_cluster;
	make_case(&f, whites, W, H, 0);
	run(&f, SV_CLUSTER, 1e4, 8, X);
	/* the printed pixels move away from column 0 steadily (cluster boundaries may
	 * step back by less than a JND), and by much more than clipping manages */
	for (c = 1; c < W; c++) {
		double d = printed(&f, X, row, row + c);
		ck_assert_msg(d >= top - 1, "column %d: %.3f after %.3f", c, d, top);
		top = fmax(top, d);
	}
	span_cluster = printed(&f, X, row, row + W - 1);
	run(&f, SV_CLIP, 0, 0, X);
	span_clip = printed(&f, X, row, row + W - 1);
	fprintf(stderr, "# gradient: target span %.2f, printed span cluster %.2f, clip %.2f Delta E\n",
		target(&f, row, row + W - 1), span_cluster, span_clip);
	ck_assert_double_gt(span_cluster, 2 * span_clip);
	ck_assert_double_gt(span_cluster, 1);
}
END_TEST

START_TEST(in_gamut_svbrdf_comes_back_unchanged)
{
	struct fig f;
	float X[2 * 8 * 2];
	int p;
	make_case(&f, fig29_inks, 8, 2, 0);
	run(&f, SV_CLIP, 0, 0, X);
	for (p = 0; p < 16; p++)
		ck_assert_float_eq_tol(X[2 * p + 1], f.sv.w[2 * p + 1], 2e-4);
}
END_TEST

/* The curve metrics (l2, cosine) in gamut mapping: over three inks the projection
 * reaches the least distance a search of the simplex finds (steps of 1/300), the
 * distance computed by metric_distance on metric_feature, which share nothing with
 * the gamut code but the curves; and a target mixed from the inks is met. */
START_TEST(curve_metrics_project_to_the_least_distance)
{
	static const char *inks[] = {"lambert kd=0.2", "ggx kd=0.05 ks=1 alpha=0.1 fresnel=exact",
	                             "ggx kd=0.6 ks=0.3 alpha=0.4 fresnel=exact"};
	static const char *targets[] = {"ggx kd=0.4 ks=2 alpha=0.05 fresnel=exact", "lambert kd=0.9"};
	int kinds[2] = {METRIC_L2TH, METRIC_COSINE};
	double *rho, *tg;
	setup();
	rho = curves(inks, 3), tg = curves(targets, 2);
	for (int k = 0; k < 2; k++) {
		struct metric mc;
		struct gamut g;
		double I[270], Y[270], x[3], F, f1[270], f2[270], mix[270];
		metric_init_curves(&mc, kinds[k], &th);
		gamut_init(&g, &mc, 3, rho);
		for (int t = 0; t < 3; t++) {
			double best = INFINITY, d;
			const double *target = t < 2 ? tg + (size_t)t * 270 : mix;
			if (t == 2)
				for (int q = 0; q < 270; q++)
					mix[q] = 0.3 * rho[q] + 0.7 * rho[270 + q];
			metric_feature(&mc, target, f2);
			for (int a = 0; t < 2 && a <= 300; a++)
				for (int b = 0; a + b <= 300; b++) {
					double probe[270];
					for (int q = 0; q < 270; q++)
						probe[q] = (a * rho[q] + b * rho[270 + q] + (300 - a - b) * rho[540 + q]) / 300;
					metric_feature(&mc, probe, f1);
					best = fmin(best, metric_distance(&mc, f1, f2));
				}
			metric_render(&mc, target, I);
			gamut_target(&g, I, Y);
			gamut_start(&g, Y, x);
			gamut_project(&g, Y, x, NULL, &F);
			d = pow(F, 1 / mc.p);
			if (t < 2) {
				ck_assert_msg(d <= best + 1e-9 && d > best - 0.05, "%s, target %d: %g against the search's %g",
				              metric_kind_name(kinds[k]), t, d, best);
			} else {
				ck_assert_msg(d < 1e-4 && fabs(x[0] - 0.3) < 1e-4 && fabs(x[1] - 0.7) < 1e-4,
				              "%s: the 30/70 mixture found as %g, %g, %g at %g", metric_kind_name(kinds[k]), x[0], x[1],
				              x[2], d);
			}
		}
		gamut_free(&g);
		metric_free(&mc);
	}
	free(rho), free(tg);
}
END_TEST

/* The cluster image: a 5 x 3 image of 2 weights by S = 2 is 3 x 2 blocks, the last
 * column's one pixel wide and the last row's one pixel high, each the mean of its
 * own pixels; and the factor is the least that brings an image to 512 x 512. */
START_TEST(cluster_image_is_the_block_means)
{
	float img[3][5][2];
	struct reducer r;
	int x, y, got = 0;
	for (y = 0; y < 3; y++)
		for (x = 0; x < 5; x++)
			img[y][x][0] = (float)(10 * y + x), img[y][x][1] = 1 - img[y][x][0] / 64;
	reducer_init(&r, 5, 3, 2, 2);
	ck_assert_int_eq(r.rw, 3);
	ck_assert_int_eq(r.rh, 2);
	for (y = 0; y < 3; y++) {
		if (!reducer_row(&r, y, &img[y][0][0]))
			continue;
		for (x = 0; x < 3; x++) {
			int bw = x < 2 ? 2 : 1, bh = y < 2 ? 2 : 1, yy, xx;
			double mean = 0;
			for (yy = 0; yy < bh; yy++)
				for (xx = 0; xx < bw; xx++)
					mean += img[(y / 2) * 2 + yy][2 * x + xx][0];
			mean /= bw * bh;
			ck_assert_float_eq(r.out[2 * x], (float)mean);
			ck_assert_float_eq_tol(r.out[2 * x] / 64 + r.out[2 * x + 1], 1, 1e-6);
		}
		got++;
	}
	ck_assert_int_eq(got, 2);
	reducer_free(&r);
	ck_assert_int_eq(reduce_factor(512, 512), 1);
	ck_assert_int_eq(reduce_factor(513, 512), 2);
	ck_assert_int_eq(reduce_factor(600, 480), 2);
	ck_assert_int_eq(reduce_factor(1024, 1024), 2);
	ck_assert_int_eq(reduce_factor(1025, 1024), 3);
	ck_assert_int_eq(reduce_factor(10000, 10000), 20);
}
END_TEST

Suite *suite_gamut(void)
{
	Suite *s = suite_create("gamut");
	TCase *tc = tcase_create("gamut");
	tcase_set_timeout(tc, 300);
	tcase_add_test(tc, projection_agrees_with_slsqp);
	tcase_add_test(tc, span_form_agrees_with_direct);
	tcase_add_test(tc, instruction_set_variants_agree);
	tcase_add_test(tc, edge_contrast_and_halo);
	tcase_add_test(tc, gradient_variation_survives_clustering);
	tcase_add_test(tc, in_gamut_svbrdf_comes_back_unchanged);
	tcase_add_test(tc, curve_metrics_project_to_the_least_distance);
	tcase_add_test(tc, cluster_image_is_the_block_means);
	suite_add_tcase(s, tc);
	return s;
}
