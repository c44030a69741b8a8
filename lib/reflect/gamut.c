/* gamut.c: projection onto an ink gamut. The metric's rendering is linear in the ink
 * weights, so each ink is rendered once (G) and W x costs K x ns x 3 products; the
 * colour conversion and its Jacobian give analytic gradients. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "color.h"
#include "gamut.h"
#include "simplex_qp.h"
#include "util.h"

/* cblas.h pulls in complex.h, whose I would shadow our images */
#include <cblas.h>
#undef I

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
}

void gamut_free(struct gamut *g)
{
	free(g->GT);
	free(g->G);
	free(g->W);
}

void gamut_target(const struct gamut *g, const double *I, double *Y)
{
	int s;
	if (g->m->kind == METRIC_THESIS) {
		lab_from_rgb_n(I, Y, g->m->ns);
		return;
	}
	for (s = 0; s < 3 * g->m->ns; s++)
		Y[s] = 100 * I[s];
}

void gamut_render(const struct gamut *g, const double *x, double *I)
{
	int i, s, n = 3 * g->m->ns;
	memset(I, 0, (size_t)n * sizeof *I);
	for (i = 0; i < g->K; i++) {
		const double *Gi = g->G + (size_t)i * n;
		double xi = x[i];
		if (xi == 0)
			continue;
		for (s = 0; s < n; s++)
			I[s] += xi * Gi[s];
	}
}

/* The feature of an image and, per sample, the 3x3 Jacobian of feature by image. */
static void feature_jac(const struct gamut *g, const double *I, double *f, double *J)
{
	int s;
	if (!J) {
		gamut_target(g, I, f);
		return;
	}
	if (g->m->kind == METRIC_THESIS) {
		lab_from_rgb_jac_n(I, f, J, g->m->ns);
		return;
	}
	for (s = 0; s < g->m->ns; s++) {
		{
			memset(J + 9 * s, 0, 9 * sizeof *J);
			J[9 * s] = J[9 * s + 4] = J[9 * s + 8] = 100;
			f[3 * s] = 100 * I[3 * s], f[3 * s + 1] = 100 * I[3 * s + 1], f[3 * s + 2] = 100 * I[3 * s + 2];
		}
	}
}

/* |e|^p and, in *dp, p |e|^(p-2): the scale that makes d|e|^p = dp e . de */
static double powp(double e2, double p, double *dp)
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

