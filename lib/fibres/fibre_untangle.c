/* fibre_untangle.c: cores that cross get thinner where they cross. Sections are
 * built in each fibre's own normal plane, so where neighbours are not parallel
 * (the face's fibres fan out and turn at different heights) the gap held in one
 * fibre's plane does not hold between the tubes drawn through both; and a sharp
 * bend folds a wide tube onto itself. Shrinking the sections at the crossing faces
 * toward the fibre's axis removes both without moving any fibre. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fibre.h"
#include "util.h"
#include "vec3.h"

#define MAXPAIRS 200000

/* The fibre a face of the joined mesh belongs to, and its two sections. */
static int face_owner(const long *fo, int nc, long face, const int *const *keep, const int *nk, int *s0, int *s1)
{
	int lo = 0, hi = nc - 1;
	while (lo < hi) {
		int mid = (lo + hi + 1) / 2;
		if (fo[mid] <= face)
			lo = mid;
		else
			hi = mid - 1;
	}
	long L = face - fo[lo];
	int n = nk[lo];
	if (L < 12L * (n - 1)) {
		*s0 = keep[lo][L / 12], *s1 = keep[lo][L / 12 + 1];
	} else {
		/* the caps alternate: start, end */
		*s0 = *s1 = (L - 12L * (n - 1)) % 2 ? keep[lo][n - 1] : keep[lo][0];
	}
	return lo;
}

static void centroid6(const struct trimesh *m, long v0, double *c)
{
	c[0] = c[1] = c[2] = 0;
	for (int k = 0; k < 6; k++)
		for (int e = 0; e < 3; e++)
			c[e] += m->v[3 * (v0 + k) + e] / 6;
}

/* Squared distance between segments p0 p1 and q0 q1 (Ericson, Real-Time Collision
 * Detection, 5.1.9). */
static double seg_seg2(const double *p0, const double *p1, const double *q0, const double *q1)
{
	double d1[3], d2[3], r[3], a, e, f, s, t, c, b, den, x[3];
	for (int k = 0; k < 3; k++)
		d1[k] = p1[k] - p0[k], d2[k] = q1[k] - q0[k], r[k] = p0[k] - q0[k];
	a = vec3_dot(d1, d1), e = vec3_dot(d2, d2), f = vec3_dot(d2, r);
	if (a <= 1e-300 && e <= 1e-300)
		return vec3_dot(r, r);
	if (a <= 1e-300) {
		s = 0, t = fmin(fmax(f / e, 0), 1);
	} else {
		c = vec3_dot(d1, r);
		if (e <= 1e-300) {
			t = 0, s = fmin(fmax(-c / a, 0), 1);
		} else {
			b = vec3_dot(d1, d2), den = a * e - b * b;
			s = den > 0 ? fmin(fmax((b * f - c * e) / den, 0), 1) : 0;
			t = (b * s + f) / e;
			if (t < 0)
				t = 0, s = fmin(fmax(-c / a, 0), 1);
			else if (t > 1)
				t = 1, s = fmin(fmax((b - c) / a, 0), 1);
		}
	}
	for (int k = 0; k < 3; k++)
		x[k] = p0[k] + d1[k] * s - q0[k] - d2[k] * t;
	return vec3_dot(x, x);
}

static void chunk_capsule(const struct trimesh *m, struct tube_chunk *k)
{
	k->r = 0;
	for (int q = 0; q < k->n; q++) {
		const int *t = m->f + 3 * (k->f0 + (long)q * k->stride);
		for (int e = 0; e < 3; e++) {
			const double *v = m->v + 3 * (size_t)t[e];
			k->r = fmax(k->r, sqrt(seg_seg2(k->a, k->b, v, v)));
		}
	}
	/* wider than the slack tube_chunks_meet allows, so the box test only ever
	 * spares it a pair it would refuse */
	double w = k->r * (1 + 1e-9) + 1e-9;
	for (int c = 0; c < 3; c++)
		k->lo[c] = fmin(k->a[c], k->b[c]) - w, k->hi[c] = fmax(k->a[c], k->b[c]) + w;
}

