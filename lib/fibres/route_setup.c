/* route_setup.c: from a parameterised mesh to the routing problem: the frame, the
 * grid, the surface samples and every constraint row of eq. 4.5 and 4.4.4. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "route.h"
#include "util.h"

static void rotation_to_z(const double a[3], double R[3][3])
{
	/* Rodrigues: the rotation taking unit a to +z about a x z */
	double c = a[2], k[3] = {a[1], -a[0], 0}, s = hypot(k[0], k[1]);
	memset(R, 0, 9 * sizeof(double));
	if (s < 1e-12) {
		R[0][0] = 1, R[1][1] = c > 0 ? 1 : -1, R[2][2] = c > 0 ? 1 : -1;
		return;
	}
	k[0] /= s, k[1] /= s;
	double K[3][3] = {{0, -k[2], k[1]}, {k[2], 0, -k[0]}, {-k[1], k[0], 0}};
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			double k2 = 0;
			for (int l = 0; l < 3; l++)
				k2 += K[i][l] * K[l][j];
			R[i][j] = (i == j) + s * K[i][j] + (1 - c) * k2;
		}
}

static void rot(double R[3][3], const double a[3], double b[3])
{
	double t[3];
	for (int i = 0; i < 3; i++)
		t[i] = R[i][0] * a[0] + R[i][1] * a[1] + R[i][2] * a[2];
	memcpy(b, t, sizeof t);
}

double route_surface_density(const struct mesh *m)
{
	double auv = 0, a3 = 0;
	for (int f = 0; f < m->nf; f++) {
		const double *p = m->uv + 2 * m->tri[3 * f], *q = m->uv + 2 * m->tri[3 * f + 1],
		             *r = m->uv + 2 * m->tri[3 * f + 2];
		auv += 0.5 * fabs((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]));
		a3 += mesh_face_area(m, f);
	}
	return a3 > 0 ? auv / a3 : 0;
}

/* least squares u = a0 + a1 x + a2 y over the vertices, area-weighted */
static int affine_fit(const struct mesh *m, double A[2][3])
{
	double M[3][3] = {{0}}, r[2][3] = {{0}};
	double *w = xcalloc(m->nv, sizeof *w);
	for (int f = 0; f < m->nf; f++)
		for (int k = 0; k < 3; k++)
			w[m->tri[3 * f + k]] += mesh_face_area(m, f);
	for (int i = 0; i < m->nv; i++) {
		double b[3] = {1, m->xyz[3 * i], m->xyz[3 * i + 1]};
		for (int a = 0; a < 3; a++) {
			for (int c = 0; c < 3; c++)
				M[a][c] += w[i] * b[a] * b[c];
			for (int fl = 0; fl < 2; fl++)
				r[fl][a] += w[i] * b[a] * m->uv[2 * i + fl];
		}
	}
	free(w);
	double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
	             M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
	if (!(fabs(det) > 1e-300))
		return -1;
	for (int fl = 0; fl < 2; fl++)
		for (int a = 0; a < 3; a++) {
			/* Cramer: column a replaced by r */
			double T[3][3];
			memcpy(T, M, sizeof T);
			for (int c = 0; c < 3; c++)
				T[c][a] = r[fl][c];
			A[fl][a] = (T[0][0] * (T[1][1] * T[2][2] - T[1][2] * T[2][1]) - T[0][1] * (T[1][0] * T[2][2] - T[1][2] * T[2][0]) +
			            T[0][2] * (T[1][0] * T[2][1] - T[1][1] * T[2][0])) / det;
		}
	return 0;
}

/* The stretch prior's targets (thesis 4.4.3): the mean of u_x, u_y, v_x, v_y
 * over the surface seen from the base, each triangle's gradient of its linear
 * (u, v) in the projection weighted by its signed projected area (so the mean is
 * the boundary integral of (u, v) and folds cancel). */
