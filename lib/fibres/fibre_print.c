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
 * other gets its room when the sections are made again. *count adds them;
 * first_at gets the first one's place. */
static void leave_out_narrow(struct fibre *fib, int nf, const int *nb, double res, int code, int *count,
                             double first_at[3])
{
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
		fib[i].left_out = -code;
	}
	for (int i = 0; i < nf; i++)
		fib[i].left_out = abs(fib[i].left_out);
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

/* A refusal of the sections still narrower than the resolution after the passes. */
static int narrow_refusal(const struct fibre *fib, int nf, double res, double at[3], const char *where, char *err,
                          size_t errlen)
{
	double thinnest;
	long n = narrow_sections(fib, nf, res, &thinnest, at);
	return narrow_refused(n, res, thinnest, at, where, err, errlen);
}

/* The meshing's state across its passes. */
struct meshing {
	const struct fibre_field *F;
	struct fibre *fib;
	int nf;
	const int *nb;
	const struct fibre_print_opts *o;
	struct fibre_print *pr;
	double tol_deg, seg, ext;
	double *t0;                  /* each fibre's target before any move off the walls */
	struct thin_memo *memo;      /* later passes test again only the tubes that came out otherwise */
	unsigned char *out;          /* fibres to leave out, flagged by the crossing tests */
	struct trimesh ext_m, solid; /* the cores pushed out, for the boolean; the display solid */
	double *capp;                /* the solid's base outline */
	int ncap, have_solid, *keep, cap, apart;
};

/* Sections made again after a pass left fibres out, kept inside the walls, and
 * coarsened until the cores fit the triangle budget. */
static void pass_sections(struct meshing *ms, int pass)
{
	const struct fibre_print_opts *o = ms->o;
	struct fibre *fib = ms->fib;
	struct fibre_print *pr = ms->pr;
	if (pass > 0) {
		fibre_sections(ms->F, fib, ms->nf, ms->nb, o->gap, NULL);
		trimesh_free(&pr->cores), trimesh_free(&ms->ext_m);
		pr->thinned = 0;
	}
	if (ms->have_solid && o->growth && o->uvix)
		pr->inside_walls = fibre_moved_from_walls(&(struct wall_job){.F = ms->F, .fib = fib, .nf = ms->nf,
		                                          .nb = ms->nb, .poly_mm = ms->capp, .npoly = ms->ncap,
		                                          .gap_mm = o->gap, .res_mm = o->resolution, .g = o->growth,
		                                          .ix = o->uvix, .spacing = o->spacing, .t0 = ms->t0,
		                                          .shadow = o->cladding}, &pr->walls);
	else if (ms->have_solid)
		pr->inside_walls = fibre_sections_inside(fib, ms->nf, ms->capp, ms->ncap, o->gap / 2, o->resolution, 0, NULL,
		                                         NULL, NULL);
	for (int round = 0; round < 12; round++) {
		long ntri = 0;
		for (int i = 0; i < ms->nf; i++) {
			if (!fibre_printed(&fib[i]))
				continue;
			if (fib[i].n > ms->cap)
				ms->cap = fib[i].n, ms->keep = xreallocarray(ms->keep, ms->cap, sizeof *ms->keep);
			ntri += 12L * fibre_core_sections(&fib[i], ms->tol_deg * M_PI / 180, ms->seg, ms->keep);
		}
		/* over the budget: coarser sections, twice as tolerant */
		pr->kept = ntri / 12;
		if (!o->max_triangles || ntri <= o->max_triangles)
			break;
		ms->tol_deg *= 2, ms->seg *= 2;
	}
}

/* One meshing pass after the sections: 0 when the cores are done, 1 for another
 * pass (fibres were left out), -1 refused. Crammed sections first (one of each
 * pair out); then the cores thinned where tubes cross, as printed and pushed out
 * through the base and the surface (thinning one may make the other cross again,
 * so until both are clean); then what thinning left too narrow. */
