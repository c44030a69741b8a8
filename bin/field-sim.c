/* field-sim: a simulated field controller on a pseudo-terminal.
 *
 * The field controller on a pseudo-terminal: the firmware's own logic
 * (field_controller.h) bound to a log instead of pins, so a host can be tested
 * against exactly what the board runs. Faults a real link has are injected on the
 * way in and out: a hung controller, refused frames, corrupted answers, missing or
 * foreign announcements, a loop of another resistance than the firmware assumes, a
 * coil that shorts mid-run. The coils are modelled: the shunt reads the current the
 * duty drives through the true loop at the supply. */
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

enum { O_LOG = 256, O_LINK, O_WATCHDOG, O_SPIN, O_MUTE, O_NAK, O_LIMIT, O_AVERSION, O_NOANN, O_CORRUPT, O_OHM,
       O_SUPPLY, O_SHORT, O_CONT, O_TAU };

struct sim {
	int fd;
	FILE *log;
	struct timespec t0;
	int announce_version, no_announce;
	long corrupt_every, answers;
	int16_t duty[FC_CHANNELS];
	double loop_ohm[FC_CHANNELS];
	long supply_mV;
};

static volatile sig_atomic_t stop;
static void on_term(int s) { (void)s; stop = 1; }

static double now_ms(const struct sim *s)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (t.tv_sec - s->t0.tv_sec) * 1e3 + (t.tv_nsec - s->t0.tv_nsec) / 1e6;
}

static void set_duty(void *ctx, int m, int16_t d) { ((struct sim *)ctx)->duty[m] = d; }
/* the current the duty drives through the true loop: what the shunt reads */
static double true_mA(const struct sim *s, int m) { return abs(s->duty[m]) / 255.0 * s->supply_mV / s->loop_ohm[m]; }
static uint16_t sense(void *ctx, int m) { return (uint16_t)(true_mA(ctx, m) + 0.5); }
static uint16_t supply(void *ctx) { return (uint16_t)((struct sim *)ctx)->supply_mV; }
static void projector(void *ctx, int on) { (void)ctx, (void)on; }
static uint32_t millis(void *ctx) { return (uint32_t)now_ms(ctx); }

static void send(void *ctx, const uint8_t *p, int n)
{
	struct sim *s = ctx;
	uint8_t b[16];
	memcpy(b, p, (size_t)n);
	if (p[0] == FC_ANNOUNCE) {
		if (s->no_announce)
			return;
		b[1] = (uint8_t)s->announce_version;
		b[13] = fp_crc8(b + 1, 12);
	} else if (s->corrupt_every && ++s->answers % s->corrupt_every == 0) {
		b[2] ^= 0x40;   /* the line flips a bit: the answer's checksum no longer holds */
	}
	if (write(s->fd, b, (size_t)n) < 0)
		(void)0;   /* nobody reading: answers are lost, as on a real line */
}

static void log_frame(struct sim *s, const struct controller *c)
{
	static const char *const refused[] = {"ok", "refused-checksum", "refused-unknown", "refused-stale",
	                                      "refused-disarmed", "refused-busy", "refused", "refused"};
	int m;
	fprintf(s->log, "%.3f\t%u\t", now_ms(s), c->seq);
	if (c->status != FC_OK)
		fprintf(s->log, "%s\t\t\t\t\t\n", refused[c->status & 7]);
	else if (c->cmd == FIELD_PROJECTOR)
		fprintf(s->log, "projector-%s\t\t\t\t\t\n", c->proj ? "on" : "off");
	else if (c->cmd == FIELD_IDENTIFY || c->cmd == FIELD_ARM || c->cmd == FIELD_CALIBRATE)
		fprintf(s->log, "%s\t\t\t\t\t\n", c->cmd == FIELD_ARM ? "arm" : c->cmd == FIELD_CALIBRATE ? "calibrate" : "identify");
	else {
		/* the commanded currents, then the true ones the duties drive */
		fprintf(s->log, "%s", c->cmd == FIELD_SET ? "set" : c->cmd == FIELD_ZERO ? "zero" : "direction");
		for (m = 0; m < FC_CHANNELS; m++)
			fprintf(s->log, "\t%d", c->cur[m]);
		for (m = 0; m < FC_CHANNELS; m++)
			fprintf(s->log, "\t%.0f", true_mA(s, m) * (s->duty[m] < 0 ? -1 : 1));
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
		{"no-announce", no_argument, 0, O_NOANN}, {"corrupt-acks", required_argument, 0, O_CORRUPT},
		{"loop-ohm", required_argument, 0, O_OHM}, {"supply-mv", required_argument, 0, O_SUPPLY},
		{"short-after", required_argument, 0, O_SHORT}, {"cont-ma", required_argument, 0, O_CONT},
		{"tau-s", required_argument, 0, O_TAU}, {0}};
	const char *logpath = NULL, *link = NULL;
	int c, m, n = 0, spin = 0, hold;
	long mute = -1, nak = 0, frames = 0, short_after = -1;
	double ohm = 34;
	unsigned char buf[512];
	static float matrix[NMAG][3];
	static const char *const trips[] = {"none", "watchdog", "over-current", "heat", "supply", "reset", "idle"};
	struct sim s = {.announce_version = FC_VERSION, .supply_mV = 24000};
	/* the firmware's defaults (examples/firmware/field.ino) */
	struct fc_board b = {set_duty, projector, send, millis, sense, supply, &s, 700, 200, 340, 20000, 28000, 500, 120,
	                     FC_TRIP_NONE, (const float (*)[3])matrix};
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
		case O_OHM: ohm = parse_double(optarg, "--loop-ohm"); break;
		case O_SUPPLY: s.supply_mV = parse_long(optarg, 0, 60000, "--supply-mv"); break;
		case O_SHORT: short_after = parse_long(optarg, 0, 1L << 30, "--short-after"); break;
		case O_CONT: b.cont_mA = (uint16_t)parse_long(optarg, 1, 20000, "--cont-ma"); break;
		case O_TAU: b.tau_s = (uint16_t)parse_long(optarg, 1, 60000, "--tau-s"); break;
		default: args_common(c, NULL);
		}
	}
	if (!logpath || !link)
		usage_die("--log FILE and --link PATH are needed");
	if (!(ohm >= 1 && ohm <= 1000))
		usage_die("--loop-ohm in [1, 1000]");
	for (m = 0; m < FC_CHANNELS; m++)
		s.loop_ohm[m] = ohm;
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
			fprintf(s.log, "%.3f\t-\ttripped-%s\t0\t0\t0\t0\t0\n", now_ms(&s), trips[ctl.trip % 7]);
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
			/* the faults act on commands; the handshake's frames always go through */
			good = fp_crc8(buf + 1, 3 + L) == buf[4 + L] && buf[2] != FIELD_IDENTIFY && buf[2] != FIELD_ARM &&
			       buf[2] != FIELD_CALIBRATE;
			if (mute >= 0 && frames >= mute) {
				/* a hung controller: takes nothing, answers nothing */
			} else {
				if (good && ++frames && nak && frames % nak == 0)
					buf[4 + L] ^= 0xFF;   /* as if the line had corrupted this frame */
				if (frames == short_after) {
					/* the coil carrying most shorts across most of its turns */
					int big = 0;
					for (m = 1; m < FC_CHANNELS; m++)
						if (abs(s.duty[m]) > abs(s.duty[big]))
							big = m;
					s.loop_ohm[big] = ohm / 10;
				}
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
