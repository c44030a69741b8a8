/* magnet_fit.h: the magnets as built, fitted to Hall-probe readings (formats/field-plan.md,
 * Hall-probe readings): each magnet's face position, axis and strength, from the
 * nominal geometry, by Levenberg-Marquardt on the cylinder model of magnet.c. Beyond
 * the thesis, which calibrated currents against a measured field only. */
#ifndef APPFAB_MAGNET_FIT_H
#define APPFAB_MAGNET_FIT_H
#include <stdio.h>

#include "magnet.h"

#define HALL_PARAMS 6   /* face offset x, y, z; axis tilt two ways; strength */

struct hall_reading {
	double x_mm[3];
	int magnet;          /* the one magnet carrying current */
	double current_A;
	double B_mT[3];
	long line;           /* in the file read */
};

struct hall_readings {
	int n;
	struct hall_reading *r;
};

/* Reads the TSV; 0, or -1 with a message in err naming file and line for a
 * malformed row, a value out of range, too few readings of a magnet, or two
 * readings of one point that disagree (hall_free then frees what was read). */
int hall_read(const char *path, struct hall_readings *h, char *err, size_t errlen);
void hall_write(FILE *fp, const struct hall_readings *h);
void hall_free(struct hall_readings *h);
/* What a probe reads of build s on the square grid (half, step mm) at z = 0, each
 * magnet alone at current_A, with Gaussian noise of noise_mT on each component. */
void hall_simulate(const struct magnet_set *s, double half, double step, double current_A, double noise_mT,
                   unsigned long long seed, struct hall_readings *h);

struct magnet_fit_stats {
	double rms_mT[NMAG];   /* residual after the fit */
	int iterations[NMAG];
};

/* Fits every magnet of s (starting from what s holds, the nominal set as a rule). */
void magnets_fit(const struct hall_readings *h, struct magnet_set *s, struct magnet_fit_stats *st);

#endif
