/* check_flake.c: the lobe model inverted (flake_target) gives back the wanted lobe;
 * the acknowledgement bookkeeping of send-field (field_acks); the current matrix. */
#include <math.h>
#include <stdio.h>

#include "field_acks.h"
#include "field_protocol.h"
#include "lobe_model.h"
#include "lobe_inverse.h"
#include "magnet.h"
#include "unit.h"
#include "util.h"

/* The thesis's measure of anisotropy (3.7.3): the lobe over azimuths of a light at
 * 45 degrees elevation, seen from the normal; the ratio of its largest and smallest. */
static double polar_ratio(const struct lobe *l)
{
	double lo = INFINITY, hi = 0;
	int k;
	for (k = 0; k < 360; k++) {
		double a = k * M_PI / 180, e = M_PI / 4, h[3] = {cos(e) * cos(a), cos(e) * sin(a), sin(e) + 1}, n, v;
		n = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
		h[0] /= n, h[1] /= n, h[2] /= n;
		v = lobe_eval(l, h);
		lo = fmin(lo, v), hi = fmax(hi, v);
	}
	return hi / lo;
}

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
				target_width_range(tilt * 180 / M_PI, 1, ia, &lo, &hi);
				t.width = lo + (hi - lo) * iw / 20.0;
				ck_assert_int_eq(pass_for_target(&t, 1, LOBE_B_FULL_MT, &p), 0);
				kinds[p.kind]++;
				lobe_from_pass(&p, LOBE_B_FULL_MT, &l);
				ck_assert_double_eq_tol(l.width, t.width, 1e-3);
				ck_assert_double_eq_tol(l.n[0] * t.n[0] + l.n[1] * t.n[1] + l.n[2] * t.n[2], 1, 1e-12);
				ck_assert(p.tau >= 0 && p.tau <= 1 && p.intensity >= TARGET_MIN_INTENSITY - 1e-12 && p.intensity <= 1);
				if (ia) {
					/* after its spiral: a polar plot of 2.5 : 1 facing up (tilted
					 * lobes only near it), the tangent in the print plane */
					ck_assert(p.tau >= LOBE_LINE_MIN_TAU);
					if (it == 0)
						ck_assert_double_eq_tol(polar_ratio(&l), 2.5, 0.02);
					ck_assert_double_eq_tol(p.a[0], cos(t.phi), 1e-12);
					ck_assert_double_eq_tol(p.a[1], sin(t.phi), 1e-12);
					ck_assert_double_eq(p.a[2], 0);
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
	ck_assert_int_eq(pass_for_target(&t, 1, LOBE_B_FULL_MT, &p), 1);
	lobe_from_pass(&p, LOBE_B_FULL_MT, &l);
	ck_assert_double_eq_tol(l.width, 9.5, 1e-9);   /* the narrowest there is */
	t.width = 40;
	ck_assert_int_eq(pass_for_target(&t, 1, LOBE_B_FULL_MT, &p), 1);
	ck_assert_int_eq(p.kind, SCHED_SPIRAL);
	ck_assert_double_eq_tol(p.tau, 1, 1e-6);
	t.width = 0;   /* unspecified: the narrowest, not clipped */
	ck_assert_int_eq(pass_for_target(&t, 0.8, LOBE_B_FULL_MT, &p), 0);
	ck_assert_double_eq(p.intensity, 0.8);
}
END_TEST

START_TEST(lobes_keyed_to_millitesla)
{
	/* the same pass on magnets half as strong aligns the flakes half as much: the
	 * lobe is wider, and the planner asks a larger fraction for the same width */
	struct pass p = {SCHED_CIRCULAR, {0, 0, 1}, 1, 0, {0, 0, 0}, 2, 45, 20};
	struct flake_target t = {{0, 0, 1}, 12, 0, 0};
	struct lobe l;
	lobe_from_pass(&p, 9, &l);
	ck_assert_double_eq_tol(l.width, 9.5, 1e-12);
	lobe_from_pass(&p, 4.5, &l);
	ck_assert_double_eq_tol(l.width, 13 - 3.5 * 0.5, 1e-12);
	lobe_from_pass(&p, 18, &l);   /* past the thesis's field: no narrower (unmeasured) */
	ck_assert_double_eq_tol(l.width, 9.5, 1e-12);
	ck_assert_int_eq(pass_for_target(&t, 1, 9, &p), 0);
	ck_assert_double_eq_tol(p.intensity, 1 / 3.5, 1e-12);
	ck_assert_int_eq(pass_for_target(&t, 1, 4.5, &p), 0);
	ck_assert_double_eq_tol(p.intensity, 2 / 3.5, 1e-12);
	lobe_from_pass(&p, 4.5, &l);
	ck_assert_double_eq_tol(l.width, 12, 1e-12);
}
END_TEST

