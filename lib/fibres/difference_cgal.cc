// difference_cgal.cc: the cladding boolean of lib/fibres/fibre.h, solid minus cores:
// first by cutting the openings where the tubes leave the solid (openings_cgal.cc),
// else by CGAL's corefinement. Most of each core tube runs inside the solid far
// from its faces, where the boolean has nothing to cut: that stretch is kept out
// of the corefinement and its checks, which cost by the face, and joined to the
// result afterwards: the same mesh, byte for byte, as the whole boolean gives.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unordered_map>
#include <vector>

#include "tube_cgal.h"

namespace PMP = CGAL::Polygon_mesh_processing;
typedef CGAL::Box_intersection_d::Box_with_info_d<double, 3, long> IBox;

static int fail(char *err, size_t n, const char *msg)
{
	snprintf(err, n, "%s", msg);
	return -1;
}

static void to_sm(const struct trimesh *m, ESM &sm)
{
	std::vector<ESM::Vertex_index> v(m->nv);
	for (int i = 0; i < m->nv; i++)
		v[i] = sm.add_vertex(EK::Point_3(m->v[3 * i], m->v[3 * i + 1], m->v[3 * i + 2]));
	for (int f = 0; f < m->nf; f++)
		sm.add_face(v[m->f[3 * f]], v[m->f[3 * f + 1]], v[m->f[3 * f + 2]]);
}

static int from_sm(const ESM &R, struct trimesh *out, char *err, size_t errlen)
{
	memset(out, 0, sizeof *out);
	std::vector<int> id(R.number_of_vertices() + R.number_of_removed_vertices(), -1);
	out->v = (double *)malloc(sizeof(double) * 3 * (R.number_of_vertices() + 1));
	out->f = (int *)malloc(sizeof(int) * 3 * (R.number_of_faces() + 1));
	if (!out->v || !out->f)
		return fail(err, errlen, "out of memory");
	for (auto v : R.vertices()) {
		id[v] = out->nv;
		for (int d = 0; d < 3; d++)
			out->v[3 * out->nv + d] = CGAL::to_double(R.point(v)[d]);
		out->nv++;
	}
	for (auto f : R.faces()) {
		int k = 0;
		for (auto h : CGAL::halfedges_around_face(R.halfedge(f), R))
			if (k < 3)
				out->f[3 * out->nf + k++] = id[R.target(h)];
		out->nf++;
	}
	out->capv = out->nv, out->capf = out->nf;
	return 0;
}

static CGAL::Bbox_3 point_box(const double *p) { return CGAL::Bbox_3(p[0], p[1], p[2], p[0], p[1], p[2]); }

/* the box of rings s .. s + n - 1: it holds every face between them */
static CGAL::Bbox_3 rings_box(const struct trimesh *b, const tube &t, int s, int n)
{
	CGAL::Bbox_3 box = point_box(b->v + 3 * (t.v0 + 6L * s));
	for (long i = t.v0 + 6L * s; i < t.v0 + 6L * (s + n); i++)
		box += point_box(b->v + 3 * i);
	return box;
}

static CGAL::Bbox_3 face_box(const struct trimesh *m, long f)
{
	CGAL::Bbox_3 box = point_box(m->v + 3 * (size_t)m->f[3 * f]);
	box += point_box(m->v + 3 * (size_t)m->f[3 * f + 1]);
	return box + point_box(m->v + 3 * (size_t)m->f[3 * f + 2]);
}

static EK::Triangle_3 triangle(const struct trimesh *m, long f)
{
	const double *p = m->v + 3 * (size_t)m->f[3 * f], *q = m->v + 3 * (size_t)m->f[3 * f + 1],
	             *r = m->v + 3 * (size_t)m->f[3 * f + 2];
	return EK::Triangle_3(EK::Point_3(p[0], p[1], p[2]), EK::Point_3(q[0], q[1], q[2]), EK::Point_3(r[0], r[1], r[2]));
}

