/* send-field: run a magnetic field plan on the controller, or decode a command
 * stream.
 *
 * Runs a field plan: time-sampled currents for the five magnets, framed as
 * formats/field-protocol.md, to a serial device or (--dry-run) standard output;
 * --decode turns such a stream back into a table. Every way out zeroes the magnets
 * and turns the UV off (lib/magnetic/field_link.c). */
#include <stdlib.h>
#include <unistd.h>

#include "afs_io.h"
#include "args.h"
#include "field_run.h"
#include "util.h"

enum { O_RATE = 256, O_IMAX, O_DRY, O_DEVICE, O_BAUD, O_DECODE, O_PROJECTOR, O_REALTIME, O_RCTAU, O_ACKTO, O_NOACK,
       O_PTIMEOUT, O_ANNTO, O_MAXWD, O_MAXLATE };

struct sf_opts {
	const char *device;
	long baud;
	int dry, realtime, noack;
	double ack_timeout_ms, max_late_ms;
	struct handshake_opts hs;
	struct field_run_opts run;
};

/* A link fault ends the run (the exit zeroes the magnets); a closed pipe quietly. */
static _Noreturn void run_fails(const struct field_link *l, const char *msg)
{
	if (l->broken_pipe)
		exit(EXIT_ERR);
	die("%s", msg);
}

static void sf_options(int argc, char **argv, struct sf_opts *o)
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
	int c;
	char err[256];
	*o = (struct sf_opts){.baud = 115200, .ack_timeout_ms = 100, .max_late_ms = -1,
	                      .hs = {.imax_a = -1, .announce_ms = 3000, .max_watchdog_ms = 250},
	                      .run = {.rate_hz = 100, .projector_timeout_s = 30}};
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_RATE: o->run.rate_hz = parse_double(optarg, "--rate"); break;
		case O_IMAX: o->hs.imax_a = parse_double(optarg, "--imax"); break;
		case O_DRY: o->dry = 1; break;
		case O_DEVICE: o->device = optarg; break;
		case O_BAUD:
			o->baud = parse_long(optarg, 9600, 230400, "--baud");
			if (o->baud != 9600 && o->baud != 19200 && o->baud != 38400 && o->baud != 57600 && o->baud != 115200 &&
			    o->baud != 230400)
				usage_die("--baud must be 9600, 19200, 38400, 57600, 115200 or 230400");
			break;
		case O_DECODE:
			if (field_decode(stdin, "<stdin>", stdout, err, sizeof err) < 0)
				die("%s", err);
			fshut(stdout, "<stdout>");
			exit(EXIT_OK);
		case O_PROJECTOR: o->run.projector = optarg; break;
		case O_REALTIME: o->realtime = 1; break;
		case O_RCTAU: o->run.rctau_s = parse_double(optarg, "--rc-tau"); break;
		case O_ACKTO: o->ack_timeout_ms = parse_double(optarg, "--ack-timeout"); break;
		case O_NOACK: o->noack = 1; break;
		case O_PTIMEOUT: o->run.projector_timeout_s = parse_double(optarg, "--projector-timeout"); break;
		case O_ANNTO: o->hs.announce_ms = parse_double(optarg, "--announce-timeout"); break;
		case O_MAXWD: o->hs.max_watchdog_ms = parse_double(optarg, "--max-watchdog"); break;
		case O_MAXLATE: o->max_late_ms = parse_double(optarg, "--max-late"); break;
		default: args_common(c, NULL);
		}
	}
	o->hs.device = o->device;
}

