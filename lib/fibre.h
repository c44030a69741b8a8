/* fibre.h: growing fibres through routed fields (thesis 4.4.5) and their
 * statistics (Table 4.1) with the measured attenuation model of 4.3.4. */
#ifndef APPFAB_FIBRE_H
#define APPFAB_FIBRE_H
#include "mesh.h"
#include "route.h"

struct fibre_field {
	struct route_grid g;
	double *uv;             /* nodes x 2 */
	double *grad;           /* nodes x 6: du/dx, du/dy, du/dz, dv/dx, dv/dy, dv/dz */
	struct tps tps;
	double alpha[2][TPS_COEF];
	struct mesh m;          /* the surface, routing frame, with (u, v) */
	double *nrm;
	struct mesh_tree *tree;
	double density;         /* the surface's mean |d(u,v)/dA|: compression 1 */
	double zb;
};

struct fibre {
	int n, cap;
	double *p;              /* n x 3 */
	double *curv, *comp;    /* per point: 1/mm, and density over the surface's */
	int connected, wrong_side;      /* wrong_side: met the surface from its front */
	double base[2], uv[2], target[3], hit[3];
	double length, mean_curv, max_curv, max_comp, arrival, transmission, drift;
};

/* Central-difference gradients at the nodes (one-sided at the grid's faces). */
void fibre_field_gradients(struct fibre_field *F);
/* Trilinear u, v and gradients at p: -1 outside the grid. */
int fibre_sample(const struct fibre_field *F, const double p[3], double uv[2], double gu[3], double gv[3]);
/* Attenuation per cm at bending radius R cm: 0.37 + 2.5 exp(-1.1 R) (thesis 4.3.4). */
double fibre_attenuation(double R_cm);
/* Grows from base point (x, y) along t = grad u x grad v by RK4 steps of `step`
 * mm until the segment of a step crosses the surface (AABB tree), the fibre
 * leaves the grid, falls below the base or runs past max_len mm. A fibre that meets
 * the surface from the side its normal points to does not connect. */
void fibre_grow(const struct fibre_field *F, const double base[2], double step, double max_len, struct fibre *f);
/* Per-point curvature and compression, and the fibre's statistics. */
void fibre_measure(const struct fibre_field *F, struct fibre *f);
void fibre_free(struct fibre *f);

/* Uniform samples of the surface's (u, v) domain, about `count` of them: uv
 * (n x 2) and the surface points they name (n x 3). Returns n. */
int fibre_targets(const struct mesh *m, int count, double **uv, double **xyz);

/* A PNG (any OpenImageIO format) of a sample of fibres by curvature and of the
 * base parameterisation (lib/fibre_picture.c). */
int fibre_picture(const char *path, const struct fibre *fib, int nf, const struct fibre_field *F,
                  char *err, size_t errlen);

#endif
