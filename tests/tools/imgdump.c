/* imgdump FILE: an image as libappfab reads it, in bands of 3 rows (image_in_open,
 * image_in_rows) and whole (image_read_typed), each pixel's floats exactly (%a),
 * or each way's refusal, for tests/0072 to compare the native reader with
 * OpenImageIO's (APPFAB_IMAGE_NATIVE=0); last, whether OpenImageIO was loaded.
 * Exit 1 when either way refuses the file. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image_io.h"

static void dump(const float *px, long n, int nch)
{
	for (long i = 0; i < n; i++)
		printf("%a%c", px[i], (i + 1) % nch ? ' ' : '\n');
}

static int by_rows(const char *path)
{
	char err[512];
	int w, h, nch, fl;
	struct image_in *im = image_in_open(path, &w, &h, &nch, &fl, err, sizeof err);
	if (!im)
		return printf("rows: %s\n", err), 1;
	printf("rows: %d x %d x %d %s\n", w, h, nch, fl ? "float" : "integer");
	float *px = malloc(sizeof *px * w * nch * 3);
	for (int y = 0; y < h; y += 3) {
		int y1 = y + 3 < h ? y + 3 : h;
		if (image_in_rows(im, y, y1, px, err, sizeof err) < 0) {
			printf("rows: %s\n", err);
			free(px);
			image_in_close(im);
			return 1;
		}
		dump(px, (long)w * nch * (y1 - y), nch);
	}
	free(px);
	image_in_close(im);
	return 0;
}

static int whole(const char *path)
{
	char err[512];
	int w, h, nch, fl;
	float *px;
	if (image_read_typed(path, &w, &h, &nch, &px, &fl, err, sizeof err) < 0)
		return printf("whole: %s\n", err), 1;
	printf("whole: %d x %d x %d %s\n", w, h, nch, fl ? "float" : "integer");
	dump(px, (long)w * h * nch, nch);
	free(px);
	return 0;
}

int main(int argc, char **argv)
{
	char line[4096];
	int loaded = 0, bad;
	if (argc != 2)
		return fprintf(stderr, "usage: imgdump FILE\n"), 2;
	bad = by_rows(argv[1]) | whole(argv[1]);
	/* its mapping in this process, the one sign of the load */
	FILE *maps = fopen("/proc/self/maps", "r");
	while (maps && fgets(line, sizeof line, maps))
		loaded |= strstr(line, "appfab-oiio.so") != NULL;
	if (maps)
		fclose(maps);
	printf("OpenImageIO %s\n", loaded ? "loaded" : "not loaded");
	return bad;
}
