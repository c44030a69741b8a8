/* main.c: runs every unit suite; with CK_TAP_LOG_FILE_NAME=- Check prints TAP. */
#include <stdlib.h>

#include "unit.h"

int main(void)
{
	SRunner *sr = srunner_create(suite_crc32());
	int failed;
	srunner_add_suite(sr, suite_afs());
	srunner_add_suite(sr, suite_reflect());
	srunner_add_suite(sr, suite_gamut());
	srunner_add_suite(sr, suite_flake());
	srunner_add_suite(sr, suite_fibres());
	srunner_add_suite(sr, suite_png());
	srunner_run_all(sr, getenv("CK_TAP_LOG_FILE_NAME") ? CK_SILENT : CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
