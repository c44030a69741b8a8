/* afs-pack: make an appfab frame from a TSV table.
 *
 * The TSV is formats/tsv.md; the shape comes from -a. */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "tsv.h"
#include "util.h"


static void parse_axis(struct afs_frame *f, const char *arg)
{
	char *part[5], *save = NULL, *spec = xstrdup(arg);
	int n = 0;
	struct afs_axis *ax;
	for (char *t = strtok_r(spec, ":", &save); t && n < 5; t = strtok_r(NULL, ":", &save))
		part[n++] = t;
	if (n != 1 && n != 2 && n != 5)
		usage_die("-a %s: expected NAME[:COUNT[:SAMPLING:A:B]]", spec);
	ax = afs_add_axis(f, part[0], n > 1 ? parse_long(part[1], 1, 2147483647L, "-a count") : 0);
	if (n == 5) {
		int s = !strcmp(part[2], "uniform") ? AFS_UNIFORM : !strcmp(part[2], "midpoint") ? AFS_MIDPOINT
		      : !strcmp(part[2], "regular") ? AFS_REGULAR : -1;
		if (s < 0)
			usage_die("-a: unknown sampling '%s'", part[2]);
		afs_axis_sampling(ax, s, parse_double(part[3], "-a"), parse_double(part[4], "-a"));
	}
	free(spec);
}

