/* kmeans.c: k-means++ and Lloyd. */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "kmeans.h"
#include "vec4.h"
#include "util.h"

#define CHUNK 4096

/* |f - m|^2 in four vector sums, giving up once a block of 32 entries has passed
 * bound: most centres are far, and an exact sum of them is not needed */
static inline double dist2_bounded(const double *f, const double *m, int d, double bound)
{
	v4 s0 = {0}, s1 = {0}, s2 = {0}, s3 = {0}, a, b;
	double acc = 0, t;
	int j = 0, q;
	while (j + 32 <= d) {
		for (q = j + 32; j < q; j += 16) {
			memcpy(&a, f + j, sizeof a), memcpy(&b, m + j, sizeof b), a -= b, s0 += a * a;
			memcpy(&a, f + j + 4, sizeof a), memcpy(&b, m + j + 4, sizeof b), a -= b, s1 += a * a;
			memcpy(&a, f + j + 8, sizeof a), memcpy(&b, m + j + 8, sizeof b), a -= b, s2 += a * a;
			memcpy(&a, f + j + 12, sizeof a), memcpy(&b, m + j + 12, sizeof b), a -= b, s3 += a * a;
		}
		a = s0 + s1 + s2 + s3;
		if (a[0] + a[1] + a[2] + a[3] >= bound)
			return bound;
	}
	a = s0 + s1 + s2 + s3;
	acc = a[0] + a[1] + a[2] + a[3];
	for (; j < d; j++)
		t = f[j] - m[j], acc += t * t;
	return acc;
}

__attribute__((target_clones("avx2", "default")))
void kmeans_nearest_n(const double *centre, int k, int stride, int d, const double *f, int nn, int *best,
                      double *d2)
{
	int c, q;
	for (q = 0; q < nn; q++)
		d2[q] = DBL_MAX, best[q] = 0;
	for (c = 0; c < k; c++) {
		double s = dist2_bounded(f, centre + (size_t)c * stride, d, d2[nn - 1]);
		for (q = nn - 1; q >= 0 && s < d2[q]; q--)
			if (q + 1 < nn)
				d2[q + 1] = d2[q], best[q + 1] = best[q];
		if (q + 1 < nn)
			d2[q + 1] = s, best[q + 1] = c;
	}
}

int kmeans_nearest(const double *centre, int k, int d, const double *f, double *d2)
{
	int best;
	double bd;
	kmeans_nearest_n(centre, k, d, d, f, 1, &best, &bd);
	if (d2)
		*d2 = bd;
	return best;
}

static double rnd(unsigned long long *s)
{
	*s ^= *s << 13, *s ^= *s >> 7, *s ^= *s << 17;
	return (double)(*s >> 11) * 0x1.0p-53;
}

/* The means of the members from per-chunk sums, added in chunk order; an empty
 * cluster keeps its centre. */
static void centres_from_sums(size_t nchunks, int d, int k, const double *sum, const double *cnt, double *centre)
{
	size_t ch;
	int c, j;
	for (c = 0; c < k; c++) {
		double m = 0;
		for (ch = 0; ch < nchunks; ch++)
			m += cnt[ch * k + c];
		if (m == 0)
			continue;
		for (j = 0; j < d; j++) {
			double s = 0;
			for (ch = 0; ch < nchunks; ch++)
				s += sum[(ch * k + c) * d + j];
			centre[(size_t)c * d + j] = s / m;
		}
	}
}

/* f into its cluster's sum in chunk ch */
static void add_member(double *sum, double *cnt, size_t ch, int k, int d, int l, const double *f)
{
	int j;
	cnt[ch * k + l] += 1;
	for (j = 0; j < d; j++)
		sum[(ch * k + l) * d + j] += f[j];
}