void tube_chunks(const struct trimesh *m, long vo, long fo, int nk, struct tube_chunk *k)
{
	long caps = fo + 12L * (nk - 1), ends = vo + 6L * nk;
	for (int s = 0; s + 1 < nk; s++) {
		k[s] = (struct tube_chunk){.f0 = fo + 12L * s, .n = 12, .stride = 1};
		centroid6(m, vo + 6L * s, k[s].a), centroid6(m, vo + 6L * (s + 1), k[s].b);
	}
	/* the caps: from the end ring's centre to the cap's centre vertex */
	k[nk - 1] = (struct tube_chunk){.f0 = caps, .n = 6, .stride = 2};
	centroid6(m, vo, k[nk - 1].a);
	memcpy(k[nk - 1].b, m->v + 3 * ends, sizeof k->b);
	k[nk] = (struct tube_chunk){.f0 = caps + 1, .n = 6, .stride = 2};
	centroid6(m, vo + 6L * (nk - 1), k[nk].a);
	memcpy(k[nk].b, m->v + 3 * (ends + 1), sizeof k->b);
	for (int s = 0; s <= nk; s++)
		chunk_capsule(m, &k[s]);
}

int tube_chunks_meet(const struct tube_chunk *a, const struct tube_chunk *b)
{
	for (int c = 0; c < 3; c++)
		if (a->lo[c] > b->hi[c] || b->lo[c] > a->hi[c])
			return 0;
	double R = a->r + b->r;
	return seg_seg2(a->a, a->b, b->a, b->b) <= R * R * (1 + 1e-9) + 1e-18;
}

static int share_vertex(const struct trimesh *m, long f, long g)
{
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			if (m->f[3 * f + i] == m->f[3 * g + j])
				return 1;
	return 0;
}

static void face_coords(const struct trimesh *m, long f, double *x)
{
	for (int e = 0; e < 3; e++)
		memcpy(x + 3 * e, m->v + 3 * (size_t)m->f[3 * f + e], 3 * sizeof *x);
}

struct hits {
	long n, cap;
	long *f;
};

/* each face's box, 6 floats: most face pairs of two capsules that meet are
 * told apart by their boxes before the exact test */
static int face_boxes_meet(const float *box, long f, long g)
{
	const float *a = box + 6 * f, *b = box + 6 * g;
	return !(a[0] > b[3] || b[0] > a[3] || a[1] > b[4] || b[1] > a[4] || a[2] > b[5] || b[2] > a[5]);
}

static void add_hit(struct hits *h, long f, long g)
{
	if (h->n == h->cap)
		h->cap = h->cap ? 2 * h->cap : 16, h->f = xreallocarray(h->f, h->cap, 2 * sizeof *h->f);
	h->f[2 * h->n] = f, h->f[2 * h->n + 1] = g, h->n++;
}

static void chunk_pair(const struct trimesh *m, const float *box, const struct tube_chunk *a, const struct tube_chunk *b,
                       int same_tube, int same_chunk, struct hits *h)
{
	double x[9], y[9];
	for (int p = 0; p < a->n; p++) {
		long f = a->f0 + (long)p * a->stride;
		face_coords(m, f, x);
		for (int q = same_chunk ? p + 1 : 0; q < b->n; q++) {
			long g = b->f0 + (long)q * b->stride;
			if (!face_boxes_meet(box, f, g))
				continue;
			/* faces of one tube that share a vertex are neighbours on it */
			if (same_tube && share_vertex(m, f, g))
				continue;
			face_coords(m, g, y);
			if (triangles_intersect(x, y))
				add_hit(h, f, g);
		}
	}
}

/* What round 0 of a mesh's first call found, for a later meshing pass (after
 * fibres were left out, every section is built again, but most come out as they
 * were): each fibre's tube as it was then (nk 0: none) and, per fibre, the
 * crossing face pairs it had with each candidate partner of no smaller index, as
 * face offsets within the two tubes. A pair of tubes both bit for bit as then
 * crosses where it crossed then. */
struct memo_hit {
	int with;
	long f, g;
};
struct tube_memo {
	int on, nf;             /* recorded; fibres 0 .. nf - 1 in it */
	int *nk;
	long *vo;               /* per fibre: its vertices' first double in v */
	double *v;
	long *ho;               /* per fibre: its hits from ho[i] to ho[i + 1] */
	struct memo_hit *h;
};

/* What the crossing checks keep between rounds: each face's box, and each tube's
 * capsules, from co[c] to co[c + 1]. */
struct tube_boxes {
	float *box;
	long *co;
	struct tube_chunk *ch;
};

