// polygon_cgal.cc: the display solid's cap, a simple polygon cut into triangles
// about h across: a constrained Delaunay triangulation of its corners and of a
// grid's points inside it, with exact predicates. Ear clipping, which this
// replaced, cut a long straight-sided outline into slivers as long as the
// outline; the cladding boolean tests every core end near a face's box against
// that face, and each sliver's box held thousands of them.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

extern "C" {
#include "fibre.h"
}

typedef CGAL::Exact_predicates_inexact_constructions_kernel EK;
typedef CGAL::Triangulation_vertex_base_with_info_2<int, EK> Vb;
typedef CGAL::Triangulation_face_base_with_info_2<int, EK> Fbi;
typedef CGAL::Constrained_triangulation_face_base_2<EK, Fbi> Fb;
typedef CGAL::Triangulation_data_structure_2<Vb, Fb> Tds;
typedef CGAL::Constrained_Delaunay_triangulation_2<EK, Tds, CGAL::No_constraint_intersection_tag> CDT;

/* The grid's points inside the polygon and h / 2 or more from its edges; the grid
 * is set off from the outline's corner by odd fractions of h, so that it does not
 * line up with a lattice of fibres laid out from the same corner. */
static std::vector<double> fill_points(const double *poly, int n, double h)
{
	double lo[2] = {poly[0], poly[1]}, hi[2] = {poly[0], poly[1]};
	for (int i = 1; i < n; i++)
		for (int d = 0; d < 2; d++)
			lo[d] = std::min(lo[d], poly[2 * i + d]), hi[d] = std::max(hi[d], poly[2 * i + d]);
	std::vector<double> pts;
	for (long j = 0; lo[1] + (j + 0.382) * h < hi[1]; j++)
		for (long i = 0; lo[0] + (i + 0.618) * h < hi[0]; i++) {
			double x = lo[0] + (i + 0.618) * h, y = lo[1] + (j + 0.382) * h;
			if (polygon_inside(poly, n, x, y) && polygon_edge_distance(poly, n, x, y) >= 0.5 * h)
				pts.push_back(x), pts.push_back(y);
		}
	return pts;
}

extern "C" int polygon_fill(const double *poly, int n, double h, double **pts, int *npts, int **tri, char *err,
                            size_t errlen)
{
	*pts = NULL, *npts = 0, *tri = NULL;
	std::vector<double> q = h > 0 ? fill_points(poly, n, h) : std::vector<double>();
	int m = (int)(q.size() / 2);
	CDT cdt;
	std::vector<CDT::Vertex_handle> vh(n + m);
	try {
		for (int i = 0; i < n + m; i++) {
			const double *p = i < n ? poly + 2 * i : q.data() + 2 * (i - n);
			vh[i] = cdt.insert(EK::Point_2(p[0], p[1]));
			if ((int)cdt.number_of_vertices() != i + 1)
				return snprintf(err, errlen, "the surface's shadow on the base has two corners in one place"), -1;
			vh[i]->info() = i;
		}
		for (int i = 0; i < n; i++)
			cdt.insert_constraint(vh[i], vh[(i + 1) % n]);
	} catch (...) {
		return snprintf(err, errlen, "the surface's shadow on the base is not a simple polygon"), -1;
	}
	/* outside: what the infinite faces reach without crossing an edge of the polygon */
	std::vector<CDT::Face_handle> todo;
	for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
		if ((f->info() = cdt.is_infinite(f) ? 0 : 1) == 0)
			todo.push_back(f);
	while (!todo.empty()) {
		CDT::Face_handle f = todo.back();
		todo.pop_back();
		for (int k = 0; k < 3; k++)
			if (!cdt.is_constrained(CDT::Edge(f, k)) && f->neighbor(k)->info() == 1)
				f->neighbor(k)->info() = 0, todo.push_back(f->neighbor(k));
	}
	std::vector<int> t;
	for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
		for (int k = 0; f->info() == 1 && k < 3; k++)
			t.push_back(f->vertex(k)->info());
	/* a simple polygon with m points inside makes n - 2 + 2 m triangles */
	if ((long)t.size() != 3L * (n - 2 + 2L * m))
		return snprintf(err, errlen, "the surface's shadow on the base is not a simple polygon"), -1;
	*pts = (double *)malloc(sizeof(double) * (q.size() + 1));
	*tri = (int *)malloc(sizeof(int) * (t.size() + 1));
	if (!*pts || !*tri)
		return free(*pts), free(*tri), *pts = NULL, *tri = NULL, snprintf(err, errlen, "out of memory"), -1;
	std::copy(q.begin(), q.end(), *pts);
	std::copy(t.begin(), t.end(), *tri);
	*npts = m;
	return (int)(t.size() / 3);
}
