/* png_encode.c: an 8-bit PNG in memory of an image of few colours in long runs
 * (voxel slices), for members of archives where a file per slice would be a
 * temporary to clean up. Rows are filtered "none". The deflate stream (RFC 1951,
 * one block of the fixed Huffman codes) is made from the runs themselves: pixels
 * that repeat their left neighbour, or the row above, are one match back. So the
 * time goes with the runs, not with the bytes as zlib's does (at level 6 it took a
 * quarter of a .gcvf's time), for about zlib's level-1 size, twice level 6's;
 * tests/bench/route.sh times both on the same layers. The bytes depend on the
 * pixels only. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "crc32.h"
#include "image_io.h"
#include "util.h"

enum { ADLER_MOD = 65521, MATCH_MAX = 258, WINDOW = 32768 };

struct bits {
	unsigned char *p;
	size_t n;
	uint64_t acc;
	int nacc;
};

/* n bits of v, least significant first (deflate's order for all but codes) */
static void put(struct bits *b, uint32_t v, int n)
{
	b->acc |= (uint64_t)v << b->nacc;
	b->nacc += n;
	while (b->nacc >= 8)
		b->p[b->n++] = (unsigned char)b->acc, b->acc >>= 8, b->nacc -= 8;
}

/* a Huffman code: most significant bit first */
static void put_code(struct bits *b, uint32_t code, int n)
{
	uint32_t r = 0;
	for (int i = 0; i < n; i++)
		r |= ((code >> i) & 1) << (n - 1 - i);
	put(b, r, n);
}

/* literal/length symbol s in the fixed code (RFC 1951 3.2.6) */
static void put_symbol(struct bits *b, int s)
{
	if (s < 144)
		put_code(b, 0x30 + s, 8);
	else if (s < 256)
		put_code(b, 0x190 + s - 144, 9);
	else if (s < 280)
		put_code(b, s - 256, 7);
	else
		put_code(b, 0xc0 + s - 280, 8);
}

static int log2i(unsigned v)
{
	int l = 0;
	while (v >>= 1)
		l++;
	return l;
}

/* a match of len bytes (3 to 258) from dist bytes back (1 to 32768) */
static void put_match(struct bits *b, int len, int dist)
{
	if (len == MATCH_MAX)
		put_symbol(b, 285);
	else if (len < 11)
		put_symbol(b, 254 + len);
	else {
		int e = log2i((unsigned)len - 3) - 2, m = ((len - 3) >> e) - 4;
		put_symbol(b, 261 + 4 * e + m);
		put(b, (uint32_t)(len - 3 - ((4 + m) << e)), e);
	}
	if (dist <= 4)
		put_code(b, (uint32_t)dist - 1, 5);
	else {
		int e = log2i((unsigned)dist - 1) - 1, m = ((dist - 1) >> e) - 2;
		put_code(b, (uint32_t)(2 * e + 2 + m), 5);
		put(b, (uint32_t)(dist - 1 - ((2 + m) << e)), e);
	}
}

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
static void deflate_row(struct bits *b, int w, int nch, const unsigned char *pal, const unsigned char *row,
                        const unsigned char *above, uint64_t s[2])
{
	static const int dxs[7] = {0, 1, -1, 2, -2, 3, -3};
	int kmax = MATCH_MAX / nch, kmin = (3 + nch - 1) / nch, stride = w * nch + 1, last[256];
	for (int c = 0; c < 256; c++)
		last[c] = -1;
	put_symbol(b, 0);
	s[1] = (s[1] + s[0]) % ADLER_MOD;
	for (int x = 0; x < w;) {
		int k = 0, dist = 0, c = row[x], left = 0;
		if (x > 0)
			k = run_of(row, row - 1, 0, x, w, kmax, 0), dist = nch, left = k > 0;
		for (int q = 0; above && q < 7 && k < kmax; q++)
			if (stride - dxs[q] * nch <= WINDOW) {
				int dx = dxs[q], ku = run_of(row, above, dx, x, w, kmax, k);
				if (ku > k)
					k = ku, dist = stride - dx * nch, left = 0;
			}
		if (k < kmin && last[c] >= 0 && (x - last[c]) * nch <= WINDOW)
			k = run_of(row, row, last[c] - x, x, w, kmax, 0), dist = (x - last[c]) * nch, left = 0;
		if (k >= kmin) {
			put_match(b, k * nch, dist);
		} else {
			k = 1;
			for (int i = 0; i < nch; i++)
				put_symbol(b, pal[c * nch + i]);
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
	/* the zlib stream starts after the signature, IHDR and IDAT's own length and
	 * type; the buffer grows so that a row fits at worst (every byte a 9-bit
	 * literal), and starts small, since the runs take a few percent of that */
	size_t head = 8 + 25 + 8, row = ((size_t)w * nch + 1) * 9 / 8 + 16, cap = head + 16 * row + 64;
	unsigned char *out = xmalloc(cap), ihdr[13];
	struct bits b = {out + head, 0, 0, 0};
	uint64_t s[2] = {1, 0};
	b.p[b.n++] = 0x78, b.p[b.n++] = 0x01;   /* deflate, 32 KiB window, no dictionary */
	put(&b, 1, 1), put(&b, 1, 2);           /* the last block, fixed codes */
	for (int y = 0; y < h; y++) {
		if (head + b.n + row + 64 > cap) {
			cap = 2 * cap + row;
			out = xreallocarray(out, cap, 1), b.p = out + head;
		}
		deflate_row(&b, w, nch, pal, idx + (size_t)y * w, y ? idx + (size_t)(y - 1) * w : NULL, s);
	}
	put_symbol(&b, 256);
	put(&b, 0, 7);
	be32(b.p + b.n, (uint32_t)(s[1] << 16 | s[0])), b.n += 4;
	be32(ihdr, (uint32_t)w), be32(ihdr + 4, (uint32_t)h);
	ihdr[8] = 8, ihdr[9] = colour[nch], ihdr[10] = ihdr[11] = ihdr[12] = 0;
	memcpy(out, sig, 8);
	*len = 8;
	*len += chunk(out + *len, "IHDR", ihdr, 13);
	*len += chunk(out + *len, "IDAT", out + head, b.n);
	*len += chunk(out + *len, "IEND", NULL, 0);
	return xreallocarray(out, *len, 1);
}
