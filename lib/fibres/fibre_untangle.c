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
/* thinning: each round shrinks the crossing sections to this fraction, for at most
 * THIN_ROUNDS rounds a mesh */
#define SHRINK_A_ROUND 0.8
#define THIN_ROUNDS 12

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

/* What untangled works on: the fibres and their lattice neighbours, the tolerance
 * and longest segment fibre_core_sections keeps sections by, each fibre's version
 * (ver[i] counts the times its sections changed) and, when not NULL, out, which
 * flags one fibre of every pair still crossing. */
struct untangle_job {
	struct fibre *fib;
	int nf;
	const int *nb;
	double tol, max_seg;
	unsigned *ver;
	unsigned char *out;
};
/* One mesh of the cores: ends pushed ext mm out, sections shrunk by shrink a round
 * for at most rounds; clean[i] is the version at which fibre i's tube in this mesh
 * last had no crossing with any of its candidates (pairs of two such tubes are not
 * tested again). */
struct untangle_mesh {
	double ext, shrink;
	int rounds;
	unsigned *clean;
	struct tube_memo *memo;
	struct trimesh *m;
};
/* A crossing left: two fibres and a point on it; shrunk adds the sections shrunk. */
struct crossing_left {
	long *shrunk;
	int fa, fb;
	double at[3];
};

/* The tubes of the printed fibres (nc of them, idx[c] the fibre of tube c), with
 * the sections each keeps, their marks, and each tube's first face and vertex. */
struct tubes {
	int nc, *idx, *nk, **keep;
	unsigned char **mark;
	long *fo, *vo;
};

static void tubes_build(const struct untangle_job *j, const struct untangle_mesh *u, struct tubes *t)
{
	struct trimesh *m = u->m;
	int n1 = j->nf > 0 ? j->nf : 1, nc = 0;
	t->idx = xmalloc((size_t)n1 * sizeof *t->idx);
	for (int i = 0; i < j->nf; i++)
		if (fibre_printed(&j->fib[i]) && j->fib[i].n >= 2)
			t->idx[nc++] = i;
	t->nc = nc;
	t->nk = xmalloc((size_t)(nc > 0 ? nc : 1) * sizeof *t->nk);
	t->keep = xmalloc((size_t)(nc > 0 ? nc : 1) * sizeof *t->keep);
	t->mark = xmalloc((size_t)(nc > 0 ? nc : 1) * sizeof *t->mark);
	t->fo = xmalloc((size_t)(nc + 1) * sizeof *t->fo);
	t->vo = xmalloc((size_t)(nc + 1) * sizeof *t->vo);
	for (int c = 0; c < nc; c++) {
		const struct fibre *q = &j->fib[t->idx[c]];
		t->keep[c] = xmalloc((size_t)q->n * sizeof **t->keep);
		t->nk[c] = fibre_core_sections(q, j->tol, j->max_seg, t->keep[c]);
		t->mark[c] = xcalloc((size_t)q->n, 1);
	}
	memset(m, 0, sizeof *m);
	for (int c = 0; c < nc; c++) {
		t->fo[c] = m->nf, t->vo[c] = m->nv;
		fibre_core_mesh(&j->fib[t->idx[c]], t->keep[c], t->nk[c], u->ext, m);
	}
	t->fo[nc] = m->nf, t->vo[nc] = m->nv;
}

/* The tube that owns face f, and two sections about it. */
static int tubes_owner(const struct tubes *t, int f, int *s0, int *s1)
{
	return face_owner(t->fo, t->nc, f, (const int *const *)t->keep, t->nk, s0, s1);
}

/* One round of thinning: the sections at every crossing pair shrunk and their
 * tubes meshed again in place. Returns the sections shrunk for the first time. */
static long thin_round(const struct untangle_job *j, const struct untangle_mesh *u, const struct tubes *t,
                       const int *pairs, long left, unsigned char *dirty, int every)
{
	long more = 0;
	for (long k = 0; k < left && k < MAXPAIRS; k++)
		for (int e = 0; e < 2; e++) {
			int s0, s1, c = tubes_owner(t, pairs[2 * k + e], &s0, &s1);
			t->mark[c][s0] |= 1, t->mark[c][s1] |= 1;
		}
	#pragma omp parallel for schedule(dynamic, 32) reduction(+ : more)
	for (int c = 0; c < t->nc; c++) {
		struct fibre *q = &j->fib[t->idx[c]];
		dirty[c] = 0;
		for (int i = 0; i < q->n; i++)
			if (t->mark[c][i] & 1) {
				/* bit 1: shrunk before, counted once */
				shrink_section(q, i, u->shrink);
				more += !(t->mark[c][i] & 2);
				t->mark[c][i] = 2;
				dirty[c] = 1;
			}
		j->ver[t->idx[c]] += dirty[c];
		dirty[c] |= every;
		if (dirty[c]) {
			/* the same faces: only the tube's vertices move */
			struct trimesh tm = {0};
			fibre_core_mesh(q, t->keep[c], t->nk[c], u->ext, &tm);
			memcpy(u->m->v + 3 * t->vo[c], tm.v, 3 * (size_t)tm.nv * sizeof *tm.v);
			trimesh_free(&tm);
		}
	}
	return more;
}

/* Where a crossing is left: two fibres and a face's centre; and one fibre of each
 * pair still crossing flagged in out: one that moved off the walls (its sections
 * know only its lattice neighbours, not the fibres it came near), else the later. */
