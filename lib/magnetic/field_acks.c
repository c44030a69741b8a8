/* field_acks.c: matching acknowledgements to the frames sent. Sequence numbers wrap
 * at 256; at 100 Hz and a 100 ms timeout no more than a few dozen are ever in flight,
 * so a table indexed by the number is enough. */
#include <string.h>

#include "field_acks.h"
#include "field_protocol.h"

void acks_init(struct field_acks *a) { memset(a, 0, sizeof *a); }

void acks_sent(struct field_acks *a, unsigned char seq, double now_ms)
{
	a->sent_ms[seq] = now_ms;
	a->pending[seq] = 1;
	a->sent++;
}

void acks_feed(struct field_acks *a, const unsigned char *p, int n)
{
	int i;
	for (i = 0; i < n; i++) {
		if (a->nb == 0 && p[i] != FIELD_ACK)
			continue;
		a->buf[a->nb++] = p[i];
		if (a->nb < 3)
			continue;
		a->nb = 0;
		if (!a->pending[a->buf[1]]) {
			a->unknown++;
			continue;
		}
		a->pending[a->buf[1]] = 0;
		a->status[a->buf[1]] = a->buf[2];
		if (a->buf[2] == 0) {
			a->acked++;
			a->refused_run = 0;
		} else {
			a->refused++;
			a->refused_run++;
		}
	}
}

double acks_oldest(const struct field_acks *a, double now_ms, int *seq)
{
	double age = -1;
	int s;
	for (s = 0; s < 256; s++)
		if (a->pending[s] && now_ms - a->sent_ms[s] > age)
			age = now_ms - a->sent_ms[s], *seq = s;
	return age;
}
