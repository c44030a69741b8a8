/* field_acks.h: the host's reading of what the controller says (formats/field-protocol.md):
 * acknowledgements, each with its checksum, matched to the frames sent, and the
 * controller's announcement of itself. */
#ifndef APPFAB_FIELD_ACKS_H
#define APPFAB_FIELD_ACKS_H

enum { ACK_NONE = 0xFF };   /* status of a frame whose own answer never came */

struct field_announce {
	int version, channels;
	int limit_ma, watchdog_ms;
	int armed, trip;              /* FIELD_TRIP_*: why it is disarmed */
	int cont_ma, tau_s;           /* the coils' continuous rating and thermal time constant */
};

/* The controller's measurement of its loops (answer to FIELD_CALIBRATE). */
struct field_calibration {
	int dohm[5];                  /* 0.1 ohm, FIELD_OHM_UNKNOWN for an open loop */
	int supply_mv;
};

struct field_acks {
	double sent_ms[256];        /* when each sequence number was last sent */
	unsigned char pending[256];
	unsigned char status[256];  /* the last answer to each: 0 ok, else refused, or ACK_NONE */
	unsigned char buf[16];
	int nb;
	long sent, acked, refused, unknown;   /* unknown: answers to frames not pending */
	long refused_as[8];                   /* refusals by status (FIELD_BADCRC ...) */
	int last_refusal;                     /* the status of the latest refusal */
	long corrupt;                         /* answers that failed their checksum */
	long unanswered;                      /* frames overtaken by a later answer */
	int refused_run;                      /* refusals in a row */
	int announced;                        /* announcements come so far */
	struct field_announce an;
	int calibrated;                       /* calibration messages come so far */
	struct field_calibration cal;
};

void acks_init(struct field_acks *a);
void acks_sent(struct field_acks *a, unsigned char seq, double now_ms);
/* Feeds bytes read from the device. Bytes before a start byte are skipped; a message
 * whose checksum fails is counted and the search goes on from its second byte. An
 * answer to frame s settles every frame sent before s that is still waiting: the
 * controller has seen later commands, which replace them. */
void acks_feed(struct field_acks *a, const unsigned char *p, int n);
/* Age in ms of the oldest unanswered frame, or -1 when none waits; its sequence
 * number in *seq. */
double acks_oldest(const struct field_acks *a, double now_ms, int *seq);

#endif