static void parse_labels(struct afs_frame *f, const char *arg)
{
	char *spec = xstrdup(arg), *eq = strchr(spec, '='), **lab = NULL, *save = NULL;
	int i, n = 0, cap = 0;
	if (!eq)
		usage_die("-l %s: expected AXIS=L1,L2,...", spec);
	*eq = '\0';
	if ((i = afs_axis_index(f, spec)) < 0)
		usage_die("-l: no axis '%s' (give -a first)", spec);
	for (char *t = strtok_r(eq + 1, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
		if (n == cap)
			lab = xreallocarray(lab, (size_t)(cap = cap * 2 + 8), sizeof *lab);
		lab[n++] = t;
	}
	if (n != f->axis[i].count)
		usage_die("-l %s: %d labels for %" PRId64 " entries", spec, n, f->axis[i].count);
	afs_axis_labels(&f->axis[i], lab);
	free(lab);
	free(spec);
}

static void put_value(const struct tsv *t, int type, void *buf, int j, const char *s)
{
	char *end;
	errno = 0;
	switch (type) {
	case AFS_F32: ((float *)buf)[j] = strtof(s, &end); break;
	case AFS_F64: ((double *)buf)[j] = strtod(s, &end); break;
	case AFS_I32: {
		long v = strtol(s, &end, 10);
		if (v < INT32_MIN || v > INT32_MAX)
			errno = ERANGE;
		((int32_t *)buf)[j] = (int32_t)v;
		break;
	}
	default: {
		long v = strtol(s, &end, 10);
		if (v < 0 || v > 255)
			errno = ERANGE;
		((uint8_t *)buf)[j] = (uint8_t)v;
	}
	}
	if (end == s || *end || errno == ERANGE)
		tsv_die(t, "'%s' is not a %s value", s, afs_type_name(type));
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"kind", required_argument, 0, 'k'}, {"type", required_argument, 0, 't'},
		{"axis", required_argument, 0, 'a'}, {"labels", required_argument, 0, 'l'},
		{"meta", required_argument, 0, 'm'}, {0}};
	const char *output = NULL;
	char **fld;
	const char *labspec[AFS_MAX_AXES + 8];
	int c, nlab = 0, n, k, lead, i;
	struct tsv t;
	char err[1024];
	struct afs_frame f;
	struct afs_writer w;
	struct afs_axis *last;
	uint64_t rows, row;
	int64_t idx[AFS_MAX_AXES] = {0};
	void *buf;

	args_init(argc, argv);
	afs_frame_init(&f, "", AFS_F64);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS "k:t:a:l:m:", longopts, NULL)) != -1) {
		switch (c) {
		case 'k': snprintf(f.kind, sizeof f.kind, "%s", optarg); break;
		case 't':
			if ((f.type = afs_type_parse(optarg)) < 0)
				usage_die("-t: unknown type '%s' (f32, f64, i32, u8)", optarg);
			break;
		case 'a': parse_axis(&f, optarg); break;
		case 'l':
			if (nlab == (int)(sizeof labspec / sizeof *labspec))
				usage_die("too many -l");
			labspec[nlab++] = optarg;
			break;
		case 'm': {
			char *kv = xstrdup(optarg), *eq = strchr(kv, '=');
			if (!eq)
				usage_die("-m %s: expected KEY=VALUE", optarg);
			*eq = '\0';
			afs_meta_set(&f, kv, eq + 1);
			free(kv);
			break;
		}
		default: args_common(c, &output);
		}
	}
	if (!f.kind[0] || !f.naxes)
		usage_die("-k KIND and at least one -a AXIS are needed");
	for (i = 0; i < nlab; i++)
		parse_labels(&f, labspec[i]);
	if (argc - optind > 1)
		usage_die("one input at most");
	if ((optind < argc && strcmp(argv[optind], "-") ? tsv_open(&t, argv[optind], err, sizeof err)
	                                                : tsv_init(&t, stdin, "<stdin>", err, sizeof err)) < 0)
		die("%s", err);
	t.every_line = 1;
	for (i = 0; i < f.naxes - 1; i++)
		if (!f.axis[i].count)
			usage_die("-a %s: a count is needed for every axis but the last", f.axis[i].name);

	lead = f.naxes - 1;
	last = &f.axis[lead];
	if (!t.nhead)
		die("%s: empty input", t.name);
	n = t.nhead, fld = t.head;
	if (n <= lead)
		tsv_die(&t, "header has %d fields, too few for %d axes", n, f.naxes);
	for (k = 0; k < lead; k++)
		if (strcmp(fld[k], f.axis[k].name))
			tsv_die(&t, "header column '%s' should be axis name '%s'", fld[k], f.axis[k].name);
	if (!last->count)
		last->count = n - lead;
	if (n - lead != last->count)
		tsv_die(&t, "header has %d columns for axis %s, expected %" PRId64, n - lead,
			last->name, last->count);
	for (k = 0; k < n - lead; k++) {
		char def[64];
		snprintf(def, sizeof def, "%s.%d", last->name, k);
		if (strcmp(fld[lead + k], def))
			break;
	}
	if (k < n - lead && !last->labels)
		afs_axis_labels(last, fld + lead);
	afs_meta_provenance(&f, argc, argv);
	{
		char why[256];
		if (afs_kind_check(&f, why, sizeof why) < 0)
			usage_die("%s", why);
	}

	afs_open_output(&w, output);
	eafs_write_header(&w, &f);
	rows = afs_frame_elements(&f) / (uint64_t)last->count;
	buf = xcalloc((size_t)last->count, 8);
	for (row = 0; row < rows; row++) {
		if ((n = tsv_row(&t)) < 0)
			die("%s", err);
		if (n == 0)
			t.lineno++;     /* the line that is missing */
		if (n == 0 || (n == 1 && !t.f[0][0]))
			tsv_die(&t, "the table ends early: %" PRIu64 " rows expected, got %" PRIu64, rows, row);
		fld = t.f;
		if (n != lead + last->count)
			tsv_die(&t, "%d fields, expected %" PRId64, n, lead + last->count);
		for (k = 0; k < lead; k++) {
			char want[32];
			snprintf(want, sizeof want, "%" PRId64, idx[k]);
			if (strcmp(fld[k], want))
				tsv_die(&t, "index '%s' of axis %s out of order, expected %" PRId64, fld[k],
					f.axis[k].name, idx[k]);
		}
		for (i = 0; i < last->count; i++)
			put_value(&t, f.type, buf, i, fld[lead + i]);
		eafs_write_raw(&w, buf, (size_t)last->count);
		for (k = lead - 1; k >= 0 && ++idx[k] == f.axis[k].count; k--)
			idx[k] = 0;
	}
	while ((n = tsv_row(&t)) > 0)
		if (t.f[0][strspn(t.f[0], " ")] || t.nf > 1)
			tsv_die(&t, "more rows than the shape holds (%" PRIu64 ")", rows);
	if (n < 0)
		die("%s", err);
	afs_close_output(&w);
	free(buf);
	tsv_close(&t);
	afs_frame_free(&f);
	return EXIT_OK;
}
