/* check_crc32.c: our CRC-32 against the check value and against zlib. */
#include <stdlib.h>
#include <zlib.h>

#include "crc32.h"
#include "unit.h"

START_TEST(check_value)
{
	ck_assert_uint_eq(crc32_update(0, "123456789", 9), 0xCBF43926u);
	ck_assert_uint_eq(crc32_update(0, "", 0), 0);
}
END_TEST

START_TEST(matches_zlib_in_pieces)
{
	static unsigned char buf[100003];
	unsigned s = 12345;
	size_t i, cut;
	for (i = 0; i < sizeof buf; i++) {
		s = s * 1103515245u + 12345u;
		buf[i] = (unsigned char)(s >> 16);
	}
	for (cut = 0; cut < 40; cut += 3) {
		uint32_t c = crc32_update(crc32_update(0, buf, cut), buf + cut, sizeof buf - cut);
		ck_assert_uint_eq(c, (uint32_t)crc32(0, buf, sizeof buf));
	}
	for (i = 1; i < 20; i++)
		ck_assert_uint_eq(crc32_update(0, buf + i, i * 7), (uint32_t)crc32(0, buf + i, (uInt)(i * 7)));
}
END_TEST

Suite *suite_crc32(void)
{
	Suite *s = suite_create("crc32");
	TCase *tc = tcase_create("crc32");
	tcase_add_test(tc, check_value);
	tcase_add_test(tc, matches_zlib_in_pieces);
	suite_add_tcase(s, tc);
	return s;
}
