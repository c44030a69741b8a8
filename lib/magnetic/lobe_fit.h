/* lobe_fit.h: the lobe model's constants fitted to a user's own swatches
 * (formats/field-plan.md, Swatch measurements): the width is linear in the unaligned
 * width, its drop with the field, its growth with tilt and the spiral's widening,
 * and the line field's polar ratio in its own constant, so both are least squares.
 * A constant whose term the swatches do not vary keeps the thesis's reading and is
 * marked assumed. */
#ifndef APPFAB_LOBE_FIT_H
#define APPFAB_LOBE_FIT_H

#include <stddef.h>

#include "lobe_model.h"

struct lobe_fit_stats {
	int swatches, lines;
	double width_rms_deg, ratio_rms;
};

/* Reads the swatch TSV and fits; 0, or -1 with a message in err naming file and
 * line for a malformed row, and the file when too few swatches or nothing fits. */
int lobe_fit(const char *path, struct lobe_constants *k, struct lobe_fit_stats *st, char *err, size_t errlen);

#endif
