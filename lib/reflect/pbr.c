/* pbr.c: see pbr.h; the formulas are in formats/svbrdf.md (Parametric maps). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image_io.h"
#include "pbr.h"
#include "util.h"

/* One input: a map's pixels, or a constant broadcast to the maps' size. */
struct map {
	const char *name;
	int w, h, nch, constant;
	float *px, k[3];
};

static double srgb_decode(double v) { return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4); }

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

static int map_open(struct map *m, const char *arg, int *floating, char *err, size_t errlen)
{
	int n;
	memset(m, 0, sizeof *m);
	m->name = arg;
	if (parse_constant(arg, m->k, &n) == 0) {
		m->constant = 1, m->nch = n, m->w = m->h = 1;
		*floating = 1;
		return 0;
	}
	if (image_read_typed(arg, &m->w, &m->h, &m->nch, &m->px, floating, err, errlen) < 0) {
		char why[384];
		snprintf(why, sizeof why, "%s", err);
		snprintf(err, errlen, "%s: %s", arg, why);
		return -1;
	}
	return 0;
}

static float map_at(const struct map *m, size_t i, int c)
{
	return m->constant ? m->k[c] : m->px[i * m->nch + (m->nch >= 3 ? c : 0)];
}

/* A colour map's value, decoded; or a scalar map's, which must be grey. */
static int map_value(const struct map *m, size_t i, int w, int colour, int srgb, float v[3], char *err,
                     size_t errlen)
{
	int c, n = colour ? 3 : 1;
	for (c = 0; c < 3; c++) {
		float x = map_at(m, i, c);
		if (!isfinite(x) || x < 0 || x > 1) {
			snprintf(err, errlen, "%s: value %g at pixel (%zu, %zu) is outside [0, 1]", m->name, x, i % (size_t)w,
			         i / (size_t)w);
			return -1;
		}
		v[c] = x;
	}
	if (!colour && (v[1] != v[0] || v[2] != v[0])) {
		snprintf(err, errlen, "%s: pixel (%zu, %zu) is coloured (%g, %g, %g); a scalar map must be grey", m->name,
		         i % (size_t)w, i / (size_t)w, v[0], v[1], v[2]);
		return -1;
	}
	for (c = 0; c < n && srgb; c++)
		v[c] = (float)srgb_decode(v[c]);
	return 0;
}

