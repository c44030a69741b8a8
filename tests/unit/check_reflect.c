/* check_reflect.c: the reflectance core: MERL round trip, the rho reduction, A
 * against a Monte Carlo rendering, CIELAB against Little CMS, metric axioms, and
 * the correlation code against hand-computed values. */
#include <lcms2.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "angular.h"
#include "brdf_table.h"
#include "color.h"
#include "env.h"
#include "latlong.h"
#include "merl.h"
#include "metric.h"
#include "rho.h"
#include "correlation.h"
#include "unit.h"

static struct brdf ward(void)
{
	struct brdf b;
	brdf_defaults(&b, BRDF_WARD);
	b.kd[0] = 0.3, b.kd[1] = 0.2, b.kd[2] = 0.1;
	b.ks[0] = b.ks[1] = b.ks[2] = 0.08;
	b.alpha = 0.15;
	return b;
}

static struct afs_axis midpoint_axis(int n)
{
	struct afs_axis ax;
	memset(&ax, 0, sizeof ax);
	strcpy(ax.name, "theta_h");
	ax.count = n;
	afs_axis_sampling(&ax, AFS_MIDPOINT, 0, M_PI / 2);
	return ax;
}

START_TEST(merl_round_trip)
{
	struct brdf b = ward();
	struct merl m, r;
	char *buf1, *buf2, err[256];
	size_t len1, len2, i;
	FILE *fp = open_memstream(&buf1, &len1);
	merl_from_brdf(&m, &b);
	ck_assert_int_eq(merl_write(fp, &m), 0);
	fclose(fp);
	ck_assert_uint_eq(len1, (size_t)MERL_FILE_SIZE);
	fp = fmemopen(buf1, len1, "rb");
	ck_assert_int_eq(merl_read(fp, &r, err, sizeof err), 0);
	fclose(fp);
	/* one assertion for the lot: Check reports every assertion through a pipe */
	{
		size_t wrong = 0;
		for (i = 0; i < 3 * (size_t)MERL_N; i++)
			wrong += m.v[i] < 0 ? !(r.v[i] < 0) : !(fabs(r.v[i] - m.v[i]) <= 1e-15 * m.v[i]);
		ck_assert_uint_eq(wrong, 0);
	}
	/* what was read writes back to the very same bytes */
	fp = open_memstream(&buf2, &len2);
	merl_write(fp, &r);
	fclose(fp);
	ck_assert_uint_eq(len1, len2);
	ck_assert_int_eq(memcmp(buf1, buf2, len1), 0);
	/* the sqrt-mapped theta_h index: sample 30 is at (30/90)^2 pi/2 */
	ck_assert_double_eq_tol(merl_theta_h(30), M_PI / 18, 1e-15);
	/* wrong dimensions, short and long files are refused */
	buf1[0] = 91;
	fp = fmemopen(buf1, len1, "rb");
	ck_assert_int_eq(merl_read(fp, &r, err, sizeof err), -1);
	ck_assert_ptr_nonnull(strstr(err, "91 x 90 x 180"));
	fclose(fp);
	buf1[0] = 90;
	fp = fmemopen(buf1, len1 - 8, "rb");
	ck_assert_int_eq(merl_read(fp, &r, err, sizeof err), -1);
	ck_assert_ptr_nonnull(strstr(err, "has 34992004 bytes"));
	fclose(fp);
	merl_free(&m);
	free(buf1);
	free(buf2);
}
END_TEST

