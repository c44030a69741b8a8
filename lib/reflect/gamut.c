/* gamut.c: projection onto an ink gamut. The metric's rendering is linear in the ink
 * weights, so each ink is rendered once (G) and W x costs K x ns x 3 products; the
 * colour conversion and its Jacobian give analytic gradients. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "color.h"
#include "gamut.h"
#include "simplex_qp.h"
#include "vec4.h"
#include "util.h"

void dgesvd_(const char *jobu, const char *jobvt, const int *m, const int *n, double *a, const int *lda,
             double *s, double *u, const int *ldu, double *vt, const int *ldvt, double *work, const int *lwork,
             int *info);

/* U and C from the thin SVD of the images (LAPACK's, through OpenBLAS): GP = U S V^T,
 * C = S V^T. Singular values below 1e-12 of the largest are rounding and dropped.
 * Inks mixed from a few pigments and lobes span few dimensions: the 57-ink set's
 * images have rank 13. */
static void gamut_span(struct gamut *g)
{
	int m = 3 * g->nsp, K = g->K, mn = m < K ? m : K, lwork = -1, info, i, j;
	double *A = xmalloc((size_t)m * K * sizeof *A), *S = xmalloc((size_t)mn * sizeof *S);
	double *U = xmalloc((size_t)m * mn * sizeof *U), *VT = xmalloc((size_t)mn * K * sizeof *VT), q, *work;
	memcpy(A, g->GP, (size_t)m * K * sizeof *A);
	dgesvd_("S", "S", &m, &K, A, &m, S, U, &m, VT, &mn, &q, &lwork, &info);
	lwork = (int)q;
	work = xmalloc((size_t)lwork * sizeof *work);
	dgesvd_("S", "S", &m, &K, A, &m, S, U, &m, VT, &mn, work, &lwork, &info);
	g->r = 0;
	if (info == 0)
		while (g->r < mn && S[g->r] > 1e-12 * S[0])
			g->r++;
	g->U = U;
	g->rp = (g->r + 3) & ~3;
	g->C = xcalloc((size_t)K * g->rp + 1, sizeof *g->C);
	for (i = 0; i < K; i++)
		for (j = 0; j < g->r; j++)
			g->C[(size_t)i * g->rp + j] = S[j] * VT[(size_t)i * mn + j];
	/* the images' zero padding, which rotations may have filled with rounding */
	for (j = 0; j < g->r; j++)
		for (int c = 0; c < 3; c++)
			for (i = g->m->ns; i < g->nsp; i++)
				U[(size_t)j * m + c * g->nsp + i] = 0;
	free(A), free(S), free(VT), free(work);
}

void gamut_init(struct gamut *g, const struct metric *m, int K, const double *inks)
{
	int i, ns = m->ns, nh = m->nh;
	g->K = K;
	g->m = m;
	g->G = xmalloc((size_t)K * ns * 3 * sizeof *g->G);
	g->W = xmalloc((size_t)K * nh * 3 * sizeof *g->W);
	memcpy(g->W, inks, (size_t)K * nh * 3 * sizeof *g->W);
	for (i = 0; i < K; i++)
		metric_render(m, inks + (size_t)i * nh * 3, g->G + (size_t)i * ns * 3);
	g->GT = xmalloc((size_t)K * ns * 3 * sizeof *g->GT);
	for (i = 0; i < K; i++)
		for (size_t q = 0; q < (size_t)ns * 3; q++)
			g->GT[q * K + i] = g->G[(size_t)i * ns * 3 + q];
	g->nsp = (ns + 3) & ~3;
	g->GP = xcalloc((size_t)K * 3 * g->nsp, sizeof *g->GP);
	for (i = 0; i < K; i++)
		for (int s = 0; s < ns; s++)
			for (int c = 0; c < 3; c++)
				g->GP[((size_t)i * 3 + c) * g->nsp + s] = g->G[((size_t)i * ns + s) * 3 + c];
	g->Gf = xmalloc((size_t)K * ns * 3 * sizeof *g->Gf);
	for (i = 0; i < K; i++)
		gamut_target(g, g->G + (size_t)i * ns * 3, g->Gf + (size_t)i * ns * 3);
	gamut_span(g);
}

void gamut_free(struct gamut *g)
{
	free(g->GT);
	free(g->GP);
	free(g->G);
	free(g->Gf);
	free(g->W);
	free(g->U);
	free(g->C);
}

/* The metrics whose feature is CIELAB (thesis and point rendered, l2 on the curve)
 * rather than 100 times the linear image (rgb rendered, cosine on the curve). */
static int lab_feature(const struct metric *m)
{
	return m->kind == METRIC_THESIS || m->kind == METRIC_L2TH;
}

void gamut_target(const struct gamut *g, const double *I, double *Y)
{
	int s;
	if (lab_feature(g->m)) {
		lab_from_rgb_n(I, Y, g->m->ns);
		return;
	}
	for (s = 0; s < 3 * g->m->ns; s++)
		Y[s] = 100 * I[s];
}

/* I = sum_i x_i G_i, summed over the inks in order */
static inline __attribute__((always_inline)) void render_body(const struct gamut *g, const double *x, double *I)
{
	int i, n = 3 * g->m->ns, q;
	/* the first ink in use sets I, where clearing it first cost a pass as dear as an
	 * ink's (x G rounds as 0 + x G does) */
	for (i = 0; i < g->K && x[i] == 0; i++)
		;
	if (i == g->K) {
		memset(I, 0, (size_t)n * sizeof *I);
		return;
	}
	for (q = 0; q < n; q++)
		I[q] = x[i] * g->G[(size_t)i * n + q];
	for (i++; i < g->K; i++)
		if (x[i] != 0)
			axpy_v4(I, x[i], g->G + (size_t)i * n, n);
}
FMA_VARIANTS(render, (const struct gamut *g, const double *x, double *I), (g, x, I))

void gamut_render(const struct gamut *g, const double *x, double *I)
{
	FMA_PICK(render)(g, x, I);
}

/* The feature of an image and, per sample, the 3x3 Jacobian of feature by image,
 * by planes as lab_from_rgb_jac_n leaves it (entry (a, b) of sample s at (3 a + b) ns + s). */
