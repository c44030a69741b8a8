/* gltf_material.h: one material of a glTF file (.gltf or .glb) as the three maps
 * pbr-svbrdf reads, through Debian's libtinygltf (lib/reflect/gltf_material.cc, a
 * thin C++ bridge). glTF's metallic-roughness material, or its
 * KHR_materials_pbrSpecularGlossiness one; texture coordinates and transforms are
 * not applied: the maps are the texture images, as a folder of maps gives them. */
#ifndef APPFAB_GLTF_MATERIAL_H
#define APPFAB_GLTF_MATERIAL_H
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A map: a texture image, in a file beside the glTF (path) or embedded in it
 * (bytes, len, of the format ext), read from channel chan (-1: its colour) and
 * multiplied by factor; or no texture (path and bytes NULL): the factor alone. */
struct gltf_map {
	char *path;
	unsigned char *bytes;
	size_t len;
	char ext[8];
	char name[96]; /* "image 2 (rock_albedo)": for messages */
	int chan;
	float factor[3];
};

/* colour: base colour (or diffuse); second: metallic (or specular colour); rough:
 * roughness (or glossiness, with specular set). */
struct gltf_material {
	int specular;
	char name[128];
	struct gltf_map map[3];
};

/* The material named material (its name or index; NULL: the file's only one) of
 * the glTF file at path. 0, or -1 with "what is wrong" in err (the caller names
 * the file). */
int gltf_material_read(const char *path, const char *material, struct gltf_material *g, char *err, size_t errlen);
void gltf_material_free(struct gltf_material *g);

#ifdef __cplusplus
}
#endif
#endif
