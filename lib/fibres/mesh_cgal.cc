// mesh_cgal.cc: the CGAL side of lib/fibres/mesh.h (reading, topology, parameterisation,
// self-intersection and AABB queries). The C side owns the arrays; CGAL objects
// live only inside these functions or behind the opaque mesh_tree.
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Discrete_conformal_map_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Mean_value_coordinates_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/ARAP_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Square_border_parameterizer_3.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_triangle_primitive.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "mesh.h"
}

namespace PMP = CGAL::Polygon_mesh_processing;
namespace SMP = CGAL::Surface_mesh_parameterization;
typedef CGAL::Simple_cartesian<double> K;
typedef CGAL::Exact_predicates_inexact_constructions_kernel EK;
typedef CGAL::Surface_mesh<K::Point_3> SM;

static int fail(char *err, size_t n, const char *msg)
{
	snprintf(err, n, "%s", msg);
	return -1;
}

static std::vector<std::vector<std::size_t>> soup_faces(const struct mesh *m)
{
	std::vector<std::vector<std::size_t>> f(m->nf);
	for (int i = 0; i < m->nf; i++)
		f[i] = {(std::size_t)m->tri[3 * i], (std::size_t)m->tri[3 * i + 1],
		        (std::size_t)m->tri[3 * i + 2]};
	return f;
}

template <class Mesh, class Pt> static void build(const struct mesh *m, Mesh &sm)
{
	std::vector<typename Mesh::Vertex_index> v(m->nv);
	for (int i = 0; i < m->nv; i++)
		v[i] = sm.add_vertex(Pt(m->xyz[3 * i], m->xyz[3 * i + 1], m->xyz[3 * i + 2]));
	for (int i = 0; i < m->nf; i++)
		sm.add_face(v[m->tri[3 * i]], v[m->tri[3 * i + 1]], v[m->tri[3 * i + 2]]);
}

extern "C" int mesh_read(const char *path, struct mesh *m, char *err, size_t errlen)
{
	std::string p(path);
	std::string ext = p.size() > 4 ? p.substr(p.size() - 4) : "";
	std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
	memset(m, 0, sizeof *m);
	if (ext == ".obj")
		return mesh_read_obj(path, m, err, errlen);
	if (ext == ".3mf") {
		double u = 1;
		int rc = mesh_read_3mf(path, m, &u, err, errlen);
		m->unit_mm = u;
		return rc;
	}
	// STL, what CAD and slicers hand around, is a triangle soup: CGAL's reader
	// merges its repeated corners into shared vertices
	if (ext != ".off" && ext != ".ply" && ext != ".stl")
		return fail(err, errlen, "unknown mesh format (expected .off, .obj, .ply, .stl or .3mf)");
	std::vector<K::Point_3> pts;
	std::vector<std::vector<std::size_t>> polys;
	FILE *probe = fopen(path, "rb");
	if (!probe)
		return snprintf(err, errlen, "cannot open: %s", strerror(errno)), -1;
	fclose(probe);
	bool ok;
	try {
		ok = CGAL::IO::read_polygon_soup(p, pts, polys, CGAL::parameters::verbose(false));
	} catch (...) {
		ok = false;
	}
	if (!ok || pts.empty())
		return fail(err, errlen, "not a readable mesh (CGAL could not parse it)");
	// a cut-off ASCII STL parses as corners without a whole facet
	if (polys.empty())
		return fail(err, errlen, "not a readable mesh (no whole face)");
	std::size_t nt = 0;
	for (auto &f : polys) {
		if (f.size() < 3)
			return fail(err, errlen, "a face with fewer than 3 vertices");
		nt += f.size() - 2;
	}
	if (pts.size() > 50000000 || nt > 100000000)
		return fail(err, errlen, "mesh too large");
	m->nv = (int)pts.size();
	m->nf = (int)nt;
	m->xyz = (double *)malloc(sizeof(double) * 3 * m->nv);
	m->tri = (int *)malloc(sizeof(int) * 3 * (m->nf ? m->nf : 1));
	if (!m->xyz || !m->tri)
		return fail(err, errlen, "out of memory");
	for (int i = 0; i < m->nv; i++)
		for (int k = 0; k < 3; k++)
			m->xyz[3 * i + k] = pts[i][k];
	std::size_t t = 0;
	for (auto &f : polys)
		for (std::size_t k = 1; k + 1 < f.size(); k++, t++) {
			if (f[0] >= pts.size() || f[k] >= pts.size() || f[k + 1] >= pts.size())
				return fail(err, errlen, "a face refers to a vertex that does not exist");
			m->tri[3 * t] = (int)f[0], m->tri[3 * t + 1] = (int)f[k], m->tri[3 * t + 2] = (int)f[k + 1];
		}
	return 0;
}

