/* route.h: the implicit variational fibre routing of thesis 4.4: u and v as fields
 * on a voxel grid, minimising a curvature proxy plus weighted compression and base
 * stretch, subject to linear constraints at the surface, the base and along paths.
 * The layout of the problem is formats/route.md. */
#ifndef APPFAB_ROUTE_H
#define APPFAB_ROUTE_H
#include <stddef.h>

#include "mesh.h"

struct route_grid {
	int nx, ny, nz;         /* nodes */
	double o[3], h;         /* node (0,0,0) and spacing, mm */
	int kb;                 /* the base's node layer */
};
#define GIDX(g, i, j, k) ((((size_t)(k)) * (g)->ny + (size_t)(j)) * (g)->nx + (size_t)(i))
static inline size_t route_nodes(const struct route_grid *g)
{
	return (size_t)g->nx * g->ny * g->nz;
}

enum { ENERGY_TRIHARMONIC, ENERGY_THINPLATE };
enum { FIELD_BOTH = 0, FIELD_U = 1, FIELD_V = 2 };
enum { ROW_EQ, ROW_LE, ROW_GE };
#define ROW_MAX 24
#define TPS_N 4                         /* control points per side (thesis: 4 x 4) */
#define TPS_COEF (TPS_N * TPS_N + 3)

/* One linear constraint a.x (op) b on the unknowns [grid nodes, base coefficients]. */
struct route_row {
	int n, field, op, augment;
	size_t idx[ROW_MAX];
	double c[ROW_MAX];
	double b[2];            /* right-hand sides for u and v */
};

/* The base layout u(x, y) = sum alpha_i h_i(x, y) (thesis eq. 4.4): thin-plate
 * radial functions r^2 log r (r scaled by L) at a TPS_N x TPS_N grid over the
 * base rectangle, then 1, x, y (scaled the same way). */
struct tps {
	double lo[2], hi[2], L;
	double c[TPS_N * TPS_N][2];
};
void tps_init(struct tps *t, const double lo[2], const double hi[2]);
void tps_basis(const struct tps *t, double x, double y, double *h);          /* TPS_COEF values */
void tps_basis_grad(const struct tps *t, double x, double y, double *hx, double *hy);
/* Solves (u, v)(x, y) = target by damped Newton from several starts; among the
 * solutions inside [lo, hi] returns the one nearest `prefer`. 0 or -1 none. */
int tps_invert(const struct tps *t, const double *au, const double *av, const double target[2],
               const double prefer[2], double xy[2]);

/* The weights' unit of length is the surface's extent across the base over this
 * (formats/route.md, Weights). */
#define ROUTE_UNIT_DIVISOR 32
/* What route holds before any grid: code, libraries, OpenBLAS's buffers (measured
 * as the peak of a 1,000-voxel run, 20 MiB, with room). */
#define ROUTE_BASE_BYTES (24.0 * (1 << 20))

struct route_problem {
	struct route_grid g;
	int energy;
	double wk, ws;          /* as given, in units of length (formats/route.md) */
	double length;          /* that unit: the surface's extent across the base / 32 */
	double sample_sep;      /* surface samples at least this many voxels apart */
	int layout;             /* 1: base layout (TPS), 0: fixed affine base */
	double affine[2][3];    /* fixed base: u = a0 + a1 x + a2 y */
	double stretch[2][2];   /* the stretch prior's u_x u_y, v_x v_y: their means over the surface */
	struct tps tps;
	size_t nvar;            /* nodes + (layout ? TPS_COEF : 0) */
	struct route_row *rows;
	size_t nrows, caprows;
	size_t nsurf;           /* rows from the surface samples (value and normal) */
};

/* Energy: H in "offset storage" (every node a row of couplings to the nodes at a
 * fixed list of offsets) and the linear term f (u and v columns). */
struct route_energy {
	int noff;
	int off[512][3];
	long loff[512];         /* the offsets as linear index differences */
	double *val;            /* nodes x noff */
	double *f;              /* nvar x 2, column-major (u then v) */
};
int route_energy_offsets(struct route_energy *e, const struct route_grid *g);
void route_energy_build(struct route_energy *e, const struct route_problem *p);
void route_energy_apply(const struct route_energy *e, const struct route_grid *g,
                        const double *x, double *y);    /* y = H x on the node part */
