/* picture.h: from linear radiance to pictures people look at. */
#ifndef APPFAB_TONEMAP_H
#define APPFAB_TONEMAP_H
#include <stddef.h>

enum { TONEMAP_CLAMP, TONEMAP_REINHARD, TONEMAP_FILMIC };

int tonemap_parse(const char *s);
/* Writes an RGB float image: float formats (exr, hdr) stay linear; integer ones
 * (png, tif, jpg) get the tone curve and the sRGB transfer function, 8 bits (16 for
 * tif). Staged with the program's other outputs (ofile.h). */
int image_write_atomic(const char *path, int w, int h, int nch, const float *img, int bits,
                       char *err, size_t errlen);
int image_write_tonemapped(const char *path, float *img, int w, int h, int tm, char *err, size_t errlen);
/* Values v (rows x cols) from 0 to vmax as a heat map (black, red, yellow, white)
 * into the w x h panel at (x0, y0) of an RGB image W wide, nearest sample. */
void heat_panel(float *img, int W, int x0, int y0, int w, int h, const float *v, int rows, int cols, float vmax);

#endif
