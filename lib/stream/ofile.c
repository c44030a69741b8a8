/* ofile.c: staged outputs committed together, so that an interrupted or failed run
 * never leaves a half-written file, nor a whole one beside a missing sibling, where
 * a make rule would take it as done.
 *
 * The table is fixed storage because the signal handler reads it: it may only call
 * async-signal-safe functions, so directories are emptied with getdents64 and
 * unlinkat on a descriptor opened when the directory was staged. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "ofile.h"
#include "util.h"

#define MAXSTAGED 4096

enum { FREE, STAGED, DIRECT };

struct staged {
	volatile sig_atomic_t state;
	int is_dir, dirfd;
	FILE *fp;           /* open, for ofile_open's files */
	char *final;
	char tmp[4096];     /* fixed storage: the signal handler unlinks it */
	char old[4096];     /* a directory being replaced is moved here at commit */
};

static struct staged staged[MAXSTAGED];
static int nstaged, hooked;
static int commit(void);

static void at_exit(int status, void *arg)
{
	(void)arg;
	/* exit() must not be called again from here: a failure ends the process itself */
	if (status == 0 && commit() == 0)
		return;
	ofile_abort_all();
	if (status == 0) {
		fflush(stderr);
		_exit(1);
	}
}

/* A new output's slot, or NULL with why in err (the caller names the path). */
static struct staged *slot_try(const char *path, char *err, size_t errlen)
{
	int i;
	if (!hooked) {
		on_exit(at_exit, NULL);
		hooked = 1;
	}
	for (i = 0; i < nstaged; i++)
		if (staged[i].state != FREE && staged[i].final && !strcmp(staged[i].final, path)) {
			snprintf(err, errlen, "named twice as an output");
			return NULL;
		}
	if (nstaged == MAXSTAGED) {
		snprintf(err, errlen, "more than %d outputs", MAXSTAGED);
		return NULL;
	}
	if (strlen(path) + 32 > sizeof staged[0].tmp) {
		snprintf(err, errlen, "path too long");
		return NULL;
	}
	staged[nstaged].final = xstrdup(path);
	staged[nstaged].dirfd = -1;
	return &staged[nstaged++];
}

static struct staged *slot(const char *path)
{
	char err[128];
	struct staged *p = slot_try(path, err, sizeof err);
	if (!p)
		die("%s: %s", path, err);
	return p;
}

/* The temporary: PATH's directory, ".NAME.tmpXXXXXX" and PATH's extension (kept when
 * KEEP_EXT). Returns the suffix length for mkstemps. */
static int tmpname(char *tmp, size_t n, const char *path, int keep_ext)
{
	const char *base = strrchr(path, '/'), *dot;
	base = base ? base + 1 : path;
	dot = keep_ext ? strrchr(base, '.') : NULL;
	if (dot == base)
		dot = NULL;
	if (!dot)
		dot = base + strlen(base);
	snprintf(tmp, n, "%.*s.%.*s.tmpXXXXXX%s", (int)(base - path), path, (int)(dot - base), base, dot);
	return (int)strlen(dot);
}

