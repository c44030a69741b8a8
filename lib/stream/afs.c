/* afs.c: frames of the appfab stream, their header text and their payloads. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "afs.h"
#include "crc32.h"
#include "util.h"

static const char magic[8] = {'A', 'F', 'S', 'F', 'R', 'M', '\r', '\n'};
static const char *type_names[] = {"f32", "f64", "i32", "u8"};
static const int type_sizes[] = {4, 8, 4, 1};

int afs_type_size(int type) { return type_sizes[type]; }
const char *afs_type_name(int type) { return type_names[type]; }

int afs_type_parse(const char *s)
{
	int i;
	for (i = 0; i < 4; i++)
		if (!strcmp(s, type_names[i]))
			return i;
	return -1;
}

void afs_frame_init(struct afs_frame *f, const char *kind, int type)
{
	memset(f, 0, sizeof *f);
	snprintf(f->kind, sizeof f->kind, "%s", kind);
	f->type = type;
}

void afs_frame_free(struct afs_frame *f)
{
	int i;
	int64_t j;
	for (i = 0; i < f->naxes; i++)
		if (f->axis[i].labels) {
			for (j = 0; j < f->axis[i].count; j++)
				free(f->axis[i].labels[j]);
			free(f->axis[i].labels);
		}
	for (i = 0; i < f->nmeta; i++) {
		free(f->meta[i].key);
		free(f->meta[i].value);
	}
	free(f->meta);
	memset(f, 0, sizeof *f);
}

void afs_frame_copy(struct afs_frame *d, const struct afs_frame *s)
{
	int i;
	afs_frame_init(d, s->kind, s->type);
	for (i = 0; i < s->naxes; i++) {
		struct afs_axis *ax = afs_add_axis(d, s->axis[i].name, s->axis[i].count);
		afs_axis_sampling(ax, s->axis[i].sampling, s->axis[i].a, s->axis[i].b);
		if (s->axis[i].labels)
			afs_axis_labels(ax, s->axis[i].labels);
	}
	for (i = 0; i < s->nmeta; i++)
		afs_meta_set(d, s->meta[i].key, s->meta[i].value);
}

struct afs_axis *afs_add_axis(struct afs_frame *f, const char *name, int64_t count)
{
	struct afs_axis *ax;
	if (f->naxes == AFS_MAX_AXES)
		die("frame has more than %d axes", AFS_MAX_AXES);
	ax = &f->axis[f->naxes++];
	memset(ax, 0, sizeof *ax);
	snprintf(ax->name, sizeof ax->name, "%s", name);
	ax->count = count;
	return ax;
}

void afs_axis_sampling(struct afs_axis *ax, int sampling, double a, double b)
{
	ax->sampling = sampling;
	ax->a = a;
	ax->b = b;
}

void afs_axis_labels(struct afs_axis *ax, char *const *labels)
{
	int64_t i;
	ax->labels = xcalloc((size_t)ax->count, sizeof *ax->labels);
	for (i = 0; i < ax->count; i++)
		ax->labels[i] = xstrdup(labels[i]);
}

double afs_axis_coord(const struct afs_axis *ax, int64_t i)
{
	switch (ax->sampling) {
	case AFS_UNIFORM:
		return ax->count == 1 ? ax->a : ax->a + (double)i * (ax->b - ax->a) / (double)(ax->count - 1);
	case AFS_MIDPOINT:
		return ax->a + ((double)i + 0.5) * (ax->b - ax->a) / (double)ax->count;
	case AFS_REGULAR:
		return ax->a + (double)i * ax->b;
	}
	return (double)i;
}

int afs_axis_index(const struct afs_frame *f, const char *name)
{
	int i;
	for (i = 0; i < f->naxes; i++)
		if (!strcmp(f->axis[i].name, name))
			return i;
	return -1;
}

int afs_axis_same(const struct afs_axis *a, const struct afs_axis *b)
{
	return a->count == b->count && a->sampling == b->sampling && fabs(a->a - b->a) < 1e-12 &&
	       fabs(a->b - b->b) < 1e-12;
}

void afs_meta_set(struct afs_frame *f, const char *key, const char *value)
{
	int i;
	for (i = 0; i < f->nmeta; i++)
		if (!strcmp(f->meta[i].key, key)) {
			free(f->meta[i].value);
			f->meta[i].value = xstrdup(value);
			return;
		}
	f->meta = xreallocarray(f->meta, (size_t)f->nmeta + 1, sizeof *f->meta);
	f->meta[f->nmeta].key = xstrdup(key);
	f->meta[f->nmeta].value = xstrdup(value);
	f->nmeta++;
}

void afs_meta_setf(struct afs_frame *f, const char *key, const char *fmt, ...)
{
	char v[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(v, sizeof v, fmt, ap);
	va_end(ap);
	afs_meta_set(f, key, v);
}

const char *afs_meta_get(const struct afs_frame *f, const char *key)
{
	int i;
	for (i = 0; i < f->nmeta; i++)
		if (!strcmp(f->meta[i].key, key))
			return f->meta[i].value;
	return NULL;
}

/* The output path is left out: where a result is written does not change what it is,
 * and make-driven builds must give the same bytes whatever the target is called. */
