/* util.h: the few helpers every appfab program shares (after farbfeld's util.h). */
#ifndef APPFAB_UTIL_H
#define APPFAB_UTIL_H
#include <stddef.h>
#include <stdio.h>

/* Exit codes, documented once in formats/exit-status.md and every man page. */
enum { EXIT_OK = 0, EXIT_ERR = 1, EXIT_USAGE = 2 };

extern const char *argv0;   /* program name for messages */
extern int quiet;           /* --quiet: no progress on stderr */
extern int progress_lines;  /* --progress: a line every few seconds, terminal or not */

/* Messages are one line: "argv0: ...". die() removes pending temporaries first. */
void warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
_Noreturn void die(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
_Noreturn void usage_die(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* A closed pipe downstream is not an error worth a message: leave quietly. */
_Noreturn void die_io(const char *name, const char *what);

/* Library functions report an error as -1 with its message in the caller's
 * buffer (err, errlen in scope): ERRF formats it and returns, ERRF_UNLESS does so
 * unless COND holds (a requirement, as assert states one), ERRF_GOTO formats it and
 * jumps to LABEL to free what was taken. */
#define ERRF(...) do { snprintf(err, errlen, __VA_ARGS__); return -1; } while (0)
/* When the fault is in a name or number a person gave on the command line, a
 * library function returns ERR_USAGE instead of -1, and die_status ends the
 * program as a usage error (exit 2, the synopsis); any other rc < 0 exits 1. */
#define ERR_USAGE (-2)
#define USAGEF(...) do { snprintf(err, errlen, __VA_ARGS__); return ERR_USAGE; } while (0)
_Noreturn void die_status(int rc, const char *msg);
#define ERRF_UNLESS(cond, ...) do { if (!(cond)) ERRF(__VA_ARGS__); } while (0)
#define ERRF_GOTO(label, ...) do { snprintf(err, errlen, __VA_ARGS__); goto label; } while (0)

void *xmalloc(size_t n);
void *xcalloc(size_t n, size_t size);
void *xreallocarray(void *p, size_t n, size_t size);
char *xstrdup(const char *s);

/* efread dies naming NAME on a read error or an unexpected end of file. */
void efread(void *p, size_t size, size_t n, FILE *fp, const char *name);
void efwrite(const void *p, size_t size, size_t n, FILE *fp, const char *name);
/* fshut flushes and closes, dying on any write error that was pending. */
void fshut(FILE *fp, const char *name);

/* Numbers from arguments: die with a usage error naming the option. */
double parse_double(const char *s, const char *what);
/* A --max-memory: a positive number of GiB, returned in bytes. */
double parse_gib(const char *s, const char *what);
long parse_long(const char *s, long lo, long hi, const char *what);
/* "a,b,c" -> n doubles; returns how many were given (1 or n allowed by caller). */
int parse_doubles(const char *s, double *out, int max, const char *what);

/* Progress for long work: on a terminal (and not --quiet) a line redrawn in place;
 * with --progress, also where stderr is a file or a pipe (a job's log), a line
 * every 5 s and one at the end, -q or not. */
/* The first control character in s that a terminal would act on, or -1: C0 and DEL,
 * C1 as UTF-8 (U+0080..U+009F) and raw 0x80..0x9f bytes that are not part of a UTF-8
 * character (an 8-bit terminal's CSI). *len gets its length in bytes, *code its
 * value. UTF-8 letters whose continuation bytes fall in 0x80..0x9f are not controls. */
long text_control_at(const char *s, int *len, unsigned *code);
void progress(const char *what, double done, double total);
void progress_end(void);

#endif
