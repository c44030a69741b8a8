/* latlong.h: equirectangular (lat-long) environment maps: width 2H, row 0 the
 * zenith (+z), column x at azimuth 2 pi (x + 1/2) / W from +x towards +y. */
#ifndef APPFAB_LATLONG_H
#define APPFAB_LATLONG_H
#include <stddef.h>

/* Reads a lat-long EXR; NULL, with "PATH: what is wrong" in err, when it is
 * unreadable, not 2:1, or holds NaN or infinities. Negative values (ringing from the
 * map's filtering; blender-data's maps have some) are set to 0. */
float *latlong_read(const char *path, int *w, int *h, char *err, size_t errlen);
void latlong_dir(int x, int y, int w, int h, double d[3]);
double latlong_solid_angle(int y, int w, int h);
/* Rec. 709 luminance of linear RGB. */
double luminance(const float *rgb);
/* The mean luminance in nbins rings of angle from axis (unit), ring i covering
 * [i, i+1] pi / nbins; rings with no pixel take their neighbour's value. theta[i]
 * gets the ring centre. */
void latlong_profile(const float *rgb, int w, int h, const double axis[3], int nbins,
                     double *theta, double *val);
/* Energy per spherical-harmonic band l = 0..lmax of the luminance (sum over m of the
 * squared coefficients of orthonormal real harmonics). */
void latlong_sh_energy(const float *rgb, int w, int h, int lmax, double *energy);
/* Least-squares slope k of log(energy_l / (2l+1)) = c - k log l over l in [l0, l1]. */
double sh_exponent(const double *energy, int l0, int l1);

#endif