static void memo_record(struct tube_memo *mo, const struct trimesh *m, const long *fo, const long *vo, const int *nk,
                        int nc, const int *cand, long ncand, const int *idx, const struct hits *h)
{
	int nf = nc > 0 ? idx[nc - 1] + 1 : 0;
	long nh = 0;
	mo->on = 1, mo->nf = nf;
	mo->nk = xcalloc((size_t)nf + 1, sizeof *mo->nk);
	mo->vo = xcalloc((size_t)nf + 1, sizeof *mo->vo);
	mo->ho = xcalloc((size_t)nf + 1, sizeof *mo->ho);
	mo->v = xmalloc((size_t)(3 * m->nv > 0 ? 3 * m->nv : 1) * sizeof *mo->v);
	if (m->nv)   /* no tubes: m->v may be NULL */
		memcpy(mo->v, m->v, 3 * (size_t)m->nv * sizeof *mo->v);
	for (int c = 0; c < nc; c++)
		mo->nk[idx[c]] = nk[c], mo->vo[idx[c]] = 3 * vo[c];
	/* candidates come grouped by their first tube, in order */
	for (long q = 0; q < ncand; q++)
		mo->ho[idx[cand[2 * q]] + 1] += h[q].n, nh += h[q].n;
	for (int i = 0; i < nf; i++)
		mo->ho[i + 1] += mo->ho[i];
	mo->h = xmalloc((size_t)(nh > 0 ? nh : 1) * sizeof *mo->h);
	for (long q = 0, k = 0; q < ncand; q++) {
		int a = cand[2 * q], b = cand[2 * q + 1];
		for (long j = 0; j < h[q].n; j++, k++)
			mo->h[k] = (struct memo_hit){idx[b], h[q].f[2 * j] - fo[a], h[q].f[2 * j + 1] - fo[b]};
	}
}

/* Is compact tube c of m bit for bit the memo's tube of fibre i? */
static int memo_same(const struct tube_memo *mo, const struct trimesh *m, long vo, int nk, int i)
{
	return mo->on && i < mo->nf && mo->nk[i] == nk &&
	       !memcmp(mo->v + mo->vo[i], m->v + 3 * vo, 3 * (size_t)(6 * nk + 2) * sizeof *m->v);
}

struct thin_memo {
	struct tube_memo kind[2];       /* the pushed-out copy, the cores */
};

struct thin_memo *thin_memo_new(void)
{
	return xcalloc(1, sizeof(struct thin_memo));
}

void thin_memo_free(struct thin_memo *t)
{
	for (int k = 0; t && k < 2; k++) {
		struct tube_memo *mo = &t->kind[k];
		free(mo->nk), free(mo->vo), free(mo->v), free(mo->ho), free(mo->h);
	}
	free(t);
}

/* The crossing face pairs among the candidate tube pairs, in candidate order.
 * Only pairs with a dirty tube are tested: the others are as they were when last
 * tested, and had no crossing then, or both would have been thinned. */
static long crossings(const struct trimesh *m, const long *fo, const long *vo, const int *nk, int nc, const int *cand,
                      long ncand, const int *idx, const unsigned char *dirty, const unsigned char *same,
                      struct tube_memo *memo, struct tube_boxes *tb, int *pairs, long maxpairs)
{
	long n = 0;
	struct hits *h = xcalloc((size_t)(ncand > 0 ? ncand : 1), sizeof *h);
	#pragma omp parallel for schedule(dynamic, 32)
	for (int c = 0; c < nc; c++) {
		if (!dirty[c])
			continue;
		for (long f = fo[c]; f < fo[c + 1]; f++) {
			/* rounded outwards, so a float box never misses a touch */
			float *b = tb->box + 6 * f;
			for (int k = 0; k < 3; k++) {
				double lo = INFINITY, hi = -INFINITY;
				for (int e = 0; e < 3; e++)
					lo = fmin(lo, m->v[3 * (size_t)m->f[3 * f + e] + k]), hi = fmax(hi, m->v[3 * (size_t)m->f[3 * f + e] + k]);
				b[k] = nextafterf((float)lo, -INFINITY), b[3 + k] = nextafterf((float)hi, INFINITY);
			}
		}
		tube_chunks(m, vo[c], fo[c], nk[c], tb->ch + tb->co[c]);
	}
	#pragma omp parallel for schedule(dynamic, 64)
	for (long q = 0; q < ncand; q++) {
		int a = cand[2 * q], b = cand[2 * q + 1];
		if (!dirty[a] && !dirty[b])
			continue;
		if (same && same[a] && same[b]) {
			for (long k = memo->ho[idx[a]]; k < memo->ho[idx[a] + 1]; k++)
				if (memo->h[k].with == idx[b])
					add_hit(&h[q], fo[a] + memo->h[k].f, fo[b] + memo->h[k].g);
			continue;
		}
		for (long i = tb->co[a]; i < tb->co[a + 1]; i++)
			for (long j = a == b ? i : tb->co[b]; j < tb->co[b + 1]; j++)
				if (tube_chunks_meet(&tb->ch[i], &tb->ch[j]))
					chunk_pair(m, tb->box, &tb->ch[i], &tb->ch[j], a == b, i == j, &h[q]);
	}
	if (memo && !memo->on)
		memo_record(memo, m, fo, vo, nk, nc, cand, ncand, idx, h);
	for (long q = 0; q < ncand; q++) {
		for (long k = 0; k < h[q].n; k++, n++)
			if (n < maxpairs)
				pairs[2 * n] = (int)h[q].f[2 * k], pairs[2 * n + 1] = (int)h[q].f[2 * k + 1];
		free(h[q].f);
	}
	free(h);
	return n;
}

