/* send-field: run a magnetic field plan on the controller, or decode a command
 * stream.
 *
 * Runs a field plan: time-sampled currents for the five magnets, framed as
 * formats/field-protocol.md, to a serial device or (--dry-run) standard output;
 * --decode turns such a stream back into a table. Every way out zeroes the magnets
 * and turns the UV off (lib/magnetic/field_link.c). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "afs_io.h"
#include "args.h"
#include "coil_heat.h"
#include "field_link.h"
#include "field_protocol.h"
#include "magnet.h"
#include "field_schedule.h"
#include "util.h"

enum { O_RATE = 256, O_IMAX, O_DRY, O_DEVICE, O_BAUD, O_DECODE, O_PROJECTOR, O_REALTIME, O_RCTAU, O_ACKTO, O_NOACK,
       O_PTIMEOUT, O_ANNTO, O_MAXWD, O_MAXLATE };
/* a rotating field sampled fewer times a turn is a polygon, at 2 a line */
#define MIN_SAMPLES_PER_TURN 10
/* a loop measured this close to the plan's current is within the calibration's error */
#define CAL_TOLERANCE 0.97

static int decode(void)
{
	unsigned char h[4], pay[256], crc, b[260];
	long t = 0;
	int m;
	printf("seq\tcmd\tm0_mA\tm1_mA\tm2_mA\tm3_mA\tm4_mA\n");
	while (fread(h, 1, 1, stdin) == 1) {
		if (h[0] != FIELD_SYNC)
			die("<stdin>: byte %ld: expected the sync byte 0xA5", t);
		efread(h + 1, 1, 3, stdin, "<stdin>");
		efread(pay, 1, h[3], stdin, "<stdin>");
		efread(&crc, 1, 1, stdin, "<stdin>");
		memcpy(b, h + 1, 3);
		memcpy(b + 3, pay, h[3]);
		if (fp_crc8(b, 3 + h[3]) != crc)
			die("<stdin>: frame %u: checksum mismatch", h[1]);
		if (h[2] == FIELD_SET && h[3] == 10) {
			printf("%u\tset", h[1]);
			for (m = 0; m < 5; m++)
				printf("\t%d", (int16_t)(pay[2 * m] | pay[2 * m + 1] << 8));
			putchar('\n');
		} else if (h[2] == FIELD_ZERO && h[3] == 0) {
			printf("%u\tzero\t0\t0\t0\t0\t0\n", h[1]);
		} else if (h[2] == FIELD_PROJECTOR && h[3] == 1) {
			printf("%u\tprojector-%s\t\t\t\t\t\n", h[1], pay[0] ? "on" : "off");
		} else if (h[2] == FIELD_DIRECTION && h[3] == 7) {
			printf("%u\tdirection\t%d\t%d\t%d\t%u\t\n", h[1], (int16_t)(pay[0] | pay[1] << 8),
			       (int16_t)(pay[2] | pay[3] << 8), (int16_t)(pay[4] | pay[5] << 8), pay[6]);
		} else if ((h[2] == FIELD_IDENTIFY || h[2] == FIELD_ARM || h[2] == FIELD_CALIBRATE) && h[3] == 0) {
			printf("%u\t%s\t\t\t\t\t\n", h[1], h[2] == FIELD_ARM ? "arm" : h[2] == FIELD_CALIBRATE ? "calibrate" : "identify");
		} else {
			die("<stdin>: frame %u: unknown command %u of %u bytes", h[1], h[2], h[3]);
		}
		t += 5 + h[3];
	}
	fshut(stdout, "<stdout>");
	return EXIT_OK;
}

/* The projector command for one pass, run without a shell while the field is held;
 * a command that hangs is killed, at --projector-timeout or sooner when the held
 * field would heat a coil past its rating (heat_s, negative for never). */
