/* rho-sample: rho(theta_h) curves from BRDF models, MERL files or measured tables.
 *
 * Rho(theta_h) curves from analytic models, MERL files and tabulated measurements,
 * as one rho frame (formats/rho.md). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "brdf_table.h"
#include "ofile.h"
#include "rho.h"
#include "rho_table.h"
#include "util.h"

enum { O_MODEL = 256, O_TABLE, O_MERL, O_TABULATED, O_SAMPLES, O_REDUCTION, O_TYPE, O_NAME,
       O_WRITE_MERL, O_PARAM, O_KIND };

static const struct option longopts[] = {
	COMMON_LONGOPTS,
	{"model", required_argument, 0, O_MODEL}, {"table", required_argument, 0, O_TABLE},
	{"merl", required_argument, 0, O_MERL}, {"tabulated", required_argument, 0, O_TABULATED},
	{"samples", required_argument, 0, O_SAMPLES}, {"reduction", required_argument, 0, O_REDUCTION},
	{"type", required_argument, 0, O_TYPE}, {"name", required_argument, 0, O_NAME},
	{"write-merl", required_argument, 0, O_WRITE_MERL}, {"kind", required_argument, 0, O_KIND},
	{"kd", required_argument, 0, O_PARAM}, {"ks", required_argument, 0, O_PARAM},
	{"f0", required_argument, 0, O_PARAM}, {"alpha", required_argument, 0, O_PARAM},
	{"n", required_argument, 0, O_PARAM}, {"A", required_argument, 0, O_PARAM},
	{"B", required_argument, 0, O_PARAM}, {"C", required_argument, 0, O_PARAM},
	{"ior", required_argument, 0, O_PARAM}, {"fresnel", required_argument, 0, O_PARAM},
	{0}};

int main(int argc, char **argv)
{
	const char *output = NULL, *table = NULL, *tabulated = NULL, *write_merl = NULL, *name = NULL;
	const char *merl_files[256], *kind = "rho";
	int c, li, model = -1, nsamples = 90, type = AFS_F64, nmerl = 0, nparam = 0, t, bad, m;
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	struct brdf one;
	struct brdf_set set = {0};
	struct rho_tab tab = {0};
	char err[1024], redname[64];
	double *th, *rho;
	struct afs_frame f;
	struct afs_writer w;
	struct afs_axis *ax;
	char *rgb[] = {"R", "G", "B"};

	args_init(argc, argv);
	brdf_defaults(&one, -1);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, &li)) != -1) {
		switch (c) {
		case O_MODEL:
			if ((model = brdf_model_parse(optarg)) < 0)
				usage_die("--model: unknown model '%s' (lambert, ward, phong, ggx, abc)", optarg);
			one.model = model;
			break;
		case O_TABLE: table = optarg; break;
		case O_MERL:
			if (nmerl == 256)
				usage_die("--merl: at most 256 files");
			merl_files[nmerl++] = optarg;
			break;
		case O_TABULATED: tabulated = optarg; break;
		case O_SAMPLES: nsamples = (int)parse_long(optarg, 2, 100000, "--samples"); break;
		case O_REDUCTION:
			if (reduction_parse(optarg, &red) < 0)
				usage_die("--reduction: '%s' is not mean:DEG or slice:DEG with DEG in [0, 90)", optarg);
			break;
		case O_TYPE:
			type = afs_type_parse(optarg);
			if (type != AFS_F32 && type != AFS_F64)
				usage_die("--type: f32 or f64, not '%s'", optarg);
			break;
		case O_NAME: name = optarg; break;
		case O_KIND:
			if (strcmp(optarg, "rho") && strcmp(optarg, "inks"))
				usage_die("--kind: rho or inks, not '%s'", optarg);
			kind = optarg;
			break;
		case O_WRITE_MERL: write_merl = optarg; break;
		case O_PARAM:
			if (brdf_set_param(&one, longopts[li].name, optarg, err, sizeof err) < 0)
				usage_die("--%s", err);
			nparam++;
			break;
		default: args_common(c, &output);
		}
	}
	if (optind < argc)
		usage_die("unexpected argument '%s'", argv[optind]);
	if (!!table + !!nmerl + !!tabulated + (model >= 0 && !table) != 1)
		usage_die("give one source: --model with parameters, --table, --merl or --tabulated");
	if (nparam && model < 0)
		usage_die("model parameters need --model");

	if (model >= 0 && !table) {
		if (brdf_check(&one, err, sizeof err) < 0)
			die("%s: %s", brdf_model_name(model), err);
		if (write_merl) {
			struct merl mt;
			FILE *fp = ofile_open(write_merl);
			merl_from_brdf(&mt, &one);
			if (merl_write(fp, &mt) < 0)
				die_io(write_merl, "write error");
			ofile_close(fp);
			merl_free(&mt);
			return EXIT_OK;
		}
		brdf_set_add(&set, &one, name ? name : brdf_model_name(model));
	} else if (write_merl) {
		usage_die("--write-merl needs --model with parameters");
	}
	if ((table && brdf_table_read(table, model, &set, err, sizeof err) < 0) ||
	    (tabulated && rho_tab_read(tabulated, &tab, err, sizeof err) < 0))
		die("%s", err);

	afs_frame_init(&f, kind, type);
	ax = afs_add_axis(&f, "material", tabulated ? tab.n : nmerl ? nmerl : set.n);
	th = xmalloc((size_t)nsamples * sizeof *th);
	afs_axis_sampling(afs_add_axis(&f, "theta_h", nsamples), AFS_MIDPOINT, 0, M_PI / 2);
	for (t = 0; t < nsamples; t++)
		th[t] = afs_axis_coord(&f.axis[1], t);
	afs_axis_labels(afs_add_axis(&f, "channel", 3), rgb);
	rho = xmalloc((size_t)ax->count * (size_t)nsamples * 3 * sizeof *rho);
	reduction_format(&red, redname, sizeof redname);

	if (tabulated) {
		afs_axis_labels(ax, tab.name);
		rho_tab_resample(&tab, th, nsamples, rho);
		afs_meta_set(&f, "reduction", "as-measured");
	} else if (nmerl) {
		char *labels[256];
		for (m = 0; m < nmerl; m++) {
			struct merl mt;
			FILE *fp = fopen(merl_files[m], "rb");
			const char *base = strrchr(merl_files[m], '/');
			char *dot;
			if (!fp)
				die("%s: cannot open: %s", merl_files[m], strerror(errno));
			if (merl_read(fp, &mt, err, sizeof err) < 0)
				die("%s: %s", merl_files[m], err);
			fclose(fp);
			if (rho_from_merl(&mt, &red, &f.axis[1], rho + (size_t)m * nsamples * 3, &bad) < 0)
				die("%s: no sample above the horizon at theta_h = %g rad for reduction %s",
				    merl_files[m], th[bad], redname);
			merl_free(&mt);
			labels[m] = label_from_name(base ? base + 1 : merl_files[m]);
			if ((dot = strstr(labels[m], ".binary")))
				*dot = '\0';
			progress("reading MERL files", m + 1, nmerl);
		}
		progress_end();
		afs_axis_labels(ax, labels);
		for (m = 0; m < nmerl; m++)
			free(labels[m]);
		afs_meta_set(&f, "reduction", redname);
	} else {
		afs_axis_labels(ax, set.name);
		for (m = 0; m < set.n; m++) {
			if (rho_from_brdf(&set.b[m], &red, &f.axis[1], rho + (size_t)m * nsamples * 3, &bad) < 0)
				die("%s: no configuration above the horizon at theta_h = %g", set.name[m], th[bad]);
			progress("sampling models", m + 1, set.n);
		}
		progress_end();
		afs_meta_set(&f, "reduction", redname);
	}
	afs_meta_provenance(&f, argc, argv);
	afs_open_output(&w, output);
	eafs_write_header(&w, &f);
	eafs_write_f64(&w, rho, (size_t)ax->count * (size_t)nsamples * 3);
	afs_close_output(&w);
	return EXIT_OK;
}
