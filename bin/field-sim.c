/* field-sim: the field controller on a pseudo-terminal: the firmware's own logic
 * (field_controller.h) bound to a log instead of pins, so a host can be tested
 * against exactly what the board runs. Faults a real link has are injected on the
 * way in and out: a hung controller, refused frames, corrupted answers, missing or
 * foreign announcements. */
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
#include "field_controller.h"
#include "field_protocol.h"
#include "magnet.h"
#include "util.h"

enum { O_LOG = 256, O_LINK, O_WATCHDOG, O_SPIN, O_MUTE, O_NAK, O_LIMIT, O_AVERSION, O_NOANN, O_CORRUPT };

struct sim {
	int fd;
	FILE *log;
	struct timespec t0;
	int announce_version, no_announce;
	long corrupt_every, answers;
};

static volatile sig_atomic_t stop;
static void on_term(int s) { (void)s; stop = 1; }

static double now_ms(const struct sim *s)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (t.tv_sec - s->t0.tv_sec) * 1e3 + (t.tv_nsec - s->t0.tv_nsec) / 1e6;
}

static void set_current(void *ctx, int m, int16_t mA) { (void)ctx, (void)m, (void)mA; }
static void projector(void *ctx, int on) { (void)ctx, (void)on; }
static uint32_t millis(void *ctx) { return (uint32_t)now_ms(ctx); }

static void send(void *ctx, const uint8_t *p, int n)
{
	struct sim *s = ctx;
	uint8_t b[8];
	memcpy(b, p, (size_t)n);
	if (n == 8) {
		if (s->no_announce)
			return;
		b[1] = (uint8_t)s->announce_version;
		b[7] = fp_crc8(b + 1, 6);
	} else if (s->corrupt_every && ++s->answers % s->corrupt_every == 0) {
		b[2] ^= 0x40;   /* the line flips a bit: the answer's checksum no longer holds */
	}
	if (write(s->fd, b, (size_t)n) < 0)
		(void)0;   /* nobody reading: answers are lost, as on a real line */
}

