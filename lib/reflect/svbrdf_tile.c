/* svbrdf_tile.c: see svbrdf_tile.h. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crc32.h"
#include "svbrdf_tile.h"
#include "util.h"

struct rect tile_window(struct rect own, int halo, int W, int H)
{
	int x0 = own.x - halo < 0 ? 0 : own.x - halo, y0 = own.y - halo < 0 ? 0 : own.y - halo;
	int x1 = own.x + own.w + halo > W ? W : own.x + own.w + halo, y1 = own.y + own.h + halo > H ? H : own.y + own.h + halo;
	return (struct rect){x0, y0, x1 - x0, y1 - y0};
}

uint32_t tile_basis_crc(const struct curves *basis)
{
	const char *keys[] = {"scale", "nodes"};
	uint32_t c = crc32_update(0, basis->rho, (size_t)basis->n * basis->nh * 3 * sizeof *basis->rho);
	for (int i = 0; i < 2; i++) {
		const char *v = afs_meta_get(&basis->f, keys[i]);
		if (v)
			c = crc32_update(c, v, strlen(v) + 1);
	}
	return c;
}

void tile_meta_set(struct afs_frame *f, const struct tile *t)
{
	afs_meta_setf(f, "tile", "%d,%d,%d,%d", t->own.x, t->own.y, t->own.w, t->own.h);
	afs_meta_setf(f, "tile.window", "%d,%d,%d,%d", t->win.x, t->win.y, t->win.w, t->win.h);
	afs_meta_setf(f, "tile.image", "%d,%d", t->W, t->H);
	afs_meta_setf(f, "tile.basis", "%08x", (unsigned)t->basis);
}

void tile_meta_copy(struct afs_frame *dst, const struct afs_frame *src)
{
	const char *keys[] = {"tile", "tile.window", "tile.image", "tile.basis", "tile.model", "reduced", "reduced.image"};
	for (int i = 0; i < 7; i++) {
		const char *v = afs_meta_get(src, keys[i]);
		if (v)
			afs_meta_set(dst, keys[i], v);
	}
}

int meta_ints(const char *s, int *v, int n)
{
	char *end;
	for (int i = 0; i < n; i++) {
		long x = strtol(s, &end, 10);
		if (end == s || x < 0 || x > 1 << 30 || (i < n - 1 ? *end != ',' : *end != 0))
			return -1;
		v[i] = (int)x;
		s = end + 1;
	}
	return 0;
}

int meta_crc(const char *s, uint32_t *v)
{
	char *end;
	*v = (uint32_t)strtoul(s, &end, 16);
	return *end || end == s ? -1 : 0;
}

int tile_meta_get(const struct afs_frame *f, struct tile *t, char *err, size_t errlen)
{
	const char *own = afs_meta_get(f, "tile"), *win = afs_meta_get(f, "tile.window");
	const char *img = afs_meta_get(f, "tile.image"), *bas = afs_meta_get(f, "tile.basis");
	if (!own && !win && !img && !bas)
		return 0;
	if (!own || !win || !img || !bas || meta_ints(own, &t->own.x, 4) < 0 || meta_ints(win, &t->win.x, 4) < 0 ||
	    meta_ints(img, &t->W, 2) < 0) {
		snprintf(err, errlen, "meta tile, tile.window, tile.image or tile.basis is missing or not X,Y,W,H");
		return -1;
	}
	if (meta_crc(bas, &t->basis) < 0) {
		snprintf(err, errlen, "meta tile.basis '%s' is not a hexadecimal CRC", bas);
		return -1;
	}
	if (t->win.w != f->axis[1].count || t->win.h != f->axis[0].count || t->own.w < 1 || t->own.h < 1 ||
	    t->own.x < t->win.x || t->own.y < t->win.y || t->own.x + t->own.w > t->win.x + t->win.w ||
	    t->own.y + t->own.h > t->win.y + t->win.h || t->win.x + t->win.w > t->W || t->win.y + t->win.h > t->H) {
		snprintf(err, errlen, "tile %s, window %s, image %d x %d and %lld x %lld pixels do not fit together", own, win,
		         t->W, t->H, (long long)f->axis[1].count, (long long)f->axis[0].count);
		return -1;
	}
	return 1;
}

const char *rect_name(struct rect r, char *s, size_t n)
{
	snprintf(s, n, "columns %d..%d, rows %d..%d", r.x, r.x + r.w - 1, r.y, r.y + r.h - 1);
	return s;
}

struct piece {
	const char *path;
	struct tile t;
	struct afs_reader r;
	struct afs_frame wf;   /* the reader reads its payload by it */
	char model[16];        /* meta tile.model: the cluster model it was mapped with, or "" */
	int open;
	double *buf;
};

