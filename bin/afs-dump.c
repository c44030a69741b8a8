/* afs-dump: print the frames of an appfab stream as TSV.
 *
 * The TSV is formats/tsv.md. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "util.h"

static int coords;

static void print_index(const struct afs_axis *ax, int64_t i)
{
	if (coords && ax->labels)
		fputs(ax->labels[i], stdout);
	else if (coords && ax->sampling)
		printf("%.17g", afs_axis_coord(ax, i));
	else
		printf("%" PRId64, i);
}

static void print_value(int type, const void *buf, size_t i)
{
	switch (type) {
	case AFS_F32: printf("%.9g", (double)((const float *)buf)[i]); break;
	case AFS_F64: printf("%.17g", ((const double *)buf)[i]); break;
	case AFS_I32: printf("%" PRId32, ((const int32_t *)buf)[i]); break;
	case AFS_U8: printf("%u", (unsigned)((const uint8_t *)buf)[i]); break;
	}
}

static void dump(struct afs_reader *r, const struct afs_frame *f)
{
	const struct afs_axis *last = &f->axis[f->naxes - 1];
	int64_t idx[AFS_MAX_AXES] = {0}, j;
	uint64_t rows = afs_frame_elements(f) / (uint64_t)last->count, row;
	void *buf = xcalloc((size_t)last->count, 8);
	int k;

	for (k = 0; k < f->naxes - 1; k++)
		printf("%s\t", f->axis[k].name);
	for (j = 0; j < last->count; j++) {
		if (last->labels)
			fputs(last->labels[j], stdout);
		else
			printf("%s.%" PRId64, last->name, j);
		putchar(j + 1 < last->count ? '\t' : '\n');
	}
	for (row = 0; row < rows; row++) {
		eafs_read_raw(r, buf, (size_t)last->count);
		for (k = 0; k < f->naxes - 1; k++) {
			print_index(&f->axis[k], idx[k]);
			putchar('\t');
		}
		for (j = 0; j < last->count; j++) {
			print_value(f->type, buf, (size_t)j);
			putchar(j + 1 < last->count ? '\t' : '\n');
		}
		for (k = f->naxes - 2; k >= 0 && ++idx[k] == f->axis[k].count; k--)
			idx[k] = 0;
		if (ferror(stdout))
			die_io("<stdout>", "write error");
	}
	free(buf);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"frame", required_argument, 0, 'f'},
		{"coords", no_argument, 0, 'c'}, {0}};
	const char *output = NULL;
	long want = 0;
	int c, dumped = 0;
	struct afs_reader r;
	struct afs_frame f;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS "f:c", longopts, NULL)) != -1) {
		if (c == 'f')
			want = parse_long(optarg, 1, 1L << 30, "--frame");
		else if (c == 'c')
			coords = 1;
		else
			args_common(c, &output);
	}
	if (output)
		usage_die("-o is not used: afs-dump writes to stdout");
	if (argc - optind > 1)
		usage_die("one input at most");
	afs_open_input(&r, optind < argc ? argv[optind] : "-");
	while (eafs_read_header(&r, &f)) {
		if (!want || r.frameno == want) {
			if (dumped++)
				putchar('\n');
			dump(&r, &f);
		}
		afs_frame_free(&f);
		if (want && r.frameno == want)
			break;
	}
	if (!r.frameno)
		die("%s: empty input", r.name);
	if (want && !dumped)
		die("%s: no frame %ld (the stream has %d)", r.name, want, r.frameno);
	fshut(stdout, "<stdout>");
	return EXIT_OK;
}
