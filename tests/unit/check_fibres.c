/* check_fibres.c: the base's printability checks (lib/fibres/fibre_base.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "unit.h"

/* a 20 mm square base, u = x/20 and v = y/20, plus a bump of `a` on u's radial
 * function k (whose centre is (cx, cy)); 10 x 10 connected fibres 2 mm apart */
static void base(struct fibre_field *F, struct fibre *fib, int *ij, double a, int k, double *cx, double *cy)
{
	double lo[2] = {0, 0}, hi[2] = {20, 20};
	memset(F, 0, sizeof *F);
	tps_init(&F->tps, lo, hi);
	F->alpha[0][TPS_N * TPS_N] = F->alpha[1][TPS_N * TPS_N] = 0.5;
	F->alpha[0][TPS_N * TPS_N + 1] = F->alpha[1][TPS_N * TPS_N + 2] = F->tps.L / 20;
	F->alpha[0][k] = a;
	*cx = F->tps.c[k][0], *cy = F->tps.c[k][1];
	for (int j = 0; j < 10; j++)
		for (int i = 0; i < 10; i++) {
			struct fibre *f = &fib[10 * j + i];
			memset(f, 0, sizeof *f);
			f->connected = f->started = 1;
			f->base[0] = 1 + 2 * i, f->base[1] = 1 + 2 * j;
			ij[2 * (10 * j + i)] = i, ij[2 * (10 * j + i) + 1] = j;
		}
}

START_TEST(base_folds_found_where_they_are)
{
	struct fibre_field F;
	struct fibre fib[100];
	struct base_check b;
	int ij[200], k = TPS_N + 1;   /* a control point inside the square */
	double cx, cy;
	base(&F, fib, ij, 0, k, &cx, &cy);
	fibre_base_check(&F, fib, 100, ij, 1.5, &b);
	ck_assert_int_eq(b.fold_cells, 0);
	ck_assert_int_eq(b.crammed, 0);
	ck_assert_double_eq_tol(b.min_spacing, 2, 1e-12);
	/* u_x = 1/20 + a dh/dx, and dh/dx (the radial function) reaches -0.0158 at
	 * most: a = 3 leaves the base one-to-one, a = 4 folds it, and where the fold
	 * is worst the Jacobian, from u's own differences here, is negative */
	base(&F, fib, ij, 3, k, &cx, &cy);
	fibre_base_check(&F, fib, 100, ij, 1.5, &b);
	ck_assert_int_eq(b.fold_cells, 0);
	base(&F, fib, ij, 4, k, &cx, &cy);
	fibre_base_check(&F, fib, 100, ij, 1.5, &b);
	ck_assert(b.fold_cells > 0);
	ck_assert(b.folded_mm2 > 1 && b.folded_mm2 < 100);
	/* worst on the radial function's steepest descent, e^-1.5 L to the right */
	ck_assert(fabs(b.fold_at[0] - cx - exp(-1.5) * F.tps.L) < 1);
	ck_assert(fabs(b.fold_at[1] - cy) < 1);
	{
		double h[TPS_COEF], e = 1e-4, ux, x = b.fold_at[0], y = b.fold_at[1], u[2];
		for (int s2 = 0; s2 < 2; s2++) {
			tps_basis(&F.tps, x + (s2 ? e : -e), y, h);
			u[s2] = 0;
			for (int q = 0; q < TPS_COEF; q++)
				u[s2] += F.alpha[0][q] * h[q];
		}
		ux = (u[1] - u[0]) / (2 * e);
		ck_assert(ux < 0);          /* v_y = 1/20 and u_y v_x = 0 there: det < 0 */
	}
	/* fibres 2 mm apart are crammed for a gap plus core of 2.5 mm, every one */
	base(&F, fib, ij, 0, k, &cx, &cy);
	fibre_base_check(&F, fib, 100, ij, 2.5, &b);
	ck_assert_int_eq(b.crammed, 100);
	/* as printed: a fibre left out is not counted, and its neighbours still
	 * have others 2 mm away */
	fib[0].left_out = 1;
	fibre_base_spacing(fib, 100, ij, 2.5, &b);
	ck_assert_int_eq(b.crammed, 99);
	ck_assert_double_eq_tol(b.min_spacing, 2, 1e-12);
	fibre_base_spacing(fib, 100, ij, 1.5, &b);
	ck_assert_int_eq(b.crammed, 0);
}
END_TEST