extern "C" int mesh_check_manifold(const struct mesh *m, int need_disk, char *err, size_t errlen)
{
	auto polys = soup_faces(m);
	if (!PMP::is_polygon_soup_a_polygon_mesh(polys))
		return fail(err, errlen, "not an oriented 2-manifold (an edge has more than two faces, "
		                         "a vertex joins separate fans, or neighbours disagree in orientation)");
	if (!need_disk)
		return 0;
	SM sm;
	build<SM, K::Point_3>(m, sm);
	std::size_t used = 0;
	for (auto v : sm.vertices())
		if (!sm.is_isolated(v))
			used++;
	auto fcc = sm.add_property_map<SM::Face_index, std::size_t>("f:cc").first;
	std::size_t ncc = PMP::connected_components(sm, fcc);
	std::vector<SM::Halfedge_index> cycles;
	PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
	long euler = (long)used - (long)sm.number_of_edges() + (long)sm.number_of_faces();
	if (ncc != 1 || cycles.size() != 1 || euler != 1) {
		snprintf(err, errlen, "not a topological disk (%zu components, %zu boundary loops, "
		         "Euler characteristic %ld): give it (u, v) to route it", ncc, cycles.size(), euler);
		return -1;
	}
	return 0;
}

extern "C" int mesh_self_intersects(const struct mesh *m)
{
	CGAL::Surface_mesh<EK::Point_3> sm;
	build<CGAL::Surface_mesh<EK::Point_3>, EK::Point_3>(m, sm);
	return PMP::does_self_intersect(sm) ? 1 : 0;
}

extern "C" int mesh_parameterize(struct mesh *m, const char *method, char *err, size_t errlen)
{
	SM sm;
	build<SM, K::Point_3>(m, sm);
	SM::Halfedge_index bhd = PMP::longest_border(sm).first;
	if (bhd == SM::null_halfedge())
		return fail(err, errlen, "the mesh has no border to parameterise from");
	auto uvmap = sm.add_property_map<SM::Vertex_index, K::Point_2>("v:uv").first;
	SMP::Error_code e;
	std::string mth(method);
	try {
		if (mth == "lscm")
			e = SMP::parameterize(sm, SMP::LSCM_parameterizer_3<SM>(), bhd, uvmap);
		else if (mth == "dcm")
			e = SMP::parameterize(sm, SMP::Discrete_conformal_map_parameterizer_3<SM,
			    SMP::Square_border_arc_length_parameterizer_3<SM>>(), bhd, uvmap);
		else if (mth == "mvc")
			e = SMP::parameterize(sm, SMP::Mean_value_coordinates_parameterizer_3<SM>(), bhd, uvmap);
		else if (mth == "arap")
			e = SMP::parameterize(sm, SMP::ARAP_parameterizer_3<SM>(), bhd, uvmap);
		else
			return fail(err, errlen, "unknown parameterisation (lscm, dcm, mvc, arap)");
	} catch (const std::exception &x) {
		/* CGAL's preconditions throw: one line, not an abort */
		std::string what(x.what());
		std::replace(what.begin(), what.end(), '\n', ' ');
		snprintf(err, errlen, "CGAL cannot parameterise this mesh: %.200s", what.c_str());
		return -1;
	}
	if (e != SMP::OK) {
		snprintf(err, errlen, "CGAL parameterisation failed: %s", SMP::get_error_message(e));
		return -1;
	}
	double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
	for (auto v : sm.vertices())
		for (int k = 0; k < 2; k++)
			lo[k] = std::min(lo[k], uvmap[v][k]), hi[k] = std::max(hi[k], uvmap[v][k]);
	double s = std::max(hi[0] - lo[0], hi[1] - lo[1]);
	if (!(s > 0))
		return fail(err, errlen, "CGAL parameterisation is degenerate");
	free(m->uv);
	m->uv = (double *)malloc(sizeof(double) * 2 * m->nv);
	if (!m->uv)
		return fail(err, errlen, "out of memory");
	for (int i = 0; i < m->nv; i++) {
		SM::Vertex_index v((SM::size_type)i);
		for (int k = 0; k < 2; k++)
			m->uv[2 * i + k] = (uvmap[v][k] - lo[k]) / s;
	}
	return 0;
}

