/* tsv.h: the one reader of tab-separated tables (formats/tsv.md and the parameter
 * tables of formats/rho.md and formats/field-plan.md): a header line, then rows of
 * fields; blank lines and lines starting with '#' are skipped, "\r\n" ends a line
 * as "\n" does. Every message is
 * "NAME: line N: what is wrong". Errors are returned: the functions that can fail
 * return -1 with the message in the buffer given to tsv_open or tsv_init, and
 * close the reader, so a reader's error path is one "return -1". */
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
	char *err;              /* the caller's message buffer */
	size_t errlen;
};

/* Opens PATH and reads its header line; -1 when it cannot be opened or read. An
 * empty input has no header (nhead 0), for the caller's header check to name.
 * Later errors go into the same buffer. */
int tsv_open(struct tsv *t, const char *path, char *err, size_t errlen);
/* The same on an open stream named NAME (not closed by tsv_close). */
int tsv_init(struct tsv *t, FILE *fp, const char *name, char *err, size_t errlen);
/* Reads the next row (not blank, not a comment, unless every_line); returns its
 * number of fields (a blank line has one, empty), 0 at the end, -1 on a read
 * error. */
int tsv_row(struct tsv *t);
/* The header's column named NAME, or -1. */
int tsv_col(const struct tsv *t, const char *name);
/* 1 when the header is exactly these n names, in order. */
int tsv_header_is(const struct tsv *t, const char *const *names, int n);
/* Field K (from 0) of the row as a finite number into *v; -1 with "field K+1 is
 * not a finite number" otherwise. With dash_ok a lone "-" is NaN (a value left
 * out). */
int tsv_num(struct tsv *t, int k, int dash_ok, double *v);
/* "NAME: line N: ..." into the buffer; closes the reader and returns -1. */
int tsv_fail(struct tsv *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* The same message, then exit 1: for programs (bin/), as efread is. */
_Noreturn void tsv_die(const struct tsv *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void tsv_close(struct tsv *t);

#endif
