/* correlation.c: Pearson and Spearman correlation. */
#include <math.h>
#include <stdlib.h>

#include "correlation.h"
#include "util.h"

double pearson(const double *x, const double *y, size_t n)
{
	double mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
	size_t i;
	for (i = 0; i < n; i++)
		mx += x[i], my += y[i];
	mx /= (double)n, my /= (double)n;
	for (i = 0; i < n; i++) {
		sxx += (x[i] - mx) * (x[i] - mx);
		syy += (y[i] - my) * (y[i] - my);
		sxy += (x[i] - mx) * (y[i] - my);
	}
	return sxy / sqrt(sxx * syy);
}

static const double *sort_key;

static int by_key(const void *a, const void *b)
{
	double x = sort_key[*(const size_t *)a], y = sort_key[*(const size_t *)b];
	if (x != y)
		return x < y ? -1 : 1;
	return *(const size_t *)a < *(const size_t *)b ? -1 : 1;
}

void ranks(const double *x, size_t n, double *r)
{
	size_t *idx = xmalloc(n * sizeof *idx), i, j, k;
	for (i = 0; i < n; i++)
		idx[i] = i;
	sort_key = x;
	qsort(idx, n, sizeof *idx, by_key);
	for (i = 0; i < n; i = j) {
		for (j = i + 1; j < n && x[idx[j]] == x[idx[i]]; j++)
			;
		for (k = i; k < j; k++)
			r[idx[k]] = 0.5 * ((double)i + (double)j - 1) + 1;
	}
	free(idx);
}

double spearman(const double *x, const double *y, size_t n)
{
	double *rx = xmalloc(n * sizeof *rx), *ry = xmalloc(n * sizeof *ry), c;
	ranks(x, n, rx);
	ranks(y, n, ry);
	c = pearson(rx, ry, n);
	free(rx);
	free(ry);
	return c;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

double stats_median(double *x, size_t n)
{
	qsort(x, n, sizeof *x, cmp_double);
	return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

double stats_quantile(double *x, size_t n, double q)
{
	qsort(x, n, sizeof *x, cmp_double);
	return x[(size_t)(q * (n - 1) + 0.5)];
}
