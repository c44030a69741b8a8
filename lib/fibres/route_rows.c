/* route_rows.c: constraint rows of the routing problem, and the trilinear interpolation
 * that makes "u = g at a surface point" and "grad u . n = 0" linear in the grid. */
#include <math.h>
#include <string.h>

#include "route.h"
#include "util.h"

void route_add_row(struct route_problem *p, const struct route_row *r)
{
	struct route_row *d;
	double s = 0;
	if (p->nrows == p->caprows) {
		p->caprows = p->caprows ? 2 * p->caprows : 1024;
		p->rows = xreallocarray(p->rows, p->caprows, sizeof *p->rows);
	}
	d = &p->rows[p->nrows++];
	*d = *r;
	/* unit rows: value and derivative constraints weigh alike in the solver, and
	 * a residual reads as a distance in u */
	for (int i = 0; i < d->n; i++)
		s += d->c[i] * d->c[i];
	s = sqrt(s);
	if (s > 0)
		for (int i = 0; i < d->n; i++)
			d->c[i] /= s;
	if (s > 0)
		d->b[0] /= s, d->b[1] /= s;
}

int route_cell(const struct route_grid *g, int d, double x, int *c, double *t)
{
	int n = d == 0 ? g->nx : d == 1 ? g->ny : g->nz;
	double q = (x - g->o[d]) / g->h;
	*c = (int)floor(q);
	if (*c < 0 || *c > n - 2) {
		/* the grid's last node plane belongs to the cell below it */
		if (*c == n - 1 && q <= n - 1)
			*c = n - 2;
		else
			return -1;
	}
	*t = q - *c;
	return 0;
}

int route_trilinear(const struct route_grid *g, const double p[3], int axis, size_t idx[8], double w[8])
{
	double t[3];
	int c[3];
	for (int d = 0; d < 3; d++)
		if (route_cell(g, d, p[d], &c[d], &t[d]) < 0)
			return -1;
	for (int a = 0; a < 8; a++) {
		int b[3] = {a & 1, (a >> 1) & 1, (a >> 2) & 1};
		double v = 1;
		for (int d = 0; d < 3; d++) {
			double f = b[d] ? t[d] : 1 - t[d];
			if (d == axis)
				f = (b[d] ? 1 : -1) / g->h;
			v *= f;
		}
		idx[a] = GIDX(g, c[0] + b[0], c[1] + b[1], c[2] + b[2]);
		w[a] = v;
	}
	return 0;
}