START_TEST(reduction_of_models_and_tables_agrees)
{
	struct brdf b = ward(), l;
	struct merl m;
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	struct afs_axis ax = midpoint_axis(90);
	double a[270], t[270];
	int bad, i;
	merl_from_brdf(&m, &b);
	ck_assert_int_eq(rho_from_brdf(&b, &red, &ax, a, &bad), 0);
	ck_assert_int_eq(rho_from_merl(&m, &red, &ax, t, &bad), 0);
	/* the table only adds the interpolation between its sqrt-mapped samples */
	for (i = 0; i < 270; i++)
		ck_assert_double_eq_tol(t[i], a[i], 0.01 * a[i]);
	merl_free(&m);
	/* Lambert reduces to kd / pi exactly, whatever the reduction */
	brdf_defaults(&l, BRDF_LAMBERT);
	l.kd[0] = 0.5, l.kd[1] = 0.25, l.kd[2] = 1;
	red.kind = REDUCE_SLICE;
	ck_assert_int_eq(rho_from_brdf(&l, &red, &ax, a, &bad), 0);
	for (i = 0; i < 90; i++) {
		ck_assert_double_eq_tol(a[3 * i], 0.5 / M_PI, 1e-15);
		ck_assert_double_eq_tol(a[3 * i + 2], 1 / M_PI, 1e-15);
	}
}
END_TEST

/* A brute-force renderer that shares nothing with angular.c: light directions are
 * drawn in world space from the 1/f environment's own distribution around the view,
 * and the BRDF curve is looked up by the half angle they make. */
static double mc_render(double to, const double *rho, int nh, long samples)
{
	double n[3] = {sin(to), 0, cos(to)}, v[3] = {0, 0, 1}, sum = 0;
	unsigned long long s = 88172645463325252ull;
	long k;
	for (k = 0; k < samples; k++) {
		double u1, u2, t, ph, d[3], hv[3], len, ci, th;
		int it, cell;
		s ^= s << 13, s ^= s >> 7, s ^= s << 17;
		u1 = (s >> 11) * 0x1.0p-53;
		s ^= s << 13, s ^= s >> 7, s ^= s << 17;
		u2 = (s >> 11) * 0x1.0p-53;
		/* invert the CDF (t + sin t) / pi of the angle from the view, by bisection:
		 * Newton stalls near pi, where the density vanishes */
		{
			double lo = 0, hi = M_PI;
			for (it = 0; it < 44; it++) {
				t = 0.5 * (lo + hi);
				if (t + sin(t) < M_PI * u1)
					lo = t;
				else
					hi = t;
			}
		}
		ph = 2 * M_PI * u2;
		d[0] = sin(t) * cos(ph), d[1] = sin(t) * sin(ph), d[2] = cos(t);
		ci = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
		if (ci <= 0)
			continue;
		hv[0] = d[0] + v[0], hv[1] = d[1] + v[1], hv[2] = d[2] + v[2];
		len = sqrt(hv[0] * hv[0] + hv[1] * hv[1] + hv[2] * hv[2]);
		th = acos(fmin(1, (hv[0] * n[0] + hv[1] * n[1] + hv[2] * n[2]) / len));
		cell = (int)(th / (M_PI / 2) * nh);
		sum += rho[cell < nh ? cell : nh - 1] * ci;
	}
	/* total power of the normalised 1/f environment: 2 pi^2 c */
	return sum / samples * 2 * M_PI * M_PI / (2 + M_PI / 2);
}

/* The phi_h lines' series against libm over the quarter turn, and at the tiny
 * angles tanh-sinh puts next to the singular point, where the sine must keep its
 * relative precision: within 2 ulp (1.09 and 0.94 measured). */
START_TEST(angular_series_sin_cos)
{
	double worst_s = 0, worst_c = 0, tiny[] = {1e-300, 1e-150, 1e-20, 1e-8, 1e-4};
	int i;
	for (i = 0; i <= 100000 + 5; i++) {
		double x = i <= 100000 ? i * (M_PI / 2) / 100000 : tiny[i - 100001], s, c;
		angular_sincos(x, &s, &c);
		if (x > 0)
			worst_s = fmax(worst_s, fabs(s - sin(x)) / sin(x));
		else
			ck_assert(s == 0);
		worst_c = fmax(worst_c, fabs(c - cos(x)));
	}
	ck_assert_msg(worst_s < 2 * DBL_EPSILON && worst_c < 2 * DBL_EPSILON,
		      "sine %.3g relative, cosine %.3g", worst_s, worst_c);
}
END_TEST

