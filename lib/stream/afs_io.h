/* afs_io.h: the stream calls as programs use them, dying with the one-line message
 * "program: input: frame N: what is wrong" instead of returning errors. */
#ifndef APPFAB_AFS_IO_H
#define APPFAB_AFS_IO_H
#include "afs.h"

/* Opens PATH ("-" for stdin) for reading; the reader names it in messages. */
void afs_open_input(struct afs_reader *r, const char *path);
/* A usage error when PATH ("-" or NULL: stdout) is a terminal: programs whose work
 * takes long call it before they start, afs_open_output always. */
void afs_check_output(const char *path);
/* Opens PATH ("-" for stdout) for atomic writing (see ofile.h). */
void afs_open_output(struct afs_writer *w, const char *path);
/* Commits the output: rename into place, or flush stdout. */
void afs_close_output(struct afs_writer *w);

_Noreturn void afs_die(const struct afs_reader *r, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
int eafs_read_header(struct afs_reader *r, struct afs_frame *f);
/* Reads the next frame, which must exist and be of KIND. */
void eafs_next(struct afs_reader *r, struct afs_frame *f, const char *kind);
void eafs_read_raw(struct afs_reader *r, void *buf, size_t n);
void eafs_read_f64(struct afs_reader *r, double *out, size_t n);
/* The whole payload of the current frame as doubles (for small frames). */
double *eafs_read_all_f64(struct afs_reader *r, const struct afs_frame *f, size_t *n);
/* Ends the program for a writer that returned -1: quietly on a closed pipe. */
_Noreturn void afs_write_die(const struct afs_writer *w);
void eafs_write_header(struct afs_writer *w, const struct afs_frame *f);
void eafs_write_raw(struct afs_writer *w, const void *buf, size_t n);
void eafs_write_f64(struct afs_writer *w, const double *x, size_t n);

#endif
