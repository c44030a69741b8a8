/* afs-info: list or check the frames of appfab streams. */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "util.h"

static const char *sampling_word[] = {"", "uniform", "midpoint", "regular"};

static void describe(const struct afs_reader *r, const struct afs_frame *f)
{
	int i;
	int64_t j;
	printf("%s: frame %d: %s %s", r->name, r->frameno, f->kind, afs_type_name(f->type));
	for (i = 0; i < f->naxes; i++) {
		const struct afs_axis *ax = &f->axis[i];
		printf("%s%s=%" PRId64, i ? " x " : " ", ax->name, ax->count);
		if (ax->sampling)
			printf(" (%s %.17g %.17g)", sampling_word[ax->sampling], ax->a, ax->b);
	}
	putchar('\n');
	for (i = 0; i < f->naxes; i++)
		if (f->axis[i].labels) {
			printf("  labels %s:", f->axis[i].name);
			for (j = 0; j < f->axis[i].count; j++)
				printf(" %s", f->axis[i].labels[j]);
			putchar('\n');
		}
	for (i = 0; i < f->nmeta; i++)
		printf("  meta %s=%s\n", f->meta[i].key, f->meta[i].value);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {COMMON_LONGOPTS, {"check", no_argument, 0, 'c'}, {0}};
	const char *output = NULL;
	int check = 0, c, i, nfiles;
	char *stdin_only[] = {"-"};
	char **files;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS "c", longopts, NULL)) != -1) {
		if (c == 'c')
			check = 1;
		else
			args_common(c, &output);
	}
	if (output)
		usage_die("-o is not used: afs-info writes to stdout");
	nfiles = argc - optind;
	files = nfiles ? argv + optind : stdin_only;
	if (!nfiles)
		nfiles = 1;
	for (i = 0; i < nfiles; i++) {
		struct afs_reader r;
		struct afs_frame f;
		afs_open_input(&r, files[i]);
		while (eafs_read_header(&r, &f)) {
			if (!check)
				describe(&r, &f);
			if (afs_skip_payload(&r) < 0)
				afs_die(&r, "%s", r.err);
			afs_frame_free(&f);
		}
		if (!r.frameno)
			die("%s: empty input", r.name);
		if (check)
			printf("%s: %d frame%s ok\n", r.name, r.frameno, r.frameno == 1 ? "" : "s");
		if (r.fp != stdin)
			fclose(r.fp);
	}
	fshut(stdout, "<stdout>");
	return EXIT_OK;
}
