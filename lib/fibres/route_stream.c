/* route_stream.c: route's four frames (formats/route.md), written by route_write
 * and read into a fibre field by fibre_field_read, with the checks a reader owes
 * its input. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs.h"
#include "fibre.h"
#include "util.h"

static const char *meta_need(const struct afs_reader *r, const struct afs_frame *f, const char *k, char *err,
                             size_t errlen)
{
	const char *v = afs_meta_get(f, k);
	if (!v)
		afs_errf(r, err, errlen, "the %s frame has no %s= (not route's output?)", f->kind, k);
	return v;
}

static double *table(struct afs_reader *r, struct afs_frame *f, const char *name, int cols, int64_t *rows, char *err,
                     size_t errlen)
{
	size_t n;
	const char *t;
	if (afs_next(r, f, "table", err, errlen) < 0)
		return NULL;
	t = afs_meta_get(f, "table");
	if (!t || strcmp(t, name))
		afs_errf(r, err, errlen, "expected route's %s table, found %s", name, t ? t : "a table without table=");
	else if (f->axis[1].count != cols)
		afs_errf(r, err, errlen, "the %s table has %lld columns, expected %d", name, (long long)f->axis[1].count, cols);
	else {
		*rows = f->axis[0].count;
		return afs_read_all_f64(r, f, &n, err, errlen);
	}
	afs_frame_free(f);
	return NULL;
}

/* The grid frame: its axes, base.k and the u, v values. */
static int read_grid(struct afs_reader *r, struct fibre_field *F, char *err, size_t errlen)
{
	struct afs_frame f;
	struct route_grid *g = &F->g;
	const char *kb, *unit;
	char *end;
	long k;
	size_t n;
	int rc = -1;
	if (afs_next(r, &f, "grid", err, errlen) < 0)
		return -1;
	if (f.axis[3].count != 2 || !f.axis[3].labels || strcmp(f.axis[3].labels[0], "u") || strcmp(f.axis[3].labels[1], "v"))
		AFS_ERRF_GOTO(r, done, "the grid needs channels u v");
	g->nz = (int)f.axis[0].count, g->ny = (int)f.axis[1].count, g->nx = (int)f.axis[2].count;
	g->h = f.axis[2].b;
	if (fabs(f.axis[0].b - g->h) > 1e-9 * g->h || fabs(f.axis[1].b - g->h) > 1e-9 * g->h)
		AFS_ERRF_GOTO(r, done, "the grid's spacing differs between axes");
	if (g->nx < 2 || g->ny < 2 || g->nz < 2)
		AFS_ERRF_GOTO(r, done, "the grid needs two nodes on every axis");
	g->o[0] = f.axis[2].a, g->o[1] = f.axis[1].a, g->o[2] = f.axis[0].a;
	if (!(kb = meta_need(r, &f, "base.k", err, errlen)))
		goto done;
	k = strtol(kb, &end, 10);
	if (end == kb || *end || k < 1 || k > g->nz - 2)
		AFS_ERRF_GOTO(r, done, "base.k '%s' is not a node layer in [1, %d]", kb, g->nz - 2);
	g->kb = (int)k;
	F->zb = g->o[2] + g->kb * g->h;
	unit = afs_meta_get(&f, "surface.unit");
	snprintf(F->unit, sizeof F->unit, "%s", unit ? unit : "");
	if ((F->uv = afs_read_all_f64(r, &f, &n, err, errlen)))
		rc = 0;
done:
	afs_frame_free(&f);
	return rc;
}

/* The base table: the thin-plate spline's rectangle and coefficients. */
static int read_base(struct afs_reader *r, struct fibre_field *F, char *err, size_t errlen)
{
	struct afs_frame f;
	int64_t rows;
	double rect[4], *b = table(r, &f, "base", 4, &rows, err, errlen);
	const char *tr, *kind;
	int rc = -1, end = 0;
	if (!b)
		return -1;
	if (rows != TPS_COEF)
		AFS_ERRF_GOTO(r, done, "the base table has %lld rows, expected %d", (long long)rows, TPS_COEF);
	if (!(tr = meta_need(r, &f, "tps.rect", err, errlen)))
		goto done;
	if (sscanf(tr, "%lf,%lf,%lf,%lf%n", &rect[0], &rect[1], &rect[2], &rect[3], &end) != 4 || tr[end] ||
	    !(rect[2] > rect[0]) || !(rect[3] > rect[1]))
		AFS_ERRF_GOTO(r, done, "tps.rect must be four numbers lo_x,lo_y,hi_x,hi_y");
	tps_init(&F->tps, rect, rect + 2);
	kind = afs_meta_get(&f, "base.kind");
	F->base_layout = kind && !strcmp(kind, "layout");
	for (int i = 0; i < TPS_COEF; i++)
		F->alpha[0][i] = b[4 * i + 2], F->alpha[1][i] = b[4 * i + 3];
	rc = 0;
done:
	free(b);
	afs_frame_free(&f);
	return rc;
}

