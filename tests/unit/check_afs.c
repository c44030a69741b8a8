/* check_afs.c: the stream reader and writer on in-memory streams. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs.h"
#include "unit.h"

static char *mem;
static size_t memlen;

/* Writes a 2 x 3 x 3 rho frame of type t whose values are i / 8. */
static void write_rho(FILE *fp, int t)
{
	struct afs_writer w;
	struct afs_frame f;
	char *rgb[] = {"R", "G", "B"};
	double x[18];
	int i;
	afs_frame_init(&f, "rho", t);
	afs_add_axis(&f, "material", 2);
	afs_axis_sampling(afs_add_axis(&f, "theta_h", 3), AFS_UNIFORM, 0, M_PI / 2);
	afs_axis_labels(afs_add_axis(&f, "channel", 3), rgb);
	afs_meta_set(&f, "note", "two\nlines \\ here");
	for (i = 0; i < 18; i++)
		x[i] = i / 8.0;
	afs_writer_init(&w, fp, "mem");
	ck_assert_int_eq(afs_write_header(&w, &f), 0);
	ck_assert_int_eq(afs_write_f64(&w, x, 7), 0);
	ck_assert_int_eq(afs_write_f64(&w, x + 7, 11), 0);
	ck_assert_int_eq(afs_write_f64(&w, x, 1), -1);   /* past the end */
	afs_frame_free(&f);
}

static FILE *two_frames(int t)
{
	FILE *fp = open_memstream(&mem, &memlen);
	write_rho(fp, t);
	write_rho(fp, t);
	fclose(fp);
	return fmemopen(mem, memlen, "rb");
}

START_TEST(roundtrip_all_float_types)
{
	int t = _i ? AFS_F64 : AFS_F32, k;
	FILE *fp = two_frames(t);
	struct afs_reader r;
	struct afs_frame f;
	double y[18];
	afs_reader_init(&r, fp, "mem");
	for (k = 0; k < 2; k++) {
		ck_assert_int_eq(afs_read_header(&r, &f), 1);
		ck_assert_str_eq(f.kind, "rho");
		ck_assert_int_eq(f.naxes, 3);
		ck_assert_int_eq(f.axis[1].sampling, AFS_UNIFORM);
		ck_assert_double_eq(afs_axis_coord(&f.axis[1], 2), M_PI / 2);
		ck_assert_double_eq(afs_axis_coord(&f.axis[1], 1), M_PI / 4);
		ck_assert_str_eq(f.axis[2].labels[1], "G");
		ck_assert_str_eq(afs_meta_get(&f, "note"), "two\nlines \\ here");
		ck_assert_int_eq(afs_read_f64(&r, y, 5), 0);
		ck_assert_int_eq(afs_read_f64(&r, y + 5, 13), 0);
		ck_assert_double_eq(y[17], 17 / 8.0);
		ck_assert_double_eq(y[3], 3 / 8.0);
		afs_frame_free(&f);
	}
	ck_assert_int_eq(afs_read_header(&r, &f), 0);
	ck_assert_int_eq(r.frameno, 2);
	fclose(fp);
	free(mem);
}
END_TEST

/* Flipping any byte of a frame must be caught, whatever byte it is. */
START_TEST(every_corruption_is_detected)
{
	FILE *fp = open_memstream(&mem, &memlen);
	size_t i;
	write_rho(fp, AFS_F32);
	fclose(fp);
	for (i = 0; i < memlen; i++) {
		struct afs_reader r;
		struct afs_frame f;
		int rc;
		FILE *in;
		mem[i] ^= 0x20;
		in = fmemopen(mem, memlen, "rb");
		afs_reader_init(&r, in, "mem");
		rc = afs_read_header(&r, &f);
		if (rc == 1) {
			rc = afs_skip_payload(&r) < 0 ? -1 : 1;
			afs_frame_free(&f);
		}
		ck_assert_msg(rc == -1, "flip of byte %zu not detected", i);
		fclose(in);
		mem[i] ^= 0x20;
	}
	free(mem);
}
END_TEST

START_TEST(truncation_is_detected)
{
	FILE *fp = open_memstream(&mem, &memlen);
	size_t len;
	write_rho(fp, AFS_F64);
	fclose(fp);
	for (len = 1; len < memlen; len++) {
		struct afs_reader r;
		struct afs_frame f;
		int rc;
		FILE *in = fmemopen(mem, len, "rb");
		afs_reader_init(&r, in, "mem");
		rc = afs_read_header(&r, &f);
		if (rc == 1) {
			rc = afs_skip_payload(&r) < 0 ? -1 : 1;
			afs_frame_free(&f);
		}
		ck_assert_msg(rc == -1, "truncation to %zu bytes not detected", len);
		ck_assert(strstr(r.err, "truncated") || strstr(r.err, "magic"));
		fclose(in);
	}
	free(mem);
}
END_TEST

