/* svbrdf_map.c: the four svBRDF methods over one projection routine. The rendering is
 * linear, so every pixel's target image is its weights times the basis images, and
 * 270 numbers per pixel exist only while that pixel is being worked on. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crc32.h"
#include "kmeans.h"
#include "svbrdf_map.h"
#include "svbrdf_reduce.h"
#include "svbrdf_tile.h"
#include "util.h"

/* The per-pixel buffers' size: a metric of more samples is refused. */
#define MAP_MAX_SAMPLES 512
/* The gradient method's joint solve grows as the square of the pixels. */
#define GRADIENT_MAX_PIXELS 65536

int svmap_method_parse(const char *s)
{
	if (!strcmp(s, "clip")) return SV_CLIP;
	if (!strcmp(s, "convex")) return SV_CONVEX;
	if (!strcmp(s, "gradient")) return SV_GRADIENT;
	if (!strcmp(s, "cluster")) return SV_CLUSTER;
	return -1;
}

struct ctx {
	const struct gamut *g;
	const struct svbrdf *sv;
	double *BI;          /* M x ns x 3: the basis materials rendered */
	double sw[MAP_MAX_SAMPLES];      /* sqrt of the metric's sample weights */
	int ns;
	double spatial;
	/* cluster: per-cluster displacement images and pixel-to-cluster interpolation */
	int k, nn, K;
	double *centre, *disp, *Xk;
};

static void ctx_init(struct ctx *c, const struct gamut *g, const struct svbrdf *sv)
{
	int j, n3 = 3 * g->m->ns;
	c->g = g, c->sv = sv, c->ns = g->m->ns;
	for (j = 0; j < c->ns; j++)
		c->sw[j] = sqrt(g->m->w[j]);
	c->BI = xmalloc((size_t)sv->M * n3 * sizeof *c->BI);
	for (j = 0; j < sv->M; j++)
		metric_render(g->m, sv->basis.rho + (size_t)j * sv->basis.nh * 3, c->BI + (size_t)j * n3);
}

static void pixel_image(const struct ctx *c, size_t p, double *I)
{
	int j, s, M = c->sv->M, n = 3 * c->ns;
	const float *w = c->sv->w + p * M;
	memset(I, 0, (size_t)n * sizeof *I);
	for (j = 0; j < M; j++)
		if (w[j] != 0)
			for (s = 0; s < n; s++)
				I[s] += w[j] * c->BI[(size_t)j * n + s];
}

/* The clustering feature: the target's Lab image weighted by sqrt(w_s) (so squared
 * distances are the metric's L2 form), then the position scaled by the spatial
 * weight per image width. */
static void pixel_feature(const void *vc, size_t p, double *f)
{
	const struct ctx *c = vc;
	double I[3 * MAP_MAX_SAMPLES];
	int s, cols = c->sv->cols, n = 3 * c->ns;
	double L = c->sv->cols > c->sv->rows ? c->sv->cols : c->sv->rows;
	pixel_image(c, p, I);
	gamut_target(c->g, I, f);
	for (s = 0; s < n; s++)
		f[s] *= c->sw[s / 3];
	f[n] = c->spatial * (double)(p % cols) / L;
	f[n + 1] = c->spatial * (double)(p / cols) / L;
}

/* The target of the final clip for the cluster method: the pixel's feature plus the
 * clusters' displacements f(W x_k) - f(y_k), interpolated by inverse squared
 * feature distance to the nn nearest cluster centres (after Lau et al.). The
 * displacements are taken in the metric's feature space (CIELAB images), where
 * adding them is perceptually even. I gets that target, f the pixel's clustering
 * feature without its position, and x0 (when given) the start. */