static int mean_slopes(const struct mesh *m, double S[2][2])
{
	double area = 0, acc[2][2] = {{0, 0}, {0, 0}};
	for (int f = 0; f < m->nf; f++) {
		const int *t = m->tri + 3 * f;
		const double *a = m->xyz + 3 * t[0], *b = m->xyz + 3 * t[1], *c = m->xyz + 3 * t[2];
		double e1[2] = {b[0] - a[0], b[1] - a[1]}, e2[2] = {c[0] - a[0], c[1] - a[1]};
		double det = e1[0] * e2[1] - e1[1] * e2[0];   /* twice the signed projected area */
		if (det == 0)
			continue;
		for (int fl = 0; fl < 2; fl++) {
			double d1 = m->uv[2 * t[1] + fl] - m->uv[2 * t[0] + fl], d2 = m->uv[2 * t[2] + fl] - m->uv[2 * t[0] + fl];
			/* grad . e1 = d1, grad . e2 = d2, times det: area-weighted already */
			acc[fl][0] += 0.5 * (d1 * e2[1] - d2 * e1[1]);
			acc[fl][1] += 0.5 * (d2 * e1[0] - d1 * e2[0]);
		}
		area += 0.5 * det;
	}
	if (!(fabs(area) > 0))
		return -1;
	for (int fl = 0; fl < 2; fl++)
		for (int ax = 0; ax < 2; ax++)
			S[fl][ax] = acc[fl][ax] / area;
	return 0;
}

static void grid_for(struct route_grid *g, const double lo[3], const double hi[3], double zb, double h, int M)
{
	g->h = h;
	g->o[0] = lo[0] - M * h, g->o[1] = lo[1] - M * h, g->o[2] = zb - M * h;
	g->nx = (int)ceil((hi[0] - lo[0]) / h - 1e-9) + 2 * M + 1;
	g->ny = (int)ceil((hi[1] - lo[1]) / h - 1e-9) + 2 * M + 1;
	g->nz = (int)ceil((hi[2] - zb) / h - 1e-9) + 2 * M + 1;
	g->kb = M;
}

struct samp {
	double x[3], uv[2], n[3], d;
};

/* Face f's candidates at a quarter voxel; one sample per cell survives (the one
 * nearest the cell's centre), so no cell is asked for more than its nodes can give */
static void face_samples(const struct route_grid *g, const struct mesh *m, const double *nrm, int f,
                         struct samp *best, unsigned char *has)
{
	const int *t = m->tri + 3 * f;
	double e = 0;
	for (int k = 0; k < 3; k++) {
		const double *a = m->xyz + 3 * t[k], *b = m->xyz + 3 * t[(k + 1) % 3];
		e = fmax(e, sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])));
	}
	int s = (int)ceil(e / (0.25 * g->h));
	if (s < 1)
		s = 1;
	for (int i = 0; i < s; i++)
		for (int j = 0; i + j < s; j++)
			for (int up = 0; up < 2 && i + j + up < s; up++) {
				/* centroid of a sub-triangle of the s x s subdivision */
				double b1 = (i + (up ? 2.0 : 1.0) / 3) / s, b2 = (j + (up ? 2.0 : 1.0) / 3) / s, b0 = 1 - b1 - b2;
				struct samp c;
				int ci[3];
				for (int d = 0; d < 3; d++) {
					c.x[d] = b0 * m->xyz[3 * t[0] + d] + b1 * m->xyz[3 * t[1] + d] + b2 * m->xyz[3 * t[2] + d];
					c.n[d] = b0 * nrm[3 * t[0] + d] + b1 * nrm[3 * t[1] + d] + b2 * nrm[3 * t[2] + d];
					ci[d] = (int)floor((c.x[d] - g->o[d]) / g->h);
				}
				if (ci[0] < 0 || ci[1] < 0 || ci[2] < 0 || ci[0] >= g->nx - 1 || ci[1] >= g->ny - 1 || ci[2] >= g->nz - 1)
					continue;
				for (int d = 0; d < 2; d++)
					c.uv[d] = b0 * m->uv[2 * t[0] + d] + b1 * m->uv[2 * t[1] + d] + b2 * m->uv[2 * t[2] + d];
				c.d = 0;
				for (int d = 0; d < 3; d++) {
					double q = c.x[d] - (g->o[d] + (ci[d] + 0.5) * g->h);
					c.d += q * q;
				}
				size_t cell = ((size_t)ci[2] * (g->ny - 1) + ci[1]) * (g->nx - 1) + ci[0];
				if (!has[cell] || c.d < best[cell].d)
					best[cell] = c, has[cell] = 1;
			}
}