static void run_projector(struct field_link *l, const char *prog, int pass, const char *mask, double timeout_s,
                          double heat_s, double rate)
{
	char num[16];
	char *av[] = {(char *)prog, num, (char *)mask, NULL};
	long long end, next = link_now_ns();
	int pid, st;
	snprintf(num, sizeof num, "%d", pass);
	pid = fork();
	if (pid < 0)
		die("cannot start the projector command: %s", strerror(errno));
	if (pid == 0) {
		setpgid(0, 0);
		/* standard output may be the command stream */
		if (l->fd == STDOUT_FILENO)
			dup2(STDERR_FILENO, STDOUT_FILENO);
		sigprocmask(SIG_UNBLOCK, link_held_signals(), NULL);
		execvp(prog, av);
		fprintf(stderr, "send-field: %s: cannot run: %s\n", prog, strerror(errno));
		_exit(127);
	}
	setpgid(pid, pid);
	link_child(pid);
	/* a margin below the controller's own trip, which would end the run unexplained */
	if (heat_s >= 0 && 0.9 * heat_s < timeout_s)
		timeout_s = 0.9 * heat_s;
	else
		heat_s = -1;
	end = next + (long long)(timeout_s * 1e9);
	while (waitpid(pid, &st, WNOHANG) == 0) {
		if (link_now_ns() > end) {
			kill(-pid, SIGKILL);
			waitpid(pid, &st, 0);
			link_child(0);
			if (heat_s >= 0)
				die("pass %d: the projector command %s did not finish within %.3g s, as long as the held field "
				    "may heat the coils (their rating and time constant, announced by the controller)", pass,
				    prog, timeout_s);
			die("pass %d: the projector command %s did not finish within %g s (--projector-timeout)", pass, prog, timeout_s);
		}
		link_hold(l);
		next += (long long)(1e9 / rate);
		link_wait(l, next);
	}
	link_child(0);
	if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
		die("pass %d: the projector command %s %s %s failed (%s %d)", pass, prog, num, mask,
		    WIFEXITED(st) ? "exit status" : "signal", WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st));
}

/* The controller's half of the handshake: who it is (announcement), armed, and its
 * loops measured (calibration); anything that cannot carry the plan safely ends
 * the run before a coil is driven. */
static void handshake(struct field_link *l, const char *device, double imax, double anto, double max_wd,
                      struct coil_heat *heat)
{
	const struct field_announce *a = link_announce(l, anto);
	const struct field_calibration *cal;
	int m;
	if (a->version != FIELD_PROTOCOL_VERSION || a->channels != NMAG)
		die("%s: the controller speaks protocol %d with %d channels; send-field speaks %d with %d: "
		    "flash examples/firmware", device, a->version, a->channels, FIELD_PROTOCOL_VERSION, NMAG);
	if (a->limit_ma < lround(imax * 1e3))
		die("%s: the controller's limit is %d mA, the plan needs %.0f mA (meta imax_a; --imax %g "
		    "scales the field down)", device, a->limit_ma, imax * 1e3, a->limit_ma / 1e3);
	if (a->watchdog_ms > max_wd)
		die("%s: the controller's watchdog is %d ms, above the %g ms this run allows (--max-watchdog): a "
		    "host that dies would leave the magnets on that long", device, a->watchdog_ms, max_wd);
	if (!(a->cont_ma > 0 && a->tau_s > 0))
		die("%s: the controller announces no coil rating (continuous %d mA, time constant %d s)", device,
		    a->cont_ma, a->tau_s);
	if (a->trip != FIELD_TRIP_NONE && a->trip != FIELD_TRIP_IDLE)
		warn("%s: the controller had tripped before this run (%s); this run's handshake re-arms it", device,
		     fp_trip_name(a->trip));
	heat_init(heat, a->cont_ma / 1e3, a->tau_s);
	link_arm(l);
	cal = link_calibrate(l, 2000);
	for (m = 0; m < NMAG; m++) {
		double ohm = cal->dohm[m] / 10.0, full_ma = cal->supply_mv / ohm;
		if (cal->dohm[m] == FIELD_OHM_UNKNOWN || cal->dohm[m] == 0)
			die("%s: magnet %d carried no current at calibration: an open coil, a dead driver or shunt", device, m);
		/* the calibration reads a current to about 1% on a 10-bit ADC: a loop within 3%
		 * of the plan's current clips its peaks, by no more than that */
		if (full_ma < imax * 1e3 && full_ma >= CAL_TOLERANCE * imax * 1e3)
			warn("%s: magnet %d's loop measures %.1f ohm at %.2f V: %.0f mA at full duty, %.1f%% short of "
			     "the plan's %.0f mA at its peaks", device, m, ohm, cal->supply_mv / 1e3, full_ma,
			     100 * (1 - full_ma / (imax * 1e3)), imax * 1e3);
		if (full_ma < CAL_TOLERANCE * imax * 1e3)
			die("%s: magnet %d's loop measures %.1f ohm at %.2f V, so it drives at most %.0f mA; the plan needs "
			    "%.0f mA (--imax %g scales the field down)", device, m, ohm, cal->supply_mv / 1e3, full_ma,
			    imax * 1e3, floor(full_ma) / 1e3);
	}
	if (isatty(STDERR_FILENO) && !quiet)
		fprintf(stderr, "send-field: %s: loops %.1f %.1f %.1f %.1f %.1f ohm at %.2f V\n", device,
		        cal->dohm[0] / 10.0, cal->dohm[1] / 10.0, cal->dohm[2] / 10.0, cal->dohm[3] / 10.0,
		        cal->dohm[4] / 10.0, cal->supply_mv / 1e3);
}

