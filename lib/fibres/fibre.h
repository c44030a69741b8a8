/* fibre.h: growing fibres through routed fields (thesis 4.4.5) and their
 * statistics (Table 4.1) with the measured attenuation model of 4.3.4. */
#ifndef APPFAB_FIBRE_H
#define APPFAB_FIBRE_H
#include <stdio.h>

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
	int base_layout;        /* route solved the base layout (--base-layout), not a fixed base */
	char unit[96];          /* how route took the mesh's unit (surface.unit; empty in older streams) */
};

struct fibre {
	int n, cap;
	double *p;              /* n x 3 */
	double *curv, *comp;    /* per point: 1/mm, and density over the surface's */
	int connected, wrong_side;      /* wrong_side: met the surface from its front */
	int started;                    /* left its base point: found, in the grid, with a tangent there */
	int left_out;                   /* connected, but no printable core fits: not in the print (1 at the
	                                 * walls, 2 where cores crossed and were thinned, 3 where they
	                                 * still crossed, 4 where neighbours crammed its section) */
	int moves;                      /* steps moved in off the walls */
	double base[2], uv[2], target[3], hit[3];
	double length, mean_curv, max_curv, max_comp, arrival, transmission, drift;
	/* the thesis's compression (4.4.2): fibres per unit length, max(|grad u|,
	 * |grad v|) over the surface's mean, sqrt(density); and where along the fibre
	 * (arc length, 0 base to 1 surface) each compression peaks */
	double max_comp_lin, max_comp_at, max_comp_lin_at;
	double *sec;            /* n x 6 x 3: the hexagonal section's vertices at each point */
	double *core;           /* n: the core's width across its narrowest pair of sides, mm */
	double min_core;
};

/* Has the fibre a core in the print files? */
static inline int fibre_printed(const struct fibre *f)
{
	return f->connected && !f->left_out;
}
/* Of fibres i and j whose cores meet, the one left out: one that moved off the
 * walls (its sections know only its lattice neighbours, not the fibres it came
 * near), else the later. */
static inline int fibre_crossing_loser(const struct fibre *fib, int i, int j)
{
	return fib[i].moves && !fib[j].moves ? i : fib[j].moves && !fib[i].moves ? j : i > j ? i : j;
}

/* Reads route's frames (lib/fibres/route_stream.c); 0, or -1 with the message
 * (input, frame, defect) in err. */
struct afs_reader;
int fibre_field_read(struct afs_reader *r, struct fibre_field *F, char *err, size_t errlen);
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

/* Where a (u, v) lies on the surface: a bucket grid over the (u, v) triangles. */
struct uv_index {
	const struct mesh *m;
	int B, *start, *lst;
	double lo[2], hi[2], bw, bh;
};
void uv_index_build(const struct mesh *m, struct uv_index *ix);
/* The surface point of (u, v) q into xyz: 0, or -1 outside the (u, v) domain. */
int uv_index_locate(const struct uv_index *ix, const double q[2], double xyz[3]);
void uv_index_free(struct uv_index *ix);
/* How fibres grow: RK4 step (mm), the length past which a fibre loops, and the
 * base point preferred where the base layout has several for one (u, v). */
struct fibre_growth {
	double step, max_len, prefer[2];
};
/* Grows fibre f from the base point of its f->uv (fibre_grow) and measures it;
 * a (u, v) with no base point leaves it unstarted, base NaN. */
void fibre_grow_at(const struct fibre_field *F, const struct fibre_growth *g, struct fibre *f);

/* Uniform samples of the surface's (u, v) domain, about `count` of them, on a
 * hexagonal (hex) or square lattice: uv (n x 2), the surface points they name
 * (n x 3) and, if ij is not NULL, their lattice indices (n x 2); lat (if not NULL)
 * gets the (u, v) of lattice point (0, 0), the spacing and the row spacing. Returns n. */
int fibre_targets(const struct mesh *m, int count, int hex, double **uv, double **xyz, int **ij, double *lat);

