// openings_cgal.cc: the cladding's openings where the core tubes leave the display
// solid, cut without a general boolean. A tube meets the solid's faces only in a
// zone of segments at each end; where every edge there that joins a corner inside
// the solid to one outside crosses its surface once, and no other edge does, each
// wall triangle meets the surface in one polyline, found by walking a's faces with
// exact tests, its points constructed in doubles. a's cut faces and the kept part
// of each wall are triangulated again (constrained Delaunay in their own planes,
// exact predicates, no new points). The few ends this does not take go to CGAL's
// corefinement against the result so far. The result is checked closed and free
// of self-intersections, as the corefinement's is: CGAL's exact constructions are
// what made the whole boolean slow, the checks afterwards are what make this safe.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tube_cgal.h"

namespace PMP = CGAL::Polygon_mesh_processing;
typedef CGAL::Triangulation_vertex_base_with_info_2<long, EK> Vb;
typedef CGAL::Triangulation_face_base_with_info_2<int, EK> Fbi;
typedef CGAL::Constrained_triangulation_face_base_2<EK, Fbi> Fb;
typedef CGAL::Triangulation_data_structure_2<Vb, Fb> Tds;
typedef CGAL::Constrained_Delaunay_triangulation_2<EK, Tds, CGAL::No_constraint_intersection_tag> CDT;
typedef CGAL::Box_intersection_d::Box_with_info_d<double, 3, long> IBox;

namespace {

struct soup {
	std::vector<double> v;      // a's vertices, then b's (from nb0), then the cut's points
	long nb0;
	EK::Point_3 p(long i) const { return EK::Point_3(v[3 * i], v[3 * i + 1], v[3 * i + 2]); }
	long add(const EK::Point_3 &q)
	{
		v.push_back(q.x()), v.push_back(q.y()), v.push_back(q.z());
		return (long)(v.size() / 3) - 1;
	}
	/* a point on the face or edge through the n points c: in a coordinate they all
	 * share (a flat base, a wall), exactly theirs */
	long add_on(const EK::Point_3 &q, const long *c, int n)
	{
		long i = add(q);
		for (int d = 0; d < 3; d++) {
			bool same = true;
			for (int k = 1; k < n; k++)
				same &= v[3 * c[k] + d] == v[3 * c[0] + d];
			if (same)
				v[3 * i + d] = v[3 * c[0] + d];
		}
		return i;
	}
};

/* A directed edge is a boundary of the region to keep when known says so: the
 * region lies on its left (1) or on neither side (0, an edge inside an opening);
 * -1: a constraint only. */
struct cedge {
	long a, b;
	int known;
};

/* The region the edges bound, in the plane of normal n, as triangles turning as n
 * does, and into side (when given) for each edge that is only a constraint whether
 * the region lies on its left; false where the edges cross, meet a point they do
 * not end at, or label a face both ways. */
bool triangulate(const soup &S, const double *n, const std::vector<cedge> &e, std::vector<long> &tri,
                 std::vector<int> *side = NULL)
{
	int d = std::fabs(n[0]) > std::fabs(n[1]) ? (std::fabs(n[0]) > std::fabs(n[2]) ? 0 : 2)
	                                          : (std::fabs(n[1]) > std::fabs(n[2]) ? 1 : 2);
	int i = (d + 1) % 3, j = (d + 2) % 3;
	if (n[d] < 0)
		std::swap(i, j);
	CDT cdt;
	std::unordered_map<long, CDT::Vertex_handle> vh;
	try {
		for (const auto &c : e)
			for (long id : {c.a, c.b})
				if (!vh.count(id)) {
					auto h = cdt.insert(EK::Point_2(S.v[3 * id + i], S.v[3 * id + j]));
					if (vh.size() + 1 != cdt.number_of_vertices())
						return false;      // two points project to one
					h->info() = id, vh[id] = h;
				}
		for (const auto &c : e)
			cdt.insert_constraint(vh[c.a], vh[c.b]);
	} catch (...) {
		return false;
	}
	for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
		f->info() = cdt.is_infinite(f) ? 0 : -1;
	std::vector<CDT::Face_handle> todo;
	auto label = [&](CDT::Face_handle f, int l) {
		if (f->info() >= 0 && f->info() != l)
			return false;
		if (f->info() < 0)
			f->info() = l, todo.push_back(f);
		return true;
	};
	for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
		if (cdt.is_infinite(f))
			todo.push_back(f);
	for (const auto &c : e) {
		CDT::Face_handle f;
		int k;
		if (!cdt.is_edge(vh[c.a], vh[c.b], f, k))
			return false;
		if (c.known < 0)
			continue;
		CDT::Face_handle l = f->vertex(cdt.ccw(k)) == vh[c.a] ? f : f->neighbor(k), r = l == f ? f->neighbor(k) : f;
		if (!label(l, c.known) || !label(r, 0))
			return false;
	}
	while (!todo.empty()) {
		CDT::Face_handle f = todo.back();
		todo.pop_back();
		for (int k = 0; k < 3; k++)
			if (!cdt.is_constrained(CDT::Edge(f, k)) && !label(f->neighbor(k), f->info()))
				return false;
	}
	for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
		if (f->info() < 0)
			return false;
		if (f->info() == 1)
			for (int k = 0; k < 3; k++)
				tri.push_back(f->vertex(k)->info());
	}
	for (const auto &c : e) {
		CDT::Face_handle f;
		int k;
		if (side && c.known < 0 && cdt.is_edge(vh[c.a], vh[c.b], f, k))
			side->push_back((f->vertex(cdt.ccw(k)) == vh[c.a] ? f : f->neighbor(k))->info());
	}
	return true;
}

void normal(const soup &S, long a, long b, long c, double *n)
{
	double u[3], w[3];
	for (int d = 0; d < 3; d++)
		u[d] = S.v[3 * b + d] - S.v[3 * a + d], w[d] = S.v[3 * c + d] - S.v[3 * a + d];
	n[0] = u[1] * w[2] - u[2] * w[1], n[1] = u[2] * w[0] - u[0] * w[2], n[2] = u[0] * w[1] - u[1] * w[0];
}

