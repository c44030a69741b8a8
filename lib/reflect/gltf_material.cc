// gltf_material.cc: glTF materials through libtinygltf (gltf_material.h). The
// images are not decoded here: an external texture is opened by its path, and an
// embedded one (a buffer view, a data URI) is kept encoded for OpenImageIO, so
// that the maps keep their depth and profile and are read a band at a time.
#include <tiny_gltf.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/stat.h>

#include "gltf_material.h"

using namespace tinygltf;

// Keeps an embedded image's bytes as they are; an external one is opened later
// by its path (tinygltf has read it already: its bytes are dropped)
static bool keep_encoded(Image *image, const int, std::string *, std::string *, int, int, const unsigned char *bytes,
                         int size, void *)
{
	if (image->uri.empty())
		image->image.assign(bytes, bytes + size);
	image->as_is = true;
	return true;
}

static std::string url_decode(const std::string &s)
{
	std::string o;
	for (size_t i = 0; i < s.size(); i++) {
		unsigned v;
		if (s[i] == '%' && i + 2 < s.size() && sscanf(s.substr(i + 1, 2).c_str(), "%2x", &v) == 1)
			o += (char)v, i += 2;
		else
			o += s[i];
	}
	return o;
}

static const char *ext_of(const std::string &mime, const std::vector<unsigned char> &b)
{
	if (mime == "image/png" || (b.size() > 4 && !memcmp(b.data(), "\x89PNG", 4)))
		return "png";
	if (mime == "image/jpeg" || (b.size() > 2 && b[0] == 0xff && b[1] == 0xd8))
		return "jpg";
	if (mime == "image/webp")
		return "webp";
	return NULL;
}

