// crossing_cgal.cc: CGAL's exact triangle-triangle test for lib/fibres/fibre_untangle.c,
// which does its own broad phase (a tube's faces come in sections it knows).
// do_intersect's precondition is that neither triangle is degenerate, which
// triangles_intersect has made sure of; checked again, it took a fifth of the
// crossing checks' time. Off here only, with a kernel of this file's own (Epick's definition
// under another name), so no template this file instantiates is shared with
// another file that keeps the checks.
#define CGAL_KERNEL_NO_PRECONDITIONS
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <cmath>

namespace {
class EK : public CGAL::Filtered_kernel_adaptor<CGAL::Type_equality_wrapper<CGAL::Simple_cartesian<double>::Base<EK>::Type, EK>, true> {};
}

extern "C" {
#include "fibre.h"
}

static EK::Triangle_3 triangle(const double *t)
{
	return EK::Triangle_3(EK::Point_3(t[0], t[1], t[2]), EK::Point_3(t[3], t[4], t[5]), EK::Point_3(t[6], t[7], t[8]));
}

// Certainly not degenerate: one of the triangle's three projections turns, by
// Shewchuk's orient2d error bound (Adaptive Precision Floating-Point Arithmetic,
// 1997), which holds for the differences taken in doubles as here. CGAL's
// is_degenerate has no such static filter: it was a fifth of the profile of a
// cores-only mesh-fibers run on the face.
static bool surely_turns(const double *t)
{
	const double eps = 0x1p-53, bound = (3 + 16 * eps) * eps;
	for (int i = 0; i < 3; i++) {
		int x = i, y = (i + 1) % 3;
		double ax = t[x] - t[6 + x], ay = t[y] - t[6 + y], bx = t[3 + x] - t[6 + x], by = t[3 + y] - t[6 + y];
		double l = ax * by, r = ay * bx;
		if (std::fabs(l - r) > bound * (std::fabs(l) + std::fabs(r)))
			return true;
	}
	return false;
}

extern "C" int triangles_intersect(const double *a, const double *b)
{
	EK::Triangle_3 A = triangle(a), B = triangle(b);
	if ((!surely_turns(a) && A.is_degenerate()) || (!surely_turns(b) && B.is_degenerate()))
		return 0;   // a collapsed section: nothing to meet
	return CGAL::do_intersect(A, B) ? 1 : 0;
}
