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

static int next_line(struct tsv *t)
{
	ssize_t n = getline(&t->line, &t->cap, t->fp);
	if (n <= 0) {
		if (ferror(t->fp))
			die("%s: read error: %s", t->name, strerror(errno));
		return 0;
	}
	t->lineno++;
	t->line[strcspn(t->line, "\r\n")] = '\0';
	return 1;
}

void tsv_init(struct tsv *t, FILE *fp, const char *name)
{
	memset(t, 0, sizeof *t);
	t->fp = fp;
	t->name = name;
	if (!next_line(t)) {
		t->lineno = 1;      /* no header: the caller's header check names line 1 */
		return;
	}
	split(t);
	t->nhead = t->nf;
	t->head = xmalloc((size_t)t->nhead * sizeof *t->head);
	for (int k = 0; k < t->nhead; k++)
		t->head[k] = xstrdup(t->f[k]);
}

void tsv_open(struct tsv *t, const char *path)
{
	FILE *fp = fopen(path, "r");
	if (!fp)
		die("%s: cannot open: %s", path, strerror(errno));
	tsv_init(t, fp, path);
	t->owned = 1;
}

int tsv_row(struct tsv *t)
{
	while (next_line(t))
		if (t->every_line || (t->line[strspn(t->line, " \t")] && t->line[0] != '#'))
			return split(t);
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

double tsv_num(const struct tsv *t, int k, int dash_ok)
{
	const char *s = k < t->nf ? t->f[k] : "";
	char *end;
	double v;
	s += strspn(s, " ");
	if (dash_ok && !strcmp(s, "-"))
		return NAN;
	v = strtod(s, &end);
	if (end == s || end[strspn(end, " ")] || !isfinite(v))
		tsv_die(t, "field %d is not a finite number%s", k + 1, dash_ok ? " or -" : "");
	return v;
}

void tsv_die(const struct tsv *t, const char *fmt, ...)
{
	char msg[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	die("%s: line %ld: %s", t->name, t->lineno, msg);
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
