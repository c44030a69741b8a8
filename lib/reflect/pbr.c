/* pbr.c: see pbr.h; the formulas are in formats/svbrdf.md (Parametric maps). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "icc_decode.h"
#include "image_io.h"
#include "pbr.h"
#include "util.h"

/* One input: a map read a band of rows at a time, or a constant broadcast to the
 * maps' size. */
struct pbr_map {
	const char *name;
	int w, h, nch, constant, floating;
	/* the one channel a scalar map is read from (a packed map's, glTF's roughness
	 * in G, say), or -1: every channel, which must then be equal */
	int chan;
	struct image_in *im;
	float k[3];
	/* glTF's factor, multiplied into the decoded values */
	float factor[3];
	/* a colour map's embedded profile, when it is neither sRGB nor linear */
	struct icc_decode *icc;
};

static int parse_constant(const char *s, float k[3], int *n)
{
	char *end;
	int i;
	for (i = 0; i < 3; i++) {
		double v = strtod(s, &end);
		if (end == s)
			return -1;
		k[i] = (float)v;
		if (!*end)
			break;
		if (*end != ',' || i == 2)
			return -1;
		s = end + 1;
	}
	*n = i + 1;
	if (*n == 2)
		return -1;
	if (*n == 1)
		k[1] = k[2] = k[0];
	return 0;
}

/* The channel a scalar map names with a suffix ":r", ":g", ":b" or ":a" (cut from
 * name), or -1. */
static const char channel_letter[] = "rgba";

static int channel_suffix(char *name)
{
	size_t n = strlen(name);
	const char *c = n > 2 && name[n - 2] == ':' ? strchr(channel_letter, name[n - 1]) : NULL;
	if (!c || !name[n - 1])
		return -1;
	name[n - 2] = 0;
	return (int)(c - channel_letter);
}

/* scalar: the map holds one number a pixel (metallic, roughness, glossiness), so it
 * may name one channel of a packed map. */
static struct pbr_map *map_open(const struct pbr_inputs *in, int k, int scalar, char *err, size_t errlen)
{
	const char *arg = k == 0 ? in->colour : k == 1 ? in->second : in->rough;
	struct pbr_map *m = xcalloc(1, sizeof *m);
	char *file = xstrdup(arg);
	int n;
	m->name = arg;
	for (n = 0; n < 3; n++)
		m->factor[n] = in->factored ? in->factor[k][n] : 1;
	m->chan = scalar ? channel_suffix(file) : -1;
	if (parse_constant(file, m->k, &n) == 0) {
		if (m->chan >= 0) {
			snprintf(err, errlen, "%s: a constant has no channels to pick from", arg);
			goto fail;
		}
		m->constant = 1, m->nch = n, m->w = m->h = 1, m->floating = 1;
		free(file);
		return m;
	}
	if (!(m->im = in->bytes[k] ? image_in_open_mem(in->bytes[k], in->len[k], in->ext[k], &m->w, &m->h, &m->nch,
	                                              &m->floating, err, errlen)
	                           : image_in_open(file, &m->w, &m->h, &m->nch, &m->floating, err, errlen))) {
		char why[384];
		snprintf(why, sizeof why, "%s", err);
		snprintf(err, errlen, "%s: %s", arg, why);
		goto fail;
	}
	/* grey and alpha (PNG's LA) holds its alpha second */
	if (m->chan == 3 && m->nch == 2)
		m->chan = 1;
	else if (m->chan >= m->nch || (m->chan > 0 && m->nch == 2)) {
		snprintf(err, errlen, "%s: the map has %d channel%s, so no '%c' to read", arg, m->nch,
		         m->nch == 1 ? "" : "s", channel_letter[m->chan]);
		goto fail;
	}
	free(file);
	return m;
fail:
	image_in_close(m->im);
	free(file);
	free(m);
	return NULL;
}

static void map_close(struct pbr_map *m)
{
	if (m) {
		image_in_close(m->im);
		icc_decode_free(m->icc);
	}
	free(m);
}

