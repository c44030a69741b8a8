/* field_run.c: see field_run.h. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "field_protocol.h"
#include "field_run.h"
#include "field_schedule.h"
#include "util.h"

/* a rotating field sampled fewer times a turn is a polygon, at 2 a line */
#define MIN_SAMPLES_PER_TURN 10
/* a loop measured this close to the plan's current is within the calibration's error */
#define CAL_TOLERANCE 0.97

/* The link's fault as this call's. */
static int link_fault(const struct field_link *l, char *err, size_t errlen)
{
	snprintf(err, errlen, "%s", l->err);
	return -1;
}

/* The plan frame's meta: imax_a, and masks, a path a projector command gets. */
static int plan_meta(struct afs_reader *r, const struct afs_frame *f, struct field_job *j, char *err, size_t errlen)
{
	const char *s = afs_meta_get(f, "imax_a"), *masks;
	int len;
	unsigned code;
	if (f->axis[1].count != PLAN_CHANNELS)
		return afs_errf(r, err, errlen, "%lld channels, a plan has %d", (long long)f->axis[1].count, PLAN_CHANNELS);
	if (!s || !(strtod(s, NULL) > 0 && strtod(s, NULL) <= 5))
		return afs_errf(r, err, errlen, "no meta imax_a in (0, 5] A: the plan does not say its largest current");
	j->plan_imax_a = strtod(s, NULL);
	if (!(masks = afs_meta_get(f, "masks")))
		return 0;
	if (text_control_at(masks, &len, &code) >= 0)
		return afs_errf(r, err, errlen, "meta masks holds the control character 0x%02x: not a path a projector "
		                "should get", code);
	if (!*masks)
		return afs_errf(r, err, errlen, "meta masks is empty: not a path a projector should get");
	j->masks = xstrdup(masks);
	return 0;
}

static int plan_passes(struct afs_reader *r, struct field_job *j, double rate_hz, char *err, size_t errlen)
{
	char why[256];
	for (int p = 0; p < j->np; p++) {
		struct pass ps;
		if (pass_from_row(j->plan + (size_t)p * PLAN_CHANNELS, &ps, why, sizeof why) < 0)
			return afs_errf(r, err, errlen, "pass %d: %s", p + 1, why);
		if (ps.kind != SCHED_CURE && rate_hz < MIN_SAMPLES_PER_TURN * ps.freq)
			return afs_errf(r, err, errlen, "pass %d: a %g Hz field sampled at --rate %g Hz gets %.1f commands a "
			                "turn; at least %d are needed (--rate %g or more)", p + 1, ps.freq, rate_hz,
			                rate_hz / ps.freq, MIN_SAMPLES_PER_TURN, MIN_SAMPLES_PER_TURN * ps.freq);
	}
	return 0;
}

int field_job_read(struct afs_reader *r, double rate_hz, struct field_job *j, char *err, size_t errlen)
{
	struct afs_frame f, cf;
	double *mat;
	size_t n;
	int rc = -1;
	memset(j, 0, sizeof *j);
	if (afs_next(r, &f, "field-plan", err, errlen) < 0)
		return -1;
	if (plan_meta(r, &f, j, err, errlen) < 0 || !(j->plan = afs_read_all_f64(r, &f, &n, err, errlen)))
		goto done;
	j->np = (int)f.axis[0].count;
	if (plan_passes(r, j, rate_hz, err, errlen) < 0 || afs_next(r, &cf, "table", err, errlen) < 0)
		goto done;
	if (cf.axis[0].count != NMAG || cf.axis[1].count != 3)
		afs_errf(r, err, errlen, "the current matrix must be %d x 3 (a plan of protocol %d; make it again with "
		         "field-plan)", NMAG, FIELD_PROTOCOL_VERSION);
	else if ((mat = afs_read_all_f64(r, &cf, &n, err, errlen))) {
		for (int m = 0; m < NMAG * 3; m++)
			j->fit.M[m / 3][m % 3] = mat[m];
		j->fit.scale = 1, j->fit.imax = j->plan_imax_a;
		free(mat);
		rc = 0;
	}
	afs_frame_free(&cf);
done:
	afs_frame_free(&f);
	return rc;
}

void field_job_free(struct field_job *j)
{
	free(j->plan);
	free(j->masks);
	memset(j, 0, sizeof *j);
}

