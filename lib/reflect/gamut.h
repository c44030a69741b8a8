/* gamut.h: a printer's gamut (the convex hull of its inks' rho curves) seen through
 * a metric, and projection onto it: min_x d(W x, y), x >= 0, sum x = 1. */
#ifndef APPFAB_GAMUT_H
#define APPFAB_GAMUT_H

#include "metric.h"

struct gamut {
	int K;              /* inks */
	const struct metric *m;
	double *G;          /* K x ns x 3: each ink's rendered image, I = sum_i x_i G_i */
	double *GT;         /* ns x 3 x K: the same, ink index fastest (the gradient's layout) */
	double *GP;         /* K x 3 x nsp: the same by channel, samples padded with zeros to
	                     * nsp, a multiple of 4 (the Newton system's layout) */
	int nsp;
	double *W;          /* K x nh x 3: the inks' curves */
	double *Gf;         /* K x ns x 3: each ink's feature (Lab or scaled RGB image) */
	/* The images' span: GP_i = sum_j C[i rp + j] U_j to rounding, with U (r x 3 x nsp,
	 * GP's layout) orthonormal and r the images' numerical rank. When r is well
	 * below K, the Newton system is formed through it (gamut.c). */
	int r, rp;          /* rp: r rounded up to a multiple of 4, C's row stride (zero padded) */
	double *U, *C;
};

struct proj_opts {
	int max_iter;       /* default 200 Newton steps, 3000 for the joint problem */
	double tol;         /* the joint problem: stop when its projected gradient step moves x less (1e-10) */
	double de_tol;      /* one projection: also stop when a step gains less distance (the metric's, Delta E for the thesis's; 0: off) */
};

/* For METRIC_THESIS and METRIC_RGB (the rendered metrics). */
void gamut_init(struct gamut *g, const struct metric *m, int K, const double *inks);
void gamut_free(struct gamut *g);
/* The target's feature (Lab or scaled RGB image) from its rendered image. */
void gamut_target(const struct gamut *g, const double *I, double *Y);
/* F(x) = sum_s w_s |f(W x)_s - Y_s|^p (the metric to the p-th power, no root), and
 * its gradient in x when grad is not NULL. */
double gamut_objective(const struct gamut *g, const double *x, const double *Y, double *grad);
/* Newton steps on the simplex (gamut.c) from the feasible x given, overwritten with
 * the optimum. Returns iterations used; *f gets F(x). */
int gamut_project(const struct gamut *g, const double *Y, double *x, const struct proj_opts *o, double *f);
/* The start of a projection without a better guess: the ink alone whose F is least
 * (x one there, zero elsewhere). From it the Newton steps meet the optimum with
 * fewer inks in their systems than from all inks alike (formats/svbrdf.md, Gamut
 * mapping). */
void gamut_start(const struct gamut *g, const double *Y, double *x);
/* Euclidean projection of v (n) onto the probability simplex, in place. */
void simplex_project(double *v, int n);
/* The rendered image (ns x 3) of ink weights x. */
void gamut_render(const struct gamut *g, const double *x, double *I);

/* Many pixels at once with difference terms (thesis 2.5): F = sum_p F_p(x_p) +
 * alpha sum_(u,v) sum_s w_s |(f_u - f_v) - (Y_u - Y_v)|^p, f = feature of W x. */
struct joint {
	int n;              /* nodes (pixels or clusters) */
	const double *Y;    /* n x ns x 3 target features */
	int nedges;
	const int *edges;   /* 2 per edge */
	double alpha;
};
int gamut_project_joint(const struct gamut *g, const struct joint *j, double *X,
                        const struct proj_opts *o, double *f);

#endif