/* a unit cube (12 faces, outward) beside a zero-volume sliver: one triangle
 * and the same triangle reversed, on vertices of its own */
START_TEST(slivers_dropped_body_kept)
{
	static const double v[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1,
	                           5, 5, 5, 5.1, 5, 5, 5, 5.1, 5};
	static const int f[] = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5,
	                        2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7, 8, 9, 10, 8, 10, 9};
	struct trimesh m = {0};
	m.nv = 11, m.nf = 14;
	m.v = malloc(sizeof v), m.f = malloc(sizeof f);
	memcpy(m.v, v, sizeof v), memcpy(m.f, f, sizeof f);
	ck_assert_int_eq(trimesh_drop_slivers(&m, 1e-4), 1);
	ck_assert_int_eq(m.nf, 12);
	ck_assert_int_eq(m.nv, 8);
	for (int k = 0; k < 36; k++)
		ck_assert_int_eq(m.f[k], f[k]);
	ck_assert_int_eq(trimesh_drop_slivers(&m, 1e-4), 0);
	/* a threshold above the cube's volume takes the cube too */
	ck_assert_int_eq(trimesh_drop_slivers(&m, 2), 1);
	ck_assert_int_eq(m.nf, 0);
	trimesh_free(&m);
}
END_TEST

/* a cube [0, 10]^3, outward */
static void cube(struct trimesh *m)
{
	static const double v[] = {0, 0, 0, 10, 0, 0, 10, 10, 0, 0, 10, 0, 0, 0, 10, 10, 0, 10, 10, 10, 10, 0, 10, 10};
	static const int f[] = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5,
	                        2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
	memset(m, 0, sizeof *m);
	m->nv = 8, m->nf = 12;
	m->v = malloc(sizeof v), m->f = malloc(sizeof f);
	memcpy(m->v, v, sizeof v), memcpy(m->f, f, sizeof f);
}

/* a fibre through (x[j], y[j], z[j]) for the eight z from -0.5 to 10.5 (from 10.5
 * down when down), with hexagonal sections of radius 0.3 in horizontal planes,
 * appended to m as a tube */
static const double tube_z[8] = {-0.5, 0.5, 2, 4, 6, 8, 9.5, 10.5};
static void tube_through(struct trimesh *m, const double *x, const double *y, int down)
{
	double p[24], sec[8 * 18], turn = down ? -1 : 1;
	int keep[8];
	struct fibre f = {.n = 8, .p = p, .sec = sec};
	for (int j = 0; j < 8; j++) {
		keep[j] = j;
		p[3 * j] = x[j], p[3 * j + 1] = y[j], p[3 * j + 2] = down ? 10 - tube_z[j] : tube_z[j];
		for (int k = 0; k < 6; k++) {
			sec[18 * j + 3 * k] = p[3 * j] + 0.3 * cos(k * M_PI / 3);
			sec[18 * j + 3 * k + 1] = p[3 * j + 1] + 0.3 * turn * sin(k * M_PI / 3);
			sec[18 * j + 3 * k + 2] = p[3 * j + 2];
		}
	}
	fibre_core_mesh(&f, keep, 8, 0.2, m);
	m->tube_nk = realloc(m->tube_nk, (m->ntubes + 1) * sizeof *m->tube_nk);
	m->tube_nk[m->ntubes++] = 8;
}

/* a straight one from (x0, y0, -0.5) to (x1, y1, 10.5) */
static void tube(struct trimesh *m, double x0, double y0, double x1, double y1)
{
	double x[8], y[8];
	for (int j = 0; j < 8; j++) {
		double t = (tube_z[j] + 0.5) / 11;
		x[j] = x0 + t * (x1 - x0), y[j] = y0 + t * (y1 - y0);
	}
	tube_through(m, x, y, 0);
}

