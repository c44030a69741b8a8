/* color.h: linear RGB to CIE XYZ to CIELAB (formats/rho.md, Colour).
 * RGB has the Rec. 709 / sRGB primaries with a D65 white, linear (no transfer
 * curve), and is adapted to D50 by the Bradford transform, as ICC profiles do, so
 * RGB (1, 1, 1) is the D50 white: L* = 100, a* = b* = 0. */
#ifndef APPFAB_COLOR_H
#define APPFAB_COLOR_H

extern const double d50_white[3];
/* The 3x3 matrix from linear RGB to D50-adapted XYZ (row-major). */
extern double rgb_to_xyz_d50[9];
void color_init(void);
void xyz_from_rgb(const double rgb[3], double xyz[3]);
void lab_from_rgb(const double rgb[3], double lab[3]);
/* n interleaved colours at once (the metric's inner loop); lab may not alias rgb. */
void lab_from_rgb_n(const double *rgb, double *lab, int n);
/* The same with the Jacobians d lab / d rgb by planes: entry (a, b) of colour i,
 * d lab_a / d rgb_b, at jac[(3 a + b) n + i], so loops over the colours read it in
 * order. */
void lab_from_rgb_jac_n(const double *rgb, double *lab, double *jac, int n);
/* lab and its Jacobian d lab / d rgb (row-major 3x3), for gradients. */
void lab_from_rgb_jac(const double rgb[3], double lab[3], double jac[9]);

#endif
