/* pbr-svbrdf: an svBRDF from PBR texture maps.
 *
 * Parametric texture maps (base colour, metallic, roughness; or diffuse, specular,
 * glossiness) as an svBRDF whose pixels are rho-sample's GGX. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "afs_io.h"
#include "args.h"
#include "pbr.h"
#include "pbr_find.h"
#include "svbrdf_reduce.h"
#include "svbrdf_tile.h"
#include "util.h"

/* the message of a library call that failed */
static char emsg[1024];

enum { O_BASE = 256, O_METAL, O_ROUGH, O_DIFF, O_SPEC, O_GLOSS, O_ENC, O_LEVELS, O_SAMPLES, O_RED, O_MAXMEM, O_REGION, O_HALO, O_BASIS, O_BASISONLY, O_MAPS, O_MATERIAL, O_LIST, O_CIMAGE };

struct ps_opts {
	const char *output, *basisfile, *region, *maps, *material;
	const char *role[PBR_R_COUNT];
	struct pbr_inputs in;
	struct pbr_found found;
	struct reduction red;
	int levels, samples, halo, basis_only, list, cluster_image;
	double max_bytes;
};

/* The maps' roles from the options, or found in --maps (a folder or a glTF); with
 * --list-maps, what was found is listed and the program ends. */
static void ps_find(struct ps_opts *o)
{
	char err[512];
	if (o->material && !o->maps)
		usage_die("--material picks a material of --maps FILE.gltf");
	if (o->list && !o->maps)
		usage_die("--list-maps lists what --maps finds");
	if (!o->maps)
		return;
	if (pbr_find(o->maps, o->material, o->role, &o->found, err, sizeof err) < 0)
		die("%s", err);
	pbr_found_apply(&o->found, o->role);
	if (o->list) {
		for (int r = 0; r < PBR_R_COUNT; r++)
			if (o->found.role[r] && o->role[r] == o->found.role[r])
				printf("%s\t%s\t%s\n", pbr_role_name[r], o->found.role[r], o->found.how[r]);
		fshut(stdout, "<stdout>");
		exit(EXIT_OK);
	}
}

/* One convention's maps, whole: metallic/roughness or specular/glossiness. */
static void ps_convention(struct ps_opts *o)
{
	const char *base = o->role[PBR_R_BASE], *metal = o->role[PBR_R_METAL], *rough = o->role[PBR_R_ROUGH];
	const char *diff = o->role[PBR_R_DIFFUSE], *spec = o->role[PBR_R_SPECULAR], *gloss = o->role[PBR_R_GLOSS];
	if (!!gloss == !!rough)
		usage_die("give one of --roughness, --glossiness (a file, a file's channel or a constant)");
	o->in.gloss = !!gloss, o->in.rough = gloss ? gloss : rough;
	if (base || metal) {
		if (diff || spec)
			usage_die("--base-color and --metallic (metallic/roughness) or --diffuse and --specular "
			          "(specular/glossiness), not both");
		if (!base || !metal)
			usage_die("the metallic/roughness convention needs --base-color and --metallic (a file or a "
			          "constant each)");
		o->in.colour = base, o->in.second = metal;
	} else {
		if (!diff || !spec)
			usage_die("give --base-color and --metallic, or --diffuse and --specular (a file or a constant "
			          "each), and one of --roughness, --glossiness");
		o->in.convention = PBR_SPECULAR;
		o->in.colour = diff, o->in.second = spec;
	}
	if (o->basis_only && (o->basisfile || o->region))
		usage_die("--basis-only writes the basis of the whole maps: not with --basis or --region");
	if (o->halo && !o->region)
		usage_die("--halo needs --region");
	if (o->cluster_image && (o->basis_only || o->region))
		usage_die("--cluster-image is of the whole maps: not with --basis-only or --region");
}

