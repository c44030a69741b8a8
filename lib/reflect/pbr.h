/* pbr.h: parametric texture maps (the metallic/roughness and specular/glossiness
 * conventions of PBR texture sets) as svBRDFs over a small exact basis
 * (formats/svbrdf.md, Parametric maps). */
#ifndef APPFAB_PBR_H
#define APPFAB_PBR_H

#include <stddef.h>

#include "rho.h"
#include "svbrdf.h"

enum { PBR_METALLIC, PBR_SPECULAR };
enum { PBR_ENC_AUTO, PBR_ENC_SRGB, PBR_ENC_LINEAR };

/* Perceptual roughness below this is raised to it: GGX narrower than alpha =
 * 0.045^2 is a highlight the theta_h cells cannot hold (Filament clamps the same). */
#define PBR_MIN_ROUGHNESS 0.045

/* A window of the maps as the GGX parameters of rho-sample: per pixel kd and f0
 * (RGB, linear) and the perceptual roughness r (alpha = r^2). */
struct pbr_params {
	int w, h;
	float *kd, *f0, *r;   /* w h 3, w h 3, w h */
	long clamped;         /* pixels whose roughness was raised to PBR_MIN_ROUGHNESS */
	long outside[2];      /* pixels of the colour maps whose profile puts them outside
	                         sRGB's gamut, clipped to it */
};

/* What the user gave: for each map a file (any format OpenImageIO reads) or a
 * constant (the argument is a number, or R,G,B for a colour). colour is the base
 * colour (metallic) or diffuse colour (specular); second the metallic map or the
 * specular colour; rough the roughness or, with gloss set, the glossiness map. */
struct pbr_inputs {
	int convention, encoding, gloss;
	const char *colour, *second, *rough;
	/* a glTF material's: an image embedded in the file for map k (bytes[k], len[k]
	 * bytes of format ext[k]; the argument then only names it), and factors
	 * multiplied into each map's decoded values (factor[k] all 1 unless factored) */
	const unsigned char *bytes[3];
	size_t len[3];
	const char *ext[3];
	int factored;
	float factor[3][3];
};

/* Rows read from a map at once: a band of the widest maps in a few MiB. */
#define PBR_BAND 32

/* The maps, open: pixels are read a band of rows at a time, so a map of any size
 * passes through a few rows of memory. */
struct pbr_map;
struct pbr_maps {
	const struct pbr_inputs *in;
	struct pbr_map *m[3];
	int w, h, srgb[2];
	char profile[2][128]; /* the colour maps' embedded ICC profiles, named ("" for none) */
};

/* Opens the maps and checks that they have one size. 0, or -1 with "INPUT: what is
 * wrong" in err. */
int pbr_maps_open(const struct pbr_inputs *in, struct pbr_maps *mp, char *err, size_t errlen);
void pbr_maps_close(struct pbr_maps *mp);
/* The window of w x h pixels at (x0, y0), checked: finite values in [0, 1], grey
 * maps where a scalar is wanted (pixels named in the whole map's coordinates).
 * Windows are read top to bottom. 0, or -1 with err. */
int pbr_params_read(struct pbr_maps *mp, int x0, int y0, int w, int h, struct pbr_params *p, char *err,
                    size_t errlen);
void pbr_params_free(struct pbr_params *p);

/* The basis: rho is linear in kd and f0 for a fixed roughness, so it is one diffuse
 * curve per channel and, per roughness node, one specular curve per channel and one
 * Fresnel curve, then black; a pixel interpolates between its two nodes. When the
 * maps hold at most levels distinct roughness values, the nodes are those values
 * and every pixel is exact. The curves are scaled by S so that the weights sum to 1
 * with black. keep marks the materials some pixel uses (the others are left out). */
#define PBR_MAX_LEVELS 64
struct pbr_basis {
	int K, M, used;
	double node[PBR_MAX_LEVELS], S;
	int keep[3 + 4 * PBR_MAX_LEVELS + 1];
};

/* Scans all of the maps (twice, a band at a time) for the nodes, the scale and the
 * materials used, and reduces the curves into basis (labels, meta scale and nodes).
 * 0, or -1 with err. */
int pbr_basis_scan(struct pbr_maps *mp, int levels, const struct reduction *red, int nsamples, struct pbr_basis *b,
                   struct curves *basis, char *err, size_t errlen);
/* The same numbers from a basis pbr-svbrdf wrote (frame 1: its labels and meta
 * scale and nodes), so that tiles of one image share one basis. 0, or -1 with err. */
int pbr_basis_from_curves(const struct curves *basis, struct pbr_basis *b, char *err, size_t errlen);
/* Every pixel's weights over the materials b keeps, p->w x p->h x b->used. -1 with
 * err (naming the pixel at (x0, y0) + its place) when a pixel needs a material b
 * lacks or more than its scale: the basis was made from other maps. */
int pbr_weights(const struct pbr_basis *b, const struct pbr_params *p, int x0, int y0, float *w, char *err,
                size_t errlen);

#endif