static void name_crossing(const struct untangle_job *j, const struct trimesh *m, const struct tubes *t,
                          const int *pairs, long left, struct crossing_left *cl)
{
	int s0, s1, a = tubes_owner(t, pairs[0], &s0, &s1), b = tubes_owner(t, pairs[1], &s0, &s1);
	const int *f = m->f + 3 * (size_t)pairs[0];
	cl->fa = t->idx[a], cl->fb = t->idx[b];
	for (int c = 0; c < 3; c++)
		cl->at[c] = (m->v[3 * f[0] + c] + m->v[3 * f[1] + c] + m->v[3 * f[2] + c]) / 3;
	for (long k = 0; j->out && k < left && k < MAXPAIRS; k++) {
		int p = t->idx[tubes_owner(t, pairs[2 * k], &s0, &s1)];
		int q = t->idx[tubes_owner(t, pairs[2 * k + 1], &s0, &s1)];
		j->out[fibre_crossing_loser(j->fib, p, q)] = 1;
	}
}

/* The printed fibres' cores as one mesh, their sections shrunk where tubes cross
 * until none do or the rounds pass. Sections to keep come from fibre_core_sections
 * once. Returns the crossings left, named in cl. */
static long untangled(const struct untangle_job *j, const struct untangle_mesh *u, struct crossing_left *cl)
{
	struct trimesh *m = u->m;
	struct tubes t;
	struct tube_boxes tb;
	long left = 0;
	int *pairs = xmalloc(2 * (size_t)MAXPAIRS * sizeof *pairs), *cand, nc;
	unsigned char *same = NULL, *dirty;
	/* the tests' check on what is not tested again: with this set, everything is */
	int every = getenv("APPFAB_THIN_EVERY_PAIR") != NULL;
	tubes_build(j, u, &t);
	nc = t.nc;
	long ncand = candidates(j->nb, t.idx, nc, j->nf, &cand);
	dirty = xmalloc((size_t)(nc > 0 ? nc : 1));
	for (int c = 0; c < nc; c++)
		dirty[c] = every || u->clean[t.idx[c]] != j->ver[t.idx[c]];
	tb.co = xmalloc((size_t)(nc + 1) * sizeof *tb.co);
	tb.co[0] = 0;
	for (int c = 0; c < nc; c++)
		tb.co[c + 1] = tb.co[c] + t.nk[c] + 1;
	tb.ch = xmalloc((size_t)(tb.co[nc] > 0 ? tb.co[nc] : 1) * sizeof *tb.ch);
	tb.box = xmalloc((size_t)(m->nf > 0 ? m->nf : 1) * 6 * sizeof *tb.box);
	if (u->memo->on && !every) {
		same = xmalloc((size_t)(nc > 0 ? nc : 1));
		#pragma omp parallel for schedule(dynamic, 64)
		for (int c = 0; c < nc; c++)
			same[c] = memo_same(u->memo, m, t.vo[c], t.nk[c], t.idx[c]);
	}
	for (int round = 0;; round++) {
		/* the memo is of a round 0, before any thinning of this call */
		left = crossings(m, t.fo, t.vo, t.nk, nc, cand, ncand, t.idx, dirty, round ? NULL : same,
		                 round ? NULL : u->memo, &tb, pairs, MAXPAIRS);
		if (!left || round == u->rounds)
			break;
		*cl->shrunk += thin_round(j, u, &t, pairs, left, dirty, every);
	}
	for (int c = 0; !left && c < nc; c++)
		u->clean[t.idx[c]] = j->ver[t.idx[c]];
	free(dirty), free(same), free(tb.co), free(tb.ch), free(tb.box);
	if (left)
		name_crossing(j, m, &t, pairs, left, cl);
	for (int c = 0; c < nc; c++)
		free(t.keep[c]), free(t.mark[c]);
	m->ntubes = nc, m->tube_nk = t.nk;
	free(t.keep), free(t.mark), free(t.fo), free(t.vo), free(t.idx), free(pairs), free(cand);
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
	int rounds = thin ? THIN_ROUNDS : 0, rc = -1;
	char who[128];
	long left;
	/* versions start at 0, and no tube is clean yet in either mesh */
	unsigned *ver = xcalloc((size_t)(nf > 0 ? nf : 1), 3 * sizeof *ver), *clean[2] = {ver + nf, ver + 2 * nf};
	/* refused by --no-thin: nothing is left out for it */
	struct untangle_job job = {fib, nf, nb, tol, max_seg, ver, thin ? out : NULL};
	struct crossing_left cl = {shrunk, 0, 0, {0, 0, 0}};
	for (int i = 0; i < 2 * nf; i++)
		ver[nf + i] = UINT_MAX;
	for (int pass = 0;; pass++) {
		long before;
		if (ext >= 0) {
			trimesh_free(pushed);
			/* after three passes the sections are left as they are */
			struct untangle_mesh um = {ext, SHRINK_A_ROUND, pass < 3 ? rounds : 0, clean[0], &memo->kind[0], pushed};
			left = untangled(&job, &um, &cl);
			if (left) {
				crossing_cores(who, sizeof who, cl.fa, cl.fb, thin);
				snprintf(err, errlen, "the cladding: %s near (%.2f, %.2f, %.2f), %ld crossing faces: no boolean on them",
				         who, cl.at[0], cl.at[1], cl.at[2], left);
				rc = job.out ? -2 : -1;
				break;
			}
		}
		before = *shrunk;
		trimesh_free(cores);
		struct untangle_mesh uc = {0, SHRINK_A_ROUND, rounds, clean[1], &memo->kind[1], cores};
		left = untangled(&job, &uc, &cl);
		if (left) {
			crossing_cores(who, sizeof who, cl.fa, cl.fb, thin);
			snprintf(err, errlen, "%s near (%.2f, %.2f, %.2f), %ld crossing faces", who, cl.at[0], cl.at[1], cl.at[2],
			         left);
			rc = job.out ? -2 : -1;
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