static void displaced_feature(const struct ctx *c, size_t p, double *I, double *f, double *x0)
{
	int n = 3 * c->ns, q, s, best[16];
	double bd[16], wsum = 0, Y[3 * MAP_MAX_SAMPLES];
	pixel_image(c, p, Y);
	gamut_target(c->g, Y, I);
	for (s = 0; s < n; s++)
		f[s] = I[s] * c->sw[s / 3];
	/* by appearance only: clusters that split a uniform region by position have
	 * equal appearance, so every pixel of the region blends them alike and the
	 * region prints uniform (with the position in, it printed bands along the
	 * clusters' boundaries) */
	kmeans_nearest_n(c->centre, c->k, n + 2, n, f, c->nn, best, bd);
	for (q = 0; q < c->nn; q++) {
		bd[q] = 1 / (bd[q] + 1e-9);
		wsum += bd[q];
	}
	for (q = 0; q < c->nn; q++)
		for (s = 0; s < n; s++)
			I[s] += bd[q] / wsum * c->disp[(size_t)best[q] * n + s];
	if (x0) {
		/* the same blend of the clusters' own inks starts the pixel's projection */
		int i;
		for (i = 0; i < c->K; i++)
			x0[i] = 0;
		for (q = 0; q < c->nn; q++)
			for (i = 0; i < c->K; i++)
				x0[i] += bd[q] / wsum * c->Xk[(size_t)best[q] * c->K + i];
	}
}

/* Every pixel's own projection (the final clip), pixels with identical weights
 * sharing one. Each stops once a step gains less than SV_DE_TOL in distance, three
 * orders below a visible difference: run to the projection's own limit, the bench's
 * 1024 x 1024 cluster print takes 48 s instead of 29 and moves by 0.0009 Delta E
 * on average (formats/svbrdf.md). */
#define SV_DE_TOL 1e-3

static long clip_unique(const struct ctx *c, int displaced, float *X)
{
	const struct svbrdf *sv = c->sv;
	size_t n = (size_t)sv->rows * sv->cols, cap = 1, i, nu = 0;
	size_t *first, *table, *of;
	int K = c->g->K, M = sv->M, ns3 = 3 * c->ns;
	long total = 0;
	long ch, nch;
	struct proj_opts po = {.de_tol = SV_DE_TOL};
	while (cap < 2 * n)
		cap *= 2;
	table = xmalloc(cap * sizeof *table);
	memset(table, 0xff, cap * sizeof *table);
	first = xmalloc(n * sizeof *first);
	of = xmalloc(n * sizeof *of);
	for (i = 0; i < n; i++) {
		const float *w = sv->w + i * M;
		uint64_t h = 1469598103934665603ull;
		size_t b, j;
		for (j = 0; j < (size_t)M * sizeof(float); j++)
			h = (h ^ ((const unsigned char *)w)[j]) * 1099511628211ull;
		for (b = h & (cap - 1); table[b] != SIZE_MAX; b = (b + 1) & (cap - 1))
			if (!memcmp(sv->w + first[table[b]] * M, w, (size_t)M * sizeof *w))
				break;
		if (table[b] == SIZE_MAX) {
			table[b] = nu;
			first[nu++] = i;
		}
		of[i] = table[b];
	}
	/* every unique pixel starts from equal amounts of every ink, or after the
	 * cluster method from its clusters' inks blended as their displacements are,
	 * so its result is a function of its own weights (and the clustering) alone: a
	 * tile of the image gets the same bytes as the whole (a warm start from the
	 * previous pixel made each result depend on its neighbours in the table) */
	nch = (long)((nu + 63) / 64);
	{
		/* as the print holds them: a megapixel of distinct pixels is 50 MB less */
		float *Xu = xmalloc(nu * K * sizeof *Xu);
		#pragma omp parallel for schedule(dynamic) reduction(+:total)
		for (ch = 0; ch < nch; ch++) {
			double *I = xmalloc((size_t)ns3 * sizeof *I), *Y = xmalloc((size_t)ns3 * sizeof *Y), F;
			double *f = xmalloc((size_t)(ns3 + 2) * sizeof *f), x[256];
			size_t u;
			int q;
			for (u = (size_t)ch * 64; u < nu && u < (size_t)(ch + 1) * 64; u++) {
				if (displaced) {
					displaced_feature(c, first[u], Y, f, x);
				} else {
					pixel_image(c, first[u], I);
					gamut_target(c->g, I, Y);
					gamut_start(c->g, Y, x);
				}
				total += gamut_project(c->g, Y, x, &po, &F);
				for (q = 0; q < K; q++)
					Xu[u * K + q] = (float)x[q];
			}
			free(I);
			free(Y);
			free(f);
			progress("projecting", (double)ch + 1, (double)nch);
		}
		progress_end();
		for (i = 0; i < n; i++)
			for (int q = 0; q < K; q++)
				X[i * K + q] = Xu[of[i] * K + q];
		free(Xu);
	}
	free(table);
	free(first);
	free(of);
	return total;
}