/* The base's printability (lib/fibres/fibre_base.c): where the base map folds
 * (its Jacobian of the minority sign over the connected fibres' base rectangle:
 * area and the point where it folds most, routing frame) and how many connected fibres start nearer a
 * lattice neighbour than min_spacing (the closest pair's distance and midpoint). */
struct base_check {
	long fold_cells;
	double folded_mm2, fold_at[2];
	int crammed;
	double min_spacing, min_at[2];
};
void fibre_base_check(const struct fibre_field *F, const struct fibre *fib, int nf, const int *ij, double min_spacing,
                      struct base_check *b);
/* Its second half alone, over the printed fibres: crammed, min_spacing and
 * min_at, as they are once rim fibres have moved or been left out. */
void fibre_base_spacing(const struct fibre *fib, int nf, const int *ij, double min_spacing, struct base_check *b);
/* The six lattice neighbours of each fibre (n x 6, -1 where none), counter-
 * clockwise in (u, v), from the hexagonal lattice indices of fibre_targets. */
void fibre_neighbours(const int *ij, int n, int *nb);
/* Hexagonal sections at every point of every connected fibre with cladding gap
 * `gap` mm (lib/fibres/fibre_section.c), only for the fibres which flags when not
 * NULL. Returns how many of their sections collapsed (neighbours nearer than the gap). */
int fibre_sections(const struct fibre_field *F, struct fibre *fib, int nf, const int *nb, double gap,
                   const unsigned char *which);

/* Triangle meshes built here (vertices n x 3, faces n x 3). */
struct trimesh {
	int nv, nf, capv, capf;
	double *v;
	int *f;
	/* when the mesh is fibre_core_mesh tubes one after another: each tube's
	 * section count nk (6 nk + 2 vertices, 12 nk faces), or ntubes 0 */
	int ntubes, *tube_nk;
};
/* The sections a core mesh keeps (into keep, at most f->n): both ends, and where
 * the direction or width changed by tol or max_seg mm passed. Returns how many. */
int fibre_core_sections(const struct fibre *f, double tol, double max_seg, int *keep);
/* Appends fibre f's closed hexagonal tube through the kept sections to m, its
 * ends pushed ext mm further out along the fibre. */
void fibre_core_mesh(const struct fibre *f, const int *keep, int nk, double ext, struct trimesh *m);
void trimesh_free(struct trimesh *m);
/* Sorts vertices by position and faces by index: the same triangles give the
 * same arrays whatever order a library produced them in. */
void trimesh_canonical(struct trimesh *m);
/* Removes the parts (vertex-connected components) that enclose less than
 * min_volume: the zero-volume slivers a boolean can leave beside its result.
 * Returns how many parts went (lib/fibres/fibre_mesh.c). */
long trimesh_drop_slivers(struct trimesh *m, double min_volume);
/* The volume a closed, outward-facing mesh encloses. */
double trimesh_volume(const struct trimesh *m);
/* Binary STL on fp, the file the program stages as name (lib/fibres/stl.c); `what`
 * fills the 80-byte header. An STL past STL_LARGE_BYTES gets a warning naming its
 * size. */
#define STL_LARGE_BYTES (256.0 * (1 << 20))
void stl_write(FILE *fp, const char *name, const struct trimesh *m, const char *what);

/* 3MF bodies: a mesh, its name, and an object-level base material. */
struct threemf_object {
	const char *name, *material;
	const struct trimesh *mesh;
	unsigned char rgb[3];
	int extruder;           /* PrusaSlicer's extruder for this body, from 1 */
};
/* One 3MF file through lib3mf (lib/fibres/threemf.cc), via a renamed temporary. */
int threemf_write(const char *path, const struct threemf_object *obj, int n, char *err, size_t errlen);
/* The display object (lib/fibres/display_solid.c): the surface closed by walls straight
 * down from its boundary to the base plane z = zb and a cap there. The surface must
 * have one boundary loop whose shadow on the base is a simple polygon. */
