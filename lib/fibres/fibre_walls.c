/* fibre_walls.c: sections kept inside the display solid's walls. A fibre at the
 * bundle's edge has no neighbour outwards, so its section there is mirrored from
 * the inner side and can reach past the wall that the cladding's side is cut
 * from: the core would stand proud of the print. The walls are vertical, so the
 * test is on the shadow polygon in (x, y). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "util.h"

double polygon_edge_distance(const double *poly, int n, double x, double y)
{
	double best = INFINITY;
	for (int i = 0, j = n - 1; i < n; j = i++) {
		const double *a = poly + 2 * j, *b = poly + 2 * i;
		double dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy, t = 0;
		if (l2 > 0)
			t = fmin(fmax(((x - a[0]) * dx + (y - a[1]) * dy) / l2, 0), 1);
		best = fmin(best, hypot(x - a[0] - t * dx, y - a[1] - t * dy));
	}
	return best;
}

static int clear_of_wall(const double *poly, int n, double x, double y, double margin)
{
	return polygon_inside(poly, n, x, y) && polygon_edge_distance(poly, n, x, y) >= margin;
}

long fibre_sections_inside(struct fibre *fib, int nf, const double *poly, int n, double margin, double res,
                           int shadow, const unsigned char *which, unsigned char *narrow, int *pulled_of)
{
	long pulled = 0;
	#pragma omp parallel for schedule(dynamic, 16) reduction(+ : pulled)
	for (int i = 0; i < nf; i++) {
		struct fibre *f = &fib[i];
		if (which && !which[i])
			continue;
		if (narrow)
			narrow[i] = 0;
		if (pulled_of)
			pulled_of[i] = 0;
		if (!fibre_printed(f) || !f->sec)
			continue;
		for (int j = 0; j < f->n; j++) {
			const double *p = f->p + 3 * j;
			double *sv = f->sec + 18 * j, R = 0, d, fmin_k = 1;
			if (!polygon_inside(poly, n, p[0], p[1])) {
				/* a fibre outside the shadow (a rim fibre of a surface whose
				 * parameterisation bulges past its outline on the base): with
				 * shadow it is to move in, else the cladding refuses it */
				if (shadow && narrow)
					narrow[i] = 1;
				continue;
			}
			for (int k = 0; k < 6; k++)
				R = fmax(R, hypot(sv[3 * k] - p[0], sv[3 * k + 1] - p[1]));
			d = polygon_edge_distance(poly, n, p[0], p[1]);
			if (R + margin <= d)
				continue;
			for (int k = 0; k < 6; k++) {
				double s = 1, *v = sv + 3 * k, o[3] = {v[0] - p[0], v[1] - p[1], v[2] - p[2]};
				/* towards the fibre, in steps of a twentieth, until clear */
				while (s > 0.05 && !clear_of_wall(poly, n, p[0] + s * o[0], p[1] + s * o[1], margin))
					s -= 0.05;
				if (s < 1) {
					for (int c = 0; c < 3; c++)
						v[c] = p[c] + s * o[c];
					fmin_k = fmin(fmin_k, s);
				}
			}
			if (fmin_k < 1) {
				f->core[j] *= fmin_k;
				pulled++;
				if (pulled_of)
					pulled_of[i]++;
				if (narrow && f->core[j] < res)
					narrow[i] = 1;
			}
		}
	}
	return pulled;
}

/* A rim fibre that ends too near a wall keeps a printable core only if it moves
 * away from it: its (u, v) steps a tenth of the lattice spacing at a time
 * towards its neighbours' mean (inwards, as it has none outwards), at most half
 * the spacing, and it grows again through the same fields. A step that would
 * lose the fibre is not taken. Where the surface meets the wall steeply, half a
 * spacing is not enough: that fibre is left out and its neighbours' sections
 * take its room. */
/* The moves' work arrays, one entry a fibre (or one a fibre to move) */
struct moves {
	const struct wall_job *j;
	unsigned char *narrow, *which;
	int *pulled_of, *todo, nt;
	double *to, *from, *from_t, *before;
};

