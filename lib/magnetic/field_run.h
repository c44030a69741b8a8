/* field_run.h: a field plan run on the controller (send-field(1)): the plan read
 * and checked whole before the first frame, the controller's handshake, the passes
 * sampled into currents, and the projector command each pass takes; and the
 * command stream read back (field_decode.c). Every function returns -1 with the
 * message in err; a fault of the link leaves its kind in the link too
 * (field_link.h: broken_pipe), and the caller's exit zeroes the magnets. */
#ifndef APPFAB_FIELD_RUN_H
#define APPFAB_FIELD_RUN_H
#include <stdio.h>

#include "afs.h"
#include "coil_heat.h"
#include "field_link.h"
#include "magnet.h"

struct field_job {
	int np;                  /* passes */
	double *plan;            /* np x PLAN_CHANNELS */
	struct field_fit fit;    /* the plan's current matrix */
	double plan_imax_a;      /* meta imax_a: its largest current */
	char *masks;             /* meta masks (a path prefix), or NULL */
};

/* Reads a field-plan stream and checks it all: its channels, imax_a, masks, every
 * pass, and that rate_hz samples each rotating field at least 10 times a turn. */
int field_job_read(struct afs_reader *r, double rate_hz, struct field_job *j, char *err, size_t errlen);
void field_job_free(struct field_job *j);

/* The controller's half of the handshake: who it is, armed, its loops measured;
 * anything that cannot carry imax_a safely ends the run before a coil is driven.
 * heat gets the coils' announced rating. */
struct handshake_opts {
	const char *device;
	double imax_a;
	double announce_ms;       /* how long the controller may take to answer */
	double max_watchdog_ms;   /* the longest watchdog a run accepts */
};
int field_handshake(struct field_link *l, const struct handshake_opts *o, struct coil_heat *heat, char *err,
                    size_t errlen);

struct field_run_opts {
	double rate_hz, imax_a;
	double rctau_s;           /* the drivers' RC lag, led by tau dI/dt */
	const char *projector;    /* a command run before each pass, or NULL */
	double projector_timeout_s;
	int timed;                /* frames on the clock (a device, or --realtime) */
};
/* Every pass of the job as frames on l, the projector command before each. */
int field_run(struct field_link *l, const struct field_job *j, const struct field_run_opts *o,
              struct coil_heat *heat, char *err, size_t errlen);

/* A warning when the controller refused frames or answers came corrupted: how many
 * of how many, and why. */
void field_report_refusals(const struct field_link *l);

/* The command stream in (named name) as a table on out: seq, cmd, five currents. */
int field_decode(FILE *in, const char *name, FILE *out, char *err, size_t errlen);

#endif
