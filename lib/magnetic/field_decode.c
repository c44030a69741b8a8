/* field_decode.c: the reader of the controller's command stream (formats/
 * field-protocol.md), beside field_protocol.c's framing: frames back into a table,
 * one row a frame, for checking what a run sent (send-field --decode). */
#include <errno.h>
#include <stdint.h>
#include <string.h>

#include "field_protocol.h"
#include "field_run.h"
#include "util.h"

/* n bytes, or -1 naming the input: a read error or an end inside a frame. */
static int get(unsigned char *p, size_t n, FILE *in, const char *name, char *err, size_t errlen)
{
	if (fread(p, 1, n, in) == n)
		return 0;
	if (ferror(in))
		ERRF("%s: read error: %s", name, strerror(errno));
	ERRF("%s: unexpected end of file", name);
}

/* One frame's row: its sequence number, command and payload. */
static int put_row(FILE *out, const unsigned char *h, const unsigned char *pay, const char *name, char *err,
                   size_t errlen)
{
	if (h[2] == FIELD_SET && h[3] == 10) {
		fprintf(out, "%u\tset", h[1]);
		for (int m = 0; m < 5; m++)
			fprintf(out, "\t%d", (int16_t)(pay[2 * m] | pay[2 * m + 1] << 8));
		fputc('\n', out);
	} else if (h[2] == FIELD_ZERO && h[3] == 0) {
		fprintf(out, "%u\tzero\t0\t0\t0\t0\t0\n", h[1]);
	} else if (h[2] == FIELD_PROJECTOR && h[3] == 1) {
		fprintf(out, "%u\tprojector-%s\t\t\t\t\t\n", h[1], pay[0] ? "on" : "off");
	} else if (h[2] == FIELD_DIRECTION && h[3] == 7) {
		fprintf(out, "%u\tdirection\t%d\t%d\t%d\t%u\t\n", h[1], (int16_t)(pay[0] | pay[1] << 8),
		        (int16_t)(pay[2] | pay[3] << 8), (int16_t)(pay[4] | pay[5] << 8), pay[6]);
	} else if ((h[2] == FIELD_IDENTIFY || h[2] == FIELD_ARM || h[2] == FIELD_CALIBRATE) && h[3] == 0) {
		fprintf(out, "%u\t%s\t\t\t\t\t\n", h[1],
		        h[2] == FIELD_ARM ? "arm" : h[2] == FIELD_CALIBRATE ? "calibrate" : "identify");
	} else {
		ERRF("%s: frame %u: unknown command %u of %u bytes", name, h[1], h[2], h[3]);
	}
	return 0;
}

int field_decode(FILE *in, const char *name, FILE *out, char *err, size_t errlen)
{
	unsigned char h[4], pay[256], crc, b[260];
	long t = 0;
	fprintf(out, "seq\tcmd\tm0_mA\tm1_mA\tm2_mA\tm3_mA\tm4_mA\n");
	while (fread(h, 1, 1, in) == 1) {
		ERRF_UNLESS(h[0] == FIELD_SYNC, "%s: byte %ld: expected the sync byte 0xA5", name, t);
		if (get(h + 1, 3, in, name, err, errlen) < 0 || get(pay, h[3], in, name, err, errlen) < 0 ||
		    get(&crc, 1, in, name, err, errlen) < 0)
			return -1;
		memcpy(b, h + 1, 3);
		memcpy(b + 3, pay, h[3]);
		ERRF_UNLESS(fp_crc8(b, 3 + h[3]) == crc, "%s: frame %u: checksum mismatch", name, h[1]);
		if (put_row(out, h, pay, name, err, errlen) < 0)
			return -1;
		t += 5 + h[3];
	}
	ERRF_UNLESS(!ferror(in), "%s: read error: %s", name, strerror(errno));
	return 0;
}
