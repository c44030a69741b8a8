/* field_controller.h: the field controller of formats/field-protocol.md, written once
 * for the microcontroller (examples/firmware/field.ino), its host test
 * (examples/firmware/host_test.c) and the simulator (field-sim): frame parsing,
 * checksums, sequence numbers, acknowledgements, the announcement, the watchdog, the
 * current limit and the direction-to-currents map. Plain C99 and C++, no appfab
 * library: the firmware includes it alone. The board supplies struct fc_board. */
#ifndef FIELD_CONTROLLER_H
#define FIELD_CONTROLLER_H
#include <stdint.h>

#define FC_VERSION 2   /* formats/field-protocol.md's protocol version */
#define FC_CHANNELS 5

enum { FC_OK = 0, FC_BADCRC = 1, FC_UNKNOWN = 2, FC_STALE = 3 };

struct fc_board {
	void (*set_current)(void *ctx, int magnet, int16_t mA);   /* signed: direction + duty */
	void (*projector)(void *ctx, int on);
	void (*send)(void *ctx, const uint8_t *p, int n);          /* bytes to the host */
	uint32_t (*millis)(void *ctx);
	void *ctx;
	/* The driver's limit in mA of real current: no channel is ever driven beyond it,
	 * whatever a host or a header says. */
	uint16_t limit_mA;
	uint16_t watchdog_ms;
	/* Currents (A) at full intensity per unit field direction (field.h's
	 * field_matrix), or 0: then direction commands are refused. */
	const float (*matrix)[3];
};

struct controller {
	const struct fc_board *b;
	uint8_t buf[32];
	int n;
	uint32_t last_valid;
	int16_t cur[FC_CHANNELS];
	uint8_t proj;
	uint8_t have_seq, last_seq;
	/* the last frame taken apart, for a simulator's log */
	uint8_t seq, cmd, status;
};

static inline uint8_t fc_crc8(const uint8_t *p, int n)
{
	uint8_t c = 0;
	int i, k;
	for (i = 0; i < n; i++)
		for (c ^= p[i], k = 0; k < 8; k++)
			c = c & 0x80 ? (uint8_t)(c << 1 ^ 0x07) : (uint8_t)(c << 1);
	return c;
}

/* Any output on: what the watchdog guards, the projector included. */
static inline int fc_live(const struct controller *c)
{
	int m;
	for (m = 0; m < FC_CHANNELS; m++)
		if (c->cur[m])
			return 1;
	return c->proj;
}

static inline void fc_projector(struct controller *c, int on)
{
	c->proj = (uint8_t)(on != 0);
	c->b->projector(c->b->ctx, c->proj);
}

/* Five currents at once. Past the limit all five shrink by one factor, so the field
 * keeps its direction and only loses strength. */
static inline void fc_apply(struct controller *c, const long want[FC_CHANNELS])
{
	long big = 0, lim = c->b->limit_mA;
	int m;
	for (m = 0; m < FC_CHANNELS; m++)
		if ((want[m] < 0 ? -want[m] : want[m]) > big)
			big = want[m] < 0 ? -want[m] : want[m];
	for (m = 0; m < FC_CHANNELS; m++) {
		long v = big > lim ? want[m] * lim / big : want[m];   /* truncates towards zero */
		c->cur[m] = (int16_t)v;
		c->b->set_current(c->b->ctx, m, c->cur[m]);
	}
}

static inline void fc_zero(struct controller *c)
{
	static const long z[FC_CHANNELS] = {0, 0, 0, 0, 0};
	fc_apply(c, z);
	fc_projector(c, 0);
}

/* 0x5B, version, channels, limit (u16 mA), watchdog (u16 ms), CRC-8 of bytes 1..6. */
static inline void fc_announce(struct controller *c)
{
	uint8_t a[8] = {0x5B, FC_VERSION, FC_CHANNELS, (uint8_t)(c->b->limit_mA & 0xff), (uint8_t)(c->b->limit_mA >> 8),
	                (uint8_t)(c->b->watchdog_ms & 0xff), (uint8_t)(c->b->watchdog_ms >> 8), 0};
	a[7] = fc_crc8(a + 1, 6);
	c->b->send(c->b->ctx, a, 8);
}

static inline void fc_init(struct controller *c, const struct fc_board *b)
{
	c->b = b;
	c->n = 0;
	c->have_seq = 0;
	c->last_valid = b->millis(b->ctx);
	fc_zero(c);
	fc_announce(c);
}

static inline int16_t fc_i16(const uint8_t *p) { return (int16_t)(p[0] | p[1] << 8); }

static inline void fc_frame(struct controller *c)
{
	uint8_t *f = c->buf, len = f[3], ack[4] = {0x5A, f[1], FC_OK, 0};
	uint8_t ahead = (uint8_t)(f[1] - c->last_seq);
	long want[FC_CHANNELS];
	int m;
	c->seq = f[1], c->cmd = f[2];
	if (fc_crc8(f + 1, 3 + len) != f[4 + len]) {
		ack[2] = FC_BADCRC;
	} else if (f[2] == 5 && len == 0) {
		/* identify: the announcement is the answer */
		c->status = FC_OK;
		fc_announce(c);
		return;
	} else if (c->have_seq && (ahead == 0 || ahead >= 128)) {
		/* a repeat or an old frame overtaken by newer ones: never applied */
		ack[2] = FC_STALE;
	} else if (f[2] == 1 && len == 10) {
		for (m = 0; m < FC_CHANNELS; m++)
			want[m] = fc_i16(f + 4 + 2 * m);
		fc_apply(c, want);
	} else if (f[2] == 2 && len == 0) {
		fc_zero(c);
	} else if (f[2] == 3 && len == 1) {
		fc_projector(c, f[4] != 0);
	} else if (f[2] == 4 && len == 7 && c->b->matrix) {
		float d[3] = {fc_i16(f + 4) / 10000.f, fc_i16(f + 6) / 10000.f, fc_i16(f + 8) / 10000.f}, k = f[10] / 255.f * 1000;
		for (m = 0; m < FC_CHANNELS; m++) {
			float a = (c->b->matrix[m][0] * d[0] + c->b->matrix[m][1] * d[1] + c->b->matrix[m][2] * d[2]) * k;
			want[m] = (long)(a < 0 ? a - 0.5f : a + 0.5f);
		}
		fc_apply(c, want);
	} else {
		ack[2] = FC_UNKNOWN;
	}
	if (ack[2] == FC_OK) {
		c->last_valid = c->b->millis(c->b->ctx);
		c->have_seq = 1, c->last_seq = f[1];
	}
	c->status = ack[2];
	ack[3] = fc_crc8(ack + 1, 2);
	c->b->send(c->b->ctx, ack, 4);
}

/* Feeds one received byte; returns 1 when it completed a frame (c->seq, cmd, status
 * tell which and how it went). */
static inline int fc_byte(struct controller *c, uint8_t byte)
{
	if (c->n == 0 && byte != 0xA5)
		return 0;
	c->buf[c->n++] = byte;
	if (c->n >= 4 && (c->buf[3] > 20 || c->n == 5 + c->buf[3])) {
		int whole = c->buf[3] <= 20;
		if (whole)
			fc_frame(c);
		c->n = 0;
		return whole;
	}
	return 0;
}

/* Call often: zeroes every output, the projector too, when the host has been silent
 * too long; returns 1 when it did. */
static inline int fc_poll(struct controller *c)
{
	if (fc_live(c) && (uint32_t)(c->b->millis(c->b->ctx) - c->last_valid) > c->b->watchdog_ms) {
		fc_zero(c);
		return 1;
	}
	return 0;
}

#endif