/* A colour map's value, decoded; or a scalar map's, which must be grey. px is the
 * pixel's channels (NULL for a constant), dec its colour through the map's profile
 * (NULL without one); (x, y) its place for messages. */
static int map_value(const struct pbr_map *m, const float *px, const float *dec, int x, int y, int colour,
                     int srgb, float v[3], char *err, size_t errlen)
{
	int c, n = colour ? 3 : 1;
	for (c = 0; c < 3; c++) {
		float q = px ? px[m->chan >= 0 ? m->chan : m->nch >= 3 ? c : 0] : m->k[c];
		if (!isfinite(q) || q < 0 || q > 1) {
			snprintf(err, errlen, "%s: value %g at pixel (%d, %d) is outside [0, 1]", m->name, q, x, y);
			return -1;
		}
		v[c] = q;
	}
	if (!colour && (v[1] != v[0] || v[2] != v[0])) {
		snprintf(err, errlen, "%s: pixel (%d, %d) is coloured (%g, %g, %g); a scalar map must be grey (or name one "
		         "channel: %s:g)", m->name, x, y, v[0], v[1], v[2], m->name);
		return -1;
	}
	for (c = 0; c < n && dec; c++)
		v[c] = dec[c];
	for (c = 0; c < n && srgb && !dec; c++)
		v[c] = (float)srgb_decode(v[c]);
	for (c = 0; c < 3; c++)
		v[c] *= m->factor[c];
	return 0;
}

int pbr_maps_open(const struct pbr_inputs *in, struct pbr_maps *mp, char *err, size_t errlen)
{
	const char *arg[3] = {in->colour, in->second, in->rough};
	int k, w = 1, h = 1;
	memset(mp, 0, sizeof *mp);
	mp->in = in;
	for (k = 0; k < 3; k++)
		if (!(mp->m[k] = map_open(in, k, k == 2 || (k == 1 && in->convention == PBR_METALLIC), err, errlen)))
			goto fail;
	for (k = 0; k < 3; k++)
		if (!mp->m[k]->constant) {
			if (w * h > 1 && (mp->m[k]->w != w || mp->m[k]->h != h)) {
				snprintf(err, errlen, "%s: %d x %d pixels, but the other maps have %d x %d", arg[k], mp->m[k]->w,
				         mp->m[k]->h, w, h);
				goto fail;
			}
			w = mp->m[k]->w, h = mp->m[k]->h;
		}
	mp->w = w, mp->h = h;
	/* colour maps stored as integers are sRGB-encoded unless their profile or the
	 * user says otherwise */
	for (k = 0; k < 2; k++) {
		struct pbr_map *m = mp->m[k];
		mp->srgb[k] = in->encoding == PBR_ENC_SRGB || (in->encoding == PBR_ENC_AUTO && !m->floating);
		if (in->encoding == PBR_ENC_AUTO && m->im && (k == 0 || in->convention == PBR_SPECULAR)) {
			size_t len;
			unsigned char *icc = image_in_icc(m->im, &len);
			int kind;
			char why[256];
			float chroma[8];
			if (icc) {
				m->icc = icc_decode_open(icc, len, m->nch, &kind, mp->profile[k], sizeof mp->profile[k], why,
				                         sizeof why);
				free(icc);
			} else if (m->floating && m->nch >= 3 && image_in_chromaticities(m->im, chroma)) {
				/* linear, on its own primaries (ACEScg's, say) */
				m->icc = icc_decode_chroma(chroma, &kind, mp->profile[k], sizeof mp->profile[k], why, sizeof why);
			} else {
				continue;
			}
			if (!m->icc) {
				snprintf(err, errlen, "%s: %s", arg[k], why);
				goto fail;
			}
			if (kind != ICC_OTHER)
				icc_decode_free(m->icc), m->icc = NULL;
			mp->srgb[k] = kind == ICC_SRGB;
		}
	}
	return 0;
fail:
	pbr_maps_close(mp);
	return -1;
}

void pbr_maps_close(struct pbr_maps *mp)
{
	for (int k = 0; k < 3; k++)
		map_close(mp->m[k]), mp->m[k] = NULL;
}

