/* pbr_find.c: see pbr_find.h. A file's name is cut into tokens as Node Wrangler
 * cuts it (no extension, no digits, camelCase and _ . - # and spaces split, lower
 * case), and a role's tag must be a whole token: "metal" in "metal_plate_diff"
 * would otherwise be a metallic map, so the tokens every file's name starts with
 * (the material's name) are dropped first. */
#include <ctype.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "image_io.h"
#include "pbr_find.h"
#include "util.h"

const char *const pbr_role_name[PBR_R_COUNT] = {"base colour", "metallic",  "roughness",
                                              "diffuse",     "specular", "glossiness"};
const char *const pbr_role_option[PBR_R_COUNT] = {"--base-color", "--metallic", "--roughness",
                                                "--diffuse",    "--specular", "--glossiness"};

/* The slots a folder's files fill: the roles a single map plays, and packed maps. */
enum { S_BASE, S_METAL, S_ROUGH, S_GLOSS, S_SPEC, S_ORM, S_MASK, S_SPECGLOSS, S_SLOTS };
static const char *const slot_name[S_SLOTS] = {"base colour", "metallic", "roughness", "glossiness", "specular",
                                               "packed metallic-roughness (orm, arm)", "mask (Unity's)",
                                               "packed specular-glossiness"};
static const char *const tags[S_SPEC + 1][8] = {
	{"basecolor", "albedo", "diffuse", "diff", "col", "color", "colour", NULL},
	{"metallic", "metalness", "metal", "mtl", NULL},
	{"roughness", "rough", "rgh", NULL},
	{"gloss", "glossiness", "smoothness", NULL},
	{"specular", "specularity", "spec", "spc", NULL},
};
static const char *const packed_tags[] = {"orm", "arm", "metallicroughness", "occlusionroughnessmetallic", NULL};

enum { MAXTOK = 24 };
struct name {
	char *file;
	char *tok[MAXTOK];
	int n;
};

static void tokens(const char *file, struct name *nm)
{
	char buf[512], *p, *q;
	const char *dot = strrchr(file, '.');
	size_t len = dot ? (size_t)(dot - file) : strlen(file), j = 0;
	for (size_t i = 0; i < len && j + 2 < sizeof buf; i++) {
		unsigned char c = (unsigned char)file[i];
		if (isdigit(c))
			continue;
		/* camelCase: a capital after a small letter starts a token */
		if (isupper(c) && i > 0 && islower((unsigned char)file[i - 1]))
			buf[j++] = ' ';
		buf[j++] = strchr("_.-# ", c) ? ' ' : (char)tolower(c);
	}
	buf[j] = 0;
	nm->n = 0;
	for (p = strtok_r(buf, " ", &q); p && nm->n < MAXTOK; p = strtok_r(NULL, " ", &q))
		nm->tok[nm->n++] = xstrdup(p);
}


static int tag_at(const struct name *nm, int i, const char *const *list)
{
	for (int t = 0; list[t]; t++)
		if (!strcmp(nm->tok[i], list[t]))
			return 1;
	return 0;
}

static int has(const struct name *nm, int from, const char *const *list)
{
	for (int i = from; i < nm->n; i++)
		if (tag_at(nm, i, list))
			return 1;
	return 0;
}

/* A metallic tag and a roughness tag side by side (metallic_roughness,
 * metallicRoughness, rough-metal): a packed map, not "metal_plate_rough". */
static int has_pair(const struct name *nm, int from)
{
	for (int i = from; i + 1 < nm->n; i++)
		if ((tag_at(nm, i, tags[S_METAL]) && tag_at(nm, i + 1, tags[S_ROUGH])) ||
		    (tag_at(nm, i, tags[S_ROUGH]) && tag_at(nm, i + 1, tags[S_METAL])))
			return 1;
	return 0;
}

/* The slot a file's name fills, or -1 for none. Names put the role after the
 * material's (Metal_Plate_BaseColor, rock_color_rough): of two roles' tags, the
 * last one counts. */
