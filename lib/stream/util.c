/* util.c: messages, checked allocation and checked stdio. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "ofile.h"
#include "util.h"

const char *argv0 = "appfab";
int quiet;

static void vmsg(const char *fmt, va_list ap)
{
	fprintf(stderr, "%s: ", argv0);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
}

void warn(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vmsg(fmt, ap);
	va_end(ap);
}

void die(const char *fmt, ...)
{
	va_list ap;
	progress_end();
	va_start(ap, fmt);
	vmsg(fmt, ap);
	va_end(ap);
	ofile_abort_all();
	exit(EXIT_ERR);
}

/* each program's, from its man page (build/gen/NAME.usage.h); weak, so that the
 * unit tests, which have none, link */
extern const char usage_synopsis[] __attribute__((weak));

void usage_die(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vmsg(fmt, ap);
	va_end(ap);
	/* the synopsis, as sbase's usage() gives it: most usage errors are a
	 * forgotten argument, and the synopsis shows which */
	if (usage_synopsis)
		fputs(usage_synopsis, stderr);
	fprintf(stderr, "Try '%s --help' for more information.\n", argv0);
	ofile_abort_all();
	exit(EXIT_USAGE);
}

void die_status(int rc, const char *msg)
{
	if (rc == ERR_USAGE)
		usage_die("%s", msg);
	die("%s", msg);
}

void die_io(const char *name, const char *what)
{
	if (errno == EPIPE) {
		ofile_abort_all();
		exit(EXIT_ERR);
	}
	die("%s: %s: %s", name, what, errno ? strerror(errno) : "I/O error");
}

void *xmalloc(size_t n)
{
	void *p = malloc(n ? n : 1);
	if (!p)
		die("out of memory (%zu bytes)", n);
	return p;
}

void *xcalloc(size_t n, size_t size)
{
	void *p = calloc(n ? n : 1, size ? size : 1);
	if (!p)
		die("out of memory (%zu x %zu bytes)", n, size);
	return p;
}

void *xreallocarray(void *p, size_t n, size_t size)
{
	if (size && n > SIZE_MAX / size)
		die("out of memory (%zu x %zu bytes overflows)", n, size);
	p = realloc(p, n && size ? n * size : 1);
	if (!p)
		die("out of memory (%zu x %zu bytes)", n, size);
	return p;
}

char *xstrdup(const char *s)
{
	char *d = strdup(s);
	if (!d)
		die("out of memory");
	return d;
}

void efread(void *p, size_t size, size_t n, FILE *fp, const char *name)
{
	if (fread(p, size, n, fp) == n)
		return;
	if (ferror(fp))
		die("%s: read error: %s", name, strerror(errno));
	die("%s: unexpected end of file", name);
}

void efwrite(const void *p, size_t size, size_t n, FILE *fp, const char *name)
{
	if (fwrite(p, size, n, fp) != n)
		die_io(name, "write error");
}

void fshut(FILE *fp, const char *name)
{
	int bad = fflush(fp) != 0 || ferror(fp);
	int saved = errno;
	if (fp != stdout && fp != stderr)
		bad |= fclose(fp) != 0;
	if (bad) {
		errno = saved ? saved : errno;
		die_io(name, "write error");
	}
}

double parse_double(const char *s, const char *what)
{
	char *end;
	double v;
	errno = 0;
	v = strtod(s, &end);
	if (end == s || *end || errno == ERANGE || !isfinite(v))
		usage_die("%s: not a finite number: '%s'", what, s);
	return v;
}

double parse_gib(const char *s, const char *what)
{
	double v = parse_double(s, what);
	if (!(v > 0))
		usage_die("%s must be positive (GiB)", what);
	return v * (1 << 30);
}

long parse_long(const char *s, long lo, long hi, const char *what)
{
	char *end;
	long v;
	errno = 0;
	v = strtol(s, &end, 10);
	if (end == s || *end || errno == ERANGE)
		usage_die("%s: not an integer: '%s'", what, s);
	if (v < lo || v > hi)
		usage_die("%s: %ld is outside [%ld, %ld]", what, v, lo, hi);
	return v;
}

int parse_doubles(const char *s, double *out, int max, const char *what)
{
	int n = 0;
	char *copy = xstrdup(s), *tok, *save = NULL;
	for (tok = strtok_r(copy, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		if (n == max)
			usage_die("%s: more than %d values in '%s'", what, max, s);
		out[n++] = parse_double(tok, what);
	}
	free(copy);
	if (!n)
		usage_die("%s: no value given", what);
	return n;
}

static int progress_shown;

int progress_lines;
#define PROGRESS_LINE_S 5.0

static double seconds_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the lines mode's state, per phase of work (progress_end closes a phase) */
static int line_last = -1;
static double line_start, line_next;
static const char *line_what;

void progress(const char *what, double done, double total)
{
	static int last = -1, tty = -1;
	int pct;
	if (total <= 0)
		return;
	if (tty < 0)
		tty = isatty(STDERR_FILENO);
	pct = (int)(100.0 * done / total);
	if (progress_lines && !tty) {
		/* lines in a log: the first call starts the clock */
		double now = seconds_now();
		if (!line_start)
			line_start = now, line_next = now + PROGRESS_LINE_S;
		line_what = what;
		if (now >= line_next || (done >= total && line_last != 100)) {
			fprintf(stderr, "%s: %s %d%% (%.0f s)\n", argv0, what, pct, now - line_start);
			line_next = now + PROGRESS_LINE_S, line_last = pct;
		}
		return;
	}
	if ((quiet && !progress_lines) || !tty || pct == last)
		return;
	last = pct;
	fprintf(stderr, "\r%s: %s %3d%%", argv0, what, pct);
	progress_shown = 1;
}

void progress_end(void)
{
	if (progress_shown)
		fputc('\n', stderr);
	progress_shown = 0;
	/* the phase's end as its last line, when the calls stopped short of 100% */
	if (line_start && line_last != 100)
		fprintf(stderr, "%s: %s 100%% (%.0f s)\n", argv0, line_what, seconds_now() - line_start);
	line_start = 0, line_last = -1, line_what = NULL;
}

long text_control_at(const char *s, int *len, unsigned *code)
{
	const unsigned char *p = (const unsigned char *)s;
	long i = 0;
	while (p[i]) {
		unsigned c = p[i];
		int n = c >= 0xF0 && c < 0xF5 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 1, k;
		if (c >= 0xF5)
			n = 1;
		for (k = 1; k < n; k++)
			if ((p[i + k] & 0xC0) != 0x80)
				n = 1;
		if (n == 1 && (c < 0x20 || (c >= 0x7F && c <= 0x9F))) {
			*len = 1, *code = c;
			return i;
		}
		if (n == 2 && c == 0xC2 && p[i + 1] <= 0x9F) {
			*len = 2, *code = p[i + 1];
			return i;
		}
		i += n;
	}
	return -1;
}
