/* tsv.h: the one reader of tab-separated tables (formats/tsv.md and the parameter
 * tables of formats/rho.md and formats/field-plan.md): a header line, then rows of
 * fields; blank lines and lines starting with '#' are skipped, "\r\n" ends a line
 * as "\n" does. Every message is
 * "NAME: line N: what is wrong". */
#ifndef APPFAB_TSV_H
#define APPFAB_TSV_H
#include <stdio.h>

struct tsv {
	FILE *fp;
	const char *name;
	int owned;              /* fp opened here */
	long lineno;            /* of the row (or header) last read */
	char *line;
	size_t cap;
	char **f;               /* the fields of the row last read */
	int nf, capf;
	char **head;            /* the header's fields */
	int nhead;
	int every_line;         /* set by the caller: blank and # lines are rows too
	                         * (formats/tsv.md's data tables, where one is an error) */
};

/* Opens PATH and reads its header line; dies when it cannot be opened. An empty
 * input has no header (nhead 0), for the caller's header check to name. */
void tsv_open(struct tsv *t, const char *path);
/* The same on an open stream named NAME. */
void tsv_init(struct tsv *t, FILE *fp, const char *name);
/* Reads the next row (not blank, not a comment, unless every_line); returns its
 * number of fields (a blank line has one, empty), 0 at the end. */
int tsv_row(struct tsv *t);
/* The header's column named NAME, or -1. */
int tsv_col(const struct tsv *t, const char *name);
/* 1 when the header is exactly these n names, in order. */
int tsv_header_is(const struct tsv *t, const char *const *names, int n);
/* Field K (from 0) of the row as a finite number; dies "field K+1 is not a finite
 * number" otherwise. With dash_ok a lone "-" is NaN (a value left out). */
double tsv_num(const struct tsv *t, int k, int dash_ok);
/* "NAME: line N: ..." and exit 1. */
_Noreturn void tsv_die(const struct tsv *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void tsv_close(struct tsv *t);

#endif
