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
 * max_tilt or a width out of reach at alignment levels up to reach (lobe_level). */
void target_table_read(const char *path, double max_tilt, double reach, struct target_table *tab);
void target_feature(const struct flake_target *t, double reach, double *f);
void target_from_feature(const double *f, double reach, struct flake_target *t);

/* Per-pixel targets as features (TARGET_FEATURES a pixel, lib/magnetic/lobe_inverse.h). */
struct target_image {
	int w, h;
	double *f;   /* w x h x TARGET_FEATURES */
};
/* Per-pixel targets from a bump map (central differences of channel 0, bump = its
 * range in pixels) or a normal map (RGB = (n + 1) / 2), a spread map (0 the
 * narrowest lobe, 1 the widest the model reaches at the pixel's tilt) and a tangent
 * map (RG = (t + 1) / 2; shorter than 0.25: no anisotropy). Dies naming the image
 * and pixel of a target out of reach. */
void target_maps_read(const char *height, const char *normals, const char *spread, const char *tangent,
                      double bump, double max_tilt, double reach, struct target_image *im);
/* A label image (grey levels k / 255 name the table's labels) and its table: one
 * target per label used, in the table's order, into tg; label gets each pixel's.
 * Returns their number. */
int target_labels_read(const char *labels, const char *table, double max_tilt, double reach,
                       struct target_image *im, int **label, struct flake_target *tg);

#endif