/* The clip, a block of SV_BLOCK x SV_BLOCK pixels at a time, the blocks on a grid
 * fixed in the whole image's coordinates. A pixel's projection starts from its
 * left neighbour's answer in the block (the one above at a row's start), and a
 * pixel equal to one before it in the block takes that one's answer. An answer
 * then depends on its block alone, so a tile whose owned pixels start on the grid
 * gets the whole image's bytes. Started warm, a photograph-like 512 x 512 texture
 * (tests/mkmaps.py noisy) took 3.7 Newton steps a pixel instead of 6.7 from the
 * nearest ink, in a third of the time, its prints 0.0008 Delta E apart on
 * average and 0.44 at most. */
#define SV_BLOCK 8

struct block_work {
	double I[3 * MAP_MAX_SAMPLES], Y[3 * MAP_MAX_SAMPLES];
	double x[SV_BLOCK * SV_BLOCK][256];
	size_t at[SV_BLOCK * SV_BLOCK]; /* the pixel at each place, or SIZE_MAX */
};

static long clip_block(const struct ctx *c, struct block_work *bw, float *X, int cold, int gx, int gy, int ox, int oy)
{
	const struct svbrdf *sv = c->sv;
	int K = c->g->K, M = sv->M, j, k, q;
	struct proj_opts po = {.de_tol = SV_DE_TOL};
	long total = 0;
	for (j = 0; j < SV_BLOCK * SV_BLOCK; j++) {
		int lx = gx + j % SV_BLOCK - ox, ly = gy + j / SV_BLOCK - oy;
		size_t p = (size_t)ly * sv->cols + lx;
		double F;
		bw->at[j] = SIZE_MAX;
		if (lx < 0 || ly < 0 || lx >= sv->cols || ly >= sv->rows)
			continue;
		bw->at[j] = p;
		for (k = 0; k < j; k++)
			if (bw->at[k] != SIZE_MAX && !memcmp(sv->w + bw->at[k] * M, sv->w + p * M, (size_t)M * sizeof *sv->w))
				break;
		if (k < j) {
			memcpy(bw->x[j], bw->x[k], (size_t)K * sizeof **bw->x);
			continue;
		}
		pixel_image(c, p, bw->I);
		gamut_target(c->g, bw->I, bw->Y);
		if (cold)
			gamut_start(c->g, bw->Y, bw->x[j]);
		else if (j % SV_BLOCK && bw->at[j - 1] != SIZE_MAX)
			memcpy(bw->x[j], bw->x[j - 1], (size_t)K * sizeof **bw->x);
		else if (j >= SV_BLOCK && bw->at[j - SV_BLOCK] != SIZE_MAX)
			memcpy(bw->x[j], bw->x[j - SV_BLOCK], (size_t)K * sizeof **bw->x);
		else
			gamut_start(c->g, bw->Y, bw->x[j]);
		total += gamut_project(c->g, bw->Y, bw->x[j], &po, &F);
	}
	for (j = 0; j < SV_BLOCK * SV_BLOCK; j++)
		if (bw->at[j] != SIZE_MAX)
			for (q = 0; q < K; q++)
				X[bw->at[j] * K + q] = (float)bw->x[j][q];
	return total;
}

