/* display_solid.c: the solid between the base and the surface, the body the
 * cladding is cut from: the surface, walls straight down from its boundary, and
 * the boundary's shadow on the base as a cap of triangles about as wide as each
 * other (lib/fibres/polygon_cgal.cc). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "util.h"

/* the cap holds at most about this many grid points (twice as many triangles) */
enum { CAP_POINTS_MAX = 2000 };

int polygon_inside(const double *poly, int n, double x, double y)
{
	int in = 0;
	for (int i = 0, j = n - 1; i < n; j = i++) {
		const double *a = poly + 2 * i, *b = poly + 2 * j;
		if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0])
			in = !in;
	}
	return in;
}

static int cmp(const void *a, const void *b)
{
	long long x = *(const long long *)a, y = *(const long long *)b;
	return (x > y) - (x < y);
}

static void add_tri(struct trimesh *m, int a, int b, int c)
{
	if (m->nf == m->capf)
		m->capf = m->capf ? 2 * m->capf : 1024, m->f = xreallocarray(m->f, m->capf, 3 * sizeof *m->f);
	m->f[3 * m->nf] = a, m->f[3 * m->nf + 1] = b, m->f[3 * m->nf + 2] = c;
	m->nf++;
}

/* The surface's one boundary loop, its vertices in turn from the least (into
 * *loop, *nl of them); -1 with err when it has none, or more than one */
static int boundary_loop(const struct mesh *q, int **loopo, int *nlo, char *err, size_t errlen)
{
	/* boundary edges: directed edges whose reverse no face has */
	int ne = 3 * q->nf, nb = 0, *from = NULL, *to = NULL, *next = NULL, *loop = NULL;
	long long *key = xmalloc(ne * sizeof *key);
	for (int e = 0; e < ne; e++)
		key[e] = (long long)q->tri[e] * q->nv + q->tri[3 * (e / 3) + (e % 3 + 1) % 3];
	long long *sorted = xmalloc(ne * sizeof *sorted);
	memcpy(sorted, key, ne * sizeof *sorted);
	qsort(sorted, ne, sizeof *sorted, cmp);
	from = xmalloc(ne * sizeof *from), to = xmalloc(ne * sizeof *to);
	for (int e = 0; e < ne; e++) {
		int a = q->tri[e], b = q->tri[3 * (e / 3) + (e % 3 + 1) % 3];
		long long rev = (long long)b * q->nv + a;
		if (!bsearch(&rev, sorted, ne, sizeof *sorted, cmp))
			from[nb] = a, to[nb] = b, nb++;
	}
	free(sorted);
	free(key);
	if (nb < 3)
		ERRF_GOTO(fail, "the surface has no boundary: a display solid needs an open surface");
	next = xmalloc(q->nv * sizeof *next);
	for (int i = 0; i < q->nv; i++)
		next[i] = -1;
	for (int e = 0; e < nb; e++)
		next[from[e]] = to[e];
	int start = from[0];
	for (int e = 1; e < nb; e++)
		start = from[e] < start ? from[e] : start;
	loop = xmalloc((nb + 1) * sizeof *loop);
	int nl = 0;
	for (int v = start; nl <= nb; v = next[v]) {
		if (v < 0)
			ERRF_GOTO(fail, "the surface's boundary is not a loop");
		loop[nl++] = v;
		if (next[v] == start)
			break;
	}
	if (nl != nb)
		ERRF_GOTO(fail, "the surface has %d boundary loops or a pinched boundary: one loop is needed", nb == nl ? 1 : 2);
	free(from), free(to), free(next);
	*loopo = loop, *nlo = nl;
	return 0;
fail:
	free(from), free(to), free(next), free(loop);
	return -1;
}

int display_solid(const struct mesh *q, double zb, struct trimesh *out, double **capo, int *ncap, char *err, size_t errlen)
{
	int *loop = NULL, *idx = NULL, nl;
	double *poly = NULL;
	memset(out, 0, sizeof *out);
	if (boundary_loop(q, &loop, &nl, err, errlen) < 0)
		return -1;
	poly = xmalloc(nl * 2 * sizeof *poly);
	double area = 0, perimeter = 0;
	for (int i = 0; i < nl; i++)
		poly[2 * i] = q->xyz[3 * loop[i]], poly[2 * i + 1] = q->xyz[3 * loop[i] + 1];
	for (int i = 0; i < nl; i++) {
		const double *a = poly + 2 * i, *b = poly + 2 * ((i + 1) % nl);
		area += a[0] * b[1] - b[0] * a[1], perimeter += hypot(b[0] - a[0], b[1] - a[1]);
	}
	/* the loop runs counter-clockwise seen from above when the surface faces up */
	if (!(area > 0))
		ERRF_GOTO(fail, "the surface's boundary does not wind around it seen from the base: it is not a height field over the base");
	/* the cap's triangles: twice the outline's edges across, and no more than
	 * some 4,000 of them, whatever the surface's resolution */
	double h = fmax(2 * perimeter / nl, sqrt(0.5 * area / CAP_POINTS_MAX)), *pts = NULL;
	int npts, nt;
	char why[160];
	if ((nt = polygon_fill(poly, nl, h, &pts, &npts, &idx, why, sizeof why)) < 0)
		ERRF_GOTO(fail, "%s", why);
	/* vertices: the surface's, the boundary's shadows, the cap's points */
	out->nv = out->capv = q->nv + nl + npts;
	out->v = xmalloc(out->nv * 3 * sizeof *out->v);
	memcpy(out->v, q->xyz, q->nv * 3 * sizeof *out->v);
	for (int i = 0; i < nl + npts; i++) {
		const double *p = i < nl ? poly + 2 * i : pts + 2 * (i - nl);
		double *o = out->v + 3 * (q->nv + i);
		o[0] = p[0], o[1] = p[1], o[2] = zb;
	}
	free(pts);
	for (int f = 0; f < q->nf; f++)
		add_tri(out, q->tri[3 * f], q->tri[3 * f + 1], q->tri[3 * f + 2]);
	for (int i = 0; i < nl; i++) {
		int a = loop[i], b = loop[(i + 1) % nl], a1 = q->nv + i, b1 = q->nv + (i + 1) % nl;
		add_tri(out, a, a1, b1);
		add_tri(out, a, b1, b);
	}
	/* the cap faces down: clockwise seen from above */
	for (int t = 0; t < nt; t++)
		add_tri(out, q->nv + idx[3 * t], q->nv + idx[3 * t + 2], q->nv + idx[3 * t + 1]);
	out->capf = out->nf;
	*capo = poly, *ncap = nl;
	free(loop), free(idx);
	return 0;
fail:
	free(loop), free(idx), free(poly);
	trimesh_free(out);
	return -1;
}
