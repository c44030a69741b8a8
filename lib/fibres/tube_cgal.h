// tube_cgal.h: what the cladding boolean's two C++ files share (difference_cgal.cc,
// openings_cgal.cc); not part of libappfab's C interface.
#ifndef TUBE_CGAL_H
#define TUBE_CGAL_H
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <cstdint>
#include <cstring>
#include <vector>

extern "C" {
#include "fibre.h"
}

typedef CGAL::Exact_predicates_inexact_constructions_kernel EK;
typedef CGAL::Surface_mesh<EK::Point_3> ESM;

/* A tube as fibre_core_mesh lays it out: ring s is vertices v0 + 6 s .. + 5, the two
 * end centres follow the rings, segment s's walls are faces f0 + 12 s .. + 11 and the
 * caps the 12 after the walls. Rings s1 < s2 bound the stretch kept out of the
 * boolean (segments s1 .. s2 - 1); s2 = 0 when the whole tube goes in. */
struct tube {
	long v0, f0;
	int nk, s1, s2;
};

/* A face by its corners' exact coordinates, from its least corner on: the same
 * face in two meshes, whatever their vertex numbers. */
struct fkey {
	double c[9];
	bool operator==(const fkey &o) const { return memcmp(c, o.c, sizeof c) == 0; }
};
struct fkey_hash {
	size_t operator()(const fkey &k) const
	{
		uint64_t h[9], x = 0;
		memcpy(h, k.c, sizeof h);
		for (int i = 0; i < 9; i++)
			x = (x ^ h[i]) * 0x9E3779B97F4A7C15ULL;
		return (size_t)(x ^ (x >> 29));
	}
};

inline fkey face_key(const EK::Point_3 &p, const EK::Point_3 &q, const EK::Point_3 &r)
{
	const EK::Point_3 *c[3] = {&p, &q, &r};
	int s = 0;
	for (int i = 1; i < 3; i++)
		if (*c[i] < *c[s])
			s = i;
	fkey k;
	for (int i = 0; i < 3; i++)
		for (int d = 0; d < 3; d++)
			k.c[3 * i + d] = CGAL::to_double((*c[(s + i) % 3])[d]);
	return k;
}

template <class F> void each_face(const ESM &m, F fn)
{
	for (auto f : m.faces()) {
		auto h = m.halfedge(f);
		fn(face_key(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h)))));
	}
}

/* Does the ring at v turn the same way, clearly, at each of its six corners (about
 * the normal of its fan)? */
bool convex_ring(const struct trimesh *b, long v);

/* the faces of b (corners in threes, b's vertex numbers) as a mesh */
void faces_sm(const struct trimesh *b, const std::vector<long> &faces, ESM &B);

/* a minus the tubes of b (lib/fibres/openings_cgal.cc), near saying per segment of
 * every tube in turn whether its walls meet a face of a: the openings cut in
 * doubles where the ends cross a's faces cleanly, CGAL's corefinement for the
 * rest, the result checked closed and free of self-intersections. 0, or -1
 * (nothing in out) where that does not hold: the caller's corefinement decides.
 * corefined: how many tube ends went to the corefinement. */
int cut_openings(const struct trimesh *a, const struct trimesh *b, const std::vector<tube> &tu,
                 const std::vector<char> &near, struct trimesh *out, int *corefined);

/* every edge once each way: closed and consistently oriented */
int trimesh_closed(const struct trimesh *m);

#endif
