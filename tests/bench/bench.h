/* bench.h: timing for make bench; every figure is the median of several runs. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double bench_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int bench_cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

static double bench_median(double *t, int n)
{
	qsort(t, (size_t)n, sizeof *t, bench_cmp);
	return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

/* Runs body RUNS times and leaves the median seconds in RESULT. */
#define BENCH(RUNS, RESULT, ...) do { \
	double t_[RUNS]; \
	for (int r_ = 0; r_ < (RUNS); r_++) { \
		double t0_ = bench_now(); \
		__VA_ARGS__; \
		t_[r_] = bench_now() - t0_; \
	} \
	RESULT = bench_median(t_, RUNS); \
} while (0)
