/* metric_setup.h: the metric as programs choose it on the command line. */
#ifndef APPFAB_METRIC_SETUP_H
#define APPFAB_METRIC_SETUP_H

#include <stddef.h>

#include "env.h"
#include "metric.h"

/* Each returns -1 with err for bad input (an angular file), or ERR_USAGE
 * (util.h) for a name the option does not take. */

/* The built-in environments by name, as --env takes them: 1/f (or invf) and point;
 * NULL is 1/f. */
int env_setup(struct env *e, const char *name, char *err, size_t errlen);

struct angular_opts {
	const char *envname;      /* a built-in environment (env_setup) */
	const char *angular;      /* or a file holding an angular frame */
	int nto;                  /* theta_o midpoints of the built one */
	const char *curves_name;  /* the curves, for the message */
};
/* The angular matrix A (theta_o x theta_h) programs render with: read from the
 * angular frame in file o->angular, whose theta_h axis must be the curves', or
 * built from the environment o->envname at o->nto theta_o midpoints. af gets the
 * two axes. NULL with *rc and err on failure. */
double *angular_setup(struct afs_frame *af, const struct angular_opts *o, const struct afs_axis *theta_h, int *rc,
                      char *err, size_t errlen);

/* name: thesis, point, rgb, l2 or cosine. angular: NULL for the built-in 1/f (or
 * point) matrix, else an angular frame whose theta_h axis must match the curves'
 * (curves_name names them in the message). */
int metric_setup(struct metric *m, const char *name, double p, const char *angular, const struct afs_axis *theta_h,
                 const char *curves_name, char *err, size_t errlen);

#endif
