/* mesh_obj.c: the C half of mesh.h: OBJ with texture coordinates (CGAL's reader drops
 * vt), geometric checks and normals. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mesh.h"
#include "util.h"

static int obj_index(const char *tok, int n, int which)
{
	/* "v", "v/vt", "v//vn" or "v/vt/vn"; negative indices count from the end */
	const char *s = tok;
	long k;
	char *end;
	for (int i = 0; i < which; i++) {
		s = strchr(s, '/');
		if (!s)
			return -2;
		s++;
	}
	if (*s == '/' || *s == 0)
		return -2;
	k = strtol(s, &end, 10);
	if (end == s)
		return -3;
	if (k < 0)
		k += n + 1;
	return k >= 1 && k <= n ? (int)k - 1 : -3;
}

/* What the reader gathers besides the mesh: the texture coordinates and each
 * face corner's, resolved at the end (vertices may follow the faces in OBJ) */
struct obj_read {
	struct mesh *m;
	double *vt;
	int nvt, cvt, cv, cf, anyvt, *tvt;
};

/* "f a b c ...": a fan of triangles */
static int obj_face(struct obj_read *o, char *line, int lineno, char *err, size_t errlen)
{
	struct mesh *m = o->m;
	int idx[256], tix[256], k = 0;
	char *save, *tok = strtok_r(line + 2, " \t\r\n", &save);
	for (; tok && k < 256; tok = strtok_r(NULL, " \t\r\n", &save), k++) {
		idx[k] = obj_index(tok, m->nv, 0);
		tix[k] = obj_index(tok, o->nvt, 1);
		if (idx[k] < 0)
			ERRF("line %d: a face refers to a vertex that does not exist", lineno);
		if (tix[k] == -3)
			ERRF("line %d: a face refers to a texture coordinate that does not exist", lineno);
	}
	if (k < 3)
		ERRF("line %d: a face needs at least 3 vertices", lineno);
	for (int i = 0; i < k; i++)
		o->anyvt |= tix[i] >= 0;
	for (int i = 1; i + 1 < k; i++) {
		if (m->nf == o->cf) {
			o->cf = o->cf ? 2 * o->cf : 1024;
			m->tri = xreallocarray(m->tri, o->cf, 3 * sizeof(int));
			o->tvt = xreallocarray(o->tvt, o->cf, 3 * sizeof(int));
		}
		int c[3] = {0, i, i + 1};
		for (int q = 0; q < 3; q++)
			m->tri[3 * m->nf + q] = idx[c[q]], o->tvt[3 * m->nf + q] = tix[c[q]];
		m->nf++;
	}
	return 0;
}

static int obj_line(struct obj_read *o, char *line, int lineno, char *err, size_t errlen)
{
	struct mesh *m = o->m;
	if (!strncmp(line, "v ", 2)) {
		if (m->nv == o->cv)
			o->cv = o->cv ? 2 * o->cv : 1024, m->xyz = xreallocarray(m->xyz, o->cv, 3 * sizeof(double));
		if (sscanf(line + 2, "%lf %lf %lf", m->xyz + 3 * m->nv, m->xyz + 3 * m->nv + 1, m->xyz + 3 * m->nv + 2) != 3)
			ERRF("line %d: a vertex needs three coordinates", lineno);
		m->nv++;
	} else if (!strncmp(line, "vt ", 3)) {
		if (o->nvt == o->cvt)
			o->cvt = o->cvt ? 2 * o->cvt : 1024, o->vt = xreallocarray(o->vt, o->cvt, 2 * sizeof(double));
		if (sscanf(line + 3, "%lf %lf", o->vt + 2 * o->nvt, o->vt + 2 * o->nvt + 1) != 2)
			ERRF("line %d: a texture coordinate needs u and v", lineno);
		o->nvt++;
	} else if (!strncmp(line, "f ", 2)) {
		return obj_face(o, line, lineno, err, errlen);
	}
	return 0;
}

/* one (u, v) per vertex, from its corners': routing needs a continuous map */
static int obj_uv(struct obj_read *o, char *err, size_t errlen)
{
	struct mesh *m = o->m;
	m->uv = xmalloc((size_t)m->nv * 2 * sizeof(double));
	for (int j = 0; j < 2 * m->nv; j++)
		m->uv[j] = NAN;
	for (int c = 0; c < 3 * m->nf; c++) {
		double *u = m->uv + 2 * m->tri[c];
		int t = o->tvt[c];
		if (t < 0)
			continue;
		if (!isnan(u[0]) && (u[0] != o->vt[2 * t] || u[1] != o->vt[2 * t + 1]))
			ERRF("vertex %d has two texture coordinates (a seam); routing needs one (u, v) per vertex",
			     m->tri[c] + 1);
		u[0] = o->vt[2 * t], u[1] = o->vt[2 * t + 1];
	}
	for (int i = 0; i < m->nv; i++)
		if (isnan(m->uv[2 * i]))
			ERRF("vertex %d has no texture coordinate while others do", i + 1);
	return 0;
}

int mesh_read_obj(const char *path, struct mesh *m, char *err, size_t errlen)
{
	FILE *fp = fopen(path, "r");
	char line[4096];
	struct obj_read o = {.m = m};
	int lineno = 0;
	memset(m, 0, sizeof *m);
	if (!fp) {
		snprintf(err, errlen, "cannot open: %s", strerror(errno));
		return -1;
	}
	while (fgets(line, sizeof line, fp))
		if (obj_line(&o, line, ++lineno, err, errlen) < 0)
			goto fail;
	if (ferror(fp))
		ERRF_GOTO(fail, "read error");
	fclose(fp);
	fp = NULL;
	if (m->nv == 0 || m->nf == 0)
		ERRF_GOTO(fail, "no vertices or no faces");
	if (o.anyvt && obj_uv(&o, err, errlen) < 0)
		goto fail;
	free(o.vt);
	free(o.tvt);
	return 0;
fail:
	if (fp)
		fclose(fp);
	free(o.vt);
	free(o.tvt);
	mesh_free(m);
	return -1;
}

