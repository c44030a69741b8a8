/* metric_setup.c: one place for choosing and building a metric. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "angular.h"
#include "env.h"
#include "metric_setup.h"
#include "util.h"

void env_setup(struct env *e, const char *name)
{
	if (!name || !strcmp(name, "1/f") || !strcmp(name, "invf"))
		env_init_invf(e);
	else if (!strcmp(name, "point"))
		env_init_point(e);
	else
		usage_die("--env: '%s' is not 1/f or point", name);
}

double *angular_setup(struct afs_frame *af, const char *envname, const char *angular, int nto,
                      const struct afs_axis *theta_h, const char *curves_name)
{
	double *A;
	if (angular) {
		struct afs_reader r;
		size_t n;
		afs_open_input(&r, angular);
		eafs_next(&r, af, "angular");
		A = eafs_read_all_f64(&r, af, &n);
		if (!afs_axis_same(&af->axis[1], theta_h))
			afs_die(&r, "theta_h axis (%lld samples) does not match the curves' (%lld samples, %s)",
			        (long long)af->axis[1].count, (long long)theta_h->count, curves_name);
		if (r.fp != stdin)
			fclose(r.fp);
	} else {
		struct env e;
		env_setup(&e, envname);
		afs_frame_init(af, "angular", AFS_F64);
		afs_axis_sampling(afs_add_axis(af, "theta_o", nto), AFS_MIDPOINT, 0, M_PI / 2);
		afs_add_axis(af, "theta_h", 1);
		af->axis[1] = *theta_h;
		af->axis[1].labels = NULL;
		A = xmalloc((size_t)nto * (size_t)af->axis[1].count * sizeof *A);
		env_matrix(&e, &af->axis[0], &af->axis[1], A);
	}
	return A;
}

void metric_setup(struct metric *m, const char *name, double p, const char *angular,
                  const struct afs_axis *theta_h, const char *curves_name)
{
	int point = !strcmp(name, "point"), kind = point ? METRIC_THESIS : metric_kind_parse(name);
	struct afs_frame af;
	double *A;
	if (kind < 0)
		usage_die("--metric: '%s' is not thesis, point, rgb, l2 or cosine", name);
	if (kind == METRIC_L2TH || kind == METRIC_COSINE) {
		if (angular)
			usage_die("--metric %s compares curves directly: no environment", name);
		metric_init_curves(m, kind, theta_h);
		return;
	}
	A = angular_setup(&af, point ? "point" : NULL, angular, 90, theta_h, curves_name);
	metric_init_angular(m, kind, p, &af.axis[0], &af.axis[1], A);
	free(A);
}
