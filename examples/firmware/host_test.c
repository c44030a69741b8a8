/* host_test.c: controller.h on the host, fed a command stream on stdin with a fake
 * clock (each complete frame advances it 10 ms; a gap frame of sync 0xFF advances it by
 * its next byte times 10 ms). Prints every output change: "t_ms what values". */
#include <stdio.h>
#include <stdint.h>

#include "field.h"
#include "controller.h"

static uint32_t clock_ms;
static int16_t cur[5];
static int proj;

static void set_current(int m, int16_t mA)
{
	if (cur[m] != mA)
		printf("%u\tmagnet\t%d\t%d\n", clock_ms, m, mA);
	cur[m] = mA;
}

static void projector(int on)
{
	if (proj != on)
		printf("%u\tprojector\t%d\n", clock_ms, on);
	proj = on;
}

static void send(const uint8_t *p, int n)
{
	if (n == 3 && p[2])
		printf("%u\tnak\t%u\t%u\n", clock_ms, p[1], p[2]);
}

static uint32_t now(void) { return clock_ms; }

int main(void)
{
	static const struct board b = {set_current, projector, send, now};
	struct controller c;
	int ch;
	ctl_init(&c, &b);
	while ((ch = getchar()) != EOF) {
		if (ch == 0xFF && c.n == 0) {
			int k = getchar();
			for (; k > 0; k--) {
				clock_ms += 10;
				ctl_poll(&c);
			}
			continue;
		}
		{
			int before = c.n;
			ctl_byte(&c, (uint8_t)ch);
			if (before > 0 && c.n == 0) {   /* a frame was complete: 10 ms pass */
				clock_ms += 10;
				ctl_poll(&c);
			}
		}
	}
	for (int m = 0; m < 5; m++)
		printf("end\tmagnet\t%d\t%d\n", m, cur[m]);
	printf("end\tprojector\t-\t%d\n", proj);
	return 0;
}