int pbr_params_read(const struct pbr_inputs *in, struct pbr_params *p, char *err, size_t errlen)
{
	struct map m[3];
	const char *arg[3] = {in->colour, in->second, in->rough};
	int fl[3], k, w = 1, h = 1, rc = -1;
	size_t i, n;
	memset(p, 0, sizeof *p);
	memset(m, 0, sizeof m);
	for (k = 0; k < 3; k++)
		if (map_open(&m[k], arg[k], &fl[k], err, errlen) < 0) {
			while (k-- > 0)
				free(m[k].px);
			return -1;
		}
	for (k = 0; k < 3; k++)
		if (!m[k].constant) {
			if (w * h > 1 && (m[k].w != w || m[k].h != h)) {
				snprintf(err, errlen, "%s: %d x %d pixels, but the other maps have %d x %d", m[k].name, m[k].w,
				         m[k].h, w, h);
				goto out;
			}
			w = m[k].w, h = m[k].h;
		}
	n = (size_t)w * h;
	p->w = w, p->h = h;
	p->kd = xmalloc(3 * n * sizeof *p->kd);
	p->f0 = xmalloc(3 * n * sizeof *p->f0);
	p->r = xmalloc(n * sizeof *p->r);
	/* colour maps stored as integers are sRGB-encoded unless said otherwise */
	int srgb0 = in->encoding == PBR_ENC_SRGB || (in->encoding == PBR_ENC_AUTO && !fl[0]);
	int srgb1 = in->encoding == PBR_ENC_SRGB || (in->encoding == PBR_ENC_AUTO && !fl[1]);
	for (i = 0; i < n; i++) {
		float col[3], sec[3], r[3];
		int c;
		if (map_value(&m[0], i, w, 1, srgb0, col, err, errlen) < 0 ||
		    map_value(&m[1], i, w, in->convention == PBR_SPECULAR, in->convention == PBR_SPECULAR && srgb1, sec,
		              err, errlen) < 0 ||
		    map_value(&m[2], i, w, 0, 0, r, err, errlen) < 0)
			goto out;
		for (c = 0; c < 3; c++) {
			if (in->convention == PBR_METALLIC) {
				/* dielectrics reflect 4% at normal incidence; metals their colour */
				p->kd[3 * i + c] = col[c] * (1 - sec[0]);
				p->f0[3 * i + c] = 0.04f * (1 - sec[0]) + col[c] * sec[0];
			} else {
				p->kd[3 * i + c] = col[c];
				p->f0[3 * i + c] = sec[c];
			}
		}
		p->r[i] = in->gloss ? 1 - r[0] : r[0];
		if (p->r[i] < PBR_MIN_ROUGHNESS)
			p->r[i] = (float)PBR_MIN_ROUGHNESS, p->clamped++;
	}
	rc = 0;
out:
	for (k = 0; k < 3; k++)
		free(m[k].px);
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

static int cmp_float(const void *a, const void *b)
{
	float x = *(const float *)a, y = *(const float *)b;
	return x < y ? -1 : x > y;
}

/* The roughness nodes: the distinct values when there are few enough, else levels
 * nodes over the range, r0 + (r1 - r0) (j / (levels - 1))^2.5. */
static int roughness_nodes(const struct pbr_params *p, int levels, double *node)
{
	size_t n = (size_t)p->w * p->h, i;
	float *s = xmalloc(n * sizeof *s);
	int k = 0, j;
	memcpy(s, p->r, n * sizeof *s);
	qsort(s, n, sizeof *s, cmp_float);
	for (i = 0; i < n; i++)
		if (i == 0 || s[i] != s[i - 1]) {
			if (k == levels)
				break;
			node[k++] = s[i];
		}
	if (i < n) {
		k = levels;
		/* denser at low roughness, where the lobe changes fastest: the power
		 * 2.5 gave the smallest largest error over dielectric and metal ramps */
		for (j = 0; j < k; j++)
			node[j] = s[0] + (s[n - 1] - s[0]) * pow((double)j / (k - 1), 2.5);
		node[k - 1] = s[n - 1];
	}
	free(s);
	return k;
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

int pbr_svbrdf(const struct pbr_params *p, int levels, const struct reduction *red, int nsamples,
               double max_bytes, const char *name, struct curves *basis, float **weights, char *err, size_t errlen)
{
	static const char *rgb[3] = {"R", "G", "B"};
	size_t n = (size_t)p->w * p->h, i;
	int K, M, k, c, j, used = 0, *keep;
	double *node = xmalloc((size_t)levels * sizeof *node), S = 0, *rho, *one, *zero;
	struct afs_frame f, axes;
	struct brdf b;
	char **label, redname[64];
	float *w;
	K = roughness_nodes(p, levels, node);
	/* diffuse R G B, then per node specular R G B and Fresnel, then black */
	M = 3 + 4 * K + 1;
	/* the theta_h axis the curves are sampled on, until the basis size is known */
	afs_frame_init(&axes, "rho", AFS_F64);
	afs_axis_sampling(afs_add_axis(&axes, "theta_h", nsamples), AFS_MIDPOINT, 0, M_PI / 2);
	rho = xcalloc((size_t)M * nsamples * 3, sizeof *rho);
	one = xmalloc((size_t)nsamples * 3 * sizeof *one);
	zero = xmalloc((size_t)nsamples * 3 * sizeof *zero);
	memset(&b, 0, sizeof b);
	b.model = BRDF_LAMBERT, b.kd[0] = b.kd[1] = b.kd[2] = 1;
	if (curve(&b, red, &axes.axis[0], one, err, errlen) < 0)
		goto fail;
	for (c = 0; c < 3; c++)
		for (j = 0; j < nsamples; j++)
			rho[((size_t)c * nsamples + j) * 3 + c] = one[3 * j + c];
	for (k = 0; k < K; k++) {
		/* rho = kd / pi + f0 (C1 - C0) + C0, C1 and C0 the specular curves at f0 = 1, 0 */
		memset(&b, 0, sizeof b);
		b.model = BRDF_GGX, b.fresnel = FRESNEL_SCHLICK, b.alpha = node[k] * node[k];
		if (curve(&b, red, &axes.axis[0], zero, err, errlen) < 0)
			goto fail;
		b.f0[0] = b.f0[1] = b.f0[2] = 1;
		if (curve(&b, red, &axes.axis[0], one, err, errlen) < 0)
			goto fail;
		for (j = 0; j < nsamples; j++) {
			for (c = 0; c < 3; c++)
				rho[((size_t)(3 + 4 * k + c) * nsamples + j) * 3 + c] = one[3 * j + c] - zero[3 * j + c];
			for (c = 0; c < 3; c++)
				rho[((size_t)(3 + 4 * k + 3) * nsamples + j) * 3 + c] = zero[3 * j + c];
		}
		progress("reducing roughness nodes", k + 1, K);
	}
	progress_end();
	/* two passes over the pixels, so no n x M array of raw weights is held: the
	 * first finds the scale and the materials used, the second writes weights */
	keep = xcalloc((size_t)M, sizeof *keep);
	{
		/* black is used where a pixel's raw sum is below the largest, S */
		double least = INFINITY;
		for (i = 0; i < n; i++) {
			double q[3 + 4 * 64 + 1], sum = 0;
			pixel_raw(p, i, node, K, M, q);
			for (j = 0; j < M - 1; j++)
				keep[j] |= q[j] > 0, sum += q[j];
			S = fmax(S, sum);
			least = fmin(least, sum);
		}
		keep[M - 1] = least < S;
	}
	for (j = 0; j < M; j++)
		used += keep[j];
	{
		/* the weights, the parameters already held and the image's own weights
		 * once more where the stream is written */
		double need = (double)n * used * 4 * 2 + (double)n * 7 * 4;
		if (need > max_bytes) {
			snprintf(err, errlen, "%s: %d x %d pixels over %d basis materials need about %.3g GiB, above "
			         "--max-memory %.3g GiB", name, p->w, p->h, used, need / (1 << 30), max_bytes / (1 << 30));
			free(keep);
			goto fail;
		}
	}
	label = xmalloc((size_t)used * sizeof *label);
	basis->rho = xmalloc((size_t)used * nsamples * 3 * sizeof *basis->rho);
	w = xmalloc(n * used * sizeof *w);
	for (j = 0, k = 0; j < M; j++) {
		char lname[64];
		size_t e;
		if (!keep[j])
			continue;
		if (j < 3)
			snprintf(lname, sizeof lname, "diffuse-%s", rgb[j]);
		else if (j == M - 1)
			snprintf(lname, sizeof lname, "black");
		else if ((j - 3) % 4 < 3)
			snprintf(lname, sizeof lname, "specular-%s-r%.4f", rgb[(j - 3) % 4], node[(j - 3) / 4]);
		else
			snprintf(lname, sizeof lname, "fresnel-r%.4f", node[(j - 3) / 4]);
		label[k] = xstrdup(lname);
		/* the curves carry the scale, so that the weights sum to 1 */
		for (e = 0; e < (size_t)nsamples * 3; e++)
			basis->rho[(size_t)k * nsamples * 3 + e] = S * rho[(size_t)j * nsamples * 3 + e];
		k++;
	}
	for (i = 0; i < n; i++) {
		double q[3 + 4 * 64 + 1], sum = 0;
		pixel_raw(p, i, node, K, M, q);
		for (j = 0; j < M - 1; j++)
			sum += q[j];
		q[M - 1] = S - sum;
		for (j = 0, k = 0; j < M; j++)
			if (keep[j])
				w[i * used + k++] = (float)(q[j] / S);
	}
	afs_frame_init(&f, "rho", AFS_F64);
	afs_axis_labels(afs_add_axis(&f, "material", used), label);
	afs_axis_sampling(afs_add_axis(&f, "theta_h", nsamples), AFS_MIDPOINT, 0, M_PI / 2);
	afs_axis_labels(afs_add_axis(&f, "channel", 3), (char **)rgb);
	afs_meta_setf(&f, "scale", "%.17g", S);
	reduction_format(red, redname, sizeof redname);
	afs_meta_set(&f, "reduction", redname);
	basis->f = f;
	basis->n = used, basis->nh = nsamples;
	*weights = w;
	for (k = 0; k < used; k++)
		free(label[k]);
	free(label);
	free(keep);
	afs_frame_free(&axes);
	free(rho), free(one), free(zero), free(node);
	return used;
fail:
	afs_frame_free(&axes);
	free(rho), free(one), free(zero), free(node);
	return -1;
}
