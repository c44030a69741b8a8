/* rho_table.h: measured rho curves from TSV (name, theta_h_deg, R, G, B per row), e.g.
 * a printer's inks measured on a gonioreflectometer. */
#ifndef APPFAB_RHO_TAB_H
#define APPFAB_RHO_TAB_H
#include <stddef.h>

struct rho_tab {
	int n;          /* curves */
	char **name;
	int *len;       /* samples per curve */
	double **deg;   /* increasing theta_h in degrees */
	double **rgb;   /* len x 3 */
};

/* 0, or -1 naming file and line in err (unsorted angles, negative values, NaN);
 * *t then holds the curves read so far, for rho_tab_free. */
int rho_tab_read(const char *path, struct rho_tab *t, char *err, size_t errlen);
void rho_tab_free(struct rho_tab *t);
/* Piecewise-linear in theta_h, constant beyond the measured range. */
void rho_tab_resample(const struct rho_tab *t, const double *theta_h, int n, double *rho);

#endif
