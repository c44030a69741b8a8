/* image_native.c: the plainest PNG, PNM and PFM files read without OpenImageIO.
 * Loading OpenImageIO costs 0.32 s at every program start (some 260 libraries),
 * more than reading a texture tile takes; a tiled job starts a reader per tile.
 * Only files whose every byte this reader understands are taken: a PNG of 8 or 16
 * bits, grey, grey-alpha, RGB or RGBA, not interlaced, with no chunk that could
 * change its pixels or carry a profile (gAMA, cHRM, sRGB, iCCP, sBIT, tRNS...)
 * before its first IDAT, where the format puts them; a
 * binary PGM or PPM of maxval 255; a PFM of scale 1 or -1. Anything else goes to
 * OpenImageIO as before; so does a file that fails a check (a CRC, its length, its
 * compressed rows) at open or later, when its rows are read (image_oiio_load.c
 * reads them again through OpenImageIO), so the messages for bad files stay
 * OpenImageIO's. A file is read once, as far as its rows are asked for: a tile
 * of a large texture does not inflate the rows below it. The pixels are
 * OpenImageIO's to the bit: integers scaled by float(v) * (1 / max), as its
 * convert_type does; PFM rows top first. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <zlib.h>

#include "image_native.h"

enum { NAT_PNG, NAT_PNM, NAT_PFM };

struct native_in {
	FILE *fp;
	int kind, w, h, nch, bits, y;
	size_t rowbytes;        /* a row's bytes, without PNG's filter byte */
	long data_at;           /* PNG: the first IDAT's header; PNM, PFM: the first pixel */
	int little;             /* PFM: little-endian floats */
	/* PNG's inflate: the IDAT bytes left in the chunk read now */
	z_stream z;
	int zok;
	unsigned long idat_left;
	uint32_t idat_crc;      /* the CRC of the IDAT read now, so far */
	unsigned char *prev, *cur, in[1 << 15];
};

