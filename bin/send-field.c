/* send-field: runs a field plan: time-sampled currents for the five magnets, framed
 * as formats/field-protocol.md, to a serial device or (--dry-run) standard output;
 * --decode turns such a stream back into a table. Every way out zeroes the magnets. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "afs_io.h"
#include "args.h"
#include "field_acks.h"
#include "field_protocol.h"
#include "magnet.h"
#include "field_schedule.h"
#include "util.h"

enum { O_RATE = 256, O_IMAX, O_DRY, O_DEVICE, O_BAUD, O_DECODE, O_PROJECTOR, O_REALTIME, O_RCTAU, O_ACKTO, O_NOACK };
enum { CMD_SET = FIELD_SET, CMD_ZERO = FIELD_ZERO, CMD_PROJECTOR = FIELD_PROJECTOR };

static int out_fd = -1;
static const char *out_name = "<stdout>";
static unsigned char seq;
static volatile sig_atomic_t safe_sent;   /* nothing but zero frames since the last */
static struct field_acks acks;
static int tracking;                     /* a device that answers */
static double ack_timeout = 100;

static double now_ms(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static int frame(unsigned char *f, int cmd, const unsigned char *pay, int len)
{
	if (tracking)
		acks_sent(&acks, seq, now_ms());
	return fp_frame(f, seq++, cmd, pay, len);
}

/* Async-signal-safe: plain write(2) of fixed frames. */
static void send_safe_state(void)
{
	unsigned char f[16], off = 0;
	int n;
	if (out_fd < 0 || safe_sent)
		return;
	safe_sent = 1;
	n = frame(f, CMD_ZERO, NULL, 0);
	if (write(out_fd, f, (size_t)n) < 0)
		return;
	n = frame(f, CMD_PROJECTOR, &off, 1);
	if (write(out_fd, f, (size_t)n) < 0)
		return;
}

/* Reads what the controller has answered, waiting at most wait_ms for the first
 * byte; a controller that stops answering, or refuses frame after frame, ends the
 * run with the magnets zeroed. */
static void read_acks(int wait_ms)
{
	struct pollfd pf = {out_fd, POLLIN, 0};
	unsigned char b[256];
	double age;
	int s = 0;
	while (poll(&pf, 1, wait_ms) > 0) {
		ssize_t k = read(out_fd, b, sizeof b);
		if (k <= 0)
			break;
		acks_feed(&acks, b, (int)k);
		wait_ms = 0;
	}
	if (acks.refused_run >= 10) {
		send_safe_state();
		die("%s: %d frames in a row refused by the controller (checksum errors): the link is "
		    "corrupting commands", out_name, acks.refused_run);
	}
	age = acks_oldest(&acks, now_ms(), &s);
	if (age > ack_timeout) {
		send_safe_state();
		die("%s: frame %d not acknowledged within %g ms: the controller is not answering",
		    out_name, s, ack_timeout);
	}
}

static void on_signal(int sig)
{
	send_safe_state();
	out_fd = -1;
	_exit(128 + sig);
}

static void put(const unsigned char *f, int n)
{
	while (n > 0) {
		ssize_t k = write(out_fd, f, (size_t)n);
		if (k < 0) {
			if (errno == EINTR)
				continue;
			/* a lost device or a closed pipe: try to leave the magnets at zero */
			int e = errno;
			send_safe_state();
			out_fd = -1;
			errno = e;
			die_io(out_name, "write error");
		}
		f += k, n -= (int)k;
	}
	safe_sent = 0;
}

static int decode(void)
{
	unsigned char h[4], pay[256], crc;
	long t = 0;
	printf("seq\tcmd\tm0_mA\tm1_mA\tm2_mA\tm3_mA\tm4_mA\n");
	while (fread(h, 1, 1, stdin) == 1) {
		if (h[0] != 0xA5)
			die("<stdin>: byte %ld: expected the sync byte 0xA5", t);
		efread(h + 1, 1, 3, stdin, "<stdin>");
		efread(pay, 1, h[3], stdin, "<stdin>");
		efread(&crc, 1, 1, stdin, "<stdin>");
		{
			unsigned char b[260];
			memcpy(b, h + 1, 3);
			memcpy(b + 3, pay, h[3]);
			if (fp_crc8(b, 3 + h[3]) != crc)
				die("<stdin>: frame %u: checksum mismatch", h[1]);
		}
		if (h[2] == CMD_SET && h[3] == 10) {
			int m;
			printf("%u\tset", h[1]);
			for (m = 0; m < 5; m++)
				printf("\t%d", (int16_t)(pay[2 * m] | pay[2 * m + 1] << 8));
			putchar('\n');
		} else if (h[2] == CMD_ZERO) {
			printf("%u\tzero\t0\t0\t0\t0\t0\n", h[1]);
		} else if (h[2] == CMD_PROJECTOR) {
			printf("%u\tprojector-%s\t\t\t\t\t\n", h[1], h[3] && pay[0] ? "on" : "off");
		} else {
			die("<stdin>: frame %u: unknown command %u", h[1], h[2]);
		}
		t += 5 + h[3];
	}
	fshut(stdout, "<stdout>");
	return EXIT_OK;
}

static void open_device(const char *dev, long baud)
{
	struct termios tio;
	speed_t sp = baud == 9600 ? B9600 : baud == 19200 ? B19200 : baud == 38400 ? B38400 : baud == 57600 ? B57600
	           : baud == 115200 ? B115200 : B230400;
	out_fd = open(dev, O_RDWR | O_NOCTTY);
	if (out_fd < 0)
		die("%s: cannot open: %s", dev, strerror(errno));
	if (tcgetattr(out_fd, &tio) == 0) {
		cfmakeraw(&tio);
		cfsetispeed(&tio, sp);
		cfsetospeed(&tio, sp);
		tcsetattr(out_fd, TCSANOW, &tio);
	}
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"rate", required_argument, 0, O_RATE}, {"imax", required_argument, 0, O_IMAX},
		{"dry-run", no_argument, 0, O_DRY}, {"device", required_argument, 0, O_DEVICE},
		{"baud", required_argument, 0, O_BAUD}, {"decode", no_argument, 0, O_DECODE},
		{"projector", required_argument, 0, O_PROJECTOR}, {"realtime", no_argument, 0, O_REALTIME},
		{"rc-tau", required_argument, 0, O_RCTAU}, {"ack-timeout", required_argument, 0, O_ACKTO},
		{"no-ack", no_argument, 0, O_NOACK}, {0}};
	const char *device = NULL, *projector = NULL;
	double rate = 100, imax = 0.7, rctau = 0, *plan, *coef, prev[NMAG] = {0};
	long baud = 115200;
	int c, dry = 0, realtime = 0, p, m, np, clamped = 0, noack = 0;
	struct afs_reader r;
	struct afs_frame f, cf;
	struct field_fit fit;
	struct timespec next;
	size_t n;
	char err[256];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_RATE: rate = parse_double(optarg, "--rate"); break;
		case O_IMAX: imax = parse_double(optarg, "--imax"); break;
		case O_DRY: dry = 1; break;
		case O_DEVICE: device = optarg; break;
		case O_BAUD:
			baud = parse_long(optarg, 9600, 230400, "--baud");
			if (baud != 9600 && baud != 19200 && baud != 38400 && baud != 57600 && baud != 115200 && baud != 230400)
				usage_die("--baud must be 9600, 19200, 38400, 57600, 115200 or 230400");
			break;
		case O_DECODE: return decode();
		case O_PROJECTOR: projector = optarg; break;
		case O_REALTIME: realtime = 1; break;
		case O_RCTAU: rctau = parse_double(optarg, "--rc-tau"); break;
		case O_ACKTO: ack_timeout = parse_double(optarg, "--ack-timeout"); break;
		case O_NOACK: noack = 1; break;
		default: args_common(c, NULL);
		}
	}
	if (dry == !!device)
		usage_die("give --dry-run (commands to standard output) or --device PATH");
	if (dry && isatty(STDOUT_FILENO))
		usage_die("standard output is a terminal: send --dry-run's binary commands into a file or a pipe");
	if (!(rate >= 1 && rate <= 2000) || !(imax > 0 && imax <= 5) || rctau < 0 || !(ack_timeout >= 10))
		usage_die("--rate in [1, 2000] Hz, --imax in (0, 5] A, --rc-tau >= 0, --ack-timeout >= 10 ms");
	if (argc - optind > 1)
		usage_die("one plan at most");
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	eafs_next(&r, &f, "field-plan");
	if (f.axis[1].count != PLAN_CHANNELS)
		afs_die(&r, "%lld channels, a plan has %d", (long long)f.axis[1].count, PLAN_CHANNELS);
	plan = eafs_read_all_f64(&r, &f, &n);
	np = (int)f.axis[0].count;
	for (p = 0; p < np; p++) {
		struct pass ps;
		if (pass_from_row(plan + (size_t)p * PLAN_CHANNELS, &ps, err, sizeof err) < 0)
			afs_die(&r, "pass %d: %s", p + 1, err);
	}
	eafs_next(&r, &cf, "table");
	if (cf.axis[0].count != NMAG || cf.axis[1].count != NPOLY)
		afs_die(&r, "the current polynomials must be %d x %d", NMAG, NPOLY);
	coef = eafs_read_all_f64(&r, &cf, &n);
	for (m = 0; m < NMAG * NPOLY; m++)
		fit.coef[m / NPOLY][m % NPOLY] = coef[m];
	fit.scale = 1, fit.imax = imax;

	/* from here on the magnets may carry current: every exit zeroes them */
	acks_init(&acks);
	if (device)
		open_device(device, baud), out_name = device, tracking = !noack;
	else
		out_fd = STDOUT_FILENO;
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	signal(SIGHUP, on_signal);
	atexit(send_safe_state);
	clock_gettime(CLOCK_MONOTONIC, &next);
	for (p = 0; p < np; p++) {
		struct pass ps;
		long k, nk;
		unsigned char fr[32], on = 1;
		pass_from_row(plan + (size_t)p * PLAN_CHANNELS, &ps, err, sizeof err);
		nk = lround((ps.align_s + ps.cure_s) * rate);
		if (projector && ps.kind != SCHED_RESET) {
			char cmd[4096];
			const char *mk = afs_meta_get(&f, "masks");
			snprintf(cmd, sizeof cmd, "%s %d %s", projector, p, mk ? mk : "white");
			if (system(cmd) != 0)
				die("projector command failed for pass %d: %s", p + 1, cmd);
		}
		for (k = 0; k < nk; k++) {
			double t = k / rate, B[3], len, cur[NMAG], d[3];
			unsigned char pay[10];
			if (k == lround(ps.align_s * rate) && ps.cure_s > 0)
				put(fr, frame(fr, CMD_PROJECTOR, &on, 1));
			schedule_field(&ps, t, B);
			len = sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]);
			if (len > 0) {
				d[0] = B[0] / len, d[1] = B[1] / len, d[2] = B[2] / len;
				field_currents(&fit, d, cur);
			} else {
				memset(cur, 0, sizeof cur);
			}
			for (m = 0; m < NMAG; m++) {
				/* the first-order RC filter lags: lead it by tau dI/dt */
				double want = cur[m] * len, cmd = want + rctau * (want - prev[m]) * rate;
				int16_t mA;
				prev[m] = want;
				if (fabs(cmd) > imax) {
					/* over by less than the protocol's 1 mA is the fit's rounding */
					if (fabs(cmd) > imax + 5e-4 && !clamped++)
						warn("pass %d: %.0f mA asked of magnet %d, clamped to %.0f mA", p + 1,
						     fabs(cmd) * 1e3, m, imax * 1e3);
					cmd = cmd > 0 ? imax : -imax;
				}
				mA = (int16_t)lround(cmd * 1e3);
				pay[2 * m] = (unsigned char)(mA & 0xff), pay[2 * m + 1] = (unsigned char)((uint16_t)mA >> 8);
			}
			put(fr, frame(fr, CMD_SET, pay, 10));
			if (tracking)
				read_acks(0);
			if (realtime || device) {
				next.tv_nsec += (long)(1e9 / rate);
				while (next.tv_nsec >= 1000000000L)
					next.tv_nsec -= 1000000000L, next.tv_sec++;
				clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
			}
		}
		if (ps.cure_s > 0) {
			unsigned char offb = 0;
			put(fr, frame(fr, CMD_PROJECTOR, &offb, 1));
		}
		progress("passes", p + 1, np);
	}
	progress_end();
	if (tracking) {
		/* the run is over only when the controller has taken the zero frames; one
		 * refused (a corrupted byte) is sent again */
		int tries, s;
		for (tries = 0; tries < 5; tries++) {
			unsigned char zs = seq;
			double end;
			safe_sent = 0;
			send_safe_state();
			end = now_ms() + ack_timeout;
			while (acks_oldest(&acks, now_ms(), &s) >= 0 && now_ms() < end)
				read_acks(1);
			read_acks(0);
			if (!acks.status[zs] && !acks.status[(unsigned char)(zs + 1)])
				break;
		}
		if (tries == 5)
			die("%s: the controller refused the zero frames five times: check the magnets", out_name);
		if (acks.refused)
			warn("%s: %ld of %ld frames refused by the controller (checksum errors); the next "
			     "command replaced each", out_name, acks.refused, acks.sent);
	}
	return EXIT_OK;
}
