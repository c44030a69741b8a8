/* rusinkiewicz.h: the half/difference angle coordinates of Rusinkiewicz and the MERL grid. */
#ifndef APPFAB_RUSINK_H
#define APPFAB_RUSINK_H

#define MERL_NTH 90
#define MERL_NTD 90
#define MERL_NPD 180

/* Light and view directions (local frame, z the normal) for half angle th, difference
 * angles td, pd; phi_h = 0, as isotropy allows. Returns 1 when both are above the
 * surface. */
int rusink_dirs(double th, double td, double pd, double i[3], double o[3]);
/* The same from the angles' sines and cosines, for loops that hold them: the same
 * arithmetic, so the same bits. */
int rusink_dirs_sc(double sth, double cth, double std, double ctd, double spd, double cpd, double i[3],
                   double o[3]);
/* The MERL grid's sample positions: theta_h is sqrt-mapped, the others uniform. */
double merl_theta_h(int i);
double merl_theta_d(int j);
double merl_phi_d(int k);

#endif
