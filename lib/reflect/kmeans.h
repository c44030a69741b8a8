/* kmeans.h: deterministic k-means (k-means++ start, fixed seed) over features that a
 * callback computes on the fly, so a megapixel image never holds them all. */
#ifndef APPFAB_KMEANS_H
#define APPFAB_KMEANS_H
#include <stddef.h>

typedef void (*kmeans_feature_fn)(const void *ctx, size_t i, double *f);

/* Clusters items 0..n-1 with d-dimensional features into k groups. Lloyd runs on an
 * evenly strided sample of at most max_sample items, then all items are assigned, the
 * centres become the means of all their members, and items are assigned again.
 * Results (label, centre k x d) do not depend on the number of threads. */
void kmeans(kmeans_feature_fn fn, const void *ctx, size_t n, int d, int k, unsigned long long seed,
            int iters, size_t max_sample, int *label, double *centre);
/* The nearest centre to f, and the squared distance in *d2. */
int kmeans_nearest(const double *centre, int k, int d, const double *f, double *d2);
/* The nn nearest of k centres (rows stride apart) to f over its first d entries,
 * nearest first: their indices and squared distances. */
void kmeans_nearest_n(const double *centre, int k, int stride, int d, const double *f, int nn, int *best,
                      double *d2);

#endif
