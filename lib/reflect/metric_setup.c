/* metric_setup.c: one place for choosing and building a metric. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs.h"
#include "angular.h"
#include "env.h"
#include "metric_setup.h"
#include "util.h"

int env_setup(struct env *e, const char *name, char *err, size_t errlen)
{
	if (!name || !strcmp(name, "1/f") || !strcmp(name, "invf"))
		env_init_invf(e);
	else if (!strcmp(name, "point"))
		env_init_point(e);
	else
		USAGEF("--env: '%s' is not 1/f or point", name);
	return 0;
}

/* A from the angular frame in file PATH. */
static double *angular_read(struct afs_frame *af, const char *path, const struct afs_axis *theta_h,
                            const char *curves_name, char *err, size_t errlen)
{
	struct afs_reader r;
	double *A = NULL;
	size_t n;
	if (afs_open(&r, path, err, errlen) < 0)
		return NULL;
	if (afs_next(&r, af, "angular", err, errlen) == 0 && (A = afs_read_all_f64(&r, af, &n, err, errlen)) &&
	    !afs_axis_same(&af->axis[1], theta_h)) {
		afs_errf(&r, err, errlen, "theta_h axis (%lld samples) does not match the curves' (%lld samples, %s)",
		         (long long)af->axis[1].count, (long long)theta_h->count, curves_name);
		free(A);
		A = NULL;
	}
	if (r.fp != stdin)
		fclose(r.fp);
	return A;
}

double *angular_setup(struct afs_frame *af, const struct angular_opts *o, const struct afs_axis *theta_h, int *rc,
                      char *err, size_t errlen)
{
	struct env e;
	double *A;
	*rc = -1;
	if (o->angular)
		return angular_read(af, o->angular, theta_h, o->curves_name, err, errlen);
	if ((*rc = env_setup(&e, o->envname, err, errlen)) < 0)
		return NULL;
	afs_frame_init(af, "angular", AFS_F64);
	afs_axis_sampling(afs_add_axis(af, "theta_o", o->nto), AFS_MIDPOINT, 0, M_PI / 2);
	afs_add_axis(af, "theta_h", 1);
	af->axis[1] = *theta_h;
	af->axis[1].labels = NULL;
	A = xmalloc((size_t)o->nto * (size_t)af->axis[1].count * sizeof *A);
	env_matrix(&e, &af->axis[0], &af->axis[1], A);
	return A;
}

int metric_setup(struct metric *m, const char *name, double p, const char *angular, const struct afs_axis *theta_h,
                 const char *curves_name, char *err, size_t errlen)
{
	int point = !strcmp(name, "point"), kind = point ? METRIC_THESIS : metric_kind_parse(name), rc;
	struct angular_opts o = {point ? "point" : NULL, angular, 90, curves_name};
	struct afs_frame af;
	double *A;
	if (kind < 0)
		USAGEF("--metric: '%s' is not thesis, point, rgb, l2 or cosine", name);
	if (kind == METRIC_L2TH || kind == METRIC_COSINE) {
		if (angular)
			USAGEF("--metric %s compares curves directly: no environment", name);
		metric_init_curves(m, kind, theta_h);
		return 0;
	}
	if (!(A = angular_setup(&af, &o, theta_h, &rc, err, errlen)))
		return rc;
	metric_init_angular(m, kind, p, &af.axis[0], &af.axis[1], A);
	free(A);
	return 0;
}
