/* font.h: a 3x5 pixel font, enough to label pictures without a font file. */
#ifndef APPFAB_FONT_H
#define APPFAB_FONT_H

/* Draws text into an interleaved float image (nch channels) at (x, y), glyphs
 * scale pixels per dot, in colour col (nch values). Unknown characters are blank. */
void font_draw(float *img, int w, int h, int nch, int x, int y, int scale, const char *text,
               const float *col);
int font_width(const char *text, int scale);

#endif
