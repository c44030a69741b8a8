/* tsv.c: see tsv.h. Fields are split in place on tabs, so a row's fields live
 * until the next tsv_row. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "tsv.h"
#include "util.h"

static int split(struct tsv *t)
{
	char *p = t->line;
	t->nf = 0;
	for (;;) {
		if (t->nf == t->capf) {
			t->capf = t->capf ? 2 * t->capf : 16;
			t->f = xreallocarray(t->f, (size_t)t->capf, sizeof *t->f);
		}
		t->f[t->nf++] = p;
		p = strchr(p, '\t');
		if (!p)
			return t->nf;
		*p++ = '\0';
	}
}

/* 1 for a line, 0 at the end, -1 on a read error (the reader closed). */
static int next_line(struct tsv *t)
{
	ssize_t n = getline(&t->line, &t->cap, t->fp);
	if (n <= 0) {
		if (ferror(t->fp)) {
			snprintf(t->err, t->errlen, "%s: read error: %s", t->name, strerror(errno));
			tsv_close(t);
			return -1;
		}
		return 0;
	}
	t->lineno++;
	t->line[strcspn(t->line, "\r\n")] = '\0';
	return 1;
}

int tsv_init(struct tsv *t, FILE *fp, const char *name, char *err, size_t errlen)
{
	int got;
	memset(t, 0, sizeof *t);
	t->fp = fp;
	t->name = name;
	t->err = err, t->errlen = errlen;
	if ((got = next_line(t)) <= 0) {
		t->lineno = 1;      /* no header: the caller's header check names line 1 */
		return got;
	}
	split(t);
	t->nhead = t->nf;
	t->head = xmalloc((size_t)t->nhead * sizeof *t->head);
	for (int k = 0; k < t->nhead; k++)
		t->head[k] = xstrdup(t->f[k]);
	return 0;
}

int tsv_open(struct tsv *t, const char *path, char *err, size_t errlen)
{
	FILE *fp = fopen(path, "r");
	if (!fp) {
		memset(t, 0, sizeof *t);
		ERRF("%s: cannot open: %s", path, strerror(errno));
	}
	/* owned before the first read, so that a read error closes the file */
	if (tsv_init(t, fp, path, err, errlen) < 0) {
		fclose(fp);
		return -1;
	}
	t->owned = 1;
	return 0;
}

int tsv_row(struct tsv *t)
{
	int got;
	while ((got = next_line(t)) > 0)
		if (t->every_line || (t->line[strspn(t->line, " \t")] && t->line[0] != '#'))
			return split(t);
	if (got < 0)
		return -1;
	t->nf = 0;
	return 0;
}

int tsv_col(const struct tsv *t, const char *name)
{
	for (int k = 0; k < t->nhead; k++)
		if (!strcmp(t->head[k], name))
			return k;
	return -1;
}

int tsv_num(struct tsv *t, int k, int dash_ok, double *v)
{
	const char *s = k < t->nf ? t->f[k] : "";
	char *end;
	s += strspn(s, " ");
	if (dash_ok && !strcmp(s, "-")) {
		*v = NAN;
		return 0;
	}
	*v = strtod(s, &end);
	if (end == s || end[strspn(end, " ")] || !isfinite(*v))
		return tsv_fail(t, "field %d is not a finite number%s", k + 1, dash_ok ? " or -" : "");
	return 0;
}

/* Formatted apart first: the arguments may point into the caller's err buffer or
 * into the row that tsv_fail frees. */
static void line_message(const struct tsv *t, char *out, size_t len, const char *fmt, va_list ap)
{
	char msg[512];
	vsnprintf(msg, sizeof msg, fmt, ap);
	snprintf(out, len, "%s: line %ld: %s", t->name, t->lineno, msg);
}

int tsv_fail(struct tsv *t, const char *fmt, ...)
{
	char out[1024];
	va_list ap;
	va_start(ap, fmt);
	line_message(t, out, sizeof out, fmt, ap);
	va_end(ap);
	snprintf(t->err, t->errlen, "%s", out);
	tsv_close(t);
	return -1;
}

void tsv_die(const struct tsv *t, const char *fmt, ...)
{
	char out[1024];
	va_list ap;
	va_start(ap, fmt);
	line_message(t, out, sizeof out, fmt, ap);
	va_end(ap);
	die("%s", out);
}

void tsv_close(struct tsv *t)
{
	for (int k = 0; k < t->nhead; k++)
		free(t->head[k]);
	free(t->head);
	free(t->f);
	free(t->line);
	if (t->owned)
		fclose(t->fp);
	memset(t, 0, sizeof *t);
}

int tsv_header_is(const struct tsv *t, const char *const *names, int n)
{
	int k;
	if (t->nhead != n)
		return 0;
	for (k = 0; k < n; k++)
		if (strcmp(t->head[k], names[k]))
			return 0;
	return 1;
}