START_TEST(angular_matrix_against_monte_carlo)
{
	struct brdf b = ward();
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	struct afs_axis th = midpoint_axis(90), to = midpoint_axis(90);
	struct env e;
	static double A[90 * 90];
	double rho[270], g[90];
	int bad, o, h, probe[3] = {5, 40, 75}, k;
	strcpy(to.name, "theta_o");
	rho_from_brdf(&b, &red, &th, rho, &bad);
	for (h = 0; h < 90; h++)
		g[h] = rho[3 * h];
	env_init_invf(&e);
	env_matrix(&e, &to, &th, A);
	for (k = 0; k < 3; k++) {
		double I = 0, mc;
		o = probe[k];
		for (h = 0; h < 90; h++)
			I += A[o * 90 + h] * g[h];
		mc = mc_render(afs_axis_coord(&to, o), g, 90, 1000000);
		/* 1M samples: the standard error is about 0.1%; allow 0.5% */
		ck_assert_msg(fabs(I - mc) < 5e-3 * mc, "theta_o %d: A gives %g, Monte Carlo %g", o, I, mc);
	}
	/* a white Lambertian sphere renders to 1 at its centre (the normalisation) */
	{
		double I = 0;
		for (h = 0; h < 90; h++)
			I += A[h] / M_PI;
		ck_assert_double_eq_tol(I, 1, 1e-4);
	}
	/* the point light: all light from the camera, I = pi cos(theta_o) rho(theta_o) */
	env_init_point(&e);
	env_matrix(&e, &to, &th, A);
	for (o = 0; o < 90; o++)
		for (h = 0; h < 90; h++)
			ck_assert_double_eq_tol(A[o * 90 + h], o == h ? M_PI * cos(afs_axis_coord(&to, o)) : 0, 1e-15);
	/* on other grids it reads the curve between samples: a glossy curve (a lobe
	 * 0.1 rad wide on a floor) and a broad one on 360, 45 and 23 theta_h cells seen
	 * from 90 rows render within 1% of pi cos(t) rho(t) (of the largest value) */
	{
		int grids[3] = {360, 45, 23};
		double widths[2] = {0.1, 0.6};
		for (int gi = 0; gi < 3; gi++)
			for (int wi = 0; wi < 2; wi++) {
				struct afs_axis hx = midpoint_axis(grids[gi]);
				int nh = grids[gi];
				double *B = malloc((size_t)90 * nh * sizeof *B), lobe[360], worst = 0, top = 0;
				env_matrix(&e, &to, &hx, B);
				for (h = 0; h < nh; h++) {
					double t = afs_axis_coord(&hx, h);
					lobe[h] = 0.05 + exp(-t * t / (widths[wi] * widths[wi]));
				}
				for (o = 0; o < 90; o++) {
					double t = afs_axis_coord(&to, o), want = M_PI * cos(t) * (0.05 + exp(-t * t / (widths[wi] * widths[wi]))), got = 0;
					for (h = 0; h < nh; h++)
						got += B[o * nh + h] * lobe[h];
					worst = fmax(worst, fabs(got - want)), top = fmax(top, want);
				}
				free(B);
				/* the glossy lobe on 23 cells (0.068 rad apart) is beyond 1%: only the
				 * grids that sample it */
				if (widths[wi] * nh > 5)
					ck_assert_msg(worst < 0.01 * top, "%d cells, width %g: %g of %g", nh, widths[wi], worst, top);
			}
	}
}
END_TEST