struct stitch {
	struct piece *p;
	int n, K, W, H, next;   /* next: the first piece (in row order) not yet opened */
	char *err;              /* the caller's message buffer */
	size_t errlen;
};

/* Opens a print and reads its inks and the head of its weights; the reader is left
 * at the first weight. */
static int piece_head(struct piece *pc, struct curves *inks, int *is_tile, char *err, size_t errlen)
{
	struct afs_frame *f = &pc->wf;
	char why[256];
	int got;
	if (afs_open(&pc->r, pc->path, err, errlen) < 0 || curves_read(&pc->r, inks, err, errlen) < 0)
		return -1;
	if (!inks->f.axis[0].labels)
		return afs_errf(&pc->r, err, errlen, "the inks need names");
	if ((got = afs_read_header(&pc->r, f)) < 0)
		return afs_errf(&pc->r, err, errlen, "%s", pc->r.err);
	ERRF_UNLESS(got, "%s: frame 2: missing (expected the ink weights)", pc->r.name);
	if (svbrdf_check_head(&pc->r, f, inks, err, errlen) < 0)
		return -1;
	if ((*is_tile = tile_meta_get(f, &pc->t, why, sizeof why)) < 0)
		return afs_errf(&pc->r, err, errlen, "%s", why);
	snprintf(pc->model, sizeof pc->model, "%s", afs_meta_get(f, "tile.model") ? afs_meta_get(f, "tile.model") : "");
	if (!*is_tile) {
		pc->t.own = pc->t.win = (struct rect){0, 0, (int)f->axis[1].count, (int)f->axis[0].count};
		pc->t.W = pc->t.own.w, pc->t.H = pc->t.own.h;
	}
	return 0;
}

static int same_inks(const struct curves *a, const struct curves *b)
{
	if (a->n != b->n || a->nh != b->nh)
		return 0;
	for (int k = 0; k < a->n; k++)
		if (strcmp(a->f.axis[0].labels[k], b->f.axis[0].labels[k]))
			return 0;
	return !memcmp(a->rho, b->rho, (size_t)a->n * a->nh * 3 * sizeof *a->rho);
}

static void curves_free(struct curves *c)
{
	afs_frame_free(&c->f);
	free(c->rho);
}

static int by_row(const void *a, const void *b)
{
	const struct piece *p = a, *q = b;
	return p->t.own.y != q->t.own.y ? (p->t.own.y > q->t.own.y) - (p->t.own.y < q->t.own.y)
	                                : (p->t.own.x > q->t.own.x) - (p->t.own.x < q->t.own.x);
}

static int cmp_int(const void *a, const void *b) { return (*(const int *)a > *(const int *)b) - (*(const int *)a < *(const int *)b); }

/* Sorts e and drops repeats; returns the count left. */
static int sort_unique(int *e, int n)
{
	int i, j;
	qsort(e, (size_t)n, sizeof *e, cmp_int);
	for (i = 1, j = 1; i < n; i++)
		if (e[i] != e[j - 1])
			e[j++] = e[i];
	return j;
}

