/* merl.c: reading and writing MERL BRDF files. */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "merl.h"
#include "rusinkiewicz.h"
#include "util.h"

const double merl_scale[3] = {1.0 / 1500, 1.15 / 1500, 1.66 / 1500};

static size_t at(int i, int j, int k) { return (size_t)k + MERL_NPD * ((size_t)j + MERL_NTD * (size_t)i); }

double merl_at(const struct merl *m, int c, int i, int j, int k)
{
	return m->v[(size_t)c * MERL_N + at(i, j, k)];
}

static int32_t get_i32(const unsigned char *p)
{
	return (int32_t)((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
}

#define MERR(...) do { snprintf(err, errlen, __VA_ARGS__); free(m->v); m->v = NULL; return -1; } while (0)

int merl_read(FILE *fp, struct merl *m, char *err, unsigned long errlen)
{
	unsigned char dims[12], b[8];
	size_t n, c;
	int extra;
	m->v = NULL;
	/* a regular file can be measured before anything is allocated */
	if (fseek(fp, 0, SEEK_END) == 0) {
		long size = ftell(fp);
		if (size != MERL_FILE_SIZE && size >= 12)
			MERR("MERL file has %ld bytes, expected %ld", size, MERL_FILE_SIZE);
		rewind(fp);
	}
	if (fread(dims, 1, 12, fp) != 12)
		MERR("not a MERL file: shorter than its 12-byte dimension header");
	if (get_i32(dims) != MERL_NTH || get_i32(dims + 4) != MERL_NTD || get_i32(dims + 8) != MERL_NPD)
		MERR("MERL dimensions are %d x %d x %d, expected 90 x 90 x 180", get_i32(dims),
		     get_i32(dims + 4), get_i32(dims + 8));
	m->v = xmalloc(3 * (size_t)MERL_N * sizeof *m->v);
	for (n = 0; n < 3 * (size_t)MERL_N; n++) {
		uint64_t u = 0;
		double d;
		int k;
		if (fread(b, 1, 8, fp) != 8)
			MERR("MERL file truncated: %zu of %ld bytes", 12 + n * 8, MERL_FILE_SIZE);
		for (k = 7; k >= 0; k--)
			u = u << 8 | b[k];
		memcpy(&d, &u, 8);
		if (!(d == d))
			MERR("MERL file holds NaN at sample %zu", n);
		c = n / MERL_N;
		m->v[n] = d < 0 ? -1 : d * merl_scale[c];
	}
	extra = fgetc(fp);
	if (extra != EOF)
		MERR("MERL file longer than %ld bytes", MERL_FILE_SIZE);
	return 0;
}

int merl_write(FILE *fp, const struct merl *m)
{
	unsigned char dims[12], b[8];
	const int32_t d[3] = {MERL_NTH, MERL_NTD, MERL_NPD};
	size_t n;
	int i, k;
	for (i = 0; i < 3; i++)
		for (k = 0; k < 4; k++)
			dims[4 * i + k] = (unsigned char)((uint32_t)d[i] >> (8 * k));
	if (fwrite(dims, 1, 12, fp) != 12)
		return -1;
	for (n = 0; n < 3 * (size_t)MERL_N; n++) {
		double v = m->v[n] < 0 ? -1 : m->v[n] / merl_scale[n / MERL_N];
		uint64_t u;
		memcpy(&u, &v, 8);
		for (k = 0; k < 8; k++)
			b[k] = (unsigned char)(u >> (8 * k));
		if (fwrite(b, 1, 8, fp) != 8)
			return -1;
	}
	return 0;
}

void merl_from_brdf(struct merl *m, const struct brdf *b)
{
	int i, j, k, c;
	m->v = xmalloc(3 * (size_t)MERL_N * sizeof *m->v);
	#pragma omp parallel for private(j, k, c)
	for (i = 0; i < MERL_NTH; i++)
		for (j = 0; j < MERL_NTD; j++)
			for (k = 0; k < MERL_NPD; k++) {
				double wi[3], wo[3], f[3];
				int ok = rusink_dirs(merl_theta_h(i), merl_theta_d(j), merl_phi_d(k), wi, wo);
				if (ok)
					brdf_eval(b, wi, wo, f);
				for (c = 0; c < 3; c++)
					m->v[(size_t)c * MERL_N + at(i, j, k)] = ok ? f[c] : -1;
			}
}

void merl_free(struct merl *m)
{
	free(m->v);
	m->v = NULL;
}
