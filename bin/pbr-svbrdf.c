/* pbr-svbrdf: parametric texture maps (base colour, metallic, roughness; or
 * diffuse, specular, glossiness) as an svBRDF whose pixels are rho-sample's GGX. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "pbr.h"
#include "util.h"

enum { O_BASE = 256, O_METAL, O_ROUGH, O_DIFF, O_SPEC, O_GLOSS, O_ENC, O_LEVELS, O_SAMPLES, O_RED, O_MAXMEM };

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"base-color", required_argument, 0, O_BASE}, {"metallic", required_argument, 0, O_METAL},
		{"roughness", required_argument, 0, O_ROUGH}, {"diffuse", required_argument, 0, O_DIFF},
		{"specular", required_argument, 0, O_SPEC}, {"glossiness", required_argument, 0, O_GLOSS},
		{"color-encoding", required_argument, 0, O_ENC}, {"roughness-levels", required_argument, 0, O_LEVELS},
		{"samples", required_argument, 0, O_SAMPLES}, {"reduction", required_argument, 0, O_RED},
		{"max-memory", required_argument, 0, O_MAXMEM}, {0}};
	const char *output = NULL, *base = NULL, *metal = NULL, *rough = NULL, *diff = NULL, *spec = NULL, *gloss = NULL;
	struct pbr_inputs in = {PBR_METALLIC, PBR_ENC_AUTO, 0, NULL, NULL, NULL};
	struct reduction red = {REDUCE_MEAN, 45 * M_PI / 180};
	struct pbr_params p;
	struct curves basis;
	struct afs_writer w;
	int c, levels = 16, samples = 90;
	double max_bytes = 8.0 * (1 << 30);
	float *weights;
	char err[512];

	args_init(argc, argv);
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_BASE: base = optarg; break;
		case O_METAL: metal = optarg; break;
		case O_ROUGH: rough = optarg; break;
		case O_DIFF: diff = optarg; break;
		case O_SPEC: spec = optarg; break;
		case O_GLOSS: gloss = optarg; break;
		case O_ENC:
			if (!strcmp(optarg, "auto"))
				in.encoding = PBR_ENC_AUTO;
			else if (!strcmp(optarg, "srgb"))
				in.encoding = PBR_ENC_SRGB;
			else if (!strcmp(optarg, "linear"))
				in.encoding = PBR_ENC_LINEAR;
			else
				usage_die("--color-encoding: '%s' is not auto, srgb or linear", optarg);
			break;
		case O_LEVELS: levels = (int)parse_long(optarg, 2, 64, "--roughness-levels"); break;
		case O_SAMPLES: samples = (int)parse_long(optarg, 2, 4096, "--samples"); break;
		case O_RED:
			if (reduction_parse(optarg, &red) < 0)
				usage_die("--reduction: '%s' is not mean:DEG or slice:DEG with DEG in [0, 90)", optarg);
			break;
		case O_MAXMEM: max_bytes = parse_gib(optarg, "--max-memory"); break;
		default: args_common(c, &output);
		}
	}
	if (optind < argc)
		usage_die("unexpected argument '%s': the maps are given by options", argv[optind]);
	if (base || metal) {
		if (diff || spec || gloss)
			usage_die("--base-color and --metallic (metallic/roughness) or --diffuse, --specular and "
			          "--glossiness or --roughness (specular/glossiness), not both");
		if (!base || !metal || !rough)
			usage_die("the metallic/roughness convention needs --base-color, --metallic and --roughness "
			          "(a file or a constant each)");
		in.colour = base, in.second = metal, in.rough = rough;
	} else {
		if (!diff || !spec || !!gloss == !!rough)
			usage_die("give --base-color, --metallic and --roughness, or --diffuse, --specular and one of "
			          "--glossiness, --roughness (a file or a constant each)");
		in.convention = PBR_SPECULAR, in.gloss = !!gloss;
		in.colour = diff, in.second = spec, in.rough = gloss ? gloss : rough;
	}
	if (pbr_params_read(&in, &p, err, sizeof err) < 0)
		die("%s", err);
	if (pbr_svbrdf(&p, levels, &red, samples, max_bytes, in.colour, &basis, &weights, err, sizeof err) < 0)
		die("%s", err);
	afs_open_output(&w, output);
	svbrdf_write(&w, &basis, p.h, p.w, weights, argc, argv, NULL);
	afs_close_output(&w);
	if (p.clamped)
		warn("%ld pixels had roughness below %g, the least the theta_h cells resolve: raised to it", p.clamped,
		     PBR_MIN_ROUGHNESS);
	return EXIT_OK;
}
