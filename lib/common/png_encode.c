/* png_encode.c: 8-bit PNG in memory (grey, grey-alpha, RGB or RGBA), for members
 * of archives where a file per slice would be a temporary to clean up. Rows are
 * filtered "none" and deflated by zlib at level 6: the bytes depend on the pixels
 * only. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "crc32.h"
#include "image_io.h"
#include "util.h"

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
		memcpy(out + 8, data, n);
	be32(out + 8 + n, crc32_update(0, out + 4, n + 4));
	return n + 12;
}

unsigned char *png_encode(int w, int h, int nch, const unsigned char *px, size_t *len, char *err, size_t errlen)
{
	static const unsigned char sig[8] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
	static const unsigned char colour[5] = {0, 0, 4, 2, 6};
	size_t row = (size_t)w * nch, raw = (row + 1) * h;
	unsigned char *f = xmalloc(raw), ihdr[13];
	uLongf zn = compressBound((uLong)raw);
	unsigned char *z = xmalloc(zn), *out;
	for (int y = 0; y < h; y++) {
		f[(row + 1) * y] = 0;
		memcpy(f + (row + 1) * y + 1, px + row * y, row);
	}
	int zr = compress2(z, &zn, f, (uLong)raw, 6);
	free(f);
	if (zr != Z_OK)
		return free(z), snprintf(err, errlen, "png_encode: zlib failed on a %d x %d image", w, h), NULL;
	be32(ihdr, (uint32_t)w), be32(ihdr + 4, (uint32_t)h);
	ihdr[8] = 8, ihdr[9] = colour[nch], ihdr[10] = ihdr[11] = ihdr[12] = 0;
	out = xmalloc(8 + 25 + zn + 12 + 12);
	memcpy(out, sig, 8);
	*len = 8;
	*len += chunk(out + *len, "IHDR", ihdr, 13);
	*len += chunk(out + *len, "IDAT", z, zn);
	*len += chunk(out + *len, "IEND", NULL, 0);
	free(z);
	return out;
}
