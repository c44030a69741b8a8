/* lobe_inverse.h: from a wanted appearance (perceived normal, lobe width, an
 * anisotropy tangent) to the pass whose predicted lobe (lobe_model.h) matches it: the
 * model inverted. Narrow lobes come from circular fields (weaker fields widen them),
 * wider and darker ones from spiral fields, anisotropic ones from a spiral then a
 * line field along the tangent. */
#ifndef APPFAB_FLAKE_TARGET_H
#define APPFAB_FLAKE_TARGET_H

#include "field_schedule.h"

struct flake_target {
	double n[3];    /* unit perceived normal */
	double width;   /* wanted lobe width b in degrees (the minor one when anisotropic); 0: narrowest */
	int aniso;      /* 1: stretched along the tangent of azimuth phi */
	double phi;     /* radians, in the print plane */
};

/* The weakest alignment level used to widen a lobe: below it flakes barely align. */
#define TARGET_MIN_INTENSITY 0.1

/* The lobe widths reachable at a normal's tilt with alignment levels up to reach
 * (lobe_level of the largest intensity); an anisotropic lobe needs its spiral first,
 * so it is never narrower than that makes it. */
void target_width_range(double tilt_deg, double reach, int aniso, double *lo, double *hi);
/* Fills kind, n, intensity (a fraction, at most imax, of the plan's full field of
 * full_mt), tau and a of p (times and frequency stay the caller's). Returns 0, or 1
 * when the width was out of reach and the nearest one taken. */
int pass_for_target(const struct flake_target *t, double imax, double full_mt, struct pass *p);
double target_tilt_deg(const double n[3]);

#endif
