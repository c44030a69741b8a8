/* field-sim: a device simulator for the field controller: speaks the protocol of
 * formats/field-protocol.md on a pseudo-terminal, logs what the magnets would carry
 * and when, acknowledges frames, and runs the watchdog that zeroes every output when
 * no valid frame has come for a while. */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "field_protocol.h"
#include "ofile.h"
#include "util.h"

enum { O_LOG = 256, O_LINK, O_WATCHDOG, O_SPIN, O_MUTE, O_NAK };

static volatile sig_atomic_t stop;
static void on_term(int s) { (void)s; stop = 1; }

static double now_ms(const struct timespec *t0)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (t.tv_sec - t0->tv_sec) * 1e3 + (t.tv_nsec - t0->tv_nsec) / 1e6;
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"log", required_argument, 0, O_LOG}, {"link", required_argument, 0, O_LINK},
		{"watchdog-ms", required_argument, 0, O_WATCHDOG}, {"spin", no_argument, 0, O_SPIN},
		{"mute-after", required_argument, 0, O_MUTE}, {"nak-every", required_argument, 0, O_NAK}, {0}};
	const char *logpath = NULL, *link = NULL;
	double wd = 200, last = 0;
	int c, m, fd, live = 0, n = 0, spin = 0;
	long mute = -1, nak = 0, frames = 0;
	unsigned char buf[512];
	struct timespec t0;
	FILE *log;
	struct termios tio;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_LOG: logpath = optarg; break;
		case O_LINK: link = optarg; break;
		case O_WATCHDOG: wd = parse_double(optarg, "--watchdog-ms"); break;
		case O_SPIN: spin = 1; break;
		case O_MUTE: mute = parse_long(optarg, 0, 1L << 30, "--mute-after"); break;
		case O_NAK: nak = parse_long(optarg, 1, 1L << 30, "--nak-every"); break;
		default: args_common(c, NULL);
		}
	}
	if (!logpath || !link)
		usage_die("--log FILE and --link PATH are needed");
	fd = posix_openpt(O_RDWR | O_NOCTTY);
	if (fd < 0 || grantpt(fd) < 0 || unlockpt(fd) < 0)
		die("cannot open a pseudo-terminal: %s", strerror(errno));
	/* acknowledgements nobody reads must not block the simulator */
	fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
	if (tcgetattr(fd, &tio) == 0) {
		cfmakeraw(&tio);
		tcsetattr(fd, TCSANOW, &tio);
	}
	unlink(link);
	if (symlink(ptsname(fd), link) < 0)
		die("%s: cannot link to %s: %s", link, ptsname(fd), strerror(errno));
	log = fopen(logpath, "w");
	if (!log)
		die("%s: cannot create: %s", logpath, strerror(errno));
	setvbuf(log, NULL, _IOLBF, 0);
	signal(SIGTERM, on_term);
	signal(SIGINT, on_term);
	clock_gettime(CLOCK_MONOTONIC, &t0);
	fprintf(log, "t_ms\tseq\tevent\tm0_mA\tm1_mA\tm2_mA\tm3_mA\tm4_mA\n");
	{
		/* keep a slave descriptor open so the master sees no hang-up before a client */
		int hold = open(ptsname(fd), O_RDWR | O_NOCTTY);
		while (!stop) {
			struct pollfd pf = {fd, POLLIN, 0};
			/* --spin polls like a microcontroller's loop(): waking from a sleep
			 * costs milliseconds on a virtual machine, which is not the link's delay */
			int r = poll(&pf, 1, spin ? 0 : 5), k;
			if (live && now_ms(&t0) - last > wd) {
				fprintf(log, "%.3f\t-\twatchdog\t0\t0\t0\t0\t0\n", now_ms(&t0));
				live = 0;
			}
			if (r <= 0)
				continue;
			k = (int)read(fd, buf + n, sizeof buf - (size_t)n);
			if (k <= 0) {
				if (errno == EINTR || errno == EAGAIN)
					continue;
				break;
			}
			n += k;
			for (;;) {
				int L, i;
				unsigned char ack[3];
				for (i = 0; i < n && buf[i] != 0xA5; i++)
					;
				memmove(buf, buf + i, (size_t)(n - i));
				n -= i;
				if (n < 5 || n < 5 + buf[3])
					break;
				L = buf[3];
				ack[0] = 0x5A, ack[1] = buf[1], ack[2] = fp_crc8(buf + 1, 3 + L) == buf[4 + L] ? 0 : 1;
				if (!ack[2] && mute >= 0 && frames >= mute) {
					/* a hung controller: takes nothing, answers nothing */
					memmove(buf, buf + 5 + L, (size_t)(n - 5 - L));
					n -= 5 + L;
					continue;
				}
				if (!ack[2]) {
					frames++;
					if (nak && frames % nak == 0)
						ack[2] = 1;   /* as if the line had corrupted this frame */
				}
				if (!ack[2]) {
					double t = now_ms(&t0);
					last = t;
					if (buf[2] == 1 && L == 10) {
						fprintf(log, "%.3f\t%u\tset", t, buf[1]);
						for (m = 0; m < 5; m++)
							fprintf(log, "\t%d", (int16_t)(buf[4 + 2 * m] | buf[5 + 2 * m] << 8));
						fputc('\n', log);
						live = 1;
					} else if (buf[2] == 2) {
						fprintf(log, "%.3f\t%u\tzero\t0\t0\t0\t0\t0\n", t, buf[1]);
						live = 0;
					} else if (buf[2] == 3) {
						fprintf(log, "%.3f\t%u\tprojector-%s\t\t\t\t\t\n", t, buf[1], L && buf[4] ? "on" : "off");
					} else {
						ack[2] = 2;
					}
				}
				if (write(fd, ack, 3) < 0)
					(void)0;
				memmove(buf, buf + 5 + L, (size_t)(n - 5 - L));
				n -= 5 + L;
			}
		}
		if (hold >= 0)
			close(hold);
	}
	unlink(link);
	fclose(log);
	return EXIT_OK;
}
