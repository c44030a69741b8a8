/* target_table.h: field-plan's targets: the table that goes with a label image
 * (formats/field-plan.md), and the feature vectors that targets are clustered by. */
#ifndef APPFAB_FLAKE_TARGETS_H
#define APPFAB_FLAKE_TARGETS_H

#include "lobe_inverse.h"

/* unit normal (3), the width above the narrowest reachable at the normal's tilt in
 * radians (1), the tangent's doubled angle (2) */
#define TARGET_FEATURES 6

struct target_table {
	int n;
	int label[256];
	struct flake_target t[256];
};

/* Reads the table; dies with file and line on a malformed row, a tilt beyond
 * max_tilt or a width out of reach at intensities up to imax. */
void target_table_read(const char *path, double max_tilt, double imax, struct target_table *tab);
void target_feature(const struct flake_target *t, double imax, double *f);
void target_from_feature(const double *f, double imax, struct flake_target *t);

#endif