static uint32_t be32(const unsigned char *p)
{
	return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* 1 when the chunk type may stand in a PNG this reader takes: pixels and
 * metadata that leave them alone */
static int png_chunk_ok(const unsigned char *t)
{
	static const char *ok[] = {"IHDR", "IDAT", "IEND", "tEXt", "zTXt", "iTXt", "tIME", "pHYs", "oFFs"};
	for (size_t i = 0; i < sizeof ok / sizeof *ok; i++)
		if (!memcmp(t, ok[i], 4))
			return 1;
	return 0;
}

/* The chunks from IHDR to the first IDAT, where every chunk that changes the
 * pixels or carries a profile must stand: each CRC right, each type one
 * png_chunk_ok takes. 0 and the image's shape, or -1. The IDATs' CRCs are checked
 * as they are read (png_feed). */
static int png_scan(struct native_in *n)
{
	unsigned char hd[8], buf[1 << 15];
	for (int k = 0;; k++) {
		long at = ftell(n->fp);
		if (fread(hd, 1, 8, n->fp) != 8)
			return -1;
		uint32_t len = be32(hd), crc = (uint32_t)crc32(0, hd + 4, 4), left = len;
		int ihdr = !memcmp(hd + 4, "IHDR", 4);
		if (len > 0x7fffffffu || !png_chunk_ok(hd + 4) || (k == 0) != ihdr || (ihdr && len != 13) ||
		    !memcmp(hd + 4, "IEND", 4))
			return -1;
		if (!memcmp(hd + 4, "IDAT", 4)) {
			n->data_at = at;
			return 0;
		}
		while (left > 0) {
			size_t m = left < sizeof buf ? left : sizeof buf;
			if (fread(buf, 1, m, n->fp) != m)
				return -1;
			crc = (uint32_t)crc32(crc, buf, (uInt)m);
			left -= (uint32_t)m;
		}
		if (fread(hd, 1, 4, n->fp) != 4 || be32(hd) != crc)
			return -1;
		if (ihdr) {
			/* width, height, depth, colour type, compression, filter, interlace */
			int nch = buf[9] == 0 ? 1 : buf[9] == 4 ? 2 : buf[9] == 2 ? 3 : buf[9] == 6 ? 4 : 0;
			if (buf[10] || buf[11] || buf[12] || (buf[8] != 8 && buf[8] != 16) || !nch || be32(buf) == 0 ||
			    be32(buf + 4) == 0 || be32(buf) > 1u << 24 || be32(buf + 4) > 1u << 24)
				return -1;
			n->w = (int)be32(buf), n->h = (int)be32(buf + 4), n->bits = buf[8], n->nch = nch;
		}
	}
}

/* the next IDAT bytes into the inflater; 0 at the last IDAT's end, -1 on a fault */
static int png_feed(struct native_in *n)
{
	unsigned char hd[8];
	while (n->idat_left == 0) {
		if (fread(hd, 1, 8, n->fp) != 8)
			return -1;
		if (memcmp(hd + 4, "IDAT", 4))
			return 0;
		n->idat_crc = (uint32_t)crc32(0, hd + 4, 4);
		/* an empty IDAT: its CRC, then the next */
		if ((n->idat_left = be32(hd)) == 0 && (fread(hd, 1, 4, n->fp) != 4 || be32(hd) != n->idat_crc))
			return -1;
	}
	size_t k = n->idat_left < sizeof n->in ? n->idat_left : sizeof n->in;
	if (fread(n->in, 1, k, n->fp) != k)
		return -1;
	n->idat_left -= k;
	n->idat_crc = (uint32_t)crc32(n->idat_crc, n->in, (uInt)k);
	if (n->idat_left == 0 && (fread(hd, 1, 4, n->fp) != 4 || be32(hd) != n->idat_crc))
		return -1;
	n->z.next_in = n->in, n->z.avail_in = (uInt)k;
	return 1;
}

static int paeth(int a, int b, int c)
{
	int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
	return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* The next row, inflated and unfiltered, into n->cur + 1; -1 where the stream
 * ends early or the filter is not one of PNG's five. */
static int png_row(struct native_in *n)
{
	size_t bpp = (size_t)n->nch * n->bits / 8, i;
	unsigned char *t = n->prev;
	n->prev = n->cur, n->cur = t;
	n->z.next_out = n->cur, n->z.avail_out = (uInt)(n->rowbytes + 1);
	while (n->z.avail_out > 0) {
		if (n->z.avail_in == 0 && png_feed(n) <= 0)
			return -1;
		int st = inflate(&n->z, Z_NO_FLUSH);
		if (st == Z_STREAM_END && n->z.avail_out > 0)
			return -1;
		if (st != Z_OK && st != Z_STREAM_END)
			return -1;
	}
	unsigned char *r = n->cur + 1, *p = n->prev + 1;
	switch (n->cur[0]) {
	case 0:
		break;
	case 1:
		for (i = bpp; i < n->rowbytes; i++)
			r[i] = (unsigned char)(r[i] + r[i - bpp]);
		break;
	case 2:
		for (i = 0; i < n->rowbytes; i++)
			r[i] = (unsigned char)(r[i] + p[i]);
		break;
	case 3:
		for (i = 0; i < n->rowbytes; i++)
			r[i] = (unsigned char)(r[i] + ((i >= bpp ? r[i - bpp] : 0) + p[i]) / 2);
		break;
	case 4:
		for (i = 0; i < n->rowbytes; i++)
			r[i] = (unsigned char)(r[i] + paeth(i >= bpp ? r[i - bpp] : 0, p[i], i >= bpp ? p[i - bpp] : 0));
		break;
	default:
		return -1;
	}
	return 0;
}

static int png_start(struct native_in *n)
{
	if (n->zok)
		inflateEnd(&n->z);
	memset(&n->z, 0, sizeof n->z);
	n->zok = inflateInit(&n->z) == Z_OK;
	memset(n->prev, 0, n->rowbytes + 1);
	memset(n->cur, 0, n->rowbytes + 1);
	n->idat_left = 0, n->y = 0;
	return n->zok && fseek(n->fp, n->data_at, SEEK_SET) == 0 ? 0 : -1;
}

/* the row buffers, and the stream at its first row */
static int png_prepare(struct native_in *n)
{
	n->rowbytes = (size_t)n->w * n->nch * n->bits / 8;
	n->prev = calloc(n->rowbytes + 1, 1), n->cur = calloc(n->rowbytes + 1, 1);
	return n->prev && n->cur ? png_start(n) : -1;
}

/* a PNM or PFM header's next number token, after whitespace and (PNM) comments */
static int token(FILE *fp, char *s, size_t len, int comments)
{
	int c;
	size_t k = 0;
	while ((c = getc(fp)) != EOF && (c == ' ' || c == '\t' || c == '\n' || c == '\r' || (comments && c == '#')))
		if (c == '#')
			while ((c = getc(fp)) != EOF && c != '\n')
				;
	while (c != EOF && c != ' ' && c != '\t' && c != '\n' && c != '\r' && k + 1 < len)
		s[k++] = (char)c, c = getc(fp);
	s[k] = 0;
	/* exactly one whitespace byte ends the header's last token */
	return k > 0 && (c == ' ' || c == '\t' || c == '\n' || c == '\r') ? 0 : -1;
}

static int whole(const char *s, long max, long *v)
{
	char *end;
	*v = strtol(s, &end, 10);
	return *s >= '0' && *s <= '9' && !*end && *v > 0 && *v <= max ? 0 : -1;
}

/* P5, P6 (maxval 255) and PF, Pf (scale 1 or -1): the header, and the file long enough */
static int pnm_scan(struct native_in *n, const unsigned char *magic)
{
	char a[32], b[32], c[32];
	long w, h, mx = 0;
	double scale = 0;
	int pfm = magic[1] == 'F' || magic[1] == 'f';
	struct stat st;
	fseek(n->fp, 2, SEEK_SET);
	if (token(n->fp, a, sizeof a, !pfm) < 0 || token(n->fp, b, sizeof b, !pfm) < 0 ||
	    token(n->fp, c, sizeof c, !pfm) < 0 || whole(a, 1 << 24, &w) < 0 || whole(b, 1 << 24, &h) < 0)
		return -1;
	if (pfm) {
		char *end;
		scale = strtod(c, &end);
		/* OpenImageIO multiplies by a scale other than 1 */
		if (*end || fabs(scale) != 1)
			return -1;
		n->kind = NAT_PFM, n->bits = 32, n->little = scale < 0, n->nch = magic[1] == 'F' ? 3 : 1;
	} else {
		/* 16 bits: OpenImageIO's values differ from v / 65535 in the last bits */
		if (whole(c, 65535, &mx) < 0 || mx != 255)
			return -1;
		n->kind = NAT_PNM, n->bits = 8, n->nch = magic[1] == '6' ? 3 : 1;
	}
	n->w = (int)w, n->h = (int)h;
	n->data_at = ftell(n->fp);
	n->rowbytes = (size_t)n->w * n->nch * n->bits / 8;
	if (fstat(fileno(n->fp), &st) != 0 || (double)st.st_size < (double)n->data_at + (double)n->rowbytes * n->h)
		return -1;
	n->cur = malloc(n->rowbytes + 1);
	return n->cur ? 0 : -1;
}

/* Is the file named by path, ending in ext, one this reader takes? Which one, by
 * its first bytes: the name alone is what OpenImageIO goes by first. */
static int kind_of(const char *path, const unsigned char *m)
{
	const char *dot = strrchr(path, '.');
	if (!dot || strchr(dot, '/'))
		return -1;
	dot++;
	if (!strcasecmp(dot, "png"))
		return !memcmp(m, "\x89PNG\r\n\x1a\n", 8) ? NAT_PNG : -1;
	if (!strcasecmp(dot, "pgm") || !strcasecmp(dot, "ppm") || !strcasecmp(dot, "pnm"))
		return m[0] == 'P' && (m[1] == '5' || m[1] == '6') ? NAT_PNM : -1;
	if (!strcasecmp(dot, "pfm"))
		return m[0] == 'P' && (m[1] == 'F' || m[1] == 'f') ? NAT_PFM : -1;
	return -1;
}

struct native_in *native_in_open(const char *path, int *w, int *h, int *nch, int *floating)
{
	const char *off = getenv("APPFAB_IMAGE_NATIVE");
	unsigned char m[8] = {0};
	struct native_in *n;
	FILE *fp;
	int k, ok;
	if ((off && !strcmp(off, "0")) || !(fp = fopen(path, "rb")))
		return NULL;
	if (fread(m, 1, 8, fp) != 8 || (k = kind_of(path, m)) < 0 || !(n = calloc(1, sizeof *n))) {
		fclose(fp);
		return NULL;
	}
	n->fp = fp, n->kind = k;
	ok = k == NAT_PNG ? png_scan(n) == 0 && png_prepare(n) == 0 : pnm_scan(n, m) == 0 &&
	     fseek(n->fp, n->data_at, SEEK_SET) == 0;
	if (!ok) {
		native_in_close(n);
		return NULL;
	}
	*w = n->w, *h = n->h, *nch = n->nch;
	if (floating)
		*floating = n->kind == NAT_PFM;
	return n;
}

/* one row of integers or floats as floats */
static void convert(const struct native_in *n, const unsigned char *r, float *out)
{
	size_t k = (size_t)n->w * n->nch;
	if (n->bits == 8)
		for (size_t i = 0; i < k; i++)
			out[i] = (float)r[i] * (1.0f / 255);
	else if (n->bits == 16)
		for (size_t i = 0; i < k; i++)
			out[i] = (float)(r[2 * i] << 8 | r[2 * i + 1]) * (1.0f / 65535);
	else
		for (size_t i = 0; i < k; i++) {
			const unsigned char *b = r + 4 * i;
			uint32_t u = n->little ? (uint32_t)b[3] << 24 | (uint32_t)b[2] << 16 | (uint32_t)b[1] << 8 | b[0]
			                       : be32(b);
			memcpy(out + i, &u, sizeof u);
		}
}

int native_in_rows(struct native_in *n, int y0, int y1, float *px)
{
	size_t k = (size_t)n->w * n->nch;
	if (n->kind != NAT_PNG) {
		for (int y = y0; y < y1; y++) {
			/* PFM stores the bottom row first */
			size_t row = n->kind == NAT_PFM ? (size_t)(n->h - 1 - y) : (size_t)y;
			if (fseek(n->fp, n->data_at + (long)(row * n->rowbytes), SEEK_SET) != 0 ||
			    fread(n->cur, 1, n->rowbytes, n->fp) != n->rowbytes)
				return -1;
			convert(n, n->cur, px + (size_t)(y - y0) * k);
		}
		return 0;
	}
	if (y0 < n->y && png_start(n) < 0)
		return -1;
	for (; n->y < y1; n->y++) {
		if (png_row(n) < 0)
			return -1;
		if (n->y >= y0)
			convert(n, n->cur + 1, px + (size_t)(n->y - y0) * k);
	}
	return 0;
}

void native_in_close(struct native_in *n)
{
	if (!n)
		return;
	if (n->zok)
		inflateEnd(&n->z);
	fclose(n->fp);
	free(n->prev), free(n->cur);
	free(n);
}

int native_reads_extension(const char *ext)
{
	/* formats OpenImageIO reads on every Debian 12 build (its own plugins, not
	 * optional libraries): a maps folder is scanned without loading it */
	static const char *known[] = {"png", "exr", "tif", "tiff", "jpg", "jpeg", "pfm", "pgm", "ppm", "pnm", "hdr"};
	for (size_t i = 0; i < sizeof known / sizeof *known; i++)
		if (!strcasecmp(ext, known[i]))
			return 1;
	return 0;
}