static int mesh_pass(struct meshing *ms, int pass, int *xpass, char *err, size_t errlen)
{
	const struct fibre_print_opts *o = ms->o;
	struct fibre *fib = ms->fib;
	struct fibre_print *pr = ms->pr;
	int nf = ms->nf, rc;
	double thinnest;
	char e2[512];
	struct timespec c0;
	if (!o->allow_narrow && narrow_sections(fib, nf, o->resolution, &thinnest, pr->narrow_at)) {
		if (pass == MAX_PASSES - 1)
			return narrow_refusal(fib, nf, o->resolution, pr->narrow_at, "where fibres are crammed", err, errlen);
		leave_out_narrow(fib, nf, ms->nb, o->resolution, 4, &pr->crammed_out, pr->crammed_out_at);
		return 1;
	}
	clock_gettime(CLOCK_MONOTONIC, &c0);
	memset(ms->out, 0, nf > 0 ? (size_t)nf : 1);
	rc = fibre_cores_thinned(fib, nf, ms->nb, ms->tol_deg * M_PI / 180, ms->seg, o->cladding ? ms->ext : -1, o->thin,
	                         ms->memo, &pr->cores, &ms->ext_m, &pr->thinned, *xpass < PASSES - 1 ? ms->out : NULL, e2,
	                         sizeof e2);
	pr->t_cross += since(&c0);
	++*xpass;
	if (rc == -1)
		return snprintf(err, errlen, "%s", e2), -1;
	if (rc == -2) {
		/* cores that still cross: one of each pair out, the rest meshed again */
		for (int i = 0; i < nf; i++)
			if (ms->out[i]) {
				if (pr->crossed_out++ == 0)
					memcpy(pr->crossed_out_at, fib[i].hit, sizeof pr->crossed_out_at);
				fib[i].left_out = 3;
			}
		return 1;
	}
	if (o->allow_narrow || !narrow_sections(fib, nf, o->resolution, &thinnest, pr->narrow_at)) {
		/* the thinning tested each tube against its lattice neighbours, but a fibre
		 * moved off a wall, or a base layout that bends the lattice, can bring
		 * others near: for the cladding every tube against every other, one of
		 * each pair that meets left out as for cores still crossing, and the rest
		 * meshed again */
		if (o->cladding && *xpass < PASSES) {
			/* timed with the boolean, whose own test it was */
			struct timespec a0;
			clock_gettime(CLOCK_MONOTONIC, &a0);
			ms->apart = tubes_apart(fib, nf, &ms->ext_m, pr);
			pr->t_bool += since(&a0);
			return !ms->apart;
		}
		return 0;
	}
	if (pass == MAX_PASSES - 1)
		return narrow_refusal(fib, nf, o->resolution, pr->narrow_at, "where cores crossed and were thinned", err,
		                      errlen);
	leave_out_narrow(fib, nf, ms->nb, o->resolution, 2, &pr->thinned_out, pr->thinned_out_at);
	return 1;
}

/* The cladding: the display solid minus the cores, pushed through its faces so
 * the cut leaves clean openings. */
static int clad(struct meshing *ms, char *err, size_t errlen)
{
	const struct fibre_print_opts *o = ms->o;
	struct fibre_print *pr = ms->pr;
	int outside = 0, flags;
	char e2[512];
	struct timespec b0;
	for (int i = 0; i < ms->nf; i++)
		outside += fibre_printed(&ms->fib[i]) && !polygon_inside(ms->capp, ms->ncap, ms->fib[i].base[0],
		                                                         ms->fib[i].base[1]);
	if (outside)
		return snprintf(err, errlen, "%d %s outside the display solid's base (the surface's shadow): no cladding "
		                "can hold %s", outside, outside == 1 ? "fibre starts" : "fibres start",
		                outside == 1 ? "it" : "them"), -1;
	clock_gettime(CLOCK_MONOTONIC, &b0);
	/* ext_m was checked tube by tube against its neighbours above */
	pr->tubes = ms->ext_m.ntubes;
	flags = TRIMESH_B_CHECKED | (o->corefine ? TRIMESH_COREFINE : 0) | (ms->apart > 0 ? TRIMESH_B_APART : 0);
	if ((pr->joined = trimesh_difference(&ms->solid, &ms->ext_m, flags, &pr->cladding, &pr->ends_cut, e2,
	                                     sizeof e2)) < 0)
		return snprintf(err, errlen, "the cladding: %s", e2), -1;
	/* a part smaller than one printer voxel is a sliver of the cut, not cladding */
	pr->slivers = trimesh_drop_slivers(&pr->cladding, o->resolution * o->resolution * o->resolution);
	trimesh_canonical(&pr->cladding);
	pr->t_bool += since(&b0);
	return 0;
}