void route_energy_free(struct route_energy *e);

void route_add_row(struct route_problem *p, const struct route_row *r);
/* The cell along axis d (0 x, 1 y, 2 z) that holds coordinate x, and where in it
 * (0 to 1); -1 outside the grid. */
int route_cell(const struct route_grid *g, int d, double x, int *c, double *t);
/* Trilinear weights of the 8 nodes of p's cell (value, or the gradient along `axis`). */
int route_trilinear(const struct route_grid *g, const double p[3], int axis, size_t idx[8], double w[8]);

/* The result of a solve, per field. */
struct route_report {
	double feas[2], kkt[2];         /* max |a.x - b| / max|x|; stationarity, relative */
	int iters[2];
	double t_factor, t_solve;       /* seconds */
	double lnz;                     /* nonzeros of the Cholesky factor */
	double mem_estimate;            /* bytes route will hold at its peak, from the symbolic factor */
	const char *solver[2];
};
/* The scale of the KKT residual both solvers report, so the two figures mean the
 * same: max(|H|_inf max|x|, max|f|) for one field's x and linear term f (nvar). */
double route_kkt_scale(const struct route_energy *e, const struct route_grid *g, const double *x,
                       const double *f, size_t nvar);
/* Solves both fields; x is nvar x 2 (u then v). -1 and err: infeasible, too large,
 * or a numerical failure. */
int route_solve(const struct route_problem *p, const struct route_energy *e, double *x,
                struct route_report *rep, double max_bytes, char *err, size_t errlen);
/* The inequality-constrained case: IPOPT on field `fld` (0 u, 1 v). */
int route_solve_ipopt(const struct route_problem *p, const struct route_energy *e, int fld,
                      double *x, struct route_report *rep, char *err, size_t errlen);

#endif

/* Setting a problem up from a parameterised mesh (lib/fibres/route_setup.c). */
struct route_path {                 /* a relay point or a wall box (mesh coordinates) */
	int field, op;                  /* FIELD_*, ROW_* */
	double value[2];                /* u0 (and v0 for a relay of both) */
	double a[3], b[3];              /* point (a), or box corners (a, b) */
};
struct route_opts {
	double spacing;                 /* mm; 0: from voxels */
	long voxels;
	int margin;                     /* nodes beyond the surface and below the base */
	double base_gap;                /* mm below the surface's lowest point; 0 default */
	double room;                    /* mm of grid beside the surface's box */
	int has_base_z;
	double base_z;                  /* the base plane, routing frame */
	int axis;                       /* 0 auto (mean normal), else 1..6 = +x -x +y -y +z -z */
	int layout, energy, smooth;
	int stretch_fit;                /* the stretch prior pulls to the affine fit's slopes, not the means */
	double wk, ws, sample_sep;
	int has_affine;
	double affine[2][3];
	struct route_path *paths;
	int npaths;
	double max_bytes;
	const char *unit_from;          /* how the mesh's unit was decided, for the stream (or NULL) */
};
/* Rotates m into the routing frame (the base at z = zb facing +z, the surface
 * above), fills p and the per-vertex normals n (rotated). R is the rotation. */
int route_setup(struct route_problem *p, struct mesh *m, double *n, const struct route_opts *o,
                double R[3][3], char *err, size_t errlen);
/* route's output (formats/route.md): the grid of u and v, the base table, the
 * surface's vertices and faces (lib/fibres/route_stream.c, beside its reader). */
struct afs_writer;
/* 0, or -1 with the reason in w->err (afs_write_die in programs). */
int route_write(struct afs_writer *w, const struct route_problem *p, const struct route_opts *o,
                 const struct route_report *rep, const struct mesh *m, const double *nrm, const double *x,
                 const double R[3][3], int argc, char **argv);
/* The surface's mean parameter density |d(u,v)/dA| (the compression normaliser). */
double route_surface_density(const struct mesh *m);