static void shrink_section(struct fibre *f, int j, double k)
{
	const double *p = f->p + 3 * j;
	double *sv = f->sec + 18 * j;
	for (int q = 0; q < 6; q++)
		for (int c = 0; c < 3; c++)
			sv[3 * q + c] = p[c] + k * (sv[3 * q + c] - p[c]);
	f->core[j] *= k;
}

/* Candidate pairs of tubes (compact indices, a <= b): each with itself, its
 * neighbours and theirs. */
static long candidates(const int *nb, const int *idx, int nc, int nf, int **out)
{
	int *comp = xmalloc((size_t)(nf > 0 ? nf : 1) * sizeof *comp), *cand;
	long n = 0;
	for (int i = 0; i < nf; i++)
		comp[i] = -1;
	for (int c = 0; c < nc; c++)
		comp[idx[c]] = c;
	cand = xmalloc((size_t)(nc > 0 ? nc : 1) * 2 * 19 * sizeof *cand);
	for (int c = 0; c < nc; c++) {
		int ring[19], nr = 0, i = idx[c];
		ring[nr++] = c;
		for (int k = 0; k < 6; k++) {
			int m = nb[6 * i + k];
			if (m < 0)
				continue;
			for (int l = -1; l < 6; l++) {
				int q = l < 0 ? m : nb[6 * m + l], cq, seen = 0;
				if (q < 0 || (cq = comp[q]) < c)
					continue;
				for (int r = 0; r < nr; r++)
					seen |= ring[r] == cq;
				if (!seen && nr < 19)
					ring[nr++] = cq;
			}
		}
		for (int r = 0; r < nr; r++)
			cand[2 * n] = c, cand[2 * n + 1] = ring[r], n++;
	}
	free(comp);
	*out = cand;
	return n;
}

/* The printed fibres' cores as one mesh (ends pushed ext mm out), with the
 * sections shrunk by `shrink` a round where tubes cross, until none do or `rounds`
 * pass. Sections to keep come from fibre_core_sections once. ver[i] counts the
 * times fibre i's sections changed, clean[i] the count at which its tube in this
 * mesh last had no crossing with any of its candidates: pairs of two such tubes
 * are not tested again. Returns the crossings left; *shrunk adds the sections
 * shrunk (each once); where a crossing is left, *fa, *fb name two fibres and at[3]
 * a point, and out (when not NULL) flags one fibre of every pair still crossing. */