/* which: the unmoved neighbours of the fibres to move */
static void mark_neighbours(struct moves *m, size_t nn)
{
	const int *nb = m->j->nb;
	memset(m->which, 0, nn);
	for (int a = 0; a < m->nt; a++)
		for (int q = 0; q < 6; q++)
			if (nb[6 * m->todo[a] + q] >= 0)
				m->which[nb[6 * m->todo[a] + q]] = 1;
	for (int a = 0; a < m->nt; a++)
		m->which[m->todo[a]] = 0;
}

/* where each goes, from where all are now: a tenth of the spacing towards its
 * printed neighbours' mean; NAN where it has moved its 5 times or has nowhere to go */
static void aim_moves(struct moves *m)
{
	const struct wall_job *j = m->j;
	for (int a = 0; a < m->nt; a++) {
		const struct fibre *f = &j->fib[m->todo[a]];
		const int *nbi = j->nb + 6 * m->todo[a];
		double d[2] = {0, 0}, l;
		int k = 0;
		for (int q = 0; q < 6; q++)
			if (nbi[q] >= 0 && fibre_printed(&j->fib[nbi[q]]))
				d[0] += j->fib[nbi[q]].uv[0], d[1] += j->fib[nbi[q]].uv[1], k++;
		d[0] = k ? d[0] / k - f->uv[0] : 0, d[1] = k ? d[1] / k - f->uv[1] : 0;
		l = hypot(d[0], d[1]);
		m->to[2 * a] = f->uv[0] + 0.1 * j->spacing * d[0] / l, m->to[2 * a + 1] = f->uv[1] + 0.1 * j->spacing * d[1] / l;
		if (f->moves >= 5 || !(l > 0))
			m->to[2 * a] = NAN;        /* nowhere to go: located nowhere, left out */
	}
}

/* each grows alone at its new place; one lost there goes back and out of the print */
static void grow_moves(struct moves *m)
{
	const struct wall_job *j = m->j;
	#pragma omp parallel for schedule(dynamic, 1)
	for (int a = 0; a < m->nt; a++) {
		struct fibre *f = &j->fib[m->todo[a]];
		double uv0[2] = {f->uv[0], f->uv[1]}, tg0[3], tg[3];
		m->from[2 * a] = uv0[0], m->from[2 * a + 1] = uv0[1];
		memcpy(m->from_t + 3 * a, f->target, 3 * sizeof *m->from_t);
		if (uv_index_locate(j->ix, m->to + 2 * a, tg) < 0) {
			f->left_out = 1;
			continue;
		}
		memcpy(tg0, f->target, sizeof tg0);
		f->uv[0] = m->to[2 * a], f->uv[1] = m->to[2 * a + 1];
		memcpy(f->target, tg, sizeof tg);
		fibre_grow_at(j->F, j->g, f);
		f->moves++;
		if (!f->connected) {
			f->uv[0] = uv0[0], f->uv[1] = uv0[1];
			memcpy(f->target, tg0, sizeof tg0);
			fibre_grow_at(j->F, j->g, f);
			f->left_out = 1;
		}
	}
}

/* A move that leaves the fibre, before any wall pulls it, or an unmoved neighbour
 * (where it was not) narrower than res crowds them: the fibre goes back and out
 * of the print, and its room goes to the neighbours (thin fibres, many of them,
 * where the gap is a large part of the spacing). Returns how many went back. */
static int crowded_back(struct moves *m)
{
	const struct wall_job *j = m->j;
	int back = 0;
	#pragma omp parallel for schedule(dynamic, 1) reduction(+ : back)
	for (int a = 0; a < m->nt; a++) {
		struct fibre *f = &j->fib[m->todo[a]];
		/* itself too, where no wall pulls: crowded onto its neighbours */
		int crowds = f->min_core < j->res_mm;
		if (f->left_out)
			continue;
		for (int q = 0; q < 6; q++) {
			int o = j->nb[6 * m->todo[a] + q];
			crowds |= o >= 0 && isfinite(m->before[o]) && fibre_printed(&j->fib[o]) &&
			          j->fib[o].min_core < j->res_mm && m->before[o] >= j->res_mm;
		}
		if (crowds) {
			f->uv[0] = m->from[2 * a], f->uv[1] = m->from[2 * a + 1];
			memcpy(f->target, m->from_t + 3 * a, sizeof f->target);
			fibre_grow_at(j->F, j->g, f);
			f->left_out = 1;
			back++;
		}
	}
	return back;
}

