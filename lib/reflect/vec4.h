/* vec4.h: four doubles as one vector (GCC's vector extension: SSE2 pairs by default,
 * one AVX2 register in an AVX2 variant), eight as one AVX-512 register, for the
 * render's and the gamut projection's inner products, and the variants that give
 * each machine its width. */
#ifndef APPFAB_VEC4_H
#define APPFAB_VEC4_H

#include <string.h>

typedef double v4 __attribute__((vector_size(32)));
typedef double v8 __attribute__((vector_size(64)));

/* acc += the four doubles at p (any alignment) times zq */
#define V4_MULADD(acc, p, zq) do { v4 r_; memcpy(&r_, (p), sizeof r_); acc += r_ * zq; } while (0)

/* y += a x over m entries, elementwise (so in any variant the same sums) */
static inline void axpy_v4(double *y, double a, const double *x, int m)
{
	v4 av = {a, a, a, a}, s;
	int q = 0;
	for (; q + 4 <= m; q += 4) {
		memcpy(&s, y + q, sizeof s);
		V4_MULADD(s, x + q, av);
		memcpy(y + q, &s, sizeof s);
	}
	for (; q < m; q++)
		y[q] += a * x[q];
}

/* a . b over m entries, in four vector sums: one would wait on its own latency */
static inline double dot_v4(const double *a, const double *b, int m)
{
	v4 s0 = {0}, s1 = {0}, s2 = {0}, s3 = {0}, u;
	double acc;
	int q = 0;
	for (; q + 16 <= m; q += 16) {
		memcpy(&u, b + q, sizeof u);
		V4_MULADD(s0, a + q, u);
		memcpy(&u, b + q + 4, sizeof u);
		V4_MULADD(s1, a + q + 4, u);
		memcpy(&u, b + q + 8, sizeof u);
		V4_MULADD(s2, a + q + 8, u);
		memcpy(&u, b + q + 12, sizeof u);
		V4_MULADD(s3, a + q + 12, u);
	}
	/* the short products of the QP's factor would otherwise run mostly in the tail */
	for (; q + 4 <= m; q += 4) {
		memcpy(&u, b + q, sizeof u);
		V4_MULADD(s0, a + q, u);
	}
	s0 += s1 + s2 + s3;
	acc = s0[0] + s0[1] + s0[2] + s0[3];
	for (; q < m; q++)
		acc += a[q] * b[q];
	return acc;
}

/* The widest variant FMA_PICK may take: SIMD_AVX512 unless APPFAB_SIMD (any, fma or
 * avx512) names a narrower one, so that the variants can be compared on one machine
 * (vec4.c). */
enum { SIMD_ANY, SIMD_FMA, SIMD_AVX512 };
extern int simd_cap;

/* AVX2 with fused multiply-add, which GCC's avx2 clones do not assume */
static inline int cpu_has_fma(void)
{
	return simd_cap >= SIMD_FMA && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

static inline int cpu_has_avx512(void)
{
	return simd_cap >= SIMD_AVX512 && cpu_has_fma() && __builtin_cpu_supports("avx512f") &&
	       __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq");
}

/* Fused multiply-adds are contracted here only, since the build's C11 mode
 * contracts none; the AVX-512 target lets the vectoriser use its full width. */
#define TARGET_FMA __attribute__((target("avx2,fma"), optimize("fp-contract=fast")))
#define TARGET_AVX512 __attribute__((target("avx512f,avx512vl,avx512dq,avx2,fma,prefer-vector-width=512"), \
					optimize("fp-contract=fast")))

/* name##_avx512, name##_fma and name##_any from the always-inline name##_body (void;
 * FMA_VARIANTS_RET for a body that returns type):
 * for AVX-512, for AVX2 with fused multiply-adds, and for any x86-64; FMA_PICK(name)
 * chooses at run time. Bodies keep the order of their sums (elementwise loops, or
 * sums written out in v4 lanes), so a wider vector changes no result: the variants
 * differ by the multiply-adds' rounding alone, and the first two not at all. */
#define FMA_VARIANTS_RET(type, name, params, args) \
	TARGET_AVX512 static type name##_avx512 params { return name##_body args; } \
	TARGET_FMA static type name##_fma params { return name##_body args; } \
	static type name##_any params { return name##_body args; }
#define FMA_VARIANTS(name, params, args) \
	TARGET_AVX512 static void name##_avx512 params { name##_body args; } \
	TARGET_FMA static void name##_fma params { name##_body args; } \
	static void name##_any params { name##_body args; }
#define FMA_PICK(name) (cpu_has_avx512() ? name##_avx512 : cpu_has_fma() ? name##_fma : name##_any)

#endif
