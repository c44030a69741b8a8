/* afs.h: the appfab stream (formats/stream.md): frames read and written one at a
 * time, payloads in pieces. Functions return 0 (or 1 for "a frame was read") on
 * success and -1 on failure with a one-line reason in the reader's or writer's err. */
#ifndef APPFAB_AFS_H
#define APPFAB_AFS_H
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define AFS_VERSION 1
#define AFS_MAX_AXES 8
#define AFS_MAX_HEADER 65536
#define AFS_NAME_MAX 32
#define AFS_LABEL_MAX 64
#define AFS_DEFAULT_MAX_PAYLOAD ((uint64_t)1 << 36)

enum afs_type { AFS_F32, AFS_F64, AFS_I32, AFS_U8 };
enum afs_sampling { AFS_NONE, AFS_UNIFORM, AFS_MIDPOINT, AFS_REGULAR };

struct afs_axis {
	char name[AFS_NAME_MAX + 1];
	int64_t count;
	int sampling;
	double a, b;        /* uniform/midpoint: [a, b]; regular: origin a, step b */
	char **labels;      /* NULL or count strings */
};

struct afs_meta {
	char *key, *value;
};

struct afs_frame {
	char kind[AFS_NAME_MAX + 1];
	int type;
	int naxes;
	struct afs_axis axis[AFS_MAX_AXES];
	int nmeta;
	struct afs_meta *meta;
};

struct afs_reader {
	FILE *fp;
	const char *name;       /* for messages: the file name or "<stdin>" */
	int frameno;            /* 1-based number of the current frame */
	uint64_t max_payload;
	uint64_t remaining;     /* payload bytes not yet read */
	uint32_t crc;
	struct afs_frame *cur;
	char err[512];
};

struct afs_writer {
	FILE *fp;
	const char *name;
	int frameno;
	uint64_t remaining;
	uint32_t crc;
	int type;
	char err[512];
};

/* Frames */
void afs_frame_init(struct afs_frame *f, const char *kind, int type);
void afs_frame_free(struct afs_frame *f);
void afs_frame_copy(struct afs_frame *dst, const struct afs_frame *src);
struct afs_axis *afs_add_axis(struct afs_frame *f, const char *name, int64_t count);
void afs_axis_sampling(struct afs_axis *ax, int sampling, double a, double b);
void afs_axis_labels(struct afs_axis *ax, char *const *labels);
double afs_axis_coord(const struct afs_axis *ax, int64_t i);
int afs_axis_index(const struct afs_frame *f, const char *name);  /* -1 if none */
/* Same count and sampling (to 1e-12): two frames sample the axis alike. */
int afs_axis_same(const struct afs_axis *a, const struct afs_axis *b);
void afs_meta_set(struct afs_frame *f, const char *key, const char *value);
/* afs_meta_set with a printf-formatted value (numbers, mostly). */
void afs_meta_setf(struct afs_frame *f, const char *key, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
const char *afs_meta_get(const struct afs_frame *f, const char *key);
/* Sets program= and args= from argv, as every writer must. */
void afs_meta_provenance(struct afs_frame *f, int argc, char **argv);
int afs_type_size(int type);
const char *afs_type_name(int type);
int afs_type_parse(const char *s);             /* -1 if unknown */
/* Elements and bytes of the payload; 0 and err set on overflow. */
uint64_t afs_frame_elements(const struct afs_frame *f);
int afs_payload_length(const struct afs_frame *f, uint64_t *len, char *err, size_t errlen);
/* Checks a frame against its kind's rules (formats/stream.md, Kinds). */
int afs_kind_check(const struct afs_frame *f, char *err, size_t errlen);
/* Checks decoded values against the kind's value rules. */
int afs_kind_check_values(const struct afs_frame *f, const void *buf, size_t nelem,
                          char *err, size_t errlen);

/* Reading */
void afs_reader_init(struct afs_reader *r, FILE *fp, const char *name);
/* Opens PATH ("-" or NULL: stdin) and inits r on it; -1 with the message in err. */
int afs_open(struct afs_reader *r, const char *path, char *err, size_t errlen);
/* 1: a frame header was read into f; 0: clean end of stream; -1: error.
 * The previous frame's payload, if unread, is skipped (and checked). */
int afs_read_header(struct afs_reader *r, struct afs_frame *f);
/* Reads n elements of the frame's own type into buf, in host order; the payload CRC
 * and the kind's value rules are checked as the last element arrives. */
int afs_read_raw(struct afs_reader *r, void *buf, size_t n);
/* Reads n elements converted to double. */
int afs_read_f64(struct afs_reader *r, double *out, size_t n);
int afs_skip_payload(struct afs_reader *r);
/* The one-line message "NAME: frame N: what" ("NAME: what" before the first frame)
 * into err; returns -1. Library readers of stream kinds report through it, so that a
 * program's message names the input and frame however deep the check. */
int afs_errf(const struct afs_reader *r, char *err, size_t errlen, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));
/* afs_errf's message into err (in scope with errlen), then to LABEL to free what
 * was taken. */
#define AFS_ERRF_GOTO(r, label, ...) do { afs_errf(r, err, errlen, __VA_ARGS__); goto label; } while (0)
/* The next frame, which must exist and be of KIND (any, if NULL); 0, or -1 with the
 * message in err ("empty input", "frame N: missing", a wrong kind, a read error). */
int afs_next(struct afs_reader *r, struct afs_frame *f, const char *kind, char *err, size_t errlen);
/* The current frame's whole payload as doubles (for small frames), *n of them; NULL
 * with the message in err. */
double *afs_read_all_f64(struct afs_reader *r, const struct afs_frame *f, size_t *n, char *err, size_t errlen);

/* Writing */
void afs_writer_init(struct afs_writer *w, FILE *fp, const char *name);
int afs_write_header(struct afs_writer *w, const struct afs_frame *f);
/* n elements of the frame's type, host order; the CRC follows the last one. */
int afs_write_raw(struct afs_writer *w, const void *buf, size_t n);
/* n doubles converted to the frame's type (f32 rounds to nearest). */
int afs_write_f64(struct afs_writer *w, const double *x, size_t n);

#endif