int display_solid(const struct mesh *q, double zb, struct trimesh *out, double **cap, int *ncap, char *err, size_t errlen);
/* A simple polygon (n points, x y pairs, counter-clockwise) cut into triangles about
 * h mm across (lib/fibres/polygon_cgal.cc): its corners and the points of a grid of
 * spacing h inside it, h / 2 or more from its edges (into *pts, *npts of them),
 * triangulated Delaunay within the polygon's edges. *tri: 3 indices a triangle,
 * counter-clockwise, corners 0 .. n - 1 then the points. h <= 0: no points. How
 * many triangles (n - 2 + 2 *npts), or -1 with err (the polygon is not simple);
 * the caller frees *pts and *tri. */
int polygon_fill(const double *poly, int n, double h, double **pts, int *npts, int **tri, char *err, size_t errlen);
/* Is (x, y) inside the polygon (n points, x y pairs)? */
int polygon_inside(const double *poly, int n, double x, double y);
/* Distance from (x, y) to the polygon's boundary (lib/fibres/fibre_walls.c). */
double polygon_edge_distance(const double *poly, int n, double x, double y);
/* Pulls section vertices towards their fibre until they are inside the shadow
 * polygon and margin mm from its edges (the display solid's walls), for fibres
 * whose point is inside; returns how many sections changed (lib/fibres/fibre_walls.c).
 * Only the fibres which flags (all when NULL); narrow (nf flags, may be NULL)
 * marks those a pull left narrower than res, and with shadow those with a point
 * outside the polygon; pulled_of (may be NULL) counts each one's sections pulled. */
long fibre_sections_inside(struct fibre *fib, int nf, const double *poly, int n, double margin, double res,
                           int shadow, const unsigned char *which, unsigned char *narrow, int *pulled_of);
/* The walls' pull with rim fibres moved: a fibre the pull leaves narrower than
 * res moves inwards on the lattice (its (u, v) towards its neighbours', at most
 * half the spacing) and grows again, sections recomputed, until none is; one
 * that cannot move far enough is left out of the print (f->left_out 1). Moves
 * are counted from t0, the fibres' first targets (nf x 3). With shadow, a fibre
 * that passes outside the polygon moves too (the cladding cannot hold it there).
 * Returns the sections pulled in, as fibre_sections_inside counts them. */
struct wall_moves {
	int moved, left_out;
	double moved_max;       /* the largest move, mm on the surface */
	double left_at[3];      /* where the first fibre left out meets the surface */
};
struct wall_job {
	const struct fibre_field *F;
	struct fibre *fib;
	int nf;
	const int *nb;                  /* the lattice's six neighbours of each fibre, -1 for none */
	const double *poly_mm;          /* the walls' shadow polygon in (x, y), npoly corners */
	int npoly;
	double gap_mm, res_mm;          /* the cladding gap, the printer's resolution */
	const struct fibre_growth *g;
	const struct uv_index *ix;
	double spacing;                 /* the lattice's, in (u, v) */
	const double *t0;
	int shadow;
};
long fibre_moved_from_walls(const struct wall_job *j, struct wall_moves *wm);
/* Do triangles a and b (9 coordinates each) meet? Exact predicates; degenerate
 * triangles meet nothing (lib/fibres/crossing_cgal.cc). */
int triangles_intersect(const double *a, const double *b);
/* A tube's faces in groups, each inside a capsule (an axis segment and a radius):
 * its segments (12 faces from one kept section to the next) and its two caps (6
 * faces each, interleaved). Neighbouring tubes' capsules stay apart by about the
 * cladding gap, so few pairs of groups need their triangles tested; boxes of long
 * slanted faces would overlap all the time (lib/fibres/fibre_untangle.c). */
struct tube_chunk {
	double a[3], b[3], r;
	double lo[3], hi[3];    /* a box round the capsule, a little wider than meeting allows */
	long f0;
	int n, stride;
};
/* The nk + 1 groups of the tube at vertex vo and face fo of m: segments 0 .. nk - 2,
 * then the two caps. */
