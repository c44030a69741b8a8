/* linsolve.c: Gaussian elimination with partial pivoting. */
#include <math.h>

#include "linsolve.h"

int linsolve(double *A, double *b, int n, double rel)
{
	int i, j, k;
	double big = 0;
	for (i = 0; i < n * n; i++)
		big = fmax(big, fabs(A[i]));
	for (k = 0; k < n; k++) {
		int piv = k;
		double t;
		for (i = k + 1; i < n; i++)
			if (fabs(A[i * n + k]) > fabs(A[piv * n + k]))
				piv = i;
		if (fabs(A[piv * n + k]) <= (rel > 0 ? rel * big : 1e-300))
			return -1;
		if (piv != k) {
			for (j = 0; j < n; j++)
				t = A[k * n + j], A[k * n + j] = A[piv * n + j], A[piv * n + j] = t;
			t = b[k], b[k] = b[piv], b[piv] = t;
		}
		for (i = k + 1; i < n; i++) {
			double f = A[i * n + k] / A[k * n + k];
			if (f == 0)
				continue;
			for (j = k; j < n; j++)
				A[i * n + j] -= f * A[k * n + j];
			b[i] -= f * b[k];
		}
	}
	for (k = n - 1; k >= 0; k--) {
		double s = b[k];
		for (j = k + 1; j < n; j++)
			s -= A[k * n + j] * b[j];
		b[k] = s / A[k * n + k];
	}
	return 0;
}
