/* fibre_slices.c: voxel slices for printers that take a stack of layer images
 * (PolyJet voxel printing), straight from the routed fields and the fibres'
 * lattice, with no boolean mesh. At a point, (u, v) and their gradients say which
 * fibre's cell it is in: the lattice point nearest in the local metric, the one
 * that turns (u, v) offsets into millimetres across the fibres. The point is core
 * when it is at least half the gap inside that cell and the fibre reaches the
 * surface, cladding when it is elsewhere inside the display solid (above the base
 * and below the surface). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "image_io.h"
#include "util.h"

/* the lattice of fibre_targets: u = u0 + (i + (j odd) / 2) s, v = v0 + j rs */
struct lattice {
	double u0, v0, s, rs;
	int mi, mj, *at;        /* (i, j) -> connected fibre, or -1 */
};

static int classify(const struct fibre_field *F, const struct lattice *L, const double p[3], double gap)
{
	double uv[2], gu[3], gv[3];
	if (fibre_sample(F, p, uv, gu, gv) < 0)
		return 0;
	/* the metric: physical distance^2 = d^T (A^T A)^-1 d for a (u, v) offset d */
	double a = gu[0] * gu[0] + gu[1] * gu[1] + gu[2] * gu[2], b = gu[0] * gv[0] + gu[1] * gv[1] + gu[2] * gv[2],
	       c = gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2], det = a * c - b * b;
	if (!(det > 0))
		return 0;
	double M[2][2] = {{c / det, -b / det}, {-b / det, a / det}};
#define MD(x, y) (M[0][0] * (x) * (x) + 2 * M[0][1] * (x) * (y) + M[1][1] * (y) * (y))
	int jc = (int)floor((uv[1] - L->v0) / L->rs + 0.5), bi = -1, bj = -1;
	double best = INFINITY;
	for (int j = jc - 1; j <= jc + 1; j++) {
		double off = (j & 1) ? 0.5 : 0;
		int ic = (int)floor((uv[0] - L->u0) / L->s - off + 0.5);
		for (int i = ic - 1; i <= ic + 1; i++) {
			double du = uv[0] - (L->u0 + (i + off) * L->s), dv = uv[1] - (L->v0 + j * L->rs), d = MD(du, dv);
			if (d < best)
				best = d, bi = i, bj = j;
		}
	}
	if (bi < 0 || bj < 0 || bi > L->mi || bj > L->mj || L->at[(size_t)bj * (L->mi + 1) + bi] < 0)
		return 1;               /* between fibres or beyond the bundle: cladding */
	double off = (bj & 1) ? 0.5 : 0, du = uv[0] - (L->u0 + (bi + off) * L->s), dv = uv[1] - (L->v0 + bj * L->rs);
	static const int even[6][2] = {{1, 0}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}};
	static const int odd[6][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 0}, {0, -1}, {1, -1}};
	for (int k = 0; k < 6; k++) {
		const int *o = (bj & 1) ? odd[k] : even[k];
		int j = bj + o[1];
		double eu = (bi + o[0] + ((j & 1) ? 0.5 : 0)) * L->s - (bi + off) * L->s, ev = o[1] * L->rs;
		/* distance from the point to the bisector with this neighbour, in mm */
		double num = (0.5 * eu - du) * (M[0][0] * eu + M[0][1] * ev) + (0.5 * ev - dv) * (M[1][0] * eu + M[1][1] * ev);
		if (num / sqrt(MD(eu, ev)) < 0.5 * gap)
			return 1;
	}
	return 2;
}

