/* plan_picture.c: what a plan is predicted to look like, to look at before printing. */
#include <math.h>
#include <stdlib.h>

#include "lobe_model.h"
#include "picture.h"
#include "plan_picture.h"
#include "util.h"

/* The planned print under point lights (elevations 30, 50, 70 degrees down the rows,
 * azimuths 0, 90, 180, 270 across), seen from above: a picture of the model of
 * lib/magnetic/lobe_model.h, fitted to reported figures, not a measurement. */
int plan_predict_picture(const char *path, const struct target_image *im, const int *label, const double *plan,
                         double full_mt, char *err, size_t errlen)
{
	static const double elev[3] = {30, 50, 70}, azim[4] = {0, 90, 180, 270};
	int W = im->w, H = im->h, pad = 4, GW = 4 * (W + pad) + pad, GH = 3 * (H + pad) + pad, i, j, x, y;
	float *px = xcalloc((size_t)GW * GH * 3, sizeof *px);
	char werr[256];
	for (i = 0; i < 3; i++)
		for (j = 0; j < 4; j++) {
			double e = elev[i] * M_PI / 180, a = azim[j] * M_PI / 180;
			double l[3] = {cos(e) * cos(a), cos(e) * sin(a), sin(e)}, h[3] = {l[0], l[1], l[2] + 1}, len;
			len = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
			h[0] /= len, h[1] /= len, h[2] /= len;
			for (y = 0; y < H; y++)
				for (x = 0; x < W; x++) {
					struct pass ps;
					struct lobe lb;
					char why[64];
					float *o = px + 3 * ((size_t)(pad + i * (H + pad) + y) * GW + pad + j * (W + pad) + x);
					pass_from_row(plan + (size_t)(label[(size_t)y * W + x] + 1) * PLAN_CHANNELS, &ps, why, sizeof why);
					lobe_from_pass(&ps, full_mt, &lb);
					o[0] = o[1] = o[2] = (float)(0.03 + 0.9 * lobe_eval(&lb, h));
				}
		}
	int rc = image_write_atomic(path, GW, GH, 3, px, 8, werr, sizeof werr);
	if (rc < 0)
		snprintf(err, errlen, "%s: %s", path, werr);
	free(px);
	return rc < 0 ? -1 : 0;
}