static void feature_jac(const struct gamut *g, const double *I, double *f, double *J)
{
	int s;
	if (!J) {
		gamut_target(g, I, f);
		return;
	}
	if (lab_feature(g->m)) {
		lab_from_rgb_jac_n(I, f, J, g->m->ns);
		return;
	}
	memset(J, 0, (size_t)9 * g->m->ns * sizeof *J);
	for (s = 0; s < g->m->ns; s++) {
		J[s] = J[4 * g->m->ns + s] = J[8 * g->m->ns + s] = 100;
		f[3 * s] = 100 * I[3 * s], f[3 * s + 1] = 100 * I[3 * s + 1], f[3 * s + 2] = 100 * I[3 * s + 2];
	}
}

/* |e|^p and, in *dp, p |e|^(p-2): the scale that makes d|e|^p = dp e . de */
/* inlined: out of line, its call cost 5% of a cluster print (image_term runs per sample) */
static inline __attribute__((always_inline)) double powp(double e2, double p, double *dp)
{
	if (p == 4) {
		*dp = 4 * e2;
		return e2 * e2;
	}
	if (p == 2) {
		*dp = 2;
		return e2;
	}
	*dp = e2 > 0 ? p * pow(e2, p / 2 - 1) : 0;
	return pow(e2, p / 2);
}

/* out_k = sum_q GT[q K + k] z_q: the transposed images times z, summed in q order (as
 * a dot product per ink would be), 16 inks at a time in vector registers */
__attribute__((target_clones("avx2", "default")))
static void gt_times(const double *GT, int K, int nq, const double *z, double *out)
{
	int k0 = 0, k, q;
	for (; k0 + 16 <= K; k0 += 16) {
		v4 a0 = {0}, a1 = {0}, a2 = {0}, a3 = {0};
		for (q = 0; q < nq; q++) {
			const double *r = GT + (size_t)q * K + k0;
			v4 zq = {z[q], z[q], z[q], z[q]};
			V4_MULADD(a0, r, zq);
			V4_MULADD(a1, r + 4, zq);
			V4_MULADD(a2, r + 8, zq);
			V4_MULADD(a3, r + 12, zq);
		}
		memcpy(out + k0, &a0, sizeof a0);
		memcpy(out + k0 + 4, &a1, sizeof a1);
		memcpy(out + k0 + 8, &a2, sizeof a2);
		memcpy(out + k0 + 12, &a3, sizeof a3);
	}
	for (; k0 + 4 <= K; k0 += 4) {
		v4 a0 = {0};
		for (q = 0; q < nq; q++) {
			v4 zq = {z[q], z[q], z[q], z[q]};
			V4_MULADD(a0, GT + (size_t)q * K + k0, zq);
		}
		memcpy(out + k0, &a0, sizeof a0);
	}
	for (k = k0; k < K; k++) {
		double acc = 0;
		for (q = 0; q < nq; q++)
			acc += GT[(size_t)q * K + k] * z[q];
		out[k] = acc;
	}
}

/* grad_i += sum_s gs_s . G_i,s */
static void backproject(const struct gamut *g, const double *gs, double *grad)
{
	int i, K = g->K;
	double buf[256], *acc = K <= 256 ? buf : xmalloc((size_t)K * sizeof *acc);
	gt_times(g->GT, K, 3 * g->m->ns, gs, acc);
	for (i = 0; i < K; i++)
		grad[i] += acc[i];
	if (acc != buf)
		free(acc);
}

struct work {
	double *I, *f, *J, *gs, *F;
};

static void work_init(struct work *w, int ns, int n)
{
	w->I = xmalloc((size_t)n * ns * 3 * sizeof *w->I);
	w->f = xmalloc((size_t)n * ns * 3 * sizeof *w->f);
	w->J = xmalloc((size_t)n * ns * 9 * sizeof *w->J);
	w->gs = xmalloc((size_t)n * ns * 3 * sizeof *w->gs);
	w->F = xmalloc((size_t)n * sizeof *w->F);
}

static void work_free(struct work *w)
{
	free(w->I);
	free(w->f);
	free(w->J);
	free(w->gs);
	free(w->F);
}

/* Column b of J^T e at sample s, J by planes (color.h): what a feature error e
 * sends back to channel b of the image. */
static inline __attribute__((always_inline)) double jte(const double *J, int ns, int s, int b, double e0, double e1,
							  double e2)
{
	return e0 * J[b * ns + s] + e1 * J[(3 + b) * ns + s] + e2 * J[(6 + b) * ns + s];
}

/* The pointwise term from the feature f and, when gs is given, d term / d I through
 * the Jacobian J. The sum runs in sample order; the gradient by vectors for L4. */
static inline __attribute__((always_inline)) double image_sum_body(const struct gamut *g, const double *f,
								   const double *Y, const double *J, double *gs)
{
	const double *w = g->m->w, p = g->m->p;
	double F = 0, dp;
	int s, b, ns = g->m->ns;
	for (s = 0; s < ns; s++) {
		double e[3] = {f[3 * s] - Y[3 * s], f[3 * s + 1] - Y[3 * s + 1], f[3 * s + 2] - Y[3 * s + 2]};
		F += w[s] * powp(e[0] * e[0] + e[1] * e[1] + e[2] * e[2], p, &dp);
		if (!gs || p == 4)
			continue;
		for (b = 0; b < 3; b++)
			gs[3 * s + b] = w[s] * dp * jte(J, ns, s, b, e[0], e[1], e[2]);
	}
	if (gs && p == 4) {
		#pragma omp simd
		for (s = 0; s < ns; s++) {
			/* the error as scalars: an array's address in the helper kept this
			 * loop from vectorising */
			double e0 = f[3 * s] - Y[3 * s], e1 = f[3 * s + 1] - Y[3 * s + 1], e2 = f[3 * s + 2] - Y[3 * s + 2];
			double c = 4 * w[s] * (e0 * e0 + e1 * e1 + e2 * e2);
			gs[3 * s] = c * jte(J, ns, s, 0, e0, e1, e2);
			gs[3 * s + 1] = c * jte(J, ns, s, 1, e0, e1, e2);
			gs[3 * s + 2] = c * jte(J, ns, s, 2, e0, e1, e2);
		}
	}
	return F;
}
FMA_VARIANTS_RET(double, image_sum, (const struct gamut *g, const double *f, const double *Y, const double *J,
				     double *gs), (g, f, Y, J, gs))

/* The pointwise term of the image I, leaving its feature and, when gs is given, its
 * Jacobian and d term / d I. */
static double image_term(const struct gamut *g, const double *I, const double *Y, double *f, double *J,
                         double *gs)
{
	feature_jac(g, I, f, gs ? J : NULL);
	return FMA_PICK(image_sum)(g, f, Y, J, gs);
}