static int is_output_opt(const char *a)
{
	return !strcmp(a, "-o") || !strcmp(a, "--output");
}

void afs_meta_provenance(struct afs_frame *f, int argc, char **argv)
{
	size_t len = 1;
	char *args;
	int i;
	const char *base = strrchr(argv[0], '/');
	for (i = 1; i < argc; i++)
		len += strlen(argv[i]) + 1;
	args = xmalloc(len);
	args[0] = '\0';
	for (i = 1; i < argc; i++) {
		if (is_output_opt(argv[i])) {
			i++;
			continue;
		}
		if (!strncmp(argv[i], "--output=", 9) || (!strncmp(argv[i], "-o", 2) && argv[i][2]))
			continue;
		if (args[0])
			strcat(args, " ");
		strcat(args, argv[i]);
	}
	afs_meta_set(f, "program", base ? base + 1 : argv[0]);
	afs_meta_set(f, "args", args);
	free(args);
}

uint64_t afs_frame_elements(const struct afs_frame *f)
{
	uint64_t n = 1;
	int i;
	for (i = 0; i < f->naxes; i++) {
		if (f->axis[i].count <= 0 || n > UINT64_MAX / (uint64_t)f->axis[i].count)
			return 0;
		n *= (uint64_t)f->axis[i].count;
	}
	return n;
}

int afs_payload_length(const struct afs_frame *f, uint64_t *len, char *err, size_t errlen)
{
	uint64_t n = afs_frame_elements(f);
	if (!n || n > UINT64_MAX / (uint64_t)type_sizes[f->type]) {
		snprintf(err, errlen, "shape overflows 64 bits");
		return -1;
	}
	*len = n * (uint64_t)type_sizes[f->type];
	return 0;
}

/* Little-endian loads and stores, independent of the host's byte order. */
static void put_u32(unsigned char *p, uint32_t v)
{
	p[0] = v & 0xff; p[1] = (v >> 8) & 0xff; p[2] = (v >> 16) & 0xff; p[3] = v >> 24;
}

