/* field_link.c: see field_link.h. Signals are read from a signalfd polled beside the
 * device, so a held signal is taken within one wait, never inside a write. */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdarg.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/signalfd.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "field_link.h"
#include "field_protocol.h"
#include "util.h"

/* The link's message into l->err; returns -1. */
static int link_errf(struct field_link *l, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int link_errf(struct field_link *l, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(l->err, sizeof l->err, fmt, ap);
	va_end(ap);
	return -1;
}

static sigset_t held;
static pthread_t main_thread;
static int sig_fd = -1;
static struct field_link *the_link;
static int child_pid;
static int stop_done, stop_result;
/* the frame being written: a crash or the zeroing path finishes it first, so a zero
 * frame is never spliced into it */
static unsigned char inflight[32];
static volatile int inflight_off, inflight_len;

/* The signals whose default is to end the process and that can wait for a checkpoint. */
static const int async_sigs[] = {SIGHUP, SIGINT, SIGQUIT, SIGUSR1, SIGUSR2, SIGPIPE, SIGALRM, SIGTERM, SIGSTKFLT,
                                 SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF, SIGIO, SIGPWR};
/* The stop signals a terminal sends: the run zeroes, then stops, and cannot resume. */
static const int stop_sigs[] = {SIGTSTP, SIGTTIN, SIGTTOU};
/* Those that cannot wait: the process is failing where it stands. */
static const int sync_sigs[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP, SIGSYS, SIGABRT};

long long link_now_ns(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return t.tv_sec * 1000000000LL + t.tv_nsec;
}

static double now_ms(void) { return link_now_ns() / 1e6; }

/* Async-signal-safe: plain write(2), at most timeout_ms waiting for room. */
static int write_all(int fd, const unsigned char *p, int n, int timeout_ms)
{
	while (n > 0) {
		struct pollfd pf = {fd, POLLOUT, 0};
		ssize_t k;
		if (poll(&pf, 1, timeout_ms) == 0)
			return errno = ETIMEDOUT, -1;
		k = write(fd, p, (size_t)n);
		if (k < 0) {
			if (errno == EINTR || errno == EAGAIN)
				continue;
			return -1;
		}
		p += k, n -= (int)k;
	}
	return 0;
}

static void finish_inflight(int fd)
{
	if (inflight_off < inflight_len && write_all(fd, inflight + inflight_off, inflight_len - inflight_off, 100) == 0)
		inflight_off = inflight_len;
}

static void on_crash(int sig)
{
	struct field_link *l = the_link;
	unsigned char f[16], off = 0;
	int n;
	if (l && l->fd >= 0 && !stop_done) {
		finish_inflight(l->fd);
		n = fp_frame(f, l->seq++, FIELD_ZERO, NULL, 0);
		write_all(l->fd, f, n, 100);
		n = fp_frame(f, l->seq++, FIELD_PROJECTOR, &off, 1);
		write_all(l->fd, f, n, 100);
	}
	if (child_pid > 0)
		kill(-child_pid, SIGKILL);
	_exit(128 + sig);
}

/* A thread a library started before the signals were held (OpenBLAS's pool) may
 * take a process signal: it hands it to the main thread, where it waits its turn. */
static void forward(int sig) { pthread_kill(main_thread, sig); }

static void at_exit(void)
{
	/* a projector command still running when the run fails goes with it */
	if (child_pid > 0)
		kill(-child_pid, SIGKILL);
	if (the_link && link_safe_stop(the_link) < 0)
		warn("%s: the zero frames were not confirmed (5 tries): the controller's watchdog is the last guard; "
		     "check that the magnets and the UV are off", the_link->name);
}

int link_hold_signals(char *err, size_t errlen)
{
	struct sigaction sa;
	size_t i;
	sigemptyset(&held);
	for (i = 0; i < sizeof async_sigs / sizeof *async_sigs; i++) {
		/* a signal ignored at start (nohup) stays ignored */
		if (sigaction(async_sigs[i], NULL, &sa) == 0 && sa.sa_handler != SIG_IGN)
			sigaddset(&held, async_sigs[i]);
	}
	for (i = 0; i < sizeof stop_sigs / sizeof *stop_sigs; i++)
		if (sigaction(stop_sigs[i], NULL, &sa) == 0 && sa.sa_handler != SIG_IGN)
			sigaddset(&held, stop_sigs[i]);
	for (i = SIGRTMIN; (int)i <= SIGRTMAX; i++)
		if (sigaction((int)i, NULL, &sa) == 0 && sa.sa_handler != SIG_IGN)
			sigaddset(&held, (int)i);
	main_thread = pthread_self();
	sigprocmask(SIG_BLOCK, &held, NULL);
	sig_fd = signalfd(-1, &held, SFD_CLOEXEC | SFD_NONBLOCK);
	ERRF_UNLESS(sig_fd >= 0, "signalfd: %s", strerror(errno));
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = forward;
	sigfillset(&sa.sa_mask);
	sa.sa_flags = SA_RESTART;
	for (i = 1; (int)i < NSIG; i++)
		if (sigismember(&held, (int)i))
			sigaction((int)i, &sa, NULL);
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_crash;
	sigfillset(&sa.sa_mask);
	for (i = 0; i < sizeof sync_sigs / sizeof *sync_sigs; i++)
		sigaction(sync_sigs[i], &sa, NULL);
	atexit(at_exit);
	return 0;
}

const sigset_t *link_held_signals(void) { return &held; }

void link_child(int pid) { child_pid = pid; }

static void link_init(struct field_link *l, int fd, const char *name)
{
	memset(l, 0, sizeof *l);
	l->fd = fd;
	l->name = name;
	l->ack_timeout_ms = 100;
	acks_init(&l->acks);
	the_link = l;
}

/* Every flag an Uno's line needs, whatever an earlier program left on the port: 8N1,
 * no flow control in either direction, no echo or line editing, modem lines ignored
 * (CLOCAL), DTR dropped on close (HUPCL, which also resets the board). */
static void line_settings(struct termios *t, speed_t sp)
{
	memset(t, 0, sizeof *t);
	t->c_cflag = CS8 | CREAD | CLOCAL | HUPCL;
	t->c_cc[VMIN] = 0, t->c_cc[VTIME] = 0;
	cfsetispeed(t, sp);
	cfsetospeed(t, sp);
}

#define LINE_CFLAGS (CSIZE | CSTOPB | PARENB | PARODD | CRTSCTS | CLOCAL | HUPCL | CREAD)
#define LINE_IFLAGS (IXON | IXOFF | IXANY | INPCK | ISTRIP | ICRNL | INLCR | IGNCR | BRKINT | PARMRK)

/* The line set raw at sp, and read back to check that it took. */
static int line_raw(struct field_link *l, int fd, const char *dev, long baud, speed_t sp)
{
	struct termios tio, got;
	if (tcgetattr(fd, &got) < 0)
		return link_errf(l, "%s: not a serial line: %s", dev, strerror(errno));
	ioctl(fd, TIOCEXCL);
	line_settings(&tio, sp);
	if (tcsetattr(fd, TCSANOW, &tio) < 0 || tcgetattr(fd, &got) < 0)
		return link_errf(l, "%s: cannot set the line to 8N1 without flow control: %s", dev, strerror(errno));
	/* tcsetattr succeeds when any one change took: read back what the line holds */
	if ((got.c_cflag & LINE_CFLAGS) != (tio.c_cflag & LINE_CFLAGS) || (got.c_iflag & LINE_IFLAGS) ||
	    (got.c_lflag & (ICANON | ECHO | ISIG | IEXTEN)) || (got.c_oflag & OPOST) ||
	    cfgetospeed(&got) != sp || cfgetispeed(&got) != sp)
		return link_errf(l, "%s: the line did not take 8N1 at %ld baud without flow control (cflag 0%o, iflag 0%o "
		                 "read back)", dev, baud, (unsigned)got.c_cflag, (unsigned)got.c_iflag);
	return 0;
}

int link_open_device(struct field_link *l, const char *dev, long baud, double ack_timeout_ms, int tracking)
{
	speed_t sp = baud == 9600 ? B9600 : baud == 19200 ? B19200 : baud == 38400 ? B38400 : baud == 57600 ? B57600
	           : baud == 115200 ? B115200 : B230400;
	int fd;
	memset(l, 0, sizeof *l);
	l->fd = -1;
	if ((fd = open(dev, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC)) < 0)
		return link_errf(l, "%s: cannot open: %s", dev, strerror(errno));
	/* one run drives one controller: a second is refused before it sends a byte */
	if (flock(fd, LOCK_EX | LOCK_NB) < 0) {
		close(fd);
		return link_errf(l, "%s: in use by another run (locked): one controller takes one host", dev);
	}
	if (line_raw(l, fd, dev, baud, sp) < 0) {
		close(fd);
		return -1;
	}
	/* what the line held before this run is not an answer to it */
	tcflush(fd, TCIFLUSH);
	link_init(l, fd, dev);
	l->tracking = tracking;
	l->ack_timeout_ms = ack_timeout_ms;
	return 0;
}

void link_open_stdout(struct field_link *l) { link_init(l, STDOUT_FILENO, "<stdout>"); }

/* A held signal taken: zeroed, then the signal's own end (128 + sig) deferred to
 * here; a stop signal stops the process zeroed and returns -1 when it continues. */
static int take_signal(struct field_link *l, int sig)
{
	int stop = sig == SIGTSTP || sig == SIGTTIN || sig == SIGTTOU;
	if (child_pid > 0)
		kill(-child_pid, SIGTERM);
	if (stop) {
		/* stopped as asked, but only with everything off; a field plan cannot take up
		 * a pass in the middle, so a resumed run ends */
		if (link_safe_stop(l) < 0)
			warn("%s: the zero frames were not confirmed: check that the magnets and the UV are off", strsignal(sig));
		else
			warn("%s: the magnets are zeroed and the UV is off; the run ends when continued", strsignal(sig));
		kill(getpid(), SIGSTOP);
		return link_errf(l, "%s: continued after %s: a pass cannot resume in the middle; start the run again",
		                 l->name, strsignal(sig));
	}
	if (link_safe_stop(l) == 0)
		warn("%s: the magnets are zeroed and the UV is off", strsignal(sig));
	else
		warn("%s: the zero frames were not confirmed: check that the magnets and the UV are off", strsignal(sig));
	the_link = NULL;
	_exit(128 + sig);
}

static int check_signals(struct field_link *l)
{
	struct signalfd_siginfo si;
	if (sig_fd >= 0 && read(sig_fd, &si, sizeof si) == (ssize_t)sizeof si)
		return take_signal(l, (int)si.ssi_signo);
	return 0;
}

static void read_answers(struct field_link *l)
{
	unsigned char b[256];
	ssize_t k;
	while ((k = read(l->fd, b, sizeof b)) > 0)
		acks_feed(&l->acks, b, (int)k);
}

static int put(struct field_link *l, const unsigned char *f, int n)
{
	long long since = link_now_ns();
	memcpy(inflight, f, (size_t)n);
	inflight_off = 0, inflight_len = n;
	while (inflight_off < inflight_len) {
		struct pollfd pf[2] = {{l->fd, POLLOUT, 0}, {sig_fd, POLLIN, 0}};
		ssize_t k;
		poll(pf, sig_fd >= 0 ? 2 : 1, 50);
		if (check_signals(l) < 0)
			return -1;
		if (!(pf[0].revents & (POLLOUT | POLLERR | POLLHUP))) {
			if (l->tracking && link_now_ns() - since > l->ack_timeout_ms * 1e6)
				return link_errf(l, "%s: the device took no data for %g ms", l->name, l->ack_timeout_ms);
			continue;
		}
		k = write(l->fd, inflight + inflight_off, (size_t)(inflight_len - inflight_off));
		if (k < 0) {
			if (errno == EINTR || errno == EAGAIN)
				continue;
			inflight_len = 0;
			/* a stream that failed takes no zero frames either; a closed pipe is quiet */
			if (l->fd == STDOUT_FILENO)
				the_link = NULL;
			l->broken_pipe = errno == EPIPE;
			return link_errf(l, "%s: write error: %s", l->name, strerror(errno));
		}
		inflight_off += (int)k;
	}
	return 0;
}

int link_send(struct field_link *l, int cmd, const unsigned char *pay, int len)
{
	unsigned char f[32];
	if (l->tracking)
		acks_sent(&l->acks, l->seq, now_ms());
	return put(l, f, fp_frame(f, l->seq++, cmd, pay, len));
}

int link_set(struct field_link *l, const short mA[5])
{
	int m;
	for (m = 0; m < 5; m++)
		l->last_set_mA[m] = mA[m];
	for (m = 0; m < 5; m++)
		l->last_set[2 * m] = (unsigned char)(mA[m] & 0xff), l->last_set[2 * m + 1] = (unsigned char)((unsigned short)mA[m] >> 8);
	return link_send(l, FIELD_SET, l->last_set, 10);
}

int link_hold(struct field_link *l) { return link_send(l, FIELD_SET, l->last_set, 10); }

/* Waits at most timeout_ms for the controller's count-th message of a kind
 * (*counter: acks.announced or acks.calibrated), reading answers and signals:
 * 0, 1 when the time ran out, -1 when a signal ended the wait. */
static int await_message(struct field_link *l, const int *counter, int count, double timeout_ms)
{
	long long end = link_now_ns() + (long long)(timeout_ms * 1e6);
	while (*counter < count) {
		struct pollfd pf[2] = {{l->fd, POLLIN, 0}, {sig_fd, POLLIN, 0}};
		if (link_now_ns() >= end)
			return 1;
		poll(pf, 2, 10);
		if (check_signals(l) < 0)
			return -1;
		read_answers(l);
	}
	return 0;
}

/* A controller that refuses as disarmed has tripped: its outputs are off and only a
 * new handshake arms it again, which a run never sends. Ask it why, and end. */
static int disarmed(struct field_link *l)
{
	unsigned char f[8];
	int n = l->acks.announced, got;
	if (put(l, f, fp_frame(f, l->seq++, FIELD_IDENTIFY, NULL, 0)) < 0 ||
	    (got = await_message(l, &l->acks.announced, n + 1, l->ack_timeout_ms)) < 0)
		return -1;
	if (got)
		return link_errf(l, "%s: the controller refused frames as %s, and did not say why", l->name,
		                 fp_status_name(l->acks.last_refusal));
	return link_errf(l, "%s: the controller %s: %s; its outputs are off until a new run arms it", l->name,
	                 l->acks.last_refusal == FIELD_BUSY ? "was busy calibrating" : "has tripped",
	                 fp_trip_name(l->acks.an.trip));
}

/* The controller's answers so far: a refusal as disarmed or busy, ten refusals in
 * a row, or a frame not answered in time end the run. */
static int check_answers(struct field_link *l)
{
	double age;
	int s = 0;
	read_answers(l);
	if (l->acks.refused_as[FIELD_DISARMED] || l->acks.refused_as[FIELD_BUSY])
		return disarmed(l);
	if (l->acks.refused_run >= 10)
		return link_errf(l, "%s: %d frames in a row refused by the controller (the last: %s)%s", l->name,
		                 l->acks.refused_run, fp_status_name(l->acks.last_refusal),
		                 l->acks.last_refusal == FIELD_BADCRC ? ": the link is corrupting commands" : "");
	age = acks_oldest(&l->acks, now_ms(), &s);
	if (age > l->ack_timeout_ms)
		return link_errf(l, "%s: frame %d not acknowledged within %g ms: the controller is not answering", l->name,
		                 s, l->ack_timeout_ms);
	return 0;
}

int link_wait(struct field_link *l, long long deadline_ns)
{
	for (;;) {
		long long now;
		if (check_signals(l) < 0 || (l->tracking && check_answers(l) < 0))
			return -1;
		now = link_now_ns();
		if (now >= deadline_ns) {
			/* a host that froze (SIGSTOP, a swapped-out page, a debugger) does not catch
			 * up: its controller may have tripped meanwhile, and the schedule is lost */
			if (deadline_ns && l->late_bound_ms > 0 && (now - deadline_ns) / 1e6 > l->late_bound_ms)
				return link_errf(l, "%s: frame %ld was %.0f ms late (bound %g ms): the host stalled; the run is "
				                 "stopped", l->name, l->acks.sent, (now - deadline_ns) / 1e6, l->late_bound_ms);
			return 0;
		}
		/* an absolute sleep keeps the schedule to the timer's precision; answers and
		 * held signals wait in their descriptors, looked at every 10 ms at least */
		{
			long long until = deadline_ns < now + 10000000LL ? deadline_ns : now + 10000000LL;
			struct timespec ts = {until / 1000000000LL, until % 1000000000LL};
			clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
		}
	}
}

const struct field_announce *link_announce(struct field_link *l, double timeout_ms)
{
	long long end = link_now_ns() + (long long)(timeout_ms * 1e6), next = 0;
	while (!l->acks.announced) {
		struct pollfd pf[2] = {{l->fd, POLLIN, 0}, {sig_fd, POLLIN, 0}};
		long long now = link_now_ns();
		if (now >= end) {
			link_errf(l, "%s: no announcement from the controller within %g ms: not a field controller, or "
			          "firmware older than protocol %d", l->name, timeout_ms, FIELD_PROTOCOL_VERSION);
			return NULL;
		}
		if (now >= next) {
			unsigned char f[8];
			/* bytes a booting board's bootloader swallows are asked again */
			if (put(l, f, fp_frame(f, l->seq++, FIELD_IDENTIFY, NULL, 0)) < 0)
				return NULL;
			next = now + 250000000LL;
		}
		poll(pf, 2, 10);
		if (check_signals(l) < 0)
			return NULL;
		read_answers(l);
	}
	return &l->acks.an;
}

int link_safe_stop(struct field_link *l)
{
	int tries, s;
	if (stop_done)
		return stop_result;
	stop_done = 1, stop_result = 0;
	if (l->fd < 0)
		return 0;
	finish_inflight(l->fd);
	for (tries = 0; tries < 5; tries++) {
		unsigned char f[16], off = 0, z = l->seq;
		long long end;
		int n, bad;
		if (l->tracking)
			acks_sent(&l->acks, z, now_ms()), acks_sent(&l->acks, (unsigned char)(z + 1), now_ms());
		n = fp_frame(f, l->seq++, FIELD_ZERO, NULL, 0);
		bad = write_all(l->fd, f, n, 100) < 0;
		n = fp_frame(f, l->seq++, FIELD_PROJECTOR, &off, 1);
		bad |= write_all(l->fd, f, n, 100) < 0;
		if (!l->tracking)
			return stop_result = bad ? -1 : 0;
		end = link_now_ns() + (long long)(l->ack_timeout_ms * 1e6);
		while (acks_oldest(&l->acks, now_ms(), &s) >= 0 && link_now_ns() < end) {
			struct pollfd pf = {l->fd, POLLIN, 0};
			poll(&pf, 1, 1);
			read_answers(l);
		}
		if (l->acks.status[z] == FIELD_OK && l->acks.status[(unsigned char)(z + 1)] == FIELD_OK)
			return 0;
	}
	return stop_result = -1;
}

/* Sends one frame and waits for its own answer: its status (FIELD_OK when taken),
 * or -1 when it went unanswered or a signal ended the wait. */
static int send_confirmed(struct field_link *l, int cmd)
{
	unsigned char f[8], z = l->seq;
	long long end = link_now_ns() + (long long)(l->ack_timeout_ms * 1e6);
	int s;
	acks_sent(&l->acks, z, now_ms());
	if (put(l, f, fp_frame(f, l->seq++, cmd, NULL, 0)) < 0)
		return -1;
	while (acks_oldest(&l->acks, now_ms(), &s) >= 0) {
		struct pollfd pf[2] = {{l->fd, POLLIN, 0}, {sig_fd, POLLIN, 0}};
		if (link_now_ns() >= end)
			return link_errf(l, "%s: frame %d not acknowledged within %g ms: the controller is not answering",
			                 l->name, z, l->ack_timeout_ms);
		poll(pf, 2, 10);
		if (check_signals(l) < 0)
			return -1;
		read_answers(l);
	}
	return l->acks.status[z];
}

int link_arm(struct field_link *l)
{
	unsigned char f[8];
	int st;
	if (!l->tracking)
		return put(l, f, fp_frame(f, l->seq++, FIELD_ARM, NULL, 0));
	if ((st = send_confirmed(l, FIELD_ARM)) < 0)
		return -1;
	if (st != FIELD_OK)
		return link_errf(l, "%s: the controller refused to arm (%s)", l->name, fp_status_name(st));
	return 0;
}

const struct field_calibration *link_calibrate(struct field_link *l, double timeout_ms)
{
	int n = l->acks.calibrated, st = send_confirmed(l, FIELD_CALIBRATE), got;
	if (st < 0)
		return NULL;
	if (st != FIELD_OK) {
		link_errf(l, "%s: the controller refused to calibrate (%s)", l->name, fp_status_name(st));
		return NULL;
	}
	if ((got = await_message(l, &l->acks.calibrated, n + 1, timeout_ms)) < 0)
		return NULL;
	if (got) {
		link_errf(l, "%s: no calibration from the controller within %g ms", l->name, timeout_ms);
		return NULL;
	}
	return &l->acks.cal;
}
