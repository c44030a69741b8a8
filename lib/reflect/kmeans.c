/* kmeans.c: k-means++ and Lloyd. */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "kmeans.h"
#include "util.h"

#define CHUNK 4096

int kmeans_nearest(const double *centre, int k, int d, const double *f, double *d2)
{
	int c, j, best = 0;
	double bd = DBL_MAX;
	for (c = 0; c < k; c++) {
		const double *m = centre + (size_t)c * d;
		double s = 0;
		for (j = 0; j < d && s < bd; j++)
			s += (f[j] - m[j]) * (f[j] - m[j]);
		if (s < bd)
			bd = s, best = c;
	}
	if (d2)
		*d2 = bd;
	return best;
}

static double rnd(unsigned long long *s)
{
	*s ^= *s << 13, *s ^= *s >> 7, *s ^= *s << 17;
	return (double)(*s >> 11) * 0x1.0p-53;
}

/* Means of members, summed per fixed chunk and then in chunk order. */
static void update(kmeans_feature_fn fn, const void *ctx, size_t n, const size_t *idx, const double *cache,
                   int d, int k, const int *label, double *centre)
{
	size_t nchunks = (n + CHUNK - 1) / CHUNK, ch;
	double *sum = xcalloc(nchunks * k * d, sizeof *sum), *cnt = xcalloc(nchunks * k, sizeof *cnt);
	int c, j;
	#pragma omp parallel for schedule(dynamic)
	for (ch = 0; ch < nchunks; ch++) {
		double *f = xmalloc((size_t)d * sizeof *f);
		size_t i;
		for (i = ch * CHUNK; i < n && i < (ch + 1) * CHUNK; i++) {
			const double *fi = f;
			if (cache)
				fi = cache + i * d;
			else
				fn(ctx, idx ? idx[i] : i, f);
			cnt[ch * k + label[i]] += 1;
			for (j = 0; j < d; j++)
				sum[(ch * k + label[i]) * d + j] += fi[j];
		}
		free(f);
	}
	for (c = 0; c < k; c++) {
		double m = 0;
		for (ch = 0; ch < nchunks; ch++)
			m += cnt[ch * k + c];
		if (m == 0)
			continue;   /* an empty cluster keeps its centre */
		for (j = 0; j < d; j++) {
			double s = 0;
			for (ch = 0; ch < nchunks; ch++)
				s += sum[(ch * k + c) * d + j];
			centre[(size_t)c * d + j] = s / m;
		}
	}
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
		update(fn, ctx, ns, idx, cache, d, k, sl, centre);
	}
	free(cache);
	free(dist);
	free(sl);
	free(idx);
	/* all items: assign, recentre on every member, assign again */
	for (it = 0; it < 2; it++) {
		#pragma omp parallel
		{
			double *f = xmalloc((size_t)d * sizeof *f);
			size_t j;
			#pragma omp for schedule(static)
			for (j = 0; j < n; j++) {
				fn(ctx, j, f);
				label[j] = kmeans_nearest(centre, k, d, f, NULL);
			}
			free(f);
		}
		if (it == 0)
			update(fn, ctx, n, NULL, NULL, d, k, label, centre);
	}
}