uint64_t ekey(long u, long v) { return (uint64_t)std::min(u, v) << 32 | (uint64_t)std::max(u, v); }

/* where a polyline crosses an edge of a: the point, and the face it leaves */
struct crossing {
	double t;
	long id, from;
};

/* an end's cut, into its own buffers: kept only when all its walls cut */
struct tube_cut {
	std::vector<std::pair<long, cedge>> fc;
	std::vector<std::pair<uint64_t, crossing>> onedge;
	std::vector<long> kept, kept_w;      // the kept parts, and the wall each is of
};

/* One cut of a by the tubes of b, its stages in the order cut_openings runs them. */
struct openings {
	const struct trimesh *a, *b;
	const std::vector<tube> &tu;
	soup S;
	long ob;      // b's vertex i is ob + i
	/* each end's zone: the segments from that end on whose walls meet a; between
	 * the zones no segment may */
	std::vector<int> z0, z1;
	/* left to the corefinement: an end (2 c + e) or the whole tube */
	std::vector<char> bad, whole;
	std::unordered_map<uint64_t, long> across;      // directed edge of a -> its face
	/* the zones' wall triangles and caps (faces of b), where each end's begin, the end of each */
	std::vector<long> wf, wc, wt;
	std::vector<std::pair<long, long>> meet;      // (w, face of a), sorted
	std::vector<size_t> m0;                       // wall w's meetings: m0[w] .. m0[w + 1] - 1
	std::vector<signed char> side;                // a zone corner of b inside a (1), outside (0)
	ESM am;                                       // a as a mesh
	std::unordered_map<uint64_t, std::pair<long, long>> cut;      // edge of b -> point, face of a
	std::vector<std::vector<cedge>> fc;                           // each cut face's constraints
	std::unordered_map<uint64_t, std::vector<crossing>> onedge;   // edge of a -> its crossings
	std::vector<long> kept, kept_w;                               // the end walls' kept parts, each one's wall
	std::vector<long> atri_f;                                     // the face of a each triangle of a cut face is of
	std::vector<char> cutf, gone;      // a's faces cut, and swallowed by an opening
	std::unordered_map<uint64_t, int> inner;      // an uncrossed edge of a cut face: is the cladding on its inner side?

	openings(const struct trimesh *a_, const struct trimesh *b_, const std::vector<tube> &tu_)
	    : a(a_), b(b_), tu(tu_), ob(a_->nv), z0(tu_.size()), z1(tu_.size()), bad(2 * tu_.size(), 0),
	      whole(tu_.size(), 0), fc(a_->nf), cutf(a_->nf, 0), gone(a_->nf, 0)
	{
		S.v.assign(a->v, a->v + 3L * a->nv);
		S.v.insert(S.v.end(), b->v, b->v + 3L * b->nv);
		S.nb0 = ob;
	}
	EK::Triangle_3 atri(long f) const
	{
		return EK::Triangle_3(S.p(a->f[3 * f]), S.p(a->f[3 * f + 1]), S.p(a->f[3 * f + 2]));
	}
	EK::Triangle_3 wtri(long w) const
	{
		const int *g = b->f + 3 * wf[w];
		return EK::Triangle_3(S.p(ob + g[0]), S.p(ob + g[1]), S.p(ob + g[2]));
	}
	/* the face across the directed edge u, v */
	long beyond(long u, long v) const
	{
		auto it = across.find((uint64_t)v << 32 | (uint64_t)u);
		return it == across.end() ? -1L : it->second;
	}

	void zones(const std::vector<char> &near);
	bool index_a();
	void end_walls();
	void meetings();
	bool corner_sides();
	bool wall_edges(size_t w, bool in[3], int *io, int *oi);
	bool wall_polyline(size_t w, int io, int oi, tube_cut &L, std::vector<long> &pl, std::vector<long> &faces);
	bool wall(size_t w, tube_cut &L);
	void cut_walls();
	bool cut_face(long f, std::vector<long> &atris);
	bool swallow();
	void bad_bodies(std::vector<long> &faces, std::vector<long> *closed, std::unordered_map<long, long> &fan,
	                std::vector<size_t> *body0 = nullptr);
	void derived(std::vector<long> &d0, std::vector<long> &dl) const;
	bool cut_crosses(const std::vector<long> &F, size_t na, size_t nk) const;
	std::vector<char> near_bodies(const std::vector<long> &faces, const std::vector<size_t> &body0) const;
	bool near_parts(ESM &m, ESM::Property_map<ESM::Edge_index, bool> cut, const std::vector<long> &id, const ESM &o,
	                bool inside, std::unordered_map<fkey, long, fkey_hash> &made, std::vector<long> &R);
	bool cut_bad_near(std::vector<long> &F, size_t na);
	bool cut_bad(std::vector<long> &F, size_t na);
	bool emit(const std::vector<long> &F, struct trimesh *out) const;
};

void openings::zones(const std::vector<char> &near)
{
	long seg = 0;
	for (size_t c = 0; c < tu.size(); c++) {
		const tube &t = tu[c];
		int s0 = 0, s1 = t.nk - 2;
		while (s0 < s1 && near[seg + s0])
			s0++;
		while (s1 >= s0 && near[seg + s1])
			s1--;
		/* segments 0 .. s0 - 1 and s1 + 1 .. nk - 2 are the zones; a fan must be
		 * able to close each at its inner ring */
		while (s0 <= s1 && !convex_ring(b, t.v0 + 6L * s0))
			s0++;
		while (s1 >= s0 && !convex_ring(b, t.v0 + 6L * (s1 + 1)))
			s1--;
		whole[c] = bad[2 * c] = bad[2 * c + 1] = s0 == 0 || s1 == t.nk - 2 || s0 > s1;
		z0[c] = s0, z1[c] = s1;
		seg += t.nk - 1;
	}
}

/* false where a has a directed edge twice: not a manifold to walk */
bool openings::index_a()
{
	for (long f = 0; f < a->nf; f++)
		for (int k = 0; k < 3; k++) {
			uint64_t u = (uint32_t)a->f[3 * f + k], v = (uint32_t)a->f[3 * f + (k + 1) % 3];
			if (!across.emplace(u << 32 | v, f).second)
				return false;
		}
	return true;
}