/* Means of the sample's members (features cached), summed per fixed chunk. */
static void update(size_t n, const double *cache, int d, int k, const int *label, double *centre)
{
	size_t nchunks = (n + CHUNK - 1) / CHUNK, ch;
	double *sum = xcalloc(nchunks * k * d, sizeof *sum), *cnt = xcalloc(nchunks * k, sizeof *cnt);
	#pragma omp parallel for schedule(dynamic)
	for (ch = 0; ch < nchunks; ch++) {
		size_t i;
		for (i = ch * CHUNK; i < n && i < (ch + 1) * CHUNK; i++)
			add_member(sum, cnt, ch, k, d, label[i], cache + i * d);
	}
	centres_from_sums(nchunks, d, k, sum, cnt, centre);
	free(sum);
	free(cnt);
}

/* Every item to its nearest centre; with recentre, the centres then become the
 * means of their members, summed in the same pass (a feature costs more than its
 * sum). */
static void assign_all(kmeans_feature_fn fn, const void *ctx, size_t n, int d, int k, int recentre,
                       int *label, double *centre)
{
	size_t nchunks = (n + CHUNK - 1) / CHUNK, ch;
	double *sum = recentre ? xcalloc(nchunks * k * d, sizeof *sum) : NULL;
	double *cnt = recentre ? xcalloc(nchunks * k, sizeof *cnt) : NULL;
	#pragma omp parallel for schedule(dynamic)
	for (ch = 0; ch < nchunks; ch++) {
		double *f = xmalloc((size_t)d * sizeof *f);
		size_t i;
		for (i = ch * CHUNK; i < n && i < (ch + 1) * CHUNK; i++) {
			fn(ctx, i, f);
			label[i] = kmeans_nearest(centre, k, d, f, NULL);
			if (recentre)
				add_member(sum, cnt, ch, k, d, label[i], f);
		}
		free(f);
	}
	if (recentre)
		centres_from_sums(nchunks, d, k, sum, cnt, centre);
	free(sum);
	free(cnt);
}

void kmeans(kmeans_feature_fn fn, const void *ctx, size_t n, int d, int k, unsigned long long seed,
            int iters, size_t max_sample, int *label, double *centre)
{
	size_t ns = n < max_sample ? n : max_sample, i, stride;
	size_t *idx = xmalloc(ns * sizeof *idx);
	double *cache = xmalloc(ns * d * sizeof *cache), *dist = xmalloc(ns * sizeof *dist);
	int *sl = xmalloc(ns * sizeof *sl), c, it;
	unsigned long long s = seed * 0x9E3779B97F4A7C15ull + 1;
	stride = n / ns;
	for (i = 0; i < ns; i++)
		idx[i] = i * stride;
	#pragma omp parallel for schedule(static)
	for (i = 0; i < ns; i++)
		fn(ctx, idx[i], cache + i * d);
	/* k-means++: each new centre drawn with probability proportional to d^2 */
	memcpy(centre, cache + (size_t)(rnd(&s) * ns) * d, (size_t)d * sizeof *centre);
	for (i = 0; i < ns; i++)
		kmeans_nearest(centre, 1, d, cache + i * d, &dist[i]);
	for (c = 1; c < k; c++) {
		double tot = 0, r;
		for (i = 0; i < ns; i++)
			tot += dist[i];
		r = rnd(&s) * tot;
		for (i = 0; i + 1 < ns && (r -= dist[i]) > 0; i++)
			;
		memcpy(centre + (size_t)c * d, cache + i * d, (size_t)d * sizeof *centre);
		#pragma omp parallel for schedule(static)
		for (i = 0; i < ns; i++) {
			double d2;
			kmeans_nearest(centre + (size_t)c * d, 1, d, cache + i * d, &d2);
			if (d2 < dist[i])
				dist[i] = d2;
		}
	}
	for (it = 0; it < iters; it++) {
		size_t changed = 0;
		#pragma omp parallel for schedule(static) reduction(+:changed)
		for (i = 0; i < ns; i++) {
			int l = kmeans_nearest(centre, k, d, cache + i * d, NULL);
			changed += l != sl[i] || it == 0;
			sl[i] = l;
		}
		if (!changed)
			break;
		update(ns, cache, d, k, sl, centre);
	}
	free(cache);
	free(dist);
	free(sl);
	free(idx);
	/* all items: assign, recentre on every member, assign again */
	assign_all(fn, ctx, n, d, k, 1, label, centre);
	assign_all(fn, ctx, n, d, k, 0, label, centre);
}
