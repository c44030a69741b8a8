/* lobe_fit.c: see lobe_fit.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linsolve.h"
#include "lobe_fit.h"
#include "tsv.h"
#include "util.h"

static const char *const swatch_head[7] = {"schedule", "intensity", "full_field_mT", "tau", "tilt_deg", "width_deg",
                                           "polar_ratio"};
/* a term varies when its column spreads by more than this over the swatches */
#define VARIES 1e-6

struct swatch {
	double x[4];        /* the width's terms: 1, -level, tilt, spiral step */
	double width, step, ratio;
	int line;
};

/* One row; 0, or -1 with the reader closed. */
static int read_swatch(struct tsv *t, struct swatch *s)
{
	double in, b, tau, tilt;
	int spiral;
	if (t->nf != 7)
		return tsv_fail(t, "%d fields, a swatch has 7", t->nf);
	s->line = !strcmp(t->f[0], "line"), spiral = !strcmp(t->f[0], "spiral");
	if (!s->line && !spiral && strcmp(t->f[0], "circular"))
		return tsv_fail(t, "schedule %s is not circular, spiral or line", t->f[0]);
	if (tsv_num(t, 1, 0, &in) < 0 || tsv_num(t, 2, 0, &b) < 0 || tsv_num(t, 3, 0, &tau) < 0 ||
	    tsv_num(t, 4, 0, &tilt) < 0 || tsv_num(t, 5, 0, &s->width) < 0)
		return -1;
	if (!(in >= 0 && in <= 1) || !(b > 0 && b <= 1000) || !(tau >= 0 && tau <= 1) || !(tilt >= 0 && tilt <= 60))
		return tsv_fail(t, "intensity in [0, 1], full field in (0, 1000] mT, tau in [0, 1] and tilt in [0, 60] degrees");
	if (!(s->width > 0 && s->width <= 90))
		return tsv_fail(t, "lobe width %g degrees is outside (0, 90]", s->width);
	s->step = spiral || s->line ? lobe_spiral_step(tau) : 0;
	s->ratio = 0;
	if (s->line) {
		if (tsv_num(t, 6, 0, &s->ratio) < 0)
			return -1;
		if (!(s->ratio >= 1 && s->ratio <= LOBE_MAX_RATIO))
			return tsv_fail(t, "polar ratio %g is outside [1, %g]", s->ratio, LOBE_MAX_RATIO);
	} else if (strcmp(t->f[6], "-")) {
		return tsv_fail(t, "a polar ratio belongs to a line swatch only (give -)");
	}
	s->x[0] = 1, s->x[1] = -lobe_level(in, b), s->x[2] = tilt, s->x[3] = s->step;
	return 0;
}

/* The swatches (*n of them), or NULL with the message in err. */
static struct swatch *read_swatches(const char *path, int *n, char *err, size_t errlen)
{
	struct tsv t;
	struct swatch *w = NULL;
	int got;
	*n = 0;
	if (tsv_open(&t, path, err, errlen) < 0)
		return NULL;
	if (!tsv_header_is(&t, swatch_head, 7)) {
		tsv_fail(&t, "not a swatch table (header schedule intensity full_field_mT tau tilt_deg width_deg polar_ratio)");
		return NULL;
	}
	while ((got = tsv_row(&t)) > 0) {
		w = xreallocarray(w, (size_t)*n + 1, sizeof *w);
		if (read_swatch(&t, &w[*n]) < 0)
			break;
		++*n;
	}
	tsv_close(&t);
	if (got != 0) {
		free(w);
		return NULL;
	}
	return w ? w : xmalloc(sizeof *w);
}

int lobe_fit(const char *path, struct lobe_constants *k, struct lobe_fit_stats *st, char *err, size_t errlen)
{
	int n, i, a, b, use[4], nu = 0, idx[4];
	struct swatch *w = read_swatches(path, &n, err, errlen);
	double A[16], r[4], ss = 0, num = 0, den = 0;
	*k = lobe_thesis;
	memset(st, 0, sizeof *st);
	if (!w)
		return -1;
	st->swatches = n;
	if (n < 2)
		ERRF_GOTO(fail, "%s: %d swatch%s: at least 2 are needed to fit anything", path, n, n == 1 ? "" : "es");
	/* the terms the swatches vary (the intercept always), fitted; the others fixed */
	for (a = 0; a < 4; a++) {
		double lo = w[0].x[a], hi = lo;
		for (i = 1; i < n; i++)
			lo = fmin(lo, w[i].x[a]), hi = fmax(hi, w[i].x[a]);
		use[a] = a == 0 || hi - lo > VARIES;
		if (use[a])
			idx[nu++] = a;
	}
	memset(A, 0, sizeof A), memset(r, 0, sizeof r);
	for (i = 0; i < n; i++) {
		double y = w[i].width;
		for (a = 0; a < 4; a++)
			if (!use[a])
				y -= k->v[a] * w[i].x[a];
		for (a = 0; a < nu; a++) {
			r[a] += w[i].x[idx[a]] * y;
			for (b = 0; b < nu; b++)
				A[a * nu + b] += w[i].x[idx[a]] * w[i].x[idx[b]];
		}
	}
	if (n < nu || linsolve(A, r, nu, 1e-12) < 0)
		ERRF_GOTO(fail, "%s: the swatches do not separate the terms they vary (%d swatches for %d constants)", path, n,
		          nu);
	for (a = 0; a < nu; a++)
		k->v[idx[a]] = r[a], k->fitted[idx[a]] = 1;
	for (i = 0; i < n; i++) {
		double m = 0;
		for (a = 0; a < 4; a++)
			m += k->v[a] * w[i].x[a];
		ss += (m - w[i].width) * (m - w[i].width);
	}
	st->width_rms_deg = sqrt(ss / n);
	/* line swatches: polar ratio P = 1 + (R - 1) step */
	for (i = 0; i < n; i++)
		if (w[i].line)
			st->lines++, num += w[i].step * (w[i].ratio - 1), den += w[i].step * w[i].step;
	if (st->lines && den > VARIES) {
		k->v[LOBE_K_LINE_RATIO] = 1 + num / den, k->fitted[LOBE_K_LINE_RATIO] = 1;
		for (ss = 0, i = 0; i < n; i++)
			if (w[i].line) {
				double d = 1 + (k->v[LOBE_K_LINE_RATIO] - 1) * w[i].step - w[i].ratio;
				ss += d * d;
			}
		st->ratio_rms = sqrt(ss / st->lines);
	}
	if (!(k->v[LOBE_K_DROP] >= 0 && k->v[LOBE_K_DROP] < k->v[LOBE_K_UNALIGNED]) || k->v[LOBE_K_TILT] < 0 ||
	    k->v[LOBE_K_SPIRAL] < 0 || k->v[LOBE_K_LINE_RATIO] > LOBE_MAX_RATIO)
		ERRF_GOTO(fail, "%s: the fit is not a lobe model (unaligned %.3g, drop %.3g, per tilt %.3g, spiral %.3g "
		          "degrees, ratio %.3g): check the swatches", path, k->v[0], k->v[1], k->v[2], k->v[3], k->v[4]);
	free(w);
	return 0;
fail:
	free(w);
	return -1;
}
