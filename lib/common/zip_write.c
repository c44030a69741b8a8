/* zip_write.c: see zip_write.h (PKWARE APPNOTE 4.3: local headers, data, central
 * directory, end record; method 0, no data descriptors). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crc32.h"
#include "util.h"
#include "zip_write.h"

static void put(struct zip_writer *z, const void *p, size_t n)
{
	if (!z->failed && fwrite(p, 1, n, z->fp) != n)
		z->failed = 1;
	z->pos += n;
}

static void le(struct zip_writer *z, unsigned long v, int bytes)
{
	unsigned char b[4];
	for (int i = 0; i < bytes; i++)
		b[i] = (unsigned char)(v >> (8 * i));
	put(z, b, (size_t)bytes);
}

void zip_begin(struct zip_writer *z, FILE *fp, const char *path)
{
	memset(z, 0, sizeof *z);
	z->fp = fp, z->path = path;
}

/* version 2.0, no flags, stored, time 00:00, date 1980-01-01, crc, sizes, name length */
static void header_common(struct zip_writer *z, const struct zip_entry *e)
{
	le(z, 20, 2), le(z, 0, 2), le(z, 0, 2), le(z, 0, 2), le(z, (1 << 5) | 1, 2);
	le(z, e->crc, 4), le(z, e->size, 4), le(z, e->size, 4), le(z, strlen(e->name), 2);
}

void zip_add(struct zip_writer *z, const char *name, const void *data, size_t n)
{
	struct zip_entry *e;
	if (z->n == z->cap)
		z->cap = z->cap ? 2 * z->cap : 64, z->e = xreallocarray(z->e, (size_t)z->cap, sizeof *z->e);
	e = &z->e[z->n++];
	e->name = xstrdup(name);
	e->crc = crc32_update(0, data, n);
	e->size = (unsigned long)n;
	e->offset = z->pos;
	if ((uint64_t)n >= 0xffffffffu || (uint64_t)z->pos + n >= 0xffffffffu)
		z->failed = 2;
	le(z, 0x04034b50, 4);
	header_common(z, e);
	le(z, 0, 2);                   /* no extra field */
	put(z, name, strlen(name));
	put(z, data, n);
}

int zip_end(struct zip_writer *z, char *err, size_t errlen)
{
	unsigned long start = z->pos;
	for (int i = 0; i < z->n; i++) {
		const struct zip_entry *e = &z->e[i];
		le(z, 0x02014b50, 4);
		le(z, 20, 2);              /* made by: MS-DOS attributes, version 2.0 */
		header_common(z, e);
		le(z, 0, 2), le(z, 0, 2), le(z, 0, 2), le(z, 0, 2), le(z, 0, 4);
		le(z, e->offset, 4);
		put(z, e->name, strlen(e->name));
	}
	unsigned long cd = z->pos - start;
	le(z, 0x06054b50, 4);
	le(z, 0, 2), le(z, 0, 2), le(z, (unsigned long)z->n, 2), le(z, (unsigned long)z->n, 2);
	le(z, cd, 4), le(z, start, 4), le(z, 0, 2);
	for (int i = 0; i < z->n; i++)
		free(z->e[i].name);
	free(z->e);
	z->e = NULL;
	if (z->failed == 2 || z->n > 0xffff) {
		snprintf(err, errlen, "the archive passes zip's 4 GiB or 65,535-entry limit");
		return -1;
	}
	if (z->failed) {
		snprintf(err, errlen, "cannot write");
		return -1;
	}
	return 0;
}