int pbr_params_read(struct pbr_maps *mp, int x0, int y0, int w, int h, struct pbr_params *p, char *err,
                    size_t errlen)
{
	const struct pbr_inputs *in = mp->in;
	float *band[3] = {NULL, NULL, NULL}, *dec[2] = {NULL, NULL};
	int k, y, b, rc = -1;
	memset(p, 0, sizeof *p);
	p->w = w, p->h = h;
	p->kd = xmalloc(3 * (size_t)w * h * sizeof *p->kd);
	p->f0 = xmalloc(3 * (size_t)w * h * sizeof *p->f0);
	p->r = xmalloc((size_t)w * h * sizeof *p->r);
	for (k = 0; k < 3; k++)
		if (!mp->m[k]->constant)
			band[k] = xmalloc((size_t)PBR_BAND * mp->w * mp->m[k]->nch * sizeof **band);
	for (k = 0; k < 2; k++)
		if (mp->m[k]->icc)
			dec[k] = xmalloc(3 * (size_t)w * sizeof **dec);
	for (b = y0; b < y0 + h; b += PBR_BAND) {
		int e = b + PBR_BAND < y0 + h ? b + PBR_BAND : y0 + h;
		for (k = 0; k < 3; k++)
			if (band[k] && image_in_rows(mp->m[k]->im, b, e, band[k], err, errlen) < 0) {
				char why[384];
				snprintf(why, sizeof why, "%s", err);
				snprintf(err, errlen, "%s: %s", mp->m[k]->name, why);
				goto out;
			}
		for (y = b; y < e; y++) {
			/* a row of the window through its map's profile; the stored values
			 * are checked pixel by pixel below, before any is used, and lcms2
			 * meets only values in [0, 1] (a NaN could index a profile's tables) */
			for (k = 0; k < 2; k++)
				if (dec[k]) {
					const struct pbr_map *m = mp->m[k];
					const float *row = band[k] + ((size_t)(y - b) * mp->w + x0) * m->nch;
					for (int x = 0; x < w; x++)
						for (int c = 0; c < 3; c++) {
							float q = row[(size_t)x * m->nch + (m->nch >= 3 ? c : 0)];
							dec[k][3 * x + c] = q >= 0 && q <= 1 ? q : 0;
						}
					p->outside[k] += icc_decode_apply(m->icc, dec[k], (size_t)w);
				}
			for (int x = x0; x < x0 + w; x++) {
				size_t i = (size_t)(y - y0) * w + (x - x0);
				float v[3][3];
				const float *px[3], *dx[2];
				int c;
				for (k = 0; k < 3; k++)
					px[k] = band[k] ? band[k] + ((size_t)(y - b) * mp->w + x) * mp->m[k]->nch : NULL;
				for (k = 0; k < 2; k++)
					dx[k] = dec[k] ? dec[k] + 3 * (size_t)(x - x0) : NULL;
				if (map_value(mp->m[0], px[0], dx[0], x, y, 1, mp->srgb[0], v[0], err, errlen) < 0 ||
				    map_value(mp->m[1], px[1], dx[1], x, y, in->convention == PBR_SPECULAR,
				              in->convention == PBR_SPECULAR && mp->srgb[1], v[1], err, errlen) < 0 ||
				    map_value(mp->m[2], px[2], NULL, x, y, 0, 0, v[2], err, errlen) < 0)
					goto out;
				for (c = 0; c < 3; c++) {
					if (in->convention == PBR_METALLIC) {
						/* dielectrics reflect 4% at normal incidence; metals their colour */
						p->kd[3 * i + c] = v[0][c] * (1 - v[1][0]);
						p->f0[3 * i + c] = 0.04f * (1 - v[1][0]) + v[0][c] * v[1][0];
					} else {
						p->kd[3 * i + c] = v[0][c];
						p->f0[3 * i + c] = v[1][c];
					}
				}
				p->r[i] = in->gloss ? 1 - v[2][0] : v[2][0];
				if (p->r[i] < PBR_MIN_ROUGHNESS)
					p->r[i] = (float)PBR_MIN_ROUGHNESS, p->clamped++;
			}
		}
	}
	rc = 0;
out:
	for (k = 0; k < 3; k++)
		free(band[k]);
	for (k = 0; k < 2; k++)
		free(dec[k]);
	if (rc < 0)
		pbr_params_free(p);
	return rc;
}