static long untangled(struct fibre *fib, int nf, const int *nb, double tol, double max_seg, double ext, double shrink,
                      int rounds, unsigned *ver, unsigned *clean, struct tube_memo *memo, struct trimesh *m,
                      long *shrunk, int *fa, int *fb, double at[3], unsigned char *out)
{
	int nc = 0, *idx = xmalloc((size_t)(nf > 0 ? nf : 1) * sizeof *idx), *nk, **keep;
	long *fo, *vo, left = 0;
	int *pairs = xmalloc(2 * (size_t)MAXPAIRS * sizeof *pairs);
	unsigned char **mark;
	for (int i = 0; i < nf; i++)
		if (fibre_printed(&fib[i]) && fib[i].n >= 2)
			idx[nc++] = i;
	nk = xmalloc((size_t)(nc > 0 ? nc : 1) * sizeof *nk);
	keep = xmalloc((size_t)(nc > 0 ? nc : 1) * sizeof *keep);
	mark = xmalloc((size_t)(nc > 0 ? nc : 1) * sizeof *mark);
	fo = xmalloc((size_t)(nc + 1) * sizeof *fo);
	vo = xmalloc((size_t)(nc + 1) * sizeof *vo);
	for (int c = 0; c < nc; c++) {
		keep[c] = xmalloc((size_t)fib[idx[c]].n * sizeof **keep);
		nk[c] = fibre_core_sections(&fib[idx[c]], tol, max_seg, keep[c]);
		mark[c] = xcalloc((size_t)fib[idx[c]].n, 1);
	}
	int *cand;
	long ncand = candidates(nb, idx, nc, nf, &cand);
	memset(m, 0, sizeof *m);
	for (int c = 0; c < nc; c++) {
		fo[c] = m->nf, vo[c] = m->nv;
		fibre_core_mesh(&fib[idx[c]], keep[c], nk[c], ext, m);
	}
	fo[nc] = m->nf, vo[nc] = m->nv;
	struct tube_boxes tb;
	unsigned char *dirty = xmalloc((size_t)(nc > 0 ? nc : 1));
	/* the tests' check on what is not tested again: with this set, everything is */
	int every = getenv("APPFAB_THIN_EVERY_PAIR") != NULL;
	for (int c = 0; c < nc; c++)
		dirty[c] = every || clean[idx[c]] != ver[idx[c]];
	tb.co = xmalloc((size_t)(nc + 1) * sizeof *tb.co);
	tb.co[0] = 0;
	for (int c = 0; c < nc; c++)
		tb.co[c + 1] = tb.co[c] + nk[c] + 1;
	tb.ch = xmalloc((size_t)(tb.co[nc] > 0 ? tb.co[nc] : 1) * sizeof *tb.ch);
	tb.box = xmalloc((size_t)(m->nf > 0 ? m->nf : 1) * 6 * sizeof *tb.box);
	unsigned char *same = NULL;
	if (memo->on && !every) {
		same = xmalloc((size_t)(nc > 0 ? nc : 1));
		#pragma omp parallel for schedule(dynamic, 64)
		for (int c = 0; c < nc; c++)
			same[c] = memo_same(memo, m, vo[c], nk[c], idx[c]);
	}
	for (int round = 0;; round++) {
		/* the memo is of a round 0, before any thinning of this call */
		left = crossings(m, fo, vo, nk, nc, cand, ncand, idx, dirty, round ? NULL : same, round ? NULL : memo, &tb,
		                 pairs, MAXPAIRS);
		if (!left || round == rounds)
			break;
		for (long k = 0; k < left && k < MAXPAIRS; k++)
			for (int e = 0; e < 2; e++) {
				int s0, s1, c = face_owner(fo, nc, pairs[2 * k + e], (const int *const *)keep, nk, &s0, &s1);
				mark[c][s0] |= 1, mark[c][s1] |= 1;
			}
		long more = 0;
		#pragma omp parallel for schedule(dynamic, 32) reduction(+ : more)
		for (int c = 0; c < nc; c++) {
			dirty[c] = 0;
			for (int j = 0; j < fib[idx[c]].n; j++)
				if (mark[c][j] & 1) {
					/* bit 1: shrunk before, counted once */
					shrink_section(&fib[idx[c]], j, shrink);
					more += !(mark[c][j] & 2);
					mark[c][j] = 2;
					dirty[c] = 1;
				}
			ver[idx[c]] += dirty[c];
			dirty[c] |= every;
			if (dirty[c]) {
				/* the same faces: only the tube's vertices move */
				struct trimesh t = {0};
				fibre_core_mesh(&fib[idx[c]], keep[c], nk[c], ext, &t);
				memcpy(m->v + 3 * vo[c], t.v, 3 * (size_t)t.nv * sizeof *t.v);
				trimesh_free(&t);
			}
		}
		*shrunk += more;
	}
	for (int c = 0; !left && c < nc; c++)
		clean[idx[c]] = ver[idx[c]];
	free(dirty), free(same), free(tb.co), free(tb.ch), free(tb.box);
	if (left) {
		int s0, s1, a = face_owner(fo, nc, pairs[0], (const int *const *)keep, nk, &s0, &s1);
		int b = face_owner(fo, nc, pairs[1], (const int *const *)keep, nk, &s0, &s1);
		const int *f = m->f + 3 * (size_t)pairs[0];
		*fa = idx[a], *fb = idx[b];
		for (int c = 0; c < 3; c++)
			at[c] = (m->v[3 * f[0] + c] + m->v[3 * f[1] + c] + m->v[3 * f[2] + c]) / 3;
		/* one fibre of each pair still crossing: one that moved off the walls
		 * (its sections know only its lattice neighbours, not the fibres it came
		 * near), else the later */
		for (long k = 0; out && k < left && k < MAXPAIRS; k++) {
			int i = idx[face_owner(fo, nc, pairs[2 * k], (const int *const *)keep, nk, &s0, &s1)];
			int j = idx[face_owner(fo, nc, pairs[2 * k + 1], (const int *const *)keep, nk, &s0, &s1)];
			out[fibre_crossing_loser(fib, i, j)] = 1;
		}
	}
	for (int c = 0; c < nc; c++)
		free(keep[c]), free(mark[c]);
	m->ntubes = nc, m->tube_nk = nk;
	free(keep), free(mark), free(fo), free(vo), free(idx), free(pairs), free(cand);
	return left;
}

