/* svbrdf_reduce.c: box averages of svBRDF weights by rows. */
#include <stdlib.h>
#include <string.h>

#include "svbrdf_reduce.h"
#include "util.h"

int reduce_factor(int W, int H)
{
	int S = 1;
	while ((double)((W + S - 1) / S) * ((H + S - 1) / S) > REDUCE_MAX_PIXELS)
		S++;
	return S;
}

void reducer_init(struct reducer *r, int W, int H, int M, int S)
{
	r->W = W, r->H = H, r->M = M, r->S = S;
	r->rw = (W + S - 1) / S, r->rh = (H + S - 1) / S;
	r->acc = xcalloc((size_t)r->rw * M, sizeof *r->acc);
	r->out = xmalloc((size_t)r->rw * M * sizeof *r->out);
}

int reducer_row(struct reducer *r, int y, const float *row)
{
	int x, j, M = r->M, S = r->S, bh;
	for (x = 0; x < r->W; x++)
		for (j = 0; j < M; j++)
			r->acc[(size_t)(x / S) * M + j] += row[(size_t)x * M + j];
	if (y % S != S - 1 && y != r->H - 1)
		return 0;
	bh = y % S + 1;
	for (x = 0; x < r->rw; x++) {
		int bw = x + 1 < r->rw ? S : r->W - x * S;
		for (j = 0; j < M; j++)
			r->out[(size_t)x * M + j] = (float)(r->acc[(size_t)x * M + j] / ((double)bw * bh));
	}
	memset(r->acc, 0, (size_t)r->rw * M * sizeof *r->acc);
	return 1;
}

void reducer_free(struct reducer *r)
{
	free(r->acc);
	free(r->out);
}
