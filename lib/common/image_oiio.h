/* image_oiio.h: what appfab-oiio.so (lib/common/image_oiio.cc) exports, the
 * functions of image_io.h that need OpenImageIO under an oiio_ prefix, and the
 * names lib/common/image_oiio_load.c looks them up by. */
#ifndef APPFAB_IMAGE_OIIO_H
#define APPFAB_IMAGE_OIIO_H
#include <stddef.h>

#include "image_io.h"

#ifdef __cplusplus
#define APPFAB_OIIO_API extern "C" __attribute__((visibility("default")))
#else
#define APPFAB_OIIO_API extern
#endif

APPFAB_OIIO_API int oiio_image_write(const char *path, int w, int h, int nch, const float *px, int bits, char *err,
                                     size_t errlen);
APPFAB_OIIO_API int oiio_image_read_icc(const char *path, int *w, int *h, int *nch, float **px, int *floating,
                                        unsigned char **icc, size_t *icclen, char *err, size_t errlen);
APPFAB_OIIO_API struct oiio_in *oiio_image_in_open(const char *path, int *w, int *h, int *nch, int *floating,
                                                    char *err, size_t errlen);
APPFAB_OIIO_API struct oiio_in *oiio_image_in_open_mem(const unsigned char *bytes, size_t len, const char *ext,
                                                        int *w, int *h, int *nch, int *floating, char *err,
                                                        size_t errlen);
APPFAB_OIIO_API int oiio_image_reads_extension(const char *ext);
APPFAB_OIIO_API int oiio_image_in_rows(struct oiio_in *im, int y0, int y1, float *px, char *err, size_t errlen);
APPFAB_OIIO_API unsigned char *oiio_image_in_icc(const struct oiio_in *im, size_t *len);
APPFAB_OIIO_API int oiio_image_in_chromaticities(const struct oiio_in *im, float c[8]);
APPFAB_OIIO_API void oiio_image_in_close(struct oiio_in *im);
APPFAB_OIIO_API struct image_out *oiio_image_out_open(const char *path, int w, int h, int nch, int bits, double dpi,
                                                      char *err, size_t errlen);
APPFAB_OIIO_API int oiio_image_out_row(struct image_out *o, const float *row, char *err, size_t errlen);
APPFAB_OIIO_API int oiio_image_out_close(struct image_out *o, char *err, size_t errlen);

#endif