/* which cores cross, and how: two, or one with itself (a tube folding on a sharp
 * turn), still after thinning or refused by --no-thin */
static void crossing_cores(char *who, size_t n, int fa, int fb, int thin)
{
	if (fa == fb)
		snprintf(who, n, "the core of fibre %d %s", fa, thin ? "still crosses itself after thinning" : "crosses itself (--no-thin)");
	else
		snprintf(who, n, "the cores of fibres %d and %d %s", fa, fb, thin ? "still cross after thinning" : "cross (--no-thin)");
}

int fibre_cores_thinned(struct fibre *fib, int nf, const int *nb, double tol, double max_seg, double ext, int thin,
                        struct thin_memo *memo, struct trimesh *cores, struct trimesh *pushed, long *shrunk,
                        unsigned char *out, char *err, size_t errlen)
{
	int fa = 0, fb = 0, rounds = thin ? 12 : 0, rc = -1;
	/* refused by --no-thin: nothing is left out for it */
	out = thin ? out : NULL;
	double at[3] = {0, 0, 0};
	char who[128];
	long left;
	/* versions start at 0, and no tube is clean yet in either mesh */
	unsigned *ver = xcalloc((size_t)(nf > 0 ? nf : 1), 3 * sizeof *ver), *clean[2] = {ver + nf, ver + 2 * nf};
	for (int i = 0; i < 2 * nf; i++)
		ver[nf + i] = UINT_MAX;
	for (int pass = 0;; pass++) {
		long before;
		if (ext >= 0) {
			trimesh_free(pushed);
			/* after three passes the sections are left as they are */
			left = untangled(fib, nf, nb, tol, max_seg, ext, 0.8, pass < 3 ? rounds : 0, ver, clean[0],
			                 &memo->kind[0], pushed, shrunk, &fa, &fb, at, out);
			if (left) {
				crossing_cores(who, sizeof who, fa, fb, thin);
				snprintf(err, errlen, "the cladding: %s near (%.2f, %.2f, %.2f), %ld crossing faces: no boolean on them",
				         who, at[0], at[1], at[2], left);
				rc = out ? -2 : -1;
				break;
			}
		}
		before = *shrunk;
		trimesh_free(cores);
		left = untangled(fib, nf, nb, tol, max_seg, 0, 0.8, rounds, ver, clean[1], &memo->kind[1], cores, shrunk, &fa,
		                 &fb, at, out);
		if (left) {
			crossing_cores(who, sizeof who, fa, fb, thin);
			snprintf(err, errlen, "%s near (%.2f, %.2f, %.2f), %ld crossing faces", who, at[0], at[1], at[2], left);
			rc = out ? -2 : -1;
			break;
		}
		/* nothing thinned since the pushed-out copy was built: it is current */
		if (ext < 0 || *shrunk == before) {
			rc = 0;
			break;
		}
		if (pass == 6) {
			snprintf(err, errlen, "the cladding: thinning the cores and their pushed-out copy did not settle");
			break;
		}
	}
	free(ver);
	return rc;
}
