/* imgdump FILE: an image as libappfab reads it, whole (image_read_typed) and in
 * bands of 3 rows (image_in_open, image_in_rows), each pixel's floats exactly
 * (%a), for tests/0072 to compare the native reader with OpenImageIO's
 * (APPFAB_IMAGE_NATIVE=0); last, whether OpenImageIO was loaded. Exit 1 with the
 * reader's message when it fails. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image_io.h"

int main(int argc, char **argv)
{
	char err[512];
	int w, h, nch, fl, w2, h2, n2, fl2;
	float *px;
	struct image_in *im;
	if (argc != 2)
		return fprintf(stderr, "usage: imgdump FILE\n"), 2;
	if (image_read_typed(argv[1], &w, &h, &nch, &px, &fl, err, sizeof err) < 0)
		return fprintf(stderr, "imgdump: %s: %s\n", argv[1], err), 1;
	printf("%d x %d x %d %s\n", w, h, nch, fl ? "float" : "integer");
	for (long i = 0; i < (long)w * h * nch; i++)
		printf("%a%c", px[i], (i + 1) % nch ? ' ' : '\n');
	free(px);
	if (!(im = image_in_open(argv[1], &w2, &h2, &n2, &fl2, err, sizeof err)))
		return fprintf(stderr, "imgdump: %s: %s\n", argv[1], err), 1;
	printf("rows: %d x %d x %d %s\n", w2, h2, n2, fl2 ? "float" : "integer");
	px = malloc(sizeof *px * w2 * n2 * 3);
	for (int y = 0; y < h2; y += 3) {
		int y1 = y + 3 < h2 ? y + 3 : h2;
		if (image_in_rows(im, y, y1, px, err, sizeof err) < 0)
			return fprintf(stderr, "imgdump: %s: %s\n", argv[1], err), 1;
		for (long i = 0; i < (long)w2 * n2 * (y1 - y); i++)
			printf("%a%c", px[i], (i + 1) % n2 ? ' ' : '\n');
	}
	free(px);
	image_in_close(im);
	/* its mapping in this process, the one sign of the load */
	char line[4096];
	int loaded = 0;
	FILE *maps = fopen("/proc/self/maps", "r");
	while (maps && fgets(line, sizeof line, maps))
		loaded |= strstr(line, "appfab-oiio.so") != NULL;
	if (maps)
		fclose(maps);
	printf("OpenImageIO %s\n", loaded ? "loaded" : "not loaded");
	return 0;
}
