/* args.h: the argument conventions all programs share: -h/--help, --version,
 * -q/--quiet, --progress, -o FILE, and "-" for stdin/stdout. */
#ifndef APPFAB_ARGS_H
#define APPFAB_ARGS_H
#include <getopt.h>

/* The leading ':' makes getopt report a missing argument as ':'. */
#define COMMON_SHORTOPTS ":hqo:"
#define COMMON_LONGOPTS \
	{"help", no_argument, 0, 'h'}, {"version", no_argument, 0, 'V'}, \
	{"quiet", no_argument, 0, 'q'}, {"output", required_argument, 0, 'o'}, {"progress", no_argument, 0, 'P'}

/* Set by the build from the program's man page (build/gen/NAME.usage.h). */
extern const char usage_synopsis[];
extern const char usage_text[];

/* Sets argv0 and installs signal handling; call first in main. */
void args_init(int argc, char **argv);
/* Handles the common options; any other c is a usage error. Returns for -o and -q. */
void args_common(int c, const char **output);

#endif
