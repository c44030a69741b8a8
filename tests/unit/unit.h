/* unit.h: the suites of the unit-test binary (Check). */
#include <check.h>
Suite *suite_crc32(void);
Suite *suite_afs(void);
Suite *suite_reflect(void);
Suite *suite_gamut(void);
Suite *suite_flake(void);
Suite *suite_fibres(void);
Suite *suite_png(void);
