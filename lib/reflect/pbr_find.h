/* pbr_find.h: the maps pbr-svbrdf reads, found from what users have: a folder of
 * texture maps as texture sites ship them (found by the tags in their file names,
 * as Blender's Node Wrangler finds them), or a glTF material (gltf_material.h). */
#ifndef APPFAB_PBR_FIND_H
#define APPFAB_PBR_FIND_H
#include <stddef.h>

#include "gltf_material.h"
#include "pbr.h"

/* The roles a map plays, as pbr-svbrdf's options name them. */
enum { PBR_R_BASE, PBR_R_METAL, PBR_R_ROUGH, PBR_R_DIFFUSE, PBR_R_SPECULAR, PBR_R_GLOSS, PBR_R_COUNT };
extern const char *const pbr_role_name[PBR_R_COUNT]; /* "base colour", ... */
extern const char *const pbr_role_option[PBR_R_COUNT]; /* "--base-color", ... */

struct pbr_found {
	/* each role's map (a file, FILE:C for a channel, or a constant), or NULL */
	char *role[PBR_R_COUNT];
	/* how each was found, for the summary: "rock_arm_4k.jpg, packed (orm)" */
	char how[PBR_R_COUNT][160];
	struct gltf_material gm; /* a glTF file's: embedded images and factors */
	int gltf;
};

/* The maps at path: a folder (every file whose extension OpenImageIO reads and
 * whose name carries a role's tag; the tokens the files' names share at their
 * start, the material's name, are no tag) or a .gltf/.glb file's material
 * (material: its name or index, or NULL). given holds the roles the user named
 * (NULL for none): a role given is not looked for, nor its convention's other
 * members when the user chose the other convention. A folder with no metallic
 * map is a dielectric: metallic 0. 0, or -1 with "PATH: what is wrong". */
int pbr_find(const char *path, const char *material, const char *const given[PBR_R_COUNT], struct pbr_found *f,
             char *err, size_t errlen);
/* Points the empty roles of role[] at f's, and in's maps' embedded images and
 * factors at f's glTF material's where the map came from it. */
void pbr_found_apply(const struct pbr_found *f, const char *role[PBR_R_COUNT]);
void pbr_found_inputs(const struct pbr_found *f, struct pbr_inputs *in);
/* One line on stderr: the maps found and used, by file name ("pbr-svbrdf: DIR: base
 * colour rock_diff_4k.jpg, metallic 0 (no metallic map: a dielectric), ..."). */
void pbr_found_say(const struct pbr_found *f, const char *const role[PBR_R_COUNT], const char *path);
void pbr_found_free(struct pbr_found *f);

#endif
