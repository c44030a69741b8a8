/* fibre_table.c: mesh-fibers' stream (formats/route.md, "mesh-fibers output"):
 * the polylines, the fibres table and the bundle table, written here and read
 * back by fibre-warp through fibre_table_column, so the columns live in one place. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs.h"
#include "correlation.h"
#include "fibre.h"
#include "util.h"

const char *const fibre_table_cols[FIBRE_TABLE_NCOLS + 1] = {
	"base_x", "base_y", "u", "v", "target_x", "target_y", "target_z", "hit_x", "hit_y", "hit_z", "connected",
	"length", "mean_curvature", "max_curvature", "max_compression", "arrival_deg", "transmission", "drift",
	"min_core", "hex0_x", "hex0_y", "hex1_x", "hex1_y", "hex2_x", "hex2_y", "hex3_x", "hex3_y", "hex4_x",
	"hex4_y", "hex5_x", "hex5_y", "started",
	"max_compression_linear", "max_compression_at", "max_compression_linear_at", "printed", NULL};
const char *const fibre_bundle_cols[FIBRE_BUNDLE_NCOLS + 1] = {
	"mean_curvature", "max_curvature", "max_compression", "length", "arrival_deg", "transmission", "drift",
	"max_compression_linear", NULL};

void fibre_bundle(const struct fibre *fib, int nf, double bundle[2][FIBRE_BUNDLE_NCOLS])
{
	double *col = xmalloc((size_t)(nf > 0 ? nf : 1) * sizeof *col);
	for (int k = 0; k < FIBRE_BUNDLE_NCOLS; k++) {
		int m = 0;
		for (int i = 0; i < nf; i++) {
			const struct fibre *f = &fib[i];
			double v[FIBRE_BUNDLE_NCOLS] = {f->mean_curv, f->max_curv, f->max_comp, f->length, f->arrival,
			                                f->transmission, f->drift, f->max_comp_lin};
			if (f->connected)
				col[m++] = v[k];
		}
		bundle[1][k] = -INFINITY;
		for (int i = 0; i < m; i++)
			bundle[1][k] = fmax(bundle[1][k], col[i]);
		bundle[0][k] = m ? stats_median(col, m) : NAN;
	}
	free(col);
}

int fibre_tables_write(struct afs_writer *w, const struct fibre *fib, int nf,
                       const double bundle[2][FIBRE_BUNDLE_NCOLS], int argc, char **argv)
{
	static const char *brows[] = {"median", "max", NULL};
	struct afs_frame f;
	int rc;
	afs_frame_init(&f, "table", AFS_F64);
	afs_add_axis(&f, "row", nf);
	afs_axis_labels(afs_add_axis(&f, "col", FIBRE_TABLE_NCOLS), (char **)fibre_table_cols);
	afs_meta_set(&f, "table", "fibres");
	afs_meta_provenance(&f, argc, argv);
	rc = afs_write_header(w, &f);
	for (int i = 0; i < nf && rc == 0; i++) {
		const struct fibre *q = &fib[i];
		/* an unconnected fibre has no hit: its hit and drift are written as -1 */
		double row[FIBRE_TABLE_NCOLS] = {q->base[0], q->base[1], q->uv[0], q->uv[1], q->target[0], q->target[1],
		                                 q->target[2], q->connected ? q->hit[0] : -1, q->connected ? q->hit[1] : -1,
		                                 q->connected ? q->hit[2] : -1, q->connected, q->length, q->mean_curv,
		                                 q->max_curv, q->max_comp, q->connected ? q->arrival : -1, q->transmission,
		                                 q->connected ? q->drift : -1};
		row[18] = fibre_printed(q) && q->sec ? q->min_core : -1;
		for (int k = 0; k < 12; k++)
			row[19 + k] = fibre_printed(q) && q->sec ? q->sec[3 * (k / 2) + k % 2] : -1;
		row[31] = q->started;
		row[32] = q->max_comp_lin, row[33] = q->max_comp_at, row[34] = q->max_comp_lin_at;
		row[35] = fibre_printed(q);
		for (int k = 0; k < FIBRE_TABLE_NCOLS; k++)
			if (!isfinite(row[k]))
				row[k] = -1;
		rc = afs_write_f64(w, row, FIBRE_TABLE_NCOLS);
	}
	afs_frame_free(&f);
	if (rc < 0)
		return -1;
	afs_frame_init(&f, "table", AFS_F64);
	afs_axis_labels(afs_add_axis(&f, "row", 2), (char **)brows);
	afs_axis_labels(afs_add_axis(&f, "col", FIBRE_BUNDLE_NCOLS), (char **)fibre_bundle_cols);
	afs_meta_set(&f, "table", "bundle");
	afs_meta_provenance(&f, argc, argv);
	rc = afs_write_header(w, &f) < 0 || afs_write_f64(w, &bundle[0][0], 2 * FIBRE_BUNDLE_NCOLS) < 0 ? -1 : 0;
	afs_frame_free(&f);
	return rc;
}

void fibre_bundle_tsv(FILE *fp, const double bundle[2][FIBRE_BUNDLE_NCOLS])
{
	fprintf(fp, "stat");
	for (int k = 0; k < FIBRE_BUNDLE_NCOLS; k++)
		fprintf(fp, "\t%s", fibre_bundle_cols[k]);
	fprintf(fp, "\n");
	for (int r = 0; r < 2; r++) {
		fprintf(fp, "%s", r ? "max" : "median");
		for (int k = 0; k < FIBRE_BUNDLE_NCOLS; k++)
			fprintf(fp, "\t%.6g", bundle[r][k]);
		fprintf(fp, "\n");
	}
}

int fibre_table_column(const struct afs_frame *f, const char *name)
{
	for (int64_t k = 0; f->axis[1].labels && k < f->axis[1].count; k++)
		if (!strcmp(f->axis[1].labels[k], name))
			return (int)k;
	return -1;
}
