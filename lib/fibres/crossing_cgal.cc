// crossing_cgal.cc: CGAL's exact triangle-triangle test for lib/fibres/fibre_untangle.c,
// which does its own broad phase (a tube's faces come in sections it knows).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

extern "C" {
#include "fibre.h"
}

typedef CGAL::Exact_predicates_inexact_constructions_kernel EK;

static EK::Triangle_3 triangle(const double *t)
{
	return EK::Triangle_3(EK::Point_3(t[0], t[1], t[2]), EK::Point_3(t[3], t[4], t[5]), EK::Point_3(t[6], t[7], t[8]));
}

extern "C" int triangles_intersect(const double *a, const double *b)
{
	EK::Triangle_3 A = triangle(a), B = triangle(b);
	if (A.is_degenerate() || B.is_degenerate())
		return 0;   // a collapsed section: nothing to meet
	return CGAL::do_intersect(A, B) ? 1 : 0;
}