static void sf_check(const struct sf_opts *o, int nargs)
{
	double imax = o->hs.imax_a, late = o->max_late_ms, wd = o->hs.max_watchdog_ms;
	if (o->dry == !!o->device)
		usage_die("give --dry-run (commands to standard output) or --device PATH");
	if (o->dry && isatty(STDOUT_FILENO))
		usage_die("standard output is a terminal: send --dry-run's binary commands into a file or a pipe");
	if (!(o->run.rate_hz >= 1 && o->run.rate_hz <= 2000) || !(imax == -1 || (imax > 0 && imax <= 5)) ||
	    o->run.rctau_s < 0 || !(o->ack_timeout_ms >= 10))
		usage_die("--rate in [1, 2000] Hz, --imax in (0, 5] A, --rc-tau >= 0, --ack-timeout >= 10 ms");
	if (!(o->run.projector_timeout_s > 0) || !(o->hs.announce_ms >= 100))
		usage_die("--projector-timeout > 0 s and --announce-timeout >= 100 ms");
	if (!(wd >= 10 && wd <= 10000) || !(late == -1 || (late >= 1 && late <= 10000)))
		usage_die("--max-watchdog in [10, 10000] ms, --max-late in [1, 10000] ms");
	if (nargs > 1)
		usage_die("one plan at most");
}

/* The link opened and the controller readied: a device's handshake (or, with
 * --no-ack, only its arming), or the dry run's arming frame on standard output. */
static void start_link(struct field_link *l, struct sf_opts *o, struct coil_heat *heat)
{
	char err[1024];
	double late = o->max_late_ms;
	if (!o->device) {
		link_open_stdout(l);
		/* the stream a controller takes starts with the handshake's arming frame */
		if (link_arm(l) < 0)
			run_fails(l, l->err);
		l->late_bound_ms = o->realtime ? (late > 0 ? late : 100) : 0;
		return;
	}
	if (link_open_device(l, o->device, o->baud, o->ack_timeout_ms, !o->noack) < 0)
		die("%s", l->err);
	if (o->noack) {
		warn("%s: --no-ack: the controller's version, limit, watchdog and loops are not checked", o->device);
		if (link_arm(l) < 0)
			run_fails(l, l->err);
		l->late_bound_ms = late > 0 ? late : 100;
		return;
	}
	if (field_handshake(l, &o->hs, heat, err, sizeof err) < 0)
		run_fails(l, err);
	/* half the watchdog: a late frame is caught before the controller trips */
	l->late_bound_ms = l->acks.an.watchdog_ms / 2.0;
	if (late > 0 && late < l->late_bound_ms)
		l->late_bound_ms = late;
}

int main(int argc, char **argv)
{
	struct sf_opts o;
	struct afs_reader r;
	struct field_job job;
	struct field_link link;
	struct coil_heat heat;
	char err[1024];

	args_init(argc, argv);
	sf_options(argc, argv, &o);
	sf_check(&o, argc - optind);
	/* everything about the plan is checked before the first frame */
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	if (field_job_read(&r, o.run.rate_hz, &job, err, sizeof err) < 0)
		die("%s", err);
	if (o.hs.imax_a > job.plan_imax_a * (1 + 1e-9))
		die("--imax %g A is above the plan's %g A (meta imax_a): the plan never asks more than its own", o.hs.imax_a,
		    job.plan_imax_a);
	if (o.hs.imax_a < 0)
		o.hs.imax_a = job.plan_imax_a;
	o.run.imax_a = o.hs.imax_a;
	o.run.timed = o.realtime || o.device;

	/* from here on the magnets may carry current: every exit zeroes them */
	if (link_hold_signals(err, sizeof err) < 0)
		die("%s", err);
	/* with no controller to say otherwise, the coils are taken to carry the plan's
	 * current for ever: no heat bound */
	heat_init(&heat, 1e3, 1);
	start_link(&link, &o, &heat);
	if (field_run(&link, &job, &o.run, &heat, err, sizeof err) < 0)
		run_fails(&link, err);
	/* the run is over only when the controller has taken the zero frames */
	if (link_safe_stop(&link) < 0)
		die("%s: the controller refused the zero frames five times: check the magnets", link.name);
	if (link.acks.refused || link.acks.corrupt)
		field_report_refusals(&link);
	field_job_free(&job);
	return EXIT_OK;
}
