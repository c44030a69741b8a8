/* ofile.c: atomic output by temporary and rename, so an interrupted or failed run
 * never leaves a half-written file where a make rule would take it as done. */
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ofile.h"
#include "util.h"

#define MAXOPEN 64

struct pending {
	FILE *fp;
	char *final;
	char tmp[4096];   /* fixed storage: the signal handler may unlink it */
	volatile sig_atomic_t live;
	int direct;       /* a device or FIFO: written in place, nothing to rename */
};

static struct pending open_files[MAXOPEN];

FILE *ofile_open(const char *path)
{
	struct stat st;
	struct pending *p = NULL;
	int fd, i;

	if (!path || !strcmp(path, "-"))
		return stdout;
	for (i = 0; i < MAXOPEN; i++)
		if (!open_files[i].live && !open_files[i].fp) {
			p = &open_files[i];
			break;
		}
	if (!p)
		die("%s: too many output files open", path);
	if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
		p->fp = fopen(path, "w");
		if (!p->fp)
			die("%s: cannot open for writing: %s", path, strerror(errno));
		p->direct = 1;
		p->final = xstrdup(path);
		return p->fp;
	}
	if (strlen(path) + 16 > sizeof p->tmp)
		die("%s: path too long", path);
	snprintf(p->tmp, sizeof p->tmp, "%s.tmp.XXXXXX", path);
	fd = mkstemp(p->tmp);
	if (fd < 0)
		die("%s: cannot create: %s", path, strerror(errno));
	p->live = 1;
	{
		/* mkstemp makes 0600; give the file the mode fopen would have */
		mode_t m = umask(0);
		umask(m);
		fchmod(fd, 0666 & ~m);
	}
	p->fp = fdopen(fd, "w");
	if (!p->fp)
		die("%s: cannot open: %s", path, strerror(errno));
	p->final = xstrdup(path);
	return p->fp;
}

void ofile_commit(FILE *fp)
{
	int i;
	for (i = 0; i < MAXOPEN; i++) {
		struct pending *p = &open_files[i];
		if (p->fp != fp || (!p->live && !p->direct))
			continue;
		fshut(fp, p->final);
		if (!p->direct && rename(p->tmp, p->final) != 0)
			die("%s: cannot rename temporary into place: %s", p->final,
			    strerror(errno));
		p->live = 0;
		p->direct = 0;
		p->fp = NULL;
		free(p->final);
		p->final = NULL;
		return;
	}
	fshut(fp, "<stdout>");
}

void ofile_abort_all(void)
{
	int i;
	for (i = 0; i < MAXOPEN; i++)
		if (open_files[i].live) {
			unlink(open_files[i].tmp);
			open_files[i].live = 0;
		}
}

static void on_signal(int sig)
{
	int i;
	for (i = 0; i < MAXOPEN; i++)
		if (open_files[i].live)
			unlink(open_files[i].tmp);
	signal(sig, SIG_DFL);
	raise(sig);
}

void signals_init(void)
{
	signal(SIGPIPE, SIG_IGN);
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	signal(SIGHUP, on_signal);
}