/* The pointwise term of one node, leaving its image as well. */
static double node_term(const struct gamut *g, const double *x, const double *Y, double *I,
                        double *f, double *J, double *gs)
{
	gamut_render(g, x, I);
	return image_term(g, I, Y, f, J, gs);
}

double gamut_objective(const struct gamut *g, const double *x, const double *Y, double *grad)
{
	int ns = g->m->ns;
	double stack[4 * 3 * 128 + 9 * 128], *buf = ns <= 128 ? stack : xmalloc((size_t)ns * 18 * sizeof *buf);
	double *I = buf, *f = I + 3 * ns, *gs = f + 3 * ns, *J = gs + 3 * ns, F;
	F = node_term(g, x, Y, I, f, J, grad ? gs : NULL);
	if (grad) {
		memset(grad, 0, (size_t)g->K * sizeof *grad);
		backproject(g, gs, grad);
	}
	if (buf != stack)
		free(buf);
	return F;
}

static int cmp_desc(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? 1 : x > y ? -1 : 0;
}

void simplex_project(double *v, int n)
{
	double u[256], *s = n <= 256 ? u : xmalloc((size_t)n * sizeof *s), cum = 0, theta = 0, pos = 0;
	int i, m = 0;
	/* When the positive entries sum clearly past 1, theta > 0 and no other entry can
	 * stay: only they are sorted (a stretched Newton step leaves most entries below
	 * zero). The sums run over the same entries in the same order either way. */
	for (i = 0; i < n; i++)
		if (v[i] > 0)
			s[m++] = v[i], pos += v[i];
	if (!(pos > 1 + 1e-9)) {
		memcpy(s, v, (size_t)n * sizeof *s);
		m = n;
	}
	qsort(s, (size_t)m, sizeof *s, cmp_desc);
	for (i = 0; i < m; i++) {
		cum += s[i];
		if (s[i] - (cum - 1) / (i + 1) > 0)
			theta = (cum - 1) / (i + 1);
	}
	for (i = 0; i < n; i++)
		v[i] = v[i] > theta ? v[i] - theta : 0;
	if (s != u)
		free(s);
}

/* The joint objective over all nodes, with gradient (n x K). */
static double joint_objective(const struct gamut *g, const struct joint *jt, const double *X,
                              double *grad, struct work *w)
{
	int ns = g->m->ns, K = g->K, n = jt->n, e;
	const double *ww = g->m->w, p = g->m->p;
	double F = 0;
	int q;
	#pragma omp parallel for schedule(static)
	for (q = 0; q < n; q++)
		w->F[q] = node_term(g, X + (size_t)q * K, jt->Y + (size_t)q * ns * 3, w->I + (size_t)q * ns * 3,
				    w->f + (size_t)q * ns * 3, w->J + (size_t)q * ns * 9, w->gs + (size_t)q * ns * 3);
	/* summed in node order, so the result does not depend on the thread count */
	for (q = 0; q < n; q++)
		F += w->F[q];
	/* difference terms: d/df_u = +, d/df_v = -; accumulated into gs (d / d I) */
	for (e = 0; e < jt->nedges; e++) {
		int u = jt->edges[2 * e], v = jt->edges[2 * e + 1], s, a, b;
		const double *fu = w->f + (size_t)u * ns * 3, *fv = w->f + (size_t)v * ns * 3;
		const double *Ju = w->J + (size_t)u * 9 * ns, *Jv = w->J + (size_t)v * 9 * ns;
		const double *Yu = jt->Y + (size_t)u * ns * 3, *Yv = jt->Y + (size_t)v * ns * 3;
		for (s = 0; s < ns; s++) {
			double d[3], dp, e2 = 0;
			for (a = 0; a < 3; a++) {
				d[a] = (fu[3 * s + a] - fv[3 * s + a]) - (Yu[3 * s + a] - Yv[3 * s + a]);
				e2 += d[a] * d[a];
			}
			F += jt->alpha * ww[s] * powp(e2, p, &dp);
			for (b = 0; b < 3; b++) {
				w->gs[((size_t)u * ns + s) * 3 + b] += jt->alpha * ww[s] * dp * jte(Ju, ns, s, b, d[0], d[1], d[2]);
				w->gs[((size_t)v * ns + s) * 3 + b] -= jt->alpha * ww[s] * dp * jte(Jv, ns, s, b, d[0], d[1], d[2]);
			}
		}
	}
	if (grad) {
		memset(grad, 0, (size_t)n * K * sizeof *grad);
		#pragma omp parallel for schedule(static)
		for (q = 0; q < n; q++)
			backproject(g, w->gs + (size_t)q * ns * 3, grad + (size_t)q * K);
	}
	return F;
}

#define HISTORY 10

/* SPG over n blocks of K weights, each on its simplex; obj gives F and gradient. */
typedef double (*objective_fn)(const void *ctx, const double *x, double *grad);

static int spg(objective_fn obj, const void *ctx, int n, int K, double *x, const struct proj_opts *o,
               double *fout)
{
	size_t N = (size_t)n * K, i;
	double *g = xmalloc(N * sizeof *g), *xn = xmalloc(N * sizeof *xn), *gn = xmalloc(N * sizeof *gn);
	double *d = xmalloc(N * sizeof *d), hist[HISTORY], f, fn = 0, lambda, dmax;
	int it, q, max_iter = o && o->max_iter ? o->max_iter : 3000;
	double tol = o && o->tol > 0 ? o->tol : 1e-10;

	f = obj(ctx, x, g);
	for (i = 0; i < HISTORY; i++)
		hist[i] = f;
	/* first step: a unit move of the largest gradient component */
	dmax = 0;
	for (i = 0; i < N; i++)
		dmax = fmax(dmax, fabs(g[i]));
	lambda = dmax > 0 ? 1 / dmax : 1;
	for (it = 0; it < max_iter; it++) {
		double gd = 0, t = 1, fmaxh = hist[0], sts = 0, sty = 0, dn = 0;
		for (i = 0; i < N; i++)
			d[i] = x[i] - lambda * g[i];
		for (q = 0; q < n; q++)
			simplex_project(d + (size_t)q * K, K);
		for (i = 0; i < N; i++) {
			d[i] -= x[i];
			gd += g[i] * d[i];
			dn = fmax(dn, fabs(d[i]));
		}
		if (dn < tol || gd >= 0)
			break;
		for (i = 1; i < HISTORY; i++)
			fmaxh = fmax(fmaxh, hist[i]);
		/* nonmonotone Armijo backtracking with safeguarded quadratic steps */
		for (;;) {
			for (i = 0; i < N; i++)
				xn[i] = x[i] + t * d[i];
			fn = obj(ctx, xn, gn);
			if (fn <= fmaxh + 1e-4 * t * gd || t < 1e-12)
				break;
			{
				double tq = -0.5 * gd * t * t / (fn - f - t * gd);
				t = tq >= 0.1 * t && tq <= 0.9 * t ? tq : 0.5 * t;
			}
		}
		for (i = 0; i < N; i++) {
			double s = xn[i] - x[i], y = gn[i] - g[i];
			sts += s * s;
			sty += s * y;
		}
		lambda = sty > 0 ? fmin(1e12, fmax(1e-12, sts / sty)) : 1e12;
		memcpy(x, xn, N * sizeof *x);
		memcpy(g, gn, N * sizeof *g);
		for (i = HISTORY - 1; i > 0; i--)
			hist[i] = hist[i - 1];
		hist[0] = f = fn;
		if (sts == 0)
			break;
	}
	free(g);
	free(xn);
	free(gn);
	free(d);
	*fout = f;
	return it;
}

