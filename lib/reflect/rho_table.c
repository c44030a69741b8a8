/* rho_table.c: tabulated rho curves. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "brdf_table.h"
#include "rho_table.h"
#include "util.h"

void rho_tab_read(const char *path, struct rho_tab *t)
{
	FILE *fp = fopen(path, "r");
	char *line = NULL, *f[5], *p, *end;
	size_t cap = 0;
	int lineno = 1, k, cur = -1;
	if (!fp)
		die("%s: cannot open: %s", path, strerror(errno));
	if (getline(&line, &cap, fp) <= 0)
		die("%s: empty input", path);
	line[strcspn(line, "\r\n")] = '\0';
	if (strcmp(line, "name\ttheta_h_deg\tR\tG\tB"))
		die("%s: line 1: header must be 'name theta_h_deg R G B' (tab separated)", path);
	while (getline(&line, &cap, fp) > 0) {
		double v[4];
		lineno++;
		line[strcspn(line, "\r\n")] = '\0';
		if (!*line)
			continue;
		for (k = 0, p = line; k < 5; k++) {
			f[k] = p;
			p = strchr(p, '\t');
			if (!p && k < 4)
				die("%s: line %d: %d fields, expected 5", path, lineno, k + 1);
			if (p)
				*p++ = '\0';
		}
		if (p)
			die("%s: line %d: more than 5 fields", path, lineno);
		for (k = 0; k < 4; k++) {
			errno = 0;
			v[k] = strtod(f[k + 1], &end);
			if (end == f[k + 1] || *end || !isfinite(v[k]))
				die("%s: line %d: '%s' is not a finite number", path, lineno, f[k + 1]);
		}
		if (v[0] < 0 || v[0] > 90)
			die("%s: line %d: theta_h_deg %g is outside [0, 90]", path, lineno, v[0]);
		if (v[1] < 0 || v[2] < 0 || v[3] < 0)
			die("%s: line %d: negative reflectance", path, lineno);
		if (cur < 0 || strcmp(t->name[cur], f[0])) {
			char *lab = label_from_name(f[0]);
			for (k = 0; k < t->n; k++)
				if (!strcmp(t->name[k], lab))
					die("%s: line %d: curve '%s' is not contiguous", path, lineno, f[0]);
			cur = t->n++;
			t->name = xreallocarray(t->name, (size_t)t->n, sizeof *t->name);
			t->len = xreallocarray(t->len, (size_t)t->n, sizeof *t->len);
			t->deg = xreallocarray(t->deg, (size_t)t->n, sizeof *t->deg);
			t->rgb = xreallocarray(t->rgb, (size_t)t->n, sizeof *t->rgb);
			t->name[cur] = lab;
			t->len[cur] = 0;
			t->deg[cur] = NULL;
			t->rgb[cur] = NULL;
		}
		k = t->len[cur]++;
		if (k && v[0] <= t->deg[cur][k - 1])
			die("%s: line %d: theta_h_deg must increase within a curve", path, lineno);
		t->deg[cur] = xreallocarray(t->deg[cur], (size_t)k + 1, sizeof(double));
		t->rgb[cur] = xreallocarray(t->rgb[cur], 3 * ((size_t)k + 1), sizeof(double));
		t->deg[cur][k] = v[0];
		memcpy(t->rgb[cur] + 3 * k, v + 1, 3 * sizeof(double));
	}
	if (!t->n)
		die("%s: no curves", path);
	free(line);
	fclose(fp);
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
