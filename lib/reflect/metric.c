/* metric.c: the metrics, all as weighted L^p distances between per-sample colours. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "angular.h"
#include "color.h"
#include "metric.h"
#include "util.h"
#include "vec4.h"

static const char *names[] = {"thesis", "rgb", "l2", "cosine"};

int metric_kind_parse(const char *s)
{
	int i;
	for (i = 0; i < 4; i++)
		if (!strcmp(s, names[i]))
			return i;
	return -1;
}

const char *metric_kind_name(int kind) { return names[kind]; }

static void curve_axis(struct metric *m, const struct afs_axis *theta_h)
{
	int h;
	double lo, hi;
	m->nh = (int)theta_h->count;
	m->theta_h = xmalloc((size_t)m->nh * sizeof *m->theta_h);
	m->cellw = xmalloc((size_t)m->nh * sizeof *m->cellw);
	for (h = 0; h < m->nh; h++) {
		m->theta_h[h] = afs_axis_coord(theta_h, h);
		theta_cell(theta_h, h, &lo, &hi);
		m->cellw[h] = hi - lo;
	}
}

static void normalise(double *w, int n)
{
	double s = 0;
	int i;
	for (i = 0; i < n; i++)
		s += w[i];
	for (i = 0; i < n; i++)
		w[i] /= s;
}

/* rows per block of the render: three vectors of four doubles, times three channels,
 * is nine accumulators, which with three weights fit AVX2's sixteen registers; with
 * AVX-512, three vectors of eight, so the rows are padded to pairs of blocks */
#define BLOCK 12

static int blocks(const struct metric *m) { return (m->ns + BLOCK - 1) / BLOCK; }
static int row_width(const struct metric *m) { return 2 * BLOCK * ((m->ns + 2 * BLOCK - 1) / (2 * BLOCK)); }

/* RT from the ns x nh matrix A, which the render needs only transposed */
static void transpose(struct metric *m, const double *A)
{
	int w = row_width(m);
	/* on a cache line, so that no vector of eight straddles two */
	m->RT = aligned_alloc(64, (size_t)w * m->nh * sizeof *m->RT);
	if (!m->RT)
		die("out of memory (%zu bytes)", (size_t)w * m->nh * sizeof *m->RT);
	memset(m->RT, 0, (size_t)w * m->nh * sizeof *m->RT);
	m->hend = xcalloc((size_t)w / BLOCK, sizeof *m->hend);
	for (int s = 0; s < m->ns; s++)
		for (int h = 0; h < m->nh; h++) {
			double r = A[(size_t)s * m->nh + h];
			m->RT[(size_t)h * w + s] = r;
			if (r != 0 && h + 1 > m->hend[s / BLOCK])
				m->hend[s / BLOCK] = h + 1;
		}
}

void metric_init_angular(struct metric *m, int kind, double p, const struct afs_axis *theta_o,
                         const struct afs_axis *theta_h, const double *A)
{
	int o;
	double lo, hi;
	memset(m, 0, sizeof *m);
	m->kind = kind;
	m->p = p;
	curve_axis(m, theta_h);
	m->ns = (int)theta_o->count;
	m->w = xmalloc((size_t)m->ns * sizeof *m->w);
	transpose(m, A);
	/* the projected sphere's area element: sin cos dtheta_o (thesis eq. 2.1) */
	for (o = 0; o < m->ns; o++) {
		double t = afs_axis_coord(theta_o, o);
		theta_cell(theta_o, o, &lo, &hi);
		m->w[o] = sin(t) * cos(t) * (hi - lo);
	}
	normalise(m->w, m->ns);
}

void metric_init_matrix(struct metric *m, int kind, double p, int npix,
                        const struct afs_axis *theta_h, double *R)
{
	int s;
	memset(m, 0, sizeof *m);
	m->kind = kind;
	m->p = p;
	curve_axis(m, theta_h);
	m->ns = npix;
	m->coloured = 1;
	m->R = R;
	m->w = xmalloc((size_t)npix * sizeof *m->w);
	for (s = 0; s < npix; s++)
		m->w[s] = 1.0 / npix;
}

void metric_init_curves(struct metric *m, int kind, const struct afs_axis *theta_h)
{
	int h;
	memset(m, 0, sizeof *m);
	m->kind = kind;
	m->p = 2;
	curve_axis(m, theta_h);
	m->ns = m->nh;
	m->w = xmalloc((size_t)m->ns * sizeof *m->w);
	for (h = 0; h < m->nh; h++)
		m->w[h] = kind == METRIC_COSINE ? cos(m->theta_h[h]) * sin(m->theta_h[h]) * m->cellw[h]
						: m->cellw[h];
	normalise(m->w, m->ns);
}

