/* fibre_mesh.c: one closed, consistently oriented hexagonal tube per fibre: the
 * sections where the fibre turns or its section changes, joined by quads, capped
 * at both ends. Straight stretches get few sections: printer software chokes on
 * triangle counts (thesis 4.3.2). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "util.h"

static void tri(struct trimesh *m, int a, int b, int c)
{
	if (m->nf == m->capf) {
		m->capf = m->capf ? 2 * m->capf : 4096;
		m->f = xreallocarray(m->f, m->capf, 3 * sizeof *m->f);
	}
	m->f[3 * m->nf] = a, m->f[3 * m->nf + 1] = b, m->f[3 * m->nf + 2] = c;
	m->nf++;
}

static int vert(struct trimesh *m, const double *x)
{
	if (m->nv == m->capv) {
		m->capv = m->capv ? 2 * m->capv : 4096;
		m->v = xreallocarray(m->v, m->capv, 3 * sizeof *m->v);
	}
	memcpy(m->v + 3 * m->nv, x, 3 * sizeof *x);
	return m->nv++;
}

static double angle(const double *a, const double *b)
{
	double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
	double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
	return la > 0 && lb > 0 ? acos(fmax(-1, fmin(1, d / (la * lb)))) : 0;
}

int fibre_core_sections(const struct fibre *f, double tol, double max_seg, int *keep)
{
	int n = 0, last = 0;
	double arc = 0;
	if (f->n < 2)
		return 0;
	keep[n++] = 0;
	for (int j = 1; j + 1 < f->n; j++) {
		const double *p = f->p + 3 * j;
		double dl[3] = {p[0] - p[-3], p[1] - p[-2], p[2] - p[-1]};
		double t0[3], t1[3];
		arc += sqrt(dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2]);
		for (int c = 0; c < 3; c++)
			t0[c] = f->p[3 * (last + 1) + c] - f->p[3 * last + c], t1[c] = f->p[3 * (j + 1) + c] - p[c];
		/* a new section when the direction turned by tol radians, the section's
		 * width changed by tol (relative), or max_seg mm went by */
		double cw = fabs(f->core[j] - f->core[last]) / fmax(f->core[last], 1e-9);
		if (angle(t0, t1) > tol || cw > tol || arc > max_seg)
			keep[n++] = j, last = j, arc = 0;
	}
	keep[n++] = f->n - 1;
	return n;
}

void fibre_core_mesh(const struct fibre *f, const int *keep, int nk, double ext, struct trimesh *m)
{
	int base = m->nv, c0, c1;
	double cen[3], t0[3], t1[3], l0 = 0, l1 = 0;
	/* the end directions, for pushing the ends ext mm out (through the base and
	 * the surface, so a boolean cuts clean openings) */
	for (int c = 0; c < 3; c++) {
		t0[c] = f->p[3 * keep[0] + c] - f->p[3 * keep[1] + c];
		t1[c] = f->p[3 * keep[nk - 1] + c] - f->p[3 * keep[nk - 2] + c];
		l0 += t0[c] * t0[c], l1 += t1[c] * t1[c];
	}
	l0 = sqrt(l0), l1 = sqrt(l1);
	for (int c = 0; c < 3; c++)
		t0[c] *= l0 > 0 ? ext / l0 : 0, t1[c] *= l1 > 0 ? ext / l1 : 0;
	for (int s = 0; s < nk; s++)
		for (int k = 0; k < 6; k++) {
			double x[3];
			for (int c = 0; c < 3; c++)
				x[c] = f->sec[18 * keep[s] + 3 * k + c] + (s == 0 ? t0[c] : s == nk - 1 ? t1[c] : 0);
			vert(m, x);
		}
	for (int c = 0; c < 3; c++)
		cen[c] = f->p[3 * keep[0] + c] + t0[c];
	c0 = vert(m, cen);
	for (int c = 0; c < 3; c++)
		cen[c] = f->p[3 * keep[nk - 1] + c] + t1[c];
	c1 = vert(m, cen);
	/* section vertices run counter-clockwise about the tangent, so (a_k, a_k+1,
	 * b_k+1) faces outwards */
	for (int s = 0; s + 1 < nk; s++)
		for (int k = 0; k < 6; k++) {
			int a = base + 6 * s + k, a1 = base + 6 * s + (k + 1) % 6, b = a + 6, b1 = a1 + 6;
			tri(m, a, a1, b1);
			tri(m, a, b1, b);
		}
	for (int k = 0; k < 6; k++) {
		tri(m, c0, base + (k + 1) % 6, base + k);
		tri(m, c1, base + 6 * (nk - 1) + k, base + 6 * (nk - 1) + (k + 1) % 6);
	}
}

void trimesh_free(struct trimesh *m)
{
	free(m->v);
	free(m->f);
	free(m->tube_nk);
	memset(m, 0, sizeof *m);
}

/* reordered or trimmed: no longer tubes in fibre_core_mesh's layout */
static void forget_tubes(struct trimesh *m)
{
	free(m->tube_nk);
	m->tube_nk = NULL, m->ntubes = 0;
}