void mesh_free(struct mesh *m)
{
	free(m->xyz);
	free(m->uv);
	free(m->tri);
	memset(m, 0, sizeof *m);
}

static void face_cross(const struct mesh *m, int f, double c[3])
{
	const double *a = m->xyz + 3 * m->tri[3 * f], *b = m->xyz + 3 * m->tri[3 * f + 1],
	             *d = m->xyz + 3 * m->tri[3 * f + 2];
	double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
	c[0] = e1[1] * e2[2] - e1[2] * e2[1];
	c[1] = e1[2] * e2[0] - e1[0] * e2[2];
	c[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

double mesh_face_area(const struct mesh *m, int f)
{
	double c[3];
	face_cross(m, f, c);
	return 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
}

int mesh_drop_unused(struct mesh *m)
{
	int *to = xmalloc((size_t)(m->nv > 0 ? m->nv : 1) * sizeof *to), n = 0;
	for (int i = 0; i < m->nv; i++)
		to[i] = -1;
	for (int i = 0; i < 3 * m->nf; i++)
		to[m->tri[i]] = 0;
	for (int i = 0; i < m->nv; i++)
		if (to[i] == 0) {
			to[i] = n;
			memmove(m->xyz + 3 * n, m->xyz + 3 * i, 3 * sizeof *m->xyz);
			if (m->uv)
				memmove(m->uv + 2 * n, m->uv + 2 * i, 2 * sizeof *m->uv);
			n++;
		}
	for (int i = 0; i < 3 * m->nf; i++)
		m->tri[i] = to[m->tri[i]];
	free(to);
	int dropped = m->nv - n;
	m->nv = n;
	return dropped;
}

double mesh_extent(const struct mesh *m)
{
	double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, e = 0;
	for (int i = 0; i < m->nv; i++)
		for (int d = 0; d < 3; d++)
			lo[d] = fmin(lo[d], m->xyz[3 * i + d]), hi[d] = fmax(hi[d], m->xyz[3 * i + d]);
	for (int d = 0; d < 3; d++)
		e = fmax(e, hi[d] - lo[d]);
	return e;
}

void mesh_face_normal(const struct mesh *m, int f, double n[3])
{
	double c[3], l;
	face_cross(m, f, c);
	l = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
	for (int k = 0; k < 3; k++)
		n[k] = l > 0 ? c[k] / l : 0;
}

int mesh_check_geometry(const struct mesh *m, char *err, size_t errlen)
{
	double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, d2 = 0;
	for (int i = 0; i < 3 * m->nv; i++) {
		if (!isfinite(m->xyz[i])) {
			snprintf(err, errlen, "vertex %d has a coordinate that is not a finite number", i / 3 + 1);
			return -1;
		}
		lo[i % 3] = fmin(lo[i % 3], m->xyz[i]), hi[i % 3] = fmax(hi[i % 3], m->xyz[i]);
	}
	if (m->uv)
		for (int i = 0; i < 2 * m->nv; i++)
			if (!isfinite(m->uv[i])) {
				snprintf(err, errlen, "vertex %d has a (u, v) that is not finite", i / 2 + 1);
				return -1;
			}
	for (int k = 0; k < 3; k++)
		d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
	for (int f = 0; f < m->nf; f++) {
		for (int k = 0; k < 3; k++)
			if (m->tri[3 * f + k] < 0 || m->tri[3 * f + k] >= m->nv) {
				snprintf(err, errlen, "face %d refers to a vertex that does not exist", f + 1);
				return -1;
			}
		/* degenerate: the area is rounding noise at the model's scale */
		if (mesh_face_area(m, f) <= 1e-12 * d2) {
			snprintf(err, errlen, "face %d is degenerate (zero area)", f + 1);
			return -1;
		}
	}
	return 0;
}

void mesh_vertex_normals(const struct mesh *m, double *n, int smooth)
{
	double *t;
	memset(n, 0, sizeof(double) * 3 * m->nv);
	for (int f = 0; f < m->nf; f++) {
		double c[3];
		face_cross(m, f, c);   /* |c| = twice the area: area weighting for free */
		for (int k = 0; k < 3; k++)
			for (int j = 0; j < 3; j++)
				n[3 * m->tri[3 * f + k] + j] += c[j];
	}
	t = xmalloc(sizeof(double) * 3 * m->nv);
	for (int it = 0; it <= smooth; it++) {
		for (int i = 0; i < m->nv; i++) {
			double l = sqrt(n[3 * i] * n[3 * i] + n[3 * i + 1] * n[3 * i + 1] + n[3 * i + 2] * n[3 * i + 2]);
			for (int j = 0; j < 3; j++)
				n[3 * i + j] = l > 0 ? n[3 * i + j] / l : 0;
		}
		if (it == smooth)
			break;
		/* one Jacobi round over the face graph: each vertex averages its neighbours */
		memcpy(t, n, sizeof(double) * 3 * m->nv);
		for (int f = 0; f < m->nf; f++)
			for (int k = 0; k < 3; k++) {
				int a = m->tri[3 * f + k], b = m->tri[3 * f + (k + 1) % 3];
				for (int j = 0; j < 3; j++)
					t[3 * a + j] += n[3 * b + j], t[3 * b + j] += n[3 * a + j];
			}
		memcpy(n, t, sizeof(double) * 3 * m->nv);
	}
	free(t);
}
