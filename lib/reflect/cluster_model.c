/* cluster_model.c: the cluster model's frames, written and read. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cluster_model.h"
#include "crc32.h"
#include "svbrdf_tile.h"
#include "util.h"

static const char *const roles[3] = {"cluster-centres", "cluster-displacements", "cluster-inks"};

void cluster_model_free(struct cluster_model *cm)
{
	free(cm->centre), free(cm->disp), free(cm->Xk);
	cm->centre = cm->disp = cm->Xk = NULL;
}

static void model_meta(struct afs_frame *f, const struct cluster_model *cm)
{
	afs_meta_setf(f, "model.gamut", "%08x", (unsigned)cm->gamut);
	afs_meta_setf(f, "model.basis", "%08x", (unsigned)cm->basis);
	afs_meta_setf(f, "model.image", "%d,%d", cm->W, cm->H);
	afs_meta_setf(f, "model.reduced", "%d", cm->S);
	afs_meta_setf(f, "model.neighbours", "%d", cm->nn);
}

int cluster_model_write(struct afs_writer *w, const struct cluster_model *cm, char *const *inks, int argc,
                        char **argv)
{
	const double *v[3] = {cm->centre, cm->disp, cm->Xk};
	int cols[3] = {cm->n3 + 2, cm->n3, cm->K};
	for (int i = 0; i < 3; i++) {
		struct afs_frame f;
		int rc;
		afs_frame_init(&f, "table", AFS_F64);
		afs_add_axis(&f, "row", cm->k);
		afs_add_axis(&f, "col", cols[i]);
		if (i == 2)
			afs_axis_labels(&f.axis[1], inks);
		afs_meta_set(&f, "role", roles[i]);
		if (i == 0)
			model_meta(&f, cm);
		afs_meta_provenance(&f, argc, argv);
		rc = afs_write_header(w, &f) < 0 || afs_write_f64(w, v[i], (size_t)cm->k * cols[i]) < 0 ? -1 : 0;
		afs_frame_free(&f);
		if (rc < 0)
			return -1;
	}
	return 0;
}

/* meta KEY of f as n whole numbers of at least 1 */
static int positive_ints(const struct afs_frame *f, const char *key, int *v, int n)
{
	const char *s = afs_meta_get(f, key);
	if (!s || meta_ints(s, v, n) < 0)
		return -1;
	for (int i = 0; i < n; i++)
		if (v[i] < 1)
			return -1;
	return 0;
}

/* meta KEY of f as a CRC of 8 hex digits */
static int meta_hex(const struct afs_frame *f, const char *key, uint32_t *v)
{
	const char *s = afs_meta_get(f, key);
	return s && strlen(s) == 8 ? meta_crc(s, v) : -1;
}

/* The first frame's meta: what the model is of. */
static int model_head(struct afs_reader *r, const struct afs_frame *f, struct cluster_model *cm, char *err,
                      size_t errlen)
{
	int wh[2];
	if (meta_hex(f, "model.gamut", &cm->gamut) < 0 || meta_hex(f, "model.basis", &cm->basis) < 0)
		return afs_errf(r, err, errlen, "model.gamut and model.basis must be 8 hex digits each");
	if (positive_ints(f, "model.image", wh, 2) < 0 || positive_ints(f, "model.reduced", &cm->S, 1) < 0 ||
	    positive_ints(f, "model.neighbours", &cm->nn, 1) < 0)
		return afs_errf(r, err, errlen, "model.image (W,H), model.reduced and model.neighbours must be whole numbers of at least 1");
	cm->W = wh[0], cm->H = wh[1];
	cm->k = (int)f->axis[0].count, cm->n3 = (int)f->axis[1].count - 2;
	if (cm->n3 < 3 || cm->n3 % 3)
		return afs_errf(r, err, errlen, "%d columns of centres: 3 per metric sample and 2 of position expected",
		                (int)f->axis[1].count);
	if (cm->nn > cm->k || cm->nn > 16)
		return afs_errf(r, err, errlen, "model.neighbours %d: at most the %d clusters and at most 16", cm->nn, cm->k);
	return 0;
}

int cluster_model_read(struct afs_reader *r, struct cluster_model *cm, char *err, size_t errlen)
{
	double **v[3] = {&cm->centre, &cm->disp, &cm->Xk};
	memset(cm, 0, sizeof *cm);
	for (int i = 0; i < 3; i++) {
		struct afs_frame f;
		const char *role;
		size_t n;
		if (afs_next(r, &f, "table", err, errlen) < 0)
			goto fail;
		role = afs_meta_get(&f, "role");
		if (!role || strcmp(role, roles[i]))
			AFS_ERRF_GOTO(r, fail_f, "role %s expected (a cluster model: project --model-only), not %s", roles[i],
			              role ? role : "none");
		if (i == 0 && model_head(r, &f, cm, err, errlen) < 0)
			goto fail_f;
		if (i > 0 && f.axis[0].count != cm->k)
			AFS_ERRF_GOTO(r, fail_f, "%lld rows: the model has %d clusters", (long long)f.axis[0].count, cm->k);
		if (i == 1 && f.axis[1].count != cm->n3)
			AFS_ERRF_GOTO(r, fail_f, "%lld columns: the centres give %d", (long long)f.axis[1].count, cm->n3);
		if (i == 2)
			cm->K = (int)f.axis[1].count;
		if (!(*v[i] = afs_read_all_f64(r, &f, &n, err, errlen)))
			goto fail_f;
		cm->crc = crc32_update(cm->crc, *v[i], n * sizeof **v[i]);
		afs_frame_free(&f);
		continue;
	fail_f:
		afs_frame_free(&f);
		goto fail;
	}
	return 0;
fail:
	cluster_model_free(cm);
	return -1;
}