void openings::end_walls()
{
	wc.assign(2 * tu.size() + 1, 0);
	for (size_t c = 0; c < tu.size(); c++) {
		const tube &t = tu[c];
		for (int e = 0; e < 2; wt.resize(wf.size(), (long)(2 * c + e)), wc[2 * c + e + 1] = (long)wf.size(), e++) {
			if (bad[2 * c + e])
				continue;
			for (long f = t.f0 + 12L * (e ? z1[c] + 1 : 0); f < t.f0 + 12L * (e ? t.nk - 1 : z0[c]); f++)
				wf.push_back(f);
			for (int j = 0; j < 6; j++)
				wf.push_back(t.f0 + 12L * (t.nk - 1) + 2 * j + e);
		}
	}
}

/* the faces of a each wall meets */
void openings::meetings()
{
	std::vector<IBox> wbox, abox;
	for (size_t w = 0; w < wf.size(); w++) {
		CGAL::Bbox_3 box;
		for (int k = 0; k < 3; k++)
			box += S.p(ob + b->f[3 * wf[w] + k]).bbox();
		wbox.push_back(IBox(box, (long)w));
	}
	for (long f = 0; f < a->nf; f++)
		abox.push_back(IBox(atri(f).bbox(), f));
	CGAL::box_intersection_d(wbox.begin(), wbox.end(), abox.begin(), abox.end(), [&](const IBox &w, const IBox &f) {
		if (CGAL::do_intersect(wtri(w.info()), atri(f.info())))
			meet.push_back({w.info(), f.info()});
	});
	std::sort(meet.begin(), meet.end());
	m0.assign(wf.size() + 1, 0);
	for (const auto &m : meet)
		m0[m.first + 1]++;
	for (size_t w = 0; w < wf.size(); w++)
		m0[w + 1] += m0[w];
}

/* which of the zones' corners lie inside a: exact ray casts; an end with a corner
 * on a's surface goes to the corefinement */
bool openings::corner_sides()
{
	std::vector<ESM::Vertex_index> v(a->nv);
	for (long i = 0; i < a->nv; i++)
		v[i] = am.add_vertex(S.p(i));
	for (long f = 0; f < a->nf; f++)
		if (am.add_face(v[a->f[3 * f]], v[a->f[3 * f + 1]], v[a->f[3 * f + 2]]) == ESM::null_face())
			return false;
	CGAL::Side_of_triangle_mesh<ESM, EK> inside(am);
	side.assign(b->nv, -1);
	for (size_t w = 0; w < wf.size(); w++)
		for (int k = 0; k < 3; k++) {
			long i = b->f[3 * wf[w] + k];
			if (side[i] < 0) {
				CGAL::Bounded_side bs = inside(S.p(ob + i));
				bad[wt[w]] |= bs == CGAL::ON_BOUNDARY;
				side[i] = bs == CGAL::ON_BOUNDED_SIDE;
			}
		}
	return true;
}

/* Wall w's edges: one with both ends on one side stays clear of a, one that joins
 * inside to outside crosses a once (its point into cut). io, oi: the edge that
 * leaves a, the one that comes back (-1: none). */
bool openings::wall_edges(size_t w, bool in[3], int *io, int *oi)
{
	const int *g = b->f + 3 * wf[w];
	for (int k = 0; k < 3; k++)
		in[k] = side[g[k]];
	*io = *oi = -1;
	for (int k = 0; k < 3; k++) {
		long p = g[k], q = g[(k + 1) % 3];
		EK::Segment_3 s(S.p(ob + p), S.p(ob + q));
		if (in[k] == in[(k + 1) % 3]) {
			for (size_t m = m0[w]; m < m0[w + 1]; m++)
				if (CGAL::do_intersect(s, atri(meet[m].second)))
					return false;
			continue;
		}
		*(in[k] ? io : oi) = k;
		uint64_t key = ekey(p, q);
		if (cut.count(key))
			continue;
		long hit = -1;
		for (size_t m = m0[w]; m < m0[w + 1]; m++)
			if (CGAL::do_intersect(s, atri(meet[m].second))) {
				if (hit >= 0)
					return false;
				hit = meet[m].second;
			}
		if (hit < 0)
			return false;
		auto x = CGAL::intersection(s, atri(hit));
		const EK::Point_3 *pt = x ? boost::get<EK::Point_3>(&*x) : NULL;
		if (!pt)
			return false;
		long fv[3] = {a->f[3 * hit], a->f[3 * hit + 1], a->f[3 * hit + 2]};
		cut[key] = {S.add_on(*pt, fv, 3), hit};
	}
	return true;
}

/* the polyline from where wall w goes out (E1) to where it comes back (E2), and
 * the faces of a it crosses, walked edge to edge */
bool openings::wall_polyline(size_t w, int io, int oi, tube_cut &L, std::vector<long> &pl, std::vector<long> &faces)
{
	const int *g = b->f + 3 * wf[w];
	auto E1 = cut[ekey(g[io], g[(io + 1) % 3])], E2 = cut[ekey(g[oi], g[(oi + 1) % 3])];
	pl = {E1.first}, faces = {E1.second};
	EK::Triangle_3 W = wtri(w);
	uint64_t came = UINT64_MAX;
	for (long cur = E1.second; cur != E2.second;) {
		if (faces.size() > 64)
			return false;
		int ex = -1;
		for (int k = 0; k < 3; k++) {
			long u = a->f[3 * cur + k], v = a->f[3 * cur + (k + 1) % 3];
			if (ekey(u, v) != came && CGAL::do_intersect(EK::Segment_3(S.p(u), S.p(v)), W)) {
				if (ex >= 0)
					return false;
				ex = k;
			}
		}
		if (ex < 0)
			return false;
		long u = a->f[3 * cur + ex], v = a->f[3 * cur + (ex + 1) % 3];
		auto nx = across.find((uint64_t)v << 32 | (uint64_t)u);
		EK::Segment_3 s(S.p(u), S.p(v));
		auto x = CGAL::intersection(s, W);
		const EK::Point_3 *pt = x ? boost::get<EK::Point_3>(&*x) : NULL;
		if (!pt || nx == across.end())
			return false;
		long ev[2] = {u, v}, id = S.add_on(*pt, ev, 2), lo = std::min(u, v), hi = std::max(u, v);
		double t2 = 0, num = 0;
		for (int d = 0; d < 3; d++) {
			double dd = S.v[3 * hi + d] - S.v[3 * lo + d];
			num += (S.v[3 * id + d] - S.v[3 * lo + d]) * dd, t2 += dd * dd;
		}
		came = ekey(u, v);
		L.onedge.push_back({came, {num / t2, id, cur}});
		pl.push_back(id);
		cur = nx->second;
		faces.push_back(cur);
	}
	pl.push_back(E2.first);
	return true;
}

