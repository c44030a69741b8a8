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
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
	double best = INFINITY, ce[2], cn[2];
	/* a moved fibre is at most half a spacing from its lattice point, so the
	 * nearest centre is still among the 3 x 3 around the point's */
	for (int j = jc - 1; j <= jc + 1; j++) {
		double off = (j & 1) ? 0.5 : 0;
		int ic = (int)floor((uv[0] - L->u0) / L->s - off + 0.5);
		for (int i = ic - 1; i <= ic + 1; i++) {
			cell_centre(L, i, j, ce);
			double du = uv[0] - ce[0], dv = uv[1] - ce[1], d = MD(du, dv);
			if (d < best)
				best = d, bi = i, bj = j;
		}
	}
	if (bi < 0 || bj < 0 || bi > L->mi || bj > L->mj || L->at[(size_t)bj * (L->mi + 1) + bi] < 0)
		return 1;               /* between fibres or beyond the bundle: cladding */
	cell_centre(L, bi, bj, ce);
	double du = uv[0] - ce[0], dv = uv[1] - ce[1];
	static const int even[6][2] = {{1, 0}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}};
	static const int odd[6][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 0}, {0, -1}, {1, -1}};
	for (int k = 0; k < 6; k++) {
		const int *o = (bj & 1) ? odd[k] : even[k];
		cell_centre(L, bi + o[0], bj + o[1], cn);
		double eu = cn[0] - ce[0], ev = cn[1] - ce[1];
		/* distance from the point to the bisector with this neighbour, in mm */
		double num = (0.5 * eu - du) * (M[0][0] * eu + M[0][1] * ev) + (0.5 * ev - dv) * (M[1][0] * eu + M[1][1] * ev);
		if (num / sqrt(MD(eu, ev)) < 0.5 * gap)
			return 1;
	}
	return 2;
}

/* One layer's classes to a directory (grey PNG, a manifest line) or to the job's zip
 * (RGBA PNG); empty is the background colour in both. */
struct sink {
	const struct slice_opts *o;
	FILE *man;
	struct zip_writer z;
	unsigned char *px;
	char *path;
	size_t pathlen;
};

static const unsigned char grey[3] = {0, 128, 255}, rgba[3][4] = {{0, 0, 0, 255}, {128, 128, 128, 255}, {255, 255, 255, 255}};

static int emit(struct sink *k, int l, double z, int W, int H, const unsigned char *cls, char *err, size_t errlen)
{
	size_t n = (size_t)W * H;
	if (k->o->dir) {
		float *img = xmalloc(n * sizeof *img);
		int rc;
		for (size_t c = 0; c < n; c++)
			img[c] = grey[cls[c]] / 255.0f;
		snprintf(k->path, k->pathlen, "%s/slice-%05d.png", k->o->dir, l);
		rc = image_write(k->path, W, H, 1, img, 8, err, errlen);
		free(img);
		fprintf(k->man, "%d\t%.6f\tslice-%05d.png\n", l, z, l);
		return rc;
	}
	char name[64];
	size_t len;
	for (size_t c = 0; c < n; c++)
		memcpy(k->px + 4 * c, rgba[cls[c]], 4);
	unsigned char *png = png_encode(W, H, 4, k->px, &len, err, errlen);
	if (!png)
		return -1;
	snprintf(name, sizeof name, "layer_%d.png", l);
	zip_add(&k->z, name, png, len);
	free(png);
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
	double *zs;
	int *nz;
	unsigned char *skin;
};
enum { MAXHITS = 16 };

