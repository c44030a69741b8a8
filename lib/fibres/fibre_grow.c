/* fibre_grow.c: fibre growth and measurement. The tangent field is the cross product
 * of trilinearly interpolated central-difference gradients: continuous, so the
 * measured curvature is the field's and not the interpolation's kinks. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "util.h"
#include "vec3.h"

void fibre_field_gradients(struct fibre_field *F)
{
	const struct route_grid *g = &F->g;
	size_t N = route_nodes(g);
	int n[3] = {g->nx, g->ny, g->nz};
	size_t st[3] = {1, (size_t)g->nx, (size_t)g->nx * g->ny};
	F->grad = xmalloc(N * 6 * sizeof *F->grad);
	for (int k = 0; k < g->nz; k++)
		for (int j = 0; j < g->ny; j++)
			for (int i = 0; i < g->nx; i++) {
				int c[3] = {i, j, k};
				size_t a = GIDX(g, i, j, k);
				for (int d = 0; d < 3; d++) {
					size_t lo = c[d] > 0 ? a - st[d] : a, hi = c[d] < n[d] - 1 ? a + st[d] : a;
					double span = (double)((c[d] < n[d] - 1) + (c[d] > 0)) * g->h;
					for (int f = 0; f < 2; f++)
						F->grad[6 * a + 3 * f + d] = (F->uv[2 * hi + f] - F->uv[2 * lo + f]) / span;
				}
			}
}

int fibre_sample(const struct fibre_field *F, const double p[3], double uv[2], double gu[3], double gv[3])
{
	size_t idx[8];
	double w[8];
	if (route_trilinear(&F->g, p, -1, idx, w) < 0)
		return -1;
	memset(gu, 0, 3 * sizeof *gu);
	memset(gv, 0, 3 * sizeof *gv);
	uv[0] = uv[1] = 0;
	for (int a = 0; a < 8; a++) {
		const double *G = F->grad + 6 * idx[a];
		for (int d = 0; d < 3; d++)
			gu[d] += w[a] * G[d], gv[d] += w[a] * G[3 + d];
		uv[0] += w[a] * F->uv[2 * idx[a]], uv[1] += w[a] * F->uv[2 * idx[a] + 1];
	}
	return 0;
}

/* the unit tangent at p, oriented by s; -1 outside or where grad u || grad v */
static int tangent(const struct fibre_field *F, const double p[3], double s, double t[3])
{
	double uv[2], gu[3], gv[3], l;
	if (fibre_sample(F, p, uv, gu, gv) < 0)
		return -1;
	vec3_cross(gu, gv, t);
	l = vec3_norm(t);
	if (!(l > 1e-300))
		return -1;
	for (int d = 0; d < 3; d++)
		t[d] *= s / l;
	return 0;
}

static void push(struct fibre *f, const double p[3])
{
	if (f->n == f->cap) {
		f->cap = f->cap ? 2 * f->cap : 64;
		f->p = xreallocarray(f->p, f->cap, 3 * sizeof *f->p);
	}
	memcpy(f->p + 3 * f->n++, p, 3 * sizeof *p);
}

double fibre_attenuation(double R_cm)
{
	return 0.37 + 2.5 * exp(-1.1 * R_cm);
}