/* The Newton system. Per sample the Hessian of w |e|^p in the feature is
 * He_s = c1 I + c2 e e^T; through the colour conversion's Jacobian J_s it is
 * D_s = J_s^T He_s J_s on the image, and H = sum_s G_s^T D_s G_s over the inks'
 * images G_s (3 x K). D is kept by entry across samples, like gamut's GP, so that
 * every product runs along the samples in vector registers. */
struct newton {
	double *D;                /* 6 x nsp: D00 D01 D02 D11 D12 D22 */
	int *S, n;                /* the inks the step may move, n of them */
	unsigned char *inS;
	double *T;                /* n x 3 x nsp: D G_i for the inks of S */
	double *H0, *H;           /* G^T D G over S, upper triangle at row stride K; damped, n x n */
	double *xS, *gS, *dS, *Hd, *v, *z;
	double *M, *P, *w;        /* U^T D U (r x r), and two vectors of r */
	int span;                 /* H is formed through the span this step */
};

/* one block for all the arrays: a projection runs per pixel. Only D is cleared (its
 * padded samples multiply the images' zero padding, so must not be NaN); the rest is
 * written before it is read, and clearing it all cost a tenth of a projection. */
static void newton_init(struct newton *nw, int K, int nsp, int rp)
{
	double *p = xmalloc(((size_t)nsp * (12 + 3 * K) + (size_t)(K + 4) * (K + 4) + (size_t)K * (2 * K + 6) + 8) *
	                    sizeof *p);
	memset(p, 0, (size_t)6 * nsp * sizeof *p);
	nw->D = p, p += (size_t)6 * nsp;
	nw->T = p, p += (size_t)3 * nsp * K;
	nw->H = p, p += (size_t)K * K;
	nw->H0 = p, p += (size_t)K * K;
	nw->xS = p, p += K;
	nw->gS = p, p += K;
	nw->dS = p, p += K;
	nw->Hd = p, p += K;
	nw->v = p, p += (size_t)3 * nsp;
	nw->z = p, p += (size_t)3 * nsp;
	/* M's padding to rp stays zero */
	nw->M = memset(p, 0, (size_t)rp * rp * sizeof *p), p += (size_t)(K + 4) * (K + 4);
	nw->P = p, p += K + 4;
	nw->w = p;
	nw->S = xmalloc((size_t)K * sizeof *nw->S);
	nw->inS = xmalloc((size_t)K);
}

static void newton_free(struct newton *nw)
{
	free(nw->D), free(nw->S), free(nw->inS);
}

/* D at the current point, whose feature is fe and Jacobian J: per sample the 3 x 3
 * c1 J^T J + c2 (J^T e)(J^T e)^T, its upper triangle by planes */
static inline __attribute__((always_inline)) void weights_at(double *D, int nsp, int s, const double *J, int ns,
							     double e0, double e1, double e2, double c1, double c2)
{
	/* written out: loops over the planes or entries would leave the loop over s scalar */
	double j0 = J[s], j1 = J[ns + s], j2 = J[2 * ns + s], j3 = J[3 * ns + s], j4 = J[4 * ns + s];
	double j5 = J[5 * ns + s], j6 = J[6 * ns + s], j7 = J[7 * ns + s], j8 = J[8 * ns + s];
	double je0 = e0 * j0 + e1 * j3 + e2 * j6, je1 = e0 * j1 + e1 * j4 + e2 * j7, je2 = e0 * j2 + e1 * j5 + e2 * j8;
	D[s] = c1 * (j0 * j0 + j3 * j3 + j6 * j6) + c2 * je0 * je0;
	D[nsp + s] = c1 * (j0 * j1 + j3 * j4 + j6 * j7) + c2 * je0 * je1;
	D[2 * nsp + s] = c1 * (j0 * j2 + j3 * j5 + j6 * j8) + c2 * je0 * je2;
	D[3 * nsp + s] = c1 * (j1 * j1 + j4 * j4 + j7 * j7) + c2 * je1 * je1;
	D[4 * nsp + s] = c1 * (j1 * j2 + j4 * j5 + j7 * j8) + c2 * je1 * je2;
	D[5 * nsp + s] = c1 * (j2 * j2 + j5 * j5 + j8 * j8) + c2 * je2 * je2;
}

static inline __attribute__((always_inline)) void newton_weights_body(const struct gamut *g, struct newton *nw,
								      const double *fe, const double *Y, const double *J)
{
	const double *w = g->m->w, p = g->m->p;
	int s, ns = g->m->ns;
	if (p == 4) {
		/* the thesis's L4, by vectors: c1 = 4 w |e|^2, c2 = 8 w */
		#pragma omp simd
		for (s = 0; s < ns; s++) {
			double e0 = fe[3 * s] - Y[3 * s], e1 = fe[3 * s + 1] - Y[3 * s + 1], e2 = fe[3 * s + 2] - Y[3 * s + 2];
			weights_at(nw->D, g->nsp, s, J, ns, e0, e1, e2, 4 * w[s] * (e0 * e0 + e1 * e1 + e2 * e2), 8 * w[s]);
		}
		return;
	}
	for (s = 0; s < ns; s++) {
		double e0 = fe[3 * s] - Y[3 * s], e1 = fe[3 * s + 1] - Y[3 * s + 1], e2 = fe[3 * s + 2] - Y[3 * s + 2];
		double q = e0 * e0 + e1 * e1 + e2 * e2, c2 = q > 0 && p > 2 ? w[s] * p * (p - 2) * pow(q, p / 2 - 2) : 0;
		weights_at(nw->D, g->nsp, s, J, ns, e0, e1, e2, w[s] * p * pow(q, p / 2 - 1), c2);
	}
}
FMA_VARIANTS(newton_weights, (const struct gamut *g, struct newton *nw, const double *fe, const double *Y,
			      const double *J), (g, nw, fe, Y, J))

