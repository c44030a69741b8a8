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

/* The thesis geometry as finite cylinders magnetised along their axes (magnet.c):
 * +x, -x, +y, -y magnets with faces 20 mm from the centre pointing at it, the z
 * magnet's face 16 mm below pointing up; one strength per ampere, chosen so the
 * full field (every direction within 0.7 A) is 9 mT at the centre. _grid
 * samples a square of half-width half (mm) at step; the calibration of the plain
 * one is x, y = -4..4 mm, step 2 (an 8 x 8 mm square, 25 positions). */
/* u, v: unit vectors with n, u, v right-handed and orthonormal (n unit). */
void perpendicular_basis(const double n[3], double u[3], double v[3]);

/* The magnets as built: each face's centre and axis, its size, and its strength per
 * ampere as a share of the nominal (the thesis geometry, magnets_nominal). */
struct magnet_set {
	double face_mm[NMAG][3], axis[NMAG][3];
	double radius_mm[NMAG], length_mm[NMAG];
	double strength[NMAG];
};
void magnets_nominal(struct magnet_set *s);
/* A build within tolerances: each face moved by up to pos_mm along each axis, each
 * strength off by up to strength_frac, each axis tilted by up to tilt_deg in any
 * direction, all uniform; *seed advances (splitmix64), so a seed is one build. */
/* splitmix64: the next of a seeded sequence, for builds and a probe's noise. */
unsigned long long splitmix64(unsigned long long *seed);
void magnets_perturb(struct magnet_set *s, double pos_mm, double strength_frac, double tilt_deg,
                     unsigned long long *seed);
/* A build's tolerances, as the report and magnet-fit --simulate draw them. */
#define TOL_POSITION_MM 1.0
#define TOL_STRENGTH_FRAC 0.05
#define TOL_TILT_DEG 2.0
/* Thesis 3.5.1: after the uniform scaling that keeps every direction within the
 * current (about 40% of the field lost), "our final system achieves fields of 9000
 * uT", at the thesis's 0.7 A. Defined here once: the lobe model keys its widths to
 * the same field, and field-plan's --imax defaults to the same current. */
#define THESIS_FULL_FIELD_MT 9.0
#define THESIS_IMAX_A 0.7
/* Magnetisation per ampere of the nominal magnets (their full field at
 * THESIS_IMAX_A is THESIS_FULL_FIELD_MT), for magnet_field. */
double magnet_strength_per_A(void);
/* Magnet m of s at 1 A, at x (mm): B in mT. mpa: magnet_strength_per_A(). */
void magnet_field(const struct magnet_set *s, int m, double mpa, const double x[3], double B_mT[3]);
/* The response of set s on the square grid of half-width half (mm) at step. */
void calibration_simulate_set(struct calibration *cal, const struct magnet_set *s, double half, double step);
void calibration_simulate_grid(struct calibration *cal, double half, double step);
void calibration_simulate(struct calibration *cal);
void calibration_free(struct calibration *cal);
/* Reads or writes the TSV form (formats/field-plan.md); read returns -1 with the
 * file and line in err (calibration_free frees what was read). */
int calibration_read(const char *path, struct calibration *cal, char *err, size_t errlen);
void calibration_write(FILE *fp, const struct calibration *cal);
/* Least-squares currents for a unit field direction d over all positions; returns
 * -1 when the response is singular. */
int currents_solve(const struct calibration *cal, const double d[3], double cur[NMAG]);
/* One magnet per axis: the pair on x with opposite signs for d_x, likewise y, z alone. */
void currents_naive(const struct calibration *cal, const double d[3], double cur[NMAG]);
/* The least-squares map from direction to currents, scaled so that no unit
 * direction asks more than imax of any magnet; -1 if singular. */
int field_fit(const struct calibration *cal, double imax, struct field_fit *fit);
/* The map as a C header for the firmware (FIELD_SCALE_MT, FIELD_PLAN_IMAX_MA, field_matrix)
 * on fp (the program stages the file, ofile.h). */
void field_fit_write_header(FILE *fp, const struct field_fit *fit);
/* The currents for unit direction d at full intensity. */
/* The field (mT) the magnets make at calibration position p for currents cur (A). */
void field_at(const struct calibration *cal, int p, const double cur[NMAG], double B[3]);
void field_currents(const struct field_fit *fit, const double d[3], double cur[NMAG]);
struct field_error {
	double mean, max;   /* degrees */
	long n;             /* directions x positions */
};

/* Angles between wanted and achieved field: currents from fit (or, naive != 0, the
 * one-per-axis drive from solve's centre), fields from eval's responses, over dirs
 * (NULL: a grid of the upper hemisphere). eval need not be solve: out of sample. */
void field_angle_error(const struct calibration *solve, const struct calibration *eval, const struct field_fit *fit,
                       int naive, const double (*dirs)[3], int ndirs, struct field_error *e);
/* The error in the perceived normal: for each normal n up to max_tilt_deg from z, the
 * angle between n and the normal of the plane the achieved circular field sweeps at
 * each of eval's positions. */
void field_normal_error(const struct calibration *eval, const struct field_fit *fit, double max_tilt_deg,
                        struct field_error *e);
/* For a measured calibration: each position left out of the solve in turn and the
 * angle error measured there; -1 with fewer than 3 positions or a singular solve. */
int field_error_leave_one_out(const struct calibration *cal, double imax, struct field_error *e);
/* The thesis's validation targets (3.5.1): x, y, z and 45 degrees between z and each
 * of x, y, measured at the 4 corners of the 8 x 8 mm square. */
extern const double field_protocol_targets[5][3];
/* field-plan --report: the angle errors in sample, out of sample (a dense grid of the
 * simulated magnets, or leave-one-out for a measured calibration), on the thesis's
 * protocol of 3.5.1 (5 targets at 4 positions of the 8 x 8 mm square), and in the
 * perceived normal of circular fields up to max_tilt; on fp (the program stages the
 * file). */
void field_report_write(FILE *fp, const struct calibration *cal, int simulated, double imax, double max_tilt,
                        const struct field_fit *fit);

#endif
