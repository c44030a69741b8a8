/* env-precompute: the angular matrix of a radially symmetric environment.
 *
 * The angular matrix A(theta_o, theta_h) of a radially symmetric environment
 * (formats/rho.md), or the spherical-harmonic spectrum of a map. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "angular.h"
#include "args.h"
#include "env.h"
#include "metric_setup.h"
#include "image_io.h"
#include "latlong.h"
#include "util.h"

enum { O_ENV = 256, O_PROFILE, O_MAP, O_AXIS, O_THETA_O, O_THETA_H, O_LIKE, O_SPECTRUM, O_LMAX };

static void read_profile(const char *path, struct env *e)
{
	FILE *fp = fopen(path, "r");
	double *th = NULL, *v = NULL, a, b;
	int n = 0, lineno = 0;
	char line[512], extra;
	if (!fp)
		die("%s: cannot open: %s", path, strerror(errno));
	while (fgets(line, sizeof line, fp)) {
		lineno++;
		if (lineno == 1 && !strncmp(line, "theta_deg", 9))
			continue;
		if (line[0] == '#' || line[strspn(line, " \t\r\n")] == '\0')
			continue;
		if (sscanf(line, "%lf %lf %c", &a, &b, &extra) != 2)
			die("%s: line %d: expected 'theta_deg<TAB>value'", path, lineno);
		th = xreallocarray(th, (size_t)n + 1, sizeof *th);
		v = xreallocarray(v, (size_t)n + 1, sizeof *v);
		th[n] = a * M_PI / 180;
		v[n++] = b;
	}
	fclose(fp);
	if (n < 2)
		die("%s: a profile needs at least two samples", path);
	if (env_init_profile(e, n, th, v, "profile") < 0)
		die("%s: profile angles must increase and values be finite, >= 0 and not all 0", path);
}

int main(int argc, char **argv)
{
	char err[512];
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"env", required_argument, 0, O_ENV}, {"profile", required_argument, 0, O_PROFILE},
		{"map", required_argument, 0, O_MAP}, {"axis", required_argument, 0, O_AXIS},
		{"theta-o", required_argument, 0, O_THETA_O}, {"theta-h", required_argument, 0, O_THETA_H},
		{"like", required_argument, 0, O_LIKE}, {"spectrum", required_argument, 0, O_SPECTRUM},
		{"lmax", required_argument, 0, O_LMAX}, {0}};
	const char *output = NULL, *envname = NULL, *profile = NULL, *map = NULL, *like = NULL, *spectrum = NULL;
	double axis[3] = {0, 0, 1}, len, *A;
	int c, no = 90, nh = 90, lmax = 64, w, h, l;
	struct env e;
	struct afs_frame f;
	struct afs_writer wr;
	struct afs_axis *ao, *ah;

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_ENV: envname = optarg; break;
		case O_PROFILE: profile = optarg; break;
		case O_MAP: map = optarg; break;
		case O_AXIS:
			if (parse_doubles(optarg, axis, 3, "--axis") != 3)
				usage_die("--axis needs x,y,z");
			break;
		case O_THETA_O: no = (int)parse_long(optarg, 2, 10000, "--theta-o"); break;
		case O_THETA_H: nh = (int)parse_long(optarg, 2, 10000, "--theta-h"); break;
		case O_LIKE: like = optarg; break;
		case O_SPECTRUM: spectrum = optarg; break;
		case O_LMAX: lmax = (int)parse_long(optarg, 2, 1024, "--lmax"); break;
		default: args_common(c, &output);
		}
	}
	if (optind < argc)
		usage_die("unexpected argument '%s'", argv[optind]);
	if (spectrum) {
		float *rgb = latlong_read(spectrum, &w, &h, err, sizeof err);
		if (!rgb)
			die("%s", err);
		double *en = xmalloc(((size_t)lmax + 1) * sizeof *en);
		latlong_sh_energy(rgb, w, h, lmax, en);
		printf("l\tenergy\tper_coefficient\n");
		for (l = 0; l <= lmax; l++)
			printf("%d\t%.9g\t%.9g\n", l, en[l], en[l] / (2 * l + 1));
		printf("# exponent %.3f (per-coefficient energy ~ l^-k, fitted over l = 1..%d)\n",
		       sh_exponent(en, 1, lmax), lmax);
		fshut(stdout, "<stdout>");
		return EXIT_OK;
	}
	if (!!envname + !!profile + !!map != 1)
		usage_die("give one environment: --env 1/f|point, --profile FILE or --map FILE.exr");
	if (envname) {
		int rc = env_setup(&e, envname, err, sizeof err);
		if (rc < 0)
			die_status(rc, err);
	}
	else if (profile)
		read_profile(profile, &e);
	else {
		float *rgb = latlong_read(map, &w, &h, err, sizeof err);
		if (!rgb)
			die("%s", err);
		int nb = 2 * h < 720 ? 2 * h : 720;
		double *th = xmalloc((size_t)nb * sizeof *th), *v = xmalloc((size_t)nb * sizeof *v);
		len = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
		if (!(len > 0))
			usage_die("--axis must not be zero");
		axis[0] /= len, axis[1] /= len, axis[2] /= len;
		latlong_profile(rgb, w, h, axis, nb, th, v);
		free(rgb);
		if (env_init_profile(&e, nb, th, v, "map") < 0)
			die("%s: the map is black around the axis", map);
	}

	afs_frame_init(&f, "angular", AFS_F64);
	ao = afs_add_axis(&f, "theta_o", no);
	afs_axis_sampling(ao, AFS_MIDPOINT, 0, M_PI / 2);
	if (like) {
		struct afs_reader r;
		struct afs_frame rf;
		afs_open_input(&r, like);
		eafs_next(&r, &rf, "rho");
		/* only the axis is wanted, but a defective frame is not taken on trust */
		if (afs_skip_payload(&r) < 0)
			afs_die(&r, "%s", r.err);
		ah = afs_add_axis(&f, "theta_h", rf.axis[1].count);
		afs_axis_sampling(ah, rf.axis[1].sampling, rf.axis[1].a, rf.axis[1].b);
		afs_frame_free(&rf);
	} else {
		ah = afs_add_axis(&f, "theta_h", nh);
		afs_axis_sampling(ah, AFS_MIDPOINT, 0, M_PI / 2);
	}
	A = xmalloc((size_t)(ao->count * ah->count) * sizeof *A);
	env_matrix(&e, ao, ah, A);
	afs_meta_set(&f, "env", map ? map : profile ? profile : e.name);
	afs_meta_set(&f, "normalisation", "white-lambert-centre-1");
	afs_meta_provenance(&f, argc, argv);
	afs_open_output(&wr, output);
	eafs_write_header(&wr, &f);
	eafs_write_f64(&wr, A, (size_t)(ao->count * ah->count));
	afs_close_output(&wr);
	return EXIT_OK;
}
