/* fibre_slices.c: voxel slices for printers that take a stack of layer images
 * (PolyJet voxel printing), straight from the routed fields and the fibres'
 * lattice, with no boolean mesh. At a point, (u, v) and their gradients say which
 * fibre's cell it is in: the lattice point nearest in the local metric, the one
 * that turns (u, v) offsets into millimetres across the fibres. The point is core
 * when it is at least half the gap inside that cell and the fibre reaches the
 * surface, cladding when it is elsewhere inside the display solid (above the base
 * and below the surface), and cladding too within half a gap of the solid's walls,
 * so that no core is open to the outside. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fibre.h"
#include "image_io.h"
#include "util.h"
#include "zip_write.h"

/* the lattice of fibre_targets: u = u0 + (i + (j odd) / 2) s, v = v0 + j rs, but
 * for fibres moved off the walls, which sit where they moved (uv) */
struct lattice {
	double u0, v0, s, rs;
	int mi, mj, *at;        /* (i, j) -> printed fibre, or -1 */
	double *uv;             /* (i, j) -> the cell's centre */
	double inv_s, inv_rs;   /* 1 / s, 1 / rs: a pixel's window without divisions */
};

static void lattice_point(const struct lattice *L, int i, int j, double c[2])
{
	c[0] = L->u0 + (i + ((j & 1) ? 0.5 : 0)) * L->s, c[1] = L->v0 + j * L->rs;
}

static void cell_centre(const struct lattice *L, int i, int j, double c[2])
{
	if (i >= 0 && j >= 0 && i <= L->mi && j <= L->mj)
		memcpy(c, L->uv + 2 * ((size_t)j * (L->mi + 1) + i), 2 * sizeof *c);
	else
		lattice_point(L, i, j, c);
}

/* u, v and their gradients (8 values a node) blended over y and z at every node
 * column of one row of a layer: the fields are trilinear, so a pixel of the row
 * then interpolates along x only, and gets fibre_sample's value up to rounding.
 * -1: the row is outside the grid. */
static int row_blend(const struct fibre_field *F, double y, double z, double *node)
{
	const struct route_grid *g = &F->g;
	int cy, cz;
	double ty, tz;
	if (route_cell(g, 1, y, &cy, &ty) < 0 || route_cell(g, 2, z, &cz, &tz) < 0)
		return -1;
	double w[4] = {(1 - ty) * (1 - tz), ty * (1 - tz), (1 - ty) * tz, ty * tz};
	for (int i = 0; i < g->nx; i++) {
		double *N = node + 8 * i;
		memset(N, 0, 8 * sizeof *N);
		for (int a = 0; a < 4; a++) {
			size_t id = GIDX(g, i, cy + (a & 1), cz + (a >> 1));
			N[0] += w[a] * F->uv[2 * id], N[1] += w[a] * F->uv[2 * id + 1];
			for (int k = 0; k < 6; k++)
				N[2 + k] += w[a] * F->grad[6 * id + k];
		}
	}
	return 0;
}

/* What the pixels of a row share with their left neighbours: the 3 x 3 window
 * of centres (by jc and ic), and the chosen cell's centre and offsets to its six
 * neighbours (by bi, bj) */
struct near_cache {
	int jc, ic[2], bi, bj;
	double cen[9][2], ce[2], e[6][2];
};

static void window_fill(const struct lattice *L, struct near_cache *nc, int jc, const int ic[2])
{
	int k = 0;
	nc->jc = jc, nc->ic[0] = ic[0], nc->ic[1] = ic[1];
	for (int j = jc - 1; j <= jc + 1; j++)
		for (int i = ic[j & 1] - 1; i <= ic[j & 1] + 1; i++)
			cell_centre(L, i, j, nc->cen[k++]);
}

static void neighbours_fill(const struct lattice *L, struct near_cache *nc, int bi, int bj)
{
	static const int even[6][2] = {{1, 0}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}};
	static const int odd[6][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 0}, {0, -1}, {1, -1}};
	double cn[2];
	nc->bi = bi, nc->bj = bj;
	cell_centre(L, bi, bj, nc->ce);
	for (int k = 0; k < 6; k++) {
		const int *o = (bj & 1) ? odd[k] : even[k];
		cell_centre(L, bi + o[0], bj + o[1], cn);
		nc->e[k][0] = cn[0] - nc->ce[0], nc->e[k][1] = cn[1] - nc->ce[1];
	}
}