void fibre_grow(const struct fibre_field *F, const double base[2], double step, double max_len, struct fibre *f)
{
	double p[3] = {base[0], base[1], F->zb}, t[3], s = 1, len = 0;
	f->n = 0;
	f->connected = 0;
	f->wrong_side = 0;
	f->started = 0;
	f->base[0] = base[0], f->base[1] = base[1];
	push(f, p);
	if (tangent(F, p, 1, t) < 0)
		return;
	f->started = 1;
	s = t[2] >= 0 ? 1 : -1;     /* away from the base, towards the surface */
	while (len < max_len) {
		double k1[3], k2[3], k3[3], k4[3], q[3], np[3], hit[3];
		int face;
		if (tangent(F, p, s, k1) < 0)
			return;
		for (int d = 0; d < 3; d++)
			q[d] = p[d] + 0.5 * step * k1[d];
		if (tangent(F, q, s, k2) < 0)
			return;
		for (int d = 0; d < 3; d++)
			q[d] = p[d] + 0.5 * step * k2[d];
		if (tangent(F, q, s, k3) < 0)
			return;
		for (int d = 0; d < 3; d++)
			q[d] = p[d] + step * k3[d];
		if (tangent(F, q, s, k4) < 0)
			return;
		for (int d = 0; d < 3; d++)
			np[d] = p[d] + step * (k1[d] + 2 * k2[d] + 2 * k3[d] + k4[d]) / 6;
		if (mesh_tree_segment(F->tree, p, np, hit, &face)) {
			/* a sliver of a last step would make the curvature estimate noise */
			double dh = sqrt((hit[0] - p[0]) * (hit[0] - p[0]) + (hit[1] - p[1]) * (hit[1] - p[1]) + (hit[2] - p[2]) * (hit[2] - p[2]));
			if (dh < 0.05 * step && f->n > 1)
				memcpy(f->p + 3 * (f->n - 1), hit, sizeof hit);
			else
				push(f, hit);
			memcpy(f->hit, hit, sizeof hit);
			f->connected = 1;
			double fn[3], dir[3] = {hit[0] - p[0], hit[1] - p[1], hit[2] - p[2]}, l = vec3_norm(dir);
			mesh_face_normal(&F->m, face, fn);
			if (!(l > 0))
				for (int d = 0; d < 3; d++)
					dir[d] = k4[d], l = 1;
			double c = (fn[0] * dir[0] + fn[1] * dir[1] + fn[2] * dir[2]) / l;
			f->arrival = acos(fmin(1, fabs(c))) * 180 / M_PI;
			/* light leaves the surface on its normal's side: a fibre reaching it
			 * from that side has crossed the open space in front of the display */
			if (c <= 0) {
				f->connected = 0;
				f->wrong_side = 1;
			}
			return;
		}
		if (np[2] < F->zb - F->g.h)
			return;
		push(f, np);
		memcpy(p, np, sizeof p);
		len += step;
	}
}

void fibre_measure(const struct fibre_field *F, struct fibre *f)
{
	double A = 0;
	f->curv = xreallocarray(f->curv, f->n > 0 ? f->n : 1, sizeof *f->curv);
	f->comp = xreallocarray(f->comp, f->n > 0 ? f->n : 1, sizeof *f->comp);
	int at = 0, at_lin = 0;
	f->length = f->mean_curv = f->max_curv = f->max_comp = f->max_comp_lin = 0;
	for (int i = 0; i < f->n; i++) {
		double uv[2], gu[3], gv[3], c[3], *p = f->p + 3 * i, lin = 0;
		f->curv[i] = 0;
		f->comp[i] = 0;
		if (fibre_sample(F, p, uv, gu, gv) == 0) {
			vec3_cross(gu, gv, c);
			f->comp[i] = F->density > 0 ? vec3_norm(c) / F->density : 0;
			lin = F->density > 0 ? fmax(vec3_norm(gu), vec3_norm(gv)) / sqrt(F->density) : 0;
		}
		if (f->comp[i] > f->max_comp)
			f->max_comp = f->comp[i], at = i;
		if (lin > f->max_comp_lin)
			f->max_comp_lin = lin, at_lin = i;
	}
	/* curvature |dT/ds| from the field's unit tangents at the points: points
	 * on a chord (the last, where the fibre meets the surface) would bias an
	 * estimate from positions alone */
	double *T = xmalloc((size_t)(f->n > 0 ? f->n : 1) * 3 * sizeof *T), *sarc = xmalloc((size_t)(f->n > 0 ? f->n : 1) * sizeof *sarc);
	for (int i = 0; i < f->n; i++) {
		double *p = f->p + 3 * i, d[3];
		int a = i + 1 < f->n ? i : i - 1;
		for (int k = 0; k < 3; k++)
			d[k] = a >= 0 && f->n > 1 ? f->p[3 * (a + 1) + k] - f->p[3 * a + k] : 0;
		sarc[i] = i ? sarc[i - 1] + sqrt((p[0] - p[-3]) * (p[0] - p[-3]) + (p[1] - p[-2]) * (p[1] - p[-2]) + (p[2] - p[-1]) * (p[2] - p[-1])) : 0;
		if (tangent(F, p, 1, T + 3 * i) < 0)
			memcpy(T + 3 * i, d, sizeof d);
		if (T[3 * i] * d[0] + T[3 * i + 1] * d[1] + T[3 * i + 2] * d[2] < 0)
			for (int k = 0; k < 3; k++)
				T[3 * i + k] = -T[3 * i + k];
	}
	for (int i = 0; i < f->n && f->n > 1; i++) {
		int a = i > 0 ? i - 1 : 0, b = i + 1 < f->n ? i + 1 : i;
		double d[3] = {T[3 * b] - T[3 * a], T[3 * b + 1] - T[3 * a + 1], T[3 * b + 2] - T[3 * a + 2]};
		f->curv[i] = sarc[b] > sarc[a] ? vec3_norm(d) / (sarc[b] - sarc[a]) : 0;
	}
	f->max_comp_at = f->n > 1 && sarc[f->n - 1] > 0 ? sarc[at] / sarc[f->n - 1] : NAN;
	f->max_comp_lin_at = f->n > 1 && sarc[f->n - 1] > 0 ? sarc[at_lin] / sarc[f->n - 1] : NAN;
	free(T);
	free(sarc);
	for (int i = 0; i + 1 < f->n; i++) {
		double *p = f->p + 3 * i, d[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]}, l = vec3_norm(d);
		double k = 0.5 * (f->curv[i] + f->curv[i + 1]);
		f->length += l;
		f->mean_curv += k * l;
		f->max_curv = fmax(f->max_curv, f->curv[i]);
		/* attenuation: R = 1 / curvature, in cm (curvature is per mm) */
		A += fibre_attenuation(k > 0 ? 1 / (10 * k) : INFINITY) * l / 10;
	}
	if (f->n > 0)
		f->max_curv = fmax(f->max_curv, f->curv[f->n - 1]);
	f->mean_curv = f->length > 0 ? f->mean_curv / f->length : 0;
	/* a fibre that never left its base carries no light and has no path to measure */
	f->transmission = f->started ? exp(-A) : NAN;
	if (!f->started)
		f->max_comp = f->max_comp_lin = f->max_comp_at = f->max_comp_lin_at = f->mean_curv = f->max_curv = NAN;
	f->drift = f->connected ? sqrt((f->hit[0] - f->target[0]) * (f->hit[0] - f->target[0]) +
	                               (f->hit[1] - f->target[1]) * (f->hit[1] - f->target[1]) +
	                               (f->hit[2] - f->target[2]) * (f->hit[2] - f->target[2])) : NAN;
}