void metric_free(struct metric *m)
{
	free(m->w);
	free(m->R);
	free(m->theta_h);
	free(m->cellw);
	free(m->RT);
	free(m->hend);
	memset(m, 0, sizeof *m);
}

/* The hot loop of every metric and of gamut mapping. Uncoloured: each lane of a
 * vector is one row s, summed over h in order, so every instruction set gives the
 * same sums but for the multiply-add's rounding, and either width the same sums;
 * rows run in blocks, each to its last nonzero column (the 1/f render is zero past
 * theta_h = 45 + theta_o / 2). Past a row's own last nonzero column it adds zeros. */
#define RENDER_BLOCK(V, L, nrow, first, hend) do { \
		V a0 = {0}, a1 = {0}, a2 = {0}, b0 = {0}, b1 = {0}, b2 = {0}, c0 = {0}, c1 = {0}, c2 = {0}; \
		const double *col = m->RT + (first), *x = rho; \
		double out[9 * L]; \
		for (int h = 0; h < (hend); h++, col += w, x += 3) { \
			V w0, w1, w2; \
			memcpy(&w0, col, sizeof w0), memcpy(&w1, col + L, sizeof w1), memcpy(&w2, col + 2 * L, sizeof w2); \
			KEEP(w0, w1, w2); \
			a0 += w0 * x[0], a1 += w1 * x[0], a2 += w2 * x[0]; \
			b0 += w0 * x[1], b1 += w1 * x[1], b2 += w2 * x[1]; \
			c0 += w0 * x[2], c1 += w1 * x[2], c2 += w2 * x[2]; \
		} \
		for (int j = 0; j < L; j++) { \
			out[3 * j] = a0[j], out[3 * j + 1] = b0[j], out[3 * j + 2] = c0[j]; \
			out[3 * L + 3 * j] = a1[j], out[3 * L + 3 * j + 1] = b1[j], out[3 * L + 3 * j + 2] = c1[j]; \
			out[6 * L + 3 * j] = a2[j], out[6 * L + 3 * j + 1] = b2[j], out[6 * L + 3 * j + 2] = c2[j]; \
		} \
		memcpy(I + 3 * (size_t)(first), out, 3 * (size_t)(nrow) * sizeof *out); \
	} while (0)

/* KEEP(weights) holds them in registers where there are enough (AVX-512's 32):
 * left alone, GCC reads each from memory again for every channel, three times the
 * loads, and the render waits on them */
#define KEEP(a, b, c) do { } while (0)
static inline __attribute__((always_inline)) void render_blocks4(const struct metric *m, const double *rho, double *I)
{
	int w = row_width(m);
	for (int b = 0; b < blocks(m); b++) {
		int n = m->ns - BLOCK * b < BLOCK ? m->ns - BLOCK * b : BLOCK;
		RENDER_BLOCK(v4, 4, n, BLOCK * b, m->hend[b]);
	}
}

/* SSE2 holds two doubles a register: nine accumulators of four would spill, so
 * each block of 12 rows runs as two of 6 (the same sums) */
typedef double v2 __attribute__((vector_size(16)));
static void render_blocks_any(const struct metric *m, const double *rho, double *I)
{
	int w = row_width(m);
	for (int b = 0; b < blocks(m); b++)
		for (int half = 0; half < 2; half++) {
			int first = BLOCK * b + 6 * half, n = m->ns - first < 6 ? m->ns - first : 6;
			if (n > 0)
				RENDER_BLOCK(v2, 2, n, first, m->hend[b]);
		}
}
TARGET_FMA static void render_blocks_fma(const struct metric *m, const double *rho, double *I) { render_blocks4(m, rho, I); }

#undef KEEP
#define KEEP(a, b, c) __asm__("" : "+v"(a), "+v"(b), "+v"(c))
TARGET_AVX512 static void render_blocks_avx512(const struct metric *m, const double *rho, double *I)
{
	int w = row_width(m);
	for (int b = 0; b < w / (2 * BLOCK); b++) {
		int n = m->ns - 2 * BLOCK * b < 2 * BLOCK ? m->ns - 2 * BLOCK * b : 2 * BLOCK;
		int hend = m->hend[2 * b] > m->hend[2 * b + 1] ? m->hend[2 * b] : m->hend[2 * b + 1];
		RENDER_BLOCK(v8, 8, n, 2 * BLOCK * b, hend);
	}
}

/* A map's sphere: a row of R per channel against that channel of rho, planar so
 * the dot products run over contiguous memory (omp simd allows the reordered
 * sums; the build is OpenMP anyway). */