/* The class t of the way along grid cell cx of a row blended into node: 0 empty
 * (where the fibres' directions are degenerate), 1 cladding, 2 core. */
static int classify(const struct lattice *L, const double *node, int cx, double t, double gap, struct near_cache *nc)
{
	double v[8];
	for (int k = 0; k < 8; k++)
		v[k] = (1 - t) * node[8 * cx + k] + t * node[8 * cx + 8 + k];
	const double *uv = v, *gu = v + 2, *gv = v + 5;
	/* the metric: physical distance^2 = d^T (A^T A)^-1 d for a (u, v) offset d; MD
	 * is that times det, which changes neither which centre is nearest nor the
	 * sign of a bisector test, and saves the divisions */
	double a = gu[0] * gu[0] + gu[1] * gu[1] + gu[2] * gu[2], b = gu[0] * gv[0] + gu[1] * gv[1] + gu[2] * gv[2],
	       c = gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2], det = a * c - b * b;
	if (!(det > 0))
		return 0;
#define MD(x, y) (c * (x) * (x) - 2 * b * (x) * (y) + a * (y) * (y))
	double qj = floor((uv[1] - L->v0) * L->inv_rs + 0.5), qi = (uv[0] - L->u0) * L->inv_s + 0.5;
	if (!(fabs(qj) < 1e9 && fabs(qi) < 1e9))
		return 1;               /* far beyond the bundle (or NaN): cladding */
	int jc = (int)qj, ic[2] = {(int)floor(qi), (int)floor(qi - 0.5)}, k = 0;
	/* a moved fibre is at most half a spacing from its lattice point, so the
	 * nearest centre is still among the 3 x 3 around the point's; the first
	 * nearest, chosen without branches, which would go either way */
	if (jc != nc->jc || ic[0] != nc->ic[0] || ic[1] != nc->ic[1])
		window_fill(L, nc, jc, ic);
	double dd[9];
	for (int q = 0; q < 9; q++)
		dd[q] = MD(uv[0] - nc->cen[q][0], uv[1] - nc->cen[q][1]);
	for (int q = 1; q < 9; q++)
		k = dd[q] < dd[k] ? q : k;
	if (!(dd[k] < INFINITY))
		return 1;
	int bj = jc - 1 + k / 3, bi = ic[bj & 1] - 1 + k % 3;
	if (bi < 0 || bj < 0 || bi > L->mi || bj > L->mj || L->at[(size_t)bj * (L->mi + 1) + bi] < 0)
		return 1;               /* between fibres or beyond the bundle: cladding */
	if (bi != nc->bi || bj != nc->bj)
		neighbours_fill(L, nc, bi, bj);
	double du = uv[0] - nc->ce[0], dv = uv[1] - nc->ce[1], qg = 0.25 * gap * gap * det;
	for (int n = 0; n < 6; n++) {
		double eu = nc->e[n][0], ev = nc->e[n][1];
		/* the distance from the point to the bisector with this neighbour, in mm,
		 * is num / sqrt(det MD(e)): under half the gap is cladding */
		double num = (0.5 * eu - du) * (c * eu - b * ev) + (0.5 * ev - dv) * (a * ev - b * eu);
		if (num < 0 || num * num < qg * MD(eu, ev))
			return 1;
	}
#undef MD
	return 2;
}

/* One layer's classes to a directory (grey PNG, a manifest line) or to the job's zip
 * (RGBA PNG); empty is the background colour in both. */
struct sink {
	const struct slice_opts *o;
	FILE *man;
	struct zip_writer z;
	char *path;
	size_t pathlen;
};

static const unsigned char grey[3] = {0, 128, 255}, rgba[3][4] = {{0, 0, 0, 255}, {128, 128, 128, 255}, {255, 255, 255, 255}};

/* A layer made by one thread: its classes, and for a .gcvf its PNG */
struct layer {
	unsigned char *cls, *png;
	size_t len;
	long count[4];
	double png_s;           /* its deflate, thread CPU seconds */
};