/* t = D g for one ink's planar image g, sample by sample */
static inline __attribute__((always_inline)) void d_times(const double *D, int nsp, const double *g, double *t)
{
	const double *g0 = g, *g1 = g + nsp, *g2 = g + 2 * nsp;
	const double *d00 = D, *d01 = D + nsp, *d02 = D + 2 * nsp, *d11 = D + 3 * nsp, *d12 = D + 4 * nsp,
	             *d22 = D + 5 * nsp;
	int s;
	for (s = 0; s < nsp; s += 4) {
		v4 a0, a1, a2, u00, u01, u02, u11, u12, u22;
		memcpy(&a0, g0 + s, sizeof a0), memcpy(&a1, g1 + s, sizeof a1), memcpy(&a2, g2 + s, sizeof a2);
		memcpy(&u00, d00 + s, sizeof u00), memcpy(&u01, d01 + s, sizeof u01), memcpy(&u02, d02 + s, sizeof u02);
		memcpy(&u11, d11 + s, sizeof u11), memcpy(&u12, d12 + s, sizeof u12), memcpy(&u22, d22 + s, sizeof u22);
		u00 = u00 * a0 + u01 * a1 + u02 * a2;
		u01 = u01 * a0 + u11 * a1 + u12 * a2;
		u02 = u02 * a0 + u12 * a1 + u22 * a2;
		memcpy(t + s, &u00, sizeof u00), memcpy(t + nsp + s, &u01, sizeof u01), memcpy(t + 2 * nsp + s, &u02, sizeof u02);
	}
}

/* H[a][k] = G_a . T_k over m entries, each pair summed in four lanes (lane j takes
 * the entries j mod 4, in order) and the lanes as (0 + 1) + (2 + 3), so a pair's sum
 * does not depend on the tile it falls in. A 4 x 2 tile loads six vectors for eight
 * multiply-adds, where one dot product at a time loads two for one. */
static inline double lanes_sum(v4 a) { return (a[0] + a[1]) + (a[2] + a[3]); }

#define TILE_ROW(r) const double *g##r = g->GP + (size_t)nw->S[a0 + r] * m
#define TILE_LOAD(v, p) v4 v; memcpy(&v, (p) + q, sizeof v)

static inline __attribute__((always_inline)) void tile42(const struct gamut *g, struct newton *nw, int m, int a0, int k0)
{
	TILE_ROW(0); TILE_ROW(1); TILE_ROW(2); TILE_ROW(3);
	const double *t0 = nw->T + (size_t)k0 * m, *t1 = t0 + m;
	v4 s00 = {0}, s01 = {0}, s10 = {0}, s11 = {0}, s20 = {0}, s21 = {0}, s30 = {0}, s31 = {0};
	double *H = nw->H0 + (size_t)a0 * g->K + k0;
	int q, n = g->K;
	for (q = 0; q < m; q += 4) {
		TILE_LOAD(u, t0); TILE_LOAD(v, t1);
		TILE_LOAD(x0, g0); TILE_LOAD(x1, g1); TILE_LOAD(x2, g2); TILE_LOAD(x3, g3);
		s00 += x0 * u, s01 += x0 * v, s10 += x1 * u, s11 += x1 * v;
		s20 += x2 * u, s21 += x2 * v, s30 += x3 * u, s31 += x3 * v;
	}
	H[0] = lanes_sum(s00), H[1] = lanes_sum(s01), H[n] = lanes_sum(s10), H[n + 1] = lanes_sum(s11);
	H[2 * n] = lanes_sum(s20), H[2 * n + 1] = lanes_sum(s21), H[3 * n] = lanes_sum(s30), H[3 * n + 1] = lanes_sum(s31);
}

static inline __attribute__((always_inline)) void tile22(const struct gamut *g, struct newton *nw, int m, int a0, int k0)
{
	TILE_ROW(0); TILE_ROW(1);
	const double *t0 = nw->T + (size_t)k0 * m, *t1 = t0 + m;
	v4 s00 = {0}, s01 = {0}, s10 = {0}, s11 = {0};
	double *H = nw->H0 + (size_t)a0 * g->K + k0;
	int q, n = g->K;
	for (q = 0; q < m; q += 4) {
		TILE_LOAD(u, t0); TILE_LOAD(v, t1); TILE_LOAD(x0, g0); TILE_LOAD(x1, g1);
		s00 += x0 * u, s01 += x0 * v, s10 += x1 * u, s11 += x1 * v;
	}
	H[0] = lanes_sum(s00), H[1] = lanes_sum(s01), H[n] = lanes_sum(s10), H[n + 1] = lanes_sum(s11);
}

static inline __attribute__((always_inline)) void tile11(const struct gamut *g, struct newton *nw, int m, int a0, int k0)
{
	TILE_ROW(0);
	const double *t0 = nw->T + (size_t)k0 * m;
	v4 s00 = {0};
	int q;
	for (q = 0; q < m; q += 4) {
		TILE_LOAD(u, t0); TILE_LOAD(x0, g0);
		s00 += x0 * u;
	}
	nw->H0[(size_t)a0 * g->K + k0] = lanes_sum(s00);
}

/* H_SS, restricted to the inks of S: the system's size is the inks in play, not
 * all K. Columns from `from` on, by tiles down to the diagonal: inks that join S
 * join at its end, and only their columns are new. */