START_TEST(kind_rules)
{
	struct afs_frame f;
	char err[256];
	char *rgb[] = {"R", "G", "B"}, *rgx[] = {"R", "G", "X"};
	afs_frame_init(&f, "rho", AFS_F32);
	afs_add_axis(&f, "material", 1);
	afs_axis_sampling(afs_add_axis(&f, "theta_h", 9), AFS_UNIFORM, 0, 2.0);
	afs_axis_labels(afs_add_axis(&f, "channel", 3), rgb);
	ck_assert_int_eq(afs_kind_check(&f, err, sizeof err), -1);
	ck_assert_ptr_nonnull(strstr(err, "[0, pi/2]"));
	f.axis[1].b = M_PI / 2;
	ck_assert_int_eq(afs_kind_check(&f, err, sizeof err), 0);
	f.type = AFS_I32;
	ck_assert_int_eq(afs_kind_check(&f, err, sizeof err), -1);
	f.type = AFS_F32;
	afs_frame_free(&f);
	afs_frame_init(&f, "rho", AFS_F32);
	afs_add_axis(&f, "material", 1);
	afs_axis_sampling(afs_add_axis(&f, "theta_h", 9), AFS_MIDPOINT, 0, M_PI / 2);
	afs_axis_labels(afs_add_axis(&f, "channel", 3), rgx);
	ck_assert_int_eq(afs_kind_check(&f, err, sizeof err), -1);
	afs_frame_free(&f);
	afs_frame_init(&f, "nosuch", AFS_F32);
	afs_add_axis(&f, "row", 1);
	ck_assert_int_eq(afs_kind_check(&f, err, sizeof err), -1);
	ck_assert_ptr_nonnull(strstr(err, "unknown kind"));
	afs_frame_free(&f);
}
END_TEST

START_TEST(value_rules)
{
	struct afs_frame f;
	char err[256];
	float good[3] = {0, 1, 2}, nan3[3] = {0, NAN, 1}, neg[3] = {0, -1e-9f, 1};
	afs_frame_init(&f, "distance", AFS_F32);
	afs_add_axis(&f, "row", 1);
	afs_add_axis(&f, "col", 3);
	ck_assert_int_eq(afs_kind_check_values(&f, good, 3, err, sizeof err), 0);
	ck_assert_int_eq(afs_kind_check_values(&f, nan3, 3, err, sizeof err), -1);
	ck_assert_ptr_nonnull(strstr(err, "NaN"));
	ck_assert_int_eq(afs_kind_check_values(&f, neg, 3, err, sizeof err), -1);
	ck_assert_ptr_nonnull(strstr(err, "negative"));
	afs_frame_free(&f);
}
END_TEST

START_TEST(shape_overflow)
{
	struct afs_frame f;
	char err[256];
	uint64_t len;
	/* (2^31-1)^2 elements fit in 64 bits at 4 bytes, and overflow at 8 */
	afs_frame_init(&f, "table", AFS_F32);
	afs_add_axis(&f, "row", 2147483647);
	afs_add_axis(&f, "col", 2147483647);
	ck_assert_int_eq(afs_payload_length(&f, &len, err, sizeof err), 0);
	ck_assert_uint_eq(len, (uint64_t)2147483647 * 2147483647 * 4);
	f.type = AFS_F64;
	ck_assert_int_eq(afs_payload_length(&f, &len, err, sizeof err), -1);
	afs_frame_free(&f);
	afs_frame_init(&f, "image", AFS_F64);
	afs_add_axis(&f, "row", 2147483647);
	afs_add_axis(&f, "col", 2147483647);
	afs_add_axis(&f, "channel", 2147483647);
	ck_assert_int_eq(afs_payload_length(&f, &len, err, sizeof err), -1);
	afs_frame_free(&f);
}
END_TEST

START_TEST(sampling_coordinates)
{
	struct afs_axis ax = {.count = 4};
	afs_axis_sampling(&ax, AFS_MIDPOINT, 0, 1);
	ck_assert_double_eq(afs_axis_coord(&ax, 0), 0.125);
	ck_assert_double_eq(afs_axis_coord(&ax, 3), 0.875);
	afs_axis_sampling(&ax, AFS_REGULAR, -2, 0.5);
	ck_assert_double_eq(afs_axis_coord(&ax, 3), -0.5);
	afs_axis_sampling(&ax, AFS_UNIFORM, 1, 2);
	ck_assert_double_eq(afs_axis_coord(&ax, 3), 2);
	ax.count = 1;
	ck_assert_double_eq(afs_axis_coord(&ax, 0), 1);
}
END_TEST

Suite *suite_afs(void)
{
	Suite *s = suite_create("afs");
	TCase *tc = tcase_create("afs");
	tcase_add_loop_test(tc, roundtrip_all_float_types, 0, 2);
	tcase_add_test(tc, every_corruption_is_detected);
	tcase_add_test(tc, truncation_is_detected);
	tcase_add_test(tc, kind_rules);
	tcase_add_test(tc, value_rules);
	tcase_add_test(tc, shape_overflow);
	tcase_add_test(tc, sampling_coordinates);
	suite_add_tcase(s, tc);
	return s;
}