bool openings::wall(size_t w, tube_cut &L)
{
	const int *g = b->f + 3 * wf[w];
	bool in[3];
	int io, oi;
	if (!wall_edges(w, in, &io, &oi))
		return false;
	if (io < 0 && oi < 0) {
		/* wholly inside, kept as it is, or outside; either way clear of a */
		if (m0[w + 1] > m0[w])
			return false;
		if (in[0])
			L.kept.insert(L.kept.end(), {ob + g[0], ob + g[1], ob + g[2]}), L.kept_w.push_back((long)w);
		return true;
	}
	std::vector<long> pl, faces;
	if (io < 0 || oi < 0 || !wall_polyline(w, io, oi, L, pl, faces))
		return false;
	/* the wall meets a only along its polyline */
	std::vector<long> fs(faces);
	std::sort(fs.begin(), fs.end());
	if (std::unique(fs.begin(), fs.end()) != fs.end() || fs.size() != m0[w + 1] - m0[w])
		return false;
	for (size_t k = 0; k < fs.size(); k++)
		if (fs[k] != meet[m0[w] + k].second)
			return false;
	/* the opening keeps the cladding on its left, seen from outside a */
	for (size_t k = 0; k + 1 < pl.size(); k++)
		L.fc.push_back({faces[k], {pl[k], pl[k + 1], 1}});
	/* the wall's kept part: its ring corners from E2 round to E1, then the polyline */
	std::vector<cedge> ce;
	std::vector<long> cyc;
	for (int k = (oi + 1) % 3;; k = (k + 1) % 3) {
		cyc.push_back(ob + g[k]);
		if (k == io)
			break;
	}
	cyc.insert(cyc.end(), pl.begin(), pl.end());
	for (size_t k = 0; k < cyc.size(); k++)
		ce.push_back({cyc[k], cyc[(k + 1) % cyc.size()], 1});
	double n[3];
	normal(S, ob + g[0], ob + g[1], ob + g[2], n);
	if (!triangulate(S, n, ce, L.kept))
		return false;
	L.kept_w.resize(L.kept.size() / 3, (long)w);
	return true;
}

/* every clean end's walls cut, and what the ends that cut whole leave in fc,
 * onedge and kept */
void openings::cut_walls()
{
	std::vector<tube_cut> cuts(bad.size());
	for (size_t q = 0; q < bad.size(); q++)
		for (long w = wc[q]; !bad[q] && w < wc[q + 1]; w++)
			bad[q] = !wall((size_t)w, cuts[q]);
	for (size_t q = 0; q < bad.size(); q++) {
		if (bad[q])
			continue;
		for (auto &x : cuts[q].fc)
			fc[x.first].push_back(x.second);
		for (auto &x : cuts[q].onedge)
			onedge[x.first].push_back(x.second);
		kept.insert(kept.end(), cuts[q].kept.begin(), cuts[q].kept.end());
		kept_w.insert(kept_w.end(), cuts[q].kept_w.begin(), cuts[q].kept_w.end());
	}
}

/* a's cut face f: its edges split where openings cross them; a stretch of edge
 * between a crossing that leaves the face and one that enters lies in an opening */
bool openings::cut_face(long f, std::vector<long> &atris)
{
	cutf[f] = 1;
	for (int k = 0; k < 3; k++) {
		long u = a->f[3 * f + k], v = a->f[3 * f + (k + 1) % 3];
		auto it = onedge.find(ekey(u, v));
		if (it == onedge.end()) {
			fc[f].push_back({u, v, -1});
			continue;
		}
		std::vector<crossing> x = it->second;
		std::sort(x.begin(), x.end(), [](const crossing &p, const crossing &q) { return p.t < q.t; });
		if (u > v)
			std::reverse(x.begin(), x.end());
		long prev = u;
		/* before the first crossing: in an opening when that crossing leaves f */
		int open = x[0].from == f;
		for (size_t i = 0; i <= x.size(); i++) {
			long next = i < x.size() ? x[i].id : v;
			fc[f].push_back({prev, next, open ? 0 : 1});
			if (i < x.size()) {
				if ((x[i].from == f) != (bool)open || (i && x[i].t == x[i - 1].t))
					return false;
				open = !open;
			}
			prev = next;
		}
	}
	double n[3];
	std::vector<int> sd;
	normal(S, a->f[3 * f], a->f[3 * f + 1], a->f[3 * f + 2], n);
	if (!triangulate(S, n, fc[f], atris, &sd))
		return false;
	atri_f.resize(atris.size() / 3, f);
	for (size_t i = 0, j = 0; i < fc[f].size(); i++)
		if (fc[f][i].known < 0)
			inner[(uint64_t)fc[f][i].a << 32 | (uint64_t)fc[f][i].b] = sd[j++];
	return true;
}

/* faces of a that an opening swallows whole: from each edge of a cut face that
 * lies in an opening, the uncut faces beyond, up to cut faces that agree */
