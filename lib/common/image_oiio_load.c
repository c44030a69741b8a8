/* image_oiio_load.c: image_io.h's OpenImageIO functions, forwarded to
 * appfab-oiio.so, which is opened on the first call. A program that reads or writes
 * no image then never loads OpenImageIO and the libraries under it (some 260 on
 * Debian 12: 0.32 s of page faults and relocations at every start, and log4cplus's
 * threads, which hang a forked child at exit). The plainest PNG, PNM and PFM files
 * are read without it (lib/common/image_native.c), and a maps folder is scanned
 * without it for the formats every build of it reads.
 *
 * The object is looked for beside the program as installed (BIN/../lib/appfab/),
 * then in the build tree that made this library, then under the PREFIX it was
 * built for. */
#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "image_native.h"
#include "image_oiio.h"

#ifndef APPFAB_OIIO_BUILT
#define APPFAB_OIIO_BUILT ""
#endif
#ifndef APPFAB_OIIO_INSTALLED
#define APPFAB_OIIO_INSTALLED ""
#endif

static struct {
	__typeof__(oiio_image_write) *write;
	__typeof__(oiio_image_read_icc) *read_icc;
	__typeof__(oiio_image_in_open) *in_open;
	__typeof__(oiio_image_in_open_mem) *in_open_mem;
	__typeof__(oiio_image_reads_extension) *reads_extension;
	__typeof__(oiio_image_in_rows) *in_rows;
	__typeof__(oiio_image_in_icc) *in_icc;
	__typeof__(oiio_image_in_chromaticities) *in_chromaticities;
	__typeof__(oiio_image_in_close) *in_close;
	__typeof__(oiio_image_out_open) *out_open;
	__typeof__(oiio_image_out_row) *out_row;
	__typeof__(oiio_image_out_close) *out_close;
} f;
static char why[768];
static pthread_once_t once = PTHREAD_ONCE_INIT;

static void *try_open(const char *path)
{
	void *h;
	if (!*path || access(path, F_OK) != 0)
		return NULL;
	if (!(h = dlopen(path, RTLD_NOW | RTLD_LOCAL)))
		snprintf(why, sizeof why, "cannot load %s: %s", path, dlerror());
	return h;
}

