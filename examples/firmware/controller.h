/* controller.h: the field controller of formats/field-protocol.md, written once for
 * the microcontroller (field.ino) and for the host test (tests/0090-firmware.sh):
 * frame parsing, checksums, acknowledgements, the watchdog, the current clamp and
 * the polynomial that turns a field direction into five currents. The board supplies
 * four functions (struct board). Include field.h (from field-plan --header) first. */
#ifndef FIELD_CONTROLLER_H
#define FIELD_CONTROLLER_H
#include <stdint.h>

#define WATCHDOG_MS 200

struct board {
	void (*set_current)(int magnet, int16_t mA);   /* signed: direction pin + PWM */
	void (*projector)(int on);
	void (*send)(const uint8_t *p, int n);          /* bytes to the host */
	uint32_t (*millis)(void);
};

struct controller {
	const struct board *b;
	uint8_t buf[32];
	int n;
	uint32_t last_valid;
	int live;       /* some output is not zero */
};

static uint8_t ctl_crc8(const uint8_t *p, int n)
{
	uint8_t c = 0;
	int i, k;
	for (i = 0; i < n; i++)
		for (c ^= p[i], k = 0; k < 8; k++)
			c = c & 0x80 ? (uint8_t)(c << 1 ^ 0x07) : (uint8_t)(c << 1);
	return c;
}

static void ctl_zero(struct controller *c)
{
	int m;
	for (m = 0; m < 5; m++)
		c->b->set_current(m, 0);
	c->b->projector(0);
	c->live = 0;
}

static void ctl_init(struct controller *c, const struct board *b)
{
	c->b = b;
	c->n = 0;
	c->last_valid = b->millis();
	ctl_zero(c);
}

static int16_t ctl_clamp(long mA)
{
	long lim = (long)(FIELD_IMAX_A * 1000 + 0.5);
	return (int16_t)(mA > lim ? lim : mA < -lim ? -lim : mA);
}

/* The currents for a unit field direction (x, y, z) at intensity 0..1. */
static void ctl_field(struct controller *c, float x, float y, float z, float intensity)
{
	float s = z < 0 ? -1.f : 1.f, u = s * x / (1 + s * z), v = s * y / (1 + s * z), mono[15];
	int i, j, k = 0, m;
	for (i = 0; i <= 4; i++)
		for (j = 0; j <= 4 - i; j++) {
			float t = 1;
			int q;
			for (q = 0; q < i; q++)
				t *= u;
			for (q = 0; q < j; q++)
				t *= v;
			mono[k++] = t;
		}
	for (m = 0; m < 5; m++) {
		float a = 0;
		for (k = 0; k < 15; k++)
			a += field_coef[m][k] * mono[k];
		c->b->set_current(m, ctl_clamp((long)(s * a * intensity * 1000)));
	}
	c->live = 1;
}

static void ctl_frame(struct controller *c)
{
	uint8_t *f = c->buf, len = f[3], ack[3] = {0x5A, f[1], 0};
	int m;
	if (ctl_crc8(f + 1, 3 + len) != f[4 + len]) {
		ack[2] = 1;
	} else {
		c->last_valid = c->b->millis();
		if (f[2] == 1 && len == 10) {
			for (m = 0; m < 5; m++)
				c->b->set_current(m, ctl_clamp((int16_t)(f[4 + 2 * m] | f[5 + 2 * m] << 8)));
			c->live = 1;
		} else if (f[2] == 2) {
			ctl_zero(c);
		} else if (f[2] == 3 && len == 1) {
			c->b->projector(f[4] != 0);
		} else if (f[2] == 4 && len == 7) {
			int16_t x = (int16_t)(f[4] | f[5] << 8), y = (int16_t)(f[6] | f[7] << 8), z = (int16_t)(f[8] | f[9] << 8);
			ctl_field(c, x / 10000.f, y / 10000.f, z / 10000.f, f[10] / 255.f);
		} else {
			ack[2] = 2;
		}
	}
	c->b->send(ack, 3);
}

/* Feed one received byte. */
static void ctl_byte(struct controller *c, uint8_t byte)
{
	if (c->n == 0 && byte != 0xA5)
		return;
	c->buf[c->n++] = byte;
	if (c->n >= 4 && (c->buf[3] > 20 || c->n == 5 + c->buf[3])) {
		if (c->buf[3] <= 20)
			ctl_frame(c);
		c->n = 0;
	}
}

/* Call often: zeroes everything when the host has been silent too long. */
static void ctl_poll(struct controller *c)
{
	if (c->live && (uint32_t)(c->b->millis() - c->last_valid) > WATCHDOG_MS)
		ctl_zero(c);
}

#endif
