/* stl.c: binary STL, the form multi-material printers' software takes. The header
 * is fixed text (no date), so a rebuild gives the same bytes. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fibre.h"
#include "util.h"

static void put32(FILE *fp, uint32_t v)
{
	unsigned char b[4] = {v & 255, (v >> 8) & 255, (v >> 16) & 255, (v >> 24) & 255};
	fwrite(b, 1, 4, fp);
}

static void putf(FILE *fp, double x)
{
	float f = (float)x;
	uint32_t u;
	memcpy(&u, &f, 4);
	put32(fp, u);
}

void stl_write(FILE *fp, const char *name, const struct trimesh *m, const char *what)
{
	char head[80];
	memset(head, ' ', sizeof head);
	memcpy(head, what, strlen(what) < 80 ? strlen(what) : 80);
	fwrite(head, 1, 80, fp);
	put32(fp, (uint32_t)m->nf);
	for (int f = 0; f < m->nf; f++) {
		const double *a = m->v + 3 * m->f[3 * f], *b = m->v + 3 * m->f[3 * f + 1], *c = m->v + 3 * m->f[3 * f + 2];
		double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
		double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
		double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
		for (int k = 0; k < 3; k++)
			putf(fp, l > 0 ? n[k] / l : 0);
		for (int k = 0; k < 3; k++)
			putf(fp, a[k]);
		for (int k = 0; k < 3; k++)
			putf(fp, b[k]);
		for (int k = 0; k < 3; k++)
			putf(fp, c[k]);
		fputc(0, fp), fputc(0, fp);
	}
	/* binary STL holds 50 bytes a triangle, uncompressed: 160,000 fibres run to
	 * gigabytes, and a slicer takes many minutes over a file that size (PrusaSlicer
	 * did not finish the demo dome's 1,500 fibres in 10) */
	double bytes = 84.0 + 50.0 * m->nf;
	if (bytes > STL_LARGE_BYTES)
		warn("%s: %.0f MiB of STL (%d triangles): slicers may take many minutes over it; the 3MF (--3mf) holds the "
		     "same triangles deflated", name, bytes / (1 << 20), m->nf);
}
