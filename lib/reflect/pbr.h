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

/* The maps as the GGX parameters of rho-sample: per pixel kd and f0 (RGB, linear)
 * and the perceptual roughness r (alpha = r^2). */
struct pbr_params {
	int w, h;
	float *kd, *f0, *r;   /* w h 3, w h 3, w h */
	long clamped;         /* pixels whose roughness was raised to PBR_MIN_ROUGHNESS */
};

/* What the user gave: for each map a file (any format OpenImageIO reads) or a
 * constant (the argument is a number, or R,G,B for a colour). colour is the base
 * colour (metallic) or diffuse colour (specular); second the metallic map or the
 * specular colour; rough the roughness or, with gloss set, the glossiness map. */
struct pbr_inputs {
	int convention, encoding, gloss;
	const char *colour, *second, *rough;
};

/* Reads and checks the maps: equal sizes, finite values in [0, 1], grey maps where
 * a scalar is wanted. 0, or -1 with "INPUT: what is wrong" in err. */
int pbr_params_read(const struct pbr_inputs *in, struct pbr_params *p, char *err, size_t errlen);
void pbr_params_free(struct pbr_params *p);

/* The svBRDF: rho is linear in kd and f0 for a fixed roughness, so the basis is
 * one diffuse curve per channel and, per roughness node, one specular curve per
 * channel and one Fresnel curve; a pixel interpolates between its two nodes.
 * When the maps hold at most levels distinct roughness values, the nodes are
 * those values and every pixel is exact. The basis is scaled so that the weights
 * sum to 1 with a black material. Refuses (naming name, the maps) before
 * allocating the weights when they would need more than max_bytes. Returns the
 * basis size, or -1 with err. */
int pbr_svbrdf(const struct pbr_params *p, int levels, const struct reduction *red, int nsamples,
               double max_bytes, const char *name, struct curves *basis, float **weights, char *err, size_t errlen);

#endif
