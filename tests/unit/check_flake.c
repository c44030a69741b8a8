/* check_flake.c: the lobe model inverted (flake_target) gives back the wanted lobe;
 * the acknowledgement bookkeeping of send-field (field_acks). */
#include <math.h>

#include "field_acks.h"
#include "lobe_model.h"
#include "lobe_inverse.h"
#include "unit.h"

START_TEST(target_round_trip)
{
	int it, iw, ia, kinds[5] = {0};
	for (it = 0; it <= 6; it++)
		for (ia = 0; ia < 2; ia++)
			for (iw = 0; iw <= 20; iw++) {
				double tilt = it * 7 * M_PI / 180, az = 0.7 * it, lo, hi;
				struct flake_target t = {{sin(tilt) * cos(az), sin(tilt) * sin(az), cos(tilt)}, 0, ia, 0.4 + it};
				struct pass p = {0};
				struct lobe l;
				target_width_range(tilt * 180 / M_PI, 1, &lo, &hi);
				t.width = lo + (hi - lo) * iw / 20.0;
				ck_assert_int_eq(pass_for_target(&t, 1, &p), 0);
				kinds[p.kind]++;
				lobe_from_pass(&p, &l);
				ck_assert_double_eq_tol(l.width, t.width, 1e-3);
				ck_assert_double_eq_tol(l.n[0] * t.n[0] + l.n[1] * t.n[1] + l.n[2] * t.n[2], 1, 1e-12);
				ck_assert(p.tau >= 0 && p.tau <= 1 && p.intensity >= TARGET_MIN_INTENSITY - 1e-12 && p.intensity <= 1);
				if (ia) {
					/* the tangent: orthogonal to the normal, in the azimuth asked */
					ck_assert_double_eq(l.ratio, 2.5);
					ck_assert_double_eq_tol(p.a[0] * t.n[0] + p.a[1] * t.n[1] + p.a[2] * t.n[2], 0, 1e-12);
					ck_assert(p.a[0] * cos(t.phi) + p.a[1] * sin(t.phi) > 0.9);
				}
			}
	/* narrow lobes are circular, wide ones spiral, stretched ones line */
	ck_assert(kinds[SCHED_CIRCULAR] > 0 && kinds[SCHED_SPIRAL] > 0 && kinds[SCHED_LINE] == 7 * 21);
}
END_TEST

START_TEST(target_out_of_reach)
{
	struct flake_target t = {{0, 0, 1}, 5, 0, 0};
	struct pass p = {0};
	struct lobe l;
	ck_assert_int_eq(pass_for_target(&t, 1, &p), 1);
	lobe_from_pass(&p, &l);
	ck_assert_double_eq_tol(l.width, 9.5, 1e-9);   /* the narrowest there is */
	t.width = 40;
	ck_assert_int_eq(pass_for_target(&t, 1, &p), 1);
	ck_assert_int_eq(p.kind, SCHED_SPIRAL);
	ck_assert_double_eq_tol(p.tau, 1, 1e-6);
	t.width = 0;   /* unspecified: the narrowest, not clipped */
	ck_assert_int_eq(pass_for_target(&t, 0.8, &p), 0);
	ck_assert_double_eq(p.intensity, 0.8);
}
END_TEST

START_TEST(acks_match_frames)
{
	struct field_acks a;
	unsigned char in[] = {0x00, 0x5A, 3, 0, 0x5A, 4, 1, 0x5A, 9, 0};
	int s = -1;
	acks_init(&a);
	acks_sent(&a, 3, 0), acks_sent(&a, 4, 1), acks_sent(&a, 5, 2);
	acks_feed(&a, in, 2);            /* noise skipped; an answer split over reads */
	acks_feed(&a, in + 2, (int)sizeof in - 2);
	ck_assert_int_eq(a.acked, 1);
	ck_assert_int_eq(a.refused, 1);
	ck_assert_int_eq(a.unknown, 1);  /* 9 was never sent */
	ck_assert_double_eq(acks_oldest(&a, 10, &s), 8);
	ck_assert_int_eq(s, 5);
	in[4] = 0x5A, in[5] = 5, in[6] = 0;
	acks_feed(&a, in + 4, 3);
	ck_assert_double_eq(acks_oldest(&a, 10, &s), -1);
	/* sequence numbers wrap */
	acks_sent(&a, 255, 20), acks_sent(&a, 0, 21);
	in[4] = 0x5A, in[5] = 0, in[6] = 0;
	acks_feed(&a, in + 4, 3);
	ck_assert_double_eq(acks_oldest(&a, 30, &s), 10);
	ck_assert_int_eq(s, 255);
}
END_TEST

Suite *suite_flake(void)
{
	Suite *s = suite_create("flake");
	TCase *tc = tcase_create("core");
	tcase_add_test(tc, target_round_trip);
	tcase_add_test(tc, target_out_of_reach);
	tcase_add_test(tc, acks_match_frames);
	suite_add_tcase(s, tc);
	return s;
}