/* The announcement against what the run needs. */
static int check_announce(const struct field_announce *a, const struct handshake_opts *o, char *err, size_t errlen)
{
	const char *dev = o->device;
	ERRF_UNLESS(a->version == FIELD_PROTOCOL_VERSION && a->channels == NMAG, "%s: the controller speaks protocol %d "
	            "with %d channels; send-field speaks %d with %d: flash examples/firmware", dev, a->version,
	            a->channels, FIELD_PROTOCOL_VERSION, NMAG);
	ERRF_UNLESS(a->limit_ma >= lround(o->imax_a * 1e3), "%s: the controller's limit is %d mA, the plan needs %.0f mA "
	            "(meta imax_a; --imax %g scales the field down)", dev, a->limit_ma, o->imax_a * 1e3, a->limit_ma / 1e3);
	ERRF_UNLESS(a->watchdog_ms <= o->max_watchdog_ms, "%s: the controller's watchdog is %d ms, above the %g ms this "
	            "run allows (--max-watchdog): a host that dies would leave the magnets on that long", dev,
	            a->watchdog_ms, o->max_watchdog_ms);
	ERRF_UNLESS(a->cont_ma > 0 && a->tau_s > 0, "%s: the controller announces no coil rating (continuous %d mA, time "
	            "constant %d s)", dev, a->cont_ma, a->tau_s);
	if (a->trip != FIELD_TRIP_NONE && a->trip != FIELD_TRIP_IDLE)
		warn("%s: the controller had tripped before this run (%s); this run's handshake re-arms it", dev,
		     fp_trip_name(a->trip));
	return 0;
}

/* Each loop's measured resistance against the plan's current. */
static int check_loops(const struct field_calibration *cal, const struct handshake_opts *o, char *err, size_t errlen)
{
	const char *dev = o->device;
	double imax_ma = o->imax_a * 1e3;
	for (int m = 0; m < NMAG; m++) {
		double ohm = cal->dohm[m] / 10.0, full_ma = cal->supply_mv / ohm;
		ERRF_UNLESS(cal->dohm[m] != FIELD_OHM_UNKNOWN && cal->dohm[m] != 0, "%s: magnet %d carried no current at "
		            "calibration: an open coil, a dead driver or shunt", dev, m);
		/* the calibration reads a current to about 1% on a 10-bit ADC: a loop within 3%
		 * of the plan's current clips its peaks, by no more than that */
		if (full_ma < imax_ma && full_ma >= CAL_TOLERANCE * imax_ma)
			warn("%s: magnet %d's loop measures %.1f ohm at %.2f V: %.0f mA at full duty, %.1f%% short of "
			     "the plan's %.0f mA at its peaks", dev, m, ohm, cal->supply_mv / 1e3, full_ma,
			     100 * (1 - full_ma / imax_ma), imax_ma);
		ERRF_UNLESS(full_ma >= CAL_TOLERANCE * imax_ma, "%s: magnet %d's loop measures %.1f ohm at %.2f V, so it "
		            "drives at most %.0f mA; the plan needs %.0f mA (--imax %g scales the field down)", dev, m, ohm,
		            cal->supply_mv / 1e3, full_ma, imax_ma, floor(full_ma) / 1e3);
	}
	return 0;
}

int field_handshake(struct field_link *l, const struct handshake_opts *o, struct coil_heat *heat, char *err,
                    size_t errlen)
{
	const struct field_announce *a = link_announce(l, o->announce_ms);
	const struct field_calibration *cal;
	if (!a)
		return link_fault(l, err, errlen);
	if (check_announce(a, o, err, errlen) < 0)
		return -1;
	heat_init(heat, a->cont_ma / 1e3, a->tau_s);
	if (link_arm(l) < 0 || !(cal = link_calibrate(l, 2000)))
		return link_fault(l, err, errlen);
	if (check_loops(cal, o, err, errlen) < 0)
		return -1;
	if (isatty(STDERR_FILENO) && !quiet)
		fprintf(stderr, "send-field: %s: loops %.1f %.1f %.1f %.1f %.1f ohm at %.2f V\n", o->device,
		        cal->dohm[0] / 10.0, cal->dohm[1] / 10.0, cal->dohm[2] / 10.0, cal->dohm[3] / 10.0,
		        cal->dohm[4] / 10.0, cal->supply_mv / 1e3);
	return 0;
}

/* The projector command for one pass, run without a shell while the field is held;
 * a command that hangs is killed, at the timeout or sooner when the held field
 * would heat a coil past its rating (heat_s, negative for never). */
static int run_projector(struct field_link *l, const struct field_run_opts *o, int pass, const char *mask,
                         double heat_s, char *err, size_t errlen)
{
	const char *prog = o->projector;
	double timeout_s = o->projector_timeout_s;
	char num[16];
	char *av[] = {(char *)prog, num, (char *)mask, NULL};
	long long end, next = link_now_ns();
	int pid, st;
	snprintf(num, sizeof num, "%d", pass);
	ERRF_UNLESS((pid = fork()) >= 0, "cannot start the projector command: %s", strerror(errno));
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
				ERRF("pass %d: the projector command %s did not finish within %.3g s, as long as the held field "
				     "may heat the coils (their rating and time constant, announced by the controller)", pass,
				     prog, timeout_s);
			ERRF("pass %d: the projector command %s did not finish within %g s (--projector-timeout)", pass, prog,
			     timeout_s);
		}
		next += (long long)(1e9 / o->rate_hz);
		if (link_hold(l) < 0 || link_wait(l, next) < 0)
			return link_fault(l, err, errlen);
	}
	link_child(0);
	ERRF_UNLESS(WIFEXITED(st) && WEXITSTATUS(st) == 0, "pass %d: the projector command %s %s %s failed (%s %d)", pass,
	            prog, num, mask, WIFEXITED(st) ? "exit status" : "signal", WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st));
	return 0;
}

