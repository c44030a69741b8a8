/* png_encode.c: an 8-bit PNG in memory of an image of few colours in long runs
 * (voxel slices), for members of archives where a file per slice would be a
 * temporary to clean up. Rows are filtered "none". The deflate stream's matches
 * come from the runs themselves: pixels that repeat their left neighbour, or the
 * row above, are one match back; lib/common/deflate.c codes them. So the time
 * goes with the runs, not with the bytes as zlib's does (at level 6 it took a
 * quarter of a .gcvf's time); tests/bench/route.sh times both and compares the
 * sizes on the same layers. The bytes depend on the pixels only. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "crc32.h"
#include "deflate.h"
#include "image_io.h"
#include "util.h"

enum { ADLER_MOD = 65521 };

/* Adler-32 over n copies of one pixel's bytes p, in closed form: each copy adds
 * the pixel's sum S to s1, and nch s1 + T to s2 (T weighs byte i by nch - i) */
static void adler_run(uint64_t s[2], const unsigned char *p, int nch, uint64_t n)
{
	uint64_t S = 0, T = 0, a = n % ADLER_MOD, tri = (n * (n - 1) / 2) % ADLER_MOD;
	for (int i = 0; i < nch; i++)
		S += p[i], T += (uint64_t)(nch - i) * p[i];
	s[1] = (s[1] + (uint64_t)nch * a % ADLER_MOD * s[0] + S * nch % ADLER_MOD * tri + a * T) % ADLER_MOD;
	s[0] = (s[0] + a * S) % ADLER_MOD;
}

/* how many of the first n bytes of a and b are equal, eight at a time */
static int same_bytes(const unsigned char *a, const unsigned char *b, int n)
{
	int i = 0;
	for (; i + 8 <= n; i += 8) {
		uint64_t u, v;
		memcpy(&u, a + i, 8), memcpy(&v, b + i, 8);
		if (u != v)
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
			return i + __builtin_ctzll(u ^ v) / 8;
#else
			return i + __builtin_clzll(u ^ v) / 8;
#endif
	}
	while (i < n && a[i] == b[i])
		i++;
	return i;
}

/* how many pixels from x (at most kmax) equal those of ref shifted by dx, when
 * more than `beat`; 0 otherwise (the pixel just past `beat` tells most misses) */
static int run_of(const unsigned char *row, const unsigned char *ref, int dx, int x, int w, int kmax, int beat)
{
	int end = w - (dx > 0 ? dx : 0), k;
	if (x + dx < 0 || x + beat >= end || row[x + beat] != ref[x + beat + dx])
		return 0;
	k = same_bytes(row + x, ref + x + dx, end - x < kmax ? end - x : kmax);
	return k > beat ? k : 0;
}

/* one row: its filter byte, then each pixel as the longest match to its left
 * neighbour's colour or to the row above (straight up, or up to 3 pixels to
 * either side, since a slice's edges move by a pixel or two a row), or to the
 * colour's last pixel in the row; literals only for a colour's first pixel */
static void deflate_row(struct deflate_tokens *T, int w, int nch, const unsigned char *pal, const unsigned char *row,
                        const unsigned char *above, uint64_t s[2])
{
	static const int dxs[7] = {0, 1, -1, 2, -2, 3, -3};
	int kmax = DEFLATE_MATCH_MAX / nch, kmin = (3 + nch - 1) / nch, stride = w * nch + 1, last[256];
	for (int c = 0; c < 256; c++)
		last[c] = -1;
	deflate_literal(T, 0);
	s[1] = (s[1] + s[0]) % ADLER_MOD;
	for (int x = 0; x < w;) {
		int k = 0, dist = 0, c = row[x], left = 0;
		if (x > 0)
			k = run_of(row, row - 1, 0, x, w, kmax, 0), dist = nch, left = k > 0;
		for (int q = 0; above && q < 7 && k < kmax; q++)
			if (stride - dxs[q] * nch <= DEFLATE_WINDOW) {
				int dx = dxs[q], ku = run_of(row, above, dx, x, w, kmax, k);
				if (ku > k)
					k = ku, dist = stride - dx * nch, left = 0;
			}
		if (k < kmin && last[c] >= 0 && (x - last[c]) * nch <= DEFLATE_WINDOW)
			k = run_of(row, row, last[c] - x, x, w, kmax, 0), dist = (x - last[c]) * nch, left = 0;
		if (k >= kmin) {
			deflate_match(T, k * nch, dist);
		} else {
			k = 1;
			for (int i = 0; i < nch; i++)
				deflate_literal(T, pal[c * nch + i]);
		}
		if (left)
			last[c] = x + k - 1;        /* a run of one colour */
		else
			for (int i = 0; i < k; i++)
				last[row[x + i]] = x + i;
		x += k;
	}
	for (int x = 0, n; x < w; x += n) {
		n = 1 + same_bytes(row + x + 1, row + x, w - x - 1);
		adler_run(s, pal + row[x] * nch, nch, (uint64_t)n);
	}
}

static void be32(unsigned char *p, uint32_t v)
{
	p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16), p[2] = (unsigned char)(v >> 8), p[3] = (unsigned char)v;
}

/* a chunk: length, type, data, CRC of type and data */
static size_t chunk(unsigned char *out, const char *type, const unsigned char *data, size_t n)
{
	be32(out, (uint32_t)n);
	memcpy(out + 4, type, 4);
	if (n)
		memmove(out + 8, data, n);
	be32(out + 8 + n, crc32_update(0, out + 4, n + 4));
	return n + 12;
}

unsigned char *png_encode_indexed(int w, int h, int nch, const unsigned char *pal, const unsigned char *idx,
                                  size_t *len)
{
	static const unsigned char sig[8] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'}, colour[5] = {0, 0, 4, 2, 6};
	struct deflate_tokens T = {0};
	uint64_t s[2] = {1, 0};
	for (int y = 0; y < h; y++)
		deflate_row(&T, w, nch, pal, idx + (size_t)y * w, y ? idx + (size_t)(y - 1) * w : NULL, s);
	/* the zlib stream after the signature, IHDR and IDAT's own length and type */
	size_t head = 8 + 25 + 8, n = 0;
	unsigned char *out = xmalloc(head + 2 + deflate_bound(&T) + 4 + 16), *z = out + head, ihdr[13];
	z[n++] = 0x78, z[n++] = 0x01;           /* deflate, 32 KiB window, no dictionary */
	n += deflate_write(&T, z + n);
	be32(z + n, (uint32_t)(s[1] << 16 | s[0])), n += 4;
	deflate_free(&T);
	be32(ihdr, (uint32_t)w), be32(ihdr + 4, (uint32_t)h);
	ihdr[8] = 8, ihdr[9] = colour[nch], ihdr[10] = ihdr[11] = ihdr[12] = 0;
	memcpy(out, sig, 8);
	*len = 8;
	*len += chunk(out + *len, "IHDR", ihdr, 13);
	*len += chunk(out + *len, "IDAT", z, n);
	*len += chunk(out + *len, "IEND", NULL, 0);
	return xreallocarray(out, *len, 1);
}
