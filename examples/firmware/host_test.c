/* host_test.c: field_controller.h on the host, fed a command stream on stdin with a
 * fake clock (each complete frame advances it 10 ms; a gap frame of sync 0xFF
 * advances it by its next byte times 10 ms). Prints every output change and every
 * answer that is not a plain acknowledgement: "t_ms what values". The driver limit
 * is 700 mA unless argv[1] says another. */
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>

#include "field.h"
#include "field_controller.h"

static uint32_t clock_ms;
static int16_t cur[5];
static int proj;

static void set_current(void *ctx, int m, int16_t mA)
{
	(void)ctx;
	if (cur[m] != mA)
		printf("%u\tmagnet\t%d\t%d\n", clock_ms, m, mA);
	cur[m] = mA;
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
	else if (n == 8)
		printf("%u\tannounce\t%u\t%u\t%u\t%u\n", clock_ms, p[1], p[2], p[3] | p[4] << 8, p[5] | p[6] << 8);
}

static uint32_t now(void *ctx) { (void)ctx; return clock_ms; }

int main(int argc, char **argv)
{
	struct fc_board b = {set_current, projector, send, now, 0, 700, 200, field_matrix};
	struct controller c;
	int ch, m;
	if (argc > 1)
		b.limit_mA = (uint16_t)atoi(argv[1]);
	fc_init(&c, &b);
	while ((ch = getchar()) != EOF) {
		if (ch == 0xFF && c.n == 0) {
			int k = getchar();
			for (; k > 0; k--) {
				clock_ms += 10;
				fc_poll(&c);
			}
			continue;
		}
		if (fc_byte(&c, (uint8_t)ch)) {   /* a frame was complete: 10 ms pass */
			clock_ms += 10;
			fc_poll(&c);
		}
	}
	for (m = 0; m < 5; m++)
		printf("end\tmagnet\t%d\t%d\n", m, cur[m]);
	printf("end\tprojector\t-\t%d\n", proj);
	return 0;
}