static int edge_index(const int *e, int n, int v)
{
	int lo = 0, hi = n - 1;
	while (lo < hi) {
		int mid = (lo + hi) / 2;
		if (e[mid] < v)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

/* No two tiles own one pixel. */
static int check_overlap(const struct stitch *s, char *err, size_t errlen)
{
	char a[96];
	for (int i = 0; i < s->n; i++)
		for (int j = i + 1; j < s->n; j++) {
			struct rect p = s->p[i].t.own, q = s->p[j].t.own;
			int x0 = p.x > q.x ? p.x : q.x, y0 = p.y > q.y ? p.y : q.y;
			int x1 = p.x + p.w < q.x + q.w ? p.x + p.w : q.x + q.w, y1 = p.y + p.h < q.y + q.h ? p.y + p.h : q.y + q.h;
			ERRF_UNLESS(!(x0 < x1 && y0 < y1), "%s and %s: both own %s: tiles must not overlap (their halos may)",
			            s->p[i].path, s->p[j].path, rect_name((struct rect){x0, y0, x1 - x0, y1 - y0}, a, sizeof a));
		}
	return 0;
}

/* Every pixel owned once: no two tiles overlap, and the cells between the tiles'
 * edges that no tile owns are named. */
static int check_cover(const struct stitch *s, char *err, size_t errlen)
{
	int i, nx = 0, ny = 0, *ex, *ey, rc = 0;
	unsigned char *cell;
	char b[96];
	if (check_overlap(s, err, errlen) < 0)
		return -1;
	ex = xmalloc((2 * (size_t)s->n + 2) * sizeof *ex), ey = xmalloc((2 * (size_t)s->n + 2) * sizeof *ey);
	ex[nx++] = 0, ex[nx++] = s->W, ey[ny++] = 0, ey[ny++] = s->H;
	for (i = 0; i < s->n; i++) {
		ex[nx++] = s->p[i].t.own.x, ex[nx++] = s->p[i].t.own.x + s->p[i].t.own.w;
		ey[ny++] = s->p[i].t.own.y, ey[ny++] = s->p[i].t.own.y + s->p[i].t.own.h;
	}
	nx = sort_unique(ex, nx);
	ny = sort_unique(ey, ny);
	cell = xcalloc((size_t)(nx - 1) * (ny - 1), 1);
	for (i = 0; i < s->n; i++) {
		struct rect p = s->p[i].t.own;
		int cx0 = edge_index(ex, nx, p.x), cx1 = edge_index(ex, nx, p.x + p.w);
		int cy0 = edge_index(ey, ny, p.y), cy1 = edge_index(ey, ny, p.y + p.h);
		for (int y = cy0; y < cy1; y++)
			for (int x = cx0; x < cx1; x++)
				cell[(size_t)y * (nx - 1) + x] = 1;
	}
	{
		/* the first place no tile owns, as one rectangle: the run of missing cells
		 * along its row, grown down while the whole run stays missing */
		long area = 0;
		int fx = -1, fy = -1, lx, ly;
#define MISSING(x, y) (!cell[(size_t)(y) * (nx - 1) + (x)])
		for (int y = 0; y < ny - 1; y++)
			for (int x = 0; x < nx - 1; x++)
				if (MISSING(x, y)) {
					area += (long)(ex[x + 1] - ex[x]) * (ey[y + 1] - ey[y]);
					if (fx < 0)
						fx = x, fy = y;
				}
		if (fx >= 0) {
			long in_rect;
			for (lx = fx; lx + 1 < nx - 1 && MISSING(lx + 1, fy); lx++)
				;
			for (ly = fy; ly + 1 < ny - 1; ly++) {
				int all = 1;
				for (int x = fx; x <= lx; x++)
					all &= MISSING(x, ly + 1);
				if (!all)
					break;
			}
			in_rect = (long)(ex[lx + 1] - ex[fx]) * (ey[ly + 1] - ey[fy]);
			snprintf(err, errlen, "the %d tiles do not cover the %d x %d image: no tile owns %s%s (%ld pixels in "
			         "all): a tile is missing or failed", s->n, s->W, s->H,
			         rect_name((struct rect){ex[fx], ey[fy], ex[lx + 1] - ex[fx], ey[ly + 1] - ey[fy]}, b, sizeof b),
			         in_rect < area ? " and other places" : "", area);
			rc = -1;
		}
#undef MISSING
	}
	free(cell);
	free(ex);
	free(ey);
	return rc;
}

static void piece_close(struct piece *pc)
{
	if (pc->r.fp && pc->r.fp != stdin)
		fclose(pc->r.fp);
	pc->r.fp = NULL;
	afs_frame_free(&pc->wf);
	free(pc->buf);
	pc->buf = NULL;
	pc->open = 0;
}

/* Piece i against the first: the same inks, image and basis, and a tile when
 * there are several. */
static int piece_check(struct stitch *s, int i, uint32_t expect, struct curves *inks, char *err, size_t errlen)
{
	struct piece *pc = &s->p[i];
	const char *first = s->p[0].path;
	struct curves c;
	int is_tile;
	if (piece_head(pc, i ? &c : inks, &is_tile, err, errlen) < 0)
		return -1;
	if (i) {
		int same = same_inks(inks, &c);
		curves_free(&c);
		ERRF_UNLESS(same, "%s: a print over other inks than %s", pc->path, first);
	}
	ERRF_UNLESS(s->n == 1 || is_tile, "%s: not a tile (no meta tile): give one whole print, or tiles of one image",
	            pc->path);
	ERRF_UNLESS(!i || (pc->t.W == s->p[0].t.W && pc->t.H == s->p[0].t.H), "%s: a tile of a %d x %d image, but %s "
	            "is of %d x %d", pc->path, pc->t.W, pc->t.H, first, s->p[0].t.W, s->p[0].t.H);
	ERRF_UNLESS(!is_tile || !expect || pc->t.basis == expect, "%s: made over basis %08x, not this job's %08x: a "
	            "stale tile (from other maps or an earlier run); make it again", pc->path, (unsigned)pc->t.basis,
	            (unsigned)expect);
	ERRF_UNLESS(!i || pc->t.basis == s->p[0].t.basis, "%s and %s: tiles over different bases (%08x, %08x): one of "
	            "them is stale; make it again", first, pc->path, (unsigned)s->p[0].t.basis, (unsigned)pc->t.basis);
	ERRF_UNLESS(!i || !strcmp(pc->model, s->p[0].model), "%s and %s: tiles mapped with different cluster models (%s, "
	            "%s): one of them is stale; make it again", first, pc->path, *s->p[0].model ? s->p[0].model : "none",
	            *pc->model ? pc->model : "none");
	if (s->n == 1) {
		pc->open = 1;
		return 0;
	}
	ERRF_UNLESS(pc->r.fp != stdin, "<stdin>: tiles are files, read twice");
	piece_close(pc);
	return 0;
}

struct stitch *stitch_open(char **paths, int n, uint32_t expect, int *W, int *H, struct curves *inks, char *err,
                           size_t errlen)
{
	struct stitch *s = xcalloc(1, sizeof *s);
	int i;
	s->n = n;
	s->p = xcalloc((size_t)n, sizeof *s->p);
	s->err = err, s->errlen = errlen;
	for (i = 0; i < n; i++) {
		s->p[i].path = paths[i];
		if (piece_check(s, i, expect, inks, err, errlen) < 0)
			goto fail;
	}
	s->W = *W = s->p[0].t.W, s->H = *H = s->p[0].t.H, s->K = inks->n;
	if (check_cover(s, err, errlen) < 0)
		goto fail;
	if (n > 1)
		qsort(s->p, (size_t)n, sizeof *s->p, by_row);
	return s;
fail:
	stitch_close(s);
	return NULL;
}

static int piece_start(struct stitch *s, struct piece *pc)
{
	struct curves c;
	int is_tile;
	size_t skip = (size_t)(pc->t.own.y - pc->t.win.y) * pc->t.win.w * s->K, k;
	if (!pc->open) {
		if (piece_head(pc, &c, &is_tile, s->err, s->errlen) < 0)
			return -1;
		curves_free(&c);
		pc->open = 1;
	}
	pc->buf = xmalloc((size_t)pc->t.win.w * s->K * sizeof *pc->buf);
	/* the halo above the tile */
	for (k = 0; k < skip; k += (size_t)pc->t.win.w * s->K)
		if (afs_read_f64(&pc->r, pc->buf, (size_t)pc->t.win.w * s->K) < 0)
			return afs_errf(&pc->r, s->err, s->errlen, "%s", pc->r.err);
	return 0;
}

static int piece_end(struct stitch *s, struct piece *pc)
{
	/* the halo below is read too: the frame's checksum covers it */
	int rc = afs_skip_payload(&pc->r);
	if (rc < 0)
		snprintf(s->err, s->errlen, "%s: %s", pc->r.name, pc->r.err);
	piece_close(pc);
	return rc;
}

int stitch_row(struct stitch *s, int y, float *row)
{
	int i, K = s->K;
	while (s->next < s->n && s->p[s->next].t.own.y == y)
		if (piece_start(s, &s->p[s->next++]) < 0)
			return -1;
	for (i = 0; i < s->next; i++) {
		struct piece *pc = &s->p[i];
		if (!pc->buf || y < pc->t.own.y || y >= pc->t.own.y + pc->t.own.h)
			continue;
		if (afs_read_f64(&pc->r, pc->buf, (size_t)pc->t.win.w * K) < 0)
			return afs_errf(&pc->r, s->err, s->errlen, "%s", pc->r.err);
		/* the tile's own columns; pixels named in the image's coordinates */
		if (svbrdf_check_row(&pc->r, pc->buf + (size_t)(pc->t.own.x - pc->t.win.x) * K, pc->t.own.w, K, y,
		                     pc->t.own.x, row + (size_t)pc->t.own.x * K, s->err, s->errlen) < 0)
			return -1;
		if (y == pc->t.own.y + pc->t.own.h - 1 && piece_end(s, pc) < 0)
			return -1;
	}
	return 0;
}

int stitch_close(struct stitch *s)
{
	int rc = 0;
	for (int i = 0; i < s->n; i++)
		if (s->p[i].open && s->p[i].buf && piece_end(s, &s->p[i]) < 0)
			rc = -1;
		else
			piece_close(&s->p[i]);
	free(s->p);
	free(s);
	return rc;
}