static int slot_of(const struct name *nm, int from)
{
	int s, i;
	if (has(nm, from, packed_tags) || has_pair(nm, from))
		return S_ORM;
	if (has(nm, from, (const char *const[]){"mask", NULL}))
		return S_MASK;
	if (has(nm, from, tags[S_SPEC]) && has(nm, from, tags[S_GLOSS]))
		return S_SPECGLOSS;
	for (i = nm->n - 1; i >= from; i--)
		for (s = 0; s <= S_SPEC; s++)
			if (tag_at(nm, i, tags[s]))
				return s;
	return -1;
}

static void tag_list(int s, char *out, size_t n)
{
	size_t at = 0;
	out[0] = 0;
	for (int t = 0; tags[s][t] && at < n; t++)
		at += (size_t)snprintf(out + at, n - at, "%s%s", t ? (tags[s][t + 1] ? ", " : " or ") : "", tags[s][t]);
}

static int is_gltf(const char *path)
{
	size_t n = strlen(path);
	return (n > 5 && !strcasecmp(path + n - 5, ".gltf")) || (n > 4 && !strcasecmp(path + n - 4, ".glb"));
}

static char *joined(const char *dir, const char *file, const char *chan)
{
	size_t n = strlen(dir) + strlen(file) + 8;
	char *s = xmalloc(n);
	snprintf(s, n, "%s/%s%s", dir, file, chan);
	return s;
}

/* A factor as a constant argument, in the fewest digits that read back as it */
static int shortest(char *s, size_t n, float v)
{
	for (int p = 6;; p++) {
		int len = snprintf(s, n, "%.*g", p, v);
		if (p == 9 || strtof(s, NULL) == v)
			return len;
	}
}

static int from_gltf(const char *path, const char *material, struct pbr_found *f, char *err, size_t errlen)
{
	char why[384];
	int base = 0;
	if (gltf_material_read(path, material, &f->gm, why, sizeof why) < 0) {
		snprintf(err, errlen, "%s: %s", path, why);
		return -1;
	}
	f->gltf = 1;
	if (f->gm.specular)
		base = PBR_R_DIFFUSE;
	for (int k = 0; k < 3; k++) {
		struct gltf_map *m = &f->gm.map[k];
		int r = base + k;
		char s[256], chan[3] = "";
		if (m->chan >= 0)
			snprintf(chan, sizeof chan, ":%c", "rgba"[m->chan]);
		if (m->path)
			snprintf(s, sizeof s, "%s%s", m->path, chan);
		else if (m->bytes)
			snprintf(s, sizeof s, "%s %s%s", path, m->name, chan);
		else {
			size_t at = 0;
			for (int c = 0; c < (k == 0 || (k == 1 && f->gm.specular) ? 3 : 1); c++) {
				if (c)
					s[at++] = ',';
				at += (size_t)shortest(s + at, sizeof s - at, m->factor[c]);
			}
		}
		f->role[r] = xstrdup(s);
		snprintf(f->how[r], sizeof f->how[r], "%s", m->path || m->bytes ? "glTF texture" : "glTF factor");
	}
	return 0;
}

/* The file filling slot s (-1 for none), and in *two a second one (-1 for none):
 * two are an error only when the slot is used. */
static int pick(const int *slot, int nfiles, int s, int *two)
{
	int at = -1;
	*two = -1;
	for (int i = 0; i < nfiles; i++)
		if (slot[i] == s) {
			if (at >= 0 && *two < 0)
				*two = i;
			else if (at < 0)
				at = i;
		}
	return at;
}

struct folder {
	const char *dir;
	const struct name *nm;
	const int *two;
	char *err;
	size_t errlen;
};

