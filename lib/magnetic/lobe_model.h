/* lobe_model.h: a predicted appearance of flake prints: an empirical model from a pass's
 * field schedule to its specular lobe. It is fitted to the figures reported in thesis
 * 3.7, not measured here: the lobe centre is at the perceived normal; the width is
 * 13 degrees unaligned, falling to 9.5 in a 9 mT circular field and growing
 * 0.1 degree per degree of tilt; spiral fields widen and darken it suddenly around
 * tau = 0.3; line fields after a spiral stretch it along the tangent so that its
 * polar plot at 45 degrees elevation has axes 2.5 : 1, and after a circular field
 * not at all. The lobe is a
 * Laplacian A exp(-|x| / b) rounded near its top (a Gaussian within radius r, which
 * grows with tilt, as the thesis's rounded fits for higher tilts). */
#ifndef APPFAB_FLAKE_LOBE_H
#define APPFAB_FLAKE_LOBE_H

#include <stdio.h>

#include "field_schedule.h"
#include "magnet.h"

struct lobe {
	double n[3];       /* centre direction */
	double width;      /* b, degrees (minor axis for anisotropic lobes) */
	double ratio;      /* major / minor width, 1 for isotropic (not the polar plot's ratio) */
	double t[3];       /* major axis (line fields) */
	double radius;     /* rounding radius r, degrees */
	double amplitude;
};

/* The model's width constants (degrees): unaligned width, its drop at full circular
 * intensity, growth per degree of tilt, and the spiral's widening at tau = 1. */
#define LOBE_W_UNALIGNED 13.0
#define LOBE_W_DROP 3.5
#define LOBE_W_TILT 0.1
#define LOBE_W_SPIRAL 8.0
/* The axis ratio of a line field after a spiral (thesis 3.7.3: 2.5, from 2.3 to 2.9),
 * as the thesis measured it: a polar plot of the BRDF at 45 degrees of light
 * elevation with the camera on the normal, the half vector LOBE_POLAR_HALF_DEG off. A
 * lobe too wide for that ratio at that angle gets LOBE_MAX_RATIO. */
#define LOBE_LINE_RATIO 2.5
#define LOBE_POLAR_HALF_DEG 22.5
#define LOBE_MAX_RATIO 10.0

/* The field at which the thesis measured its narrowest lobes (3.7.1: 9.5 degrees at
 * its strongest field, 9 mT, 3.5.1): widths are keyed to millitesla through it. */
#define LOBE_B_FULL_MT THESIS_FULL_FIELD_MT

/* The constants no swatch table fits (each constants file names them, with its
 * source): the spiral's step in tau (thesis 3.7.2, its width assumed), the
 * rounding of the lobe per degree of tilt, the spiral's darkening (3.6.3), and the
 * least tau of a spiral before a line field (3.8: the logo, Figure 3.25, used 0.45). */
#define LOBE_SPIRAL_STEP_TAU 0.3
#define LOBE_SPIRAL_STEP_WIDTH 0.03
#define LOBE_ROUNDING_PER_TILT_DEG 0.2
#define LOBE_SPIRAL_DARKENING 0.7
#define LOBE_LINE_MIN_TAU 0.45

/* The constants the width model takes, in use: the thesis's reading above until
 * lobe_use gives others (lobe-fit's, from a user's own swatches). */
enum { LOBE_K_UNALIGNED, LOBE_K_DROP, LOBE_K_TILT, LOBE_K_SPIRAL, LOBE_K_LINE_RATIO, LOBE_K_COUNT };
struct lobe_constants {
	double v[LOBE_K_COUNT];      /* degrees, degrees, degrees per degree, degrees, ratio */
	int fitted[LOBE_K_COUNT];    /* 1: from measurements; 0: the thesis's reading, assumed */
};
extern const struct lobe_constants lobe_thesis;
extern const char *const lobe_constant_name[LOBE_K_COUNT];
const struct lobe_constants *lobe_k(void);
void lobe_use(const struct lobe_constants *k);
/* The constants TSV (formats/field-plan.md, Lobe constants): "constant value source"
 * rows; read returns -1 with the file and line in err. */
int lobe_constants_read(const char *path, struct lobe_constants *k, char *err, size_t errlen);
void lobe_constants_write(FILE *fp, const struct lobe_constants *k, int swatches, double rms_deg);

/* How aligned a field leaves the flakes, 0..1: the field (intensity times the
 * plan's full field, mT) as a fraction of LOBE_B_FULL_MT, at most 1 (the thesis
 * saw no narrower lobes; stronger fields may give them, unmeasured). */
double lobe_level(double intensity, double full_mt);
/* The spiral's sudden transition: 0 for tau well below 0.3, 1 well above. */
double lobe_spiral_step(double tau);
void lobe_from_pass(const struct pass *p, double full_mt, struct lobe *l);
/* The lobe's value for half vector h (unit). */
double lobe_eval(const struct lobe *l, const double h[3]);

#endif