void pbr_params_free(struct pbr_params *p)
{
	free(p->kd);
	free(p->f0);
	free(p->r);
	p->kd = p->f0 = p->r = NULL;
}

/* Adds r to the sorted set s of at most cap distinct values; 1 when it is full and
 * r is new (there are more than cap). */
static int distinct_add(double *s, int *n, int cap, double r)
{
	int lo = 0, hi = *n;
	while (lo < hi) {
		int mid = (lo + hi) / 2;
		if (s[mid] < r)
			lo = mid + 1;
		else
			hi = mid;
	}
	if (lo < *n && s[lo] == r)
		return 0;
	if (*n == cap)
		return 1;
	memmove(s + lo + 1, s + lo, (size_t)(*n - lo) * sizeof *s);
	s[lo] = r;
	(*n)++;
	return 0;
}

/* Every band of the whole maps in turn, handed to fn; pass (0 or 1) of two
 * places the progress. */
static int each_band(struct pbr_maps *mp, int pass, void (*fn)(const struct pbr_params *, void *), void *ctx,
                     char *err, size_t errlen)
{
	for (int y = 0; y < mp->h; y += PBR_BAND) {
		struct pbr_params p;
		int e = y + PBR_BAND < mp->h ? y + PBR_BAND : mp->h;
		if (pbr_params_read(mp, 0, y, mp->w, e - y, &p, err, errlen) < 0)
			return -1;
		fn(&p, ctx);
		pbr_params_free(&p);
		progress("reading the maps", pass * mp->h + e, 2.0 * mp->h);
	}
	return 0;
}

struct nodes_scan {
	double lo, hi, *node;
	int k, levels, more;
};

static void nodes_band(const struct pbr_params *p, void *v)
{
	struct nodes_scan *s = v;
	for (size_t i = 0; i < (size_t)p->w * p->h; i++) {
		s->lo = fmin(s->lo, p->r[i]), s->hi = fmax(s->hi, p->r[i]);
		if (!s->more)
			s->more = distinct_add(s->node, &s->k, s->levels, p->r[i]);
	}
}

/* The roughness nodes: the distinct values when there are few enough, else levels
 * nodes over the range, r0 + (r1 - r0) (j / (levels - 1))^2.5. One pass over the
 * maps. */
static int roughness_nodes(struct pbr_maps *mp, int levels, double *node, char *err, size_t errlen)
{
	struct nodes_scan s = {INFINITY, -INFINITY, node, 0, levels, 0};
	if (each_band(mp, 0, nodes_band, &s, err, errlen) < 0)
		return -1;
	if (s.more) {
		s.k = levels;
		/* denser at low roughness, where the lobe changes fastest: the power
		 * 2.5 gave the smallest largest error over dielectric and metal ramps */
		for (int j = 0; j < s.k; j++)
			node[j] = s.lo + (s.hi - s.lo) * pow((double)j / (s.k - 1), 2.5);
		node[s.k - 1] = s.hi;
	}
	return s.k;
}

/* The node interval holding r and the share of the upper node. */
static int node_of(const double *node, int k, double r, double *t)
{
	int lo = 0, hi = k - 1;
	if (k == 1 || r <= node[0]) {
		*t = 0;
		return 0;
	}
	while (hi - lo > 1) {
		int mid = (lo + hi) / 2;
		if (node[mid] <= r)
			lo = mid;
		else
			hi = mid;
	}
	*t = fmin(1, (r - node[lo]) / (node[hi] - node[lo]));
	return lo;
}

static int curve(const struct brdf *b, const struct reduction *red, const struct afs_axis *th, double *rho, char *err,
                 size_t errlen)
{
	int bad;
	if (rho_from_brdf(b, red, th, rho, &bad) < 0) {
		snprintf(err, errlen, "no configuration above the horizon at theta_h sample %d", bad);
		return -1;
	}
	return 0;
}

