/* args.c: shared option handling. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "ofile.h"
#include "util.h"

#ifndef APPFAB_VERSION
#define APPFAB_VERSION "0"
#endif

static char **args_argv;

void args_init(int argc, char **argv)
{
	const char *base;
	(void)argc;
	args_argv = argv;
	base = strrchr(argv[0], '/');
	argv0 = base ? base + 1 : argv[0];
	signals_init();
	opterr = 0;
}

void args_common(int c, const char **output)
{
	switch (c) {
	case 'h':
		fputs(usage_text, stdout);
		fshut(stdout, "<stdout>");
		exit(EXIT_OK);
	case 'V':
		printf("%s (appfab) %s\n", argv0, APPFAB_VERSION);
		fshut(stdout, "<stdout>");
		exit(EXIT_OK);
	case 'q':
		quiet = 1;
		return;
	case 'P':
		progress_lines = 1;
		return;
	case 'o':
		/* a program with no output file refuses -o rather than ignoring it */
		if (!output)
			usage_die("-o: %s writes no output file", argv0);
		*output = optarg;
		return;
	case ':':
		usage_die("option '%s' needs an argument", args_argv[optind - 1]);
	default:
		if (optopt)
			usage_die("unknown option '-%c'", optopt);
		usage_die("unknown option '%s'", args_argv[optind - 1]);
	}
}
