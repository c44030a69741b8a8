/* route_energy.c: the quadratic energy of thesis eq. 4.5 on the grid: the curvature
 * proxy (all ten third partials, multinomial weights: eq. 4.3) or the thin-plate
 * energy (eq. 4.2), compression |grad u|^2, each averaged over the grid's volume,
 * and the base stretch prior averaged over the base's area. Derivatives are forward
 * differences placed wherever the stencil fits, so a field that is linear has zero
 * curvature energy exactly. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "route.h"
#include "util.h"

struct stencil {
	int n;
	int d[8][3];
	double c[8];
	double w;       /* multiplicity x scale^2 */
};

static int product(struct stencil *s, const int *ax, const double *const *co, const int *len, int nf, double w)
{
	/* the tensor product of 1-D difference stencils along axes ax[0..nf-1] */
	int idx[3] = {0, 0, 0};
	s->n = 0;
	s->w = w;
	for (;;) {
		int d[3] = {0, 0, 0};
		double c = 1;
		for (int f = 0; f < nf; f++)
			d[ax[f]] += idx[f], c *= co[f][idx[f]];
		memcpy(s->d[s->n], d, sizeof d);
		s->c[s->n++] = c;
		int f = 0;
		while (f < nf && ++idx[f] == len[f])
			idx[f++] = 0;
		if (f == nf)
			break;
	}
	return s->n;
}

static const double D1[2] = {-1, 1}, D2[3] = {1, -2, 1}, D3[4] = {-1, 3, -3, 1};

/* Every stencil of the energy: curvature (third or second) and compression. */
static int stencils(struct stencil *s, int energy, double h, double wk)
{
	int n = 0;
	if (energy == ENERGY_TRIHARMONIC) {
		double s3 = 1 / (h * h * h * h * h * h);
		for (int a = 0; a < 3; a++) {
			int ax[1] = {a}, len[1] = {4};
			const double *co[1] = {D3};
			product(&s[n++], ax, co, len, 1, s3);
			for (int b = 0; b < 3; b++)
				if (b != a) {
					int ax2[2] = {a, b}, len2[2] = {3, 2};
					const double *co2[2] = {D2, D1};
					product(&s[n++], ax2, co2, len2, 2, 3 * s3);
				}
		}
		int ax3[3] = {0, 1, 2}, len3[3] = {2, 2, 2};
		const double *co3[3] = {D1, D1, D1};
		product(&s[n++], ax3, co3, len3, 3, 6 * s3);
	} else {
		double s2 = 1 / (h * h * h * h);
		for (int a = 0; a < 3; a++) {
			int ax[1] = {a}, len[1] = {3};
			const double *co[1] = {D2};
			product(&s[n++], ax, co, len, 1, s2);
			for (int b = a + 1; b < 3; b++) {
				int ax2[2] = {a, b}, len2[2] = {2, 2};
				const double *co2[2] = {D1, D1};
				product(&s[n++], ax2, co2, len2, 2, 2 * s2);
			}
		}
	}
	if (wk > 0)
		for (int a = 0; a < 3; a++) {
			int ax[1] = {a}, len[1] = {2};
			const double *co[1] = {D1};
			product(&s[n++], ax, co, len, 1, wk / (h * h));
		}
	return n;
}

static int lut[7][7][7];

int route_energy_offsets(struct route_energy *e, const struct route_grid *g)
{
	/* the union of couplings any energy or constraint row can make: offsets up
	 * to 3 along an axis, and the 5 x 3 and 3 x 3 x 3 neighbourhoods */
	struct stencil s[32];
	int ns, mark[7][7][7];
	memset(mark, 0, sizeof mark);
	for (int en = 0; en < 2; en++) {
		ns = stencils(s, en, 1, 1);
		for (int t = 0; t < ns; t++)
			for (int a = 0; a < s[t].n; a++)
				for (int b = 0; b < s[t].n; b++)
					mark[3 + s[t].d[b][0] - s[t].d[a][0]][3 + s[t].d[b][1] - s[t].d[a][1]]
					    [3 + s[t].d[b][2] - s[t].d[a][2]] = 1;
	}
	for (int i = -1; i <= 1; i++)
		for (int j = -1; j <= 1; j++)
			for (int k = -1; k <= 1; k++)
				mark[3 + i][3 + j][3 + k] = 1;
	mark[3][3][1] = mark[3][3][5] = 1;
	e->noff = 0;
	/* z slowest, x fastest: ascending linear offsets, so columns come out sorted */
	for (int k = 0; k < 7; k++)
		for (int j = 0; j < 7; j++)
			for (int i = 0; i < 7; i++) {
				lut[i][j][k] = -1;
				if (!mark[i][j][k])
					continue;
				lut[i][j][k] = e->noff;
				e->off[e->noff][0] = i - 3, e->off[e->noff][1] = j - 3, e->off[e->noff][2] = k - 3;
				e->loff[e->noff] = ((long)(k - 3) * g->ny + (j - 3)) * g->nx + (i - 3);
				e->noff++;
			}
	return e->noff;
}

