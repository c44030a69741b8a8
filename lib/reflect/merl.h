/* merl.h: MERL isotropic BRDF files (three int32 dimensions 90 90 180, then the R, G
 * and B planes of little-endian doubles, indexed phi_d fastest, theta_h slowest). */
#ifndef APPFAB_MERL_H
#define APPFAB_MERL_H
#include <stdio.h>

#include "brdf.h"
#include "rusinkiewicz.h"

#define MERL_N (MERL_NTH * MERL_NTD * MERL_NPD)
#define MERL_FILE_SIZE (12 + 3 * (long)MERL_N * 8)

struct merl {
	double *v;   /* 3 planes of MERL_N, already scaled to 1/sr; < 0 below the horizon */
};

extern const double merl_scale[3];
/* Reads a MERL file; 0, or -1 with a reason in err. */
int merl_read(FILE *fp, struct merl *m, char *err, unsigned long errlen);
int merl_write(FILE *fp, const struct merl *m);
/* Tabulates an analytic model on the MERL grid (what a gonioreflectometer would
 * have measured, with -1 below the horizon). */
void merl_from_brdf(struct merl *m, const struct brdf *b);
void merl_free(struct merl *m);
/* The value at grid cell (i, j, k), channel c; < 0 when below the horizon. */
double merl_at(const struct merl *m, int c, int i, int j, int k);

#endif
