/* target_table.c: target tables and features. A tangent is a line, not an arrow
 * (phi and phi + 180 degrees are one target), hence its doubled angle; its weight of
 * 0.5 makes a stretched and a round lobe as far apart as normals 30 degrees apart. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "target_table.h"
#include "util.h"

#define TANGENT_WEIGHT 0.5

/* Widths are kept relative to the narrowest at each tilt, so that a cluster of
 * narrowest lobes at varied tilts stays the narrowest at its mean tilt. */
void target_feature(const struct flake_target *t, double imax, double *f)
{
	double lo, hi;
	target_width_range(target_tilt_deg(t->n), imax, &lo, &hi);
	memcpy(f, t->n, 3 * sizeof *f);
	f[3] = fmax(0, t->width - lo) * M_PI / 180;
	f[4] = t->aniso ? TANGENT_WEIGHT * cos(2 * t->phi) : 0;
	f[5] = t->aniso ? TANGENT_WEIGHT * sin(2 * t->phi) : 0;
}

void target_from_feature(const double *f, double imax, struct flake_target *t)
{
	double l = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]), lo, hi;
	t->n[0] = f[0] / l, t->n[1] = f[1] / l, t->n[2] = f[2] / l;
	target_width_range(target_tilt_deg(t->n), imax, &lo, &hi);
	t->width = lo + f[3] * 180 / M_PI;
	/* a cluster is stretched when most of its weight is */
	t->aniso = hypot(f[4], f[5]) > TANGENT_WEIGHT / 2;
	t->phi = atan2(f[5], f[4]) / 2;
}

/* A number, or "-" for none (NAN). */
static double field(char **s, const char *path, int lineno, int k, int dash_ok)
{
	char *end;
	double v;
	*s += strspn(*s, " \t");
	if (dash_ok && **s == '-' && strchr(" \t\r\n", (*s)[1])) {
		(*s)++;
		return NAN;
	}
	errno = 0;
	v = strtod(*s, &end);
	if (end == *s || !isfinite(v))
		die("%s: line %d: field %d is not a number%s", path, lineno, k, dash_ok ? " or -" : "");
	*s = end;
	return v;
}

void target_table_read(const char *path, double max_tilt, double imax, struct target_table *tab)
{
	FILE *fp = fopen(path, "r");
	char *line = NULL, *s;
	size_t cap = 0;
	int lineno = 1, i;
	if (!fp)
		die("%s: cannot open: %s", path, strerror(errno));
	if (getline(&line, &cap, fp) <= 0 || strncmp(line, "label\t", 6))
		die("%s: line 1: not a target table (header label tilt_deg azimuth_deg width_deg tangent_deg)", path);
	tab->n = 0;
	while (getline(&line, &cap, fp) > 0) {
		double lab, tilt, az, w, tg, lo, hi;
		struct flake_target *t = tab->t + tab->n;
		lineno++;
		if (!line[strspn(line, " \t\r\n")])
			continue;
		s = line;
		lab = field(&s, path, lineno, 1, 0), tilt = field(&s, path, lineno, 2, 0);
		az = field(&s, path, lineno, 3, 0), w = field(&s, path, lineno, 4, 1), tg = field(&s, path, lineno, 5, 1);
		if (s[strspn(s, " \t\r\n")])
			die("%s: line %d: more than 5 fields", path, lineno);
		if (lab != floor(lab) || lab < 0 || lab > 255)
			die("%s: line %d: label %g is not an integer in 0..255", path, lineno, lab);
		for (i = 0; i < tab->n; i++)
			if (tab->label[i] == (int)lab)
				die("%s: line %d: label %d appears twice", path, lineno, (int)lab);
		if (!(tilt >= 0 && tilt <= max_tilt))
			die("%s: line %d: tilt %g degrees is outside [0, %g] (--max-tilt)", path, lineno, tilt, max_tilt);
		target_width_range(tilt, imax, &lo, &hi);
		if (!isnan(w) && (w < lo - 1e-6 || w > hi + 1e-6))
			die("%s: line %d: lobe width %g degrees is out of reach at tilt %g (%.2f to %.2f)", path, lineno,
			    w, tilt, lo, hi);
		tilt *= M_PI / 180, az *= M_PI / 180;
		t->n[0] = sin(tilt) * cos(az), t->n[1] = sin(tilt) * sin(az), t->n[2] = cos(tilt);
		t->width = isnan(w) ? 0 : w;
		t->aniso = !isnan(tg);
		t->phi = isnan(tg) ? 0 : tg * M_PI / 180;
		tab->label[tab->n++] = (int)lab;
	}
	free(line);
	fclose(fp);
	if (!tab->n)
		die("%s: no targets", path);
}