/* role from the file of slot s (channel chan); -1 with err when two files fill it */
static int set(struct pbr_found *f, const struct folder *fo, int role, int at, int s, const char *chan,
               const char *how)
{
	if (fo->two[s] >= 0) {
		/* the first role found twice is the one named */
		if (!fo->err[0])
			snprintf(fo->err, fo->errlen, "%s: two %s maps, %s and %s: name one with an option", fo->dir, slot_name[s],
			         fo->nm[at].file, fo->nm[fo->two[s]].file);
		return -1;
	}
	f->role[role] = joined(fo->dir, fo->nm[at].file, chan);
	snprintf(f->how[role], sizeof f->how[role], "%s", how);
	return 0;
}

/* The folder's image files (those OpenImageIO reads), in name order so that the
 * same folder gives the same choice and message, each split into its tokens. */
static int list_folder(const char *dir, struct name **names, int *count, char *err, size_t errlen)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	struct name *nm = NULL;
	int n = 0, cap = 0;
	if (!d)
		ERRF("%s: cannot read the folder", dir);
	while ((e = readdir(d))) {
		const char *dot = strrchr(e->d_name, '.');
		char *p;
		struct stat st;
		if (e->d_name[0] == '.' || !dot || !image_reads_extension(dot + 1))
			continue;
		p = joined(dir, e->d_name, "");
		if (stat(p, &st) == 0 && S_ISREG(st.st_mode)) {
			if (n == cap)
				nm = xreallocarray(nm, cap = cap ? 2 * cap : 16, sizeof *nm);
			nm[n].file = xstrdup(e->d_name);
			n++;
		}
		free(p);
	}
	closedir(d);
	for (int i = 1; i < n; i++)
		for (int j = i; j > 0 && strcmp(nm[j - 1].file, nm[j].file) > 0; j--) {
			struct name t = nm[j];
			nm[j] = nm[j - 1], nm[j - 1] = t;
		}
	for (int i = 0; i < n; i++)
		tokens(nm[i].file, &nm[i]);
	*names = nm, *count = n;
	return 0;
}

/* How many tokens all names start with: the material's name. */
static int common_tokens(const struct name *nm, int n)
{
	int from = 0, i;
	if (n < 2)
		return 0;
	for (;; from++) {
		for (i = 0; i < n && from < nm[i].n && !strcmp(nm[i].tok[from], nm[0].tok[from]); i++)
			;
		if (i < n)
			return from;
	}
}

/* The colour maps of the convention: diffuse and specular, or base colour and
 * metallic (a packed or mask map's channel, or none: a dielectric). */
static int colour_roles(struct pbr_found *f, const struct folder *fo, const int *at, const char *const *given,
                        int specular)
{
	int bad = 0;
	if (specular) {
		if (!given[PBR_R_DIFFUSE] && at[S_BASE] >= 0)
			bad |= set(f, fo, PBR_R_DIFFUSE, at[S_BASE], S_BASE, "", "diffuse colour");
		if (!given[PBR_R_SPECULAR] && at[S_SPEC] >= 0)
			bad |= set(f, fo, PBR_R_SPECULAR, at[S_SPEC], S_SPEC, "", "specular colour");
		else if (!given[PBR_R_SPECULAR] && at[S_SPECGLOSS] >= 0)
			bad |= set(f, fo, PBR_R_SPECULAR, at[S_SPECGLOSS], S_SPECGLOSS, "", "packed specular-glossiness: rgb");
		return bad;
	}
	if (!given[PBR_R_BASE] && at[S_BASE] >= 0)
		bad |= set(f, fo, PBR_R_BASE, at[S_BASE], S_BASE, "", "base colour");
	if (given[PBR_R_METAL])
		return bad;
	if (at[S_METAL] >= 0)
		bad |= set(f, fo, PBR_R_METAL, at[S_METAL], S_METAL, "", "metallic");
	else if (at[S_ORM] >= 0)
		bad |= set(f, fo, PBR_R_METAL, at[S_ORM], S_ORM, ":b", "packed metallic-roughness: blue");
	else if (at[S_MASK] >= 0)
		bad |= set(f, fo, PBR_R_METAL, at[S_MASK], S_MASK, ":r", "Unity's mask map: red");
	else {
		f->role[PBR_R_METAL] = xstrdup("0");
		snprintf(f->how[PBR_R_METAL], sizeof f->how[PBR_R_METAL], "no metallic map: a dielectric");
	}
	return bad;
}