static inline __attribute__((always_inline)) void newton_hessian_body(const struct gamut *g, struct newton *nw,
								      int from)
{
	int n = nw->n, m = 3 * g->nsp, a, k;
	for (k = from; k < n; k++)
		d_times(nw->D, g->nsp, g->GP + (size_t)nw->S[k] * m, nw->T + (size_t)k * m);
	/* column pairs k, k + 1: rows 0 .. k + 1 (row k + 1 of column k is below the
	 * diagonal and not read) */
	for (k = from; k + 2 <= n; k += 2) {
		for (a = 0; a + 4 <= k + 2; a += 4)
			tile42(g, nw, m, a, k);
		for (; a + 2 <= k + 2; a += 2)
			tile22(g, nw, m, a, k);
		if (a < k + 2)      /* a = k + 1: the diagonal only */
			tile11(g, nw, m, a, k + 1);
	}
	for (a = 0; k < n && a <= k; a++)
		tile11(g, nw, m, a, k);
}
FMA_VARIANTS(newton_hessian, (const struct gamut *g, struct newton *nw, int from), (g, nw, from))

/* (H d)_i for every ink, d living on S: sum_s G_i,s^T D_s G_S,s d, so the inks outside
 * S cost one product each rather than their rows of H */
static inline __attribute__((always_inline)) void newton_hessian_times_body(const struct gamut *g, struct newton *nw)
{
	int K = g->K, nsp = g->nsp, m = 3 * nsp, i, k;
	/* by vectors: the compiler, unable to tell v from GP, had left it scalar */
	memset(nw->v, 0, (size_t)m * sizeof *nw->v);
	for (k = 0; k < nw->n; k++)
		axpy_v4(nw->v, nw->dS[k], g->GP + (size_t)nw->S[k] * m, m);
	d_times(nw->D, nsp, nw->v, nw->z);
	/* only the inks outside S are read */
	for (i = 0; i < K; i++)
		if (!nw->inS[i])
			nw->Hd[i] = dot_v4(g->GP + (size_t)i * m, nw->z, m);
}
FMA_VARIANTS(newton_hessian_times, (const struct gamut *g, struct newton *nw), (g, nw))

/* Through the span, H = C^T (U^T D U) C: M = U^T D U costs r(r + 1)/2 products over
 * the samples, once a step, after which a column of H costs r^2 + r n and H d for
 * every ink r (r + K), none of them over the samples. */
static inline __attribute__((always_inline)) void span_weights_body(const struct gamut *g, struct newton *nw)
{
	int r = g->r, rp = g->rp, m = 3 * g->nsp, i, j;
	for (j = 0; j < r; j++) {
		d_times(nw->D, g->nsp, g->U + (size_t)j * m, nw->T + (size_t)j * m);
		for (i = 0; i <= j; i++)
			nw->M[i * rp + j] = nw->M[j * rp + i] = dot_v4(g->U + (size_t)i * m, nw->T + (size_t)j * m, m);
	}
}
FMA_VARIANTS(span_weights, (const struct gamut *g, struct newton *nw), (g, nw))

/* P = M c over rp entries (M symmetric: a sum of its rows), c and M padded with zeros */
static inline __attribute__((always_inline)) void span_apply(const struct gamut *g, const struct newton *nw,
                                                              const double *c, double *P)
{
	int r = g->r, rp = g->rp, i, j;
	for (i = 0; i < rp; i += 4) {
		v4 a = {0};
		for (j = 0; j < r; j++) {
			v4 cj = {c[j], c[j], c[j], c[j]};
			V4_MULADD(a, nw->M + (size_t)j * rp + i, cj);
		}
		memcpy(P + i, &a, sizeof a);
	}
}

static inline __attribute__((always_inline)) double span_dot(const double *a, const double *b, int rp)
{
	v4 s = {0};
	for (int j = 0; j < rp; j += 4) {
		v4 u;
		memcpy(&u, b + j, sizeof u);
		V4_MULADD(s, a + j, u);
	}
	return lanes_sum(s);
}

/* columns from `from` of H_SS, as newton_hessian leaves them */
static inline __attribute__((always_inline)) void span_hessian_body(const struct gamut *g, struct newton *nw,
								    int from)
{
	int rp = g->rp, K = g->K, a, k;
	for (k = from; k < nw->n; k++) {
		span_apply(g, nw, g->C + (size_t)nw->S[k] * rp, nw->P);
		for (a = 0; a <= k; a++)
			nw->H0[(size_t)a * K + k] = span_dot(g->C + (size_t)nw->S[a] * rp, nw->P, rp);
	}
}
FMA_VARIANTS(span_hessian, (const struct gamut *g, struct newton *nw, int from), (g, nw, from))

/* (H d)_i for the inks outside S, as newton_hessian_times leaves them */
static inline __attribute__((always_inline)) void span_hessian_times_body(const struct gamut *g, struct newton *nw)
{
	int rp = g->rp, i, j, k;
	for (j = 0; j < rp; j += 4) {
		v4 a = {0};
		for (k = 0; k < nw->n; k++) {
			double dk = nw->dS[k];
			v4 dv = {dk, dk, dk, dk};
			V4_MULADD(a, g->C + (size_t)nw->S[k] * rp + j, dv);
		}
		memcpy(nw->w + j, &a, sizeof a);
	}
	span_apply(g, nw, nw->w, nw->P);
	for (i = 0; i < g->K; i++)
		if (!nw->inS[i])
			nw->Hd[i] = span_dot(g->C + (size_t)i * rp, nw->P, rp);
}
FMA_VARIANTS(span_hessian_times, (const struct gamut *g, struct newton *nw), (g, nw))

/* The span's cost, in products over the samples, against the direct form's for n
 * inks in S (its columns and, about twice a step, H d) */
static int span_pays(const struct gamut *g, int n)
{
	int r = g->r, K = g->K;
	return r > 0 && r * (r + 1) / 2 + 3 * r < n * (n + 1) / 2 + 3 * n + 2 * (K + 3);
}

/* columns from `from` of H_SS, in the step's form */
static void step_columns(const struct gamut *g, struct newton *nw, int from)
{
	if (nw->span)
		FMA_PICK(span_hessian)(g, nw, from);
	else
		FMA_PICK(newton_hessian)(g, nw, from);
}

/* The Newton step d (K) at x: the QP on the simplex. Inks at zero whose multiplier
 * stays nonnegative do not move, so the QP is solved over S, the inks in use, and
 * checked against the others' multipliers g_i + mu + (H d)_i; an ink that would move
 * joins S and the QP is solved again. The step is the QP's over all K inks, at the
 * cost of the few in use. Returns -1 when the QP was singular. */