/* The surface: its vertices (position, parameters, normal) and faces. */
static int read_surface(struct afs_reader *r, struct fibre_field *F, char *err, size_t errlen)
{
	struct afs_frame f;
	int64_t rows;
	double *v = table(r, &f, "vertices", 8, &rows, err, errlen), *t;
	if (!v)
		return -1;
	afs_frame_free(&f);
	if (rows < 3) {
		free(v);
		return afs_errf(r, err, errlen, "the surface has fewer than 3 vertices");
	}
	F->m.nv = (int)rows;
	F->m.xyz = xmalloc(rows * 3 * sizeof(double));
	F->m.uv = xmalloc(rows * 2 * sizeof(double));
	F->nrm = xmalloc(rows * 3 * sizeof(double));
	for (int64_t i = 0; i < rows; i++) {
		memcpy(F->m.xyz + 3 * i, v + 8 * i, 3 * sizeof(double));
		memcpy(F->m.uv + 2 * i, v + 8 * i + 3, 2 * sizeof(double));
		memcpy(F->nrm + 3 * i, v + 8 * i + 5, 3 * sizeof(double));
	}
	free(v);
	if (!(t = table(r, &f, "faces", 3, &rows, err, errlen)))
		return -1;
	afs_frame_free(&f);
	if (rows < 1) {
		free(t);
		return afs_errf(r, err, errlen, "the surface has no faces");
	}
	F->m.nf = (int)rows;
	F->m.tri = xmalloc(rows * 3 * sizeof(int));
	for (int64_t i = 0; i < 3 * rows; i++) {
		if (!(t[i] >= 0 && t[i] < F->m.nv) || t[i] != floor(t[i])) {
			free(t);
			return afs_errf(r, err, errlen, "face %lld refers to a vertex that does not exist", (long long)(i / 3 + 1));
		}
		F->m.tri[i] = (int)t[i];
	}
	free(t);
	return 0;
}

int fibre_field_read(struct afs_reader *r, struct fibre_field *F, char *err, size_t errlen)
{
	memset(F, 0, sizeof *F);
	if (read_grid(r, F, err, errlen) < 0 || read_base(r, F, err, errlen) < 0 || read_surface(r, F, err, errlen) < 0)
		return -1;
	return 0;
}

/* Provenance, then the frame and its n values (doubles, or raw of the frame's type). */
static int put_frame(struct afs_writer *w, struct afs_frame *f, const void *data, size_t n, int raw, int argc,
                     char **argv)
{
	int rc;
	afs_meta_provenance(f, argc, argv);
	rc = afs_write_header(w, f) < 0 || (raw ? afs_write_raw(w, data, n) : afs_write_f64(w, data, n)) < 0 ? -1 : 0;
	afs_frame_free(f);
	return rc;
}

static int write_tables(struct afs_writer *w, const struct route_problem *p, const struct mesh *m,
                         const double *nrm, const double *x, int argc, char **argv)
{
	static const char *bcols[] = {"cx", "cy", "alpha_u", "alpha_v", NULL};
	static const char *vcols[] = {"x", "y", "z", "u", "v", "nx", "ny", "nz", NULL};
	static const char *fcols[] = {"a", "b", "c", NULL};
	struct afs_frame f;
	double t[TPS_COEF * 4], *vt;
	int rc;
	size_t N = route_nodes(&p->g);
	const struct tps *tp = &p->tps;
	for (int i = 0; i < TPS_COEF; i++) {
		/* the affine terms' "centre" is the rectangle's, where they are centred */
		t[4 * i] = i < TPS_N * TPS_N ? tp->c[i][0] : 0.5 * (tp->lo[0] + tp->hi[0]);
		t[4 * i + 1] = i < TPS_N * TPS_N ? tp->c[i][1] : 0.5 * (tp->lo[1] + tp->hi[1]);
		for (int fl = 0; fl < 2; fl++) {
			double a;
			if (p->layout)
				a = x[fl * p->nvar + N + i];
			else if (i < TPS_N * TPS_N)
				a = 0;
			else {
				/* the fixed affine base in the basis's centred, scaled terms */
				const double *A = p->affine[fl];
				double cx = 0.5 * (tp->lo[0] + tp->hi[0]), cy = 0.5 * (tp->lo[1] + tp->hi[1]);
				a = i == TPS_N * TPS_N ? A[0] + A[1] * cx + A[2] * cy : A[i - TPS_N * TPS_N] * tp->L;
			}
			t[4 * i + 2 + fl] = a;
		}
	}
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", TPS_COEF);
	afs_axis_labels(afs_add_axis(&f, "col", 4), (char **)bcols);
	afs_meta_set(&f, "table", "base");
	afs_meta_set(&f, "base.kind", p->layout ? "layout" : "fixed");
	afs_meta_setf(&f, "tps.rect", "%.17g,%.17g,%.17g,%.17g", tp->lo[0], tp->lo[1], tp->hi[0], tp->hi[1]);
	if (put_frame(w, &f, t, TPS_COEF * 4, 0, argc, argv) < 0)
		return -1;

	vt = xmalloc((size_t)m->nv * 8 * sizeof *vt);
	for (int i = 0; i < m->nv; i++) {
		memcpy(vt + 8 * i, m->xyz + 3 * i, 3 * sizeof *vt);
		memcpy(vt + 8 * i + 3, m->uv + 2 * i, 2 * sizeof *vt);
		memcpy(vt + 8 * i + 5, nrm + 3 * i, 3 * sizeof *vt);
	}
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", m->nv);
	afs_axis_labels(afs_add_axis(&f, "col", 8), (char **)vcols);
	afs_meta_set(&f, "table", "vertices");
	rc = put_frame(w, &f, vt, (size_t)m->nv * 8, 0, argc, argv);
	free(vt);
	if (rc < 0)
		return -1;

	afs_frame_init(&f, "table", AFS_I32);
	afs_add_axis(&f, "row", m->nf);
	afs_axis_labels(afs_add_axis(&f, "col", 3), (char **)fcols);
	afs_meta_set(&f, "table", "faces");
	return put_frame(w, &f, m->tri, (size_t)m->nf * 3, 1, argc, argv);
}