/* The samples kept so far, in buckets of side sep: heads and links by cell */
struct disk {
	double sep;
	int bn[3];
	long *head, *next;
};

/* is s at least sep from every sample kept? (b: its bucket) */
static int disk_clear(const struct disk *k, const struct route_grid *g, const struct samp *best,
                      const struct samp *s, size_t *b)
{
	int bi[3];
	for (int d = 0; d < 3; d++)
		bi[d] = (int)((s->x[d] - g->o[d]) / k->sep);
	for (int dz = -1; dz <= 1; dz++)
		for (int dy = -1; dy <= 1; dy++)
			for (int dx = -1; dx <= 1; dx++) {
				int q[3] = {bi[0] + dx, bi[1] + dy, bi[2] + dz};
				if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= k->bn[0] || q[1] >= k->bn[1] || q[2] >= k->bn[2])
					continue;
				for (long c = k->head[((size_t)q[2] * k->bn[1] + q[1]) * k->bn[0] + q[0]]; c >= 0; c = k->next[c]) {
					double dd = 0;
					for (int d = 0; d < 3; d++)
						dd += (best[c].x[d] - s->x[d]) * (best[c].x[d] - s->x[d]);
					if (dd < k->sep * k->sep)
						return 0;
				}
			}
	*b = ((size_t)bi[2] * k->bn[1] + bi[1]) * k->bn[0] + bi[0];
	return 1;
}

/* sample s's rows: the field's value is its (u, v), and its gradient along the
 * surface normal is zero */
static void sample_rows(struct route_problem *p, const struct samp *s)
{
	struct route_row r = {0};
	double w[3][8], l;
	r.field = FIELD_BOTH, r.op = ROW_EQ, r.augment = 1, r.n = 8;
	route_trilinear(&p->g, s->x, -1, r.idx, r.c);
	r.b[0] = s->uv[0], r.b[1] = s->uv[1];
	route_add_row(p, &r);
	l = sqrt(s->n[0] * s->n[0] + s->n[1] * s->n[1] + s->n[2] * s->n[2]);
	if (!(l > 0))
		return;
	for (int d = 0; d < 3; d++)
		route_trilinear(&p->g, s->x, d, r.idx, w[d]);
	for (int a = 0; a < 8; a++)
		r.c[a] = (s->n[0] * w[0][a] + s->n[1] * w[1][a] + s->n[2] * w[2][a]) / l;
	r.b[0] = r.b[1] = 0;
	route_add_row(p, &r);
}

static void surface_rows(struct route_problem *p, const struct mesh *m, const double *nrm)
{
	const struct route_grid *g = &p->g;
	size_t ncell = (size_t)(g->nx - 1) * (g->ny - 1) * (g->nz - 1);
	struct samp *best = xcalloc(ncell, sizeof *best);
	unsigned char *has = xcalloc(ncell, 1);
	for (int f = 0; f < m->nf; f++) {
		face_samples(g, m, nrm, f, best, has);
		if ((f & 255) == 255 || f == m->nf - 1)
			progress("sampling the surface", f + 1, m->nf);
	}
	progress_end();
	/* then a greedy Poisson-disk pass in cell order: samples at least `sep` apart.
	 * Two constraints per sample must stay well below the nodes around the
	 * surface, or the rows become dependent and, the surface being curved,
	 * inconsistent */
	struct disk k = {.sep = p->sample_sep * g->h};
	k.bn[0] = (int)ceil((g->nx - 1) * g->h / k.sep) + 1, k.bn[1] = (int)ceil((g->ny - 1) * g->h / k.sep) + 1;
	k.bn[2] = (int)ceil((g->nz - 1) * g->h / k.sep) + 1;
	size_t nb = (size_t)k.bn[0] * k.bn[1] * k.bn[2], b;
	k.head = xmalloc(nb * sizeof *k.head), k.next = xmalloc(ncell * sizeof *k.next);
	for (size_t i = 0; i < nb; i++)
		k.head[i] = -1;
	for (size_t cell = 0; cell < ncell; cell++) {
		if (!has[cell] || !disk_clear(&k, g, best, &best[cell], &b))
			continue;
		k.next[cell] = k.head[b], k.head[b] = (long)cell;
		sample_rows(p, &best[cell]);
	}
	free(k.head);
	free(k.next);
	p->nsurf = p->nrows;
	free(best);
	free(has);
}