/* What the whole boolean of a minus b's tubes gives: the corefinement with the
 * middles kept out (--corefine) exactly; the openings cut directly the same
 * triangles, their corners the same points up to the last bits (the cut constructs
 * them in doubles, CGAL exactly and then rounds). */
static void same_as_whole(const struct trimesh *a, struct trimesh *b, int split, int cut_ends)
{
	struct trimesh whole, core, fast;
	char err[256];
	int cut, nt = b->ntubes, *nk = b->tube_nk;
	b->ntubes = 0, b->tube_nk = NULL;
	ck_assert_int_eq(trimesh_difference(a, b, TRIMESH_B_CHECKED, &whole, &cut, err, sizeof err), 0);
	ck_assert_int_eq(cut, 0);
	b->ntubes = nt, b->tube_nk = nk;
	trimesh_canonical(&whole);
	/* 12 cube faces cut into openings, and the tubes' walls inside */
	ck_assert_int_gt(whole.nf, nt * 12 * 5);
	ck_assert_int_eq(trimesh_difference(a, b, TRIMESH_B_CHECKED | TRIMESH_COREFINE, &core, &cut, err, sizeof err), split);
	ck_assert_int_eq(cut, 0);
	trimesh_canonical(&core);
	ck_assert_int_eq(core.nv, whole.nv);
	ck_assert_int_eq(core.nf, whole.nf);
	ck_assert(!memcmp(core.v, whole.v, 3 * sizeof *core.v * core.nv));
	ck_assert(!memcmp(core.f, whole.f, 3 * sizeof *core.f * core.nf));
	trimesh_free(&core);
	ck_assert_int_eq(trimesh_difference(a, b, TRIMESH_B_CHECKED, &fast, &cut, err, sizeof err), nt);
	ck_assert_int_eq(cut, cut_ends);
	trimesh_canonical(&fast);
	ck_assert_int_eq(fast.nv, whole.nv);
	ck_assert_int_eq(fast.nf, whole.nf);
	int *to = malloc(sizeof *to * fast.nv);
	for (int i = 0; i < fast.nv; i++) {
		double best = INFINITY;
		for (int j = 0; j < whole.nv; j++) {
			double d = 0;
			for (int c = 0; c < 3; c++)
				d = fmax(d, fabs(fast.v[3 * i + c] - whole.v[3 * j + c]));
			if (d < best)
				best = d, to[i] = j;
		}
		ck_assert_msg(best < 1e-13, "corner %d is %g from the nearest", i, best);
	}
	for (int i = 0; i < 3 * fast.nf; i++)
		fast.f[i] = to[fast.f[i]];
	free(to);
	memcpy(fast.v, whole.v, 3 * sizeof *fast.v * fast.nv);
	trimesh_canonical(&fast);
	ck_assert(!memcmp(fast.f, whole.f, 3 * sizeof *fast.f * fast.nf));
	trimesh_free(&fast), trimesh_free(&whole);
}

/* The cladding boolean's short cuts (the tubes' middles kept out of the
 * corefinement, the openings cut directly) give the mesh the whole boolean gives,
 * and still find cores that cross where they do not cut. */
START_TEST(cladding_middles_joined_as_whole)
{
	struct trimesh a, b = {0}, out;
	char err[256];
	int cut;
	cube(&a);
	/* the base ends cut the bottom, the surface ends the top: two corefinements */
	tube(&b, 2, 2, 2.5, 2), tube(&b, 5, 5, 5, 6), tube(&b, 8, 3, 7, 4);
	same_as_whole(&a, &b, 3, 6);
	/* a tube laid from the top down: its base end cuts the top face's triangle
	 * that another tube's surface end cuts; one corefinement */
	struct trimesh c = {0};
	tube(&c, 6, 3, 6, 3);
	tube_through(&c, (double[8]){8, 8, 8, 8, 8, 8, 8, 8}, (double[8]){2, 2, 2, 2, 2, 2, 2, 2}, 1);
	same_as_whole(&a, &c, 2, 4);
	trimesh_free(&c);
	/* a fourth tube through the second one's middle, inside the cube */
	tube(&b, 4, 5.5, 6, 5.5);
	ck_assert_int_eq(trimesh_difference(&a, &b, TRIMESH_B_CHECKED, &out, &cut, err, sizeof err), -1);
	double x, y, zz;
	ck_assert_msg(sscanf(err, "the fibre cores cross near (%lf, %lf, %lf)", &x, &y, &zz) == 3, "%s", err);
	ck_assert_msg(fabs(x - 5) < 1 && fabs(y - 5.5) < 1 && zz > 0.5 && zz < 9.5, "%s", err);
	trimesh_free(&a), trimesh_free(&b);
}
END_TEST