/* "N of M frames refused by the controller (k checksum error, ...)" */
static void report_refusals(const struct field_link *l)
{
	char why[256] = "";
	int s, n = 0;
	for (s = 1; s < FIELD_STATUSES; s++)
		if (l->acks.refused_as[s])
			n += snprintf(why + n, sizeof why - (size_t)n, "%s%ld %s", n ? ", " : "", l->acks.refused_as[s],
			              fp_status_name(s));
	warn("%s: %ld of %ld frames refused by the controller (%s), %ld answers corrupted; the next command "
	     "replaced each", l->name, l->acks.refused, l->acks.sent, n ? why : "none", l->acks.corrupt);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"rate", required_argument, 0, O_RATE}, {"imax", required_argument, 0, O_IMAX},
		{"dry-run", no_argument, 0, O_DRY}, {"device", required_argument, 0, O_DEVICE},
		{"baud", required_argument, 0, O_BAUD}, {"decode", no_argument, 0, O_DECODE},
		{"projector", required_argument, 0, O_PROJECTOR}, {"realtime", no_argument, 0, O_REALTIME},
		{"rc-tau", required_argument, 0, O_RCTAU}, {"ack-timeout", required_argument, 0, O_ACKTO},
		{"no-ack", no_argument, 0, O_NOACK}, {"projector-timeout", required_argument, 0, O_PTIMEOUT},
		{"announce-timeout", required_argument, 0, O_ANNTO}, {"max-watchdog", required_argument, 0, O_MAXWD},
		{"max-late", required_argument, 0, O_MAXLATE}, {0}};
	const char *device = NULL, *projector = NULL, *masks, *s;
	double rate = 100, imax = -1, plan_imax, rctau = 0, ack_timeout = 100, ptimeout = 30, anto = 3000;
	double max_wd = 250, max_late = -1;
	struct coil_heat heat;
	double *plan, *mat, prev[NMAG] = {0};
	long baud = 115200;
	int c, dry = 0, realtime = 0, p, m, np, scaled = 0, noack = 0;
	struct afs_reader r;
	struct afs_frame f, cf;
	struct field_fit fit;
	struct field_link link;
	long long next;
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
		case O_PTIMEOUT: ptimeout = parse_double(optarg, "--projector-timeout"); break;
		case O_ANNTO: anto = parse_double(optarg, "--announce-timeout"); break;
		case O_MAXWD: max_wd = parse_double(optarg, "--max-watchdog"); break;
		case O_MAXLATE: max_late = parse_double(optarg, "--max-late"); break;
		default: args_common(c, NULL);
		}
	}
	if (dry == !!device)
		usage_die("give --dry-run (commands to standard output) or --device PATH");
	if (dry && isatty(STDOUT_FILENO))
		usage_die("standard output is a terminal: send --dry-run's binary commands into a file or a pipe");
	if (!(rate >= 1 && rate <= 2000) || !(imax == -1 || (imax > 0 && imax <= 5)) || rctau < 0 || !(ack_timeout >= 10))
		usage_die("--rate in [1, 2000] Hz, --imax in (0, 5] A, --rc-tau >= 0, --ack-timeout >= 10 ms");
	if (!(ptimeout > 0) || !(anto >= 100))
		usage_die("--projector-timeout > 0 s and --announce-timeout >= 100 ms");
	if (!(max_wd >= 10 && max_wd <= 10000) || !(max_late == -1 || (max_late >= 1 && max_late <= 10000)))
		usage_die("--max-watchdog in [10, 10000] ms, --max-late in [1, 10000] ms");
	if (argc - optind > 1)
		usage_die("one plan at most");

	/* everything about the plan is checked before the first frame */
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	eafs_next(&r, &f, "field-plan");
	if (f.axis[1].count != PLAN_CHANNELS)
		afs_die(&r, "%lld channels, a plan has %d", (long long)f.axis[1].count, PLAN_CHANNELS);
	s = afs_meta_get(&f, "imax_a");
	if (!s || !(strtod(s, NULL) > 0 && strtod(s, NULL) <= 5))
		afs_die(&r, "no meta imax_a in (0, 5] A: the plan does not say its largest current");
	plan_imax = strtod(s, NULL);
	if (imax > plan_imax * (1 + 1e-9))
		die("--imax %g A is above the plan's %g A (meta imax_a): the plan never asks more than its own", imax, plan_imax);
	if (imax < 0)
		imax = plan_imax;
	masks = afs_meta_get(&f, "masks");
	if (masks) {
		int len;
		unsigned code;
		if (text_control_at(masks, &len, &code) >= 0)
			afs_die(&r, "meta masks holds the control character 0x%02x: not a path a projector should get", code);
		if (!*masks)
			afs_die(&r, "meta masks is empty: not a path a projector should get");
	}
	plan = eafs_read_all_f64(&r, &f, &n);
	np = (int)f.axis[0].count;
	for (p = 0; p < np; p++) {
		struct pass ps;
		if (pass_from_row(plan + (size_t)p * PLAN_CHANNELS, &ps, err, sizeof err) < 0)
			afs_die(&r, "pass %d: %s", p + 1, err);
		if (ps.kind != SCHED_CURE && rate < MIN_SAMPLES_PER_TURN * ps.freq)
			afs_die(&r, "pass %d: a %g Hz field sampled at --rate %g Hz gets %.1f commands a turn; at least %d "
			        "are needed (--rate %g or more)", p + 1, ps.freq, rate, rate / ps.freq, MIN_SAMPLES_PER_TURN,
			        MIN_SAMPLES_PER_TURN * ps.freq);
	}
	eafs_next(&r, &cf, "table");
	if (cf.axis[0].count != NMAG || cf.axis[1].count != 3)
		afs_die(&r, "the current matrix must be %d x 3 (a plan of protocol %d; make it again with field-plan)",
		        NMAG, FIELD_PROTOCOL_VERSION);
	mat = eafs_read_all_f64(&r, &cf, &n);
	for (m = 0; m < NMAG * 3; m++)
		fit.M[m / 3][m % 3] = mat[m];
	fit.scale = 1, fit.imax = plan_imax;

	/* from here on the magnets may carry current: every exit zeroes them */
	link_hold_signals();
	/* with no controller to say otherwise, the coils are taken to carry the plan's
	 * current for ever: no heat bound */
	heat_init(&heat, 1e3, 1);
	if (device) {
		link_open_device(&link, device, baud, ack_timeout, !noack);
		if (noack) {
			warn("%s: --no-ack: the controller's version, limit, watchdog and loops are not checked", device);
			link_arm(&link);
			link.late_bound_ms = max_late > 0 ? max_late : 100;
		} else {
			handshake(&link, device, imax, anto, max_wd, &heat);
			/* half the watchdog: a late frame is caught before the controller trips */
			link.late_bound_ms = link.acks.an.watchdog_ms / 2.0;
			if (max_late > 0 && max_late < link.late_bound_ms)
				link.late_bound_ms = max_late;
		}
	} else {
		link_open_stdout(&link);
		/* the stream a controller takes starts with the handshake's arming frame */
		link_arm(&link);
		link.late_bound_ms = realtime ? (max_late > 0 ? max_late : 100) : 0;
	}
	next = link_now_ns();
	for (p = 0; p < np; p++) {
		struct pass ps;
		long k, nk;
		unsigned char on = 1, off = 0;
		pass_from_row(plan + (size_t)p * PLAN_CHANNELS, &ps, err, sizeof err);
		nk = lround((ps.align_s + ps.cure_s) * rate);
		if (projector && ps.kind != SCHED_RESET) {
			char mask[4096];
			/* a path always starts with / or ./, so it is never an option and never the
			 * word white */
			if (masks && ps.kind != SCHED_CURE)
				snprintf(mask, sizeof mask, "%s%s-%02d.png", masks[0] == '/' ? "" : "./", masks, p);
			else
				snprintf(mask, sizeof mask, "white");
			run_projector(&link, projector, p, mask, ptimeout, heat_seconds_left(&heat, (const short *)link.last_set_mA),
			              rate);
			/* the pass's clock starts now, not when the command began */
			next = link_now_ns();
		}
		for (k = 0; k < nk; k++) {
			double t = k / rate, B[3], len, cur[NMAG], d[3], cmd[NMAG], big = 0;
			short mA[NMAG];
			if (k == lround(ps.align_s * rate) && ps.cure_s > 0)
				link_send(&link, FIELD_PROJECTOR, &on, 1);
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
				double want = cur[m] * len;
				cmd[m] = want + rctau * (want - prev[m]) * rate;
				prev[m] = want;
				big = fmax(big, fabs(cmd[m]));
			}
			/* over by less than the protocol's 1 mA is rounding */
			if (big > imax + 5e-4 && !scaled++)
				warn("pass %d: %.0f mA asked of a magnet; all five scaled by %.3f to %.0f mA, keeping the "
				     "field's direction", p + 1, big * 1e3, imax / big, imax * 1e3);
			for (m = 0; m < NMAG; m++) {
				double v = big > imax ? cmd[m] * imax / big : cmd[m];
				mA[m] = (short)lround(v * 1e3);
			}
			link_set(&link, mA);
			heat_step(&heat, mA, 1 / rate);
			if (realtime || device)
				next += (long long)(1e9 / rate);
			link_wait(&link, realtime || device ? next : 0);
		}
		if (ps.cure_s > 0)
			link_send(&link, FIELD_PROJECTOR, &off, 1);
		progress("passes", p + 1, np);
	}
	progress_end();
	/* the run is over only when the controller has taken the zero frames */
	if (link_safe_stop(&link) < 0)
		die("%s: the controller refused the zero frames five times: check the magnets", link.name);
	if (link.acks.refused || link.acks.corrupt)
		report_refusals(&link);
	return EXIT_OK;
}
