/* target_cells.h: targets at the printable pitch. The thesis's prints resolve about
 * 250 um (3.8: stripes of 250 um keep their contrast, 200 um do not), so a mask
 * pixel finer than that is planned as part of a cell of k x k pixels: one pass per
 * cell, and a warning where the target changes within a cell. */
#ifndef APPFAB_TARGET_CELLS_H
#define APPFAB_TARGET_CELLS_H

#include "target_table.h"

/* Detail below the pitch: a cell whose normals spread more than this from their mean. */
#define CELL_DETAIL_DEG 5.0

struct cell_detail {
	long cells, detailed;   /* cells, and those with detail below the pitch */
	double worst_deg;       /* the largest spread, at pixel (x, y) */
	int x, y;
};

/* The mean target of each k x k cell (the last row and column of cells may be
 * partial) into cells, and how much detail the cells lose. */
void target_cells(const struct target_image *im, int k, struct target_image *cells, struct cell_detail *d);
/* Each pixel takes its cell's label. */
void cells_expand(const int *cell_label, int k, int w, int h, int *label);
/* For a label image planned as it is: pixels in regions narrower than k pixels
 * across (runs along a row or a column between two other labels); cells counts the
 * pixels. */
void labels_detail(const int *label, int w, int h, int k, struct cell_detail *d);
/* Plans a map target: k-means of the cells into at most levels targets (seeded, so
 * the same map gives the same plan), optionally dithered across the cells; each of
 * the w x h pixels of label takes its cell's target; tg gets the targets at lobe
 * level. Returns how many. */
int target_cells_plan(const struct target_image *im, int k, int levels, int dither, double level, int *label,
                      struct flake_target *tg, struct cell_detail *d);

#endif
