/* magnet.h: the five electromagnets of the flake printer (thesis 3.5.1): their
 * response at positions of the printing plane, the currents that make a wanted field
 * over several positions at once, and the current map the firmware applies. */
#ifndef APPFAB_MAGNET_H
#define APPFAB_MAGNET_H
#include <stdio.h>

#define NMAG 5

/* Field per unit current: at position p (mm, printing plane z = 0), magnet m gives
 * R[(p * NMAG + m) * 3 + c] mT/A along axis c. */
struct calibration {
	int np;
	double *pos;   /* np x 3 */
	double *R;     /* np x NMAG x 3 */
};

struct field_fit {
	double M[NMAG][3];   /* currents (A) at full intensity for a unit field direction */
	double scale;        /* field (mT) at full intensity: the largest current is imax */
	double imax;                /* A */
};

/* The thesis geometry as iron-core solenoids modelled by point dipoles: +x, -x, +y,
 * -y magnets 20 mm from the centre pointing at it, the z magnet 16 mm below pointing
 * up; moments chosen so 0.7 A gives about 9 mT at the centre from a pair. Positions
 * on a grid x = -4..4 mm, step 2 (an 8 x 8 mm square). */
void calibration_simulate(struct calibration *cal);
/* Reads or writes the TSV form (formats/field-plan.md); read dies with file and line. */
void calibration_read(const char *path, struct calibration *cal);
void calibration_write(FILE *fp, const struct calibration *cal);
/* Least-squares currents for a unit field direction d over all positions; returns
 * -1 when the response is singular. */
int currents_solve(const struct calibration *cal, const double d[3], double cur[NMAG]);
/* One magnet per axis: the pair on x with opposite signs for d_x, likewise y, z alone. */
void currents_naive(const struct calibration *cal, const double d[3], double cur[NMAG]);
/* The least-squares map from direction to currents, scaled so that no unit
 * direction asks more than imax of any magnet; -1 if singular. */
int field_fit(const struct calibration *cal, double imax, struct field_fit *fit);
/* The map as a C header for the firmware (FIELD_SCALE_MT, FIELD_PLAN_IMAX_MA, field_matrix),
 * staged like every output (ofile.h). */
void field_fit_write_header(const char *path, const struct field_fit *fit);
/* The currents for unit direction d at full intensity. */
void field_currents(const struct field_fit *fit, const double d[3], double cur[NMAG]);
/* Mean and largest angle (degrees) between wanted and achieved field over a grid of
 * directions and every calibration position; naive != 0 for the one-per-axis drive. */
void field_angle_error(const struct calibration *cal, const struct field_fit *fit, int naive,
                       double *mean, double *max);

#endif