static void ps_options(int argc, char **argv, struct ps_opts *o)
{
	static const struct option longopts[] = {
		COMMON_LONGOPTS, {"base-color", required_argument, 0, O_BASE}, {"metallic", required_argument, 0, O_METAL},
		{"roughness", required_argument, 0, O_ROUGH}, {"diffuse", required_argument, 0, O_DIFF},
		{"specular", required_argument, 0, O_SPEC}, {"glossiness", required_argument, 0, O_GLOSS},
		{"color-encoding", required_argument, 0, O_ENC}, {"roughness-levels", required_argument, 0, O_LEVELS},
		{"samples", required_argument, 0, O_SAMPLES}, {"reduction", required_argument, 0, O_RED},
		{"max-memory", required_argument, 0, O_MAXMEM}, {"region", required_argument, 0, O_REGION},
		{"halo", required_argument, 0, O_HALO}, {"basis", required_argument, 0, O_BASIS},
		{"basis-only", no_argument, 0, O_BASISONLY}, {"maps", required_argument, 0, O_MAPS},
		{"material", required_argument, 0, O_MATERIAL}, {"list-maps", no_argument, 0, O_LIST},
		{"cluster-image", no_argument, 0, O_CIMAGE}, {0}};
	int c;
	*o = (struct ps_opts){.in = {.convention = PBR_METALLIC, .encoding = PBR_ENC_AUTO},
	                      .red = {REDUCE_MEAN, 45 * M_PI / 180}, .levels = 16, .samples = 90,
	                      .max_bytes = 8.0 * (1 << 30)};
	while ((c = getopt_long(argc, argv, COMMON_SHORTOPTS, longopts, NULL)) != -1) {
		switch (c) {
		case O_BASE: o->role[PBR_R_BASE] = optarg; break;
		case O_METAL: o->role[PBR_R_METAL] = optarg; break;
		case O_ROUGH: o->role[PBR_R_ROUGH] = optarg; break;
		case O_DIFF: o->role[PBR_R_DIFFUSE] = optarg; break;
		case O_SPEC: o->role[PBR_R_SPECULAR] = optarg; break;
		case O_GLOSS: o->role[PBR_R_GLOSS] = optarg; break;
		case O_MAPS: o->maps = optarg; break;
		case O_MATERIAL: o->material = optarg; break;
		case O_LIST: o->list = 1; break;
		case O_CIMAGE: o->cluster_image = 1; break;
		case O_ENC:
			if (!strcmp(optarg, "auto"))
				o->in.encoding = PBR_ENC_AUTO;
			else if (!strcmp(optarg, "srgb"))
				o->in.encoding = PBR_ENC_SRGB;
			else if (!strcmp(optarg, "linear"))
				o->in.encoding = PBR_ENC_LINEAR;
			else
				usage_die("--color-encoding: '%s' is not auto, srgb or linear", optarg);
			break;
		case O_LEVELS: o->levels = (int)parse_long(optarg, 2, 64, "--roughness-levels"); break;
		case O_SAMPLES: o->samples = (int)parse_long(optarg, 2, 4096, "--samples"); break;
		case O_RED:
			if (reduction_parse(optarg, &o->red) < 0)
				usage_die("--reduction: '%s' is not mean:DEG or slice:DEG with DEG o->in [0, 90)", optarg);
			break;
		case O_MAXMEM: o->max_bytes = parse_gib(optarg, "--max-memory"); break;
		case O_REGION: o->region = optarg; break;
		case O_HALO: o->halo = (int)parse_long(optarg, 0, 1 << 20, "--halo"); break;
		case O_BASIS: o->basisfile = optarg; break;
		case O_BASISONLY: o->basis_only = 1; break;
		default: args_common(c, &o->output);
		}
	}
	if (optind < argc)
		usage_die("unexpected argument '%s': the maps are given by options", argv[optind]);
	ps_find(o);
	ps_convention(o);
	pbr_found_inputs(&o->found, &o->in);
}

/* --region X,Y,W,H (the pixels the tile owns) inside the maps. */
static struct rect ps_region(const char *region, int W, int H)
{
	char *end;
	long v[4];
	const char *q = region;
	for (int i = 0; i < 4; i++, q = end + 1) {
		v[i] = strtol(q, &end, 10);
		if (end == q || v[i] < 0 || v[i] > 1 << 30 || *end != (i < 3 ? ',' : 0))
			usage_die("--region X,Y,W,H: four whole numbers, not '%s'", region);
	}
	if (v[2] < 1 || v[3] < 1 || v[0] + v[2] > W || v[1] + v[3] > H)
		die("--region %s: not inside the maps' %d x %d pixels", region, W, H);
	return (struct rect){(int)v[0], (int)v[1], (int)v[2], (int)v[3]};
}

/* One basis for every tile of an image (from a file), or the whole maps'. */
static void ps_basis(const struct ps_opts *o, struct pbr_maps *mp, struct pbr_basis *pb, struct curves *basis)
{
	char err[512];
	if (o->basisfile) {
		struct afs_reader rb;
		afs_open_input(&rb, o->basisfile);
		if (curves_read(&rb, basis, emsg, sizeof emsg) < 0)
			die("%s", emsg);
		if (pbr_basis_from_curves(basis, pb, err, sizeof err) < 0)
			afs_die(&rb, "%s", err);
		if (basis->nh != o->samples)
			afs_die(&rb, "%d theta_h samples, but --samples is %d", basis->nh, o->samples);
	} else if (pbr_basis_scan(mp, o->levels, &o->red, o->samples, pb, basis, err, sizeof err) < 0) {
		die("%s", err);
	}
}

/* The weights a band of rows at a time: the weights of a map of any size are never
 * held. With rd (--cluster-image) each row goes to the reducer and what it completes
 * is written. Counts the pixels clamped or outside sRGB for the warnings. */
