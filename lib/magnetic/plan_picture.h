/* plan_picture.h: a planned print as a picture (field-plan --predict). */
#ifndef APPFAB_PLAN_PICTURE_H
#define APPFAB_PLAN_PICTURE_H
#include "target_table.h"

/* The plan under point lights (elevations 30, 50, 70 degrees down the rows,
 * azimuths 0, 90, 180, 270 across), seen from above, written to PATH: a picture of
 * the model of lib/magnetic/lobe_model.h, not a measurement. label gives each
 * pixel's pass row in plan (PLAN_CHANNELS a row, after the reset). -1, with
 * "PATH: what is wrong" in err, when it cannot be written. */
int plan_predict_picture(const char *path, const struct target_image *im, const int *label, const double *plan,
                         double full_mt, char *err, size_t errlen);

#endif