int route_write(struct afs_writer *w, const struct route_problem *p, const struct route_opts *o,
                 const struct route_report *rep, const struct mesh *m, const double *nrm, const double *x,
                 const double R[3][3], int argc, char **argv)
{
	static const char *ch[] = {"u", "v", NULL};
	struct afs_frame f;
	afs_frame_init(&f, "grid", AFS_F64);
	afs_axis_sampling(afs_add_axis(&f, "z", p->g.nz), AFS_REGULAR, p->g.o[2], p->g.h);
	afs_axis_sampling(afs_add_axis(&f, "y", p->g.ny), AFS_REGULAR, p->g.o[1], p->g.h);
	afs_axis_sampling(afs_add_axis(&f, "x", p->g.nx), AFS_REGULAR, p->g.o[0], p->g.h);
	afs_axis_labels(afs_add_axis(&f, "channel", 2), (char **)ch);
	afs_meta_setf(&f, "base.k", "%d", p->g.kb);
	afs_meta_setf(&f, "base.z", "%.17g", p->g.o[2] + p->g.kb * p->g.h);
	afs_meta_setf(&f, "frame.rotation", "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", R[0][0], R[0][1], R[0][2],
	         R[1][0], R[1][1], R[1][2], R[2][0], R[2][1], R[2][2]);
	afs_meta_set(&f, "energy", o->energy == ENERGY_TRIHARMONIC ? "triharmonic" : "thin-plate");
	afs_meta_setf(&f, "wk", "%.17g", o->wk);
	afs_meta_setf(&f, "ws", "%.17g", o->ws);
	afs_meta_setf(&f, "length", "%.17g", p->length);
	afs_meta_set(&f, "stretch.target", o->stretch_fit ? "fit" : "mean");
	afs_meta_set(&f, "base.kind", o->layout ? "layout" : "fixed");
	afs_meta_setf(&f, "surface.density", "%.17g", route_surface_density(m));
	afs_meta_setf(&f, "surface.samples", "%zu", p->nsurf / 2);
	if (o->unit_from)
		afs_meta_set(&f, "surface.unit", o->unit_from);
	for (int fl = 0; fl < 2; fl++) {
		char k[32];
		snprintf(k, sizeof k, "solver.%c", "uv"[fl]);
		afs_meta_set(&f, k, rep->solver[fl]);
		snprintf(k, sizeof k, "feasibility.%c", "uv"[fl]);
		afs_meta_setf(&f, k, "%.3g", rep->feas[fl]);
		if (rep->iters[fl] >= 0) {
			snprintf(k, sizeof k, "cg_steps.%c", "uv"[fl]);
			afs_meta_setf(&f, k, "%d", rep->iters[fl]);
		}
		snprintf(k, sizeof k, "kkt.%c", "uv"[fl]);
		afs_meta_setf(&f, k, "%.3g", rep->kkt[fl]);
	}
	afs_meta_provenance(&f, argc, argv);
	int rc = afs_write_header(w, &f);
	afs_frame_free(&f);
	/* u and v interleaved, a block of nodes at a time */
	size_t N = route_nodes(&p->g);
	double buf[2 * 4096];
	for (size_t i = 0; i < N && rc == 0; i += 4096) {
		size_t k = N - i < 4096 ? N - i : 4096;
		for (size_t j = 0; j < k; j++)
			buf[2 * j] = x[i + j], buf[2 * j + 1] = x[p->nvar + i + j];
		rc = afs_write_f64(w, buf, 2 * k);
	}
	return rc < 0 ? -1 : write_tables(w, p, m, nrm, x, argc, argv);
}
