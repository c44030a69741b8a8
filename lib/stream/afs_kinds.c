/* afs_kinds.c: the kinds of formats/stream.md and their rules; a new kind is one
 * row here and one in the specification. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "afs.h"
#include "util.h"

#define T(x) (1u << (x))
#define FLOATS (T(AFS_F32) | T(AFS_F64))
#define ANY (FLOATS | T(AFS_I32) | T(AFS_U8))

enum { NONNEG = 1, ANGLE_THETA = 2, RGB = 4, NEED_LABELS0 = 8, REGULAR3 = 16, POLY = 32 };

struct afs_kind {
	const char *name;
	int naxes;
	const char *axes[4];
	unsigned types;
	unsigned rules;
};

static const struct afs_kind kinds[] = {
	{"rho", 3, {"material", "theta_h", "channel"}, FLOATS, NONNEG | ANGLE_THETA | RGB},
	{"inks", 3, {"material", "theta_h", "channel"}, FLOATS, NONNEG | ANGLE_THETA | RGB | NEED_LABELS0},
	{"angular", 2, {"theta_o", "theta_h"}, T(AFS_F64), ANGLE_THETA},
	{"distance", 2, {"row", "col"}, FLOATS, NONNEG},
	{"image", 3, {"row", "col", "channel"}, ANY, 0},
	{"grid", 4, {"z", "y", "x", "channel"}, FLOATS, REGULAR3},
	{"polylines", 2, {"point", "channel"}, T(AFS_F64), POLY},
	{"field-plan", 2, {"pass", "channel"}, T(AFS_F64), 0},
	{"table", 2, {"row", "col"}, ANY, 0},
};

static const struct afs_kind *find(const char *name)
{
	size_t i;
	for (i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
		if (!strcmp(kinds[i].name, name))
			return &kinds[i];
	return NULL;
}

int afs_kind_check(const struct afs_frame *f, char *err, size_t errlen)
{
	const struct afs_kind *k = find(f->kind);
	int i;
	if (!k)
		ERRF("unknown kind '%s'", f->kind);
	if (f->type < 0 || f->type > AFS_U8 || !(k->types & T(f->type)))
		ERRF("kind %s does not allow element type %s", f->kind,
		     f->type >= 0 && f->type <= AFS_U8 ? afs_type_name(f->type) : "?");
	if (f->naxes != k->naxes)
		ERRF("kind %s needs %d axes, frame has %d", f->kind, k->naxes, f->naxes);
	for (i = 0; i < k->naxes; i++)
		if (strcmp(f->axis[i].name, k->axes[i]))
			ERRF("kind %s: axis %d is '%s', expected '%s'", f->kind, i + 1,
			     f->axis[i].name, k->axes[i]);
	if (k->rules & ANGLE_THETA)
		for (i = 0; i < k->naxes; i++) {
			const struct afs_axis *ax = &f->axis[i];
			if (strncmp(ax->name, "theta_", 6))
				continue;
			if (ax->sampling != AFS_UNIFORM && ax->sampling != AFS_MIDPOINT)
				ERRF("kind %s: axis %s needs uniform or midpoint sampling", f->kind, ax->name);
			if (ax->a < 0 || ax->b > M_PI / 2 + 1e-12 || !(ax->a < ax->b))
				ERRF("kind %s: axis %s must sample within [0, pi/2]", f->kind, ax->name);
		}
	if (k->rules & RGB) {
		const struct afs_axis *ax = &f->axis[2];
		if (ax->count != 3 || !ax->labels || strcmp(ax->labels[0], "R") ||
		    strcmp(ax->labels[1], "G") || strcmp(ax->labels[2], "B"))
			ERRF("kind %s: channel axis must be 3 labelled R G B", f->kind);
	}
	if ((k->rules & NEED_LABELS0) && !f->axis[0].labels)
		ERRF("kind %s: axis %s needs labels", f->kind, f->axis[0].name);
	if (k->rules & REGULAR3)
		for (i = 0; i < 3; i++)
			if (f->axis[i].sampling != AFS_REGULAR)
				ERRF("kind %s: axis %s needs regular sampling (origin, step)", f->kind,
				     f->axis[i].name);
	if (k->rules & POLY) {
		const struct afs_axis *ax = &f->axis[1];
		static const char *need[] = {"line", "x", "y", "z"};
		if (ax->count < 4 || !ax->labels)
			ERRF("kind polylines: channel axis needs labels line x y z ...");
		for (i = 0; i < 4; i++)
			if (strcmp(ax->labels[i], need[i]))
				ERRF("kind polylines: channel %d is '%s', expected '%s'", i + 1,
				     ax->labels[i], need[i]);
	}
	return 0;
}

int afs_kind_check_values(const struct afs_frame *f, const void *buf, size_t n,
                          char *err, size_t errlen)
{
	const struct afs_kind *k = find(f->kind);
	size_t i;
	if (!k || (f->type != AFS_F32 && f->type != AFS_F64))
		return 0;
	for (i = 0; i < n; i++) {
		double v = f->type == AFS_F32 ? ((const float *)buf)[i] : ((const double *)buf)[i];
		if (!isfinite(v))
			ERRF("%s in payload (kind %s allows only finite values)",
			     isnan(v) ? "NaN" : "infinity", f->kind);
		if ((k->rules & NONNEG) && v < 0)
			ERRF("negative value %g in payload (kind %s allows only values >= 0)", v, f->kind);
	}
	return 0;
}
