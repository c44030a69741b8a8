/* brdf_table.c: parameter tables for rho-sample. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "brdf_table.h"
#include "tsv.h"
#include "util.h"

void brdf_defaults(struct brdf *b, int model)
{
	memset(b, 0, sizeof *b);
	b->model = model;
	b->alpha = 0.1;
	b->n = 100;
	b->ior = 1.5;
	b->B = 1;
	b->C = 1;
	b->fresnel = FRESNEL_SCHLICK;
	b->f0[0] = b->f0[1] = b->f0[2] = 0.04;
}

static double *vec_param(struct brdf *b, const char *base)
{
	if (!strcmp(base, "kd")) return b->kd;
	if (!strcmp(base, "ks")) return b->ks;
	if (!strcmp(base, "f0")) return b->f0;
	if (!strcmp(base, "A")) return b->A;
	return NULL;
}

static int num(const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	return end != s && !*end && errno != ERANGE;
}

int brdf_set_param(struct brdf *b, const char *key, const char *value, char *err, unsigned long errlen)
{
	char base[16];
	double v[3], *p;
	int n = 0, c;
	size_t kl = strlen(key);
	if (!strcmp(key, "fresnel")) {
		if (!strcmp(value, "schlick")) b->fresnel = FRESNEL_SCHLICK;
		else if (!strcmp(value, "exact")) b->fresnel = FRESNEL_EXACT;
		else ERRF("fresnel must be schlick or exact, not '%s'", value);
		return 0;
	}
	if (kl > 2 && kl < sizeof base && key[kl - 2] == '_' && strchr("rgb", key[kl - 1])) {
		memcpy(base, key, kl - 2);
		base[kl - 2] = '\0';
		if (!(p = vec_param(b, base)))
			ERRF("unknown parameter '%s'", key);
		if (!num(value, &v[0]))
			ERRF("%s: '%s' is not a number", key, value);
		p[strchr("rgb", key[kl - 1]) - "rgb"] = v[0];
		return 0;
	}
	if ((p = vec_param(b, key))) {
		char *copy = xstrdup(value), *save = NULL, *t;
		for (t = strtok_r(copy, ",", &save); t && n < 4; t = strtok_r(NULL, ",", &save))
			if (n == 3 || !num(t, &v[n++])) {
				free(copy);
				ERRF("%s: '%s' is not one or three numbers", key, value);
			}
		free(copy);
		if (n != 1 && n != 3)
			ERRF("%s: '%s' is not one or three numbers", key, value);
		for (c = 0; c < 3; c++)
			p[c] = v[n == 1 ? 0 : c];
		return 0;
	}
	if (!num(value, &v[0]))
		ERRF("%s: '%s' is not a number", key, value);
	if (!strcmp(key, "alpha")) b->alpha = v[0];
	else if (!strcmp(key, "n")) b->n = v[0];
	else if (!strcmp(key, "B")) b->B = v[0];
	else if (!strcmp(key, "C")) b->C = v[0];
	else if (!strcmp(key, "ior")) b->ior = v[0];
	else ERRF("unknown parameter '%s'", key);
	return 0;
}

char *label_from_name(const char *name)
{
	char *s = xstrdup(*name ? name : "unnamed"), *p;
	for (p = s; *p; p++)
		if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
		      strchr("_.+-", *p)))
			*p = '-';
	if (strlen(s) > 64)
		s[64] = '\0';
	return s;
}

void brdf_set_add(struct brdf_set *set, const struct brdf *b, const char *name)
{
	set->b = xreallocarray(set->b, (size_t)set->n + 1, sizeof *set->b);
	set->name = xreallocarray(set->name, (size_t)set->n + 1, sizeof *set->name);
	set->b[set->n] = *b;
	set->name[set->n] = label_from_name(name);
	set->n++;
}

/* One row's material, with the model of its model column or model_default. */
static int read_material(struct tsv *t, int model_col, int name_col, int model_default, struct brdf_set *set)
{
	char err[256], name[32];
	struct brdf b;
	int model = model_default;
	if (t->nf != t->nhead)
		return tsv_fail(t, "%d fields, the header has %d", t->nf, t->nhead);
	if (model_col >= 0 && (model = brdf_model_parse(t->f[model_col])) < 0)
		return tsv_fail(t, "unknown model '%s'", t->f[model_col]);
	brdf_defaults(&b, model);
	for (int i = 0; i < t->nhead; i++)
		if (i != model_col && i != name_col && brdf_set_param(&b, t->head[i], t->f[i], err, sizeof err) < 0)
			return tsv_fail(t, "%s", err);
	if (brdf_check(&b, err, sizeof err) < 0)
		return tsv_fail(t, "%s", err);
	snprintf(name, sizeof name, "m%d", set->n);
	brdf_set_add(set, &b, name_col >= 0 ? t->f[name_col] : name);
	return 0;
}

int brdf_table_read(const char *path, int model_default, struct brdf_set *set, char *err, size_t errlen)
{
	struct tsv t;
	int model_col, name_col, got;
	if (tsv_open(&t, path, err, errlen) < 0)
		return -1;
	if (!t.nhead) {
		tsv_close(&t);
		ERRF("%s: empty input", path);
	}
	model_col = tsv_col(&t, "model"), name_col = tsv_col(&t, "name");
	if (model_col < 0 && model_default < 0)
		return tsv_fail(&t, "no 'model' column and no --model given");
	while ((got = tsv_row(&t)) > 0)
		if (read_material(&t, model_col, name_col, model_default, set) < 0)
			return -1;
	tsv_close(&t);
	if (got < 0)
		return -1;
	ERRF_UNLESS(set->n, "%s: no materials in the table", path);
	return 0;
}
