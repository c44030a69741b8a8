/* fibre_lattice.c: the hexagonal lattice's topology: which fibres are neighbours,
 * from the (i, j) indices fibre_targets gives them. */
#include <stdlib.h>

#include "fibre.h"
#include "util.h"

void fibre_neighbours(const int *ij, int n, int *nb)
{
	/* odd rows are shifted by half a step: counter-clockwise from +u */
	static const int even[6][2] = {{1, 0}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}};
	static const int odd[6][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 0}, {0, -1}, {1, -1}};
	int mi = 0, mj = 0;
	for (int a = 0; a < n; a++)
		mi = ij[2 * a] > mi ? ij[2 * a] : mi, mj = ij[2 * a + 1] > mj ? ij[2 * a + 1] : mj;
	int *at = xmalloc((size_t)(mi + 1) * (mj + 1) * sizeof *at);
	for (size_t a = 0; a < (size_t)(mi + 1) * (mj + 1); a++)
		at[a] = -1;
	for (int a = 0; a < n; a++)
		at[(size_t)ij[2 * a + 1] * (mi + 1) + ij[2 * a]] = a;
	for (int a = 0; a < n; a++)
		for (int k = 0; k < 6; k++) {
			const int *o = (ij[2 * a + 1] & 1) ? odd[k] : even[k];
			int i = ij[2 * a] + o[0], j = ij[2 * a + 1] + o[1];
			nb[6 * a + k] = i >= 0 && j >= 0 && i <= mi && j <= mj ? at[(size_t)j * (mi + 1) + i] : -1;
		}
	free(at);
}
