/* lobe-fit: fit the lobe model's constants to measured swatches, into a constants
 * table field-plan --lobes takes. */
#include <stdlib.h>

#include "args.h"
#include "lobe_fit.h"
#include "ofile.h"
#include "util.h"

int main(int argc, char **argv)
{
	static const struct option longopts[] = {COMMON_LONGOPTS, {0}};
	const char *out = "-";
	struct lobe_constants k;
	struct lobe_fit_stats st;
	FILE *fp;
	char err[1024];
	int c, i;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1)
		args_common(c, &out);
	if (argc - optind != 1)
		usage_die("one swatch table");
	if (lobe_fit(argv[optind], &k, &st, err, sizeof err) < 0)
		die("%s", err);
	fp = ofile_open(out);
	lobe_constants_write(fp, &k, st.swatches, st.width_rms_deg);
	ofile_close(fp);
	if (!quiet) {
		fprintf(stderr, "lobe-fit: %d swatches (%d line), width rms %.2f degrees; assumed:", st.swatches, st.lines,
		        st.width_rms_deg);
		for (i = 0; i < LOBE_K_COUNT; i++)
			if (!k.fitted[i])
				fprintf(stderr, " %s", lobe_constant_name[i]);
		fprintf(stderr, " and 5 constants no swatch table fits (listed in the output)\n");
	}
	return EXIT_OK;
}
