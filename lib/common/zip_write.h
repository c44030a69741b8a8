/* zip_write.h: a zip archive of stored (uncompressed) entries, for packages whose
 * members are already compressed (a GrabCAD .gcvf of PNG slices). Deterministic:
 * every entry carries the DOS epoch, 1980-01-01 00:00. */
#ifndef APPFAB_ZIP_WRITE_H
#define APPFAB_ZIP_WRITE_H
#include <stddef.h>
#include <stdio.h>

struct zip_writer {
	FILE *fp;
	const char *path;
	struct zip_entry { char *name; unsigned long crc, size, offset; } *e;
	int n, cap;
	unsigned long pos;
	int failed;
};

/* Writes to fp (opened by the caller, named path in messages). */
void zip_begin(struct zip_writer *z, FILE *fp, const char *path);
/* Appends one member; names are relative ("ConfigFile.xml", "slices/a.png"). */
void zip_add(struct zip_writer *z, const char *name, const void *data, size_t n);
/* Writes the central directory; 0, or -1 when a write failed or the archive would
 * pass zip's 4 GiB limit (then err says which). fp stays open. */
int zip_end(struct zip_writer *z, char *err, size_t errlen);

#endif
