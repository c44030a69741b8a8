/* correlation.h: correlation between two lists of numbers. */
#ifndef APPFAB_STATS_H
#define APPFAB_STATS_H
#include <stddef.h>

double pearson(const double *x, const double *y, size_t n);
/* Pearson on ranks, ties given their average rank. */
double spearman(const double *x, const double *y, size_t n);
/* ranks (1-based, ties averaged) of x into r. */
void ranks(const double *x, size_t n, double *r);
/* The median of x (sorted in place; the mean of the middle two for even n). */
double stats_median(double *x, size_t n);
/* The q-quantile of x (nearest rank; sorted in place). */
double stats_quantile(double *x, size_t n, double q);

#endif
