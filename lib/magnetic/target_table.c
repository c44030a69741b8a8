/* target_table.c: target tables and features. A tangent is a line, not an arrow
 * (phi and phi + 180 degrees are one target), hence its doubled angle; its weight of
 * 0.5 makes a stretched and a round lobe as far apart as normals 30 degrees apart. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "target_table.h"
#include "tsv.h"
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
void target_table_read(const char *path, double max_tilt, double imax, struct target_table *tab)
{
	struct tsv t;
	int i;
	tsv_open(&t, path);
	if (!t.nhead || strcmp(t.head[0], "label"))
		tsv_die(&t, "not a target table (header label tilt_deg azimuth_deg width_deg tangent_deg)");
	tab->n = 0;
	while (tsv_row(&t)) {
		double lab, tilt, az, w, tg, lo, hi;
		struct flake_target *q = tab->t + tab->n;
		if (t.nf > 5)
			tsv_die(&t, "more than 5 fields");
		lab = tsv_num(&t, 0, 0), tilt = tsv_num(&t, 1, 0), az = tsv_num(&t, 2, 0);
		w = tsv_num(&t, 3, 1), tg = tsv_num(&t, 4, 1);
		if (lab != floor(lab) || lab < 0 || lab > 255)
			tsv_die(&t, "label %g is not an integer in 0..255", lab);
		for (i = 0; i < tab->n; i++)
			if (tab->label[i] == (int)lab)
				tsv_die(&t, "label %d appears twice", (int)lab);
		if (!(tilt >= 0 && tilt <= max_tilt))
			tsv_die(&t, "tilt %g degrees is outside [0, %g] (--max-tilt)", tilt, max_tilt);
		target_width_range(tilt, imax, &lo, &hi);
		if (!isnan(w) && (w < lo - 1e-6 || w > hi + 1e-6))
			tsv_die(&t, "lobe width %g degrees is out of reach at tilt %g (%.2f to %.2f)", w, tilt, lo, hi);
		tilt *= M_PI / 180, az *= M_PI / 180;
		q->n[0] = sin(tilt) * cos(az), q->n[1] = sin(tilt) * sin(az), q->n[2] = cos(tilt);
		q->width = isnan(w) ? 0 : w;
		q->aniso = !isnan(tg);
		q->phi = isnan(tg) ? 0 : tg * M_PI / 180;
		tab->label[tab->n++] = (int)lab;
	}
	tsv_close(&t);
	if (!tab->n)
		die("%s: no targets", path);
}