/* Roughness or glossiness: its own map, else a packed or mask map's channel. */
static int rough_role(struct pbr_found *f, const struct folder *fo, const int *at, int specular)
{
	if (at[S_ROUGH] >= 0)
		return set(f, fo, PBR_R_ROUGH, at[S_ROUGH], S_ROUGH, "", "roughness");
	if (at[S_GLOSS] >= 0)
		return set(f, fo, PBR_R_GLOSS, at[S_GLOSS], S_GLOSS, "", "glossiness");
	if (!specular && at[S_ORM] >= 0)
		return set(f, fo, PBR_R_ROUGH, at[S_ORM], S_ORM, ":g", "packed metallic-roughness: green");
	if (!specular && at[S_MASK] >= 0)
		return set(f, fo, PBR_R_GLOSS, at[S_MASK], S_MASK, ":a", "Unity's mask map: smoothness in alpha");
	if (specular && at[S_SPECGLOSS] >= 0)
		return set(f, fo, PBR_R_GLOSS, at[S_SPECGLOSS], S_SPECGLOSS, ":a", "packed specular-glossiness: alpha");
	return 0;
}

/* Every role the convention needs, found or given. */
static int roles_complete(const char *dir, const struct pbr_found *f, const char *const *given, int specular,
                          char *err, size_t errlen)
{
	int colour = specular ? PBR_R_DIFFUSE : PBR_R_BASE;
	char list[160], g[96];
	if (!given[colour] && !f->role[colour]) {
		tag_list(S_BASE, list, sizeof list);
		ERRF("%s: no %s map (a file whose name carries %s, in a format OpenImageIO reads); name it with %s", dir,
		     pbr_role_name[colour], list, pbr_role_option[colour]);
	}
	ERRF_UNLESS(!specular || given[PBR_R_SPECULAR] || f->role[PBR_R_SPECULAR], "%s: no specular map; name it with "
	            "--specular", dir);
	if (!given[PBR_R_ROUGH] && !given[PBR_R_GLOSS] && !f->role[PBR_R_ROUGH] && !f->role[PBR_R_GLOSS]) {
		tag_list(S_ROUGH, list, sizeof list);
		tag_list(S_GLOSS, g, sizeof g);
		ERRF("%s: no roughness map (a name carrying %s; or glossiness: %s; or a packed orm, arm or "
		     "metallicRoughness map); name it with --roughness or --glossiness", dir, list, g);
	}
	return 0;
}

static int from_folder(const char *dir, const char *const given[PBR_R_COUNT], struct pbr_found *f, char *err,
                       size_t errlen)
{
	struct name *nm = NULL;
	int n = 0, from, i, rc = -1, at[S_SLOTS], two[S_SLOTS], *slot, specular, bad;
	if (list_folder(dir, &nm, &n, err, errlen) < 0)
		return -1;
	from = common_tokens(nm, n);
	struct folder fo = {dir, nm, two, err, errlen};
	err[0] = 0;
	slot = xcalloc(n ? (size_t)n : 1, sizeof *slot);
	for (i = 0; i < n; i++)
		slot[i] = slot_of(&nm[i], from);
	for (int s = 0; s < S_SLOTS; s++)
		at[s] = pick(slot, n, s, &two[s]);
	/* the convention: the user's, else the maps' (a specular map and no metallic
	 * one is the specular/glossiness convention) */
	specular = given[PBR_R_DIFFUSE] || given[PBR_R_SPECULAR] ||
	           (!given[PBR_R_BASE] && !given[PBR_R_METAL] && at[S_METAL] < 0 && at[S_ORM] < 0 && at[S_MASK] < 0 &&
	            (at[S_SPEC] >= 0 || at[S_SPECGLOSS] >= 0));
	bad = colour_roles(f, &fo, at, given, specular);
	if (!bad && !given[PBR_R_ROUGH] && !given[PBR_R_GLOSS])
		bad |= rough_role(f, &fo, at, specular);
	if (!bad)
		rc = roles_complete(dir, f, given, specular, err, errlen);
	for (i = 0; i < n; i++) {
		free(nm[i].file);
		for (int t = 0; t < nm[i].n; t++)
			free(nm[i].tok[t]);
	}
	free(nm);
	free(slot);
	return rc;
}