bool openings::swallow()
{
	std::vector<long> todo;
	for (const auto &x : inner)
		if (x.second == 0) {
			long g = beyond((long)(x.first >> 32), (long)(x.first & 0xffffffffu));
			if (g < 0)
				return false;
			if (!cutf[g] && !gone[g])
				gone[g] = 1, todo.push_back(g);
		}
	while (!todo.empty()) {
		long g = todo.back();
		todo.pop_back();
		for (int k = 0; k < 3; k++) {
			long u = a->f[3 * g + k], v = a->f[3 * g + (k + 1) % 3], h = beyond(u, v);
			if (h < 0)
				return false;
			if (cutf[h]) {
				auto it = inner.find((uint64_t)v << 32 | (uint64_t)u);
				if (it == inner.end() || it->second != 0)
					return false;
			} else if (!gone[h])
				gone[h] = 1, todo.push_back(h);
		}
	}
	return true;
}

/* Do faces i and j of F (soup numbers) cross? CGAL's tests for faces of one mesh
 * (Polygon_mesh_processing/self_intersections.h), on soup numbers: two sharing an
 * edge cross where they fold onto each other, two sharing a corner where an edge
 * of either meets the other. */
bool faces_cross(const soup &S, const long *f, const long *g)
{
	int shared = 0, fi = -1, gi = -1;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			if (f[i] == g[j])
				shared++, fi = i, gi = j;
	if (shared == 3)
		return true;
	if (shared == 2) {
		long fo = -1, go = -1;      // the corners off the shared edge
		for (int i = 0; i < 3; i++) {
			if (f[i] != g[0] && f[i] != g[1] && f[i] != g[2])
				fo = f[i];
			if (g[i] != f[0] && g[i] != f[1] && g[i] != f[2])
				go = g[i];
		}
		long u = f[0] == fo ? f[1] : f[0], v = f[2] == fo ? f[1] : f[2];
		return CGAL::coplanar(S.p(u), S.p(v), S.p(fo), S.p(go)) &&
		       CGAL::coplanar_orientation(S.p(u), S.p(v), S.p(fo), S.p(go)) == CGAL::POSITIVE;
	}
	EK::Triangle_3 t1(S.p(f[0]), S.p(f[1]), S.p(f[2])), t2(S.p(g[0]), S.p(g[1]), S.p(g[2]));
	if (shared == 1)
		return CGAL::do_intersect(t1, EK::Segment_3(S.p(g[(gi + 1) % 3]), S.p(g[(gi + 2) % 3]))) ||
		       CGAL::do_intersect(t2, EK::Segment_3(S.p(f[(fi + 1) % 3]), S.p(f[(fi + 2) % 3])));
	return CGAL::do_intersect(t1, t2);
}

/* What is left of each face f of a in F: F's faces dl[d0[f]] .. dl[d0[f + 1] - 1]
 * (F holds the uncut faces in order, then the cut ones' triangles) */
void openings::derived(std::vector<long> &d0, std::vector<long> &dl) const
{
	d0.assign(a->nf + 1, 0);
	for (long f = 0; f < a->nf; f++)
		if (!cutf[f] && !gone[f])
			d0[f + 1]++;
	for (long f : atri_f)
		d0[f + 1]++;
	for (long f = 0; f < a->nf; f++)
		d0[f + 1] += d0[f];
	dl.resize(d0[a->nf]);
	std::vector<long> fill(d0.begin(), d0.end() - 1);
	long i = 0;
	for (long f = 0; f < a->nf; f++)
		if (!cutf[f] && !gone[f])
			dl[fill[f]++] = i++;
	for (long f : atri_f)
		dl[fill[f]++] = i++;
}

/* Does F (soup numbers) intersect itself? F is a's uncut faces, the triangles of
 * its cut faces (to na), the walls' kept parts (nk of them), then the fans that
 * close the cut ends, if any. a was checked clean, and b's tubes were checked
 * apart from each other (trimesh_difference); each face of F lies in a face of a
 * or of b. So a face can only cross one of the other kind, whose faces met: a
 * wall's parts and the triangles of the faces of a it met (meet), and a fan and
 * what is left of a face of a it meets. Testing only those, not every face near
 * another (CGAL's does_self_intersect), spares the tubes' walls the tests against
 * their own neighbours, which were nine tenths of the cut's time. */
bool openings::cut_crosses(const std::vector<long> &F, size_t na, size_t nk) const
{
	long n = (long)(F.size() / 3);
	bool bad = false;
	#pragma omp parallel for reduction(|| : bad)
	for (long i = 0; i < n; i++)
		bad = bad || CGAL::collinear(S.p(F[3 * i]), S.p(F[3 * i + 1]), S.p(F[3 * i + 2]));
	std::vector<long> d0, dl, k0(wf.size() + 1, 0);
	derived(d0, dl);
	for (long w : kept_w)
		k0[w + 1]++;
	for (size_t w = 0; w < wf.size(); w++)
		k0[w + 1] += k0[w];
	auto box = [&](long x) { return S.p(F[3 * x]).bbox() + S.p(F[3 * x + 1]).bbox() + S.p(F[3 * x + 2]).bbox(); };
	auto cross = [&](long x, long y) { return CGAL::do_overlap(box(x), box(y)) && faces_cross(S, &F[3 * x], &F[3 * y]); };
	#pragma omp parallel for schedule(dynamic, 1024) reduction(|| : bad)
	for (size_t m = 0; m < meet.size(); m++)
		for (long x = (long)na + k0[meet[m].first]; !bad && x < (long)na + k0[meet[m].first + 1]; x++)
			for (long y = d0[meet[m].second]; !bad && y < d0[meet[m].second + 1]; y++)
				bad = cross(x, dl[y]);
	std::vector<IBox> fans, abox;
	for (long x = (long)(na + nk); x < n; x++)
		fans.push_back(IBox(box(x), x));
	for (long f = 0; !fans.empty() && f < a->nf; f++)
		abox.push_back(IBox(atri(f).bbox(), f));
	std::vector<std::pair<long, long>> near;
	CGAL::box_intersection_d(fans.begin(), fans.end(), abox.begin(), abox.end(),
	                         [&](const IBox &x, const IBox &f) { near.push_back({x.info(), f.info()}); });
	#pragma omp parallel for schedule(dynamic, 256) reduction(|| : bad)
	for (size_t k = 0; k < near.size(); k++) {
		long x = near[k].first, f = near[k].second;
		if (!bad && CGAL::do_intersect(EK::Triangle_3(S.p(F[3 * x]), S.p(F[3 * x + 1]), S.p(F[3 * x + 2])), atri(f)))
			for (long y = d0[f]; !bad && y < d0[f + 1]; y++)
				bad = cross(x, dl[y]);
	}
	return bad;
}

