/* metric_setup.h: the metric as programs choose it on the command line. */
#ifndef APPFAB_METRIC_SETUP_H
#define APPFAB_METRIC_SETUP_H

#include "env.h"
#include "metric.h"

/* The built-in environments by name, as --env takes them: 1/f (or invf) and point;
 * NULL is 1/f. A usage error names anything else. */
void env_setup(struct env *e, const char *name);
/* The angular matrix A (theta_o x theta_h) programs render with: read from the
 * angular frame in file ANGULAR, whose theta_h axis must be the curves' (named by
 * curves_name in the message), or built from the environment ENVNAME (env_setup)
 * at nto theta_o midpoints. af gets the two axes. */
double *angular_setup(struct afs_frame *af, const char *envname, const char *angular, int nto,
                      const struct afs_axis *theta_h, const char *curves_name);

/* name: thesis, point, rgb, l2 or cosine (usage error otherwise). angular: NULL for
 * the built-in 1/f (or point) matrix, else an angular frame whose theta_h axis must
 * match the curves' (curves_name names them in the message). */
void metric_setup(struct metric *m, const char *name, double p, const char *angular,
                  const struct afs_axis *theta_h, const char *curves_name);

#endif
