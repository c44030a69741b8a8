/* ofile.h: output files that appear whole or not at all. */
#ifndef APPFAB_OFILE_H
#define APPFAB_OFILE_H
#include <stdio.h>

/* Opens PATH for writing through a temporary in the same directory; "-" or NULL is
 * stdout. Special files (devices, FIFOs) are written directly. Dies on failure. */
FILE *ofile_open(const char *path);
/* Flushes, checks for write errors, and renames the temporary into place. */
void ofile_commit(FILE *fp);
/* Removes every temporary not yet committed (called by die and on signals). */
void ofile_abort_all(void);
/* Installs the signal handling every program wants: SIGPIPE ignored (EPIPE is
 * handled where writes fail), temporaries removed on SIGINT, SIGTERM, SIGHUP. */
void signals_init(void);

#endif