/* What goes to the corefinement: faces, the ends left to it (their zones and caps,
 * each closed by a fan facing out across its inner ring) and whole tubes, in b's
 * vertex numbers; closed, the cut so far closed by a fan facing in across each cut
 * end's inner ring; fan, a point on a closing fan -> that fan. */
void openings::bad_bodies(std::vector<long> &faces, std::vector<long> *closed, std::unordered_map<long, long> &fan,
                          std::vector<size_t> *body0)
{
	for (size_t c = 0; c < tu.size(); c++) {
		const tube &t = tu[c];
		if (whole[c] && body0)
			body0->push_back(faces.size());
		for (long f = t.f0; whole[c] && f < t.f0 + 12L * t.nk; f++)
			faces.insert(faces.end(), b->f + 3 * f, b->f + 3 * f + 3);
		for (int e = 0; !whole[c] && e < 2; e++) {
			long r = t.v0 + 6L * (e ? z1[c] + 1 : z0[c]);
			for (int k = 0; k < 6; k++)
				fan[r + k + S.nb0] = (long)(2 * c + e);
			if (!bad[2 * c + e]) {
				for (int k = 1; closed && k < 5; k++)
					closed->insert(closed->end(), {S.nb0 + r, S.nb0 + r + k + 1 - e, S.nb0 + r + k + e});
				continue;
			}
			if (body0)
				body0->push_back(faces.size());
			for (long f = t.f0 + 12L * (e ? z1[c] + 1 : 0); f < t.f0 + 12L * (e ? t.nk - 1 : z0[c]); f++)
				faces.insert(faces.end(), b->f + 3 * f, b->f + 3 * f + 3);
			for (int j = 0; j < 6; j++) {
				const int *g = b->f + 3 * (t.f0 + 12L * (t.nk - 1) + 2 * j + e);
				faces.insert(faces.end(), g, g + 3);
			}
			for (int k = 1; k < 5; k++)
				faces.insert(faces.end(), {r, r + k + e, r + k + 1 - e});
		}
	}
}

/* A and B's difference R (the corefinement changes its input: a copy), beside
 * old, A's faces by their corners */
bool corefine_checked(ESM &A, ESM &B, ESM &R, std::unordered_map<fkey, char, fkey_hash> &old)
{
	ESM A2(A);
	bool clean = false, cut = false;
	#pragma omp parallel sections num_threads(2)
	{
		#pragma omp section
		{
			clean = CGAL::is_closed(A);
			each_face(A, [&](const fkey &k) { old.emplace(k, 0); });
		}
		#pragma omp section
		{
			try {
				cut = CGAL::is_closed(B) && PMP::corefine_and_compute_difference(A2, B, R) && CGAL::is_closed(R);
			} catch (...) {
			}
		}
	}
	return clean && cut;
}

/* R free of self-intersections where it differs from old: its new faces and
 * those they come near */
bool fresh_clean(const ESM &R, const std::unordered_map<fkey, char, fkey_hash> &old)
{
	std::vector<IBox> fresh, all;
	for (auto f : R.faces()) {
		auto h = R.halfedge(f);
		const EK::Point_3 &p = R.point(R.source(h)), &q = R.point(R.target(h)), &r = R.point(R.target(R.next(h)));
		IBox box(p.bbox() + q.bbox() + r.bbox(), (long)f);
		all.push_back(box);
		if (!old.count(face_key(p, q, r)))
			fresh.push_back(box);
	}
	std::vector<ESM::Face_index> range;
	std::vector<char> in(R.number_of_faces() + R.number_of_removed_faces(), 0);
	CGAL::box_intersection_d(fresh.begin(), fresh.end(), all.begin(), all.end(), [&](const IBox &, const IBox &o) {
		if (!in[o.info()])
			in[o.info()] = 1, range.push_back(ESM::Face_index((ESM::size_type)o.info()));
	});
	try {
		return !PMP::does_self_intersect(range, R);
	} catch (...) {
		return false;
	}
}

/* Does the soup's triangles F intersect itself (CGAL's test)? */
bool self_intersects(const soup &S, const std::vector<long> &F)
{
	ESM m;
	std::unordered_map<long, ESM::Vertex_index> vi;
	auto vx = [&](long i) {
		auto it = vi.find(i);
		return it != vi.end() ? it->second : (vi[i] = m.add_vertex(S.p(i)));
	};
	for (size_t i = 0; i < F.size(); i += 3)
		if (m.add_face(vx(F[i]), vx(F[i + 1]), vx(F[i + 2])) == ESM::null_face())
			return true;
	try {
		return PMP::does_self_intersect(m);
	} catch (...) {
		return true;
	}
}

/* Which faces of a come near a bad body (faces from body0[k] on, b's vertex
 * numbers in threes, are body k's): those that meet its box */
std::vector<char> openings::near_bodies(const std::vector<long> &faces, const std::vector<size_t> &body0) const
{
	std::vector<IBox> bbox, abox;
	for (size_t k = 0; k < body0.size(); k++) {
		size_t end = k + 1 < body0.size() ? body0[k + 1] : faces.size();
		CGAL::Bbox_3 box = S.p(ob + faces[body0[k]]).bbox();
		for (size_t i = body0[k]; i < end; i++)
			box += S.p(ob + faces[i]).bbox();
		bbox.push_back(IBox(box, (long)k));
	}
	for (long f = 0; f < a->nf; f++)
		abox.push_back(IBox(atri(f).bbox(), f));
	std::vector<char> nearf(a->nf, 0);
	CGAL::box_intersection_d(bbox.begin(), bbox.end(), abox.begin(), abox.end(), [&](const IBox &x, const IBox &f) {
		nearf[f.info()] |= CGAL::do_intersect(atri(f.info()), x.bbox());
	});
	return nearf;
}

