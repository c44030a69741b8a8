/* env.h: radially symmetric environments E(theta), theta the angle from the viewer
 * (the symmetry axis), normalised so that a white Lambertian sphere (rho = 1/pi)
 * renders to 1 at its centre: 2 * int_0^{pi/2} E cos sin dtheta = 1. */
#ifndef APPFAB_ENV_H
#define APPFAB_ENV_H

enum { ENV_INVF, ENV_POINT, ENV_PROFILE };

struct env {
	int kind;
	int n;           /* profile: samples at theta[i] (radians, increasing) */
	double *theta, *val;
	double scale;    /* normalisation factor */
	char name[64];
};

/* E(2 theta_d) * sin(theta_d), the form the angular integral needs: finite for the
 * 1/f environment, whose E itself is singular at theta_d = 0. theta_d is given by
 * half_chord = sin(theta_d / 2), from which the caller has its sine and cosine. */
double env_e_sin(const struct env *e, double half_chord, double sin_td, double cos_td);
double env_radiance(const struct env *e, double theta);
void env_init_invf(struct env *e);
void env_init_point(struct env *e);
/* Takes ownership of theta and val; normalises; 0 or -1 (all zero, bad samples). */
int env_init_profile(struct env *e, int n, double *theta, double *val, const char *name);

#endif