void fibre_free(struct fibre *f)
{
	free(f->p), free(f->curv), free(f->comp), free(f->sec), free(f->core);
	memset(f, 0, sizeof *f);
}

void uv_index_build(const struct mesh *m, struct uv_index *ix)
{
	ix->m = m;
	ix->lo[0] = ix->lo[1] = INFINITY, ix->hi[0] = ix->hi[1] = -INFINITY;
	for (int i = 0; i < m->nv; i++)
		for (int d = 0; d < 2; d++)
			ix->lo[d] = fmin(ix->lo[d], m->uv[2 * i + d]), ix->hi[d] = fmax(ix->hi[d], m->uv[2 * i + d]);
	int B = ix->B = (int)ceil(sqrt((double)m->nf)) + 1;
	int *start = xcalloc((size_t)B * B + 1, sizeof *start), *pos = xmalloc(((size_t)B * B + 1) * sizeof *pos), *lst = NULL;
	ix->bw = (ix->hi[0] - ix->lo[0]) / B + 1e-300, ix->bh = (ix->hi[1] - ix->lo[1]) / B + 1e-300;
	for (int pass = 0; pass < 2; pass++) {
		if (pass == 1) {
			for (int i = 1; i <= B * B; i++)
				start[i] += start[i - 1];
			memcpy(pos, start, ((size_t)B * B + 1) * sizeof *pos);
			lst = xmalloc((start[B * B] + 1) * sizeof *lst);
		}
		for (int f = 0; f < m->nf; f++) {
			double l0 = INFINITY, l1 = INFINITY, h0 = -INFINITY, h1 = -INFINITY;
			for (int k = 0; k < 3; k++) {
				const double *a = m->uv + 2 * m->tri[3 * f + k];
				l0 = fmin(l0, a[0]), h0 = fmax(h0, a[0]), l1 = fmin(l1, a[1]), h1 = fmax(h1, a[1]);
			}
			int i0 = (int)((l0 - ix->lo[0]) / ix->bw), i1 = (int)((h0 - ix->lo[0]) / ix->bw);
			int j0 = (int)((l1 - ix->lo[1]) / ix->bh), j1 = (int)((h1 - ix->lo[1]) / ix->bh);
			for (int j = j0; j <= j1 && j < B; j++)
				for (int i = i0; i <= i1 && i < B; i++) {
					if (pass == 0)
						start[j * B + i + 1]++;
					else
						lst[pos[j * B + i]++] = f;
				}
		}
	}
	free(pos);
	ix->start = start, ix->lst = lst;
}

