/* field_acks.h: the host's bookkeeping of the controller's acknowledgements
 * (formats/field-protocol.md): which frames are still unanswered, and since when. */
#ifndef APPFAB_FIELD_ACKS_H
#define APPFAB_FIELD_ACKS_H

struct field_acks {
	double sent_ms[256];        /* when each sequence number was last sent */
	unsigned char pending[256];
	unsigned char status[256];  /* the last answer to each: 0 ok, else refused */
	unsigned char buf[3];
	int nb;
	long sent, acked, refused, unknown;   /* unknown: answers to frames not pending */
	int refused_run;                      /* refusals in a row */
};

void acks_init(struct field_acks *a);
void acks_sent(struct field_acks *a, unsigned char seq, double now_ms);
/* Feeds bytes read from the device; bytes before an acknowledgement's start byte
 * are skipped. */
void acks_feed(struct field_acks *a, const unsigned char *p, int n);
/* Age in ms of the oldest unanswered frame, or -1 when none waits; its sequence
 * number in *seq. */
double acks_oldest(const struct field_acks *a, double now_ms, int *seq);

#endif