static uint32_t get_u32(const unsigned char *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put_u64(unsigned char *p, uint64_t v)
{
	put_u32(p, (uint32_t)v);
	put_u32(p + 4, (uint32_t)(v >> 32));
}

static uint64_t get_u64(const unsigned char *p)
{
	return (uint64_t)get_u32(p) | (uint64_t)get_u32(p + 4) << 32;
}

static int host_is_le(void)
{
	const uint16_t one = 1;
	return *(const unsigned char *)&one == 1;
}

/* Swaps elements in place between host and little-endian order (a no-op on x86). */
static void swap_elements(void *buf, size_t n, int size)
{
	unsigned char *p = buf, t;
	size_t i;
	int j;
	if (host_is_le() || size == 1)
		return;
	for (i = 0; i < n; i++, p += size)
		for (j = 0; j < size / 2; j++) {
			t = p[j];
			p[j] = p[size - 1 - j];
			p[size - 1 - j] = t;
		}
}

/* ---- header text ---- */

struct buf {
	char *p;
	size_t len, cap;
};

static void buf_add(struct buf *b, const char *fmt, ...)
{
	va_list ap;
	int n;
	for (;;) {
		va_start(ap, fmt);
		n = vsnprintf(b->p + b->len, b->cap - b->len, fmt, ap);
		va_end(ap);
		if ((size_t)n < b->cap - b->len)
			break;
		b->cap = b->cap * 2 + (size_t)n + 64;
		b->p = xreallocarray(b->p, b->cap, 1);
	}
	b->len += (size_t)n;
}

static void buf_add_escaped(struct buf *b, const char *s)
{
	for (; *s; s++) {
		if (*s == '\\')
			buf_add(b, "\\\\");
		else if (*s == '\n')
			buf_add(b, "\\n");
		else
			buf_add(b, "%c", *s);
	}
}

static const char *sampling_names[] = {"", "uniform", "midpoint", "regular"};

static int format_header(const struct afs_frame *f, struct buf *b)
{
	int i;
	int64_t j;
	b->cap = 256;
	b->len = 0;
	b->p = xmalloc(b->cap);
	b->p[0] = '\0';
	buf_add(b, "kind %s\ntype %s\n", f->kind, type_names[f->type]);
	for (i = 0; i < f->naxes; i++) {
		const struct afs_axis *ax = &f->axis[i];
		buf_add(b, "axis %s %lld", ax->name, (long long)ax->count);
		if (ax->sampling)
			buf_add(b, " %s %.17g %.17g", sampling_names[ax->sampling], ax->a, ax->b);
		buf_add(b, "\n");
	}
	for (i = 0; i < f->naxes; i++) {
		const struct afs_axis *ax = &f->axis[i];
		if (!ax->labels)
			continue;
		buf_add(b, "labels %s", ax->name);
		for (j = 0; j < ax->count; j++)
			buf_add(b, " %s", ax->labels[j]);
		buf_add(b, "\n");
	}
	for (i = 0; i < f->nmeta; i++) {
		buf_add(b, "meta %s=", f->meta[i].key);
		buf_add_escaped(b, f->meta[i].value);
		buf_add(b, "\n");
	}
	return 0;
}

static int name_ok(const char *s, int dash, int underscore)
{
	const char *p;
	if (!*s || strlen(s) > AFS_NAME_MAX || !(*s >= 'a' && *s <= 'z'))
		return 0;
	for (p = s; *p; p++)
		if (!((*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') ||
		      (dash && *p == '-') || (underscore && *p == '_')))
			return 0;
	return 1;
}

static int label_ok(const char *s)
{
	const char *p;
	if (!*s || strlen(s) > AFS_LABEL_MAX)
		return 0;
	for (p = s; *p; p++)
		if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') ||
		      (*p >= '0' && *p <= '9') || strchr("_.+-", *p)))
			return 0;
	return 1;
}

