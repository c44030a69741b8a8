/* svbrdf_tile.h: an svBRDF or a print cut into tiles, each with a halo, and put
 * back together a row at a time (formats/svbrdf.md, Tiles). A tile's weights frame
 * holds its window (the tile and its halo, clipped to the image) and says so in
 * meta: tile=X,Y,W,H (the pixels it owns), tile.window=X,Y,W,H (the pixels it
 * holds), tile.image=W,H and tile.basis=HEX (the CRC-32 of the basis it was made
 * over, so that tiles of other maps or another run are found out). */
#ifndef APPFAB_SVBRDF_TILE_H
#define APPFAB_SVBRDF_TILE_H

#include <stdint.h>

#include "svbrdf.h"

struct rect {
	int x, y, w, h;
};

struct tile {
	struct rect own, win;
	int W, H;
	uint32_t basis;
};

/* The window of own grown by halo pixels each way, clipped to W x H. */
struct rect tile_window(struct rect own, int halo, int W, int H);
/* The CRC-32 of a basis: its curves and its scale and nodes meta. */
uint32_t tile_basis_crc(const struct curves *basis);
void tile_meta_set(struct afs_frame *f, const struct tile *t);
/* Copies the meta a weights frame passes on to what is made of it, the tile's and
 * the reduction's (pbr-svbrdf --cluster-image), from src into dst. */
void tile_meta_copy(struct afs_frame *dst, const struct afs_frame *src);
/* 1 with t filled, 0 when f has no tile meta, -1 with err when it is malformed or
 * does not fit the frame's rows x cols. */
int tile_meta_get(const struct afs_frame *f, struct tile *t, char *err, size_t errlen);
/* A meta value of n whole numbers 0 to 2^30 separated by commas, or a CRC in
 * hexadecimal: 0, or -1 when it is not one. */
int meta_ints(const char *s, int *v, int n);
int meta_crc(const char *s, uint32_t *v);
/* "x0..x1 x y0..y1", inclusive, for messages. */
const char *rect_name(struct rect r, char *s, size_t n);

/* The stitch: prints (project's output) that are tiles of one image, or one whole
 * print, read a row of the image at a time. Open checks everything first, before
 * any output exists: every file a print over the same inks, tiles of one image over
 * one basis (expect, when not 0, is the basis they must have), each pixel owned by
 * exactly one tile; else it returns NULL with err naming the files or the pixels.
 * Later errors of the stitch go into the same buffer. */
struct stitch;
struct stitch *stitch_open(char **paths, int n, uint32_t expect, int *W, int *H, struct curves *inks, char *err,
                           size_t errlen);
/* The ink weights of image row y (W x K floats), rows in order; 0, or -1 (a read
 * error, a bad pixel). */
int stitch_row(struct stitch *s, int y, float *row);
/* Frees the stitch; -1 when a piece read to its end does not check. */
int stitch_close(struct stitch *s);

#endif
