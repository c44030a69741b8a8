/* fibre_read.c: route's four frames (formats/route.md) into a fibre field, with
 * the checks a reader owes its input. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "fibre.h"
#include "util.h"

static const char *meta_need(const struct afs_reader *r, const struct afs_frame *f, const char *k)
{
	const char *v = afs_meta_get(f, k);
	if (!v)
		afs_die(r, "the %s frame has no %s= (not route's output?)", f->kind, k);
	return v;
}

static double *table(struct afs_reader *r, struct afs_frame *f, const char *name, int cols, int64_t *rows)
{
	size_t n;
	eafs_next(r, f, "table");
	const char *t = afs_meta_get(f, "table");
	if (!t || strcmp(t, name))
		afs_die(r, "expected route's %s table, found %s", name, t ? t : "a table without table=");
	if (f->axis[1].count != cols)
		afs_die(r, "the %s table has %lld columns, expected %d", name, (long long)f->axis[1].count, cols);
	*rows = f->axis[0].count;
	return eafs_read_all_f64(r, f, &n);
}

void fibre_field_read(struct afs_reader *r, struct fibre_field *F)
{
	struct afs_frame f;
	struct route_grid *g = &F->g;
	size_t n;
	int64_t rows;
	double rect[4];
	memset(F, 0, sizeof *F);
	eafs_next(r, &f, "grid");
	if (f.axis[3].count != 2 || !f.axis[3].labels || strcmp(f.axis[3].labels[0], "u") || strcmp(f.axis[3].labels[1], "v"))
		afs_die(r, "the grid needs channels u v");
	g->nz = (int)f.axis[0].count, g->ny = (int)f.axis[1].count, g->nx = (int)f.axis[2].count;
	g->h = f.axis[2].b;
	if (fabs(f.axis[0].b - g->h) > 1e-9 * g->h || fabs(f.axis[1].b - g->h) > 1e-9 * g->h)
		afs_die(r, "the grid's spacing differs between axes");
	if (g->nx < 2 || g->ny < 2 || g->nz < 2)
		afs_die(r, "the grid needs two nodes on every axis");
	g->o[0] = f.axis[2].a, g->o[1] = f.axis[1].a, g->o[2] = f.axis[0].a;
	g->kb = (int)parse_long(meta_need(r, &f, "base.k"), 1, g->nz - 2, "base.k");
	F->zb = g->o[2] + g->kb * g->h;
	F->uv = eafs_read_all_f64(r, &f, &n);
	afs_frame_free(&f);
	double *b = table(r, &f, "base", 4, &rows);
	if (rows != TPS_COEF)
		afs_die(r, "the base table has %lld rows, expected %d", (long long)rows, TPS_COEF);
	if (parse_doubles(meta_need(r, &f, "tps.rect"), rect, 4, "tps.rect") != 4 || !(rect[2] > rect[0]) || !(rect[3] > rect[1]))
		afs_die(r, "tps.rect must be four numbers lo_x,lo_y,hi_x,hi_y");
	tps_init(&F->tps, rect, rect + 2);
	for (int i = 0; i < TPS_COEF; i++)
		F->alpha[0][i] = b[4 * i + 2], F->alpha[1][i] = b[4 * i + 3];
	free(b);
	afs_frame_free(&f);
	double *v = table(r, &f, "vertices", 8, &rows);
	if (rows < 3)
		afs_die(r, "the surface has fewer than 3 vertices");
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
	afs_frame_free(&f);
	double *t = table(r, &f, "faces", 3, &rows);
	if (rows < 1)
		afs_die(r, "the surface has no faces");
	F->m.nf = (int)rows;
	F->m.tri = xmalloc(rows * 3 * sizeof(int));
	for (int64_t i = 0; i < 3 * rows; i++) {
		if (!(t[i] >= 0 && t[i] < F->m.nv) || t[i] != floor(t[i]))
			afs_die(r, "face %lld refers to a vertex that does not exist", (long long)(i / 3 + 1));
		F->m.tri[i] = (int)t[i];
	}
	free(t);
	afs_frame_free(&f);
}