static long clip_blocks(const struct ctx *c, int cold, float *X)
{
	const struct svbrdf *sv = c->sv;
	struct tile t;
	char err[256];
	int ox = 0, oy = 0, bx0, by0, nbx, nby;
	long total = 0, b, nb;
	/* a tile's pixels in the whole image's coordinates */
	if (tile_meta_get(&sv->wf, &t, err, sizeof err) == 1)
		ox = t.win.x, oy = t.win.y;
	bx0 = ox / SV_BLOCK * SV_BLOCK, by0 = oy / SV_BLOCK * SV_BLOCK;
	nbx = (ox + sv->cols - bx0 + SV_BLOCK - 1) / SV_BLOCK, nby = (oy + sv->rows - by0 + SV_BLOCK - 1) / SV_BLOCK;
	nb = (long)nbx * nby;
	#pragma omp parallel reduction(+:total)
	{
		struct block_work *bw = xmalloc(sizeof *bw);
		#pragma omp for schedule(dynamic, 4)
		for (b = 0; b < nb; b++) {
			total += clip_block(c, bw, X, cold, bx0 + (int)(b % nbx) * SV_BLOCK, by0 + (int)(b / nbx) * SV_BLOCK, ox, oy);
			progress("projecting", (double)b + 1, (double)nb);
		}
		free(bw);
	}
	progress_end();
	return total;
}

/* The quantised final step of the thesis: only centres of the targets are
 * projected. */
static long clip_quantised(const struct ctx *c, int displaced, int N, unsigned long long seed, float *X);

struct qctx {
	const struct ctx *c;
	int displaced;
};

static void target_feature(const void *vq, size_t p, double *f)
{
	const struct qctx *q = vq;
	int n = 3 * q->c->ns, s;
	double I[3 * MAP_MAX_SAMPLES], tmp[3 * MAP_MAX_SAMPLES + 2];
	if (q->displaced) {
		displaced_feature(q->c, p, f, tmp, NULL);
	} else {
		pixel_image(q->c, p, I);
		gamut_target(q->c->g, I, f);
	}
	for (s = 0; s < n; s++)
		f[s] *= q->c->sw[s / 3];
}

static long clip_quantised(const struct ctx *c, int displaced, int N, unsigned long long seed, float *X)
{
	size_t n = (size_t)c->sv->rows * c->sv->cols, i;
	int d = 3 * c->ns, K = c->g->K, j, s;
	int *label = xmalloc(n * sizeof *label);
	double *centre = xmalloc((size_t)N * d * sizeof *centre), *Xc = xmalloc((size_t)N * K * sizeof *Xc);
	struct qctx q = {c, displaced};
	long total = 0;
	kmeans(target_feature, &q, n, d, N, seed, 20, 20000, label, centre);
	#pragma omp parallel for schedule(dynamic) reduction(+:total)
	for (j = 0; j < N; j++) {
		double Y[3 * MAP_MAX_SAMPLES], F;
		for (s = 0; s < d; s++)
			Y[s] = centre[(size_t)j * d + s] / c->sw[s / 3];
		gamut_start(c->g, Y, Xc + (size_t)j * K);
		total += gamut_project(c->g, Y, Xc + (size_t)j * K, NULL, &F);
	}
	for (i = 0; i < n; i++)
		for (j = 0; j < K; j++)
			X[i * K + j] = (float)Xc[(size_t)label[i] * K + j];
	free(label);
	free(centre);
	free(Xc);
	return total;
}

