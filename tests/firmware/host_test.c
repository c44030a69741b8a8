/* host_test.c: field_controller.h on the host, fed a command stream on stdin with a
 * fake clock (each complete frame advances it 10 ms; a gap frame of sync 0xFF
 * advances it by its next byte times 10 ms). The coils are a loop of 34 ohm on 24 V
 * that the shunts read exactly. Prints every output change and every answer that is
 * not a plain acknowledgement: "t_ms what values". argv[1] is the driver limit
 * (700 mA), argv[2] the true loop resistance in 0.1 ohm (340).
 * It lives outside examples/firmware: arduino-mk compiles every .c in a sketch's
 * folder, and this main() would replace the sketch's. */
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>

#include "field.h"
#include "field_controller.h"

static uint32_t clock_ms;
static int16_t cur[5], duty[5];
static int proj;
static long true_dohm = 340;
static struct controller c;

static void set_duty(void *ctx, int m, int16_t d)
{
	(void)ctx;
	if (cur[m] != c.cur[m])
		printf("%u\tmagnet\t%d\t%d\n", clock_ms, m, c.cur[m]);
	cur[m] = c.cur[m], duty[m] = d;
}

static void projector(void *ctx, int on)
{
	(void)ctx;
	if (proj != on)
		printf("%u\tprojector\t%d\n", clock_ms, on);
	proj = on;
}

static void send(void *ctx, const uint8_t *p, int n)
{
	(void)ctx;
	if (n == 4 && p[2])
		printf("%u\tnak\t%u\t%u\n", clock_ms, p[1], p[2]);
	else if (n == 14 && p[0] == FC_ANNOUNCE)
		printf("%u\tannounce\t%u\t%u\t%u\t%u\t%u\t%u\n", clock_ms, p[1], p[2], p[3] | p[4] << 8,
		       p[5] | p[6] << 8, p[7], p[8]);
	else if (n == 14 && p[0] == FC_CALIBRATION)
		printf("%u\tcalibration\t%u\t%u\t%u\t%u\t%u\t%u\n", clock_ms, p[1] | p[2] << 8, p[3] | p[4] << 8,
		       p[5] | p[6] << 8, p[7] | p[8] << 8, p[9] | p[10] << 8, p[11] | p[12] << 8);
}

static uint32_t now(void *ctx) { (void)ctx; return clock_ms; }
static uint16_t supply(void *ctx) { (void)ctx; return 24000; }
/* the current a duty drives through the true loop */
static uint16_t sense(void *ctx, int m)
{
	(void)ctx;
	return (uint16_t)(labs(duty[m]) * 24000L * 10 / (255 * true_dohm));
}

/* 10 ms pass, a poll each millisecond as the loop would */
static void pass_10ms(void)
{
	int k;
	for (k = 0; k < 10; k++) {
		clock_ms++;
		if (fc_poll(&c))
			printf("%u\ttrip\t%u\n", clock_ms, c.trip);
	}
}

int main(int argc, char **argv)
{
	struct fc_board b = {set_duty, projector, send, now, sense, supply, 0, 700, 200, 340, 20000, 28000, 500, 120,
	                     FC_TRIP_NONE, field_matrix};
	int ch, m;
	if (argc > 1)
		b.limit_mA = (uint16_t)atoi(argv[1]);
	if (argc > 2)
		true_dohm = atol(argv[2]);
	fc_init(&c, &b);
	while ((ch = getchar()) != EOF) {
		if (ch == 0xFF && c.n == 0) {
			int k = getchar();
			for (; k > 0; k--)
				pass_10ms();
			continue;
		}
		if (fc_byte(&c, (uint8_t)ch))   /* a frame was complete: 10 ms pass */
			pass_10ms();
	}
	for (m = 0; m < 5; m++)
		printf("end\tmagnet\t%d\t%d\n", m, cur[m]);
	for (m = 0; m < 5; m++)
		printf("end\ttrue\t%d\t%d\n", m, (duty[m] < 0 ? -1 : 1) * sense(0, m));
	printf("end\tprojector\t-\t%d\n", proj);
	printf("end\tarmed\t-\t%d\t%u\n", c.armed, c.trip);
	return 0;
}
