/* ofile.h: a program's outputs appear together, whole, or not at all.
 *
 * Every output is staged as a temporary beside its final name (a file, a path for
 * libraries that write by name, or a directory). Nothing is renamed into place until
 * the program exits with status 0: then every staged output is renamed, in the order
 * staged, with signals blocked. die(), a non-zero exit and the fatal signals remove
 * every temporary instead. Standard output is not staged: it is a stream. */
#ifndef APPFAB_OFILE_H
#define APPFAB_OFILE_H
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Opens PATH for writing through a staged temporary; "-" or NULL is stdout. Special
 * files (devices, FIFOs) are written directly. Dies on failure. */
FILE *ofile_open(const char *path);
/* Flushes and closes FP, dying on a write error; the file stays staged. */
void ofile_close(FILE *fp);
/* A staged temporary path for writers that take a file name (OpenImageIO, OpenEXR,
 * lib3mf): it keeps PATH's extension, which such libraries go by. A device or FIFO
 * is returned as it is. Dies on failure. */
const char *ofile_path(const char *path);
/* The same for a library's writers: NULL with why in err (not naming the path). */
const char *ofile_path_try(const char *path, char *err, size_t errlen);
/* Forgets and removes a temporary from ofile_path after its writer failed. */
void ofile_drop(const char *tmp);
/* A staged temporary directory for PATH, whose files the caller writes directly
 * (flat: no subdirectories). An existing PATH is replaced only when it is an empty
 * directory or one holding MARKER (a file an earlier run wrote there); anything else
 * is refused, so a mistyped path never empties a user's folder. Dies on failure. */
const char *ofile_dir(const char *path, const char *marker);
/* Renames every staged output into place (also done by exit(0)); dies on failure. */
void ofile_commit_all(void);
/* Removes every temporary not yet committed (called by die and on signals). */
void ofile_abort_all(void);
/* Installs the signal handling every program wants: SIGPIPE ignored (EPIPE is
 * handled where writes fail); every signal whose default is to end the process
 * removes the temporaries first, unless it was ignored when the program started. */
void signals_init(void);

#ifdef __cplusplus
}
#endif
#endif
