/* dither.h: vector error diffusion onto a palette of feature vectors. */
#ifndef APPFAB_DITHER_H
#define APPFAB_DITHER_H

/* Assigns each pixel of a w x h image of d-dimensional features (row-major) the
 * nearest of k centres after adding the error its neighbours left (Floyd-Steinberg
 * weights, serpentine rows), so that the centres' local average follows the
 * features where hard nearest-centre assignment would band. */
void dither_nearest(int w, int h, int d, const double *feat, const double *centre, int k, int *label);

#endif