static void load(void)
{
	char exe[PATH_MAX], beside[PATH_MAX + 32];
	ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
	void *h = NULL;
	snprintf(why, sizeof why, "appfab-oiio.so (OpenImageIO) is not installed beside the program, in %s or at %s",
		 APPFAB_OIIO_BUILT, APPFAB_OIIO_INSTALLED);
	if (n > 0) {
		char *slash;
		exe[n] = 0;
		if ((slash = strrchr(exe, '/')))
			*slash = 0;
		snprintf(beside, sizeof beside, "%s/../lib/appfab/appfab-oiio.so", exe);
		h = try_open(beside);
	}
	if (!h)
		h = try_open(APPFAB_OIIO_BUILT);
	if (!h)
		h = try_open(APPFAB_OIIO_INSTALLED);
	if (!h)
		return;
#define SYM(field, name) \
	if (!(*(void **)&f.field = dlsym(h, #name))) { \
		snprintf(why, sizeof why, "appfab-oiio.so has no %s: another build's", #name); \
		memset(&f, 0, sizeof f); \
		return; \
	}
	SYM(write, oiio_image_write)
	SYM(read_icc, oiio_image_read_icc)
	SYM(in_open, oiio_image_in_open)
	SYM(in_open_mem, oiio_image_in_open_mem)
	SYM(reads_extension, oiio_image_reads_extension)
	SYM(in_rows, oiio_image_in_rows)
	SYM(in_icc, oiio_image_in_icc)
	SYM(in_chromaticities, oiio_image_in_chromaticities)
	SYM(in_close, oiio_image_in_close)
	SYM(out_open, oiio_image_out_open)
	SYM(out_row, oiio_image_out_row)
	SYM(out_close, oiio_image_out_close)
#undef SYM
}

/* 0 when OpenImageIO is there; -1 with the reason in err */
static int ready(char *err, size_t errlen)
{
	pthread_once(&once, load);
	if (f.out_close)
		return 0;
	snprintf(err, errlen, "%s", why);
	return -1;
}

int image_write(const char *path, int w, int h, int nch, const float *px, int bits, char *err, size_t errlen)
{
	return ready(err, errlen) ? -1 : f.write(path, w, h, nch, px, bits, err, errlen);
}

/* a file native_in_open takes, or OpenImageIO's reader */
struct image_in {
	struct native_in *nat;
	struct oiio_in *o;
	char *path;             /* a native reader's file, for OpenImageIO to take over */
};

/* the whole image through the native reader; 0, or -1 to ask OpenImageIO */
static int native_read(const char *path, int *w, int *h, int *nch, float **px, int *floating)
{
	struct native_in *n = native_in_open(path, w, h, nch, floating);
	if (!n)
		return -1;
	*px = malloc((size_t)*w * *h * *nch * sizeof **px);
	if (!*px || native_in_rows(n, 0, *h, *px) < 0) {
		free(*px);
		native_in_close(n);
		return -1;
	}
	native_in_close(n);
	return 0;
}

int image_read_icc(const char *path, int *w, int *h, int *nch, float **px, int *floating, unsigned char **icc,
                   size_t *icclen, char *err, size_t errlen)
{
	if (native_read(path, w, h, nch, px, floating) == 0) {
		/* the native reader takes no file that carries a profile */
		if (icc)
			*icc = NULL, *icclen = 0;
		return 0;
	}
	return ready(err, errlen) ? -1 : f.read_icc(path, w, h, nch, px, floating, icc, icclen, err, errlen);
}

int image_read_typed(const char *path, int *w, int *h, int *nch, float **px, int *floating, char *err,
                     size_t errlen)
{
	return image_read_icc(path, w, h, nch, px, floating, NULL, NULL, err, errlen);
}

int image_read(const char *path, int *w, int *h, int *nch, float **px, char *err, size_t errlen)
{
	return image_read_typed(path, w, h, nch, px, NULL, err, errlen);
}

static struct image_in *wrap(struct native_in *nat, struct oiio_in *o, const char *path, char *err, size_t errlen)
{
	struct image_in *im;
	if (!nat && !o)
		return NULL;
	if (!(im = malloc(sizeof *im)) || (nat && !(im->path = strdup(path)))) {
		native_in_close(nat);
		if (o)
			f.in_close(o);
		free(im);
		snprintf(err, errlen, "out of memory");
		return NULL;
	}
	im->nat = nat, im->o = o;
	if (!nat)
		im->path = NULL;
	return im;
}

struct image_in *image_in_open(const char *path, int *w, int *h, int *nch, int *floating, char *err,
                               size_t errlen)
{
	struct native_in *n = native_in_open(path, w, h, nch, floating);
	if (n)
		return wrap(n, NULL, path, err, errlen);
	return ready(err, errlen) ? NULL
	                          : wrap(NULL, f.in_open(path, w, h, nch, floating, err, errlen), NULL, err, errlen);
}

struct image_in *image_in_open_mem(const unsigned char *bytes, size_t len, const char *ext, int *w, int *h, int *nch,
                                   int *floating, char *err, size_t errlen)
{
	return ready(err, errlen) ? NULL
	                          : wrap(NULL, f.in_open_mem(bytes, len, ext, w, h, nch, floating, err, errlen), NULL,
	                                 err, errlen);
}

int image_reads_extension(const char *ext)
{
	if (native_reads_extension(ext))
		return 1;
	pthread_once(&once, load);
	return f.reads_extension ? f.reads_extension(ext) : 0;
}

/* the rest take what an open returned: a native reader, or OpenImageIO loaded */
int image_in_rows(struct image_in *im, int y0, int y1, float *px, char *err, size_t errlen)
{
	if (im->nat) {
		int w, h, nch;
		if (native_in_rows(im->nat, y0, y1, px) == 0)
			return 0;
		/* a fault the open could not see (a bad CRC, a stream cut short): the file
		 * goes to OpenImageIO from its start, which reads or refuses it in its own
		 * words */
		native_in_close(im->nat);
		im->nat = NULL;
		if (ready(err, errlen) || !(im->o = f.in_open(im->path, &w, &h, &nch, NULL, err, errlen)))
			return -1;
	}
	return f.in_rows(im->o, y0, y1, px, err, errlen);
}

unsigned char *image_in_icc(const struct image_in *im, size_t *len)
{
	if (im->nat) {
		*len = 0;
		return NULL;
	}
	return f.in_icc(im->o, len);
}

int image_in_chromaticities(const struct image_in *im, float c[8])
{
	return im->nat ? 0 : f.in_chromaticities(im->o, c);
}

void image_in_close(struct image_in *im)
{
	if (!im)
		return;
	native_in_close(im->nat);
	if (im->o)
		f.in_close(im->o);
	free(im->path);
	free(im);
}

struct image_out *image_out_open(const char *path, int w, int h, int nch, int bits, double dpi, char *err,
                                 size_t errlen)
{
	return ready(err, errlen) ? NULL : f.out_open(path, w, h, nch, bits, dpi, err, errlen);
}

int image_out_row(struct image_out *o, const float *row, char *err, size_t errlen)
{
	return f.out_row(o, row, err, errlen);
}

int image_out_close(struct image_out *o, char *err, size_t errlen)
{
	return f.out_close(o, err, errlen);
}