static void base_rows(struct route_problem *p)
{
	const struct route_grid *g = &p->g;
	size_t N = route_nodes(g);
	for (int j = 0; j < g->ny; j++)
		for (int i = 0; i < g->nx; i++) {
			struct route_row r = {0};
			double x = g->o[0] + i * g->h, y = g->o[1] + j * g->h;
			r.field = FIELD_BOTH, r.op = ROW_EQ, r.augment = 1;
			r.idx[0] = GIDX(g, i, j, g->kb), r.c[0] = 1, r.n = 1;
			if (p->layout) {
				double hb[TPS_COEF];
				tps_basis(&p->tps, x, y, hb);
				for (int a = 0; a < TPS_COEF; a++)
					r.idx[1 + a] = N + a, r.c[1 + a] = -hb[a];
				r.n = 1 + TPS_COEF;
			} else
				for (int f = 0; f < 2; f++)
					r.b[f] = p->affine[f][0] + p->affine[f][1] * x + p->affine[f][2] * y;
			route_add_row(p, &r);
			/* fibres leave the base along its normal: du/dz = 0, centred */
			struct route_row d = {0};
			d.field = FIELD_BOTH, d.op = ROW_EQ, d.augment = 1, d.n = 2;
			d.idx[0] = GIDX(g, i, j, g->kb + 1), d.c[0] = 1;
			d.idx[1] = GIDX(g, i, j, g->kb - 1), d.c[1] = -1;
			route_add_row(p, &d);
		}
}

static int path_rows(struct route_problem *p, const struct route_opts *o, double R[3][3], char *err, size_t errlen)
{
	const struct route_grid *g = &p->g;
	for (int k = 0; k < o->npaths; k++) {
		const struct route_path *q = &o->paths[k];
		struct route_row r = {0};
		if (q->op == ROW_EQ) {
			double x[3];
			rot(R, q->a, x);
			if (route_trilinear(g, x, -1, r.idx, r.c) < 0)
				ERRF("relay point %d (%g, %g, %g) lies outside the grid", k + 1, q->a[0], q->a[1], q->a[2]);
			r.n = 8, r.op = ROW_EQ, r.field = q->field;
			r.augment = q->field == FIELD_BOTH;
			/* a one-field relay carries its value in value[0] */
			r.b[0] = q->value[0];
			r.b[1] = q->field == FIELD_BOTH ? q->value[1] : q->value[0];
			route_add_row(p, &r);
			continue;
		}
		int count = 0;
		double Rt[3][3];
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++)
				Rt[i][j] = R[j][i];
		for (int kz = 0; kz < g->nz; kz++)
			for (int j = 0; j < g->ny; j++)
				for (int i = 0; i < g->nx; i++) {
					double x[3] = {g->o[0] + i * g->h, g->o[1] + j * g->h, g->o[2] + kz * g->h}, y[3];
					rot(Rt, x, y);  /* back to the mesh's frame, where the box is given */
					int in = 1;
					for (int d = 0; d < 3; d++)
						in &= y[d] >= fmin(q->a[d], q->b[d]) && y[d] <= fmax(q->a[d], q->b[d]);
					if (!in)
						continue;
					struct route_row w = {0};
					w.n = 1, w.idx[0] = GIDX(g, i, j, kz), w.c[0] = 1;
					w.op = q->op, w.field = q->field, w.b[0] = w.b[1] = q->value[0];
					route_add_row(p, &w);
					count++;
				}
		if (!count)
			ERRF("wall %d holds no grid node", k + 1);
	}
	return 0;
}

