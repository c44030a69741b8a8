/* icc_decode.h: a colour map's stored values to linear sRGB (D65 white, the
 * primaries every curve and colour here is in) through the ICC profile the map
 * embeds, with lcms2 (lib/common/icc_decode.c). */
#ifndef APPFAB_ICC_DECODE_H
#define APPFAB_ICC_DECODE_H
#include <stddef.h>

/* What a profile does to the stored values, probed on a grid of colours: the
 * sRGB curve on each channel, nothing, or something else (other primaries, another
 * curve), which takes the transform. */
enum { ICC_SRGB, ICC_LINEAR, ICC_OTHER };
/* The sRGB curve (IEC 61966-2-1): stored value to linear, and back. */
double srgb_decode(double v);
double srgb_encode(double v);
/* Largest difference, in linear values, at which a profile still counts as sRGB or
 * linear: the tabulated curves and rounded colorants of real sRGB profiles land
 * within 1e-4 of the formula. */
#define ICC_SAME_TOL 1e-3

struct icc_decode;
/* For a profile of len bytes on an image of nch channels (1 or 2 take a grey
 * profile, 3 or more an RGB one). *kind says what it does (above); desc gets its
 * description. NULL with err when lcms2 cannot read the profile or its colour space
 * is not the image's. */
struct icc_decode *icc_decode_open(const unsigned char *icc, size_t len, int nch, int *kind, char *desc,
                                   size_t desclen, char *err, size_t errlen);
/* The same for linear RGB on the primaries and white of an OpenEXR file's
 * chromaticities (red, green, blue, white CIE xy), such as ACEScg's: NULL with err
 * when they are not xy coordinates. */
struct icc_decode *icc_decode_chroma(const float c[8], int *kind, char *desc, size_t desclen, char *err,
                                     size_t errlen);
/* n pixels of three stored values in [0, 1] (a grey image's in all three) to linear
 * sRGB, in place; values outside [0, 1] (colours outside sRGB's gamut) are clipped
 * to it. Returns the number of pixels clipped. */
long icc_decode_apply(struct icc_decode *d, float *rgb, size_t n);
void icc_decode_free(struct icc_decode *d);

#endif
