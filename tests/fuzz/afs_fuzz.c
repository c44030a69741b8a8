/* afs_fuzz.c: libFuzzer target for the stream reader: any bytes must give frames or
 * a clean error, never a crash, a hang or an allocation beyond the payload limit. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "afs.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct afs_reader r;
	struct afs_frame f;
	double buf[256];
	FILE *fp;
	int rc;
	if (!size)
		return 0;
	fp = fmemopen((void *)data, size, "rb");
	if (!fp)
		return 0;
	afs_reader_init(&r, fp, "fuzz");
	r.max_payload = 1 << 20;
	while ((rc = afs_read_header(&r, &f)) == 1) {
		while (r.remaining) {
			uint64_t left = r.remaining / (uint64_t)afs_type_size(f.type);
			size_t n = left > 256 ? 256 : (size_t)left;
			if (afs_read_f64(&r, buf, n) < 0)
				break;
		}
		afs_frame_free(&f);
		if (r.err[0])
			break;
	}
	fclose(fp);
	return 0;
}