int pbr_find(const char *path, const char *material, const char *const given[PBR_R_COUNT], struct pbr_found *f,
             char *err, size_t errlen)
{
	struct stat st;
	memset(f, 0, sizeof *f);
	if (stat(path, &st) != 0) {
		snprintf(err, errlen, "%s: no such folder or glTF file", path);
		return -1;
	}
	if (S_ISDIR(st.st_mode)) {
		if (material) {
			snprintf(err, errlen, "%s: --material picks a glTF file's material, not a folder's", path);
			return -1;
		}
		if (from_folder(path, given, f, err, errlen) == 0)
			return 0;
	} else if (is_gltf(path)) {
		if (from_gltf(path, material, f, err, errlen) == 0)
			return 0;
	} else {
		snprintf(err, errlen, "%s: --maps takes a folder of maps or a .gltf or .glb file", path);
		return -1;
	}
	pbr_found_free(f);
	return -1;
}

void pbr_found_apply(const struct pbr_found *f, const char *role[PBR_R_COUNT])
{
	int metal_given = role[PBR_R_BASE] || role[PBR_R_METAL], spec_given = role[PBR_R_DIFFUSE] || role[PBR_R_SPECULAR];
	int rough_given = role[PBR_R_ROUGH] || role[PBR_R_GLOSS];
	for (int r = 0; r < PBR_R_COUNT; r++) {
		int other = r == PBR_R_ROUGH || r == PBR_R_GLOSS ? rough_given
		            : r == PBR_R_BASE || r == PBR_R_METAL ? spec_given
		                                              : metal_given;
		if (!role[r] && !other)
			role[r] = f->role[r];
	}
}

void pbr_found_inputs(const struct pbr_found *f, struct pbr_inputs *in)
{
	const char *slot[3] = {in->colour, in->second, in->rough};
	if (!f->gltf)
		return;
	in->factored = 1;
	for (int k = 0; k < 3; k++) {
		const struct gltf_map *m = &f->gm.map[k];
		int ours = slot[k] == f->role[(f->gm.specular ? PBR_R_DIFFUSE : PBR_R_BASE) + k];
		/* a map the user named, or a factor alone (written as the constant), is
		 * taken as it is */
		for (int c = 0; c < 3; c++)
			in->factor[k][c] = ours && (m->path || m->bytes) ? m->factor[c] : 1;
		if (ours && m->bytes)
			in->bytes[k] = m->bytes, in->len[k] = m->len, in->ext[k] = m->ext;
	}
}

void pbr_found_say(const struct pbr_found *f, const char *const role[PBR_R_COUNT], const char *path)
{
	char line[1024];
	size_t at = 0;
	for (int r = 0; r < PBR_R_COUNT && at < sizeof line; r++)
		if (f->role[r] && role[r] == f->role[r]) {
			const char *s = strrchr(f->role[r], '/'), *how = f->how[r];
			int plain = !strcmp(how, pbr_role_name[r]);
			at += (size_t)snprintf(line + at, sizeof line - at, "%s%s %s%s%s%s", at ? ", " : "", pbr_role_name[r],
			                       s ? s + 1 : f->role[r], plain ? "" : " (", plain ? "" : how, plain ? "" : ")");
		}
	if (at)
		fprintf(stderr, "pbr-svbrdf: %s: %s\n", path, line);
}

void pbr_found_free(struct pbr_found *f)
{
	for (int r = 0; r < PBR_R_COUNT; r++)
		free(f->role[r]), f->role[r] = NULL;
	if (f->gltf)
		gltf_material_free(&f->gm);
}