int fibre_slices(const char *dir, const struct fibre_field *F, const struct fibre *fib, int nf, const int *ij,
                 const double lat[4], double gap, double dpi_x, double dpi_y, double layer, char *err, size_t errlen)
{
	struct lattice L = {lat[0], lat[1], lat[2], lat[3], 0, 0, NULL};
	double lo[3] = {INFINITY, INFINITY, F->zb}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	char path[4096];
	for (int a = 0; a < nf; a++)
		L.mi = ij[2 * a] > L.mi ? ij[2 * a] : L.mi, L.mj = ij[2 * a + 1] > L.mj ? ij[2 * a + 1] : L.mj;
	L.at = xmalloc((size_t)(L.mi + 1) * (L.mj + 1) * sizeof *L.at);
	for (size_t a = 0; a < (size_t)(L.mi + 1) * (L.mj + 1); a++)
		L.at[a] = -1;
	for (int a = 0; a < nf; a++)
		if (fib[a].connected)
			L.at[(size_t)ij[2 * a + 1] * (L.mi + 1) + ij[2 * a]] = a;
	for (int i = 0; i < F->m.nv; i++)
		for (int d = 0; d < 3; d++)
			lo[d] = d < 2 ? fmin(lo[d], F->m.xyz[3 * i + d]) : lo[d], hi[d] = fmax(hi[d], F->m.xyz[3 * i + d]);
	double px = 25.4 / dpi_x, py = 25.4 / dpi_y;
	int W = (int)ceil((hi[0] - lo[0]) / px), H = (int)ceil((hi[1] - lo[1]) / py), nl = (int)ceil((hi[2] - lo[2]) / layer);
	if ((double)W * H * nl > 2e10) {
		snprintf(err, errlen, "%d x %d pixels x %d layers is too many voxels", W, H, nl);
		free(L.at);
		return -1;
	}
	/* every column's crossings of the surface, once: inside is below an odd
	 * number of them */
	const int MAXH = 16;
	double *zs = xmalloc((size_t)W * H * MAXH * sizeof *zs);
	int *nz = xmalloc((size_t)W * H * sizeof *nz);
	#pragma omp parallel for schedule(dynamic, 4)
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++)
			nz[(size_t)y * W + x] = mesh_tree_vertical_hits(F->tree, lo[0] + (x + 0.5) * px, hi[1] - (y + 0.5) * py, F->zb,
			                                                 zs + ((size_t)y * W + x) * MAXH, MAXH);
	float *img = xmalloc((size_t)W * H * sizeof *img);
	char mpath[4200];
	snprintf(mpath, sizeof mpath, "%s/manifest.tsv", dir);
	/* DIR is staged whole by the caller (ofile_dir): its files are written directly */
	FILE *man = fopen(mpath, "w");
	if (!man) {
		snprintf(err, errlen, "%s: cannot create: %s", mpath, strerror(errno));
		free(img), free(zs), free(nz), free(L.at);
		return -1;
	}
	fprintf(man, "# appfab voxel slices: grey 255 core (VeroClear), 128 cladding (Support), 0 empty\n");
	fprintf(man, "# %d x %d pixels at %g x %g dpi, x from %.6f mm, y down from %.6f mm (routing frame)\n", W, H, dpi_x, dpi_y, lo[0], hi[1]);
	fprintf(man, "layer\tz_mm\tfile\n");
	int rc = 0;
	for (int l = 0; l < nl && rc == 0; l++) {
		double z = lo[2] + (l + 0.5) * layer;
		#pragma omp parallel for schedule(dynamic, 4)
		for (int y = 0; y < H; y++)
			for (int x = 0; x < W; x++) {
				size_t c = (size_t)y * W + x;
				int above = 0;
				for (int k = 0; k < nz[c]; k++)
					above += zs[c * MAXH + k] > z;
				float v = 0;
				if (above & 1) {
					double p[3] = {lo[0] + (x + 0.5) * px, hi[1] - (y + 0.5) * py, z};
					int m = classify(F, &L, p, gap);
					v = m == 2 ? 1.0f : m == 1 ? 128 / 255.0f : 0;
				}
				img[c] = v;
			}
		snprintf(path, sizeof path, "%s/slice-%05d.png", dir, l);
		if (image_write(path, W, H, 1, img, 8, err, errlen) < 0)
			rc = -1;
		fprintf(man, "%d\t%.6f\tslice-%05d.png\n", l, z, l);
		progress("slicing", l + 1, nl);
	}
	progress_end();
	fshut(man, mpath);
	free(img), free(zs), free(nz), free(L.at);
	return rc;
}
