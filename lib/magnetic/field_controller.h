/* field_controller.h: the field controller of formats/field-protocol.md, written once
 * for the microcontroller (examples/firmware/field.ino), its host test
 * (tests/firmware/host_test.c) and the simulator (field-sim): frame parsing,
 * checksums, sequence numbers, acknowledgements, the announcement, the arming
 * handshake, the trips (host silent, over-current, coil heat, supply) that latch until
 * a new handshake, the current limit in measured milliamperes and the
 * direction-to-currents map. Plain C99 and C++, no appfab library: the firmware
 * includes it alone. The board supplies struct fc_board. */
#ifndef FIELD_CONTROLLER_H
#define FIELD_CONTROLLER_H
#include <stdint.h>

#define FC_VERSION 3   /* formats/field-protocol.md's protocol version */
#define FC_CHANNELS 5
/* A frame's bytes come within 1.3 ms at 115200 baud: a half frame older than this
 * is a host that died mid-frame, and its bytes are not the start of the next. */
#define FC_BYTE_TIMEOUT_MS 20
/* Measured current past the limit by this share trips the controller: the RC
 * filter's ripple and the shunt's tolerance stay inside it. */
#define FC_OVERCURRENT_PCT 110
/* Calibration drives each coil in turn at this current (by the nominal loop) and
 * waits for the RC filter and the coil to settle before reading the shunt: high
 * enough that a 10-bit ADC reads it to about 1%, brief enough (40 ms) not to warm. */
#define FC_CAL_MA 250
#define FC_CAL_SETTLE_MS 40
#define FC_DUTY_MAX 255
#define FC_OHM_UNKNOWN 0xFFFF   /* calibration read no current: an open loop */

enum { FC_OK = 0, FC_BADCRC = 1, FC_UNKNOWN = 2, FC_STALE = 3, FC_DISARMED = 4, FC_BUSY = 5 };
/* Why the controller is disarmed: 0 only at power-on, before any handshake. */
enum { FC_TRIP_NONE = 0, FC_TRIP_WATCHDOG = 1, FC_TRIP_OVERCURRENT = 2, FC_TRIP_HEAT = 3, FC_TRIP_SUPPLY = 4,
       FC_TRIP_RESET = 5, FC_TRIP_IDLE = 6 };
enum { FC_SET = 1, FC_ZERO = 2, FC_PROJECTOR = 3, FC_DIRECTION = 4, FC_IDENTIFY = 5, FC_CALIBRATE = 6, FC_ARM = 7 };
enum { FC_ACK = 0x5A, FC_ANNOUNCE = 0x5B, FC_CALIBRATION = 0x5C };

struct fc_board {
	/* signed duty, -255..255: the sign is the direction pin, the size the PWM */
	void (*set_duty)(void *ctx, int magnet, int16_t duty);
	void (*projector)(void *ctx, int on);
	void (*send)(void *ctx, const uint8_t *p, int n);   /* bytes to the host */
	uint32_t (*millis)(void *ctx);
	/* the shunt's reading of one coil's current (its size, mA), and the supply (mV) */
	uint16_t (*sense_mA)(void *ctx, int magnet);
	uint16_t (*supply_mV)(void *ctx);
	void *ctx;
	/* The coils' rating in mA of measured current: no command drives beyond it,
	 * whatever a host or a header says, and a measurement past it trips. */
	uint16_t limit_mA;
	uint16_t watchdog_ms;
	uint16_t loop_nominal_dohm;   /* coil and filter (0.1 ohm) until calibrated */
	uint16_t supply_min_mV, supply_max_mV;
	/* Heating: the coil's continuous rating and thermal time constant. The filtered
	 * I^2 (first order, tau) past cont^2 is a coil hotter than its rating. */
	uint16_t cont_mA, tau_s;
	uint8_t boot_trip;            /* FC_TRIP_RESET after a hardware-watchdog reset */
	/* Currents (A) at full intensity per unit field direction (field.h's
	 * field_matrix), or 0: then direction commands are refused. */
	const float (*matrix)[3];
};