static void log_frame(struct sim *s, const struct controller *c)
{
	static const char *const refused[] = {"ok", "refused-checksum", "refused-unknown", "refused-stale"};
	int m;
	fprintf(s->log, "%.3f\t%u\t", now_ms(s), c->seq);
	if (c->status != FC_OK)
		fprintf(s->log, "%s\t\t\t\t\t\n", refused[c->status & 3]);
	else if (c->cmd == FIELD_PROJECTOR)
		fprintf(s->log, "projector-%s\t\t\t\t\t\n", c->proj ? "on" : "off");
	else if (c->cmd == FIELD_IDENTIFY)
		fprintf(s->log, "identify\t\t\t\t\t\n");
	else {
		fprintf(s->log, "%s", c->cmd == FIELD_SET ? "set" : c->cmd == FIELD_ZERO ? "zero" : "direction");
		for (m = 0; m < FC_CHANNELS; m++)
			fprintf(s->log, "\t%d", c->cur[m]);
		fputc('\n', s->log);
	}
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"log", required_argument, 0, O_LOG}, {"link", required_argument, 0, O_LINK},
		{"watchdog-ms", required_argument, 0, O_WATCHDOG}, {"spin", no_argument, 0, O_SPIN},
		{"mute-after", required_argument, 0, O_MUTE}, {"nak-every", required_argument, 0, O_NAK},
		{"limit", required_argument, 0, O_LIMIT}, {"announce-version", required_argument, 0, O_AVERSION},
		{"no-announce", no_argument, 0, O_NOANN}, {"corrupt-acks", required_argument, 0, O_CORRUPT}, {0}};
	const char *logpath = NULL, *link = NULL;
	int c, m, n = 0, spin = 0, hold;
	long mute = -1, nak = 0, frames = 0;
	unsigned char buf[512];
	static float matrix[NMAG][3];
	struct sim s = {.announce_version = FC_VERSION};
	struct fc_board b = {set_current, projector, send, millis, &s, 700, 200, (const float (*)[3])matrix};
	struct controller ctl;
	struct calibration cal;
	struct field_fit fit;
	struct termios tio;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_LOG: logpath = optarg; break;
		case O_LINK: link = optarg; break;
		case O_WATCHDOG: b.watchdog_ms = (uint16_t)parse_long(optarg, 10, 10000, "--watchdog-ms"); break;
		case O_SPIN: spin = 1; break;
		case O_MUTE: mute = parse_long(optarg, 0, 1L << 30, "--mute-after"); break;
		case O_NAK: nak = parse_long(optarg, 1, 1L << 30, "--nak-every"); break;
		case O_LIMIT: b.limit_mA = (uint16_t)parse_long(optarg, 1, 20000, "--limit"); break;
		case O_AVERSION: s.announce_version = (int)parse_long(optarg, 0, 255, "--announce-version"); break;
		case O_NOANN: s.no_announce = 1; break;
		case O_CORRUPT: s.corrupt_every = parse_long(optarg, 1, 1L << 30, "--corrupt-acks"); break;
		default: args_common(c, NULL);
		}
	}
	if (!logpath || !link)
		usage_die("--log FILE and --link PATH are needed");
	/* the firmware's field.h as field-plan --header makes it for the simulated
	 * magnets, at this controller's limit */
	calibration_simulate(&cal);
	if (field_fit(&cal, b.limit_mA / 1e3, &fit) < 0)
		die("the simulated magnets' response is singular");
	for (m = 0; m < NMAG * 3; m++)
		matrix[m / 3][m % 3] = (float)fit.M[m / 3][m % 3];
	s.fd = posix_openpt(O_RDWR | O_NOCTTY);
	if (s.fd < 0 || grantpt(s.fd) < 0 || unlockpt(s.fd) < 0)
		die("cannot open a pseudo-terminal: %s", strerror(errno));
	/* answers nobody reads must not block the simulator */
	fcntl(s.fd, F_SETFL, fcntl(s.fd, F_GETFL) | O_NONBLOCK);
	if (tcgetattr(s.fd, &tio) == 0) {
		cfmakeraw(&tio);
		tcsetattr(s.fd, TCSANOW, &tio);
	}
	unlink(link);
	if (symlink(ptsname(s.fd), link) < 0)
		die("%s: cannot link to %s: %s", link, ptsname(s.fd), strerror(errno));
	s.log = fopen(logpath, "w");
	if (!s.log)
		die("%s: cannot create: %s", logpath, strerror(errno));
	setvbuf(s.log, NULL, _IOLBF, 0);
	signal(SIGTERM, on_term);
	signal(SIGINT, on_term);
	clock_gettime(CLOCK_MONOTONIC, &s.t0);
	fprintf(s.log, "t_ms\tseq\tevent\tm0_mA\tm1_mA\tm2_mA\tm3_mA\tm4_mA\n");
	/* a slave descriptor kept open: the master sees no hang-up before a client; the
	 * boot announcement waits in the line for whoever opens it */
	hold = open(ptsname(s.fd), O_RDWR | O_NOCTTY);
	fc_init(&ctl, &b);
	while (!stop) {
		struct pollfd pf = {s.fd, POLLIN, 0};
		/* --spin polls like a microcontroller's loop(): waking from a sleep costs
		 * milliseconds on a virtual machine, which is not the link's delay */
		int r = poll(&pf, 1, spin ? 0 : 5), k;
		if (fc_poll(&ctl))
			fprintf(s.log, "%.3f\t-\twatchdog\t0\t0\t0\t0\t0\n", now_ms(&s));
		if (r <= 0)
			continue;
		k = (int)read(s.fd, buf + n, sizeof buf - (size_t)n);
		if (k <= 0) {
			if (errno == EINTR || errno == EAGAIN)
				continue;
			break;
		}
		n += k;
		/* whole frames, so faults can be put on single ones */
		for (;;) {
			int L, i, good;
			for (i = 0; i < n && buf[i] != 0xA5; i++)
				;
			memmove(buf, buf + i, (size_t)(n - i));
			n -= i;
			if (n < 4 || n < 5 + buf[3])
				break;
			L = buf[3];
			/* the faults act on commands; identify frames always go through */
			good = fp_crc8(buf + 1, 3 + L) == buf[4 + L] && buf[2] != FIELD_IDENTIFY;
			if (mute >= 0 && frames >= mute) {
				/* a hung controller: takes nothing, answers nothing */
			} else {
				if (good && ++frames && nak && frames % nak == 0)
					buf[4 + L] ^= 0xFF;   /* as if the line had corrupted this frame */
				for (i = 0; i < 5 + L; i++)
					if (fc_byte(&ctl, buf[i]))
						log_frame(&s, &ctl);
			}
			memmove(buf, buf + 5 + L, (size_t)(n - 5 - L));
			n -= 5 + L;
		}
	}
	if (hold >= 0)
		close(hold);
	unlink(link);
	fclose(s.log);
	return EXIT_OK;
}
