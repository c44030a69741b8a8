/* fibre_print.c: from grown fibres to what a multi-material printer takes (thesis
 * 4.3.2, 4.4.5): hexagonal sections with the cladding gap, kept inside the display
 * solid's walls, the closed core tubes (thinned where they cross) under a triangle
 * budget, and the cladding as the solid minus the cores. */
#include <math.h>
#include <string.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "correlation.h"
#include "fibre.h"
#include "util.h"

static double since(const struct timespec *t0)
{
	struct timespec t1;
	clock_gettime(CLOCK_MONOTONIC, &t1);
	return t1.tv_sec - t0->tv_sec + 1e-9 * (t1.tv_nsec - t0->tv_nsec);
}

/* The printed sections narrower than res: how many, the thinnest and where. A
 * collapsed section (core 0: neighbours nearer than the gap) counts: its fibre is
 * cut there, and a gap wider than the spacing collapses every section. */
static long narrow_sections(const struct fibre *fib, int nf, double res, double *thinnest, double at[3])
{
	long n = 0;
	*thinnest = INFINITY;
	for (int i = 0; i < nf; i++)
		for (int k = 0; fibre_printed(&fib[i]) && k < fib[i].n; k++)
			if (fib[i].core[k] < res) {
				n++;
				if (fib[i].core[k] < *thinnest)
					*thinnest = fib[i].core[k], memcpy(at, fib[i].p + 3 * k, 3 * sizeof *at);
			}
	return n;
}

static int narrow_refused(long n, double res, double thinnest, const double at[3], const char *where, char *err,
                          size_t errlen)
{
	snprintf(err, errlen, "%ld %s narrower than the printer's resolution of %g mm %s (the thinnest %.3g mm, at "
	         "(%.2f, %.2f, %.2f) mm): fewer --fibres, a smaller --gap, or --allow-narrow to print %s anyway", n,
	         n == 1 ? "section is" : "sections are", res, where, thinnest, at[0], at[1], at[2], n == 1 ? "it" : "them");
	return -1;
}

/* meshing passes with the crossing tests: each after fibres were left out
 * (thinned too narrow, crammed, or still crossing), most of the tests kept from
 * the first; and the passes at most, those after leaving out only what is still
 * too narrow (each leaves one out at least, and a fibre out widens the others) */
enum { PASSES = 5, MAX_PASSES = 40 };

/* Fibres with a section narrower than res left out (left_out CODE), each unless a
 * lattice neighbour went out in this call: of a crammed pair one goes, and the
 * other gets its room when the sections are made again. Returns how many. */
static int leave_out_narrow(struct fibre *fib, int nf, const int *nb, double res, int code, int *count,
                            double first_at[3])
{
	int n = 0;
	for (int i = 0; i < nf; i++) {
		int narrow = 0, near_out = 0;
		for (int k = 0; fibre_printed(&fib[i]) && k < fib[i].n && !narrow; k++)
			narrow = fib[i].core[k] < res;
		if (!narrow)
			continue;
		for (int s = 0; s < 6; s++)
			near_out |= nb[6 * i + s] >= 0 && fib[nb[6 * i + s]].left_out == -code;
		if (near_out)
			continue;
		if ((*count)++ == 0)
			memcpy(first_at, fib[i].hit, 3 * sizeof *first_at);
		fib[i].left_out = -code, n++;
	}
	for (int i = 0; i < nf; i++)
		fib[i].left_out = abs(fib[i].left_out);
	return n;
}

/* 1 when no two of the pushed-out tubes meet; else 0, one fibre of each pair
 * that does left out (fibre_crossing_loser), counted with those still crossing */
static int tubes_apart(struct fibre *fib, int nf, const struct trimesh *tubes, struct fibre_print *pr)
{
	enum { MAX = 4096 };
	int *pairs = xmalloc(2 * MAX * sizeof *pairs), *idx = xmalloc((size_t)(nf > 0 ? nf : 1) * sizeof *idx), nc = 0;
	double at[3];
	/* the tubes are the printed fibres of two sections or more, in order */
	for (int i = 0; i < nf; i++)
		if (fibre_printed(&fib[i]) && fib[i].n >= 2)
			idx[nc++] = i;
	long n = nc == tubes->ntubes ? trimesh_tubes_crossing(tubes, pairs, MAX, at) : 0;
	for (long k = 0; k < n && k < MAX; k++) {
		int i = idx[pairs[2 * k]], j = idx[pairs[2 * k + 1]], o;
		if (!fibre_printed(&fib[i]) || !fibre_printed(&fib[j]))
			continue;   /* one of them is out already */
		o = fibre_crossing_loser(fib, i, j);
		if (pr->crossed_out++ == 0)
			memcpy(pr->crossed_out_at, fib[o].hit, sizeof pr->crossed_out_at);
		fib[o].left_out = 3;
	}
	free(pairs), free(idx);
	return n == 0;
}

