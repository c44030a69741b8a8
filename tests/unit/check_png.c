/* check_png.c: the run-deflated PNG (and lib/common/deflate.c's dynamic codes)
 * against zlib's inflate: the pixels, the chunks' CRCs and the zlib stream's
 * Adler-32 (inflate checks it), over images of runs that shift from row to row,
 * of noise, of a pixel or two, and rows too long for a match from the row above. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "crc32.h"
#include "image_io.h"
#include "unit.h"

static uint32_t be32(const unsigned char *p)
{
	return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* decodes png (filter none, as written) into px (w x h x nch); returns the
 * compressed IDAT's size */
static size_t decode(const unsigned char *png, size_t len, int w, int h, int nch, unsigned char *px)
{
	static const int colour[5] = {0, 0, 4, 2, 6};
	size_t pos = 8, raw = ((size_t)w * nch + 1) * h, zn = 0;
	unsigned char *z = NULL, *f = malloc(raw);
	ck_assert_mem_eq(png, "\211PNG\r\n\032\n", 8);
	while (pos < len) {
		uint32_t n = be32(png + pos);
		ck_assert_uint_eq(be32(png + pos + 8 + n), crc32_update(0, png + pos + 4, n + 4));
		if (!memcmp(png + pos + 4, "IHDR", 4)) {
			ck_assert_uint_eq(be32(png + pos + 8), (uint32_t)w);
			ck_assert_uint_eq(be32(png + pos + 12), (uint32_t)h);
			ck_assert_int_eq(png[pos + 16], 8);
			ck_assert_int_eq(png[pos + 17], colour[nch]);
		} else if (!memcmp(png + pos + 4, "IDAT", 4)) {
			z = realloc(z, zn + n);
			memcpy(z + zn, png + pos + 8, n), zn += n;
		}
		pos += 12 + n;
	}
	ck_assert_uint_eq(pos, len);
	uLongf got = (uLongf)raw;
	ck_assert_int_eq(uncompress(f, &got, z, (uLong)zn), Z_OK);
	ck_assert_uint_eq(got, raw);
	for (int y = 0; y < h; y++) {
		ck_assert_int_eq(f[y * ((size_t)w * nch + 1)], 0);
		memcpy(px + (size_t)y * w * nch, f + y * ((size_t)w * nch + 1) + 1, (size_t)w * nch);
	}
	free(z), free(f);
	return zn;
}

static unsigned rnd(unsigned *s)
{
	*s = *s * 1103515245u + 12345u;
	return *s >> 16;
}

/* the image through the encoder and back; returns the IDAT's size */
static size_t roundtrip(int w, int h, int nch, const unsigned char *pal, const unsigned char *idx)
{
	size_t len, n = (size_t)w * h;
	unsigned char *png = png_encode_indexed(w, h, nch, pal, idx, &len), *px = malloc(n * nch);
	size_t zn = decode(png, len, w, h, nch, px);
	for (size_t i = 0; i < n; i++)
		ck_assert_mem_eq(px + i * nch, pal + idx[i] * nch, (size_t)nch);
	free(png), free(px);
	return zn;
}

static const unsigned char pal[4][4] = {{0, 0, 0, 255}, {128, 128, 128, 255}, {255, 255, 255, 255}, {7, 200, 9, 1}};

/* runs of random length whose edges move by up to 4 pixels from row to row */
START_TEST(runs_that_shift)
{
	static const int ws[] = {1, 2, 3, 5, 64, 65, 200, 1411};
	unsigned s = 7;
	for (int nch = 1; nch <= 4; nch++)
		for (size_t k = 0; k < sizeof ws / sizeof *ws; k++) {
			int w = ws[k], h = 37;
			unsigned char *idx = malloc((size_t)w * h);
			for (int x = 0; x < w; x++)
				idx[x] = (unsigned char)(x / 23 % 4);
			for (int y = 1; y < h; y++)
				for (int x = 0; x < w; x++) {
					int sx = x + (int)(rnd(&s) % 9) - 4;
					idx[y * w + x] = rnd(&s) % 50 == 0 ? (unsigned char)(rnd(&s) % 4)
					                 : idx[(y - 1) * w + (sx < 0 ? 0 : sx >= w ? w - 1 : sx)];
				}
			roundtrip(w, h, nch, pal[0], idx);
			free(idx);
		}
}
END_TEST

START_TEST(noise_and_flat)
{
	int w = 300, h = 50;
	unsigned s = 99;
	unsigned char *idx = malloc((size_t)w * h);
	for (int i = 0; i < w * h; i++)
		idx[i] = (unsigned char)(rnd(&s) % 4);
	roundtrip(w, h, 4, pal[0], idx);
	/* a pixel or two: no match at all, so no distance code is used */
	for (int nch = 1; nch <= 4; nch++)
		roundtrip(1, 1, nch, pal[0], idx), roundtrip(2, 1, nch, pal[0], idx);
	memset(idx, 2, (size_t)w * h);
	/* one colour throughout: 64 pixels a match, 1.1% of the raw bytes */
	ck_assert_uint_lt(roundtrip(w, h, 4, pal[0], idx), (size_t)w * h * 4 / 80);
	free(idx);
}
END_TEST

/* 9000 RGBA pixels a row: the row above lies beyond deflate's 32 KiB window */
START_TEST(rows_past_the_window)
{
	int w = 9000, h = 4;
	unsigned char *idx = malloc((size_t)w * h);
	for (int i = 0; i < w * h; i++)
		idx[i] = (unsigned char)(i / 700 % 3);
	roundtrip(w, h, 4, pal[0], idx);
	free(idx);
}
END_TEST

Suite *suite_png(void)
{
	Suite *s = suite_create("png");
	TCase *tc = tcase_create("png");
	tcase_add_test(tc, runs_that_shift);
	tcase_add_test(tc, noise_and_flat);
	tcase_add_test(tc, rows_past_the_window);
	suite_add_tcase(s, tc);
	return s;
}
