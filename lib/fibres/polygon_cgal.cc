// polygon_cgal.cc: a simple polygon cut into triangles by ear clipping with exact
// orientation tests. In doubles, the display solid's cap misjudged runs of nearly
// collinear corners (the straight side of a sheet tilted into the routing frame)
// and made triangles that stood out past the walls; exactly, every decision is the
// one the doubles made wherever they were right, so other caps keep their bytes.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cstdio>
#include <vector>

extern "C" {
#include "fibre.h"
}

typedef CGAL::Exact_predicates_inexact_constructions_kernel EK;

extern "C" int polygon_triangulate(const double *poly, int n, int *tri, char *err, size_t errlen)
{
	std::vector<EK::Point_2> p(n);
	std::vector<int> idx(n);
	for (int i = 0; i < n; i++)
		p[i] = EK::Point_2(poly[2 * i], poly[2 * i + 1]), idx[i] = i;
	auto turn = [&](int a, int b, int c) { return CGAL::orientation(p[a], p[b], p[c]); };
	int m = n, nt = 0;
	for (int guard = 0; m > 3 && guard < 4 * n * n; guard++) {
		int found = 0;
		for (int i = 0; i < m && !found; i++) {
			int ia = idx[(i + m - 1) % m], ib = idx[i], ic = idx[(i + 1) % m];
			if (turn(ia, ib, ic) != CGAL::LEFT_TURN)
				continue;
			// an ear holds no other corner, not even on its edges
			int ear = 1;
			for (int k = 0; k < m && ear; k++) {
				int ik = idx[k];
				if (ik == ia || ik == ib || ik == ic)
					continue;
				ear = !(turn(ia, ib, ik) != CGAL::RIGHT_TURN && turn(ib, ic, ik) != CGAL::RIGHT_TURN &&
				        turn(ic, ia, ik) != CGAL::RIGHT_TURN);
			}
			if (!ear)
				continue;
			tri[3 * nt] = ia, tri[3 * nt + 1] = ib, tri[3 * nt + 2] = ic, nt++;
			idx.erase(idx.begin() + i);
			m--, found = 1;
		}
		if (!found)
			return snprintf(err, errlen, "the surface's shadow on the base is not a simple polygon"), -1;
	}
	if (m == 3)
		tri[3 * nt] = idx[0], tri[3 * nt + 1] = idx[1], tri[3 * nt + 2] = idx[2], nt++;
	return nt;
}