int uv_index_locate(const struct uv_index *ix, const double q[2], double xyz[3])
{
	const struct mesh *m = ix->m;
	if (!(isfinite(q[0]) && isfinite(q[1])) || q[0] < ix->lo[0] - ix->bw || q[1] < ix->lo[1] - ix->bh ||
	    q[0] > ix->hi[0] + ix->bw || q[1] > ix->hi[1] + ix->bh)
		return -1;
	int bi = (int)((q[0] - ix->lo[0]) / ix->bw), bj = (int)((q[1] - ix->lo[1]) / ix->bh);
	if (bi < 0 || bj < 0 || bi >= ix->B || bj >= ix->B)
		return -1;
	int b = bj * ix->B + bi;
	for (int k = ix->start[b]; k < ix->start[b + 1]; k++) {
		int f = ix->lst[k];
		const double *a = m->uv + 2 * m->tri[3 * f], *bb = m->uv + 2 * m->tri[3 * f + 1], *c = m->uv + 2 * m->tri[3 * f + 2];
		double det = (bb[0] - a[0]) * (c[1] - a[1]) - (bb[1] - a[1]) * (c[0] - a[0]);
		if (det == 0)
			continue;
		double l1 = ((q[0] - a[0]) * (c[1] - a[1]) - (q[1] - a[1]) * (c[0] - a[0])) / det;
		double l2 = ((bb[0] - a[0]) * (q[1] - a[1]) - (bb[1] - a[1]) * (q[0] - a[0])) / det, l0 = 1 - l1 - l2;
		if (l0 < -1e-12 || l1 < -1e-12 || l2 < -1e-12)
			continue;
		for (int d = 0; d < 3; d++)
			xyz[d] = l0 * m->xyz[3 * m->tri[3 * f] + d] + l1 * m->xyz[3 * m->tri[3 * f + 1] + d] +
			         l2 * m->xyz[3 * m->tri[3 * f + 2] + d];
		return 0;
	}
	return -1;
}

void uv_index_free(struct uv_index *ix)
{
	free(ix->start), free(ix->lst);
	ix->start = ix->lst = NULL;
}

int fibre_targets(const struct mesh *m, int count, int hex, double **uvo, double **xyzo, int **ijo, double *lat)
{
	double dummy[4], *last_lattice = lat ? lat : dummy, area = 0;
	struct uv_index ix;
	uv_index_build(m, &ix);
	const double *lo = ix.lo, *hi = ix.hi;
	for (int f = 0; f < m->nf; f++) {
		const double *a = m->uv + 2 * m->tri[3 * f], *b = m->uv + 2 * m->tri[3 * f + 1], *c = m->uv + 2 * m->tri[3 * f + 2];
		area += 0.5 * fabs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
	}
	/* a lattice in (u, v) with one point per area/count: the display's pixels.
	 * Square: one point per s^2; hexagonal: rows s sqrt(3)/2 apart, every other
	 * one shifted by s/2, one point per s^2 sqrt(3)/2, six neighbours each */
	double s = sqrt(area / count / (hex ? sqrt(3) / 2 : 1)), rs = hex ? s * sqrt(3) / 2 : s;
	int nu = (int)floor((hi[0] - lo[0]) / s) + 1, nv = (int)floor((hi[1] - lo[1]) / rs) + 1;
	last_lattice[0] = lo[0] + 0.5 * s + 0.5 * ((hi[0] - lo[0]) - nu * s);
	last_lattice[1] = lo[1] + 0.5 * rs + 0.5 * ((hi[1] - lo[1]) - nv * rs);
	last_lattice[2] = s, last_lattice[3] = rs;
	double *uv = xmalloc((size_t)nu * nv * 2 * sizeof *uv), *xyz = xmalloc((size_t)nu * nv * 3 * sizeof *xyz);
	int *ij = xmalloc((size_t)nu * nv * 2 * sizeof *ij);
	int n = 0;
	for (int j = 0; j < nv; j++)
		for (int i = 0; i < nu; i++) {
			double q[2] = {lo[0] + (i + 0.5 + (hex && (j & 1) ? 0.5 : 0)) * s + 0.5 * ((hi[0] - lo[0]) - nu * s),
			               lo[1] + (j + 0.5) * rs + 0.5 * ((hi[1] - lo[1]) - nv * rs)};
			if (uv_index_locate(&ix, q, xyz + 3 * n) < 0)
				continue;
			uv[2 * n] = q[0], uv[2 * n + 1] = q[1];
			ij[2 * n] = i, ij[2 * n + 1] = j;
			n++;
		}
	uv_index_free(&ix);
	*uvo = uv, *xyzo = xyz;
	if (ijo)
		*ijo = ij;
	else
		free(ij);
	return n;
}

void fibre_grow_at(const struct fibre_field *F, const struct fibre_growth *g, struct fibre *f)
{
	double xy[2];
	if (tps_invert(&F->tps, F->alpha[0], F->alpha[1], f->uv, g->prefer, xy) == 0)
		fibre_grow(F, xy, g->step, g->max_len, f);
	else
		f->n = 0, f->connected = f->started = f->wrong_side = 0, f->base[0] = f->base[1] = NAN;
	fibre_measure(F, f);
}