static void accumulate(struct route_energy *e, const struct route_grid *g, const struct stencil *s, double w)
{
	int ex[3] = {0, 0, 0};
	for (int a = 0; a < s->n; a++)
		for (int d = 0; d < 3; d++)
			if (s->d[a][d] > ex[d])
				ex[d] = s->d[a][d];
	for (int k = 0; k + ex[2] < g->nz; k++)
		for (int j = 0; j + ex[1] < g->ny; j++)
			for (int i = 0; i + ex[0] < g->nx; i++)
				for (int a = 0; a < s->n; a++) {
					size_t ra = GIDX(g, i + s->d[a][0], j + s->d[a][1], k + s->d[a][2]);
					double *row = e->val + ra * e->noff;
					for (int b = 0; b < s->n; b++)
						row[lut[3 + s->d[b][0] - s->d[a][0]][3 + s->d[b][1] - s->d[a][1]]
						       [3 + s->d[b][2] - s->d[a][2]]] += 2 * w * s->c[a] * s->c[b];
				}
}

void route_energy_build(struct route_energy *e, const struct route_problem *p)
{
	const struct route_grid *g = &p->g;
	struct stencil s[32];
	size_t N = route_nodes(g);
	double cells = (double)(g->nx - 1) * (g->ny - 1) * (g->nz - 1);
	/* lengths in units of the surface's extent L: curvature scales as L^-6 and
	 * compression and stretch as L^-2, so the weights act as w / L^4 on the
	 * millimetre energies, and a surface means the same at any scale */
	double L4 = pow(p->length, 4), wk = p->wk / L4, ws = p->ws / L4;
	int ns = stencils(s, p->energy, g->h, wk);
	route_energy_offsets(e, g);
	e->val = xcalloc(N * e->noff, sizeof *e->val);
	e->f = xcalloc(p->nvar * 2, sizeof *e->f);
	/* a placement stands for one cell of volume h^3; dividing by the grid's
	 * volume makes the energy a mean, independent of resolution */
	for (int t = 0; t < ns; t++)
		accumulate(e, g, &s[t], s[t].w / cells);
	if (ws > 0) {
		/* stretch: base slopes pulled towards those of the surface's (u, v) */
		double w = ws / ((double)(g->nx - 1) * (g->ny - 1)) / (g->h * g->h);
		for (int ax = 0; ax < 2; ax++)
			for (int j = 0; j + (ax == 1) < g->ny; j++)
				for (int i = 0; i + (ax == 0) < g->nx; i++) {
					size_t a = GIDX(g, i, j, g->kb), b = GIDX(g, i + (ax == 0), j + (ax == 1), g->kb);
					int o = lut[3 + (ax == 0)][3 + (ax == 1)][3], mo = lut[3 - (ax == 0)][3 - (ax == 1)][3];
					e->val[a * e->noff + lut[3][3][3]] += 2 * w;
					e->val[b * e->noff + lut[3][3][3]] += 2 * w;
					e->val[a * e->noff + o] -= 2 * w;
					e->val[b * e->noff + mo] -= 2 * w;
					for (int fld = 0; fld < 2; fld++) {
						/* (x_b - x_a)/h - t: the linear term is 2 w t h (x_b - x_a) */
						double t = p->stretch[fld][ax] * g->h;
						e->f[fld * p->nvar + b] += 2 * w * t;
						e->f[fld * p->nvar + a] -= 2 * w * t;
					}
				}
	}
}

void route_energy_apply(const struct route_energy *e, const struct route_grid *g, const double *x, double *y)
{
	size_t N = route_nodes(g);
	#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < N; i++) {
		const double *row = e->val + i * e->noff;
		double s = 0;
		for (int o = 0; o < e->noff; o++)
			if (row[o] != 0)
				s += row[o] * x[(long)i + e->loff[o]];
		y[i] = s;
	}
}

void route_energy_free(struct route_energy *e)
{
	free(e->val);
	free(e->f);
	e->val = e->f = NULL;
}

double route_kkt_scale(const struct route_energy *e, const struct route_grid *g, const double *x,
                       const double *f, size_t nvar)
{
	size_t N = route_nodes(g);
	double hnorm = 0, xm = 0, fm = 0;
	for (size_t i = 0; i < N; i++) {
		double rs = 0;
		for (int o = 0; o < e->noff; o++)
			rs += fabs(e->val[i * e->noff + o]);
		hnorm = fmax(hnorm, rs);
	}
	for (size_t i = 0; i < nvar; i++) {
		xm = fmax(xm, fabs(x[i]));
		fm = fmax(fm, fabs(f[i]));
	}
	return fmax(fmax(hnorm * xm, fm), 1e-300);
}
