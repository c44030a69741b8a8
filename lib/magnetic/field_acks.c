/* field_acks.c: matching acknowledgements to the frames sent. Sequence numbers wrap
 * at 256; at 100 Hz and a 100 ms timeout no more than a few dozen are ever in flight,
 * so a table indexed by the number is enough, and "sent before s" is the 127 numbers
 * below s. */
#include <string.h>

#include "field_acks.h"
#include "field_protocol.h"

void acks_init(struct field_acks *a) { memset(a, 0, sizeof *a); }

void acks_sent(struct field_acks *a, unsigned char seq, double now_ms)
{
	a->sent_ms[seq] = now_ms;
	a->pending[seq] = 1;
	a->status[seq] = ACK_NONE;
	a->sent++;
}

static void answered(struct field_acks *a, unsigned char s, unsigned char st)
{
	int k;
	if (!a->pending[s]) {
		a->unknown++;
		return;
	}
	a->pending[s] = 0;
	a->status[s] = st;
	if (st == FIELD_OK) {
		a->acked++;
		a->refused_run = 0;
	} else {
		a->refused++;
		a->refused_run++;
		a->refused_as[st & 7]++;
		a->last_refusal = st;
	}
	for (k = 1; k < 128; k++) {
		unsigned char t = (unsigned char)(s - k);
		if (a->pending[t])
			a->pending[t] = 0, a->unanswered++;
	}
}

static int u16(const unsigned char *p) { return p[0] | p[1] << 8; }

static int message_len(unsigned char start)
{
	return start == FIELD_ACK ? FIELD_ACK_LEN : start == FIELD_ANNOUNCE ? FIELD_ANNOUNCE_LEN
	     : start == FIELD_CALIBRATION ? FIELD_CALIBRATION_LEN : 0;
}

void acks_feed(struct field_acks *a, const unsigned char *p, int n)
{
	int i, len;
	for (i = 0; i < n; i++) {
		if (a->nb == 0 && !message_len(p[i]))
			continue;
		a->buf[a->nb++] = p[i];
		len = message_len(a->buf[0]);
		if (a->nb < len)
			continue;
		if (fp_crc8(a->buf + 1, len - 2) != a->buf[len - 1]) {
			/* a corrupted message: read its bytes again from the second on */
			unsigned char rest[16];
			a->corrupt++;
			memcpy(rest, a->buf + 1, (size_t)(len - 1));
			a->nb = 0;
			acks_feed(a, rest, len - 1);
			continue;
		}
		a->nb = 0;
		if (a->buf[0] == FIELD_ACK) {
			answered(a, a->buf[1], a->buf[2]);
		} else if (a->buf[0] == FIELD_ANNOUNCE) {
			a->announced++;
			a->an.version = a->buf[1];
			a->an.channels = a->buf[2];
			a->an.limit_ma = u16(a->buf + 3);
			a->an.watchdog_ms = u16(a->buf + 5);
			a->an.armed = a->buf[7], a->an.trip = a->buf[8];
			a->an.cont_ma = u16(a->buf + 9);
			a->an.tau_s = u16(a->buf + 11);
		} else {
			int m;
			a->calibrated++;
			for (m = 0; m < 5; m++)
				a->cal.dohm[m] = u16(a->buf + 1 + 2 * m);
			a->cal.supply_mv = u16(a->buf + 11);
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