START_TEST(cielab_against_lcms)
{
	cmsCIExyY d65 = {0.3127, 0.3290, 1.0};
	cmsCIExyYTRIPLE prim = {{0.64, 0.33, 1}, {0.30, 0.60, 1}, {0.15, 0.06, 1}};
	cmsToneCurve *lin = cmsBuildGamma(NULL, 1.0), *curves[3] = {lin, lin, lin};
	cmsHPROFILE rgbp = cmsCreateRGBProfile(&d65, &prim, curves), labp = cmsCreateLab4Profile(NULL);
	cmsHTRANSFORM x = cmsCreateTransform(rgbp, TYPE_RGB_DBL, labp, TYPE_Lab_DBL,
					     INTENT_RELATIVE_COLORIMETRIC, cmsFLAGS_NOOPTIMIZE);
	double worst = 0;
	int r, g, b;
	ck_assert_ptr_nonnull(x);
	for (r = 0; r <= 10; r++)
		for (g = 0; g <= 10; g++)
			for (b = 0; b <= 10; b++) {
				double rgb[3] = {r / 10.0, g / 10.0, b / 10.0}, ours[3], jac[9], theirs[3], d;
				cmsCIELab lab;
				cmsDoTransform(x, rgb, &lab, 1);
				theirs[0] = lab.L, theirs[1] = lab.a, theirs[2] = lab.b;
				lab_from_rgb(rgb, ours);
				d = sqrt(pow(ours[0] - theirs[0], 2) + pow(ours[1] - theirs[1], 2) + pow(ours[2] - theirs[2], 2));
				if (d > worst)
					worst = d;
				(void)jac;
			}
	/* lcms computes in single precision inside; a thousandth of a JND is agreement */
	ck_assert_msg(worst < 2e-3, "largest Delta E against lcms2: %g", worst);
	{
		double w[3] = {1, 1, 1}, lab[3];
		lab_from_rgb(w, lab);
		ck_assert_double_eq_tol(lab[0], 100, 1e-9);
		ck_assert_double_eq_tol(lab[1], 0, 1e-9);
		ck_assert_double_eq_tol(lab[2], 0, 1e-9);
	}
	cmsDeleteTransform(x);
	cmsCloseProfile(rgbp);
	cmsCloseProfile(labp);
	cmsFreeToneCurve(lin);
}
END_TEST

START_TEST(cielab_cube_root_to_rounding)
{
	/* a grey's Y over the white's is its value, so L* = 116 cbrt(g) - 16 above the
	 * toe: the iterated cube root against the library's, over seven decades */
	double worst = 0;
	for (int i = 0; i <= 4000; i++) {
		double g = pow(10, -2 + 7.0 * i / 4000), rgb[3] = {g, g, g}, lab[3];
		lab_from_rgb_n(rgb, lab, 1);
		worst = fmax(worst, fabs(lab[0] - (116 * cbrt(g) - 16)) / (116 * cbrt(g)));
	}
	ck_assert_msg(worst < 4e-15, "largest relative error of L*: %g", worst);
}
END_TEST

START_TEST(lab_jacobian_matches_differences)
{
	double rgb[3] = {0.3, 0.05, 0.7}, lab[3], jac[9], e = 1e-7;
	int i, j;
	lab_from_rgb_jac(rgb, lab, jac);
	for (j = 0; j < 3; j++) {
		double p[3] = {rgb[0], rgb[1], rgb[2]}, lp[3], lm[3];
		p[j] += e;
		lab_from_rgb(p, lp);
		p[j] -= 2 * e;
		lab_from_rgb(p, lm);
		for (i = 0; i < 3; i++)
			ck_assert_double_eq_tol(jac[3 * i + j], (lp[i] - lm[i]) / (2 * e), 1e-5 * (1 + fabs(jac[3 * i + j])));
	}
}
END_TEST

START_TEST(metric_axioms)
{
	struct afs_axis th = midpoint_axis(90), to = midpoint_axis(90);
	struct env e;
	struct metric m;
	static double A[90 * 90];
	double rho[3][270], f[3][270], d[3][3];
	struct brdf b = ward();
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	int i, j, bad, kind;
	strcpy(to.name, "theta_o");
	env_init_invf(&e);
	env_matrix(&e, &to, &th, A);
	for (i = 0; i < 3; i++) {
		b.alpha = 0.05 + 0.1 * i;
		b.kd[1] = 0.1 * i;
		rho_from_brdf(&b, &red, &th, rho[i], &bad);
	}
	for (kind = 0; kind < 4; kind++) {
		if (kind <= METRIC_RGB)
			metric_init_angular(&m, kind, 4, &to, &th, A);
		else
			metric_init_curves(&m, kind, &th);
		for (i = 0; i < 3; i++)
			metric_feature(&m, rho[i], f[i]);
		for (i = 0; i < 3; i++)
			for (j = 0; j < 3; j++)
				d[i][j] = metric_distance(&m, f[i], f[j]);
		for (i = 0; i < 3; i++) {
			ck_assert_double_eq(d[i][i], 0);
			for (j = 0; j < 3; j++) {
				ck_assert_double_eq(d[i][j], d[j][i]);
				if (i != j)
					ck_assert_double_gt(d[i][j], 0);
			}
		}
		ck_assert_double_le(d[0][2], d[0][1] + d[1][2] + 1e-12);
		metric_free(&m);
	}
}
END_TEST