void tube_chunks(const struct trimesh *m, long vo, long fo, int nk, struct tube_chunk *k);
/* May two groups' faces meet (their capsules do)? */
int tube_chunks_meet(const struct tube_chunk *a, const struct tube_chunk *b);
/* The cores (into cores) and, when ext >= 0, the copy pushed ext mm out for the
 * cladding boolean (into pushed), both free of crossings: the sections shrunk
 * about the fibre where tubes cross, a round at a time, or with thin 0 refused
 * where they cross. Tubes are tested against themselves and their lattice
 * neighbours nb (6 per fibre, from fibre_neighbours) and the neighbours'
 * neighbours. 0, or -1 with the fibres and place in err; or, where cores still
 * cross after thinning and out is not NULL (nf flags, zeroed by the caller), -2
 * with one fibre of each crossing pair flagged in out and err as for -1. */
struct thin_memo;
int fibre_cores_thinned(struct fibre *fib, int nf, const int *nb, double tol, double max_seg, double ext, int thin,
                        struct thin_memo *memo, struct trimesh *cores, struct trimesh *pushed, long *shrunk,
                        unsigned char *out, char *err, size_t errlen);
/* What the first call's crossing checks found before thinning, kept for later
 * calls on sections built again: the tubes that come out bit for bit as then are
 * not tested against each other again. */
struct thin_memo *thin_memo_new(void);
void thin_memo_free(struct thin_memo *t);
/* out = a minus b; a, b and out checked closed and free of self-intersections,
 * except b when flags has TRIMESH_B_CHECKED: the caller has (lib/fibres/difference_cgal.cc).
 * When b is tubes (b->ntubes), the openings their ends make are cut directly
 * where they cross a's faces cleanly (into cut_ends, how many ends were; none
 * with TRIMESH_COREFINE), the rest by CGAL's corefinement; the stretch of each tube that no face of a comes
 * near stays out of it and is joined to its result afterwards, checked against
 * every other tube (unless TRIMESH_B_APART: the caller has, by
 * trimesh_tubes_crossing). Returns how many tubes were, or -1. */
enum { TRIMESH_B_CHECKED = 1, TRIMESH_COREFINE = 2, TRIMESH_B_APART = 4 };
int trimesh_difference(const struct trimesh *a, const struct trimesh *b, int flags, struct trimesh *out,
                       int *cut_ends, char *err, size_t errlen);
/* Tubes b (b->ntubes) whose middle stretches (all but the end segments) meet
 * another tube, tested every tube against every other, not only lattice
 * neighbours: how many pairs (tube indices, the lesser first, sorted; at most max
 * into pairs), and in at a corner where they meet. 0 when none do. */
long trimesh_tubes_crossing(const struct trimesh *b, int *pairs, long max, double at[3]);

/* Voxel slices (lib/fibres/fibre_slices.c): layers of `layer` mm at dpi_x x dpi_y,
 * each voxel core, cladding or empty; cladding also wherever core would come
 * closer than half the gap to the display's walls. With dir, one 8-bit PNG per
 * layer (255 core, 128 cladding, 0 empty) and manifest.tsv there; with gcvf, a
 * GrabCAD Voxel Print job written to that stream (named gcvf_name): the layers
 * as RGBA PNGs and ConfigFile.xml naming the resolution, the layer thickness
 * and material[0] (core) and material[1] (cladding) with their voxel counts.
 * lat: the hexagonal lattice's u0, v0, spacing and row spacing; ij from
 * fibre_targets. counts (may be NULL) gets the empty, cladding and core voxels
 * and the voxels turned to cladding at the walls. */
struct slice_opts {
	double gap, dpi_x, dpi_y, layer;
	const char *dir;
	FILE *gcvf;
	const char *gcvf_name, *material[2];
	double *png_seconds;            /* if not NULL: the .gcvf's PNG deflate, seconds of thread time */
};
int fibre_slices(const struct fibre_field *F, const struct fibre *fib, int nf, const int *ij, const double lat[4],
                 const struct slice_opts *o, long counts[4], char *err, size_t errlen);

