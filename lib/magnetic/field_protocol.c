/* field_protocol.c: the controller protocol's framing. Async-signal-safe: send-field
 * builds its zeroing frames inside a signal handler. */
#include <string.h>

#include "field_protocol.h"

unsigned char fp_crc8(const unsigned char *p, int n)
{
	unsigned char c = 0;
	int i, b;
	for (i = 0; i < n; i++)
		for (c ^= p[i], b = 0; b < 8; b++)
			c = c & 0x80 ? (unsigned char)(c << 1 ^ 0x07) : (unsigned char)(c << 1);
	return c;
}

int fp_frame(unsigned char *f, unsigned char seq, int cmd, const unsigned char *pay, int len)
{
	f[0] = FIELD_SYNC, f[1] = seq, f[2] = (unsigned char)cmd, f[3] = (unsigned char)len;
	if (len)
		memcpy(f + 4, pay, (size_t)len);
	f[4 + len] = fp_crc8(f + 1, 3 + len);
	return 5 + len;
}

const char *fp_status_name(int status)
{
	static const char *const names[FIELD_STATUSES] = {"ok", "checksum error", "unknown command or wrong length",
		"stale sequence number", "controller disarmed", "controller busy calibrating"};
	return status >= 0 && status < FIELD_STATUSES ? names[status] : "unknown status";
}

const char *fp_trip_name(int cause)
{
	static const char *const names[FIELD_TRIPS] = {"not armed since power-on", "host silent past the watchdog",
		"over-current", "coil heat (I^2 t)", "supply out of range", "hardware watchdog reset", "idle past the watchdog"};
	return cause >= 0 && cause < FIELD_TRIPS ? names[cause] : "unknown cause";
}
