/* field_link.h: the host's end of the link to the field controller
 * (formats/field-protocol.md), written as if a person stood beside the magnets.
 *
 * Every way out passes through one zeroing path: a zero frame and a projector-off
 * frame, confirmed by the controller's acknowledgements or sent again (five times).
 * Signals that end a process are held (blocked) from link_hold_signals() on and taken
 * only at the link's own checkpoints, between frames, so none can split a frame or
 * interrupt the zeroing; the synchronous ones (a crash) finish the frame in flight
 * and send the zero frames from their handler. exit() and die() zero through
 * atexit.
 *
 * A fault (a silent, refusing or tripped controller, a late frame, a write error)
 * returns -1 (NULL) with the message in l->err; the caller ends the run, whose exit
 * zeroes. A held signal is the one way the link ends the process itself: after the
 * zeroing, with the status its default action would have given (128 + signal). */
#ifndef APPFAB_FIELD_LINK_H
#define APPFAB_FIELD_LINK_H
#include <signal.h>
#include <stddef.h>

#include "field_acks.h"

struct field_link {
	int fd;
	const char *name;
	int tracking;            /* a device that answers */
	double ack_timeout_ms;
	double late_bound_ms;    /* a frame later than this ends the run (0: no bound) */
	unsigned char seq;
	struct field_acks acks;
	unsigned char last_set[10];   /* the last currents sent, for holding the field */
	short last_set_mA[5];         /* the same, as numbers */
	char err[512];                /* the last fault's message */
	int broken_pipe;              /* the fault was a closed pipe (quiet, exit 1) */
};

/* Blocks the terminating signals (those not ignored at start) and installs the crash
 * handlers; the link's checkpoints take them from then on. */
int link_hold_signals(char *err, size_t errlen);
/* The signal set held, for a child that must start without it. */
const sigset_t *link_held_signals(void);
/* A device opened raw at baud (non-blocking, close-on-exec), or standard output
 * (--dry-run: the frames as bytes). */
int link_open_device(struct field_link *l, const char *dev, long baud, double ack_timeout_ms, int tracking);
void link_open_stdout(struct field_link *l);
/* Asks the controller who it is (identify frames, every 250 ms, the first ones
 * lost while a reset board boots) and waits at most timeout_ms; NULL if nothing
 * answers. */
const struct field_announce *link_announce(struct field_link *l, double timeout_ms);
/* The handshake's second half: arms the controller (clears a latched trip and its
 * sequence state). Only a run's start calls it: a tripped controller stays off. */
int link_arm(struct field_link *l);
/* Asks the controller to measure its loops (each coil in turn at a small current);
 * waits at most timeout_ms for the answer. */
const struct field_calibration *link_calibrate(struct field_link *l, double timeout_ms);
/* One frame, tracked for its answer. */
int link_send(struct field_link *l, int cmd, const unsigned char *pay, int len);
int link_set(struct field_link *l, const short mA[5]);
/* Sends the last currents again: holds the field and keeps the watchdog fed. */
int link_hold(struct field_link *l);
/* A checkpoint until the monotonic time deadline_ns (0: just once): answers read,
 * a silent, refusing or tripped controller ends the run, so does reaching the
 * deadline later than late_bound_ms, and a held signal ends it through the zeroing
 * path with status 128 + signal (a stop signal: zeroed, stopped, then -1 when
 * continued). */
int link_wait(struct field_link *l, long long deadline_ns);
long long link_now_ns(void);
/* Registers a child to be killed (its process group) when a signal ends the run. */
void link_child(int pid);
/* The zeroing path: 0 when the controller confirmed both frames (or nothing answers
 * on this link), -1 when five tries went unconfirmed. Once done it is not repeated. */
int link_safe_stop(struct field_link *l);

#endif
