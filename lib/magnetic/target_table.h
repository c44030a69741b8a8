/* target_table.h: field-plan's targets: the table that goes with a label image
 * (formats/field-plan.md), and the feature vectors that targets are clustered by. */
#ifndef APPFAB_FLAKE_TARGETS_H
#define APPFAB_FLAKE_TARGETS_H

#include <stddef.h>

#include "lobe_inverse.h"

/* unit normal (3), the width above the narrowest reachable at the normal's tilt in
 * radians (1), the tangent's doubled angle (2) */
#define TARGET_FEATURES 6

struct target_table {
	int n;
	int label[256];
	struct flake_target t[256];
};

/* Reads the table; 0, or -1 with file and line in err on a malformed row, a tilt
 * beyond max_tilt or a width out of reach at alignment levels up to reach
 * (lobe_level). */
int target_table_read(const char *path, double max_tilt, double reach, struct target_table *tab, char *err,
                      size_t errlen);
void target_feature(const struct flake_target *t, double reach, double *f);
void target_from_feature(const double *f, double reach, struct flake_target *t);

/* Per-pixel targets as features (TARGET_FEATURES a pixel, lib/magnetic/lobe_inverse.h). */
struct target_image {
	int w, h;
	double *f;   /* w x h x TARGET_FEATURES */
};
/* The maps a target comes from: a bump map (height) or a normal map, and
 * optionally a spread and a tangent map. */
struct target_maps_opts {
	const char *height, *normals, *spread, *tangent;
	double bump;       /* the bump map's range in pixels */
	double max_tilt;   /* degrees */
	double reach;      /* the alignment level reached (lobe_level) */
};
/* Per-pixel targets from a bump map (central differences of channel 0, bump = its
 * range in pixels) or a normal map (RGB = (n + 1) / 2), a spread map (0 the
 * narrowest lobe, 1 the widest the model reaches at the pixel's tilt) and a tangent
 * map (RG = (t + 1) / 2; shorter than 0.25: no anisotropy). 0, or -1 naming the
 * image and pixel of a target out of reach. */
int target_maps_read(const struct target_maps_opts *o, struct target_image *im, char *err, size_t errlen);
/* A label image (grey levels k / 255 name the table's labels) and its table: one
 * target per label used, in the table's order, into tg; label gets each pixel's.
 * Returns their number, or -1 with the message in err. */
int target_labels_read(const char *labels, const char *table, double max_tilt, double reach,
                       struct target_image *im, int **label, struct flake_target *tg, char *err, size_t errlen);

#endif