bool convex_ring(const struct trimesh *b, long v)
{
	double e[6][3], n[3] = {0, 0, 0}, c[6][3], len = 0;
	for (int k = 0; k < 6; k++)
		for (int d = 0; d < 3; d++)
			e[k][d] = b->v[3 * (v + (k + 1) % 6) + d] - b->v[3 * (v + k) + d];
	for (int k = 0; k < 6; k++) {
		const double *p = e[k], *q = e[(k + 1) % 6];
		c[k][0] = p[1] * q[2] - p[2] * q[1], c[k][1] = p[2] * q[0] - p[0] * q[2], c[k][2] = p[0] * q[1] - p[1] * q[0];
		for (int d = 0; d < 3; d++)
			n[d] += c[k][d];
		len = std::max(len, p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
	}
	double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
	for (int k = 0; k < 6; k++)
		if ((c[k][0] * n[0] + c[k][1] * n[1] + c[k][2] * n[2]) <= 1e-3 * len * nn)
			return false;
	return true;
}

/* The stretch of each tube that no face of a meets (exact tests of its walls, and
 * of the boxes of the rings where fans will close the stubs), from the first such
 * segment; the stretch must leave a stub at both ends to be worth its fans. */
static std::vector<tube> split_tubes(const ESM &A, const struct trimesh *b, std::vector<char> &near)
{
	std::vector<tube> tu(b->ntubes);
	std::vector<IBox> abox, sbox, rbox;
	std::vector<long> segf;
	long v = 0, f = 0, nring = 0;
	for (int c = 0; c < b->ntubes; c++) {
		tu[c] = {v, f, b->tube_nk[c], 0, 0};
		v += 6L * tu[c].nk + 2, f += 12L * tu[c].nk;
		for (int s = 0; s < tu[c].nk; s++) {
			rbox.push_back(IBox(rings_box(b, tu[c], s, 1), nring + s));
			if (s + 1 < tu[c].nk)
				sbox.push_back(IBox(rings_box(b, tu[c], s, 2), (long)segf.size())), segf.push_back(tu[c].f0 + 12L * s);
		}
		nring += tu[c].nk;
	}
	if (v != b->nv || f != b->nf)
		return {};
	std::vector<EK::Triangle_3> at;
	for (auto g : A.faces()) {
		auto h = A.halfedge(g);
		abox.push_back(IBox(PMP::face_bbox(g, A), (long)at.size()));
		at.push_back(EK::Triangle_3(A.point(A.source(h)), A.point(A.target(h)), A.point(A.target(A.next(h)))));
	}
	std::vector<char> ringbad(nring, 0);
	near.assign(segf.size(), 0);
	CGAL::box_intersection_d(abox.begin(), abox.end(), sbox.begin(), sbox.end(), [&](const IBox &a, const IBox &s) {
		for (long g = segf[s.info()]; !near[s.info()] && g < segf[s.info()] + 12; g++) {
			EK::Triangle_3 w = triangle(b, g);
			/* a collapsed section's face is left to the corefinement */
			near[s.info()] = w.is_degenerate() || CGAL::do_intersect(at[a.info()], w);
		}
	});
	CGAL::box_intersection_d(abox.begin(), abox.end(), rbox.begin(), rbox.end(), [&](const IBox &a, const IBox &r) {
		ringbad[r.info()] |= CGAL::do_intersect(at[a.info()], r.bbox());
	});
	long seg = 0;
	nring = 0;
	for (auto &t : tu) {
		/* a fan closes a stub at a ring clear of a, and convex (sections pulled in
		 * from the walls are not) */
		auto ring_ok = [&](int s) { return !ringbad[nring + s] && convex_ring(b, t.v0 + 6L * s); };
		int s1 = 0, s2;
		while (s1 + 1 < t.nk && near[seg + s1])
			s1++;
		for (s2 = s1; s2 + 1 < t.nk && !near[seg + s2]; s2++)
			;
		while (s1 < s2 && !ring_ok(s1))
			s1++;
		while (s2 > s1 && !ring_ok(s2))
			s2--;
		if (s1 > 0 && s2 + 1 < t.nk && s2 - s1 >= 2)
			t.s1 = s1, t.s2 = s2;
		seg += t.nk - 1, nring += t.nk;
	}
	return tu;
}

/* b without the kept-out stretches, each stub closed by a fan across its inner ring
 * (oriented as the tube's own end caps), as faces on b's vertex numbers: the base
 * ends' (first segments, first cap, the fan at s1) in end[0], the surface ends' in
 * end[1]; a tube that goes in whole goes to end[0]. False when one does. */
static bool stubs(const struct trimesh *b, const std::vector<tube> &tu, std::vector<long> end[2])
{
	bool all_split = true;
	for (const auto &t : tu) {
		all_split &= t.s2 != 0;
		for (int s = 0; s + 1 < t.nk; s++)
			if (t.s2 == 0 || s < t.s1 || s >= t.s2)
				for (int j = 0; j < 12; j++)
					for (int k = 0; k < 3; k++)
						end[t.s2 && s >= t.s2].push_back(b->f[3 * (t.f0 + 12L * s + j) + k]);
		for (int j = 0; j < 12; j++) {
			const int *g = b->f + 3 * (t.f0 + 12L * (t.nk - 1) + j);
			bool base = !t.s2;
			for (int k = 0; k < 3; k++)
				base |= g[k] >= t.v0 && g[k] < t.v0 + 6;
			end[!base].insert(end[!base].end(), g, g + 3);
		}
		if (t.s2 == 0)
			continue;
		long r1 = t.v0 + 6L * t.s1, r2 = t.v0 + 6L * t.s2;
		for (int k = 1; k < 5; k++) {
			long c1[3] = {r1, r1 + k, r1 + k + 1}, c2[3] = {r2, r2 + k + 1, r2 + k};
			end[0].insert(end[0].end(), c1, c1 + 3), end[1].insert(end[1].end(), c2, c2 + 3);
		}
	}
	return all_split;
}

struct key {
	double x, y, z;
	bool operator==(const key &o) const { return x == o.x && y == o.y && z == o.z; }
};
struct key_hash {
	size_t operator()(const key &k) const
	{
		uint64_t h[3];
		memcpy(h, &k, sizeof h);
		return (size_t)((h[0] * 0x9E3779B97F4A7C15ULL) ^ (h[1] * 0xC2B2AE3D27D4EB4FULL) ^ (h[2] * 0x165667B19E3779F9ULL));
	}
};

/* Into out (the corefinement's result, whose inner caps are b's fans untouched:
 * nothing came near them), the kept-out stretches: the fans go, the walls come
 * back reversed (the cladding faces into the hole). 0, or -1 where the result is
 * not as it must be, which sends the caller to the whole boolean. */
static int join_stretches(const struct trimesh *b, const std::vector<tube> &tu, struct trimesh *out)
{
	std::unordered_map<key, long, key_hash> ring_vertex;
	std::vector<long> at(b->nv, -1);
	long nring = 0;
	for (const auto &t : tu)
		for (int e = 0; t.s2 && e < 2; e++, nring++)
			for (int k = 0; k < 6; k++) {
				long i = t.v0 + 6L * (e ? t.s2 : t.s1) + k;
				const double *p = b->v + 3 * i;
				if (!ring_vertex.emplace(key{p[0], p[1], p[2]}, i).second)
					return -1;
			}
	std::vector<long> ring_of(out->nv, -1);
	for (int i = 0; i < out->nv; i++) {
		const double *p = out->v + 3 * i;
		auto it = ring_vertex.find(key{p[0], p[1], p[2]});
		if (it == ring_vertex.end())
			continue;
		if (at[it->second] >= 0)
			return -1;
		at[it->second] = i;
	}
	nring = 0;
	for (const auto &t : tu)
		for (int e = 0; t.s2 && e < 2; e++, nring++)
			for (int k = 0; k < 6; k++) {
				long i = t.v0 + 6L * (e ? t.s2 : t.s1) + k;
				if (at[i] < 0)
					return -1;
				ring_of[at[i]] = nring;
			}
	/* the fans: the only faces with all three corners on one inner ring */
	std::vector<int> fans(nring, 0);
	int nf = 0;
	for (int f = 0; f < out->nf; f++) {
		const int *g = out->f + 3 * f;
		long r = ring_of[g[0]];
		if (r >= 0 && ring_of[g[1]] == r && ring_of[g[2]] == r) {
			fans[r]++;
			continue;
		}
		memmove(out->f + 3 * nf++, g, 3 * sizeof *g);
	}
	for (long r = 0; r < nring; r++)
		if (fans[r] != 4)
			return -1;
	long nv = out->nv, nfa = nf;
	for (const auto &t : tu)
		if (t.s2)
			nv += 6L * (t.s2 - t.s1 - 1), nfa += 12L * (t.s2 - t.s1);
	if (nv > INT32_MAX || nfa > INT32_MAX)
		return -1;
	out->v = (double *)realloc(out->v, sizeof(double) * 3 * (nv + 1));
	out->f = (int *)realloc(out->f, sizeof(int) * 3 * (nfa + 1));
	if (!out->v || !out->f)
		return -1;
	for (const auto &t : tu) {
		if (!t.s2)
			continue;
		for (long i = t.v0 + 6L * (t.s1 + 1); i < t.v0 + 6L * t.s2; i++) {
			memcpy(out->v + 3 * out->nv, b->v + 3 * i, 3 * sizeof *out->v);
			at[i] = out->nv++;
		}
		for (long f = t.f0 + 12L * t.s1; f < t.f0 + 12L * t.s2; f++) {
			int *g = out->f + 3 * nf++;
			g[0] = (int)at[b->f[3 * f]], g[1] = (int)at[b->f[3 * f + 2]], g[2] = (int)at[b->f[3 * f + 1]];
		}
	}
	out->nf = nf, out->capv = out->nv, out->capf = out->nf;
	return 0;
}

static void face_coords(const struct trimesh *m, long f, double *x)
{
	for (int e = 0; e < 3; e++)
		memcpy(x + 3 * e, m->v + 3 * (size_t)m->f[3 * f + e], 3 * sizeof *x);
}

/* Do the kept-out stretches meet another tube? The corefinement's checks never see
 * them, and the tubes' own test (fibre_cores_untangled) covers only their lattice
 * neighbours and theirs: here every tube whose box comes near, through the same
 * groups and capsules. */
/* Whether a middle stretch of one tube meets another tube (at: a corner of the
 * first face that does); with who, every pair of tubes that meet, each once. With
 * ends, whether what is left, the end segments and caps, meet each other's: the
 * two calls test every tube against every other. */
static int stretches_meet(const struct trimesh *b, const std::vector<tube> &tu, double at[3],
                          std::vector<std::pair<int, int>> *who = nullptr, bool ends = false)
{
	std::vector<tube_chunk> ch;
	std::vector<IBox> mid, all;
	std::vector<int> owner;
	for (int c = 0; c < (int)tu.size(); c++) {
		const tube &t = tu[c];
		size_t k0 = ch.size();
		ch.resize(k0 + t.nk + 1), owner.resize(k0 + t.nk + 1, c);
		tube_chunks(b, t.v0, t.f0, t.nk, &ch[k0]);
		for (int s = 0; s <= t.nk; s++) {
			/* a segment's box holds its rings; a cap's, its end ring and centre */
			int ring = s + 1 < t.nk ? s : s == t.nk - 1 ? 0 : t.nk - 1;
			long centre = t.v0 + 6L * t.nk + (s == t.nk);
			IBox box(s + 1 < t.nk ? rings_box(b, t, s, 2) : rings_box(b, t, ring, 1) + point_box(b->v + 3 * centre),
			         (long)(k0 + s));
			bool middle = t.s2 && s >= t.s1 && s < t.s2;
			if (!ends || !middle)
				all.push_back(box);
			if (ends ? !middle : middle)
				mid.push_back(box);
		}
	}
	std::vector<CGAL::Bbox_3> fbox(b->nf);
	#pragma omp parallel for
	for (long f = 0; f < b->nf; f++)
		fbox[f] = face_box(b, f);
	std::vector<std::pair<int, int>> pairs;
	CGAL::box_intersection_d(mid.begin(), mid.end(), all.begin(), all.end(), [&](const IBox &m, const IBox &o) {
		if (owner[m.info()] != owner[o.info()])
			pairs.push_back({(int)m.info(), (int)o.info()});
	});
	long hit = -1;
	#pragma omp parallel for schedule(dynamic, 4096)
	for (size_t i = 0; i < pairs.size(); i++) {
		const tube_chunk &p = ch[pairs[i].first], &q = ch[pairs[i].second];
		if (!tube_chunks_meet(&p, &q))
			continue;
		double x[9], y[9];
		for (int u = 0; u < p.n; u++) {
			long f = p.f0 + (long)u * p.stride;
			face_coords(b, f, x);
			for (int v = 0; v < q.n; v++) {
				long g = q.f0 + (long)v * q.stride;
				if (!CGAL::do_overlap(fbox[f], fbox[g]))
					continue;
				face_coords(b, g, y);
				if (triangles_intersect(x, y)) {
					#pragma omp critical
					{
						hit = hit < 0 || f < hit ? f : hit;
						if (who)
							who->push_back(std::minmax(owner[pairs[i].first], owner[pairs[i].second]));
					}
				}
			}
		}
	}
	if (hit >= 0)
		for (int d = 0; d < 3; d++)
			at[d] = b->v[3 * (size_t)b->f[3 * hit] + d];
	if (who) {
		/* the order the threads found them in is not the same twice */
		std::sort(who->begin(), who->end());
		who->erase(std::unique(who->begin(), who->end()), who->end());
	}
	return hit >= 0;
}

/* b's tubes one after another, each with its middle stretch (all but the end
 * segments), or none when b is not such tubes */
static std::vector<tube> tubes_of(const struct trimesh *b)
{
	std::vector<tube> tu(b->ntubes);
	long v = 0, f = 0;
	for (int c = 0; c < b->ntubes; c++) {
		tu[c] = {v, f, b->tube_nk[c], 1, b->tube_nk[c] - 2};
		v += 6L * tu[c].nk + 2, f += 12L * tu[c].nk;
	}
	if (v != b->nv || f != b->nf)
		return {};
	return tu;
}

extern "C" long trimesh_tubes_crossing(const struct trimesh *b, int *pairs, long max, double at[3])
{
	std::vector<tube> tu = tubes_of(b);
	std::vector<std::pair<int, int>> who;
	if (tu.empty() || !stretches_meet(b, tu, at, &who))
		return 0;
	for (long k = 0; k < (long)who.size() && k < max; k++)
		pairs[2 * k] = who[k].first, pairs[2 * k + 1] = who[k].second;
	return (long)who.size();
}

void faces_sm(const struct trimesh *b, const std::vector<long> &faces, ESM &B)
{
	std::vector<ESM::Vertex_index> v(b->nv);
	std::vector<char> made(b->nv, 0);
	for (size_t i = 0; i < faces.size(); i++)
		if (!made[faces[i]]) {
			const double *p = b->v + 3 * faces[i];
			v[faces[i]] = B.add_vertex(EK::Point_3(p[0], p[1], p[2])), made[faces[i]] = 1;
		}
	for (size_t i = 0; i < faces.size(); i += 3)
		B.add_face(v[faces[i]], v[faces[i + 1]], v[faces[i + 2]]);
}

/* The base ends only cut faces of a near the base and the surface ends only
 * faces near the surface: two corefinements, one a thread, each with its own
 * checks, and their results put together: the faces of a that the first left
 * alone and the second cut come from the second. That is a minus all the stubs
 * when no face of a was cut by both (else -1: the caller does it in one). */
static int two_ends(const ESM &A, const struct trimesh *b, const std::vector<tube> &tu, struct trimesh *out)
{
	std::vector<long> end[2];
	if (!stubs(b, tu, end))
		return -1;
	ESM B[2], R[2], Ac[2] = {A, A};
	bool good[2] = {false, false};
	faces_sm(b, end[0], B[0]), faces_sm(b, end[1], B[1]);
	#pragma omp parallel for num_threads(2) schedule(static, 1)
	for (int e = 0; e < 2; e++) {
		try {
			good[e] = CGAL::is_closed(B[e]) && PMP::corefine_and_compute_difference(Ac[e], B[e], R[e]) &&
			          CGAL::is_closed(R[e]) && !PMP::does_self_intersect(R[e]);
		} catch (...) {
			good[e] = false;
		}
	}
	if (!good[0] || !good[1])
		return -1;
	std::unordered_map<fkey, int, fkey_hash> inA;      // 1, 2: cut by that end's corefinement
	each_face(A, [&](const fkey &k) { inA.emplace(k, 3); });
	for (int e = 0; e < 2; e++)
		each_face(R[e], [&](const fkey &k) {
			auto it = inA.find(k);
			if (it != inA.end())
				it->second &= ~(1 << e);    // still there: not cut by e
		});
	for (auto &kv : inA)
		if ((kv.second & 3) == 3)
			return -1;
	std::unordered_map<key, int, key_hash> vid;
	std::vector<double> v;
	std::vector<int> f;
	for (int e = 0; e < 2; e++)
		each_face(R[e], [&](const fkey &k) {
			auto it = inA.find(k);
			/* the first end's mesh gives a's faces that neither cut or that it cut;
			 * the second gives only what its cut made */
			if (it != inA.end() && (e == 1 || it->second == 2))
				return;
			for (int i = 0; i < 3; i++) {
				auto ins = vid.emplace(key{k.c[3 * i], k.c[3 * i + 1], k.c[3 * i + 2]}, (int)(v.size() / 3));
				if (ins.second)
					v.insert(v.end(), k.c + 3 * i, k.c + 3 * i + 3);
				f.push_back(ins.first->second);
			}
		});
	memset(out, 0, sizeof *out);
	out->v = (double *)malloc(sizeof(double) * (v.size() + 3));
	out->f = (int *)malloc(sizeof(int) * (f.size() + 3));
	if (!out->v || !out->f)
		return free(out->v), free(out->f), memset(out, 0, sizeof *out), -1;
	memcpy(out->v, v.data(), sizeof(double) * v.size());
	memcpy(out->f, f.data(), sizeof(int) * f.size());
	out->nv = out->capv = (int)(v.size() / 3), out->nf = out->capf = (int)(f.size() / 3);
	return 0;
}

int trimesh_closed(const struct trimesh *m)
{
	std::vector<uint64_t> e;
	e.reserve(3 * (size_t)m->nf);
	for (long f = 0; f < m->nf; f++)
		for (int k = 0; k < 3; k++) {
			uint64_t u = (uint32_t)m->f[3 * f + k], v = (uint32_t)m->f[3 * f + (k + 1) % 3];
			e.push_back(u < v ? (u << 33 | v << 1) : (v << 33 | u << 1 | 1));
		}
	std::sort(e.begin(), e.end());
	for (size_t i = 0; i < e.size(); i += 2)
		if (i + 1 >= e.size() || e[i] >> 1 != e[i + 1] >> 1 || (e[i] & 1) || !(e[i + 1] & 1) ||
		    (i + 2 < e.size() && e[i + 2] >> 1 == e[i] >> 1))
			return 0;
	return 1;
}

extern "C" int trimesh_difference(const struct trimesh *a, const struct trimesh *b, int flags, struct trimesh *out,
                                  int *cut_ends, char *err, size_t errlen)
{
	*cut_ends = 0;
	ESM A, B, R;
	to_sm(a, A);
	if (!CGAL::is_closed(A))
		return fail(err, errlen, "a body for the boolean is not closed");
	if (PMP::does_self_intersect(A))
		return fail(err, errlen, "the display solid intersects itself");
	std::vector<char> near;
	std::vector<tube> tu = b->ntubes ? split_tubes(A, b, near) : std::vector<tube>();
	bool split = std::any_of(tu.begin(), tu.end(), [](const tube &t) { return t.s2 > 0; });
	double at[3];
	if (!tu.empty()) {
		/* every tube between its end segments checked against every other */
		if (!(flags & TRIMESH_B_APART) && stretches_meet(b, tubes_of(b), at)) {
			snprintf(err, errlen, "the fibre cores cross near (%.2f, %.2f, %.2f): no boolean on them", at[0], at[1], at[2]);
			return -1;
		}
		/* the cut's own check takes it that the ends are apart too */
		int corefined;
		if (!(flags & TRIMESH_COREFINE) && !stretches_meet(b, tubes_of(b), at, nullptr, true) &&
		    cut_openings(a, b, tu, near, out, &corefined) == 0)
			return *cut_ends = 2 * (int)tu.size() - corefined, (int)tu.size();
	}
	if (split) {
		if (two_ends(A, b, tu, out) == 0) {
			if (join_stretches(b, tu, out) == 0 && trimesh_closed(out))
				return (int)tu.size();
			trimesh_free(out);
		}
		std::vector<long> end[2];
		stubs(b, tu, end);
		end[0].insert(end[0].end(), end[1].begin(), end[1].end());
		faces_sm(b, end[0], B);
	} else
		to_sm(b, B);
	if (!CGAL::is_closed(B))
		return fail(err, errlen, "a body for the boolean is not closed");
	if (!(flags & TRIMESH_B_CHECKED) && PMP::does_self_intersect(B))
		return fail(err, errlen, "the fibre cores intersect each other or themselves (sharp bends or "
		                         "sections computed apart): no boolean on them");
	bool ok;
	try {
		ok = PMP::corefine_and_compute_difference(A, B, R);
	} catch (...) {
		ok = false;
	}
	if (!ok)
		return fail(err, errlen, "CGAL's corefinement could not subtract the cores from the display solid");
	bool valid = CGAL::is_closed(R) && !PMP::does_self_intersect(R);
	if (!valid && !split)
		return fail(err, errlen, "the cladding came out open or self-intersecting");
	if (valid && from_sm(R, out, err, errlen) < 0)
		return -1;
	if (split && (!valid || join_stretches(b, tu, out) < 0 || !trimesh_closed(out))) {
		// not as the split assumed: the whole boolean decides
		struct trimesh whole = *b;
		if (valid)
			trimesh_free(out);
		whole.ntubes = 0, whole.tube_nk = NULL;
		return trimesh_difference(a, &whole, flags, out, cut_ends, err, errlen);
	}
	return (int)std::count_if(tu.begin(), tu.end(), [](const tube &t) { return t.s2 > 0; });
}
