/* brdf_table.h: material parameters from TSV tables (formats/rho.md), and named
 * material lists that become a rho frame's labels. */
#ifndef APPFAB_BRDF_TABLE_H
#define APPFAB_BRDF_TABLE_H
#include <stddef.h>
#include "brdf.h"

struct brdf_set {
	int n;
	struct brdf *b;
	char **name;
};

/* Sets one named parameter ("kd", "kd_r", "alpha", "fresnel", ...) from text;
 * 0, or -1 with a reason. */
int brdf_set_param(struct brdf *b, const char *key, const char *value, char *err, unsigned long errlen);
void brdf_defaults(struct brdf *b, int model);
/* Reads a table; model_default applies to rows without a model column (-1: none).
 * 0, or -1 naming file and line in err. */
int brdf_table_read(const char *path, int model_default, struct brdf_set *set, char *err, size_t errlen);
void brdf_set_add(struct brdf_set *set, const struct brdf *b, const char *name);
/* A name made fit for a label: characters outside [A-Za-z0-9_.+-] become '-'. */
char *label_from_name(const char *name);

#endif