/* The base's direction: given (--axis), or the surface's area-weighted mean
 * normal; m and its normals n rotated so that it is +z, lo and hi their box. */
static int frame_to_base(struct mesh *m, double *n, const struct route_opts *o, double R[3][3], double lo[3],
                         double hi[3], char *err, size_t errlen)
{
	double ax[3] = {0, 0, 0}, l;
	if (o->axis == 0) {
		for (int f = 0; f < m->nf; f++) {
			double fn[3], a = mesh_face_area(m, f);
			mesh_face_normal(m, f, fn);
			for (int d = 0; d < 3; d++)
				ax[d] += a * fn[d];
		}
	} else
		ax[(o->axis - 1) / 2] = (o->axis - 1) % 2 ? -1 : 1;
	l = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
	if (!(l > 1e-9 * (1 + fabs(ax[0]) + fabs(ax[1]) + fabs(ax[2]))))
		ERRF("the surface faces no direction on average: choose the base with --axis");
	for (int d = 0; d < 3; d++)
		ax[d] /= l;
	rotation_to_z(ax, R);
	for (int d = 0; d < 3; d++)
		lo[d] = INFINITY, hi[d] = -INFINITY;
	for (int i = 0; i < m->nv; i++) {
		rot(R, m->xyz + 3 * i, m->xyz + 3 * i);
		rot(R, n + 3 * i, n + 3 * i);
		for (int d = 0; d < 3; d++)
			lo[d] = fmin(lo[d], m->xyz[3 * i + d]), hi[d] = fmax(hi[d], m->xyz[3 * i + d]);
	}
	return 0;
}

/* A given base map: the grid must also hold the base region it names, the
 * preimage of the surface's (u, v) box. */
static int affine_region(const struct mesh *m, const double (*A)[3], double lo[3], double hi[3], char *err,
                         size_t errlen)
{
	double det = A[0][1] * A[1][2] - A[0][2] * A[1][1], ul[2] = {INFINITY, INFINITY}, uh[2] = {-INFINITY, -INFINITY};
	if (!(fabs(det) > 0))
		ERRF("--base-affine is singular: two fibres would share a base point");
	for (int i = 0; i < m->nv; i++)
		for (int d = 0; d < 2; d++)
			ul[d] = fmin(ul[d], m->uv[2 * i + d]), uh[d] = fmax(uh[d], m->uv[2 * i + d]);
	for (int c = 0; c < 4; c++) {
		double du = (c & 1 ? uh[0] : ul[0]) - A[0][0], dv = (c & 2 ? uh[1] : ul[1]) - A[1][0];
		double x = (A[1][2] * du - A[0][2] * dv) / det, y = (-A[1][1] * du + A[0][1] * dv) / det;
		lo[0] = fmin(lo[0], x), hi[0] = fmax(hi[0], x), lo[1] = fmin(lo[1], y), hi[1] = fmax(hi[1], y);
	}
	return 0;
}

/* The grid over lo..hi with the base below: its spacing given, or the one whose
 * grid has about o->voxels nodes; the base's gap given, placed at --base-z, or a
 * quarter of the extent and at least the margin; refused when it would meet the
 * surface, or the grid is too coarse or too big. */
