/* lobe_model.c: the empirical lobe model (see lobe_model.h for where each number
 * comes from). */
#include <math.h>
#include <string.h>

#include "lobe_model.h"
#include "tsv.h"

const struct lobe_constants lobe_thesis = {
	{LOBE_W_UNALIGNED, LOBE_W_DROP, LOBE_W_TILT, LOBE_W_SPIRAL, LOBE_LINE_RATIO}, {0, 0, 0, 0, 0}};
const char *const lobe_constant_name[LOBE_K_COUNT] = {"width_unaligned_deg", "width_drop_deg",
	"width_per_tilt_deg", "width_spiral_deg", "line_polar_ratio"};
static struct lobe_constants in_use = {
	{LOBE_W_UNALIGNED, LOBE_W_DROP, LOBE_W_TILT, LOBE_W_SPIRAL, LOBE_LINE_RATIO}, {0, 0, 0, 0, 0}};

const struct lobe_constants *lobe_k(void) { return &in_use; }
void lobe_use(const struct lobe_constants *k) { in_use = *k; }

/* The constants no swatch table fits here, named in every constants file so a user
 * sees what is still read off the thesis or assumed. */
static const struct {
	const char *name;
	double value;
	const char *source;
} still_assumed[] = {
	{"full_alignment_mT", LOBE_B_FULL_MT, "thesis 3.5.1 and 3.7.1: the field of the narrowest lobes; saturation above it unmeasured"},
	{"spiral_step_tau", LOBE_SPIRAL_STEP_TAU, "thesis 3.7.2: the transition; its width 0.03 assumed"},
	{"rounding_radius_per_tilt", LOBE_ROUNDING_PER_TILT_DEG, "assumed, for the thesis's rounded fits at higher tilts"},
	{"spiral_darkening", LOBE_SPIRAL_DARKENING, "assumed (thesis 3.6.3: darker)"},
	{"line_min_tau", LOBE_LINE_MIN_TAU, "thesis 3.8: the spiral before a line"}};

void lobe_constants_write(FILE *fp, const struct lobe_constants *k, int swatches, double rms_deg)
{
	size_t i;
	fprintf(fp, "constant\tvalue\tsource\n");
	for (i = 0; i < LOBE_K_COUNT; i++)
		if (k->fitted[i])
			fprintf(fp, "%s\t%.4f\tfitted: %d swatches, width rms %.2f degrees\n", lobe_constant_name[i], k->v[i],
			        swatches, rms_deg);
		else
			fprintf(fp, "%s\t%.4f\tassumed: the thesis's reading (the swatches do not vary what it scales)\n",
			        lobe_constant_name[i], k->v[i]);
	for (i = 0; i < sizeof still_assumed / sizeof *still_assumed; i++)
		fprintf(fp, "%s\t%g\tassumed: %s\n", still_assumed[i].name, still_assumed[i].value, still_assumed[i].source);
}

/* One row: a constant of the model into k, or one still assumed (ignored). */
static int read_constant(struct tsv *t, struct lobe_constants *k, int *seen)
{
	size_t i;
	double v;
	if (t->nf != 3)
		return tsv_fail(t, "%d fields, a constant has 3", t->nf);
	for (i = 0; i < LOBE_K_COUNT; i++)
		if (!strcmp(t->f[0], lobe_constant_name[i]))
			break;
	if (i < LOBE_K_COUNT) {
		if (tsv_num(t, 1, 0, &v) < 0)
			return -1;
		if (!(i == LOBE_K_LINE_RATIO ? v >= 1 && v <= LOBE_MAX_RATIO : i == LOBE_K_TILT ? v >= 0 && v <= 1 : v >= 0 && v <= 60))
			return tsv_fail(t, "%s %g is out of range", t->f[0], v);
		k->v[i] = v, k->fitted[i] = !strncmp(t->f[2], "fitted", 6), seen[i] = 1;
		return 0;
	}
	for (i = 0; i < sizeof still_assumed / sizeof *still_assumed; i++)
		if (!strcmp(t->f[0], still_assumed[i].name))
			return 0;
	return tsv_fail(t, "unknown constant %s", t->f[0]);
}