__attribute__((target_clones("avx2", "default")))
static void render_coloured(const struct metric *m, const double *rho, double *I)
{
	int s, h, c, nh = m->nh;
	double stackbuf[3 * 256], *planar = nh <= 256 ? stackbuf : xmalloc(3 * (size_t)nh * sizeof *planar);
	const double *p0 = planar, *p1 = planar + nh, *p2 = planar + 2 * nh;
	for (h = 0; h < nh; h++)
		for (c = 0; c < 3; c++)
			planar[c * nh + h] = rho[3 * h + c];
	for (s = 0; s < m->ns; s++) {
		double a0 = 0, a1 = 0, a2 = 0;
		const double *r0 = m->R + (size_t)s * 3 * nh, *r1 = r0 + nh, *r2 = r1 + nh;
		#pragma omp simd reduction(+:a0, a1, a2)
		for (h = 0; h < nh; h++) {
			a0 += r0[h] * p0[h];
			a1 += r1[h] * p1[h];
			a2 += r2[h] * p2[h];
		}
		I[3 * s] = a0, I[3 * s + 1] = a1, I[3 * s + 2] = a2;
	}
	if (planar != stackbuf)
		free(planar);
}

void metric_render(const struct metric *m, const double *rho, double *I)
{
	/* the curve metrics see the curve itself, as a point light at every theta_h
	 * would: pi rho, sample by sample (so gamut mapping takes them as it takes a
	 * rendered image) */
	if (m->kind == METRIC_L2TH || m->kind == METRIC_COSINE) {
		for (int s = 0; s < 3 * m->nh; s++)
			I[s] = M_PI * rho[s];
		return;
	}
	if (m->coloured)
		render_coloured(m, rho, I);
	else
		FMA_PICK(render_blocks)(m, rho, I);
}

void metric_feature(const struct metric *m, const double *rho, double *f)
{
	int s, c;
	if (m->kind == METRIC_THESIS) {
		double stackbuf[3 * 256], *I = m->ns <= 256 ? stackbuf : xmalloc(3 * (size_t)m->ns * sizeof *I);
		metric_render(m, rho, I);
		lab_from_rgb_n(I, f, m->ns);
		if (I != stackbuf)
			free(I);
		return;
	}
	if (m->kind == METRIC_RGB) {
		metric_render(m, rho, f);
		for (s = 0; s < 3 * m->ns; s++)
			f[s] *= 100;
		return;
	}
	for (s = 0; s < m->nh; s++) {
		double v[3] = {M_PI * rho[3 * s], M_PI * rho[3 * s + 1], M_PI * rho[3 * s + 2]};
		if (m->kind == METRIC_L2TH)
			lab_from_rgb(v, f + 3 * s);
		else
			for (c = 0; c < 3; c++)
				f[3 * s + c] = 100 * v[c];
	}
}

/* The L4 sum, four samples to a vector: lane j sums the samples j mod 4 in order. */
static inline __attribute__((always_inline)) double l4_body(const double *w, int ns, const double *f1,
							     const double *f2)
{
	v4 acc = {0};
	double sum;
	int s = 0;
	for (; s + 4 <= ns; s += 4) {
		const double *p = f1 + 3 * s, *q = f2 + 3 * s;
		v4 a = {p[0] - q[0], p[3] - q[3], p[6] - q[6], p[9] - q[9]};
		v4 b = {p[1] - q[1], p[4] - q[4], p[7] - q[7], p[10] - q[10]};
		v4 c = {p[2] - q[2], p[5] - q[5], p[8] - q[8], p[11] - q[11]}, ws, d2;
		memcpy(&ws, w + s, sizeof ws);
		d2 = a * a + b * b + c * c;
		acc += ws * (d2 * d2);
	}
	sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
	for (; s < ns; s++) {
		double a = f1[3 * s] - f2[3 * s], b = f1[3 * s + 1] - f2[3 * s + 1], c = f1[3 * s + 2] - f2[3 * s + 2];
		double d2 = a * a + b * b + c * c;
		sum += w[s] * (d2 * d2);
	}
	return sum;
}

FMA_VARIANTS_RET(double, l4, (const double *w, int ns, const double *f1, const double *f2), (w, ns, f1, f2))

double metric_distance(const struct metric *m, const double *f1, const double *f2)
{
	double acc = 0;
	int s;
	if (m->p == 4)
		return sqrt(sqrt(FMA_PICK(l4)(m->w, m->ns, f1, f2)));
	for (s = 0; s < m->ns; s++) {
		double a = f1[3 * s] - f2[3 * s], b = f1[3 * s + 1] - f2[3 * s + 1], c = f1[3 * s + 2] - f2[3 * s + 2];
		double d2 = a * a + b * b + c * c;
		acc += m->w[s] * (m->p == 2 ? d2 : pow(d2, m->p / 2));
	}
	return m->p == 2 ? sqrt(acc) : pow(acc, 1 / m->p);
}