struct controller {
	const struct fc_board *b;
	uint8_t buf[32];
	int n;
	uint32_t last_valid, last_byte, last_tick;
	int16_t cur[FC_CHANNELS];      /* commanded, mA */
	uint16_t loop_dohm[FC_CHANNELS];
	uint16_t meas_mA[FC_CHANNELS];
	float heat_A2[FC_CHANNELS];    /* filtered I^2 */
	uint16_t supply;               /* mV, the last reading */
	uint8_t proj, armed, trip, have_seq, last_seq, sense_at;
	uint8_t cal;                   /* 0 idle; k: calibrating coil k - 1 */
	uint32_t cal_t;
	uint16_t cal_dohm[FC_CHANNELS];
	long dropped;                  /* half frames dropped after the byte timeout */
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
	return c->proj || c->cal;
}

static inline void fc_projector(struct controller *c, int on)
{
	c->proj = (uint8_t)(on != 0);
	c->b->projector(c->b->ctx, c->proj);
}

/* The duty that drives mA through the coil's loop at the supply measured now. */
static inline int16_t fc_duty(const struct controller *c, int m, long mA)
{
	long a = mA < 0 ? -mA : mA, v = c->supply > 1000 ? c->supply : 1000;
	long d = (a * c->loop_dohm[m] * FC_DUTY_MAX + 5 * v) / (10 * v);
	if (d > FC_DUTY_MAX)
		d = FC_DUTY_MAX;
	return (int16_t)(mA < 0 ? -d : d);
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
		c->b->set_duty(c->b->ctx, m, fc_duty(c, m, v));
	}
}

static inline void fc_zero(struct controller *c)
{
	static const long z[FC_CHANNELS] = {0, 0, 0, 0, 0};
	c->cal = 0;
	fc_apply(c, z);
	fc_projector(c, 0);
}

/* Everything off, and nothing on again before a new handshake (FC_ARM). */
static inline void fc_trip(struct controller *c, uint8_t cause)
{
	fc_zero(c);
	c->armed = 0;
	c->trip = cause;
}

static inline void fc_put16(uint8_t *p, unsigned v) { p[0] = (uint8_t)(v & 0xff), p[1] = (uint8_t)(v >> 8); }

/* 0x5B, version, channels, limit (mA), watchdog (ms), armed, trip, continuous rating
 * (mA), thermal time constant (s), CRC-8 of bytes 1..12. */
static inline void fc_announce(struct controller *c)
{
	uint8_t a[14] = {FC_ANNOUNCE, FC_VERSION, FC_CHANNELS};
	fc_put16(a + 3, c->b->limit_mA);
	fc_put16(a + 5, c->b->watchdog_ms);
	a[7] = c->armed, a[8] = c->trip;
	fc_put16(a + 9, c->b->cont_mA);
	fc_put16(a + 11, c->b->tau_s);
	a[13] = fc_crc8(a + 1, 12);
	c->b->send(c->b->ctx, a, 14);
}

/* 0x5C, five loop resistances (0.1 ohm, 0xFFFF for no current), the supply (mV),
 * CRC-8 of bytes 1..12. */
static inline void fc_send_calibration(struct controller *c)
{
	uint8_t a[14] = {FC_CALIBRATION};
	int m;
	for (m = 0; m < FC_CHANNELS; m++)
		fc_put16(a + 1 + 2 * m, c->cal_dohm[m]);
	fc_put16(a + 11, c->supply);
	a[13] = fc_crc8(a + 1, 12);
	c->b->send(c->b->ctx, a, 14);
}

