/* sphere.h: an orthographic picture of a sphere: which pixels it covers, their
 * normals, and the rendering matrix of a lat-long environment map. */
#ifndef APPFAB_SPHERE_H
#define APPFAB_SPHERE_H

#include "afs.h"

/* Right, up and view (towards the camera) unit vectors for a camera in direction
 * view; up is the world +z made orthogonal (or +x when view is vertical). */
void camera_frame(const double view[3], double frame[9]);
/* The pixels of an S x S image whose centres fall inside the sphere's disc, as
 * (col, row) pairs in raster order; returns their count. */
int sphere_pixels(int S, int *colrow);
/* The unit normal at pixel (col, row), and its angle to the view. */
void sphere_normal(int S, int col, int row, const double frame[9], double n[3]);
/* R[(s * 3 + c) * nh + h]: the colour of pixel s is sum_h R rho_h per channel.
 * The map is box-filtered to at most maxw columns first. Scaled so a white
 * Lambertian sphere's centre has luminance 1. */
double *sphere_matrix_latlong(const float *rgb, int w, int h, int maxw, const double view[3],
                              int S, const struct afs_axis *theta_h, int *npix);

/* The same from a lat-long EXR file, the view (not zero) normalised in place; NULL,
 * with the message in err, when the map cannot be read. */
double *sphere_matrix_map(const char *path, double view[3], int S, const struct afs_axis *theta_h, int *npix,
                          char *err, size_t errlen);

#endif