static long convex(const struct ctx *c, float *X)
{
	int M = c->sv->M, K = c->g->K, j, i, n3 = 3 * c->ns;
	double *Xb = xmalloc((size_t)M * K * sizeof *Xb), Y[3 * MAP_MAX_SAMPLES], F;
	size_t p, n = (size_t)c->sv->rows * c->sv->cols;
	long total = 0;
	/* map the basis; every pixel keeps its combination of it */
	for (j = 0; j < M; j++) {
		gamut_target(c->g, c->BI + (size_t)j * n3, Y);
		gamut_start(c->g, Y, Xb + (size_t)j * K);
		total += gamut_project(c->g, Y, Xb + (size_t)j * K, NULL, &F);
	}
	for (p = 0; p < n; p++)
		for (i = 0; i < K; i++) {
			double v = 0;
			for (j = 0; j < M; j++)
				v += c->sv->w[p * M + j] * Xb[(size_t)j * K + i];
			X[p * K + i] = (float)v;
		}
	free(Xb);
	return total;
}

static long gradient(const struct ctx *c, double alpha, float *X)
{
	int rows = c->sv->rows, cols = c->sv->cols, K = c->g->K, n3 = 3 * c->ns, r, col, e = 0;
	size_t n = (size_t)rows * cols, p, i;
	double *Y = xmalloc(n * n3 * sizeof *Y), *I = xmalloc((size_t)n3 * sizeof *I), *Xd, F;
	int *edges = xmalloc(4 * n * sizeof *edges);
	struct joint jt;
	long total;
	for (p = 0; p < n; p++) {
		pixel_image(c, p, I);
		gamut_target(c->g, I, Y + p * n3);
	}
	for (r = 0; r < rows; r++)
		for (col = 0; col < cols; col++) {
			if (col + 1 < cols)
				edges[2 * e] = r * cols + col, edges[2 * e + 1] = r * cols + col + 1, e++;
			if (r + 1 < rows)
				edges[2 * e] = r * cols + col, edges[2 * e + 1] = (r + 1) * cols + col, e++;
		}
	/* start from the clipped solution: the difference terms then only pull away
	 * from it where contrast was lost */
	total = clip_unique(c, 0, X);
	Xd = xmalloc(n * K * sizeof *Xd);
	for (i = 0; i < n * K; i++)
		Xd[i] = X[i];
	jt.n = (int)n, jt.Y = Y, jt.nedges = e, jt.edges = edges, jt.alpha = alpha;
	total += gamut_project_joint(c->g, &jt, Xd, NULL, &F);
	for (i = 0; i < n * K; i++)
		X[i] = (float)Xd[i];
	free(Y);
	free(I);
	free(Xd);
	free(edges);
	return total;
}

/* The clustering of the cluster method, as cluster(1) also writes it: labels, member
 * counts and mean weights per cluster, and the touching pairs with the length of
 * their shared boundary (4-neighbour pixel pairs). */
static void cluster_regions(struct ctx *c, int k, unsigned long long seed, int *label, double *centre,
                            double *wm, double *cnt, int **edges, int **border, int *nedges)
{
	int rows = c->sv->rows, cols = c->sv->cols, M = c->sv->M, d = 3 * c->ns + 2, j, s, r, col, e = 0;
	size_t n = (size_t)rows * cols, p;
	int *touch = xcalloc((size_t)k * k, sizeof *touch);
	kmeans(pixel_feature, c, n, d, k, seed, 20, 20000, label, centre);
	memset(wm, 0, (size_t)k * M * sizeof *wm);
	memset(cnt, 0, (size_t)k * sizeof *cnt);
	for (p = 0; p < n; p++) {
		cnt[label[p]] += 1;
		for (j = 0; j < M; j++)
			wm[(size_t)label[p] * M + j] += c->sv->w[p * M + j];
	}
	for (j = 0; j < k; j++)
		for (s = 0; s < M; s++)
			wm[(size_t)j * M + s] = cnt[j] > 0 ? wm[(size_t)j * M + s] / cnt[j] : 1.0 / M;
	for (r = 0; r < rows; r++)
		for (col = 0; col < cols; col++) {
			int a = label[(size_t)r * cols + col], b;
			if (col + 1 < cols && (b = label[(size_t)r * cols + col + 1]) != a)
				touch[(size_t)(a < b ? a : b) * k + (a < b ? b : a)]++;
			if (r + 1 < rows && (b = label[(size_t)(r + 1) * cols + col]) != a)
				touch[(size_t)(a < b ? a : b) * k + (a < b ? b : a)]++;
		}
	*edges = xmalloc((size_t)k * k * 2 * sizeof **edges);
	*border = xmalloc((size_t)k * k * sizeof **border);
	for (j = 0; j < k; j++)
		for (s = j + 1; s < k; s++)
			if (touch[(size_t)j * k + s]) {
				(*edges)[2 * e] = j, (*edges)[2 * e + 1] = s;
				(*border)[e++] = touch[(size_t)j * k + s];
			}
	*nedges = e;
	free(touch);
}