/* The parts of m that the corefinement's new edges (cut) bound, those with a
 * point inside o (or outside) into R, facing into o's hole when inside, on soup
 * numbers: m's vertices as they were (id), and the points it made, which the two
 * meshes share, once each (made). False where a part's point is on o's surface. */
bool openings::near_parts(ESM &m, ESM::Property_map<ESM::Edge_index, bool> cut, const std::vector<long> &id,
                          const ESM &o, bool inside, std::unordered_map<fkey, long, fkey_hash> &made,
                          std::vector<long> &R)
{
	auto part = m.add_property_map<ESM::Face_index, std::size_t>("f:part").first;
	size_t n = PMP::connected_components(m, part, PMP::parameters::edge_is_constrained_map(cut));
	std::vector<signed char> keep(n, -1);
	CGAL::Side_of_triangle_mesh<ESM, EK> side(o);
	for (auto f : m.faces()) {
		if (keep[part[f]] >= 0)
			continue;
		auto h = m.halfedge(f);
		CGAL::Bounded_side bs =
		    side(CGAL::centroid(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h)))));
		if (bs == CGAL::ON_BOUNDARY)
			return false;
		keep[part[f]] = (bs == CGAL::ON_BOUNDED_SIDE) == inside;
	}
	auto soup_id = [&](ESM::Vertex_index v) {
		if ((size_t)v < id.size())
			return id[v];
		fkey k = {};
		const EK::Point_3 &q = m.point(v);
		k.c[0] = q.x(), k.c[1] = q.y(), k.c[2] = q.z();
		auto it = made.find(k);
		return it != made.end() ? it->second : (made[k] = S.add(q));
	};
	for (auto f : m.faces()) {
		if (!keep[part[f]])
			continue;
		auto h = m.halfedge(f);
		long c[3] = {soup_id(m.source(h)), soup_id(m.target(h)), soup_id(m.target(m.next(h)))};
		R.insert(R.end(), {c[0], inside ? c[2] : c[1], inside ? c[1] : c[2]});
	}
	return true;
}

/* The bad ends by CGAL's corefinement of what is near them alone: P, the faces F
 * keeps of the faces of a near a bad body (an open patch), against the bodies B.
 * Only faces of a can meet B (the tubes are apart), and a face of a beyond P does
 * not come near it, so the rest of F stays as it is. P's parts outside B stay,
 * B's parts inside a stay, facing into the hole, and its fans go; each part is
 * told by where a point of it lies, the parts being what the corefinement's new
 * edges bound. False, F untouched, where a test is not clear or the result not
 * clean: cut_bad decides. */
bool openings::cut_bad_near(std::vector<long> &F, size_t na)
{
	std::vector<long> faces, d0, dl;
	std::vector<size_t> body0;
	std::unordered_map<long, long> fan;
	if (cut_crosses(F, na, kept.size() / 3))
		return false;
	bad_bodies(faces, nullptr, fan, &body0);
	derived(d0, dl);
	std::vector<char> nearf = near_bodies(faces, body0), inP(F.size() / 3, 0);
	ESM P, B;
	std::vector<long> pid, bid;      // P's and B's vertices as they were: their soup numbers
	std::unordered_map<long, ESM::Vertex_index> vi;
	auto vertex = [&](ESM &m, std::vector<long> &id, long i) {
		auto it = vi.find(i);
		if (it != vi.end())
			return it->second;
		id.push_back(i);
		return vi[i] = m.add_vertex(S.p(i));
	};
	for (long f = 0; f < a->nf; f++)
		for (long y = d0[f]; nearf[f] && y < d0[f + 1]; y++) {
			const long *g = &F[3 * dl[y]];
			inP[dl[y]] = 1;
			if (P.add_face(vertex(P, pid, g[0]), vertex(P, pid, g[1]), vertex(P, pid, g[2])) == ESM::null_face())
				return false;
		}
	vi.clear();
	for (size_t i = 0; i < faces.size(); i += 3)
		if (B.add_face(vertex(B, bid, ob + faces[i]), vertex(B, bid, ob + faces[i + 1]),
		               vertex(B, bid, ob + faces[i + 2])) == ESM::null_face())
			return false;
	if (!CGAL::is_closed(B))
		return false;
	auto pc = P.add_property_map<ESM::Edge_index, bool>("e:cut", false).first;
	auto bc = B.add_property_map<ESM::Edge_index, bool>("e:cut", false).first;
	try {
		PMP::corefine(P, B, PMP::parameters::edge_is_constrained_map(pc).throw_on_self_intersection(true),
		              PMP::parameters::edge_is_constrained_map(bc));
	} catch (...) {
		return false;
	}
	std::vector<long> R;
	std::unordered_map<fkey, long, fkey_hash> made;
	if (!near_parts(P, pc, pid, B, false, made, R) || !near_parts(B, bc, bid, am, true, made, R))
		return false;
	/* the fans go, the middles join there; what the corefinement made must be
	 * clean in itself, and it meets nothing of F beyond P */
	std::vector<long> Rf;
	for (size_t i = 0; i < R.size(); i += 3)
		if (!(fan.count(R[i]) && fan.count(R[i + 1]) && fan.count(R[i + 2]) && fan[R[i]] == fan[R[i + 1]] &&
		      fan[R[i + 1]] == fan[R[i + 2]]))
			Rf.insert(Rf.end(), R.begin() + i, R.begin() + i + 3);
	if (self_intersects(S, Rf))
		return false;
	std::vector<long> G;
	for (size_t x = 0; x < F.size() / 3; x++)
		if (!inP[x])
			G.insert(G.end(), F.begin() + 3 * x, F.begin() + 3 * x + 3);
	G.insert(G.end(), Rf.begin(), Rf.end());
	F.swap(G);
	return true;
}

/* The ends the cut cannot take (a wall edge that leaves a and comes back, a corner
 * on its surface), and whole tubes whose middle comes near a, by CGAL's
 * corefinement: F (the cut so far) closed by a fan across each cut end's inner
 * ring, minus those ends closed the same way, into F without the fans. False
 * where either body or the result is not closed and clean. */
