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
	char err[1024];
	if (afs_open(r, path, err, sizeof err) < 0)
		die("%s", err);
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
	char msg[1024], out[1536];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	afs_errf(r, out, sizeof out, "%s", msg);
	die("%s", out);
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
	char err[1024];
	if (afs_next(r, f, kind, err, sizeof err) < 0)
		die("%s", err);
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
	char err[1024];
	double *x = afs_read_all_f64(r, f, n, err, sizeof err);
	if (!x)
		die("%s", err);
	return x;
}

void afs_write_die(const struct afs_writer *w)
{
	if (errno == EPIPE)
		die_io(w->name, "write error");
	die("%s: %s", w->name, w->err);
}

void eafs_write_header(struct afs_writer *w, const struct afs_frame *f)
{
	errno = 0;
	if (afs_write_header(w, f) < 0)
		afs_write_die(w);
}

void eafs_write_raw(struct afs_writer *w, const void *buf, size_t n)
{
	errno = 0;
	if (afs_write_raw(w, buf, n) < 0)
		afs_write_die(w);
}

void eafs_write_f64(struct afs_writer *w, const double *x, size_t n)
{
	errno = 0;
	if (afs_write_f64(w, x, n) < 0)
		afs_write_die(w);
}