/* A PNG (any OpenImageIO format) of a sample of fibres by curvature and of the
 * base parameterisation (lib/fibres/fibre_picture.c). */
int fibre_picture(const char *path, const struct fibre *fib, int nf, const struct fibre_field *F,
                  char *err, size_t errlen);

/* mesh-fibers' stream (lib/fibres/fibre_table.c; the columns in formats/route.md) */
#define FIBRE_TABLE_NCOLS 36
#define FIBRE_BUNDLE_NCOLS 8
extern const char *const fibre_table_cols[FIBRE_TABLE_NCOLS + 1];
extern const char *const fibre_bundle_cols[FIBRE_BUNDLE_NCOLS + 1];
struct afs_writer;
struct afs_reader;
struct afs_frame;
/* Median and max over the connected fibres of each bundle column. */
void fibre_bundle(const struct fibre *fib, int nf, double bundle[2][FIBRE_BUNDLE_NCOLS]);
/* The fibres table and the bundle table, after the polylines frame. */
int fibre_tables_write(struct afs_writer *w, const struct fibre *fib, int nf,
                       const double bundle[2][FIBRE_BUNDLE_NCOLS], int argc, char **argv);
/* The bundle table as TSV (mesh-fibers --stats). */
void fibre_bundle_tsv(FILE *fp, const double bundle[2][FIBRE_BUNDLE_NCOLS]);
/* The index of column NAME of a fibres table frame; -1 when it has none. */
int fibre_table_column(const struct afs_frame *f, const char *name);

/* The printable bundle (lib/fibres/fibre_print.c). */
struct fibre_print_opts {
	double gap;             /* cladding gap, mm */
	double resolution;      /* the printer's, mm: narrower sections are counted */
	double tolerance_deg;   /* a core mesh keeps a section where the fibre turns this much */
	double max_segment;     /* ... or after this many mm */
	long max_triangles;     /* budget for the cores; 0 none */
	int thin;               /* thin crossing cores (else refuse) */
	int meshes;             /* build the core meshes */
	int cladding;           /* and the cladding */
	/* with growth and uvix: rim fibres the walls would pull too narrow move in */
	const struct fibre_growth *growth;
	const struct uv_index *uvix;
	double spacing;         /* the lattice's, in (u, v) */
	int allow_narrow;       /* print sections narrower than the resolution (else leave their fibres out) */
	int corefine;           /* the cladding by CGAL's corefinement alone, no openings cut directly */
};
struct fibre_print {
	int collapsed;                  /* sections whose neighbours were nearer than the gap */
	int printed;                    /* fibres connected and not left out */
	long inside_walls, thinned, kept, below_resolution;
	struct wall_moves walls;        /* rim fibres moved off the walls or left out */
	double narrow_at[3];            /* the thinnest section below the resolution */
	int thinned_out;                /* fibres left out where thinning made them too narrow */
	double thinned_out_at[3];       /* the first of them, where it meets the surface */
	int crossed_out;                /* fibres left out where cores still crossed after thinning */
	double crossed_out_at[3];
	int crammed_out;                /* fibres left out where neighbours left a section too narrow */
	double crammed_out_at[3];
	long slivers;           /* parts of the cladding boolean smaller than a printer voxel, dropped */
	double core_q[3];               /* core widths: min, median, max (mm) */
	struct trimesh cores, cladding;
	double t_cross, t_bool;         /* seconds: crossing checks and thinning, the boolean
	                                   (with its test of every tube against every other) */
	int tubes, joined;      /* cores in the boolean, and those whose middles it left out */
	int ends_cut;           /* tube ends whose openings were cut without the corefinement */
};
/* Sections for every connected fibre (ij: lattice indices of fibre_targets), and
 * with o->meshes the cores and with o->cladding the cladding. -1 and err on failure. */
int fibre_print_build(const struct fibre_field *F, struct fibre *fib, int nf, const int *ij,
                      const struct fibre_print_opts *o, struct fibre_print *pr, char *err, size_t errlen);

#endif
