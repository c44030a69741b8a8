/* fibre_section.c: hexagonal cross-sections (thesis 4.3.2, 4.4.5). Fibres sit on a
 * hexagonal (u, v) lattice, so each has six lattice neighbours. At every point the
 * section lies in the plane normal to the fibre, in the frame (grad u without its
 * tangential part, t x that): the neighbours' crossings of that plane give six
 * directions, and the section is the cell of points nearer this fibre than any
 * neighbour, each bisector moved in by half the cladding gap. Neighbouring cores
 * are then at least the gap apart in that plane. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "util.h"
#include "vec3.h"

/* where fibre g crosses the plane through p normal to t, nearest p; 0 if nowhere */
static int crossing(const struct fibre *g, const double p[3], const double t[3], int *hint, double q[3])
{
	double best = INFINITY;
	int found = 0, lo = 0, hi = g->n - 1;
	for (int pass = 0; pass < 2 && !found; pass++) {
		if (pass == 0)
			lo = *hint - 12 > 0 ? *hint - 12 : 0, hi = *hint + 12 < g->n - 1 ? *hint + 12 : g->n - 1;
		else
			lo = 0, hi = g->n - 1;
		for (int k = lo; k < hi; k++) {
			const double *a = g->p + 3 * k, *b = a + 3;
			double sa = (a[0] - p[0]) * t[0] + (a[1] - p[1]) * t[1] + (a[2] - p[2]) * t[2];
			double sb = (b[0] - p[0]) * t[0] + (b[1] - p[1]) * t[1] + (b[2] - p[2]) * t[2];
			if ((sa > 0) == (sb > 0) || sa == sb)
				continue;
			double f = sa / (sa - sb), x[3], d;
			for (int c = 0; c < 3; c++)
				x[c] = a[c] + f * (b[c] - a[c]);
			d = (x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) + (x[2] - p[2]) * (x[2] - p[2]);
			if (d < best)
				best = d, found = 1, memcpy(q, x, sizeof x), *hint = k;
		}
	}
	return found;
}

/* The mean distance from fibre i's first point to its lattice neighbours' first
 * points, in the print or not (1 mm with none): the base's own spacing there. */
static double base_spacing(const struct fibre *fib, const int *nb, int i)
{
	double sum = 0;
	int n = 0;
	for (int k = 0; k < 6; k++) {
		int m = nb[6 * i + k];
		if (m >= 0 && fib[m].n > 0 && fib[i].n > 0) {
			double r[3] = {fib[m].p[0] - fib[i].p[0], fib[m].p[1] - fib[i].p[1], fib[m].p[2] - fib[i].p[2]};
			sum += sqrt(vec3_dot(r, r)), n++;
		}
	}
	return n ? sum / n : 1;
}

/* The section's plane at point j of f: t along the fibre, e1 = grad u without its
 * tangential part (any normal direction where grad u runs along the fibre), e2 = t x e1 */
static void section_frame(const struct fibre_field *F, const struct fibre *f, int j, double t[3], double e1[3],
                          double e2[3])
{
	const double *p = f->p + 3 * j;
	double uv[2], gu[3], gv[3], l;
	int a = j + 1 < f->n ? j : j - 1;
	for (int c = 0; c < 3; c++)
		t[c] = f->n > 1 ? f->p[3 * (a + 1) + c] - f->p[3 * a + c] : (c == 2);
	if (fibre_sample(F, p, uv, gu, gv) < 0)
		memcpy(gu, (double[3]){1, 0, 0}, 3 * sizeof *gu);
	l = sqrt(vec3_dot(t, t));
	for (int c = 0; c < 3; c++)
		t[c] /= l > 0 ? l : 1;
	double g = vec3_dot(gu, t);
	for (int c = 0; c < 3; c++)
		e1[c] = gu[c] - g * t[c];
	l = sqrt(vec3_dot(e1, e1));
	if (!(l > 1e-12)) {
		double z[3] = {fabs(t[0]) < 0.9, fabs(t[0]) >= 0.9, 0};
		g = vec3_dot(z, t);
		for (int c = 0; c < 3; c++)
			e1[c] = z[c] - g * t[c];
		l = sqrt(vec3_dot(e1, e1));
	}
	for (int c = 0; c < 3; c++)
		e1[c] /= l;
	vec3_cross(t, e1, e2);
}

/* Where fibre i's six lattice neighbours cross the plane through its point j, in
 * (e1, e2): d[k] */