static void ps_weights(struct afs_writer *w, struct pbr_maps *mp, const struct pbr_basis *pb, const struct tile *t,
                       struct reducer *rd, long *clamped, long outside[2])
{
	char err[512];
	for (int y = t->win.y; y < t->win.y + t->win.h; y += PBR_BAND) {
		struct pbr_params p;
		int h = y + PBR_BAND < t->win.y + t->win.h ? PBR_BAND : t->win.y + t->win.h - y;
		size_t rowlen = (size_t)t->win.w * pb->used;
		float *wt = xmalloc(rowlen * h * sizeof *wt);
		if (pbr_params_read(mp, t->win.x, y, t->win.w, h, &p, err, sizeof err) < 0 ||
		    pbr_weights(pb, &p, t->win.x, y, wt, err, sizeof err) < 0)
			die("%s", err);
		if (!rd)
			eafs_write_raw(w, wt, rowlen * h);
		for (int j = 0; rd && j < h; j++)
			if (reducer_row(rd, y + j, wt + rowlen * j))
				eafs_write_raw(w, rd->out, (size_t)rd->rw * pb->used);
		*clamped += p.clamped, outside[0] += p.outside[0], outside[1] += p.outside[1];
		pbr_params_free(&p);
		free(wt);
		progress("writing weights", y + h - t->win.y, t->win.h);
	}
	progress_end();
}

int main(int argc, char **argv)
{
	struct ps_opts o;
	struct pbr_maps mp;
	struct pbr_basis pb;
	struct curves basis;
	struct afs_writer w;
	struct tile t;
	struct afs_frame meta;
	struct reducer rd;
	long clamped = 0, outside[2] = {0, 0};
	char err[512];

	args_init(argc, argv);
	ps_options(argc, argv, &o);
	if (pbr_maps_open(&o.in, &mp, err, sizeof err) < 0)
		die("%s", err);
	t.W = mp.w, t.H = mp.h;
	t.own = o.region ? ps_region(o.region, mp.w, mp.h) : (struct rect){0, 0, mp.w, mp.h};
	t.win = tile_window(t.own, o.halo, mp.w, mp.h);
	ps_basis(&o, &mp, &pb, &basis);
	/* a band of rows of every map and its weights */
	double need = (double)PBR_BAND * mp.w * (3 * 3 + 7) * 4 + (double)PBR_BAND * t.win.w * pb.used * 4;
	if (need > o.max_bytes)
		die("%s: bands of %d rows of %d pixels over %d basis materials need about %.3g GiB, above --max-memory %.3g GiB",
		    o.in.colour, PBR_BAND, mp.w, pb.used, need / (1 << 30), o.max_bytes / (1 << 30));
	afs_open_output(&w, o.output);
	if (o.basis_only) {
		if (curves_write(&w, &basis, argc, argv) < 0)
			afs_write_die(&w);
		afs_close_output(&w);
		if (o.maps && !quiet)
			pbr_found_say(&o.found, o.role, o.maps);
		return EXIT_OK;
	}
	t.basis = tile_basis_crc(&basis);
	afs_frame_init(&meta, "image", AFS_F32);
	if (o.region)
		tile_meta_set(&meta, &t);
	/* --cluster-image: the whole maps box-averaged to what the cluster method
	 * clusters (svbrdf_reduce.h) */
	if (o.cluster_image) {
		reducer_init(&rd, mp.w, mp.h, pb.used, reduce_factor(mp.w, mp.h));
		afs_meta_setf(&meta, "reduced", "%d", rd.S);
		afs_meta_setf(&meta, "reduced.image", "%d,%d", mp.w, mp.h);
	}
	if (svbrdf_write_head(&w, &basis, o.cluster_image ? rd.rh : t.win.h, o.cluster_image ? rd.rw : t.win.w, argc,
	                      argv, NULL, &meta) < 0)
		afs_write_die(&w);
	ps_weights(&w, &mp, &pb, &t, o.cluster_image ? &rd : NULL, &clamped, outside);
	if (o.cluster_image)
		reducer_free(&rd);
	pbr_maps_close(&mp);
	afs_close_output(&w);
	/* what was found, once it is all written: a refusal stays one line */
	if (o.maps && !quiet)
		pbr_found_say(&o.found, o.role, o.maps);
	pbr_found_free(&o.found);
	for (int k = 0; k < 2; k++)
		if (outside[k])
			warn("%ld pixels of %s lie outside sRGB's gamut in its profile '%s': clipped to it", outside[k],
			     k == 0 ? o.in.colour : o.in.second, mp.profile[k]);
	if (clamped)
		warn("%ld pixels had roughness below %g, the least the theta_h cells resolve: raised to it", clamped,
		     PBR_MIN_ROUGHNESS);
	return EXIT_OK;
}