/* two fibres along z from 0 to 10, lattice neighbours, hexagons of radius 0.3 in
 * horizontal planes: the first at x = y = 0, the second from x = -1 to 1 at y = dy */
static void crossing_pair(struct fibre *fib, double dy)
{
	for (int i = 0; i < 2; i++) {
		struct fibre *f = &fib[i];
		f->n = 8, f->connected = f->started = 1, f->left_out = 0;
		for (int j = 0; j < 8; j++) {
			double z = 10.0 * j / 7, x = i ? -1 + 2 * z / 10 : 0, y = i ? dy : 0;
			f->p[3 * j] = x, f->p[3 * j + 1] = y, f->p[3 * j + 2] = z;
			f->core[j] = 0.3 * sqrt(3);
			for (int k = 0; k < 6; k++) {
				f->sec[18 * j + 3 * k] = x + 0.3 * cos(k * M_PI / 3);
				f->sec[18 * j + 3 * k + 1] = y + 0.3 * sin(k * M_PI / 3);
				f->sec[18 * j + 3 * k + 2] = z;
			}
		}
	}
}

/* The thinning's memo of a first meshing pass: reused for tubes that come out as
 * they were, never for one that moved. */
START_TEST(thinning_memo_only_for_unchanged_tubes)
{
	double p[2][24], sec[2][8 * 18], core[2][8];
	struct fibre fib[2] = {{.p = p[0], .sec = sec[0], .core = core[0]}, {.p = p[1], .sec = sec[1], .core = core[1]}};
	int nb[12] = {1, -1, -1, -1, -1, -1, 0, -1, -1, -1, -1, -1};
	struct trimesh first = {0}, m = {0}, none = {0};
	struct thin_memo *memo = thin_memo_new();
	char err[256];
	long shrunk = 0, again = 0;
	/* axes 0.4 apart where they pass: two rounds of 0.8 part them */
	crossing_pair(fib, 0.4);
	ck_assert_int_eq(fibre_cores_thinned(fib, 2, nb, 0.1, 100, -1, 1, memo, &first, &none, &shrunk, NULL, err, sizeof err), 0);
	ck_assert_int_gt(shrunk, 0);
	/* the second moved away: nothing crosses, though the memo says these two did */
	crossing_pair(fib, 10);
	ck_assert_int_eq(fibre_cores_thinned(fib, 2, nb, 0.1, 100, -1, 1, memo, &m, &none, &again, NULL, err, sizeof err), 0);
	ck_assert_int_eq(again, 0);
	trimesh_free(&m);
	/* both as in the first pass: the memo's crossings, the same thinning */
	crossing_pair(fib, 0.4);
	again = 0;
	ck_assert_int_eq(fibre_cores_thinned(fib, 2, nb, 0.1, 100, -1, 1, memo, &m, &none, &again, NULL, err, sizeof err), 0);
	ck_assert_int_eq(again, shrunk);
	ck_assert_int_eq(m.nv, first.nv);
	ck_assert(!memcmp(m.v, first.v, 3 * sizeof *m.v * m.nv));
	trimesh_free(&m), trimesh_free(&first);
	thin_memo_free(memo);
}
END_TEST

Suite *suite_fibres(void)
{
	Suite *s = suite_create("fibres");
	TCase *tc = tcase_create("core");
	tcase_add_test(tc, base_folds_found_where_they_are);
	tcase_add_test(tc, slivers_dropped_body_kept);
	tcase_add_test(tc, cladding_middles_joined_as_whole);
	tcase_add_test(tc, thinning_memo_only_for_unchanged_tubes);
	suite_add_tcase(s, tc);
	return s;
}
