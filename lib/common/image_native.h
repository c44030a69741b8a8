/* image_native.h: the plainest PNG, PNM and PFM files read without OpenImageIO
 * (lib/common/image_native.c); lib/common/image_oiio_load.c tries it first and
 * hands every other file to OpenImageIO. */
#ifndef APPFAB_IMAGE_NATIVE_H
#define APPFAB_IMAGE_NATIVE_H

struct native_in;
/* NULL when the file is not one this reader takes whole (the caller then asks
 * OpenImageIO, which gives its own message for a bad file); APPFAB_IMAGE_NATIVE=0
 * in the environment sends every file to OpenImageIO. */
struct native_in *native_in_open(const char *path, int *w, int *h, int *nch, int *floating);
/* rows [y0, y1) as floats, nch a pixel; 0, or -1 on a read error */
int native_in_rows(struct native_in *n, int y0, int y1, float *px);
void native_in_close(struct native_in *n);
/* 1 for an extension OpenImageIO reads on any Debian 12 build, without loading
 * it; 0 when it has to be asked */
int native_reads_extension(const char *ext);

#endif