// The texture info's image as map m. 0, or -1 with err.
static int texture_map(const Model &md, const std::string &dir, int index, const char *role,
                       gltf_map *m, char *err, size_t errlen)
{
	if (index < 0)
		return 0;
	if ((size_t)index >= md.textures.size() || md.textures[index].source < 0 ||
	    (size_t)md.textures[index].source >= md.images.size()) {
		snprintf(err, errlen, "the %s texture (%d) has no image a reader can take (none, or only an extension's)",
		         role, index);
		return -1;
	}
	int src = md.textures[index].source;
	const Image &im = md.images[src];
	snprintf(m->name, sizeof m->name, "image %d%s%s%s", src, im.name.empty() ? "" : " (", im.name.c_str(),
	         im.name.empty() ? "" : ")");
	if (!im.uri.empty()) {
		std::string u = url_decode(im.uri);
		struct stat st;
		if (u.find("://") != std::string::npos) {
			snprintf(err, errlen, "the %s texture's image '%s' is not a local file", role, im.uri.c_str());
			return -1;
		}
		std::string p = u[0] == '/' ? u : dir + u;
		if (stat(p.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
			snprintf(err, errlen, "the %s texture's image '%s' is not there (%s)", role, im.uri.c_str(), p.c_str());
			return -1;
		}
		m->path = strdup(p.c_str());
		return m->path ? 0 : -1;
	}
	const char *e = ext_of(im.mimeType, im.image);
	if (!e || im.image.empty()) {
		snprintf(err, errlen, "the %s texture's %s is empty or of a type no reader takes (%s)", role, m->name,
		         im.mimeType.empty() ? "no MIME type" : im.mimeType.c_str());
		return -1;
	}
	snprintf(m->ext, sizeof m->ext, "%s", e);
	m->len = im.image.size();
	m->bytes = (unsigned char *)malloc(m->len);
	if (!m->bytes)
		return -1;
	memcpy(m->bytes, im.image.data(), m->len);
	return 0;
}

static double number(const Value &o, const char *key, double dflt)
{
	return o.Has(key) && o.Get(key).IsNumber() ? o.Get(key).GetNumberAsDouble() : dflt;
}

static int info_index(const Value &o, const char *key)
{
	return o.Has(key) && o.Get(key).IsObject() && o.Get(key).Has("index") ? o.Get(key).Get("index").GetNumberAsInt()
	                                                                      : -1;
}

static void factor3(gltf_map *m, const Value &o, const char *key, double dflt)
{
	for (int c = 0; c < 3; c++)
		m->factor[c] = (float)(o.Has(key) && o.Get(key).IsArray() && (int)o.Get(key).ArrayLen() > c
		                           ? o.Get(key).Get(c).GetNumberAsDouble()
		                           : dflt);
}

// The file, binary or text by its first four bytes. 0, or -1 with err.
static int load(const char *path, Model &md, char *err, size_t errlen)
{
	TinyGLTF loader;
	std::string e, w, p(path);
	unsigned char magic[4] = {0};
	FILE *f = fopen(path, "rb");
	if (!f) {
		snprintf(err, errlen, "cannot open: %s", strerror(errno));
		return -1;
	}
	size_t got = fread(magic, 1, 4, f);
	fclose(f);
	loader.SetImageLoader(keep_encoded, nullptr);
	bool ok = got == 4 && !memcmp(magic, "glTF", 4) ? loader.LoadBinaryFromFile(&md, &e, &w, p)
	                                                : loader.LoadASCIIFromFile(&md, &e, &w, p);
	if (!ok) {
		std::string why = e.empty() ? "not a glTF file" : e.substr(0, e.find('\n'));
		snprintf(err, errlen, "not a readable glTF file (%s)", why.c_str());
		return -1;
	}
	if (md.materials.empty()) {
		snprintf(err, errlen, "the glTF file has no material");
		return -1;
	}
	return 0;
}

// The material named (by name, else by index), or the only one. Its index, or -1 with err.
static int choose(const Model &md, const char *material, char *err, size_t errlen)
{
	int k = -1;
	if (!material) {
		if (md.materials.size() > 1) {
			std::string names;
			for (size_t i = 0; i < md.materials.size() && i < 6; i++)
				names += (i ? ", " : "") + (md.materials[i].name.empty() ? std::to_string(i) : md.materials[i].name);
			snprintf(err, errlen, "%zu materials (%s%s): choose one with --material NAME or INDEX",
			         md.materials.size(), names.c_str(), md.materials.size() > 6 ? ", ..." : "");
			return -1;
		}
		return 0;
	}
	char *end;
	long v = strtol(material, &end, 10);
	for (size_t i = 0; i < md.materials.size() && k < 0; i++)
		if (md.materials[i].name == material)
			k = (int)i;
	if (k < 0 && *material && !*end && v >= 0 && (size_t)v < md.materials.size())
		k = (int)v;
	if (k < 0)
		snprintf(err, errlen, "no material '%s' (it has %zu, 0 to %zu)", material, md.materials.size(),
		         md.materials.size() - 1);
	return k;
}

// KHR_materials_pbrSpecularGlossiness: diffuse, specular (RGB) and glossiness (A)
static int spec_gloss(const Model &md, const std::string &dir, const Value &o, gltf_material *g, char *err,
                      size_t errlen)
{
	g->specular = 1;
	factor3(&g->map[0], o, "diffuseFactor", 1);
	factor3(&g->map[1], o, "specularFactor", 1);
	for (int c = 0; c < 3; c++)
		g->map[2].factor[c] = (float)number(o, "glossinessFactor", 1);
	g->map[2].chan = 3;
	int rc = texture_map(md, dir, info_index(o, "diffuseTexture"), "diffuse", &g->map[0], err, errlen);
	int t = info_index(o, "specularGlossinessTexture");
	if (!rc)
		rc = texture_map(md, dir, t, "specular-glossiness", &g->map[1], err, errlen);
	if (!rc)
		rc = texture_map(md, dir, t, "specular-glossiness", &g->map[2], err, errlen);
	return rc;
}

// the core model: base colour, metallic (B) and roughness (G)
static int metal_rough(const Model &md, const std::string &dir, const PbrMetallicRoughness &pm, gltf_material *g,
                       char *err, size_t errlen)
{
	for (int c = 0; c < 3; c++) {
		g->map[0].factor[c] = pm.baseColorFactor.size() > (size_t)c ? (float)pm.baseColorFactor[c] : 1;
		g->map[1].factor[c] = (float)pm.metallicFactor;
		g->map[2].factor[c] = (float)pm.roughnessFactor;
	}
	g->map[1].chan = 2, g->map[2].chan = 1;
	int rc = texture_map(md, dir, pm.baseColorTexture.index, "base colour", &g->map[0], err, errlen);
	if (!rc)
		rc = texture_map(md, dir, pm.metallicRoughnessTexture.index, "metallic-roughness", &g->map[1], err, errlen);
	if (!rc)
		rc = texture_map(md, dir, pm.metallicRoughnessTexture.index, "metallic-roughness", &g->map[2], err, errlen);
	return rc;
}

int gltf_material_read(const char *path, const char *material, gltf_material *g, char *err, size_t errlen)
{
	Model md;
	std::string p(path);
	int k, rc;
	memset(g, 0, sizeof *g);
	if (load(path, md, err, errlen) < 0 || (k = choose(md, material, err, errlen)) < 0)
		return -1;
	const Material &mt = md.materials[k];
	std::string dir = p.find('/') == std::string::npos ? "" : p.substr(0, p.rfind('/') + 1);
	snprintf(g->name, sizeof g->name, "%s", mt.name.empty() ? std::to_string(k).c_str() : mt.name.c_str());
	for (int i = 0; i < 3; i++)
		g->map[i].factor[0] = g->map[i].factor[1] = g->map[i].factor[2] = 1, g->map[i].chan = -1;
	auto sg = mt.extensions.find("KHR_materials_pbrSpecularGlossiness");
	if (sg != mt.extensions.end() && sg->second.IsObject())
		rc = spec_gloss(md, dir, sg->second, g, err, errlen);
	else
		rc = metal_rough(md, dir, mt.pbrMetallicRoughness, g, err, errlen);
	if (rc)
		gltf_material_free(g);
	return rc;
}

void gltf_material_free(gltf_material *g)
{
	for (int i = 0; i < 3; i++) {
		free(g->map[i].path), g->map[i].path = NULL;
		free(g->map[i].bytes), g->map[i].bytes = NULL;
	}
}