/* A pixel's weights before scaling: M values, black last (left 0 here). */
static void pixel_raw(const struct pbr_params *p, size_t i, const double *node, int K, int M, double *q)
{
	double t;
	int lo = node_of(node, K, p->r[i], &t), hi = lo + (K > 1), c;
	memset(q, 0, (size_t)M * sizeof *q);
	for (c = 0; c < 3; c++) {
		q[c] = p->kd[3 * i + c];
		q[3 + 4 * lo + c] += p->f0[3 * i + c] * (1 - t);
		q[3 + 4 * hi + c] += p->f0[3 * i + c] * t;
	}
	q[3 + 4 * lo + 3] += 1 - t;
	q[3 + 4 * hi + 3] += t;
}

/* The basis's labels, the order of pixel_raw's materials. */
static void material_label(const struct pbr_basis *b, int j, char *s, size_t n)
{
	static const char *rgb[3] = {"R", "G", "B"};
	if (j < 3)
		snprintf(s, n, "diffuse-%s", rgb[j]);
	else if (j == b->M - 1)
		snprintf(s, n, "black");
	else if ((j - 3) % 4 < 3)
		snprintf(s, n, "specular-%s-r%.4f", rgb[(j - 3) % 4], b->node[(j - 3) / 4]);
	else
		snprintf(s, n, "fresnel-r%.4f", b->node[(j - 3) / 4]);
}

struct scale_scan {
	struct pbr_basis *b;
	double least;
};

static void scale_band(const struct pbr_params *p, void *v)
{
	struct scale_scan *s = v;
	struct pbr_basis *b = s->b;
	for (size_t i = 0; i < (size_t)p->w * p->h; i++) {
		double q[3 + 4 * PBR_MAX_LEVELS + 1], sum = 0;
		pixel_raw(p, i, b->node, b->K, b->M, q);
		for (int j = 0; j < b->M - 1; j++)
			b->keep[j] |= q[j] > 0, sum += q[j];
		b->S = fmax(b->S, sum);
		s->least = fmin(s->least, sum);
	}
}

/* Every material's curve on the theta_h axis into rho (M x nsamples x 3): diffuse
 * R G B, then per node specular R G B and Fresnel, then black (zero) */
static int basis_curves(const struct pbr_basis *b, const struct reduction *red, const struct afs_axis *ax,
                        double *rho, char *err, size_t errlen)
{
	int nsamples = (int)ax->count, rc = -1;
	double *one = xmalloc((size_t)nsamples * 3 * sizeof *one), *zero = xmalloc((size_t)nsamples * 3 * sizeof *zero);
	struct brdf br;
	memset(&br, 0, sizeof br);
	br.model = BRDF_LAMBERT, br.kd[0] = br.kd[1] = br.kd[2] = 1;
	if (curve(&br, red, ax, one, err, errlen) < 0)
		goto out;
	for (int c = 0; c < 3; c++)
		for (int j = 0; j < nsamples; j++)
			rho[((size_t)c * nsamples + j) * 3 + c] = one[3 * j + c];
	for (int k = 0; k < b->K; k++) {
		/* rho = kd / pi + f0 (C1 - C0) + C0, C1 and C0 the specular curves at f0 = 1, 0 */
		memset(&br, 0, sizeof br);
		br.model = BRDF_GGX, br.fresnel = FRESNEL_SCHLICK, br.alpha = b->node[k] * b->node[k];
		if (curve(&br, red, ax, zero, err, errlen) < 0)
			goto out;
		br.f0[0] = br.f0[1] = br.f0[2] = 1;
		if (curve(&br, red, ax, one, err, errlen) < 0)
			goto out;
		for (int j = 0; j < nsamples; j++) {
			for (int c = 0; c < 3; c++)
				rho[((size_t)(3 + 4 * k + c) * nsamples + j) * 3 + c] = one[3 * j + c] - zero[3 * j + c];
			for (int c = 0; c < 3; c++)
				rho[((size_t)(3 + 4 * k + 3) * nsamples + j) * 3 + c] = zero[3 * j + c];
		}
		progress("reducing roughness nodes", k + 1, b->K);
	}
	progress_end();
	rc = 0;
out:
	free(one), free(zero);
	return rc;
}

