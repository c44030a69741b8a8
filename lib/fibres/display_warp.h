/* display_warp.h: the display warp of thesis 4.5.1: which fibre lights each projector pixel
 * on the base, and which fibre each surface texel sees. */
#ifndef APPFAB_WARP_H
#define APPFAB_WARP_H

struct warp_fibre {
	double base[2], uv[2], hex[6][2], transmission;
};

struct warp {
	struct warp_fibre *f;
	int n;
	double lo[2], hi[2], cell;      /* a bucket grid over the base */
	int bw, bh, *start, *list;
	double ulo[2], uhi[2], ucell;   /* and one over (u, v) */
	int uw, uh, *ustart, *ulist;
};

void warp_init(struct warp *w, struct warp_fibre *f, int n);
void warp_free(struct warp *w);
/* The fibre whose base hexagon holds (x, y), or -1 (cladding). */
int warp_at_base(const struct warp *w, double x, double y);
/* The fibre nearest (u, v) within `reach` (in (u, v) units), or -1. */
int warp_at_uv(const struct warp *w, double u, double v, double reach);
/* Bilinear sample of an interleaved image (nch channels) at continuous pixel
 * coordinates (x right, y down, pixel centres at +0.5), clamped at the edges. */
void warp_sample(const float *img, int W, int H, int nch, double x, double y, float *out);

#endif