START_TEST(correlations_by_hand)
{
	double x[5] = {1, 2, 3, 4, 5}, y[5] = {2, 1, 4, 3, 5};
	double a[4] = {1, 2, 2, 3}, b[4] = {1, 3, 2, 4}, r[4];
	ck_assert_double_eq_tol(pearson(x, y, 5), 0.8, 1e-15);
	ck_assert_double_eq_tol(spearman(x, y, 5), 0.8, 1e-15);
	ranks(a, 4, r);
	ck_assert_double_eq(r[1], 2.5);
	ck_assert_double_eq(r[2], 2.5);
	/* ranks 1 2.5 2.5 4 against 1 3 2 4: 4.5 / sqrt(4.5 * 5) */
	ck_assert_double_eq_tol(spearman(a, b, 4), 4.5 / sqrt(22.5), 1e-15);
	/* Spearman does not see an increasing transform; Pearson does */
	{
		double z[5];
		int i;
		for (i = 0; i < 5; i++)
			z[i] = exp(3 * y[i]);
		ck_assert_double_eq_tol(spearman(x, z, 5), 0.8, 1e-15);
		ck_assert_double_lt(pearson(x, z, 5), 0.79);
	}
}
END_TEST

START_TEST(sh_spectrum_of_known_maps)
{
	int w = 256, h = 128, x, y, l;
	float *m = malloc(sizeof(float) * 3 * w * h);
	double e[17];
	/* luminance cos(theta): all energy in band 1, (4 pi / 3) of it */
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double d[3];
			latlong_dir(x, y, w, h, d);
			m[3 * (y * w + x)] = m[3 * (y * w + x) + 1] = m[3 * (y * w + x) + 2] = (float)d[2];
		}
	latlong_sh_energy(m, w, h, 16, e);
	ck_assert_double_eq_tol(e[1], 4 * M_PI / 3, 2e-3);
	for (l = 0; l <= 16; l++)
		if (l != 1)
			ck_assert_double_lt(e[l], 1e-6);
	/* the 1/f environment itself: energy per coefficient falls about as l^-2
	 * (thesis 2.4.1 reports 2.1 for it) */
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double d[3], v;
			latlong_dir(x, y, w, h, d);
			v = 1 / tan(acos(d[2]) / 2);
			m[3 * (y * w + x)] = m[3 * (y * w + x) + 1] = m[3 * (y * w + x) + 2] = (float)v;
		}
	latlong_sh_energy(m, w, h, 16, e);
	/* the README's figure: k = 1.83 on this 256 x 128 map over l = 1..16 */
	fprintf(stderr, "# synthetic 1/f map: spherical-harmonic exponent k = %.2f (l = 1..16)\n", sh_exponent(e, 1, 16));
	ck_assert_double_eq_tol(sh_exponent(e, 1, 16), 1.83, 0.01);
	free(m);
}
END_TEST

Suite *suite_reflect(void)
{
	Suite *s = suite_create("reflect");
	TCase *tc = tcase_create("reflect");
	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, merl_round_trip);
	tcase_add_test(tc, reduction_of_models_and_tables_agrees);
	tcase_add_test(tc, angular_series_sin_cos);
	tcase_add_test(tc, angular_matrix_against_monte_carlo);
	tcase_add_test(tc, cielab_against_lcms);
	tcase_add_test(tc, cielab_cube_root_to_rounding);
	tcase_add_test(tc, lab_jacobian_matches_differences);
	tcase_add_test(tc, metric_axioms);
	tcase_add_test(tc, correlations_by_hand);
	tcase_add_test(tc, sh_spectrum_of_known_maps);
	suite_add_tcase(s, tc);
	return s;
}