/* The currents for field B (mT, its direction and size), led by the drivers' RC lag
 * and scaled down together, keeping the direction, when one would pass imax_a. */
/* What carries from one frame to the next over the whole run. */
struct run_state {
	struct coil_heat *heat;
	long long next_ns; /* the frame clock's next tick */
	double prev_a[NMAG]; /* the last frame's wanted currents, for the RC lead */
	int scaled; /* frames scaled down to imax_a so far */
};

static void step_currents(const struct field_job *j, const struct field_run_opts *o, const double B[3],
                          struct run_state *rs, int pass, short mA[NMAG])
{
	double len = sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]), cur[NMAG], d[3], cmd[NMAG], big = 0;
	int m;
	if (len > 0) {
		d[0] = B[0] / len, d[1] = B[1] / len, d[2] = B[2] / len;
		field_currents(&j->fit, d, cur);
	} else {
		memset(cur, 0, sizeof cur);
	}
	for (m = 0; m < NMAG; m++) {
		/* the first-order RC filter lags: lead it by tau dI/dt */
		double want = cur[m] * len;
		cmd[m] = want + o->rctau_s * (want - rs->prev_a[m]) * o->rate_hz;
		rs->prev_a[m] = want;
		big = fmax(big, fabs(cmd[m]));
	}
	/* over by less than the protocol's 1 mA is rounding */
	if (big > o->imax_a + 5e-4 && !rs->scaled++)
		warn("pass %d: %.0f mA asked of a magnet; all five scaled by %.3f to %.0f mA, keeping the field's direction",
		     pass + 1, big * 1e3, o->imax_a / big, o->imax_a * 1e3);
	for (m = 0; m < NMAG; m++)
		mA[m] = (short)lround((big > o->imax_a ? cmd[m] * o->imax_a / big : cmd[m]) * 1e3);
}

/* One pass: its alignment, the UV on for its cure, off at its end. */
static int run_pass(struct field_link *l, const struct field_job *j, const struct field_run_opts *o,
                    const struct pass *ps, int p, struct run_state *rs)
{
	unsigned char on = 1, off = 0;
	long nk = lround((ps->align_s + ps->cure_s) * o->rate_hz);
	for (long k = 0; k < nk; k++) {
		double B[3];
		short mA[NMAG];
		if (k == lround(ps->align_s * o->rate_hz) && ps->cure_s > 0 && link_send(l, FIELD_PROJECTOR, &on, 1) < 0)
			return -1;
		schedule_field(ps, k / o->rate_hz, B);
		step_currents(j, o, B, rs, p, mA);
		if (link_set(l, mA) < 0)
			return -1;
		heat_step(rs->heat, mA, 1 / o->rate_hz);
		if (o->timed)
			rs->next_ns += (long long)(1e9 / o->rate_hz);
		if (link_wait(l, o->timed ? rs->next_ns : 0) < 0)
			return -1;
	}
	return ps->cure_s > 0 ? link_send(l, FIELD_PROJECTOR, &off, 1) : 0;
}

int field_run(struct field_link *l, const struct field_job *j, const struct field_run_opts *o,
              struct coil_heat *heat, char *err, size_t errlen)
{
	struct run_state rs = {.heat = heat, .next_ns = link_now_ns()};
	for (int p = 0; p < j->np; p++) {
		struct pass ps;
		char why[256];
		/* field_job_read checked every row */
		pass_from_row(j->plan + (size_t)p * PLAN_CHANNELS, &ps, why, sizeof why);
		if (o->projector && ps.kind != SCHED_RESET) {
			char mask[4096];
			/* a path always starts with / or ./, so it is never an option and never the
			 * word white */
			if (j->masks && ps.kind != SCHED_CURE)
				snprintf(mask, sizeof mask, "%s%s-%02d.png", j->masks[0] == '/' ? "" : "./", j->masks, p);
			else
				snprintf(mask, sizeof mask, "white");
			if (run_projector(l, o, p, mask, heat_seconds_left(heat, l->last_set_mA), err, errlen) < 0)
				return -1;
			/* the pass's clock starts now, not when the command began */
			rs.next_ns = link_now_ns();
		}
		if (run_pass(l, j, o, &ps, p, &rs) < 0)
			return link_fault(l, err, errlen);
		progress("passes", p + 1, j->np);
	}
	progress_end();
	return 0;
}

/* "N of M frames refused by the controller (k checksum error, ...)" */
void field_report_refusals(const struct field_link *l)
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