int svbrdf_cluster(const struct metric *m, const struct svbrdf *sv, const struct cluster_opts *o,
                   struct cluster_result *res, char *err, size_t errlen)
{
	int k = o->k;
	struct gamut g = {0};
	struct ctx c = {0};
	int n3 = 3 * m->ns;
	g.m = m;
	ERRF_UNLESS((size_t)k <= (size_t)sv->rows * sv->cols, "k = %d clusters is more than the %zu pixels", k,
	            (size_t)sv->rows * sv->cols);
	ERRF_UNLESS(m->ns <= MAP_MAX_SAMPLES, "the metric has %d samples; svBRDF mapping takes at most %d", m->ns,
	            MAP_MAX_SAMPLES);
	ctx_init(&c, &g, sv);
	c.spatial = o->spatial;
	{
		double *centre = xmalloc((size_t)k * (n3 + 2) * sizeof *centre);
		cluster_regions(&c, k, o->seed, res->label, centre, res->meanw, res->count, &res->edges, &res->border,
		                &res->nedges);
		free(centre);
	}
	free(c.BI);
	return 0;
}

/* The model of the image sv (already reduced): its clusters, each cluster's
 * mean BRDF projected alone and then jointly with the difference terms, and the
 * displacements f(W x_k) - f(y_k). */
static long model_build(struct ctx *c, const struct svmap_opts *o, struct cluster_model *cm)
{
	int K = c->g->K, M = c->sv->M, n3 = 3 * c->ns, d = n3 + 2, k = o->k, j, s, q, e, *edges, *border;
	size_t n = (size_t)c->sv->rows * c->sv->cols;
	int *label = xmalloc(n * sizeof *label);
	double *wm = xmalloc((size_t)k * M * sizeof *wm), *cnt = xmalloc((size_t)k * sizeof *cnt);
	double *Y = xmalloc((size_t)k * n3 * sizeof *Y), *Ik = xcalloc((size_t)k * n3, sizeof *Ik), F;
	struct joint jt;
	long total = 0;
	cm->k = k, cm->nn = o->neighbours < k ? o->neighbours : k, cm->K = K, cm->n3 = n3;
	cm->centre = xmalloc((size_t)k * d * sizeof *cm->centre), cm->Xk = xmalloc((size_t)k * K * sizeof *cm->Xk);
	cm->disp = xmalloc((size_t)k * n3 * sizeof *cm->disp);
	c->spatial = o->spatial;
	cluster_regions(c, k, o->seed, label, cm->centre, wm, cnt, &edges, &border, &e);
	/* cluster means in weight space (so each mean is a BRDF), and their images */
	for (j = 0; j < k; j++) {
		for (q = 0; q < M; q++)
			for (s = 0; s < n3; s++)
				Ik[(size_t)j * n3 + s] += wm[(size_t)j * M + q] * c->BI[(size_t)q * n3 + s];
		gamut_target(c->g, Ik + (size_t)j * n3, Y + (size_t)j * n3);
	}
	for (j = 0; j < k; j++) {
		gamut_start(c->g, Y + (size_t)j * n3, cm->Xk + (size_t)j * K);
		total += gamut_project(c->g, Y + (size_t)j * n3, cm->Xk + (size_t)j * K, NULL, &F);
	}
	jt.n = k, jt.Y = Y, jt.nedges = e, jt.edges = edges, jt.alpha = o->alpha;
	total += gamut_project_joint(c->g, &jt, cm->Xk, NULL, &F);
	for (j = 0; j < k; j++) {
		double Ip[3 * MAP_MAX_SAMPLES];
		gamut_render(c->g, cm->Xk + (size_t)j * K, Ip);
		gamut_target(c->g, Ip, cm->disp + (size_t)j * n3);
		for (s = 0; s < n3; s++)
			cm->disp[(size_t)j * n3 + s] -= Y[(size_t)j * n3 + s];
	}
	free(label), free(wm), free(cnt), free(Y), free(Ik), free(edges), free(border);
	return total;
}

