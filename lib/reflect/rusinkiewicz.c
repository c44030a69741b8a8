/* rusinkiewicz.c: Rusinkiewicz coordinates. */
#include <math.h>

#include "rusinkiewicz.h"

int rusink_dirs_sc(double st, double ct, double sd, double cd, double sp, double cp, double i[3], double o[3])
{
	double dx = sd * cp, dy = sd * sp, dz = cd;
	/* rotate the difference vector, and its mirror about h, by theta_h about y */
	i[0] = dx * ct + dz * st, i[1] = dy, i[2] = -dx * st + dz * ct;
	o[0] = -dx * ct + dz * st, o[1] = -dy, o[2] = dx * st + dz * ct;
	return i[2] > 0 && o[2] > 0;
}

int rusink_dirs(double th, double td, double pd, double i[3], double o[3])
{
	return rusink_dirs_sc(sin(th), cos(th), sin(td), cos(td), sin(pd), cos(pd), i, o);
}

double merl_theta_h(int i) { return (double)i * i / (MERL_NTH * MERL_NTH) * M_PI / 2; }
double merl_theta_d(int j) { return j * (M_PI / 2) / MERL_NTD; }
double merl_phi_d(int k) { return k * M_PI / MERL_NPD; }