typedef std::vector<K::Triangle_3>::const_iterator TriIt;
typedef CGAL::AABB_triangle_primitive<K, TriIt> Prim;
typedef CGAL::AABB_traits<K, Prim> Traits;
typedef CGAL::AABB_tree<Traits> Tree;

struct mesh_tree {
	std::vector<K::Triangle_3> tris;
	Tree tree;
};

extern "C" struct mesh_tree *mesh_tree_new(const struct mesh *m)
{
	mesh_tree *t = new mesh_tree;
	t->tris.reserve(m->nf);
	for (int f = 0; f < m->nf; f++) {
		const double *a = m->xyz + 3 * m->tri[3 * f], *b = m->xyz + 3 * m->tri[3 * f + 1],
		             *c = m->xyz + 3 * m->tri[3 * f + 2];
		t->tris.push_back(K::Triangle_3(K::Point_3(a[0], a[1], a[2]), K::Point_3(b[0], b[1], b[2]),
		                                K::Point_3(c[0], c[1], c[2])));
	}
	t->tree.insert(t->tris.begin(), t->tris.end());
	t->tree.build();
	t->tree.accelerate_distance_queries();
	return t;
}

extern "C" void mesh_tree_free(struct mesh_tree *t)
{
	delete t;
}

extern "C" int mesh_tree_segment(const struct mesh_tree *t, const double p[3], const double q[3],
                                 double hit[3], int *face)
{
	K::Point_3 P(p[0], p[1], p[2]), Q(q[0], q[1], q[2]);
	K::Segment_3 s(P, Q);
	if (s.is_degenerate() || !t->tree.do_intersect(s))
		return 0;
	std::vector<Tree::Intersection_and_primitive_id<K::Segment_3>::Type> hits;
	t->tree.all_intersections(s, std::back_inserter(hits));
	double best = 1e300;
	int found = 0;
	for (auto &h : hits) {
		K::Point_3 x;
		if (const K::Point_3 *pt = boost::get<K::Point_3>(&h.first))
			x = *pt;
		else if (const K::Segment_3 *sg = boost::get<K::Segment_3>(&h.first))
			x = CGAL::squared_distance(P, sg->source()) < CGAL::squared_distance(P, sg->target())
			        ? sg->source() : sg->target();
		else
			continue;
		double d = CGAL::squared_distance(P, x);
		if (d < best) {
			best = d, found = 1;
			hit[0] = x.x(), hit[1] = x.y(), hit[2] = x.z();
			*face = (int)(h.second - t->tris.begin());
		}
	}
	return found;
}

extern "C" double mesh_tree_closest(const struct mesh_tree *t, const double p[3], double cp[3], int *face)
{
	K::Point_3 P(p[0], p[1], p[2]);
	auto r = t->tree.closest_point_and_primitive(P);
	cp[0] = r.first.x(), cp[1] = r.first.y(), cp[2] = r.first.z();
	*face = (int)(r.second - t->tris.begin());
	return CGAL::squared_distance(P, r.first);
}

extern "C" int mesh_tree_vertical_hits(const struct mesh_tree *t, double x, double y, double z0, double *zs, int max)
{
	/* every crossing of the vertical line through (x, y) above z0, ascending */
	K::Ray_3 ray(K::Point_3(x, y, z0), K::Direction_3(0, 0, 1));
	std::vector<Tree::Intersection_and_primitive_id<K::Ray_3>::Type> hits;
	t->tree.all_intersections(ray, std::back_inserter(hits));
	std::vector<double> z;
	for (auto &h : hits)
		if (const K::Point_3 *p = boost::get<K::Point_3>(&h.first))
			z.push_back(p->z());
		else if (const K::Segment_3 *s = boost::get<K::Segment_3>(&h.first))
			z.push_back(0.5 * (s->source().z() + s->target().z()));
	std::sort(z.begin(), z.end());
	/* an edge shared by two faces is met twice: count it once */
	int n = 0;
	for (std::size_t i = 0; i < z.size(); i++)
		if (n == 0 || fabs(z[i] - zs[n - 1]) > 1e-9 * (1 + fabs(z[i])))
			if (n < max)
				zs[n++] = z[i];
	return n;
}