/* The basis stream's frame: the used materials' curves, scaled by S so that the
 * weights sum to 1, with the scale, the exact nodes, the reduction and the maps'
 * size in its meta */
static void basis_frame(const struct pbr_maps *mp, const struct pbr_basis *b, const struct reduction *red,
                        int nsamples, const double *rho, struct curves *basis)
{
	static const char *rgb[3] = {"R", "G", "B"};
	char **label = xmalloc((size_t)b->used * sizeof *label), redname[64], *nodes;
	struct afs_frame f;
	int j, k;
	basis->rho = xmalloc((size_t)b->used * nsamples * 3 * sizeof *basis->rho);
	for (j = 0, k = 0; j < b->M; j++) {
		char lname[64];
		if (!b->keep[j])
			continue;
		material_label(b, j, lname, sizeof lname);
		label[k] = xstrdup(lname);
		for (size_t e = 0; e < (size_t)nsamples * 3; e++)
			basis->rho[(size_t)k * nsamples * 3 + e] = b->S * rho[(size_t)j * nsamples * 3 + e];
		k++;
	}
	afs_frame_init(&f, "rho", AFS_F64);
	afs_axis_labels(afs_add_axis(&f, "material", b->used), label);
	afs_axis_sampling(afs_add_axis(&f, "theta_h", nsamples), AFS_MIDPOINT, 0, M_PI / 2);
	afs_axis_labels(afs_add_axis(&f, "channel", 3), (char **)rgb);
	afs_meta_setf(&f, "scale", "%.17g", b->S);
	/* the nodes exactly (the labels round them), for tiles that reuse the basis */
	nodes = xmalloc((size_t)b->K * 32 + 1);
	for (k = 0, *nodes = 0; k < b->K; k++)
		sprintf(nodes + strlen(nodes), "%s%.17g", k ? "," : "", b->node[k]);
	afs_meta_set(&f, "nodes", nodes);
	free(nodes);
	reduction_format(red, redname, sizeof redname);
	afs_meta_set(&f, "reduction", redname);
	/* the size of the maps, for a tile job to cut them */
	afs_meta_setf(&f, "size", "%d,%d", mp->w, mp->h);
	basis->f = f;
	basis->n = b->used, basis->nh = nsamples;
	for (k = 0; k < b->used; k++)
		free(label[k]);
	free(label);
}

int pbr_basis_scan(struct pbr_maps *mp, int levels, const struct reduction *red, int nsamples, struct pbr_basis *b,
                   struct curves *basis, char *err, size_t errlen)
{
	int K, M, j, rc;
	double *rho;
	struct afs_frame axes;
	struct scale_scan sc;
	memset(b, 0, sizeof *b);
	if ((K = roughness_nodes(mp, levels, b->node, err, errlen)) < 0)
		return -1;
	/* diffuse R G B, then per node specular R G B and Fresnel, then black */
	M = 3 + 4 * K + 1;
	b->K = K, b->M = M;
	/* the second pass finds the scale and the materials used; black is used where
	 * a pixel's raw sum is below the largest, S */
	sc = (struct scale_scan){b, INFINITY};
	if (each_band(mp, 1, scale_band, &sc, err, errlen) < 0)
		return -1;
	progress_end();
	b->keep[M - 1] = sc.least < b->S;
	for (j = 0; j < M; j++)
		b->used += b->keep[j];
	/* the theta_h axis the curves are sampled on */
	afs_frame_init(&axes, "rho", AFS_F64);
	afs_axis_sampling(afs_add_axis(&axes, "theta_h", nsamples), AFS_MIDPOINT, 0, M_PI / 2);
	rho = xcalloc((size_t)M * nsamples * 3, sizeof *rho);
	if ((rc = basis_curves(b, red, &axes.axis[0], rho, err, errlen)) == 0)
		basis_frame(mp, b, red, nsamples, rho, basis);
	afs_frame_free(&axes);
	free(rho);
	return rc;
}