static inline void fc_init(struct controller *c, const struct fc_board *b)
{
	int m;
	c->b = b;
	c->n = 0;
	c->have_seq = 0, c->armed = 0, c->trip = b->boot_trip, c->cal = 0, c->dropped = 0;
	c->last_valid = c->last_byte = c->last_tick = b->millis(b->ctx);
	c->supply = b->supply_mV(b->ctx);
	for (m = 0; m < FC_CHANNELS; m++)
		c->loop_dohm[m] = b->loop_nominal_dohm, c->heat_A2[m] = 0, c->meas_mA[m] = 0;
	fc_zero(c);
	fc_announce(c);
}

static inline int16_t fc_i16(const uint8_t *p) { return (int16_t)(p[0] | p[1] << 8); }

/* Applies one checked command (anything but off only when armed); returns its status. */
static inline uint8_t fc_command(struct controller *c, const uint8_t *f)
{
	uint8_t len = f[3];
	long want[FC_CHANNELS];
	int m;
	if (f[2] == FC_ZERO && len == 0) {
		fc_zero(c);
	} else if (f[2] == FC_PROJECTOR && len == 1) {
		fc_projector(c, f[4] != 0);
	} else if ((f[2] == FC_SET && len == 10) || (f[2] == FC_DIRECTION && len == 7 && c->b->matrix) ||
	           (f[2] == FC_CALIBRATE && len == 0)) {
		if (c->cal)
			return FC_BUSY;
		if (f[2] == FC_SET) {
			for (m = 0; m < FC_CHANNELS; m++)
				want[m] = fc_i16(f + 4 + 2 * m);
		} else if (f[2] == FC_DIRECTION) {
			float d[3] = {fc_i16(f + 4) / 10000.f, fc_i16(f + 6) / 10000.f, fc_i16(f + 8) / 10000.f};
			float k = f[10] / 255.f * 1000;
			for (m = 0; m < FC_CHANNELS; m++) {
				float a = (c->b->matrix[m][0] * d[0] + c->b->matrix[m][1] * d[1] + c->b->matrix[m][2] * d[2]) * k;
				want[m] = (long)(a < 0 ? a - 0.5f : a + 0.5f);
			}
		} else {
			if (fc_live(c))
				return FC_BUSY;
			c->cal = 1, c->cal_t = c->b->millis(c->b->ctx);
			c->b->set_duty(c->b->ctx, 0, fc_duty(c, 0, FC_CAL_MA));
			return FC_OK;
		}
		fc_apply(c, want);
	} else {
		return FC_UNKNOWN;
	}
	return FC_OK;
}

