/* image_io.h: raster images in and out, through C++-only libraries kept behind C
 * functions (lib/common/image_exr.cc for OpenEXR, lib/common/image_oiio.cc for OpenImageIO).
 * Pixels are interleaved floats, row 0 at the top. Functions return 0, or -1 with a
 * one-line reason in err. */
#ifndef APPFAB_IMAGE_H
#define APPFAB_IMAGE_H
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* An EXR's R, G, B channels (A ignored), via OpenEXR. */
int exr_read_rgb(const char *path, int *w, int *h, float **rgb, char *err, size_t errlen);
/* A multi-channel EXR with named float channels (e.g. one per ink), via OpenEXR. */
int exr_write_channels(const char *path, int w, int h, int nch, const char *const *names,
                       const float *px, char *err, size_t errlen);
/* Any format OpenImageIO knows, chosen by the file name's extension; bits 8 or 16
 * quantise to integers (values clamped to [0, 1]), 32 writes floats. */
int image_write(const char *path, int w, int h, int nch, const float *px, int bits,
                char *err, size_t errlen);
/* An 8-bit PNG in memory, nch 1 to 4 (grey, grey-alpha, RGB, RGBA), of an image
 * given as row-major palette indices (pixel i is pal[idx[i] * nch] on), deflated
 * by its runs (lib/common/png_encode.c): a malloc'd buffer of *len bytes. */
unsigned char *png_encode_indexed(int w, int h, int nch, const unsigned char *pal, const unsigned char *idx,
                                  size_t *len);
/* Any image OpenImageIO reads, as floats (integer formats scaled to [0, 1]). */
int image_read(const char *path, int *w, int *h, int *nch, float **px, char *err, size_t errlen);
/* The same, and whether the file stores floats (EXR, float TIFF) rather than
 * integers (8- or 16-bit PNG or TIFF, scaled to [0, 1]). */
int image_read_typed(const char *path, int *w, int *h, int *nch, float **px, int *floating, char *err,
                     size_t errlen);
/* The same, and the ICC profile it embeds (*icc malloc'd, NULL for none). */
int image_read_icc(const char *path, int *w, int *h, int *nch, float **px, int *floating, unsigned char **icc,
                   size_t *icclen, char *err, size_t errlen);
/* A colour image (a texture, a photograph) as sRGB-encoded values whatever its
 * embedded profile: through lcms2 when it has one that is not sRGB, colours
 * outside sRGB clipped (their count in *clipped); an alpha channel is left as it
 * is (lib/common/icc_decode.c). */
int image_read_srgb(const char *path, int *w, int *h, int *nch, float **px, long *clipped, char *err,
                    size_t errlen);

/* Row by row, so that an image of any size passes through a few rows of memory:
 * a reader returns rows [y0, y1) in order (all columns, nch floats a pixel); a
 * writer takes one row at a time, top first (TIFF in strips, PNG by rows, EXR by
 * scanlines). Open returns NULL with err; the others 0, or -1 with err. */
struct image_in;
struct image_in *image_in_open(const char *path, int *w, int *h, int *nch, int *floating, char *err,
                               size_t errlen);
/* The same from an encoded image in memory (bytes stay the caller's until close),
 * its format named by a file extension (png, jpg). */
struct image_in *image_in_open_mem(const unsigned char *bytes, size_t len, const char *ext, int *w, int *h, int *nch,
                                   int *floating, char *err, size_t errlen);
/* 1 when OpenImageIO has a reader for files ending in .ext (any case), else 0. */
int image_reads_extension(const char *ext);
int image_in_rows(struct image_in *im, int y0, int y1, float *px, char *err, size_t errlen);
void image_in_close(struct image_in *im);
/* The ICC profile the file embeds (PNG's iCCP, TIFF's and JPEG's tags), as a
 * malloc'd copy of *len bytes, or NULL when it has none. */
unsigned char *image_in_icc(const struct image_in *im, size_t *len);
/* An OpenEXR file's chromaticities (red, green, blue, white CIE xy): 1 and c, or 0
 * when it gives none. */
int image_in_chromaticities(const struct image_in *im, float c[8]);
struct image_out;
/* dpi > 0 records the pixels' size (TIFF's XResolution and YResolution in pixels
 * an inch, PNG's pHYs in pixels a metre), so that a print workflow places the image
 * at its size; 0 records none. */
struct image_out *image_out_open(const char *path, int w, int h, int nch, int bits, double dpi, char *err,
                                 size_t errlen);
int image_out_row(struct image_out *o, const float *row, char *err, size_t errlen);
int image_out_close(struct image_out *o, char *err, size_t errlen);
/* An EXR of named float channels (as exr_write_channels), a scanline at a time. */
struct exr_out;
struct exr_out *exr_out_open(const char *path, int w, int h, int nch, const char *const *names, char *err,
                             size_t errlen);
int exr_out_row(struct exr_out *o, const float *row, char *err, size_t errlen);
int exr_out_close(struct exr_out *o, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