/* Every pixel's final clip with the model's displacements. */
static long model_apply(struct ctx *c, const struct cluster_model *cm, const struct svmap_opts *o, float *X)
{
	c->k = cm->k, c->nn = cm->nn, c->K = cm->K;
	c->centre = cm->centre, c->disp = cm->disp, c->Xk = cm->Xk;
	return o->quantise ? clip_quantised(c, 1, o->quantise, o->seed, X) : clip_unique(c, 1, X);
}

uint32_t gamut_crc(const struct gamut *g)
{
	return crc32_update(0, g->G, (size_t)g->K * g->m->ns * 3 * sizeof *g->G);
}

/* sv reduced by S into red (whose basis is sv's, not a copy) */
static void reduce_image(const struct svbrdf *sv, int S, struct svbrdf *red)
{
	struct reducer rd;
	int y, M = sv->M;
	reducer_init(&rd, sv->cols, sv->rows, M, S);
	*red = *sv;
	red->rows = rd.rh, red->cols = rd.rw;
	red->w = xmalloc((size_t)rd.rw * rd.rh * M * sizeof *red->w);
	for (y = 0; y < sv->rows; y++)
		if (reducer_row(&rd, y, sv->w + (size_t)y * sv->cols * M))
			memcpy(red->w + (size_t)(y / S) * rd.rw * M, rd.out, (size_t)rd.rw * M * sizeof *rd.out);
	reducer_free(&rd);
}

long svbrdf_cluster_model(const struct gamut *g, const struct svbrdf *sv, const struct svmap_opts *o,
                          struct cluster_model *cm, char *err, size_t errlen)
{
	struct ctx c = {0};
	struct svbrdf red;
	const char *given = afs_meta_get(&sv->wf, "reduced"), *img = afs_meta_get(&sv->wf, "reduced.image");
	long total;
	memset(cm, 0, sizeof *cm);
	if (given) {
		int wh[2];
		ERRF_UNLESS(img && meta_ints(given, &cm->S, 1) == 0 && cm->S >= 1 && meta_ints(img, wh, 2) == 0,
		            "meta reduced=%s needs reduced.image=W,H (pbr-svbrdf --cluster-image writes both)", given);
		cm->W = wh[0], cm->H = wh[1];
		red = *sv;
	} else {
		cm->S = reduce_factor(sv->cols, sv->rows), cm->W = sv->cols, cm->H = sv->rows;
		if (cm->S > 1)
			reduce_image(sv, cm->S, &red);
		else
			red = *sv;
	}
	if ((size_t)o->k > (size_t)red.rows * red.cols) {
		snprintf(err, errlen, "k = %d clusters is more than the %zu pixels clustered", o->k,
		         (size_t)red.rows * red.cols);
		if (red.w != sv->w)
			free(red.w);
		return -1;
	}
	ctx_init(&c, g, &red);
	total = model_build(&c, o, cm);
	cm->gamut = gamut_crc(g), cm->basis = tile_basis_crc(&sv->basis);
	free(c.BI);
	if (red.w != sv->w)
		free(red.w);
	return total;
}

/* A model given for sv: made over the same inks, metric and basis, of the image sv
 * is (or is a tile of). */