static int is_special(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

static void set_mode(int fd, mode_t full)
{
	/* mkstemp makes 0600; give the file the mode open(2) would have */
	mode_t m = umask(0);
	umask(m);
	fchmod(fd, full & ~m);
}

FILE *ofile_open(const char *path)
{
	struct staged *p;
	int fd;
	if (!path || !strcmp(path, "-"))
		return stdout;
	p = slot(path);
	if (is_special(path)) {
		p->fp = fopen(path, "w");
		if (!p->fp)
			die("%s: cannot open for writing: %s", path, strerror(errno));
		p->state = DIRECT;
		return p->fp;
	}
	tmpname(p->tmp, sizeof p->tmp, path, 0);
	fd = mkstemp(p->tmp);
	if (fd < 0)
		die("%s: cannot create: %s", path, strerror(errno));
	p->state = STAGED;
	set_mode(fd, 0666);
	p->fp = fdopen(fd, "w");
	if (!p->fp)
		die("%s: cannot open: %s", path, strerror(errno));
	return p->fp;
}

void ofile_close(FILE *fp)
{
	int i;
	for (i = 0; i < nstaged; i++)
		if (staged[i].fp == fp && staged[i].state != FREE) {
			staged[i].fp = NULL;
			fshut(fp, staged[i].final);
			return;
		}
	fshut(fp, "<stdout>");
}

const char *ofile_path_try(const char *path, char *err, size_t errlen)
{
	struct staged *p = slot_try(path, err, errlen);
	int fd;
	if (!p)
		return NULL;
	if (is_special(path)) {
		p->state = DIRECT;
		return p->final;
	}
	fd = mkstemps(p->tmp, tmpname(p->tmp, sizeof p->tmp, path, 1));
	if (fd < 0) {
		snprintf(err, errlen, "cannot create: %s", strerror(errno));
		/* the slot goes unused: a later run of the same path may take it */
		free(p->final), p->final = NULL, p->state = FREE;
		return NULL;
	}
	p->state = STAGED;
	set_mode(fd, 0666);
	close(fd);
	return p->tmp;
}

const char *ofile_path(const char *path)
{
	char err[256];
	const char *tmp = ofile_path_try(path, err, sizeof err);
	if (!tmp)
		die("%s: %s", path, err);
	return tmp;
}

void ofile_drop(const char *tmp)
{
	int i;
	for (i = 0; i < nstaged; i++)
		if (staged[i].state == STAGED && (tmp == staged[i].tmp || !strcmp(tmp, staged[i].tmp))) {
			staged[i].state = FREE;
			unlink(staged[i].tmp);
			return;
		}
}

/* Empties a flat directory and removes it, with async-signal-safe calls only. */
static void remove_flat(int dirfd, const char *path)
{
	static char buf[8192];
	long n;
	if (dirfd >= 0) {
		for (;;) {
			lseek(dirfd, 0, SEEK_SET);
			int removed = 0;
			while ((n = syscall(SYS_getdents64, dirfd, buf, sizeof buf)) > 0)
				for (long off = 0; off < n;) {
					struct linux_dirent64 {
						unsigned long long ino;
						long long off;
						unsigned short reclen;
						unsigned char type;
						char name[];
					} *d = (void *)(buf + off);
					if (strcmp(d->name, ".") && strcmp(d->name, "..") && unlinkat(dirfd, d->name, 0) == 0)
						removed++;
					off += d->reclen;
				}
			if (!removed)
				break;
		}
	}
	rmdir(path);
}

/* An existing directory may be replaced when empty or holding MARKER, and flat. */
static void check_replaceable(const char *path, const char *marker)
{
	DIR *d = opendir(path);
	struct dirent *e;
	int entries = 0, has_marker = 0, sub = 0;
	if (!d)
		die("%s: exists and cannot be read: %s", path, strerror(errno));
	while ((e = readdir(d))) {
		struct stat st;
		if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
			continue;
		entries++;
		has_marker |= marker && !strcmp(e->d_name, marker);
		if (fstatat(dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISDIR(st.st_mode))
			sub = 1;
	}
	closedir(d);
	if (entries && (!has_marker || sub))
		die("%s: is a directory holding other files (no %s of an earlier run): not replaced", path,
		    marker ? marker : "output");
}

const char *ofile_dir(const char *path, const char *marker)
{
	struct staged *p = slot(path);
	struct stat st;
	if (stat(path, &st) == 0) {
		if (!S_ISDIR(st.st_mode))
			die("%s: exists and is not a directory", path);
		check_replaceable(path, marker);
	}
	tmpname(p->tmp, sizeof p->tmp, path, 0);
	if (!mkdtemp(p->tmp))
		die("%s: cannot create: %s", path, strerror(errno));
	p->is_dir = 1;
	p->state = STAGED;
	{
		mode_t m = umask(0);
		umask(m);
		chmod(p->tmp, 0777 & ~m);
	}
	p->dirfd = open(p->tmp, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (p->dirfd < 0)
		die("%s: cannot open: %s", p->tmp, strerror(errno));
	return p->tmp;
}

static int commit_one(struct staged *p)
{
	struct stat st;
	if (p->is_dir && stat(p->final, &st) == 0 && S_ISDIR(st.st_mode)) {
		/* a directory cannot be renamed over a non-empty one: move the old aside */
		size_t n = strlen(p->tmp);     /* slot() left room for the suffix */
		memcpy(p->old, p->tmp, n);
		memcpy(p->old + n, ".oldXXXXXX", 11);
		if (!mkdtemp(p->old) || rename(p->final, p->old) != 0) {
			warn("%s: cannot move the earlier directory aside: %s", p->final, strerror(errno));
			rmdir(p->old);
			p->old[0] = 0;
			return -1;
		}
	}
	if (rename(p->tmp, p->final) != 0) {
		warn("%s: cannot rename the temporary into place: %s", p->final, strerror(errno));
		return -1;
	}
	p->state = FREE;
	if (p->old[0]) {
		int fd = open(p->old, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
		remove_flat(fd, p->old);
		if (fd >= 0)
			close(fd);
		p->old[0] = 0;
	}
	return 0;
}

/* Renames everything staged; -1 after a message when something could not be. */
static int commit(void)
{
	sigset_t all, prev;
	int i, rc = 0;
	for (i = 0; i < nstaged; i++)
		if (staged[i].state != FREE && staged[i].fp) {
			FILE *fp = staged[i].fp;
			staged[i].fp = NULL;
			if (fflush(fp) || ferror(fp) | fclose(fp)) {
				warn("%s: write error: %s", staged[i].final, errno ? strerror(errno) : "I/O error");
				return -1;
			}
		}
	/* every rename is checked before the first is made: a later one failing would
	 * leave the earlier outputs in place beside a missing one */
	for (i = 0; i < nstaged; i++) {
		struct staged *p = &staged[i];
		struct stat st;
		if (p->state != STAGED || stat(p->final, &st) != 0)
			continue;
		if (p->is_dir != !!S_ISDIR(st.st_mode)) {
			warn("%s: %s", p->final, p->is_dir ? "exists and is not a directory" : "is a directory");
			return -1;
		}
	}
	/* a signal between two renames would leave some outputs new and some old */
	sigfillset(&all);
	sigprocmask(SIG_BLOCK, &all, &prev);
	for (i = 0; i < nstaged; i++) {
		struct staged *p = &staged[i];
		if (p->state == STAGED && rc == 0)
			rc = commit_one(p);
		if (p->state == STAGED)
			continue;       /* left for ofile_abort_all */
		p->state = FREE;
		if (p->dirfd >= 0)
			close(p->dirfd);
		p->dirfd = -1;
	}
	if (rc == 0)
		nstaged = 0;
	sigprocmask(SIG_SETMASK, &prev, NULL);
	return rc;
}

void ofile_commit_all(void)
{
	if (commit() < 0)
		die("the outputs were not put in place");
}

void ofile_abort_all(void)
{
	int i;
	for (i = 0; i < nstaged; i++)
		if (staged[i].state == STAGED) {
			staged[i].state = FREE;
			if (staged[i].is_dir)
				remove_flat(staged[i].dirfd, staged[i].tmp);
			else
				unlink(staged[i].tmp);
		}
}

static void on_signal(int sig)
{
	ofile_abort_all();
	signal(sig, SIG_DFL);
	raise(sig);
}

/* Every signal whose default action ends the process, less SIGPIPE (ignored: write
 * errors are handled where they happen) and those that cannot be caught. */
static const int fatal[] = {SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM,
                            SIGPROF, SIGXCPU, SIGXFSZ, SIGIO, SIGSYS, SIGABRT};

void signals_init(void)
{
	struct sigaction sa;
	size_t i;
	signal(SIGPIPE, SIG_IGN);
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigfillset(&sa.sa_mask);   /* a second signal waits until the first is handled */
	for (i = 0; i < sizeof fatal / sizeof *fatal; i++) {
		struct sigaction old;
		/* a signal ignored on entry stays ignored (nohup, a shell's background job) */
		if (sigaction(fatal[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
			continue;
		sigaction(fatal[i], &sa, NULL);
	}
}