static int newton_step(const struct gamut *g, struct newton *nw, const double *x, const double *grad,
                       double damp, double *d)
{
	void (*hessian_times)(const struct gamut *, struct newton *) = FMA_PICK(newton_hessian_times);
	int K = g->K, i, k, more;
	double mu = 0;
	nw->n = 0;
	for (i = 0; i < K; i++)
		if ((nw->inS[i] = x[i] > 0))
			nw->S[nw->n++] = i;
	if ((nw->span = span_pays(g, nw->n)))
		FMA_PICK(span_weights)(g, nw);
	step_columns(g, nw, 0);
	do {
		double tr = 0;
		int n = nw->n, a;
		for (k = 0; k < n; k++)
			tr += nw->H0[(size_t)k * K + k];
		for (a = 0; a < n; a++)
			for (k = 0; k < n; k++)
				nw->H[a * n + k] = a <= k ? nw->H0[(size_t)a * K + k] : nw->H0[(size_t)k * K + a];
		for (k = 0; k < n; k++) {
			nw->H[k * n + k] += damp * (tr / n + 1e-30);
			nw->xS[k] = x[nw->S[k]];
			nw->gS[k] = grad[nw->S[k]];
		}
		if (simplex_qp(nw->n, nw->H, nw->gS, nw->xS, nw->dS, &mu) < 0)
			return -1;
		more = 0;
		if (nw->n < K) {
			if (nw->span)
				FMA_PICK(span_hessian_times)(g, nw);
			else
				hessian_times(g, nw);
			/* the QP's own tolerance for releasing a bound */
			for (i = 0; i < K; i++)
				if (!nw->inS[i] && grad[i] + mu + nw->Hd[i] < -1e-14)
					nw->inS[i] = 1, nw->S[nw->n++] = i, more = 1;
			/* many inks joining (from a single ink, most of them) tip the balance:
			 * then every column is formed again through the span */
			if (more && !nw->span && span_pays(g, nw->n)) {
				nw->span = 1;
				FMA_PICK(span_weights)(g, nw);
				n = 0;
			}
			if (more)
				step_columns(g, nw, n);
		}
	} while (more);
	memset(d, 0, (size_t)K * sizeof *d);
	for (k = 0; k < nw->n; k++)
		d[nw->S[k]] = nw->dS[k];
	return 0;
}

/* grad = C^T U^T gs, through the span: r products over the samples where the direct
 * form takes one per ink */
static inline __attribute__((always_inline)) void span_backproject_body(const struct gamut *g, const double *gs,
									double *grad)
{
	int r = g->r, rp = g->rp, nsp = g->nsp, ns = g->m->ns, m = 3 * nsp, i, j, c;
	double buf[3 * 128 + 64], *gp = 3 * nsp + rp <= 3 * 128 + 64 ? buf : xmalloc((size_t)(m + rp) * sizeof *gp);
	double *u = gp + m;
	for (c = 0; c < 3; c++) {
		for (i = 0; i < ns; i++)
			gp[c * nsp + i] = gs[3 * i + c];
		for (; i < nsp; i++)
			gp[c * nsp + i] = 0;
	}
	for (j = 0; j < rp; j++)
		u[j] = j < r ? dot_v4(g->U + (size_t)j * m, gp, m) : 0;
	for (i = 0; i < g->K; i++)
		grad[i] = span_dot(g->C + (size_t)i * rp, u, rp);
	if (gp != buf)
		free(gp);
}
FMA_VARIANTS(span_backproject, (const struct gamut *g, const double *gs, double *grad), (g, gs, grad))

/* F, feature, Jacobian and gradient at the point whose image is I */
static double image_eval(const struct gamut *g, const double *I, const double *Y, double *f, double *J,
                         double *gs, double *grad)
{
	double F = image_term(g, I, Y, f, J, gs);
	if (g->r > 0 && g->r * 3 * g->nsp + g->K * g->rp < g->K * 3 * g->m->ns) {
		FMA_PICK(span_backproject)(g, gs, grad);
		return F;
	}
	memset(grad, 0, (size_t)g->K * sizeof *grad);
	backproject(g, gs, grad);
	return F;
}

#define SWAP(a, b) do { double *t_ = a; a = b; b = t_; } while (0)

/* One projection: Newton steps whose Hessian is exact in the feature errors and
 * linearised through the colour conversion (Gauss-Newton for the L^p form), each
 * solved on the simplex by the active-set QP, with backtracking. Far fewer
 * iterations than first-order methods when inks are nearly collinear. Each point's
 * image is rendered once: the line search's image of the accepted point is the next
 * step's. */
/* The projection's Newton iteration: an Armijo backtracking line search from the
 * full step (sufficient decrease ARMIJO_C, halving down to STEP_MIN_T), and a
 * Levenberg damping of the Hessian that grows when the search fails and shrinks
 * after each accepted step. */
#define PROJ_MAX_ITER 200
#define ARMIJO_C 1e-4
#define STEP_SHRINK 0.5
#define STEP_MIN_T 1e-10
#define DAMP_START 1e-9
#define DAMP_GROW 100.0
#define DAMP_MAX 1e3
#define DAMP_SHRINK 0.1
#define DAMP_MIN 1e-12
/* converged: F moved by less than this, relative (2.5e-10 in the distance), or no
 * ink moved by more than STEP_TOL */
#define F_REL_TOL 1e-9
#define STEP_TOL 1e-9

struct proj_work {
	double *I, *In, *Ie, *fe, *fs, *gs, *J, *grad, *d, *xn, *xe;
};

static void proj_work_init(struct proj_work *w, int K, int ns)
{
	w->I = xmalloc((size_t)ns * 3 * sizeof *w->I), w->In = xmalloc((size_t)ns * 3 * sizeof *w->In);
	w->Ie = xmalloc((size_t)ns * 3 * sizeof *w->Ie), w->fe = xmalloc((size_t)ns * 3 * sizeof *w->fe);
	w->fs = xmalloc((size_t)ns * 3 * sizeof *w->fs), w->gs = xmalloc((size_t)ns * 3 * sizeof *w->gs);
	w->J = xmalloc((size_t)ns * 9 * sizeof *w->J), w->grad = xmalloc((size_t)K * sizeof *w->grad);
	w->d = xmalloc((size_t)K * sizeof *w->d), w->xn = xmalloc((size_t)K * sizeof *w->xn);
	w->xe = xmalloc((size_t)K * sizeof *w->xe);
}

static void proj_work_free(struct proj_work *w)
{
	free(w->I), free(w->In), free(w->Ie), free(w->fe), free(w->fs), free(w->gs), free(w->J);
	free(w->grad), free(w->d), free(w->xn), free(w->xe);
}