static void columns_build(const struct fibre_field *F, const struct slice_grid *sg, double gap, struct columns *cl)
{
	size_t n = (size_t)sg->W * sg->H;
	double *poly = NULL;
	int npoly = 0;
	struct trimesh solid = {0};
	char e2[256];
	cl->zs = xmalloc(n * MAXHITS * sizeof *cl->zs);
	cl->nz = xmalloc(n * sizeof *cl->nz);
	cl->skin = xcalloc(n, 1);
	if (display_solid(&F->m, F->zb, &solid, &poly, &npoly, e2, sizeof e2) < 0)
		warn("voxel slices: no skin of cladding at the walls: the display solid: %s", e2);
	trimesh_free(&solid);
	#pragma omp parallel for schedule(dynamic, 4)
	for (int y = 0; y < sg->H; y++)
		for (int x = 0; x < sg->W; x++) {
			double cx = sg->lo[0] + (x + 0.5) * sg->px, cy = sg->hi[1] - (y + 0.5) * sg->py;
			size_t c = (size_t)y * sg->W + x;
			cl->nz[c] = mesh_tree_vertical_hits(F->tree, cx, cy, F->zb, cl->zs + c * MAXHITS, MAXHITS);
			cl->skin[c] = npoly > 0 && polygon_edge_distance(poly, npoly, cx, cy) < 0.5 * gap;
		}
	free(poly);
}

/* Where the slices go: a folder of PNGs with a manifest, or a .gcvf (a zip). */
static int sink_open(struct sink *k, const struct slice_grid *sg, char *err, size_t errlen)
{
	const struct slice_opts *o = k->o;
	if (!o->dir) {
		zip_begin(&k->z, o->gcvf, o->gcvf_name);
		k->px = xmalloc((size_t)sg->W * sg->H * 4);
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
 * (count[3]: core turned cladding in the walls' skin). */
static void slice_layer(const struct fibre_field *F, const struct lattice *L, const struct slice_grid *sg,
                        const struct columns *cl, double gap, int l, unsigned char *cls, long count[4])
{
	double z = sg->lo[2] + (l + 0.5) * sg->layer_mm;
	long c0 = 0, c1 = 0, c2 = 0, c3 = 0;
	#pragma omp parallel for schedule(dynamic, 4) reduction(+ : c0, c1, c2, c3)
	for (int y = 0; y < sg->H; y++)
		for (int x = 0; x < sg->W; x++) {
			size_t c = (size_t)y * sg->W + x;
			int above = 0, m = 0;
			for (int q = 0; q < cl->nz[c]; q++)
				above += cl->zs[c * MAXHITS + q] > z;
			if (above & 1) {
				double p[3] = {sg->lo[0] + (x + 0.5) * sg->px, sg->hi[1] - (y + 0.5) * sg->py, z};
				m = classify(F, L, p, gap);
				if (m == 2 && cl->skin[c])
					m = 1, c3++;
			}
			cls[c] = (unsigned char)m;
			c0 += m == 0, c1 += m == 1, c2 += m == 2;
		}
	count[0] += c0, count[1] += c1, count[2] += c2, count[3] += c3;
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

int fibre_slices(const struct fibre_field *F, const struct fibre *fib, int nf, const int *ij, const double lat[4],
                 const struct slice_opts *o, long counts[4], char *err, size_t errlen)
{
	struct lattice L = {lat[0], lat[1], lat[2], lat[3], 0, 0, NULL, NULL};
	struct slice_grid sg = {{INFINITY, INFINITY, F->zb}, {-INFINITY, -INFINITY, -INFINITY}, 25.4 / o->dpi_x,
	                        25.4 / o->dpi_y, o->layer, 0, 0, 0};
	struct columns cl;
	long count[4] = {0, 0, 0, 0};
	struct sink k = {o, NULL, {0}, NULL, NULL, 0};
	unsigned char *cls;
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
	cls = xmalloc((size_t)sg.W * sg.H);
	rc = sink_open(&k, &sg, err, errlen);
	for (int l = 0; l < sg.nl && rc == 0; l++) {
		slice_layer(F, &L, &sg, &cl, o->gap, l, cls, count);
		rc = emit(&k, l, sg.lo[2] + (l + 0.5) * o->layer, sg.W, sg.H, cls, err, errlen);
		progress("slicing", l + 1, sg.nl);
	}
	progress_end();
	rc = sink_close(&k, &sg, count, rc, err, errlen);
	if (counts)
		memcpy(counts, count, sizeof count);
	free(k.px), free(k.path), free(cls), free(cl.skin), free(cl.zs), free(cl.nz), free(L.at), free(L.uv);
	return rc;
}
