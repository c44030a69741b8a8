/* metric_setup.h: the metric as programs choose it on the command line. */
#ifndef APPFAB_METRIC_SETUP_H
#define APPFAB_METRIC_SETUP_H

#include "metric.h"

/* name: thesis, point, rgb, l2 or cosine (usage error otherwise). angular: NULL for
 * the built-in 1/f (or point) matrix, else an angular frame whose theta_h axis must
 * match the curves' (curves_name names them in the message). */
void metric_setup(struct metric *m, const char *name, double p, const char *angular,
                  const struct afs_axis *theta_h, const char *curves_name);

#endif