static double thread_seconds(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int emit(struct sink *k, int l, double z, int W, int H, const struct layer *ly, char *err, size_t errlen)
{
	size_t n = (size_t)W * H;
	if (k->o->dir) {
		float *img = xmalloc(n * sizeof *img);
		int rc;
		for (size_t c = 0; c < n; c++)
			img[c] = grey[ly->cls[c]] / 255.0f;
		snprintf(k->path, k->pathlen, "%s/slice-%05d.png", k->o->dir, l);
		rc = image_write(k->path, W, H, 1, img, 8, err, errlen);
		free(img);
		fprintf(k->man, "%d\t%.6f\tslice-%05d.png\n", l, z, l);
		return rc;
	}
	char name[64];
	snprintf(name, sizeof name, "layer_%d.png", l);
	zip_add(&k->z, name, ly->png, ly->len);
	return 0;
}

/* GrabCAD Voxel Print's job description (the fields public .gcvf builders write):
 * resolution, layer thickness in nm, slice size and count, the file prefix, and
 * the material of each colour with its voxel count */
static void gcvf_config(struct sink *k, int W, int H, int nl, const long *count)
{
	const struct slice_opts *o = k->o;
	char *x = NULL;
	size_t n = 0;
	FILE *m = open_memstream(&x, &n);
	fprintf(m, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- GCVF - GrabCAD Voxel Print File, by appfab mesh-fibers -->\n"
	        "<GCVF>\n    <Version>2</Version>\n    <Resolution>\n        <XDpi>%g</XDpi>\n        <YDpi>%g</YDpi>\n"
	        "        <SliceThicknessNanoMeter>%.0f</SliceThicknessNanoMeter>\n    </Resolution>\n    <SliceDimensions>\n"
	        "        <SliceWidth>%d</SliceWidth>\n        <SliceHeight>%d</SliceHeight>\n    </SliceDimensions>\n"
	        "    <SliceRange>\n        <StartIndex>0</StartIndex>\n        <NumberOfSlices>%d</NumberOfSlices>\n    </SliceRange>\n"
	        "    <BitDepth>4</BitDepth>\n    <MaxNumberOfColors>6</MaxNumberOfColors>\n    <DataSemantics>Materials</DataSemantics>\n"
	        "    <CreationMode>MODEL_ONLY</CreationMode>\n    <ImageFilePrefix>layer_</ImageFilePrefix>\n    <MaterialList>\n"
	        "        <BackGroundMaterialRGBA>0 0 0 255</BackGroundMaterialRGBA>\n",
	        o->dpi_x, o->dpi_y, o->layer * 1e6, W, H, nl);
	for (int c = 2; c >= 1; c--)
		if (count[c])
			fprintf(m, "        <Material>\n            <Name>%s</Name>\n            <RGBA>%d %d %d %d</RGBA>\n"
			        "            <VoxelCount>%ld</VoxelCount>\n        </Material>\n", o->material[2 - c], rgba[c][0],
			        rgba[c][1], rgba[c][2], rgba[c][3], count[c]);
	fprintf(m, "    </MaterialList>\n</GCVF>\n");
	fclose(m);
	zip_add(&k->z, "ConfigFile.xml", x, n);
	free(x);
}

/* The lattice's cells, each with the printed fibre there (a fibre left out is
 * cladding here too) at its place, or its centre. */
static void lattice_build(struct lattice *L, const struct fibre *fib, int nf, const int *ij)
{
	for (int a = 0; a < nf; a++)
		L->mi = ij[2 * a] > L->mi ? ij[2 * a] : L->mi, L->mj = ij[2 * a + 1] > L->mj ? ij[2 * a + 1] : L->mj;
	L->at = xmalloc((size_t)(L->mi + 1) * (L->mj + 1) * sizeof *L->at);
	L->uv = xmalloc((size_t)(L->mi + 1) * (L->mj + 1) * 2 * sizeof *L->uv);
	for (int j = 0; j <= L->mj; j++)
		for (int i = 0; i <= L->mi; i++) {
			L->at[(size_t)j * (L->mi + 1) + i] = -1;
			lattice_point(L, i, j, L->uv + 2 * ((size_t)j * (L->mi + 1) + i));
		}
	for (int a = 0; a < nf; a++)
		if (fibre_printed(&fib[a])) {
			size_t c = (size_t)ij[2 * a + 1] * (L->mi + 1) + ij[2 * a];
			L->at[c] = a;
			L->uv[2 * c] = fib[a].uv[0], L->uv[2 * c + 1] = fib[a].uv[1];
		}
}

/* The slices' grid: W x H pixels from (lo[0], hi[1]) down, nl layers up from lo[2]. */
struct slice_grid {
	double lo[3], hi[3], px, py, layer_mm;
	int W, H, nl;
};

/* Every column's crossings of the surface, once (inside is below an odd number
 * of them), and the columns within half a gap of the display's walls, where core
 * would stand in the wall's skin of cladding. */
struct columns {
	double *zs;             /* column c's crossings are zs[at[c]] to zs[at[c + 1]] */
	size_t *at;
	unsigned char *skin;
	int *cx;                /* pixel x's grid cell along x (-1 outside the grid) */
	double *tx;             /* and how far along it */
};
enum { MAXHITS = 16 };

static void columns_build(const struct fibre_field *F, const struct slice_grid *sg, double gap, struct columns *cl)
{
	size_t n = (size_t)sg->W * sg->H;
	double *poly = NULL, **row = xcalloc(sg->H, sizeof *row);
	int npoly = 0, *nz = xmalloc(n * sizeof *nz);
	struct trimesh solid = {0};
	char e2[256];
	cl->at = xmalloc((n + 1) * sizeof *cl->at);
	cl->skin = xcalloc(n, 1);
	cl->cx = xmalloc(sg->W * sizeof *cl->cx), cl->tx = xmalloc(sg->W * sizeof *cl->tx);
	for (int x = 0; x < sg->W; x++)
		if (route_cell(&F->g, 0, sg->lo[0] + (x + 0.5) * sg->px, &cl->cx[x], &cl->tx[x]) < 0)
			cl->cx[x] = -1;
	if (display_solid(&F->m, F->zb, &solid, &poly, &npoly, e2, sizeof e2) < 0)
		warn("voxel slices: no skin of cladding at the walls: the display solid: %s", e2);
	trimesh_free(&solid);
	/* a row's crossings together, then all rows packed: each layer reads them all,
	 * and a column's few crossings in a fixed block of MAXHITS would make that
	 * pass as slow as memory */
	#pragma omp parallel for schedule(dynamic, 4)
	for (int y = 0; y < sg->H; y++) {
		double hits[MAXHITS], *r = xmalloc((size_t)sg->W * MAXHITS * sizeof *r);
		int k = 0;
		for (int x = 0; x < sg->W; x++) {
			double cx = sg->lo[0] + (x + 0.5) * sg->px, cy = sg->hi[1] - (y + 0.5) * sg->py;
			size_t c = (size_t)y * sg->W + x;
			nz[c] = mesh_tree_vertical_hits(F->tree, cx, cy, F->zb, hits, MAXHITS);
			memcpy(r + k, hits, nz[c] * sizeof *hits), k += nz[c];
			cl->skin[c] = npoly > 0 && polygon_edge_distance(poly, npoly, cx, cy) < 0.5 * gap;
		}
		row[y] = xreallocarray(r, k ? k : 1, sizeof *r);
	}
	cl->at[0] = 0;
	for (size_t c = 0; c < n; c++)
		cl->at[c + 1] = cl->at[c] + nz[c];
	cl->zs = xmalloc((cl->at[n] ? cl->at[n] : 1) * sizeof *cl->zs);
	for (int y = 0; y < sg->H; y++) {
		size_t c = (size_t)y * sg->W;
		memcpy(cl->zs + cl->at[c], row[y], (cl->at[c + sg->W] - cl->at[c]) * sizeof *cl->zs);
		free(row[y]);
	}
	free(row), free(nz), free(poly);
}

/* Where the slices go: a folder of PNGs with a manifest, or a .gcvf (a zip). */
static int sink_open(struct sink *k, const struct slice_grid *sg, char *err, size_t errlen)
{
	const struct slice_opts *o = k->o;
	if (!o->dir) {
		zip_begin(&k->z, o->gcvf, o->gcvf_name);
		return 0;
	}
	k->pathlen = strlen(o->dir) + 64;
	k->path = xmalloc(k->pathlen);
	snprintf(k->path, k->pathlen, "%s/manifest.tsv", o->dir);
	/* DIR is staged whole by the caller (ofile_dir): its files are written directly */
	if (!(k->man = fopen(k->path, "w")))
		return snprintf(err, errlen, "%s: cannot create: %s", k->path, strerror(errno)), -1;
	fprintf(k->man, "# appfab voxel slices: grey 255 core (%s), 128 cladding (%s), 0 empty\n", o->material[0],
	        o->material[1]);
	fprintf(k->man, "# %d x %d pixels at %g x %g dpi, x from %.6f mm, y down from %.6f mm (routing frame)\n", sg->W,
	        sg->H, o->dpi_x, o->dpi_y, sg->lo[0], sg->hi[1]);
	fprintf(k->man, "layer\tz_mm\tfile\n");
	return 0;
}

/* Layer l's pixels classified (0 empty, 1 cladding, 2 core), counted into count
 * (count[3]: core turned cladding in the walls' skin); node holds a row's blend. */
static void slice_layer(const struct fibre_field *F, const struct lattice *L, const struct slice_grid *sg,
                        const struct columns *cl, double gap, int l, unsigned char *cls, long count[4], double *node)
{
	double z = sg->lo[2] + (l + 0.5) * sg->layer_mm;
	struct near_cache nc = {.jc = INT_MIN, .bi = INT_MIN};
	for (int y = 0; y < sg->H; y++) {
		int blended = -1;       /* the row's blend: not made yet, failed (0), made (1) */
		for (int x = 0; x < sg->W; x++) {
			size_t c = (size_t)y * sg->W + x;
			int above = 0, m = 0;
			for (size_t q = cl->at[c]; q < cl->at[c + 1]; q++)
				above += cl->zs[q] > z;
			if (above & 1) {
				if (blended < 0)
					blended = row_blend(F, sg->hi[1] - (y + 0.5) * sg->py, z, node) == 0;
				m = blended && cl->cx[x] >= 0 ? classify(L, node, cl->cx[x], cl->tx[x], gap, &nc) : 0;
				if (m == 2 && cl->skin[c])
					m = 1, count[3]++;
			}
			cls[c] = (unsigned char)m;
			count[m]++;
		}
	}
}

/* The public .gcvf builders write VoxelCount as a 32-bit int: a 100 mm display at
 * 27 um holds some 3.6e9 voxels, a count the printer's software would misread
 * (GCVF_MAX_VOXELS can lower the limit, for tests). */
static int gcvf_counts_fit(const struct slice_opts *o, const long count[4], char *err, size_t errlen)
{
	const char *lim = getenv("GCVF_MAX_VOXELS");
	long max = lim && *lim ? atol(lim) : 2147483647L;
	for (int c = 1; c <= 2; c++)
		if (count[c] > max)
			return snprintf(err, errlen, "%ld %s voxels: a .gcvf's VoxelCount holds at most %ld (a 32-bit number in "
			                "the public builders), so the job is not written%s", count[c], c == 2 ? "core" : "cladding",
			                max, o->layer < 0.02 ? "; --layer 0.027 halves the count" : ""), -1;
	return 0;
}

/* The manifest closed, or the .gcvf's config and zip written (or abandoned when rc
 * is already an error); returns the slices' result. */
static int sink_close(struct sink *k, const struct slice_grid *sg, const long count[4], int rc, char *err,
                      size_t errlen)
{
	if (k->man) {
		/* a manifest that did not reach the disk fails the slices */
		int bad = fflush(k->man) != 0 || ferror(k->man), saved = errno;
		bad |= fclose(k->man) != 0;
		if (bad && rc == 0)
			rc = -1, snprintf(err, errlen, "%s: write error: %s", k->path, strerror(saved ? saved : errno));
	}
	if (k->o->dir)
		return rc;
	if (rc == 0)
		rc = gcvf_counts_fit(k->o, count, err, errlen);
	if (rc == 0) {
		gcvf_config(k, sg->W, sg->H, sg->nl, count);
		return zip_end(&k->z, err, errlen);
	}
	char e3[64];
	zip_end(&k->z, e3, sizeof e3);
	return rc;
}

/* Layers are made BATCH at a time, one a thread (classes and PNG), and written in
 * order, so the bytes do not depend on the threads. */
enum { BATCH = 8 };

static int slice_batch(const struct fibre_field *F, const struct lattice *L, const struct slice_grid *sg,
                       const struct columns *cl, struct sink *k, int l0, struct layer *ly, long count[4], char *err,
                       size_t errlen)
{
	int nb = sg->nl - l0 < BATCH ? sg->nl - l0 : BATCH, rc = 0;
	#pragma omp parallel for schedule(dynamic, 1)
	for (int b = 0; b < nb; b++) {
		double *node = xmalloc((size_t)F->g.nx * 8 * sizeof *node);
		memset(ly[b].count, 0, sizeof ly[b].count);
		slice_layer(F, L, sg, cl, k->o->gap, l0 + b, ly[b].cls, ly[b].count, node);
		free(node);
		if (!k->o->dir) {
			double t0 = thread_seconds();
			ly[b].png = png_encode_indexed(sg->W, sg->H, 4, rgba[0], ly[b].cls, &ly[b].len);
			ly[b].png_s = thread_seconds() - t0;
		}
	}
	for (int b = 0; b < nb; b++) {
		for (int c = 0; c < 4; c++)
			count[c] += ly[b].count[c];
		if (k->o->png_seconds)
			*k->o->png_seconds += ly[b].png_s;
		if (rc == 0)
			rc = emit(k, l0 + b, sg->lo[2] + (l0 + b + 0.5) * sg->layer_mm, sg->W, sg->H, &ly[b], err, errlen);
		free(ly[b].png), ly[b].png = NULL;
	}
	return rc;
}

int fibre_slices(const struct fibre_field *F, const struct fibre *fib, int nf, const int *ij, const double lat[4],
                 const struct slice_opts *o, long counts[4], char *err, size_t errlen)
{
	struct lattice L = {lat[0], lat[1], lat[2], lat[3], 0, 0, NULL, NULL, 1 / lat[2], 1 / lat[3]};
	struct slice_grid sg = {{INFINITY, INFINITY, F->zb}, {-INFINITY, -INFINITY, -INFINITY}, 25.4 / o->dpi_x,
	                        25.4 / o->dpi_y, o->layer, 0, 0, 0};
	struct columns cl;
	long count[4] = {0, 0, 0, 0};
	struct sink k = {o, NULL, {0}, NULL, 0};
	struct layer ly[BATCH];
	int rc;
	lattice_build(&L, fib, nf, ij);
	for (int i = 0; i < F->m.nv; i++)
		for (int d = 0; d < 3; d++)
			sg.lo[d] = d < 2 ? fmin(sg.lo[d], F->m.xyz[3 * i + d]) : sg.lo[d], sg.hi[d] = fmax(sg.hi[d], F->m.xyz[3 * i + d]);
	sg.W = (int)ceil((sg.hi[0] - sg.lo[0]) / sg.px), sg.H = (int)ceil((sg.hi[1] - sg.lo[1]) / sg.py);
	sg.nl = (int)ceil((sg.hi[2] - sg.lo[2]) / o->layer);
	if ((double)sg.W * sg.H * sg.nl > 2e10) {
		snprintf(err, errlen, "%d x %d pixels x %d layers is too many voxels", sg.W, sg.H, sg.nl);
		free(L.at), free(L.uv);
		return -1;
	}
	columns_build(F, &sg, o->gap, &cl);
	for (int b = 0; b < BATCH; b++)
		ly[b] = (struct layer){xmalloc((size_t)sg.W * sg.H), NULL, 0, {0}, 0};
	rc = sink_open(&k, &sg, err, errlen);
	for (int l = 0; l < sg.nl && rc == 0; l += BATCH) {
		rc = slice_batch(F, &L, &sg, &cl, &k, l, ly, count, err, errlen);
		progress("slicing", l + BATCH < sg.nl ? l + BATCH : sg.nl, sg.nl);
	}
	progress_end();
	rc = sink_close(&k, &sg, count, rc, err, errlen);
	if (counts)
		memcpy(counts, count, sizeof count);
	for (int b = 0; b < BATCH; b++)
		free(ly[b].cls);
	free(k.path), free(cl.skin), free(cl.zs), free(cl.at), free(cl.cx), free(cl.tx), free(L.at), free(L.uv);
	return rc;
}