/* One round: every narrow fibre moved or left out; 0 when none was narrow */
static int move_round(struct moves *m, size_t nn)
{
	const struct wall_job *j = m->j;
	m->nt = 0;
	fibre_sections_inside(j->fib, j->nf, j->poly_mm, j->npoly, j->gap_mm / 2, j->res_mm, j->shadow, m->which,
	                      m->narrow, m->pulled_of);
	for (int i = 0; i < j->nf; i++)
		if (m->narrow[i])
			m->todo[m->nt++] = i;
	if (m->nt == 0)
		return 0;
	/* the unmoved neighbours' narrowest cores before the moves, unpulled, to
	 * tell a neighbour the moves crowd from one crammed already */
	if (!m->which)
		m->which = xmalloc(nn);
	mark_neighbours(m, nn);
	fibre_sections(j->F, j->fib, j->nf, j->nb, j->gap_mm, m->which);
	for (int i = 0; i < j->nf; i++)
		m->before[i] = m->which[i] ? j->fib[i].min_core : INFINITY;
	aim_moves(m);
	grow_moves(m);
	/* again: the fibres that changed and those whose sections they bound */
	memset(m->which, 0, nn);
	for (int a = 0; a < m->nt; a++) {
		m->which[m->todo[a]] = 1, m->narrow[m->todo[a]] = 0;
		for (int q = 0; q < 6; q++)
			if (j->nb[6 * m->todo[a] + q] >= 0)
				m->which[j->nb[6 * m->todo[a] + q]] = 1;
	}
	fibre_sections(j->F, j->fib, j->nf, j->nb, j->gap_mm, m->which);
	if (crowded_back(m))
		fibre_sections(j->F, j->fib, j->nf, j->nb, j->gap_mm, m->which);
	return 1;
}

long fibre_moved_from_walls(const struct wall_job *j, struct wall_moves *wm)
{
	size_t nn = j->nf > 0 ? (size_t)j->nf : 1;
	struct moves m = {.j = j,
	                  .narrow = xcalloc(nn, 1),
	                  .pulled_of = xcalloc(nn, sizeof *m.pulled_of),
	                  .todo = xmalloc(nn * sizeof *m.todo),
	                  .to = xmalloc(nn * 2 * sizeof *m.to),
	                  .from = xmalloc(nn * 2 * sizeof *m.from),
	                  .from_t = xmalloc(nn * 3 * sizeof *m.from_t),
	                  .before = xmalloc(nn * sizeof *m.before)};
	long pulled = 0;
	memset(wm, 0, sizeof *wm);
	/* each round moves or leaves out every narrow fibre, and a fibre moves at
	 * most 5 times: a neighbour left out can make another narrow, so a bound */
	for (int round = 0; round < 24 && move_round(&m, nn); round++)
		;
	if (m.nt)        /* the 25th round's sections, pulled, and nothing moved */
		fibre_sections_inside(j->fib, j->nf, j->poly_mm, j->npoly, j->gap_mm / 2, j->res_mm, j->shadow, m.which,
		                      m.narrow, m.pulled_of);
	for (int i = 0; i < j->nf; i++)
		pulled += m.pulled_of[i];
	for (int i = 0; i < j->nf; i++) {
		const double *a = j->t0 + 3 * i, *b = j->fib[i].target;
		double d = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
		if (j->fib[i].left_out == 1 && wm->left_out++ == 0)
			memcpy(wm->left_at, j->fib[i].hit, sizeof wm->left_at);
		else if (!j->fib[i].left_out && d > 0)
			wm->moved++, wm->moved_max = fmax(wm->moved_max, d);
	}
	free(m.narrow), free(m.todo), free(m.which), free(m.pulled_of), free(m.to), free(m.from), free(m.from_t),
	        free(m.before);
	return pulled;
}