/* Backtracks from x along d (slope gd) to xn, its image In and objective *Fn;
 * returns the step length t, below STEP_MIN_T when no step decreased F enough. */
static double line_search(const struct gamut *g, const double *Y, const double *x, double F, double gd,
                          struct proj_work *w, double *Fn)
{
	double t = 1;
	for (;;) {
		for (int i = 0; i < g->K; i++) {
			double v = x[i] + t * w->d[i];
			w->xn[i] = v > 0 ? v : 0;       /* fmax's call cost more than the loop */
		}
		gamut_render(g, w->xn, w->In);
		*Fn = image_term(g, w->In, Y, w->fs, NULL, NULL);
		if (*Fn <= F + ARMIJO_C * t * gd || t < STEP_MIN_T)
			return t;
		t *= STEP_SHRINK;
	}
}

/* Near a target the gamut can reach, |e|^p is flat to order p, and the Newton
 * step falls short by the factor p - 1 exactly (the distance would shrink only
 * by (p-2)/(p-1) per step): try the step stretched by that factor, projected
 * back onto the simplex, and keep it in xn when it does better. */
static void stretched_step(const struct gamut *g, const double *Y, const double *x, struct proj_work *w, double *Fn)
{
	int K = g->K;
	double Fe, lo = 0, sum = 0, p = g->m->p;
	for (int i = 0; i < K; i++) {
		w->xe[i] = x[i] + (p - 1) * w->d[i];
		lo = w->xe[i] < lo ? w->xe[i] : lo, sum += w->xe[i];
	}
	/* Already on the simplex but for rounding: projecting would lift every
	 * ink at zero to about 1e-18 when the sum falls short by an ulp, and
	 * the next step would then carry all K inks. */
	if (lo < 0)
		simplex_project(w->xe, K);
	else
		for (int i = 0; i < K; i++)
			w->xe[i] /= sum;
	gamut_render(g, w->xe, w->Ie);
	Fe = image_term(g, w->Ie, Y, w->fs, NULL, NULL);
	if (Fe < *Fn) {
		memcpy(w->xn, w->xe, (size_t)K * sizeof *w->xn);
		SWAP(w->In, w->Ie);
		*Fn = Fe;
	}
}

/* Converged when the objective stops moving, the step is below any printable
 * amount, or the distance gained is below the caller's Delta E. */
static int converged(const struct gamut *g, const struct proj_opts *o, double F, double Fn, double t, const double *d)
{
	double step = 0, p = g->m->p;
	for (int i = 0; i < g->K; i++) {
		double v = fabs(t * d[i]);
		step = v > step ? v : step;
	}
	return F - Fn <= F_REL_TOL * F + 1e-300 || step < STEP_TOL ||
	       (o && o->de_tol > 0 && pow(F, 1 / p) - pow(Fn, 1 / p) < o->de_tol);
}

int gamut_project(const struct gamut *g, const double *Y, double *x, const struct proj_opts *o, double *f)
{
	int K = g->K, it, i, max_iter = o && o->max_iter ? o->max_iter : PROJ_MAX_ITER;
	double F, Fn = 0, damp = DAMP_START, sum = 0;
	struct proj_work w;
	struct newton nw;
	proj_work_init(&w, K, g->m->ns);
	newton_init(&nw, K, g->nsp, g->rp);
	gamut_render(g, x, w.I);
	F = image_eval(g, w.I, Y, w.fe, w.J, w.gs, w.grad);
	for (it = 0; it < max_iter; it++) {
		double t, gd = 0;
		FMA_PICK(newton_weights)(g, &nw, w.fe, Y, w.J);
		if (newton_step(g, &nw, x, w.grad, damp, w.d) < 0)
			break;
		for (i = 0; i < K; i++)
			gd += w.grad[i] * w.d[i];
		if (gd >= 0)
			break;
		t = line_search(g, Y, x, F, gd, &w, &Fn);
		if (t < STEP_MIN_T) {
			damp *= DAMP_GROW;
			if (damp > DAMP_MAX)
				break;
			continue;
		}
		damp = fmax(DAMP_MIN, damp * DAMP_SHRINK);
		if (t == 1 && g->m->p > 2)
			stretched_step(g, Y, x, &w, &Fn);
		memcpy(x, w.xn, (size_t)K * sizeof *x);
		if (converged(g, o, F, Fn, t, w.d)) {
			F = Fn;
			break;
		}
		SWAP(w.I, w.In);
		F = image_eval(g, w.I, Y, w.fe, w.J, w.gs, w.grad);
	}
	/* the clamp keeps x >= 0; renormalise away rounding. F is x's before this,
	 * which moves F by rounding alone: evaluating it again cost one render and
	 * conversion of about a dozen a projection */
	for (i = 0; i < K; i++)
		sum += x[i];
	for (i = 0; i < K; i++)
		x[i] /= sum;
	*f = F;
	newton_free(&nw);
	proj_work_free(&w);
	return it + 1;
}

struct joint_ctx {
	const struct gamut *g;
	const struct joint *j;
	struct work *w;
};

static double joint_obj(const void *ctx, const double *x, double *grad)
{
	const struct joint_ctx *c = ctx;
	return joint_objective(c->g, c->j, x, grad, c->w);
}

int gamut_project_joint(const struct gamut *g, const struct joint *j, double *X,
                        const struct proj_opts *o, double *f)
{
	struct work w;
	struct joint_ctx c = {g, j, &w};
	int it;
	work_init(&w, g->m->ns, j->n);
	it = spg(joint_obj, &c, j->n, g->K, X, o, f);
	work_free(&w);
	return it;
}

void gamut_start(const struct gamut *g, const double *Y, double *x)
{
	const double *w = g->m->w, p = g->m->p;
	double best = INFINITY, dp;
	int i, s, k = 0, ns = g->m->ns;
	for (i = 0; i < g->K; i++) {
		const double *f = g->Gf + (size_t)i * ns * 3;
		double F = 0;
		for (s = 0; s < ns && F < best; s++) {
			double e[3] = {f[3 * s] - Y[3 * s], f[3 * s + 1] - Y[3 * s + 1], f[3 * s + 2] - Y[3 * s + 2]};
			F += w[s] * powp(e[0] * e[0] + e[1] * e[1] + e[2] * e[2], p, &dp);
		}
		/* the first of equals, so the start does not depend on rounding order */
		if (F < best)
			best = F, k = i;
	}
	memset(x, 0, (size_t)g->K * sizeof *x);
	x[k] = 1;
}