static int key_ok(const char *s)
{
	const char *p;
	if (!*s || !(*s >= 'a' && *s <= 'z'))
		return 0;
	for (p = s; *p; p++)
		if (!((*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || *p == '_' || *p == '.'))
			return 0;
	return 1;
}

static int number(const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	return end != s && !*end && errno != ERANGE && isfinite(*v);
}

static int count_of(const char *s, int64_t *v)
{
	char *end;
	long long n;
	if (!(*s >= '1' && *s <= '9'))
		return 0;
	errno = 0;
	n = strtoll(s, &end, 10);
	if (*end || errno || n < 1 || n > 2147483647LL)
		return 0;
	*v = n;
	return 1;
}

/* Splits s in place at single spaces; returns the field count (at most max). */
static int split(char *s, char **fld, int max)
{
	int n = 0;
	while (n < max) {
		fld[n++] = s;
		s = strchr(s, ' ');
		if (!s)
			break;
		*s++ = '\0';
	}
	return s ? -1 : n;
}

/* The header's order: kind, type, the axes, their labels, then meta. */
enum { HEAD_START, HEAD_KIND, HEAD_TYPE, HEAD_LABELS, HEAD_META };

/* "meta KEY=VALUE", VALUE with \\ and \n escapes. */
static int meta_line(char *line, struct afs_frame *f, int lineno, char *err, size_t errlen)
{
	char *key = line + 5, *eq = strchr(key, '='), *v, *o;
	if (!eq)
		ERRF("header line %d: meta without '='", lineno);
	*eq = '\0';
	if (!key_ok(key))
		ERRF("header line %d: bad meta key '%s'", lineno, key);
	if (afs_meta_get(f, key))
		ERRF("header line %d: meta key '%s' repeated", lineno, key);
	for (v = o = eq + 1; *v; v++) {
		if (*v != '\\') {
			*o++ = *v;
			continue;
		}
		v++;
		if (*v == '\\')
			*o++ = '\\';
		else if (*v == 'n')
			*o++ = '\n';
		else
			ERRF("header line %d: bad escape in meta '%s'", lineno, key);
	}
	*o = '\0';
	afs_meta_set(f, key, eq + 1);
	return 0;
}

/* "labels AXIS L1 L2 ...": one label per entry of a known axis, once. */
static int labels_line(char *line, struct afs_frame *f, int lineno, char *err, size_t errlen)
{
	char *p = line + 7, *sp = strchr(p, ' ');
	struct afs_axis *ax = NULL;
	int64_t j;
	if (!sp)
		ERRF("header line %d: labels without values", lineno);
	*sp = '\0';
	for (int i = 0; i < f->naxes; i++)
		if (!strcmp(f->axis[i].name, p))
			ax = &f->axis[i];
	if (!ax)
		ERRF("header line %d: labels for unknown axis '%s'", lineno, p);
	if (ax->labels)
		ERRF("header line %d: labels for axis '%s' repeated", lineno, p);
	ax->labels = xcalloc((size_t)ax->count, sizeof *ax->labels);
	for (j = 0, p = sp + 1; j < ax->count; j++) {
		sp = strchr(p, ' ');
		if (sp)
			*sp = '\0';
		if (!label_ok(p))
			ERRF("header line %d: bad label '%.64s' on axis '%s'", lineno, p, ax->name);
		ax->labels[j] = xstrdup(p);
		if (!sp) {
			j++;
			break;
		}
		p = sp + 1;
	}
	if (j != ax->count || sp)
		ERRF("header line %d: axis '%s' has %lld entries but %s labels", lineno, ax->name, (long long)ax->count,
		     sp ? "more" : "fewer");
	return 0;
}

/* "axis NAME COUNT [SAMPLING A B]" */
static int axis_line(char **fld, int n, struct afs_frame *f, int lineno, char *err, size_t errlen)
{
	struct afs_axis *ax;
	int64_t cnt;
	int i;
	if (f->naxes == AFS_MAX_AXES)
		ERRF("header line %d: more than %d axes", lineno, AFS_MAX_AXES);
	if (!name_ok(fld[1], 0, 1))
		ERRF("header line %d: bad axis name '%s'", lineno, fld[1]);
	if (afs_axis_index(f, fld[1]) >= 0)
		ERRF("header line %d: axis '%s' repeated", lineno, fld[1]);
	if (!count_of(fld[2], &cnt))
		ERRF("header line %d: axis '%s': count '%s' is not in [1, 2^31-1]", lineno, fld[1], fld[2]);
	ax = afs_add_axis(f, fld[1], cnt);
	if (n != 6)
		return 0;
	for (i = 1; i < 4 && strcmp(fld[3], sampling_names[i]); i++)
		;
	if (i == 4)
		ERRF("header line %d: unknown sampling '%s'", lineno, fld[3]);
	if (!number(fld[4], &ax->a) || !number(fld[5], &ax->b))
		ERRF("header line %d: axis '%s': sampling bounds are not finite numbers", lineno, fld[1]);
	if (i == AFS_REGULAR && !(ax->b > 0))
		ERRF("header line %d: axis '%s': regular step must be > 0", lineno, fld[1]);
	ax->sampling = i;
	return 0;
}

/* One line; returns the stage it leaves the header in, or -1. */
static int header_line(char *line, struct afs_frame *f, int lineno, int stage, char *err, size_t errlen)
{
	char *fld[8];
	int n;
	if (!strncmp(line, "meta ", 5))
		return meta_line(line, f, lineno, err, errlen) < 0 ? -1 : HEAD_META;
	if (!strncmp(line, "labels ", 7)) {
		if (stage > HEAD_LABELS || stage < HEAD_TYPE)
			ERRF("header line %d: labels out of order", lineno);
		return labels_line(line, f, lineno, err, errlen) < 0 ? -1 : HEAD_LABELS;
	}
	if ((n = split(line, fld, 6)) < 0)
		ERRF("header line %d: too many fields", lineno);
	if (!strcmp(fld[0], "kind") && n == 2 && stage == HEAD_START) {
		if (!name_ok(fld[1], 1, 0))
			ERRF("header line %d: bad kind name '%s'", lineno, fld[1]);
		strcpy(f->kind, fld[1]);
		return HEAD_KIND;
	}
	if (!strcmp(fld[0], "type") && n == 2 && stage == HEAD_KIND) {
		if ((f->type = afs_type_parse(fld[1])) < 0)
			ERRF("header line %d: unknown element type '%s'", lineno, fld[1]);
		return HEAD_TYPE;
	}
	if (!strcmp(fld[0], "axis") && (n == 3 || n == 6) && stage == HEAD_TYPE)
		return axis_line(fld, n, f, lineno, err, errlen) < 0 ? -1 : HEAD_TYPE;
	ERRF("header line %d: unexpected '%.40s'", lineno, fld[0]);
}

static int parse_header(char *text, size_t len, struct afs_frame *f, char *err, size_t errlen)
{
	char *line = text, *nl;
	int lineno = 0, stage = HEAD_START;
	memset(f, 0, sizeof *f);
	f->type = -1;
	if (len == 0 || text[len - 1] != '\n')
		ERRF("header text does not end in a newline");
	if (memchr(text, '\0', len))
		ERRF("header text contains a NUL byte");
	while (line < text + len) {
		nl = strchr(line, '\n');
		*nl = '\0';
		if ((stage = header_line(line, f, ++lineno, stage, err, errlen)) < 0)
			return -1;
		line = nl + 1;
	}
	if (stage < HEAD_TYPE || f->naxes == 0)
		ERRF("header lacks %s", stage == HEAD_START ? "kind" : stage == HEAD_KIND ? "type" : "axes");
	return 0;
}

/* ---- reading ---- */

int afs_open(struct afs_reader *r, const char *path, char *err, size_t errlen)
{
	FILE *fp = stdin;
	if (path && strcmp(path, "-") && !(fp = fopen(path, "rb")))
		ERRF("%s: cannot open: %s", path, strerror(errno));
	afs_reader_init(r, fp, fp == stdin ? "<stdin>" : path);
	return 0;
}

int afs_errf(const struct afs_reader *r, char *err, size_t errlen, const char *fmt, ...)
{
	char msg[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	if (r->frameno)
		snprintf(err, errlen, "%s: frame %d: %s", r->name, r->frameno, msg);
	else
		snprintf(err, errlen, "%s: %s", r->name, msg);
	return -1;
}

int afs_next(struct afs_reader *r, struct afs_frame *f, const char *kind, char *err, size_t errlen)
{
	int got = afs_read_header(r, f);
	if (got < 0)
		return afs_errf(r, err, errlen, "%s", r->err);
	if (!got && r->frameno == 0)
		ERRF("%s: empty input", r->name);
	if (!got)
		ERRF("%s: frame %d: missing (expected a %s frame)", r->name, r->frameno + 1, kind);
	if (kind && strcmp(f->kind, kind))
		return afs_errf(r, err, errlen, "kind %s, expected %s", f->kind, kind);
	return 0;
}

double *afs_read_all_f64(struct afs_reader *r, const struct afs_frame *f, size_t *n, char *err, size_t errlen)
{
	uint64_t e = afs_frame_elements(f);
	double *x;
	if (e > SIZE_MAX / sizeof(double)) {
		afs_errf(r, err, errlen, "frame too large to hold in memory");
		return NULL;
	}
	x = xmalloc((size_t)e * sizeof *x);
	if (afs_read_f64(r, x, (size_t)e) < 0) {
		afs_errf(r, err, errlen, "%s", r->err);
		free(x);
		return NULL;
	}
	*n = (size_t)e;
	return x;
}

void afs_reader_init(struct afs_reader *r, FILE *fp, const char *name)
{
	const char *lim = getenv("AFS_MAX_PAYLOAD");
	memset(r, 0, sizeof *r);
	r->fp = fp;
	r->name = name;
	r->max_payload = AFS_DEFAULT_MAX_PAYLOAD;
	if (lim && *lim) {
		char *end;
		unsigned long long v = strtoull(lim, &end, 10);
		if (!*end && v > 0)
			r->max_payload = v;
	}
}

#define RERR(...) do { snprintf(r->err, sizeof r->err, __VA_ARGS__); return -1; } while (0)

static int read_exact(struct afs_reader *r, void *p, size_t n, const char *what)
{
	size_t got = fread(p, 1, n, r->fp);
	if (got == n)
		return 0;
	if (ferror(r->fp))
		RERR("read error: %s", strerror(errno));
	RERR("truncated %s", what);
}

int afs_read_header(struct afs_reader *r, struct afs_frame *f)
{
	unsigned char fixed[24], crcb[4];
	uint32_t hlen, crc;
	uint64_t plen, want;
	char *text;
	size_t got;

	if (r->cur && r->remaining && afs_skip_payload(r) < 0)
		return -1;
	r->cur = NULL;
	got = fread(fixed, 1, sizeof fixed, r->fp);
	if (got == 0 && !ferror(r->fp))
		return 0;
	r->frameno++;
	if (got < 8 && !ferror(r->fp) && memcmp(fixed, magic, got))
		RERR("bad magic");
	if (got < sizeof fixed) {
		if (ferror(r->fp))
			RERR("read error: %s", strerror(errno));
		RERR("truncated header");
	}
	if (memcmp(fixed, magic, 8))
		RERR("bad magic");
	if (get_u32(fixed + 8) != AFS_VERSION)
		RERR("unsupported version %u (this reader knows %d)", get_u32(fixed + 8), AFS_VERSION);
	hlen = get_u32(fixed + 12);
	plen = get_u64(fixed + 16);
	if (hlen < 1 || hlen > AFS_MAX_HEADER)
		RERR("header length %u is outside [1, %d]", hlen, AFS_MAX_HEADER);
	text = xmalloc(hlen + 1);
	if (read_exact(r, text, hlen, "header") < 0 || read_exact(r, crcb, 4, "header")) {
		free(text);
		return -1;
	}
	text[hlen] = '\0';
	crc = crc32_update(crc32_update(0, fixed, sizeof fixed), text, hlen);
	if (crc != get_u32(crcb)) {
		free(text);
		RERR("header CRC mismatch");
	}
	if (parse_header(text, hlen, f, r->err, sizeof r->err) < 0) {
		free(text);
		afs_frame_free(f);
		return -1;
	}
	free(text);
	if (afs_kind_check(f, r->err, sizeof r->err) < 0 ||
	    afs_payload_length(f, &want, r->err, sizeof r->err) < 0) {
		afs_frame_free(f);
		return -1;
	}
	if (want != plen) {
		afs_frame_free(f);
		RERR("payload length %llu does not match the shape (%llu bytes)",
		     (unsigned long long)plen, (unsigned long long)want);
	}
	if (plen > r->max_payload) {
		afs_frame_free(f);
		RERR("payload of %llu bytes exceeds the limit of %llu (AFS_MAX_PAYLOAD)",
		     (unsigned long long)plen, (unsigned long long)r->max_payload);
	}
	r->cur = f;
	r->remaining = plen;
	r->crc = 0;
	if (plen == 0)
		return afs_read_raw(r, NULL, 0) < 0 ? -1 : 1;
	return 1;
}

int afs_read_raw(struct afs_reader *r, void *buf, size_t n)
{
	int size;
	size_t bytes;
	unsigned char crcb[4];
	if (!r->cur)
		RERR("no frame to read");
	size = type_sizes[r->cur->type];
	if (n > SIZE_MAX / (size_t)size || (uint64_t)n * (uint64_t)size > r->remaining)
		RERR("read past the end of the payload");
	bytes = n * (size_t)size;
	if (bytes && read_exact(r, buf, bytes, "payload") < 0)
		return -1;
	r->crc = crc32_update(r->crc, buf, bytes);
	r->remaining -= bytes;
	swap_elements(buf, n, size);
	if (r->remaining == 0) {
		if (read_exact(r, crcb, 4, "payload") < 0)
			return -1;
		if (get_u32(crcb) != r->crc)
			RERR("payload CRC mismatch");
	}
	if (afs_kind_check_values(r->cur, buf, n, r->err, sizeof r->err) < 0)
		return -1;
	return 0;
}

static void to_f64(int type, const void *src, double *dst, size_t n)
{
	size_t i;
	switch (type) {
	case AFS_F32: for (i = 0; i < n; i++) dst[i] = ((const float *)src)[i]; break;
	case AFS_F64: memmove(dst, src, n * sizeof *dst); break;
	case AFS_I32: for (i = 0; i < n; i++) dst[i] = ((const int32_t *)src)[i]; break;
	case AFS_U8: for (i = 0; i < n; i++) dst[i] = ((const uint8_t *)src)[i]; break;
	}
}

int afs_read_f64(struct afs_reader *r, double *out, size_t n)
{
	/* Narrow types are read into the tail of out and widened from the front, so no
	 * second buffer is needed. */
	int size;
	if (!r->cur)
		RERR("no frame to read");
	size = type_sizes[r->cur->type];
	if (afs_read_raw(r, (char *)out + n * (8 - (size_t)size), n) < 0)
		return -1;
	to_f64(r->cur->type, (char *)out + n * (8 - (size_t)size), out, n);
	return 0;
}

int afs_skip_payload(struct afs_reader *r)
{
	static _Thread_local double chunk[8192];
	while (r->cur && r->remaining) {
		uint64_t left = r->remaining / (uint64_t)type_sizes[r->cur->type];
		size_t n = left > 8192 ? 8192 : (size_t)left;
		if (afs_read_f64(r, chunk, n) < 0)
			return -1;
	}
	return 0;
}

/* ---- writing ---- */

void afs_writer_init(struct afs_writer *w, FILE *fp, const char *name)
{
	memset(w, 0, sizeof *w);
	w->fp = fp;
	w->name = name;
}

#define WERR(...) do { snprintf(w->err, sizeof w->err, __VA_ARGS__); return -1; } while (0)

static int write_exact(struct afs_writer *w, const void *p, size_t n)
{
	if (fwrite(p, 1, n, w->fp) != n)
		WERR("write error: %s", strerror(errno));
	return 0;
}

int afs_write_header(struct afs_writer *w, const struct afs_frame *f)
{
	unsigned char fixed[24], crcb[4];
	struct buf b;
	uint64_t plen;
	int rc;

	if (w->remaining)
		WERR("previous frame's payload is incomplete");
	/* the writer holds itself to the grammar the reader enforces */
	for (int i = 0; i < f->nmeta; i++)
		if (!key_ok(f->meta[i].key))
			WERR("bad meta key '%.40s'", f->meta[i].key);
	for (int i = 0; i < f->naxes; i++) {
		if (!name_ok(f->axis[i].name, 0, 1))
			WERR("bad axis name '%.40s'", f->axis[i].name);
		for (int64_t j = 0; f->axis[i].labels && j < f->axis[i].count; j++)
			if (!label_ok(f->axis[i].labels[j]))
				WERR("bad label '%.64s' on axis %s", f->axis[i].labels[j], f->axis[i].name);
	}
	if (afs_kind_check(f, w->err, sizeof w->err) < 0 ||
	    afs_payload_length(f, &plen, w->err, sizeof w->err) < 0)
		return -1;
	format_header(f, &b);
	if (b.len > AFS_MAX_HEADER) {
		free(b.p);
		WERR("header text of %zu bytes exceeds %d", b.len, AFS_MAX_HEADER);
	}
	memcpy(fixed, magic, 8);
	put_u32(fixed + 8, AFS_VERSION);
	put_u32(fixed + 12, (uint32_t)b.len);
	put_u64(fixed + 16, plen);
	put_u32(crcb, crc32_update(crc32_update(0, fixed, sizeof fixed), b.p, b.len));
	rc = write_exact(w, fixed, sizeof fixed) || write_exact(w, b.p, b.len) ||
	     write_exact(w, crcb, 4);
	free(b.p);
	if (rc)
		return -1;
	w->frameno++;
	w->type = f->type;
	w->remaining = plen;
	w->crc = 0;
	if (plen == 0)
		return afs_write_raw(w, NULL, 0);
	return 0;
}

int afs_write_raw(struct afs_writer *w, const void *buf, size_t n)
{
	int size = type_sizes[w->type];
	size_t bytes;
	unsigned char crcb[4];
	if (n > SIZE_MAX / (size_t)size || (uint64_t)n * (uint64_t)size > w->remaining)
		WERR("write past the end of the payload");
	bytes = n * (size_t)size;
	if (!host_is_le() && size > 1) {
		unsigned char tmp[4096];
		size_t done = 0, step = sizeof tmp / (size_t)size;
		while (done < n) {
			size_t k = n - done < step ? n - done : step;
			memcpy(tmp, (const char *)buf + done * (size_t)size, k * (size_t)size);
			swap_elements(tmp, k, size);
			w->crc = crc32_update(w->crc, tmp, k * (size_t)size);
			if (write_exact(w, tmp, k * (size_t)size) < 0)
				return -1;
			done += k;
		}
	} else {
		w->crc = crc32_update(w->crc, buf, bytes);
		if (bytes && write_exact(w, buf, bytes) < 0)
			return -1;
	}
	w->remaining -= bytes;
	if (w->remaining == 0) {
		put_u32(crcb, w->crc);
		return write_exact(w, crcb, 4);
	}
	return 0;
}

int afs_write_f64(struct afs_writer *w, const double *x, size_t n)
{
	char tmp[8192 * 8];
	size_t done = 0, i;
	if (w->type == AFS_F64)
		return afs_write_raw(w, x, n);
	while (done < n) {
		size_t k = n - done < 8192 ? n - done : 8192;
		for (i = 0; i < k; i++) {
			double v = x[done + i];
			switch (w->type) {
			case AFS_F32: ((float *)tmp)[i] = (float)v; break;
			case AFS_I32: ((int32_t *)tmp)[i] = (int32_t)lrint(v); break;
			case AFS_U8: ((uint8_t *)tmp)[i] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : lrint(v)); break;
			}
		}
		if (afs_write_raw(w, tmp, k) < 0)
			return -1;
		done += k;
	}
	return 0;
}