static int model_check(const struct gamut *g, const struct svbrdf *sv, const struct cluster_model *cm, char *err,
                       size_t errlen)
{
	struct tile t;
	int W = sv->cols, H = sv->rows;
	ERRF_UNLESS(cm->gamut == gamut_crc(g) && cm->K == g->K && cm->n3 == 3 * g->m->ns,
	            "the cluster model was made over other inks or another metric (model.gamut %08x, these %08x)",
	            (unsigned)cm->gamut, (unsigned)gamut_crc(g));
	ERRF_UNLESS(cm->basis == tile_basis_crc(&sv->basis),
	            "the cluster model was made over another basis (model.basis %08x, this svBRDF's %08x)",
	            (unsigned)cm->basis, (unsigned)tile_basis_crc(&sv->basis));
	switch (tile_meta_get(&sv->wf, &t, err, errlen)) {
	case -1: return -1;
	case 1: W = t.W, H = t.H; break;
	}
	ERRF_UNLESS(W == cm->W && H == cm->H, "the cluster model is of a %d x %d image, this svBRDF of %d x %d",
	            cm->W, cm->H, W, H);
	return 0;
}

/* What a method takes, checked before any work. */
static int map_check(const struct gamut *g, const struct svbrdf *sv, const struct svmap_opts *o, char *err,
                     size_t errlen)
{
	size_t n = (size_t)sv->rows * sv->cols;
	ERRF_UNLESS(g->m->ns <= MAP_MAX_SAMPLES, "the metric has %d samples; svBRDF mapping takes at most %d", g->m->ns,
	            MAP_MAX_SAMPLES);
	ERRF_UNLESS(o->method != SV_GRADIENT || n <= GRADIENT_MAX_PIXELS,
	            "the gradient method takes at most %d pixels (%d x %d given); use cluster", GRADIENT_MAX_PIXELS,
	            sv->cols, sv->rows);
	ERRF_UNLESS(o->method != SV_CLUSTER || o->model || (size_t)o->k <= n, "k = %d clusters is more than the %zu pixels",
	            o->k, n);
	if (o->method == SV_CLUSTER && o->model)
		return model_check(g, sv, o->model, err, errlen);
	return 0;
}

long svmap_run(const struct gamut *g, const struct svbrdf *sv, const struct svmap_opts *o, float *X, float *delta_e,
               char *err, size_t errlen)
{
	struct ctx c = {0};
	size_t p, n = (size_t)sv->rows * sv->cols;
	long total = 0;
	if (map_check(g, sv, o, err, errlen) < 0)
		return -1;
	ctx_init(&c, g, sv);
	switch (o->method) {
	case SV_CLIP: total = o->quantise ? clip_quantised(&c, 0, o->quantise, o->seed, X) : clip_blocks(&c, o->cold, X); break;
	case SV_CONVEX: total = convex(&c, X); break;
	case SV_GRADIENT: total = gradient(&c, o->alpha, X); break;
	case SV_CLUSTER:
		if (o->model) {
			total = model_apply(&c, o->model, o, X);
		} else {
			struct cluster_model cm;
			if ((total = svbrdf_cluster_model(g, sv, o, &cm, err, errlen)) >= 0)
				total += model_apply(&c, &cm, o, X);
			cluster_model_free(&cm);
			if (total < 0) {
				free(c.BI);
				return -1;
			}
		}
		break;
	}
	/* the error map: each printed pixel against its original target */
	#pragma omp parallel for schedule(static)
	for (p = 0; p < n; p++) {
		double I[3 * MAP_MAX_SAMPLES], Y[3 * MAP_MAX_SAMPLES], x[256];
		int i;
		pixel_image(&c, p, I);
		gamut_target(g, I, Y);
		for (i = 0; i < g->K; i++)
			x[i] = X[p * g->K + i];
		delta_e[p] = (float)pow(gamut_objective(g, x, Y, NULL), 1 / g->m->p);
	}
	free(c.BI);
	return total;
}