int lobe_constants_read(const char *path, struct lobe_constants *k, char *err, size_t errlen)
{
	static const char *const head[3] = {"constant", "value", "source"};
	struct tsv t;
	int seen[LOBE_K_COUNT] = {0}, got;
	*k = lobe_thesis;
	if (tsv_open(&t, path, err, errlen) < 0)
		return -1;
	if (!tsv_header_is(&t, head, 3))
		return tsv_fail(&t, "not a lobe constants table (header constant value source)");
	while ((got = tsv_row(&t)) > 0)
		if (read_constant(&t, k, seen) < 0)
			return -1;
	if (got < 0)
		return -1;
	for (size_t i = 0; i < LOBE_K_COUNT; i++)
		if (!seen[i])
			return tsv_fail(&t, "no %s", lobe_constant_name[i]);
	if (!(k->v[LOBE_K_DROP] < k->v[LOBE_K_UNALIGNED]))
		return tsv_fail(&t, "width_drop_deg %g leaves no lobe (width_unaligned_deg %g)", k->v[LOBE_K_DROP],
		                k->v[LOBE_K_UNALIGNED]);
	tsv_close(&t);
	return 0;
}

double lobe_spiral_step(double tau) { return 1 / (1 + exp(-(tau - LOBE_SPIRAL_STEP_TAU) / LOBE_SPIRAL_STEP_WIDTH)); }

double lobe_level(double intensity, double full_mt) { return fmin(1, intensity * full_mt / LOBE_B_FULL_MT); }

void lobe_from_pass(const struct pass *p, double full_mt, struct lobe *l)
{
	double tilt, s;
	memset(l, 0, sizeof *l);
	memcpy(l->n, p->n, sizeof l->n);
	if (p->kind == SCHED_RESET || p->kind == SCHED_CURE)
		l->n[0] = l->n[1] = 0, l->n[2] = 1;
	tilt = acos(fmin(1, l->n[2])) * 180 / M_PI;
	l->width = in_use.v[LOBE_K_UNALIGNED] - in_use.v[LOBE_K_DROP] * lobe_level(p->intensity, full_mt) +
	           in_use.v[LOBE_K_TILT] * tilt;
	l->ratio = 1;
	l->radius = LOBE_ROUNDING_PER_TILT_DEG * tilt;
	if (p->kind == SCHED_SPIRAL || p->kind == SCHED_LINE) {
		s = lobe_spiral_step(p->tau);
		l->width += in_use.v[LOBE_K_SPIRAL] * s;
	}
	if (p->kind == SCHED_LINE) {
		/* after a circular field (no spiral) the flakes are already planar and the
		 * line field does nothing (thesis 3.6.4); after a spiral the thesis's polar
		 * plot (3.7.3: camera on the normal, light at 45 degrees elevation, so the
		 * half vector 22.5 degrees off) has axes 2.5 : 1. The lobe's widths take
		 * the ratio that makes that plot's: along the tangent the lobe at X falls
		 * by exp(-X / (R b)), across by exp(-X / b), and their quotient is P. */
		double P = 1 + (in_use.v[LOBE_K_LINE_RATIO] - 1) * lobe_spiral_step(p->tau), r = LOBE_ROUNDING_PER_TILT_DEG * tilt;
		double X = sqrt(LOBE_POLAR_HALF_DEG * LOBE_POLAR_HALF_DEG + r * r) - r, q = 1 - l->width * log(P) / X;
		l->ratio = q > 1 / LOBE_MAX_RATIO ? 1 / q : LOBE_MAX_RATIO;
		memcpy(l->t, p->a, sizeof l->t);
	}
	/* the same energy in a wider lobe is dimmer */
	l->amplitude = 9.5 * 9.5 / (l->width * l->width * l->ratio);
	if (p->kind == SCHED_SPIRAL || p->kind == SCHED_LINE)
		l->amplitude *= 1 - LOBE_SPIRAL_DARKENING * lobe_spiral_step(p->tau);
}

double lobe_eval(const struct lobe *l, const double h[3])
{
	double c = h[0] * l->n[0] + h[1] * l->n[1] + h[2] * l->n[2];
	double x = acos(fmax(-1, fmin(1, c))) * 180 / M_PI, b = l->width, r = l->radius;
	if (l->ratio != 1) {
		/* elliptical: the offset's part along the tangent sees the major width */
		double d[3] = {h[0] - c * l->n[0], h[1] - c * l->n[1], h[2] - c * l->n[2]};
		double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), ct = 0;
		if (len > 0)
			ct = (d[0] * l->t[0] + d[1] * l->t[1] + d[2] * l->t[2]) / len;
		b = l->width / sqrt(ct * ct / (l->ratio * l->ratio) + (1 - ct * ct));
	}
	return l->amplitude * exp(-(sqrt(x * x + r * r) - r) / b);
}
