/* mesh.h: triangle meshes for fibre routing: reading (OFF, OBJ with vt, PLY), the
 * checks routing needs, parameterisation and distance queries (CGAL, behind
 * lib/fibres/mesh_cgal.cc). Functions returning int give 0 on success and -1 with a
 * one-line reason in err. */
#ifndef APPFAB_MESH_H
#define APPFAB_MESH_H
#include <stddef.h>

struct mesh {
	int nv, nf;
	double *xyz;    /* nv x 3 */
	double *uv;     /* nv x 2, or NULL when the file has none */
	int *tri;       /* nf x 3, counter-clockwise seen from the normal's side */
	double unit_mm; /* the file's own unit in mm (3MF states one), or 0: none stated */
};

/* OFF, OBJ, PLY, STL or 3MF, by the name's extension. */
int mesh_read(const char *path, struct mesh *m, char *err, size_t errlen);
/* A 3MF file's build items' meshes, placed, as one mesh; *unit_mm its unit
 * (lib/fibres/threemf.cc, beside the writer). */
int mesh_read_3mf(const char *path, struct mesh *m, double *unit_mm, char *err, size_t errlen);
/* OBJ v, vt and f lines (polygons as fans); vt indices must agree per vertex. */
int mesh_read_obj(const char *path, struct mesh *m, char *err, size_t errlen);
void mesh_free(struct mesh *m);
/* Finite coordinates, valid indices and no face of (near) zero area. */
int mesh_check_geometry(const struct mesh *m, char *err, size_t errlen);
/* An oriented 2-manifold (CGAL's polygon-soup test); with need_disk also one
 * connected component with one boundary loop and Euler characteristic 1. */
int mesh_check_manifold(const struct mesh *m, int need_disk, char *err, size_t errlen);
int mesh_self_intersects(const struct mesh *m);
/* Per-vertex (u, v) by CGAL's Surface_mesh_parameterization: "lscm" (least
 * squares conformal, two pinned vertices), "dcm" (discrete conformal, square
 * border), "mvc" (mean value coordinates, circular border), "arap" (as rigid as
 * possible); the result is scaled into [0,1]^2 keeping its aspect. */
int mesh_parameterize(struct mesh *m, const char *method, char *err, size_t errlen);
/* Area-weighted vertex normals, then `smooth` rounds of neighbour averaging. */
void mesh_vertex_normals(const struct mesh *m, double *n, int smooth);
void mesh_face_normal(const struct mesh *m, int f, double n[3]);
double mesh_face_area(const struct mesh *m, int f);
/* Removes vertices no face uses (exported meshes often carry some; CGAL's
 * parameterisation refuses them); returns how many. */
int mesh_drop_unused(struct mesh *m);
/* The largest side of the mesh's bounding box. */
double mesh_extent(const struct mesh *m);

/* An AABB tree over the faces. */
struct mesh_tree;
struct mesh_tree *mesh_tree_new(const struct mesh *m);
void mesh_tree_free(struct mesh_tree *t);
/* The intersection of segment pq with the mesh nearest p: 1 and hit, face; 0 none. */
int mesh_tree_segment(const struct mesh_tree *t, const double p[3], const double q[3],
                      double hit[3], int *face);
/* The heights at which the vertical line through (x, y) crosses the mesh above z0,
 * ascending, at most max of them. Returns how many. */
int mesh_tree_vertical_hits(const struct mesh_tree *t, double x, double y, double z0, double *zs, int max);
/* Squared distance from p to the mesh, the closest point and its face. */
double mesh_tree_closest(const struct mesh_tree *t, const double p[3], double cp[3], int *face);

#endif