static int root(int *up, int x)
{
	while (up[x] != x)
		x = up[x] = up[up[x]];
	return x;
}

/* face f's share of the enclosed volume, by the divergence theorem (the
 * tetrahedron on the origin) */
static double face_volume(const struct trimesh *m, int f)
{
	const double *p = m->v + 3 * m->f[3 * f], *q = m->v + 3 * m->f[3 * f + 1], *r = m->v + 3 * m->f[3 * f + 2];
	return (p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0]) + p[2] * (q[0] * r[1] - q[1] * r[0])) / 6;
}

double trimesh_volume(const struct trimesh *m)
{
	double v = 0;
	for (int f = 0; f < m->nf; f++)
		v += face_volume(m, f);
	return v;
}

long trimesh_drop_slivers(struct trimesh *m, double min_volume)
{
	int *up = xmalloc((size_t)(m->nv > 0 ? m->nv : 1) * sizeof *up), *to;
	double *vol = xcalloc((size_t)(m->nv > 0 ? m->nv : 1), sizeof *vol);
	long dropped = 0;
	int nf = 0, nv = 0;
	for (int i = 0; i < m->nv; i++)
		up[i] = i;
	for (int f = 0; f < m->nf; f++) {
		int a = root(up, m->f[3 * f]);
		for (int k = 1; k < 3; k++) {
			int b = root(up, m->f[3 * f + k]);
			if (b != a)
				up[b] = a;
		}
	}
	for (int f = 0; f < m->nf; f++)
		vol[root(up, m->f[3 * f])] += face_volume(m, f);
	for (int f = 0; f < m->nf; f++) {
		if (fabs(vol[root(up, m->f[3 * f])]) < min_volume) {
			dropped++;
			continue;
		}
		memmove(m->f + 3 * nf++, m->f + 3 * f, 3 * sizeof *m->f);
	}
	if (dropped) {
		forget_tubes(m);
		/* count parts, not faces, and keep only the vertices the faces left use */
		long parts = 0;
		for (int i = 0; i < m->nv; i++)
			parts += up[i] == i && fabs(vol[i]) < min_volume;
		to = xmalloc((size_t)m->nv * sizeof *to);
		for (int i = 0; i < m->nv; i++)
			to[i] = -1;
		for (int k = 0; k < 3 * nf; k++)
			to[m->f[k]] = 0;
		for (int i = 0; i < m->nv; i++)
			if (to[i] == 0) {
				to[i] = nv;
				memmove(m->v + 3 * nv++, m->v + 3 * i, 3 * sizeof *m->v);
			}
		for (int k = 0; k < 3 * nf; k++)
			m->f[k] = to[m->f[k]];
		m->nf = nf, m->nv = nv;
		free(to);
		dropped = parts;
	}
	free(up), free(vol);
	return dropped;
}

static const double *canon_v;

static int by_position(const void *a, const void *b)
{
	const double *p = canon_v + 3 * *(const int *)a, *q = canon_v + 3 * *(const int *)b;
	for (int k = 0; k < 3; k++)
		if (p[k] != q[k])
			return p[k] < q[k] ? -1 : 1;
	return 0;
}

static int by_face(const void *a, const void *b)
{
	const int *p = a, *q = b;
	for (int k = 0; k < 3; k++)
		if (p[k] != q[k])
			return p[k] < q[k] ? -1 : 1;
	return 0;
}

void trimesh_canonical(struct trimesh *m)
{
	/* vertices sorted by position, each face rotated to start at its smallest
	 * index (orientation kept), faces sorted: a library's internal order, which
	 * may follow memory addresses, no longer reaches the file */
	forget_tubes(m);
	int *ord = xmalloc((size_t)(m->nv > 0 ? m->nv : 1) * sizeof *ord), *inv = xmalloc((size_t)(m->nv > 0 ? m->nv : 1) * sizeof *inv);
	double *v = xmalloc((size_t)(m->nv > 0 ? m->nv : 1) * 3 * sizeof *v);
	for (int i = 0; i < m->nv; i++)
		ord[i] = i;
	canon_v = m->v;
	qsort(ord, m->nv, sizeof *ord, by_position);
	for (int i = 0; i < m->nv; i++)
		inv[ord[i]] = i, memcpy(v + 3 * i, m->v + 3 * ord[i], 3 * sizeof *v);
	memcpy(m->v, v, (size_t)m->nv * 3 * sizeof *v);
	for (int f = 0; f < m->nf; f++) {
		int a = inv[m->f[3 * f]], b = inv[m->f[3 * f + 1]], c = inv[m->f[3 * f + 2]];
		if (b < a && b < c)
			m->f[3 * f] = b, m->f[3 * f + 1] = c, m->f[3 * f + 2] = a;
		else if (c < a && c < b)
			m->f[3 * f] = c, m->f[3 * f + 1] = a, m->f[3 * f + 2] = b;
		else
			m->f[3 * f] = a, m->f[3 * f + 1] = b, m->f[3 * f + 2] = c;
	}
	qsort(m->f, m->nf, 3 * sizeof *m->f, by_face);
	free(ord), free(inv), free(v);
}