static void meshing_free(struct meshing *ms)
{
	free(ms->t0), free(ms->out), free(ms->keep), free(ms->capp);
	thin_memo_free(ms->memo);
	trimesh_free(&ms->ext_m), trimesh_free(&ms->solid);
}

/* The cores (and cladding) of the printed fibres, a pass at a time: a fibre that
 * thinning leaves too narrow, crammed or still crossing is left out and the rest
 * meshed again, its neighbours taking its room. */
static int print_meshes(struct meshing *ms, char *err, size_t errlen)
{
	const struct fibre_print_opts *o = ms->o;
	char e2[512];
	int rc = 0;
	/* the display solid, whose walls the outermost sections must not pass */
	ms->have_solid = display_solid(&ms->F->m, ms->F->zb, &ms->solid, &ms->capp, &ms->ncap, e2, sizeof e2) == 0;
	if (!ms->have_solid && o->cladding)
		return snprintf(err, errlen, "the display solid: %s", e2), -1;
	ms->t0 = xmalloc((size_t)(ms->nf > 0 ? ms->nf : 1) * 3 * sizeof *ms->t0);
	ms->memo = thin_memo_new();
	ms->out = xmalloc(ms->nf > 0 ? (size_t)ms->nf : 1);
	for (int i = 0; i < ms->nf; i++)
		memcpy(ms->t0 + 3 * i, ms->fib[i].target, sizeof ms->fib[i].target);
	for (int pass = 0, xpass = 0;; pass++) {
		pass_sections(ms, pass);
		if ((rc = mesh_pass(ms, pass, &xpass, err, errlen)) <= 0)
			break;
	}
	if (rc < 0)
		return -1;
	if (o->max_triangles && ms->pr->cores.nf > o->max_triangles)
		return snprintf(err, errlen, "the cores need %d triangles even at %.0f degrees tolerance: over "
		                "--max-triangles %ld", ms->pr->cores.nf, ms->tol_deg, o->max_triangles), -1;
	return o->cladding ? clad(ms, err, errlen) : 0;
}

/* Sections collapsed, the printed count, and the quantiles of the core widths,
 * after any thinning. */
static void print_stats(struct fibre *fib, int nf, const struct fibre_print_opts *o, struct fibre_print *pr)
{
	size_t np = 0, q = 0;
	double *cw, thinnest;
	/* sections whose neighbours were nearer than the gap, after any move */
	for (int i = 0; i < nf; i++)
		for (int k = 0; fib[i].core && k < fib[i].n; k++)
			pr->collapsed += fib[i].core[k] == 0;
	for (int i = 0; i < nf; i++)
		if (fibre_printed(&fib[i]))
			np += fib[i].n, pr->printed++;
	cw = xmalloc((np + 1) * sizeof *cw);
	for (int i = 0; i < nf; i++) {
		if (fib[i].core)
			fib[i].min_core = INFINITY;
		for (int k = 0; fibre_printed(&fib[i]) && k < fib[i].n; k++)
			cw[q++] = fib[i].core[k], fib[i].min_core = fmin(fib[i].min_core, fib[i].core[k]);
	}
	pr->core_q[0] = stats_quantile(cw, q, 0), pr->core_q[1] = stats_quantile(cw, q, 0.5);
	pr->core_q[2] = stats_quantile(cw, q, 1);
	pr->below_resolution = narrow_sections(fib, nf, o->resolution, &thinnest, pr->narrow_at);
	free(cw);
}

int fibre_print_build(const struct fibre_field *F, struct fibre *fib, int nf, const int *ij,
                      const struct fibre_print_opts *o, struct fibre_print *pr, char *err, size_t errlen)
{
	int *nb = xmalloc((size_t)(nf > 0 ? nf : 1) * 6 * sizeof *nb), rc = 0;
	pr->core_q[0] = pr->core_q[1] = pr->core_q[2] = NAN;
	fibre_neighbours(ij, nf, nb);
	fibre_sections(F, fib, nf, nb, o->gap, NULL);
	if (o->meshes) {
		struct meshing ms = {.F = F, .fib = fib, .nf = nf, .nb = nb, .o = o, .pr = pr, .tol_deg = o->tolerance_deg,
		                     .seg = o->max_segment, .ext = fmax(o->gap, 0.05)};
		rc = print_meshes(&ms, err, errlen);
		meshing_free(&ms);
	}
	if (rc == 0)
		print_stats(fib, nf, o, pr);
	free(nb);
	return rc;
}