bool openings::cut_bad(std::vector<long> &F, size_t na)
{
	std::vector<long> faces, closed(F);
	std::unordered_map<long, long> fan;
	bad_bodies(faces, &closed, fan);
	if (cut_crosses(closed, na, kept.size() / 3))
		return false;
	ESM A, B, R;
	std::unordered_map<long, ESM::Vertex_index> vi;
	for (size_t i = 0; i < closed.size(); i++)
		if (!vi.count(closed[i]))
			vi[closed[i]] = A.add_vertex(S.p(closed[i]));
	for (size_t i = 0; i < closed.size(); i += 3)
		if (A.add_face(vi[closed[i]], vi[closed[i + 1]], vi[closed[i + 2]]) == ESM::null_face())
			return false;
	faces_sm(b, faces, B);
	std::unordered_map<fkey, char, fkey_hash> old;
	if (!corefine_checked(A, B, R, old) || !fresh_clean(R, old))
		return false;
	/* the points R shares with the cut so far or the tubes are theirs, the rest new */
	std::unordered_map<fkey, long, fkey_hash> at;      // a point in a key's first three
	auto pkey = [](const double *p) {
		fkey k = {};
		memcpy(k.c, p, 3 * sizeof *p);
		return k;
	};
	for (long i : closed)
		at.emplace(pkey(&S.v[3 * i]), i);
	for (long i : faces)
		at.emplace(pkey(b->v + 3 * i), S.nb0 + i);
	F.clear();
	for (auto f : R.faces()) {
		auto h = R.halfedge(f);
		ESM::Vertex_index c[3] = {R.source(h), R.target(h), R.target(R.next(h))};
		long id[3], on[3];
		for (int k = 0; k < 3; k++) {
			double p[3] = {R.point(c[k]).x(), R.point(c[k]).y(), R.point(c[k]).z()};
			auto it = at.find(pkey(p));
			id[k] = it != at.end() ? it->second : (at[pkey(p)] = S.add(R.point(c[k])));
			auto fi = fan.find(id[k]);
			on[k] = fi != fan.end() ? fi->second : -1 - k;
		}
		/* the fans go: the tubes' middles join there */
		if (on[0] == on[1] && on[1] == on[2])
			continue;
		F.insert(F.end(), id, id + 3);
	}
	return true;
}

/* the faces F (soup numbers) as out, its vertices renumbered in first use; false
 * where they do not fit a trimesh (cut_openings checks that they close) */
bool openings::emit(const std::vector<long> &F, struct trimesh *out) const
{
	std::vector<long> id(S.v.size() / 3, -1);
	long nv = 0;
	for (long i : F)
		if (id[i] < 0)
			id[i] = nv++;
	if (nv > INT32_MAX || (long)(F.size() / 3) > INT32_MAX)
		return false;
	memset(out, 0, sizeof *out);
	out->v = (double *)malloc(sizeof(double) * 3 * (nv + 1));
	out->f = (int *)malloc(sizeof(int) * (F.size() + 3));
	if (!out->v || !out->f)
		return free(out->v), free(out->f), memset(out, 0, sizeof *out), false;
	for (size_t i = 0; i < id.size(); i++)
		if (id[i] >= 0)
			memcpy(out->v + 3 * id[i], &S.v[3 * i], 3 * sizeof(double));
	for (size_t i = 0; i < F.size(); i++)
		out->f[i] = (int)id[F[i]];
	out->nv = out->capv = (int)nv, out->nf = out->capf = (int)(F.size() / 3);
	return true;
}

} // namespace


/* The cut, and the cladding's faces into out (not yet checked closed); *nbad the
 * ends the corefinement took. */
static int cut_and_emit(const struct trimesh *a, const struct trimesh *b, const std::vector<tube> &tu,
                        const std::vector<char> &near, struct trimesh *out, int *nbad)
{
	openings O(a, b, tu);
	O.zones(near);
	if (!O.index_a())
		return -1;
	O.end_walls();
	O.meetings();
	if (!O.corner_sides())
		return -1;
	O.cut_walls();
	std::vector<long> atris, F;
	for (long f = 0; f < a->nf; f++)
		if (!O.fc[f].empty() && !O.cut_face(f, atris))
			return -1;
	if (!O.swallow())
		return -1;
	/* the cladding: a's uncut faces and its cut ones, the end walls' kept parts
	 * reversed to face into the openings, checked for self-intersections before
	 * the tubes' middles join them (those meet no face of a and were checked
	 * against every tube) */
	for (long f = 0; f < a->nf; f++)
		if (!O.cutf[f] && !O.gone[f])
			F.insert(F.end(), a->f + 3 * f, a->f + 3 * f + 3);
	F.insert(F.end(), atris.begin(), atris.end());
	size_t na = F.size() / 3;
	for (size_t i = 0; i < O.kept.size(); i += 3)
		F.push_back(O.kept[i]), F.push_back(O.kept[i + 2]), F.push_back(O.kept[i + 1]);
	if (std::count(O.bad.begin(), O.bad.end(), 1) ? !O.cut_bad_near(F, na) && !O.cut_bad(F, na)
	                                            : O.cut_crosses(F, na, O.kept.size() / 3))
		return -1;
	for (size_t c = 0; c < tu.size(); c++)
		for (long f = tu[c].f0 + 12L * O.z0[c]; !O.whole[c] && f < tu[c].f0 + 12L * (O.z1[c] + 1); f++)
			F.push_back(O.ob + b->f[3 * f]), F.push_back(O.ob + b->f[3 * f + 2]), F.push_back(O.ob + b->f[3 * f + 1]);
	if (!O.emit(F, out))
		return -1;
	*nbad = (int)std::count(O.bad.begin(), O.bad.end(), 1);
	return 0;
}

int cut_openings(const struct trimesh *a, const struct trimesh *b, const std::vector<tube> &tu,
                 const std::vector<char> &near, struct trimesh *out, int *corefined)
{
	/* checked once the cut's soup and maps are freed: the check's edge keys on
	 * top of them were the peak of a 40,000-fibre print (2,112 MiB; now 1,902) */
	if (cut_and_emit(a, b, tu, near, out, corefined) < 0)
		return -1;
	if (!trimesh_closed(out))
		return trimesh_free(out), -1;
	return 0;
}