START_TEST(line_needs_spiral)
{
	/* thesis 3.6.4: after a circular field a line field does nothing; after a spiral it
	 * stretches the lobe 2.5 : 1; the planner always puts a spiral of tau >= 0.45 first */
	struct pass p = {SCHED_LINE, {0, 0, 1}, 1, 0, {1, 0, 0}, 2, 45, 20};
	struct flake_target t = {{0, 0, 1}, 0, 1, 0.3};
	struct lobe l;
	lobe_from_pass(&p, LOBE_B_FULL_MT, &l);
	ck_assert_double_eq_tol(l.ratio, 1, 1e-3);
	p.tau = 0.45;
	lobe_from_pass(&p, LOBE_B_FULL_MT, &l);
	ck_assert_double_eq_tol(polar_ratio(&l), 2.5, 0.02);
	fprintf(stderr, "# a line field after a spiral of tau 0.45, facing up in 9 mT: polar plot at 45 degrees %.2f : 1, "
	        "lobe widths %.2f : 1 (%.2f degrees across)\n", polar_ratio(&l), l.ratio, l.width);
	ck_assert_int_eq(pass_for_target(&t, 1, LOBE_B_FULL_MT, &p), 0);
	ck_assert_int_eq(p.kind, SCHED_LINE);
	ck_assert(p.tau >= 0.45);
	ck_assert_double_eq_tol(p.a[0], cos(0.3), 1e-12);
	ck_assert_double_eq_tol(p.a[2], 0, 1e-12);
}
END_TEST

START_TEST(tilted_spiral_moves_towards_normal)
{
	/* the thesis's conjecture (3.6.3), unmeasured: past the threshold the field leans
	 * from the circle's plane towards n, not towards z */
	double n[3] = {sin(0.4), 0, cos(0.4)}, B[3], c;
	struct pass p = {SCHED_SPIRAL, {n[0], n[1], n[2]}, 1, 1, {0, 0, 0}, 2, 30, 0};
	schedule_field(&p, 30, B);   /* the end of the alignment: f = 1 - tau = 0 */
	c = (B[0] * n[0] + B[1] * n[1] + B[2] * n[2]) / sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]);
	ck_assert_double_eq_tol(c, 1, 1e-7);   /* f = max(e^-9, 0) */
	ck_assert(fabs(B[2] / sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]) - cos(0.4)) < 1e-3);
}
END_TEST

/* An acknowledgement as the controller sends it: 0x5A, seq, status, CRC-8 of the two. */
static int ack(unsigned char *p, int seq, int status)
{
	p[0] = 0x5A, p[1] = (unsigned char)seq, p[2] = (unsigned char)status, p[3] = fp_crc8(p + 1, 2);
	return 4;
}

START_TEST(acks_match_frames)
{
	struct field_acks a;
	unsigned char in[64];
	int s = -1, n = 0;
	acks_init(&a);
	acks_sent(&a, 3, 0), acks_sent(&a, 4, 1), acks_sent(&a, 5, 2);
	in[n++] = 0x00;                       /* noise before a start byte is skipped */
	n += ack(in + n, 4, 1);
	n += ack(in + n, 9, 0);
	acks_feed(&a, in, 3);                 /* an answer split over reads */
	acks_feed(&a, in + 3, n - 3);
	ck_assert_int_eq(a.refused, 1);
	ck_assert_int_eq(a.unknown, 1);       /* 9 was never sent */
	/* the answer to 4 settles 3, sent before it: the controller has seen later commands */
	ck_assert_int_eq(a.unanswered, 1);
	ck_assert_int_eq(a.status[3], ACK_NONE);
	ck_assert_double_eq(acks_oldest(&a, 10, &s), 8);
	ck_assert_int_eq(s, 5);
	/* a corrupted answer is counted and changes nothing; the good one after it counts */
	n = ack(in, 5, 0);
	in[2] ^= 0x40;
	n += ack(in + n, 5, 0);
	acks_feed(&a, in, n);
	ck_assert_int_eq(a.corrupt, 1);
	ck_assert_int_eq(a.acked, 1);
	ck_assert_double_eq(acks_oldest(&a, 10, &s), -1);
	/* sequence numbers wrap: 0 comes after 255, so its answer settles 255 */
	acks_sent(&a, 254, 20), acks_sent(&a, 255, 20), acks_sent(&a, 0, 21);
	acks_feed(&a, in, ack(in, 254, 0));
	ck_assert_double_eq(acks_oldest(&a, 30, &s), 10);
	ck_assert_int_eq(s, 255);
	acks_feed(&a, in, ack(in, 0, 0));
	ck_assert_double_eq(acks_oldest(&a, 30, &s), -1);
	ck_assert_int_eq(a.status[255], ACK_NONE);
}
END_TEST

