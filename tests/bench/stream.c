/* stream.c: writing and reading one 64 MiB frame, against plain stdio moving the same
 * bytes side by side (the peer: what the format's checks and CRCs cost). */
#include <stdint.h>
#include <string.h>

#include "afs.h"
#include "bench.h"
#include "crc32.h"

static char *mem;
static size_t memlen;

static int afs_roundtrip(float *x, size_t nf)
{
	struct afs_frame f;
	struct afs_writer w;
	struct afs_reader r;
	FILE *fp = open_memstream(&mem, &memlen);
	afs_frame_init(&f, "table", AFS_F32);
	afs_add_axis(&f, "row", (int64_t)nf / 1024);
	afs_add_axis(&f, "col", 1024);
	afs_writer_init(&w, fp, "mem");
	if (afs_write_header(&w, &f) || afs_write_raw(&w, x, nf))
		return 1;
	fclose(fp);
	afs_frame_free(&f);
	fp = fmemopen(mem, memlen, "rb");
	afs_reader_init(&r, fp, "mem");
	if (afs_read_header(&r, &f) != 1 || afs_read_raw(&r, x, nf))
		return 1;
	afs_frame_free(&f);
	fclose(fp);
	free(mem);
	return 0;
}

static int raw_roundtrip(float *x, size_t nf)
{
	FILE *fp = open_memstream(&mem, &memlen);
	if (fwrite(x, 4, nf, fp) != nf)
		return 1;
	fclose(fp);
	fp = fmemopen(mem, memlen, "rb");
	if (fread(x, 4, nf, fp) != nf)
		return 1;
	fclose(fp);
	free(mem);
	return 0;
}

int main(void)
{
	size_t n = 64u << 20, i, nf = n / 4;
	float *x = malloc(n);
	volatile uint32_t sink = 0;
	double t_crc, t_afs, t_raw;

	for (i = 0; i < nf; i++)
		x[i] = (float)i * 1e-3f;
	BENCH(7, t_crc, sink ^= crc32_update(0, x, n));
	BENCH(5, t_afs, if (afs_roundtrip(x, nf)) return 1);
	BENCH(5, t_raw, if (raw_roundtrip(x, nf)) return 1);
	printf("crc32 %.2f GB/s\n", n / t_crc / 1e9);
	printf("afs_write_read_f32 %.0f MB/s\n", 2.0 * n / t_afs / 1e6);
	printf("stdio_write_read_f32 %.0f MB/s\n", 2.0 * n / t_raw / 1e6);
	printf("afs_time_ratio_vs_stdio %.2f x\n", t_afs / t_raw);
	free(x);
	return sink == 0x12345678u;
}