static void neighbour_dirs(const struct fibre *fib, const int *nb, int i, int j, double gap, const double t[3],
                           const double e1[3], const double e2[3], int hint[6], double d[6][2])
{
	const struct fibre *f = &fib[i];
	const double *p = f->p + 3 * j;
	int ok[6], nok = 0;
	for (int k = 0; k < 6; k++) {
		int m = nb[6 * i + k];
		double q[3];
		ok[k] = 0;
		if (m >= 0 && fibre_printed(&fib[m]) && crossing(&fib[m], p, t, &hint[k], q)) {
			double r[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
			d[k][0] = vec3_dot(r, e1), d[k][1] = vec3_dot(r, e2);
			ok[k] = 1, nok++;
		}
	}
	/* missing neighbours (the bundle's edge): mirrored, or from the two beside
	 * them (on a hexagonal lattice d_k = d_k-1 + d_k+1) */
	for (int round = 0; round < 6 && nok < 6 && nok > 0; round++)
		for (int k = 0; k < 6; k++) {
			if (ok[k])
				continue;
			int o = (k + 3) % 6, p1 = (k + 1) % 6, m1 = (k + 5) % 6;
			if (ok[o])
				d[k][0] = -d[o][0], d[k][1] = -d[o][1], ok[k] = 2, nok++;
			else if (ok[p1] && ok[m1])
				d[k][0] = d[p1][0] + d[m1][0], d[k][1] = d[p1][1] + d[m1][1], ok[k] = 2, nok++;
		}
	if (nok < 6) {
		/* alone, or too few neighbours left in the print to fill the six: a
		 * regular hexagon as wide as the neighbours that are there, or as the
		 * section before, or as the lattice on the base */
		double R = 0;
		for (int k = 0; k < 6; k++)
			R += ok[k] ? hypot(d[k][0], d[k][1]) / nok : 0;
		if (!(R > 0))
			R = j > 0 && f->core[j - 1] > 0 ? f->core[j - 1] + gap : base_spacing(fib, nb, i);
		for (int k = 0; k < 6; k++)
			d[k][0] = R * cos(M_PI / 3 * k), d[k][1] = R * sin(M_PI / 3 * k);
	}
}

/* The cell nearer p than the six neighbours at d, each bisector moved in by half
 * the gap: its six corners into sv (18 coordinates). Returns the least distance
 * from p to a bisector, half the core's width (<= 0: no core). */
static double section_cell(const double d[6][2], double gap, const double p[3], const double e1[3],
                           const double e2[3], double *sv)
{
	double cmin = INFINITY, c[6], nrm[6][2];
	for (int k = 0; k < 6; k++) {
		double len = hypot(d[k][0], d[k][1]);
		nrm[k][0] = len > 0 ? d[k][0] / len : 0, nrm[k][1] = len > 0 ? d[k][1] / len : 0;
		c[k] = 0.5 * len - 0.5 * gap;
		cmin = fmin(cmin, c[k]);
	}
	for (int k = 0; k < 6; k++) {
		/* the vertex between neighbours k and k+1, on the nearest bisector */
		double w[2] = {nrm[k][0] + nrm[(k + 1) % 6][0], nrm[k][1] + nrm[(k + 1) % 6][1]}, r = INFINITY;
		double wl = hypot(w[0], w[1]);
		w[0] /= wl > 0 ? wl : 1, w[1] /= wl > 0 ? wl : 1;
		for (int q = 0; q < 6; q++) {
			double den = nrm[q][0] * w[0] + nrm[q][1] * w[1];
			if (den > 1e-9)
				r = fmin(r, c[q] / den);
		}
		if (!(r > 0) || !isfinite(r))
			r = 0;
		for (int e = 0; e < 3; e++)
			sv[3 * k + e] = p[e] + r * (w[0] * e1[e] + w[1] * e2[e]);
	}
	return cmin;
}

int fibre_sections(const struct fibre_field *F, struct fibre *fib, int nf, const int *nb, double gap,
                   const unsigned char *which)
{
	int bad = 0;
	#pragma omp parallel for schedule(dynamic, 8) reduction(+ : bad)
	for (int i = 0; i < nf; i++) {
		struct fibre *f = &fib[i];
		if (which && !which[i])
			continue;
		int hint[6] = {0, 0, 0, 0, 0, 0};
		f->sec = xreallocarray(f->sec, f->n > 0 ? f->n : 1, 18 * sizeof *f->sec);
		f->core = xreallocarray(f->core, f->n > 0 ? f->n : 1, sizeof *f->core);
		f->min_core = INFINITY;
		for (int j = 0; j < f->n; j++) {
			double t[3], e1[3], e2[3], d[6][2];
			section_frame(F, f, j, t, e1, e2);
			neighbour_dirs(fib, nb, i, j, gap, t, e1, e2, hint, d);
			double cmin = section_cell((const double(*)[2])d, gap, f->p + 3 * j, e1, e2, f->sec + 18 * j);
			f->core[j] = cmin > 0 ? 2 * cmin : 0;
			if (!(cmin > 0))
				bad++;
			f->min_core = fmin(f->min_core, f->core[j]);
		}
	}
	return bad;
}