START_TEST(mask_controls)
{
	int len;
	unsigned code;
	/* letters of other scripts pass, though their continuation bytes lie in 0x80..0x9f */
	ck_assert_int_eq(text_control_at("masks/\xd1\x80\xc5\x91\xc4\x80-x", &len, &code), -1);
	ck_assert_int_eq(text_control_at("pm\x01x", &len, &code), 2);
	ck_assert_uint_eq(code, 0x01);
	/* U+009B (CSI) in UTF-8, and a raw 8-bit CSI */
	ck_assert_int_eq(text_control_at("ab\xc2\x9b[2J", &len, &code), 2);
	ck_assert_int_eq(len, 2);
	ck_assert_uint_eq(code, 0x9b);
	ck_assert_int_eq(text_control_at("ab\x9b[2J", &len, &code), 2);
	ck_assert_int_eq(len, 1);
	/* a lead byte without its continuation is not a letter */
	ck_assert_int_eq(text_control_at("a\xd1\x85", &len, &code), -1);
	ck_assert_int_eq(text_control_at("a\xd1 \x85", &len, &code), 3);
	ck_assert_int_eq(text_control_at("\x7f", &len, &code), 0);
}
END_TEST

START_TEST(announcement_read)
{
	struct field_acks a;
	/* protocol 3: limit 700 mA, watchdog 200 ms, disarmed by over-current, 500 mA
	 * continuous, tau 120 s */
	unsigned char in[16] = {0x5A, 0x5B, 3, 5, 0xBC, 0x02, 0xC8, 0x00, 0, 2, 0xF4, 0x01, 120, 0, 0};
	unsigned char cal[14] = {0x5C, 200, 0, 0xFF, 0xFF, 88, 2, 0, 0, 1, 0, 0xC0, 0x5D, 0};
	acks_init(&a);
	in[14] = fp_crc8(in + 2, 12);
	acks_feed(&a, in, 15);   /* a stray 0x5A first: its "CRC" fails, the announcement after it is found */
	ck_assert_int_eq(a.announced, 1);
	ck_assert_int_eq(a.an.version, 3);
	ck_assert_int_eq(a.an.channels, 5);
	ck_assert_int_eq(a.an.limit_ma, 700);
	ck_assert_int_eq(a.an.watchdog_ms, 200);
	ck_assert_int_eq(a.an.armed, 0);
	ck_assert_int_eq(a.an.trip, FIELD_TRIP_OVERCURRENT);
	ck_assert_int_eq(a.an.cont_ma, 500);
	ck_assert_int_eq(a.an.tau_s, 120);
	cal[13] = fp_crc8(cal + 1, 12);
	acks_feed(&a, cal, 14);
	ck_assert_int_eq(a.calibrated, 1);
	ck_assert_int_eq(a.cal.dohm[0], 200);
	ck_assert_int_eq(a.cal.dohm[1], FIELD_OHM_UNKNOWN);
	ck_assert_int_eq(a.cal.dohm[2], 600);
	ck_assert_int_eq(a.cal.dohm[4], 1);
	ck_assert_int_eq(a.cal.supply_mv, 24000);
}
END_TEST

START_TEST(current_matrix_exact)
{
	/* the matrix is the least-squares solve for every direction, and no unit
	 * direction asks more than imax of any magnet, while some asks exactly that */
	struct calibration cal;
	struct field_fit fit;
	double big = 0;
	int k, m;
	calibration_simulate(&cal);
	ck_assert_int_eq(field_fit(&cal, 0.7, &fit), 0);
	for (k = 0; k < 2000; k++) {
		double th = acos(1 - 2 * (k + 0.5) / 2000), ph = k * 2.399963229728653;
		double d[3] = {sin(th) * cos(ph), sin(th) * sin(ph), cos(th)}, a[NMAG], b[NMAG];
		field_currents(&fit, d, a);
		currents_solve(&cal, d, b);
		for (m = 0; m < NMAG; m++) {
			ck_assert_double_eq_tol(a[m], b[m] * fit.scale, 1e-12);
			big = fmax(big, fabs(a[m]));
		}
	}
	ck_assert(big <= 0.7 + 1e-12);
	ck_assert(big > 0.7 * 0.999);
	calibration_free(&cal);
}
END_TEST

Suite *suite_flake(void)
{
	Suite *s = suite_create("flake");
	TCase *tc = tcase_create("core");
	tcase_add_test(tc, target_round_trip);
	tcase_add_test(tc, target_out_of_reach);
	tcase_add_test(tc, lobes_keyed_to_millitesla);
	tcase_add_test(tc, line_needs_spiral);
	tcase_add_test(tc, tilted_spiral_moves_towards_normal);
	tcase_add_test(tc, acks_match_frames);
	tcase_add_test(tc, announcement_read);
	tcase_add_test(tc, mask_controls);
	tcase_add_test(tc, current_matrix_exact);
	suite_add_tcase(s, tc);
	return s;
}