static int grid_setup(struct route_problem *p, const struct route_opts *o, const double lo[3], const double hi[3],
                      char *err, size_t errlen)
{
	double ext = fmax(hi[0] - lo[0], hi[1] - lo[1]), h = o->spacing, gap, zb, N, need;
	int M = o->margin;
	struct route_grid *g = &p->g;
	if (!(ext > 0))
		ERRF("the surface has no extent across the base");
	if (!(h > 0)) {
		double a = ext * 1e-4, b = ext;
		for (int it = 0; it < 100; it++) {
			double mid = sqrt(a * b);
			gap = o->base_gap > 0 ? o->base_gap : fmax(0.25 * ext, (M + 1) * mid);
			grid_for(g, lo, hi, o->has_base_z ? fmin(o->base_z, lo[2]) : lo[2] - gap, mid, M);
			if ((double)route_nodes(g) > o->voxels)
				a = mid;
			else
				b = mid;
		}
		h = b;
	}
	gap = o->base_gap > 0 ? o->base_gap : fmax(0.25 * ext, (M + 1) * h);
	zb = lo[2] - gap;
	if (o->has_base_z) {
		zb = o->base_z, gap = lo[2] - zb;
		if (gap < 2 * h)
			ERRF("the base at z = %g meets the surface (its lowest point is at z = %g; the base "
			     "must be two voxels, %.3g mm, below it)", zb, lo[2], 2 * h);
	}
	if (gap < 2 * h)
		ERRF("the base is %.3g mm below the surface, closer than two voxels (%.3g mm): it would "
		     "intersect the surface's cells", gap, 2 * h);
	grid_for(g, lo, hi, zb, h, M);
	if (g->nx < 8 || g->ny < 8 || g->nz < 8)
		ERRF("grid %d x %d x %d is too coarse (8 nodes a side at least): lower --spacing", g->nx, g->ny, g->nz);
	N = (double)g->nx * g->ny * g->nz;
	/* before the rows exist: the supernodal factor's fill grows about as 10 N^1.5
	 * doubles on these grids (8 to 9.3 N^1.5 measured at 10k and 45k voxels, plus
	 * CHOLMOD's update block), then the energy rows; route_solve checks the exact
	 * figure from the symbolic factor */
	need = 8.0 * 10 * pow(N, 1.5) + 8.0 * 63 * N + ROUTE_BASE_BYTES;
	if (N > 2e8 || need > o->max_bytes)
		ERRF("a grid of %d x %d x %d = %.0f voxels needs about %.1f GiB (limit %.1f GiB): use a "
		     "coarser --spacing", g->nx, g->ny, g->nz, N, need / (1 << 30), o->max_bytes / (1 << 30));
	return 0;
}

int route_setup(struct route_problem *p, struct mesh *m, double *n, const struct route_opts *o,
                double R[3][3], char *err, size_t errlen)
{
	double lo[3], hi[3];
	const struct route_grid *g = &p->g;
	memset(p, 0, sizeof *p);
	if (frame_to_base(m, n, o, R, lo, hi, err, errlen) < 0 ||
	    (o->has_affine && affine_region(m, o->affine, lo, hi, err, errlen) < 0))
		return -1;
	/* the unit of length the weights are for, before any room is added: a 32nd
	 * of the surface's extent, about the voxel of the thesis's grids */
	p->length = fmax(hi[0] - lo[0], hi[1] - lo[1]) / ROUTE_UNIT_DIVISOR;
	for (int d = 0; d < 2; d++)
		lo[d] -= o->room, hi[d] += o->room;
	if (grid_setup(p, o, lo, hi, err, errlen) < 0)
		return -1;
	p->sample_sep = o->sample_sep;
	p->energy = o->energy, p->wk = o->wk, p->ws = o->ws, p->layout = o->layout;
	if (o->has_affine)
		memcpy(p->affine, o->affine, sizeof p->affine);
	else if (affine_fit(m, p->affine) < 0 && !o->layout)
		ERRF("the surface's (u, v) does not follow its position over the base: give --base-affine or --base-layout");
	if (o->stretch_fit || mean_slopes(m, p->stretch) < 0)
		for (int fl = 0; fl < 2; fl++)
			p->stretch[fl][0] = p->affine[fl][1], p->stretch[fl][1] = p->affine[fl][2];
	double blo[2] = {g->o[0], g->o[1]}, bhi[2] = {g->o[0] + (g->nx - 1) * g->h, g->o[1] + (g->ny - 1) * g->h};
	tps_init(&p->tps, blo, bhi);
	p->nvar = route_nodes(g) + (o->layout ? TPS_COEF : 0);
	surface_rows(p, m, n);
	base_rows(p);
	return path_rows(p, o, R, err, errlen);
}
