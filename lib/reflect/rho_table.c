/* rho_table.c: tabulated rho curves. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "brdf_table.h"
#include "rho_table.h"
#include "tsv.h"
#include "util.h"

/* A row's four numbers: theta_h in degrees, then R, G, B. */
static int read_row(struct tsv *r, double *v)
{
	if (r->nf < 5)
		return tsv_fail(r, "%d fields, expected 5", r->nf);
	if (r->nf > 5)
		return tsv_fail(r, "more than 5 fields");
	for (int k = 0; k < 4; k++)
		if (tsv_num(r, k + 1, 0, &v[k]) < 0)
			return -1;
	if (v[0] < 0 || v[0] > 90)
		return tsv_fail(r, "theta_h_deg %g is outside [0, 90]", v[0]);
	if (v[1] < 0 || v[2] < 0 || v[3] < 0)
		return tsv_fail(r, "negative reflectance");
	return 0;
}

static int start_curve(struct tsv *r, struct rho_tab *t)
{
	char *lab = label_from_name(r->f[0]);
	int cur;
	for (int k = 0; k < t->n; k++)
		if (!strcmp(t->name[k], lab)) {
			free(lab);
			return tsv_fail(r, "curve '%s' is not contiguous", r->f[0]);
		}
	cur = t->n++;
	t->name = xreallocarray(t->name, (size_t)t->n, sizeof *t->name);
	t->len = xreallocarray(t->len, (size_t)t->n, sizeof *t->len);
	t->deg = xreallocarray(t->deg, (size_t)t->n, sizeof *t->deg);
	t->rgb = xreallocarray(t->rgb, (size_t)t->n, sizeof *t->rgb);
	t->name[cur] = lab;
	t->len[cur] = 0;
	t->deg[cur] = NULL;
	t->rgb[cur] = NULL;
	return cur;
}

int rho_tab_read(const char *path, struct rho_tab *t, char *err, size_t errlen)
{
	static const char *const head[] = {"name", "theta_h_deg", "R", "G", "B"};
	struct tsv r;
	int k, cur = -1, got;
	if (tsv_open(&r, path, err, errlen) < 0)
		return -1;
	if (!r.nhead) {
		tsv_close(&r);
		ERRF("%s: empty input", path);
	}
	if (!tsv_header_is(&r, head, 5))
		return tsv_fail(&r, "header must be 'name theta_h_deg R G B' (tab separated)");
	while ((got = tsv_row(&r)) > 0) {
		double v[4];
		if (read_row(&r, v) < 0)
			return -1;
		if ((cur < 0 || strcmp(t->name[cur], r.f[0])) && (cur = start_curve(&r, t)) < 0)
			return -1;
		k = t->len[cur]++;
		if (k && v[0] <= t->deg[cur][k - 1])
			return tsv_fail(&r, "theta_h_deg must increase within a curve");
		t->deg[cur] = xreallocarray(t->deg[cur], (size_t)k + 1, sizeof(double));
		t->rgb[cur] = xreallocarray(t->rgb[cur], 3 * ((size_t)k + 1), sizeof(double));
		t->deg[cur][k] = v[0];
		memcpy(t->rgb[cur] + 3 * k, v + 1, 3 * sizeof(double));
	}
	tsv_close(&r);
	if (got < 0)
		return -1;
	ERRF_UNLESS(t->n, "%s: no curves", path);
	return 0;
}

void rho_tab_free(struct rho_tab *t)
{
	for (int m = 0; m < t->n; m++)
		free(t->name[m]), free(t->deg[m]), free(t->rgb[m]);
	free(t->name), free(t->len), free(t->deg), free(t->rgb);
	memset(t, 0, sizeof *t);
}

void rho_tab_resample(const struct rho_tab *t, const double *theta_h, int n, double *rho)
{
	int m, i, k, c;
	for (m = 0; m < t->n; m++)
		for (i = 0; i < n; i++) {
			double d = theta_h[i] * 180 / M_PI, *x = t->deg[m], *y = t->rgb[m], w;
			double *out = rho + 3 * ((size_t)m * n + i);
			int L = t->len[m];
			for (k = 0; k + 1 < L && x[k + 1] < d; k++)
				;
			if (L == 1 || d <= x[0]) {
				memcpy(out, y, 3 * sizeof *y);
				continue;
			}
			if (k + 1 >= L) {
				memcpy(out, y + 3 * (L - 1), 3 * sizeof *y);
				continue;
			}
			w = (d - x[k]) / (x[k + 1] - x[k]);
			for (c = 0; c < 3; c++)
				out[c] = (1 - w) * y[3 * k + c] + w * y[3 * (k + 1) + c];
		}
}
