/* field_schedule.h: the time-varying fields of thesis 3.6, as fractions of the full field. */
#ifndef APPFAB_SCHEDULE_H
#define APPFAB_SCHEDULE_H

enum { SCHED_RESET, SCHED_CIRCULAR, SCHED_SPIRAL, SCHED_LINE, SCHED_CURE };
#define PLAN_CHANNELS 12

struct pass {
	int kind;
	double n[3];        /* perceived normal (circular, spiral) */
	double intensity;   /* fraction of the full field, (0, 1] */
	double tau;         /* spiral threshold, [0, 1] */
	double a[3];        /* line tangent */
	double freq;        /* Hz */
	double align_s, cure_s;
};

extern const char *const plan_channels[PLAN_CHANNELS];
const char *schedule_name(int kind);
/* The field at time t (s) since the pass began: direction times intensity. The cure
 * phase keeps the alignment field on; SCHED_CURE has none. */
void schedule_field(const struct pass *p, double t, double B[3]);
void pass_to_row(const struct pass *p, double *row);
/* Checks the ranges; 0 or -1 with a reason. */
int pass_from_row(const double *row, struct pass *p, char *err, unsigned long errlen);

/* On standard error, for the person at the printer: passes by schedule, tilt range,
 * printing time of a plan of np rows. */
void schedule_summary(const double *plan, int np);

#endif