/* grad_i += sum_s gs_s . G_i,s */
static void backproject(const struct gamut *g, const double *gs, double *grad)
{
	int i, s, n = 3 * g->m->ns;
	for (i = 0; i < g->K; i++) {
		const double *Gi = g->G + (size_t)i * n;
		double acc = 0;
		for (s = 0; s < n; s++)
			acc += gs[s] * Gi[s];
		grad[i] += acc;
	}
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

/* The pointwise term of one node, leaving its feature, Jacobian and d term / d I. */
static double node_term(const struct gamut *g, const double *x, const double *Y, double *I,
                        double *f, double *J, double *gs)
{
	const double *w = g->m->w, p = g->m->p;
	double F = 0, dp;
	int s, a, b, ns = g->m->ns;
	gamut_render(g, x, I);
	feature_jac(g, I, f, gs ? J : NULL);
	for (s = 0; s < ns; s++) {
		double e[3] = {f[3 * s] - Y[3 * s], f[3 * s + 1] - Y[3 * s + 1], f[3 * s + 2] - Y[3 * s + 2]};
		F += w[s] * powp(e[0] * e[0] + e[1] * e[1] + e[2] * e[2], p, &dp);
		if (!gs)
			continue;
		for (b = 0; b < 3; b++) {
			double acc = 0;
			for (a = 0; a < 3; a++)
				acc += e[a] * J[9 * s + 3 * a + b];
			gs[3 * s + b] = w[s] * dp * acc;
		}
	}
	return F;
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
	double u[256], *s = n <= 256 ? u : xmalloc((size_t)n * sizeof *s), cum = 0, theta = 0;
	int i;
	memcpy(s, v, (size_t)n * sizeof *s);
	qsort(s, (size_t)n, sizeof *s, cmp_desc);
	for (i = 0; i < n; i++) {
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
		const double *Yu = jt->Y + (size_t)u * ns * 3, *Yv = jt->Y + (size_t)v * ns * 3;
		for (s = 0; s < ns; s++) {
			double d[3], dp, e2 = 0;
			for (a = 0; a < 3; a++) {
				d[a] = (fu[3 * s + a] - fv[3 * s + a]) - (Yu[3 * s + a] - Yv[3 * s + a]);
				e2 += d[a] * d[a];
			}
			F += jt->alpha * ww[s] * powp(e2, p, &dp);
			for (b = 0; b < 3; b++) {
				double au = 0, av = 0;
				for (a = 0; a < 3; a++) {
					au += d[a] * w->J[((size_t)u * ns + s) * 9 + 3 * a + b];
					av += d[a] * w->J[((size_t)v * ns + s) * 9 + 3 * a + b];
				}
				w->gs[((size_t)u * ns + s) * 3 + b] += jt->alpha * ww[s] * dp * au;
				w->gs[((size_t)v * ns + s) * 3 + b] -= jt->alpha * ww[s] * dp * av;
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

/* One projection: Newton steps whose Hessian is exact in the feature errors and
 * linearised through the colour conversion (Gauss-Newton for the L^p form), each
 * solved on the simplex by the active-set QP, with backtracking. Far fewer
 * iterations than first-order methods when inks are nearly collinear. */
int gamut_project(const struct gamut *g, const double *Y, double *x, const struct proj_opts *o, double *f)
{
	int K = g->K, ns = g->m->ns, it, i, j, s, a, max_iter = o && o->max_iter ? o->max_iter : 200;
	const double *w = g->m->w, p = g->m->p;
	double *I = xmalloc((size_t)ns * 3 * sizeof *I), *fe = xmalloc((size_t)ns * 3 * sizeof *fe);
	double *J = xmalloc((size_t)ns * 9 * sizeof *J), *B = xmalloc((size_t)ns * 3 * K * sizeof *B);
	double *H = xmalloc((size_t)K * K * sizeof *H), *grad = xmalloc((size_t)K * sizeof *grad);
	double *C = xmalloc((size_t)ns * 4 * K * sizeof *C);
	double *d = xmalloc((size_t)K * sizeof *d), *xn = xmalloc((size_t)K * sizeof *xn), F, Fn = 0, damp = 1e-9;
	F = gamut_objective(g, x, Y, grad);
	for (it = 0; it < max_iter; it++) {
		double t = 1, gd = 0, tr = 0;
		/* B_s = J_s G_s (3 x K): how sample s's feature moves with each ink */
		gamut_render(g, x, I);
		feature_jac(g, I, fe, J);
		for (s = 0; s < ns; s++)
			for (a = 0; a < 3; a++) {
				const double *g0 = g->GT + (size_t)s * 3 * K, *g1 = g0 + K, *g2 = g1 + K;
				double j0 = J[9 * s + 3 * a], j1 = J[9 * s + 3 * a + 1], j2 = J[9 * s + 3 * a + 2];
				double *Bsa = B + ((size_t)s * 3 + a) * K;
				#pragma omp simd
				for (i = 0; i < K; i++)
					Bsa[i] = j0 * g0[i] + j1 * g1[i] + j2 * g2[i];
			}
		/* He_s = w (c1 I + c2 e e^T) = L L^T with L = [sqrt(w c1) I, sqrt(w c2) e], so
		 * H = sum_s B_s^T He_s B_s = C^T C for the 4 ns x K matrix C of rows
		 * sqrt(w c1) B_s and sqrt(w c2) e^T B_s: one BLAS rank-k update */
		for (s = 0; s < ns; s++) {
			double e[3] = {fe[3 * s] - Y[3 * s], fe[3 * s + 1] - Y[3 * s + 1], fe[3 * s + 2] - Y[3 * s + 2]};
			double e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
			double r1 = sqrt(w[s] * p * (p == 4 ? e2 : pow(e2, p / 2 - 1)));
			double r2 = e2 > 0 && p > 2 ? sqrt(w[s] * p * (p - 2) * (p == 4 ? 1 : pow(e2, p / 2 - 2))) : 0;
			double *Cs = C + (size_t)s * 4 * K;
			const double *Bs = B + (size_t)s * 3 * K;
			#pragma omp simd
			for (i = 0; i < K; i++) {
				Cs[i] = r1 * Bs[i];
				Cs[K + i] = r1 * Bs[K + i];
				Cs[2 * K + i] = r1 * Bs[2 * K + i];
				Cs[3 * K + i] = r2 * (e[0] * Bs[i] + e[1] * Bs[K + i] + e[2] * Bs[2 * K + i]);
			}
		}
		cblas_dsyrk(CblasRowMajor, CblasUpper, CblasTrans, K, 4 * ns, 1.0, C, K, 0.0, H, K);
		for (i = 0; i < K; i++)
			for (j = 0; j < i; j++)
				H[i * K + j] = H[j * K + i];
		for (i = 0; i < K; i++)
			tr += H[i * K + i];
		for (i = 0; i < K; i++)
			H[i * K + i] += damp * (tr / K + 1e-30);
		if (simplex_qp(K, H, grad, x, d) < 0)
			break;
		for (i = 0; i < K; i++)
			gd += grad[i] * d[i];
		if (gd >= 0)
			break;
		for (;;) {
			for (i = 0; i < K; i++)
				xn[i] = fmax(0, x[i] + t * d[i]);
			Fn = gamut_objective(g, xn, Y, NULL);
			if (Fn <= F + 1e-4 * t * gd || t < 1e-10)
				break;
			t *= 0.5;
		}
		if (t < 1e-10) {
			damp *= 100;
			if (damp > 1e3)
				break;
			continue;
		}
		damp = fmax(1e-12, damp * 0.1);
		/* Near a target the gamut can reach, |e|^p is flat to order p, and the Newton
		 * step falls short by the factor p - 1 exactly (the distance would shrink only
		 * by (p-2)/(p-1) per step): try the step stretched by that factor, projected
		 * back onto the simplex. */
		if (t == 1 && p > 2) {
			double *xe = C;   /* free until the next iteration */
			double Fe;
			for (i = 0; i < K; i++)
				xe[i] = x[i] + (p - 1) * d[i];
			simplex_project(xe, K);
			Fe = gamut_objective(g, xe, Y, NULL);
			if (Fe < Fn) {
				memcpy(xn, xe, (size_t)K * sizeof *xn);
				Fn = Fe;
			}
		}
		memcpy(x, xn, (size_t)K * sizeof *x);
		/* converged when the objective stops moving (a relative 1e-9 in F is
		 * 2.5e-10 in the distance) or the step is below any printable amount */
		{
			double step = 0;
			for (i = 0; i < K; i++)
				step = fmax(step, fabs(t * d[i]));
			if (F - Fn <= 1e-9 * F + 1e-300 || step < 1e-9) {
				F = Fn;
				break;
			}
		}
		F = gamut_objective(g, x, Y, grad);
	}
	{
		/* the clamp above keeps x >= 0; renormalise away rounding */
		double sum = 0;
		for (i = 0; i < K; i++)
			sum += x[i];
		for (i = 0; i < K; i++)
			x[i] /= sum;
	}
	*f = gamut_objective(g, x, Y, NULL);
	free(I);
	free(fe);
	free(J);
	free(B);
	free(H);
	free(C);
	free(grad);
	free(d);
	free(xn);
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
