/* font.c: glyphs as 15-bit masks, rows top to bottom, 3 bits a row (MSB left). */
#include <ctype.h>
#include <string.h>

#include "font.h"

static const char chars[] = "abcdefghijklmnopqrstuvwxyz0123456789-._+/=:%()";
static const unsigned short glyph[] = {
	0x2BED, 0x6BAE, 0x7927, 0x6B6E, 0x79E7, 0x79E4, 0x796F, 0x5BED, 0x7497, 0x126A, 0x5BAD, 0x4927,
	0x5FED, 0x6B6D, 0x2B6A, 0x6BA4, 0x2B7B, 0x6BAD, 0x388E, 0x7492, 0x5B6F, 0x5B6A, 0x5BFD, 0x5AAD,
	0x5AA4, 0x72A7, 0x2B6A, 0x2C97, 0x62A7, 0x6A8E, 0x5BC9, 0x798E, 0x39EF, 0x7292, 0x7AAF, 0x7BCE,
	0x01C0, 0x0002, 0x0007, 0x0BA0, 0x12A4, 0x0E38, 0x0410, 0x52A5, 0x2922, 0x2252,
};

int font_width(const char *t, int scale) { return (int)strlen(t) * 4 * scale; }

void font_draw(float *img, int w, int h, int nch, int x, int y, int scale, const char *t,
               const float *col)
{
	for (; *t; t++, x += 4 * scale) {
		const char *p = strchr(chars, tolower((unsigned char)*t));
		int r, c, dy, dx, k;
		if (!p || !*t)
			continue;
		for (r = 0; r < 5; r++)
			for (c = 0; c < 3; c++) {
				if (!(glyph[p - chars] >> (14 - 3 * r - c) & 1))
					continue;
				for (dy = 0; dy < scale; dy++)
					for (dx = 0; dx < scale; dx++) {
						int px = x + c * scale + dx, py = y + r * scale + dy;
						if (px < 0 || py < 0 || px >= w || py >= h)
							continue;
						for (k = 0; k < nch; k++)
							img[((size_t)py * w + px) * nch + k] = col[k];
					}
			}
	}
}
