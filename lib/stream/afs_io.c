/* afs_io.c: dying wrappers over afs.c for programs. */
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "afs_io.h"
#include "ofile.h"
#include "util.h"

void afs_open_input(struct afs_reader *r, const char *path)
{
	FILE *fp = stdin;
	if (path && strcmp(path, "-")) {
		fp = fopen(path, "rb");
		if (!fp)
			die("%s: cannot open: %s", path, strerror(errno));
	}
	afs_reader_init(r, fp, fp == stdin ? "<stdin>" : path);
}

void afs_check_output(const char *path)
{
	if ((!path || !strcmp(path, "-")) && isatty(STDOUT_FILENO))
		usage_die("standard output is a terminal: write the stream with -o FILE or into a pipe");
}

void afs_open_output(struct afs_writer *w, const char *path)
{
	FILE *fp;
	afs_check_output(path);
	fp = ofile_open(path);
	afs_writer_init(w, fp, fp == stdout ? "<stdout>" : path);
}

void afs_close_output(struct afs_writer *w)
{
	if (w->remaining)
		die("%s: frame %d: payload incomplete", w->name, w->frameno);
	ofile_close(w->fp);
}

void afs_die(const struct afs_reader *r, const char *fmt, ...)
{
	char msg[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	if (r->frameno)
		die("%s: frame %d: %s", r->name, r->frameno, msg);
	die("%s: %s", r->name, msg);
}

int eafs_read_header(struct afs_reader *r, struct afs_frame *f)
{
	int rc = afs_read_header(r, f);
	if (rc < 0)
		afs_die(r, "%s", r->err);
	return rc;
}

void eafs_next(struct afs_reader *r, struct afs_frame *f, const char *kind)
{
	if (!eafs_read_header(r, f)) {
		if (r->frameno == 0)
			die("%s: empty input", r->name);
		die("%s: frame %d: missing (expected a %s frame)", r->name, r->frameno + 1, kind);
	}
	if (kind && strcmp(f->kind, kind))
		afs_die(r, "kind %s, expected %s", f->kind, kind);
}

void eafs_read_raw(struct afs_reader *r, void *buf, size_t n)
{
	if (afs_read_raw(r, buf, n) < 0)
		afs_die(r, "%s", r->err);
}

void eafs_read_f64(struct afs_reader *r, double *out, size_t n)
{
	if (afs_read_f64(r, out, n) < 0)
		afs_die(r, "%s", r->err);
}

double *eafs_read_all_f64(struct afs_reader *r, const struct afs_frame *f, size_t *n)
{
	uint64_t e = afs_frame_elements(f);
	double *x;
	if (e > SIZE_MAX / sizeof(double))
		afs_die(r, "frame too large to hold in memory");
	x = xmalloc((size_t)e * sizeof *x);
	eafs_read_f64(r, x, (size_t)e);
	*n = (size_t)e;
	return x;
}

static _Noreturn void wdie(const struct afs_writer *w)
{
	if (errno == EPIPE)
		die_io(w->name, "write error");
	die("%s: %s", w->name, w->err);
}

void eafs_write_header(struct afs_writer *w, const struct afs_frame *f)
{
	errno = 0;
	if (afs_write_header(w, f) < 0)
		wdie(w);
}

void eafs_write_raw(struct afs_writer *w, const void *buf, size_t n)
{
	errno = 0;
	if (afs_write_raw(w, buf, n) < 0)
		wdie(w);
}

void eafs_write_f64(struct afs_writer *w, const double *x, size_t n)
{
	errno = 0;
	if (afs_write_f64(w, x, n) < 0)
		wdie(w);
}