int fibre_print_build(const struct fibre_field *F, struct fibre *fib, int nf, const int *ij,
                      const struct fibre_print_opts *o, struct fibre_print *pr, char *err, size_t errlen)
{
	char e2[512];
	double tol = o->tolerance_deg, seg = o->max_segment;
	pr->core_q[0] = pr->core_q[1] = pr->core_q[2] = NAN;
	int *nb = xmalloc((size_t)(nf > 0 ? nf : 1) * 6 * sizeof *nb);
	size_t np = 0, q = 0;
	fibre_neighbours(ij, nf, nb);
	fibre_sections(F, fib, nf, nb, o->gap, NULL);
	if (o->meshes) {
		int *keep = NULL, cap = 0, ncap = 0, have_solid, apart = 0;
		double ext = fmax(o->gap, 0.05), *capp = NULL;
		struct trimesh ext_m = {0}, solid = {0};
		/* the display solid, whose walls the outermost sections must not pass */
		have_solid = display_solid(&F->m, F->zb, &solid, &capp, &ncap, e2, sizeof e2) == 0;
		if (!have_solid && (o->cladding))
			return snprintf(err, errlen, "the display solid: %s", e2), -1;
		double *t0 = xmalloc((size_t)(nf > 0 ? nf : 1) * 3 * sizeof *t0);
		/* later passes test again only the tubes that came out otherwise */
		struct thin_memo *memo = thin_memo_new();
		size_t nout = nf > 0 ? (size_t)nf : 1;
		unsigned char *out = xmalloc(nout);
		for (int i = 0; i < nf; i++)
			memcpy(t0 + 3 * i, fib[i].target, sizeof fib[i].target);
		/* a fibre that thinning leaves too narrow is left out and the rest
		 * meshed again, its neighbours taking its room: a few passes */
		for (int pass = 0, xpass = 0;; pass++) {
			if (pass > 0) {
				fibre_sections(F, fib, nf, nb, o->gap, NULL);
				trimesh_free(&pr->cores), trimesh_free(&ext_m);
				pr->thinned = 0;
			}
			if (have_solid && o->growth && o->uvix)
				pr->inside_walls = fibre_moved_from_walls(F, fib, nf, nb, capp, ncap, o->gap, o->resolution, o->growth,
				                                          o->uvix, o->spacing, t0, o->cladding, &pr->walls);
			else if (have_solid)
				pr->inside_walls = fibre_sections_inside(fib, nf, capp, ncap, o->gap / 2, o->resolution, 0, NULL, NULL,
				                                         NULL);
			for (int round = 0; round < 12; round++) {
				long ntri = 0;
				for (int i = 0; i < nf; i++) {
					if (!fibre_printed(&fib[i]))
						continue;
					if (fib[i].n > cap)
						cap = fib[i].n, keep = xreallocarray(keep, cap, sizeof *keep);
					ntri += 12L * fibre_core_sections(&fib[i], tol * M_PI / 180, seg, keep);
				}
				/* over the budget: coarser sections, twice as tolerant */
				pr->kept = ntri / 12;
				if (!o->max_triangles || ntri <= o->max_triangles)
					break;
				tol *= 2, seg *= 2;
			}
			/* crammed fibres' sections, before thinning: one of each pair out, and
			 * the rest meshed again */
			double thinnest;
			if (!o->allow_narrow && narrow_sections(fib, nf, o->resolution, &thinnest, pr->narrow_at)) {
				if (pass == MAX_PASSES - 1)
					return free(t0), free(out), thin_memo_free(memo),
					       narrow_refused(narrow_sections(fib, nf, o->resolution, &thinnest, pr->narrow_at),
					                      o->resolution, thinnest, pr->narrow_at, "where fibres are crammed", err, errlen);
				leave_out_narrow(fib, nf, nb, o->resolution, 4, &pr->crammed_out, pr->crammed_out_at);
				continue;
			}
			/* thinned where tubes cross: the cores as printed, and (for the
			 * boolean) pushed out through the base and the surface; thinning
			 * one may make the other cross again, so until both are clean */
			struct timespec c0;
			clock_gettime(CLOCK_MONOTONIC, &c0);
			memset(out, 0, nout);
			int rc = fibre_cores_thinned(fib, nf, nb, tol * M_PI / 180, seg, o->cladding ? ext : -1, o->thin, memo,
			                             &pr->cores, &ext_m, &pr->thinned, xpass < PASSES - 1 ? out : NULL, e2,
			                             sizeof e2);
			pr->t_cross += since(&c0);
			xpass++;
			if (rc == -1)
				return free(t0), free(out), thin_memo_free(memo), snprintf(err, errlen, "%s", e2), -1;
			if (rc == -2) {
				/* cores that still cross: one of each pair out, the rest meshed again */
				for (int i = 0; i < nf; i++)
					if (out[i]) {
						if (pr->crossed_out++ == 0)
							memcpy(pr->crossed_out_at, fib[i].hit, sizeof pr->crossed_out_at);
						fib[i].left_out = 3;
					}
				continue;
			}
			if (o->allow_narrow || !narrow_sections(fib, nf, o->resolution, &thinnest, pr->narrow_at)) {
				/* the thinning tested each tube against its lattice neighbours,
				 * but a fibre moved off a wall, or a base layout that bends the
				 * lattice, can bring others near: for the cladding every tube
				 * against every other, one of each pair that meets left out as
				 * for cores still crossing, and the rest meshed again */
				if (o->cladding && xpass < PASSES) {
					/* timed with the boolean, whose own test it was */
					struct timespec a0;
					clock_gettime(CLOCK_MONOTONIC, &a0);
					apart = tubes_apart(fib, nf, &ext_m, pr);
					pr->t_bool += since(&a0);
					if (!apart)
						continue;
				}
				break;
			}
			if (pass == MAX_PASSES - 1)
				return free(t0), free(out), thin_memo_free(memo),
				       narrow_refused(narrow_sections(fib, nf, o->resolution, &thinnest, pr->narrow_at), o->resolution,
				                      thinnest, pr->narrow_at, "where cores crossed and were thinned", err, errlen);
			leave_out_narrow(fib, nf, nb, o->resolution, 2, &pr->thinned_out, pr->thinned_out_at);
		}
		free(t0), free(out);
		thin_memo_free(memo);
		free(keep);
		if (o->max_triangles && pr->cores.nf > o->max_triangles)
			return snprintf(err, errlen, "the cores need %d triangles even at %.0f degrees tolerance: over --max-triangles %ld", pr->cores.nf, tol, o->max_triangles), -1;
		if (o->cladding) {
			/* the cladding: the display solid minus the cores, pushed through
			 * its faces so the cut leaves clean openings */
			int outside = 0;
			for (int i = 0; i < nf; i++)
				outside += fibre_printed(&fib[i]) && !polygon_inside(capp, ncap, fib[i].base[0], fib[i].base[1]);
			if (outside)
				return snprintf(err, errlen, "%d %s outside the display solid's base (the surface's shadow): no cladding "
				        "can hold %s", outside, outside == 1 ? "fibre starts" : "fibres start", outside == 1 ? "it" : "them"), -1;
			struct timespec b0;
			clock_gettime(CLOCK_MONOTONIC, &b0);
			/* ext_m was checked tube by tube against its neighbours above */
			pr->tubes = ext_m.ntubes;
			int flags = TRIMESH_B_CHECKED | (o->corefine ? TRIMESH_COREFINE : 0) | (apart > 0 ? TRIMESH_B_APART : 0);
			if ((pr->joined = trimesh_difference(&solid, &ext_m, flags, &pr->cladding, &pr->ends_cut, e2, sizeof e2)) < 0)
				return snprintf(err, errlen, "the cladding: %s", e2), -1;
			/* a part smaller than one printer voxel is a sliver of the cut, not cladding */
			pr->slivers = trimesh_drop_slivers(&pr->cladding, o->resolution * o->resolution * o->resolution);
			trimesh_canonical(&pr->cladding);
			pr->t_bool += since(&b0);
			trimesh_free(&ext_m);
		}
		trimesh_free(&solid);
		free(capp);
	}
	free(nb);
	/* sections whose neighbours were nearer than the gap, after any move */
	for (int i = 0; i < nf; i++)
		for (int k = 0; fib[i].core && k < fib[i].n; k++)
			pr->collapsed += fib[i].core[k] == 0;
	/* the width distribution, after any thinning */
	for (int i = 0; i < nf; i++)
		if (fibre_printed(&fib[i]))
			np += fib[i].n, pr->printed++;
	double *cw = xmalloc((np + 1) * sizeof *cw);
	for (int i = 0; i < nf; i++) {
		if (fib[i].core)
			fib[i].min_core = INFINITY;
		for (int k = 0; fibre_printed(&fib[i]) && k < fib[i].n; k++)
			cw[q++] = fib[i].core[k], fib[i].min_core = fmin(fib[i].min_core, fib[i].core[k]);
	}
	pr->core_q[0] = stats_quantile(cw, q, 0), pr->core_q[1] = stats_quantile(cw, q, 0.5), pr->core_q[2] = stats_quantile(cw, q, 1);
	double thinnest;
	pr->below_resolution = narrow_sections(fib, nf, o->resolution, &thinnest, pr->narrow_at);
	free(cw);
	return 0;
}