int pbr_basis_from_curves(const struct curves *basis, struct pbr_basis *b, char *err, size_t errlen)
{
	const char *sc = afs_meta_get(&basis->f, "scale"), *nd = afs_meta_get(&basis->f, "nodes");
	char *end;
	int j, k;
	memset(b, 0, sizeof *b);
	if (!sc || !nd || !basis->f.axis[0].labels) {
		snprintf(err, errlen, "not a basis pbr-svbrdf wrote: no meta scale and nodes, or no material names");
		return -1;
	}
	b->S = strtod(sc, &end);
	if (*end || !(b->S > 0)) {
		snprintf(err, errlen, "meta scale '%s' is not a positive number", sc);
		return -1;
	}
	for (;;) {
		if (b->K == PBR_MAX_LEVELS) {
			snprintf(err, errlen, "meta nodes holds more than %d roughness nodes", PBR_MAX_LEVELS);
			return -1;
		}
		b->node[b->K] = strtod(nd, &end);
		if (end == nd || (b->K && !(b->node[b->K] > b->node[b->K - 1]))) {
			snprintf(err, errlen, "meta nodes is not increasing numbers separated by commas");
			return -1;
		}
		b->K++;
		if (!*end)
			break;
		if (*end != ',') {
			snprintf(err, errlen, "meta nodes is not increasing numbers separated by commas");
			return -1;
		}
		nd = end + 1;
	}
	b->M = 3 + 4 * b->K + 1;
	/* the labels name the materials kept, in pixel_raw's order */
	for (j = 0, k = 0; j < b->M && k < basis->n; j++) {
		char lname[64];
		material_label(b, j, lname, sizeof lname);
		if (!strcmp(lname, basis->f.axis[0].labels[k]))
			b->keep[j] = 1, k++;
	}
	if (k < basis->n) {
		snprintf(err, errlen, "material '%s' is not one of the basis the nodes give", basis->f.axis[0].labels[k]);
		return -1;
	}
	b->used = basis->n;
	return 0;
}

int pbr_weights(const struct pbr_basis *b, const struct pbr_params *p, int x0, int y0, float *w, char *err,
                size_t errlen)
{
	size_t n = (size_t)p->w * p->h, i;
	int j, k, M = b->M;
	for (i = 0; i < n; i++) {
		double q[3 + 4 * PBR_MAX_LEVELS + 1], sum = 0;
		if (p->r[i] < b->node[0] || p->r[i] > b->node[b->K - 1]) {
			snprintf(err, errlen, "pixel (%d, %d) has roughness %.9g, outside the basis's nodes %.9g to %.9g: the "
			         "basis was made from other maps", x0 + (int)(i % (size_t)p->w), y0 + (int)(i / (size_t)p->w),
			         p->r[i], b->node[0], b->node[b->K - 1]);
			return -1;
		}
		pixel_raw(p, i, b->node, b->K, M, q);
		for (j = 0; j < M - 1; j++)
			sum += q[j];
		q[M - 1] = b->S - sum;
		if (q[M - 1] < -1e-6 * b->S) {
			snprintf(err, errlen, "pixel (%d, %d) reflects more than the basis's scale allows (raw sum %.9g above "
			         "%.9g): the basis was made from other maps", x0 + (int)(i % (size_t)p->w),
			         y0 + (int)(i / (size_t)p->w), sum, b->S);
			return -1;
		}
		q[M - 1] = fmax(0, q[M - 1]);
		for (j = 0, k = 0; j < M; j++) {
			if (!b->keep[j] && q[j] != 0) {
				char lname[64];
				material_label(b, j, lname, sizeof lname);
				snprintf(err, errlen, "pixel (%d, %d) needs material %s (weight %g), which the basis lacks: it "
				         "was made from other maps", x0 + (int)(i % (size_t)p->w), y0 + (int)(i / (size_t)p->w),
				         lname, q[j] / b->S);
				return -1;
			}
			if (b->keep[j])
				w[i * b->used + k++] = (float)(q[j] / b->S);
		}
	}
	return 0;
}