static inline void fc_frame(struct controller *c)
{
	uint8_t *f = c->buf, len = f[3], ack[4] = {FC_ACK, f[1], FC_OK, 0};
	uint8_t ahead = (uint8_t)(f[1] - c->last_seq);
	c->seq = f[1], c->cmd = f[2];
	if (fc_crc8(f + 1, 3 + len) != f[4 + len]) {
		ack[2] = FC_BADCRC;
	} else if (f[2] == FC_IDENTIFY && len == 0) {
		/* the announcement is the answer; it changes nothing */
		c->status = FC_OK;
		fc_announce(c);
		return;
	} else if (f[2] == FC_ARM && len == 0) {
		/* the handshake: a new run, whatever the last one left */
		fc_zero(c);
		c->armed = 1, c->trip = FC_TRIP_NONE, c->have_seq = 0;
		c->last_valid = c->b->millis(c->b->ctx);
	} else if (!c->armed && f[2] != FC_ZERO && !(f[2] == FC_PROJECTOR && len == 1 && !f[4])) {
		/* tripped or never armed: only "off" is taken, whatever its number */
		ack[2] = FC_DISARMED;
	} else if (c->have_seq && (ahead == 0 || ahead >= 128)) {
		/* a repeat or an old frame overtaken by newer ones: never applied */
		ack[2] = FC_STALE;
	} else {
		ack[2] = fc_command(c, f);
	}
	if (ack[2] == FC_OK) {
		c->last_valid = c->b->millis(c->b->ctx);
		if (f[2] != FC_ARM)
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
	uint32_t now = c->b->millis(c->b->ctx);
	if (c->n && now - c->last_byte > FC_BYTE_TIMEOUT_MS)
		c->n = 0, c->dropped++;
	c->last_byte = now;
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

/* One step of calibration: coil k - 1 has settled; read it, go on to the next. */
static inline void fc_calibrate_step(struct controller *c, uint32_t now)
{
	int m = c->cal - 1;
	long d, mA;
	if (now - c->cal_t < FC_CAL_SETTLE_MS)
		return;
	d = fc_duty(c, m, FC_CAL_MA);
	mA = c->b->sense_mA(c->b->ctx, m);
	c->supply = c->b->supply_mV(c->b->ctx);
	c->b->set_duty(c->b->ctx, m, 0);
	/* V * duty / I, in 0.1 ohm */
	c->cal_dohm[m] = mA < 5 ? FC_OHM_UNKNOWN : (uint16_t)((long)c->supply * d * 10 / (FC_DUTY_MAX * mA));
	if (c->cal_dohm[m] != FC_OHM_UNKNOWN && c->cal_dohm[m] * 4 >= c->b->loop_nominal_dohm &&
	    c->cal_dohm[m] <= 4L * c->b->loop_nominal_dohm)
		c->loop_dohm[m] = c->cal_dohm[m];
	if (++c->cal > FC_CHANNELS) {
		c->cal = 0;
		c->last_valid = now;
		fc_send_calibration(c);
		return;
	}
	c->cal_t = now;
	c->b->set_duty(c->b->ctx, c->cal - 1, fc_duty(c, c->cal - 1, FC_CAL_MA));
}

/* Call often. Each millisecond it reads one of the shunts or the supply, warms the
 * coils' thermal model, and trips (every output off, latched until FC_ARM) when the
 * host has been silent too long, a coil carries more than the limit or is hotter
 * than its rating, or the supply is out of range. Returns 1 when it tripped. */
static inline int fc_poll(struct controller *c)
{
	const struct fc_board *b = c->b;
	uint32_t now = b->millis(b->ctx), dt = now - c->last_tick;
	uint8_t cause = FC_TRIP_NONE;
	int m, k;
	if (c->n && now - c->last_byte > FC_BYTE_TIMEOUT_MS)
		c->n = 0, c->dropped++;
	if (dt == 0)
		return 0;
	c->last_tick = now;
	k = c->sense_at++ % (FC_CHANNELS + 1);
	if (k == FC_CHANNELS)
		c->supply = b->supply_mV(b->ctx);
	else
		c->meas_mA[k] = b->sense_mA(b->ctx, k);
	for (m = 0; m < FC_CHANNELS; m++) {
		float i_A = c->meas_mA[m] / 1000.f;
		c->heat_A2[m] += (i_A * i_A - c->heat_A2[m]) * (dt > 1000 ? 1000 : dt) / (1000.f * b->tau_s);
		if (c->meas_mA[m] > (long)b->limit_mA * FC_OVERCURRENT_PCT / 100)
			cause = FC_TRIP_OVERCURRENT;
		else if (!cause && c->heat_A2[m] * 1e6f > (float)b->cont_mA * b->cont_mA)
			cause = FC_TRIP_HEAT;
	}
	if (c->cal && !cause)
		fc_calibrate_step(c, now);
	if (!c->armed)
		return cause && fc_live(c) ? (fc_zero(c), 1) : 0;
	if (!cause && (c->supply < b->supply_min_mV || c->supply > b->supply_max_mV))
		cause = FC_TRIP_SUPPLY;
	if (!cause && !c->cal && now - c->last_valid > b->watchdog_ms)
		cause = fc_live(c) ? FC_TRIP_WATCHDOG : FC_TRIP_IDLE;
	if (!cause)
		return 0;
	k = fc_live(c);
	fc_trip(c, cause);
	return k || cause != FC_TRIP_IDLE;
}

#endif
