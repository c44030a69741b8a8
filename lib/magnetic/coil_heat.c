/* coil_heat.c: see coil_heat.h. The exact step of the first-order filter, so a
 * frame's length does not change the answer. */
#include <math.h>
#include <string.h>

#include "coil_heat.h"

void heat_init(struct coil_heat *h, double cont_A, double tau_s)
{
	memset(h, 0, sizeof *h);
	h->cont_A = cont_A, h->tau_s = tau_s;
}

void heat_step(struct coil_heat *h, const short mA[5], double dt_s)
{
	double k = exp(-dt_s / h->tau_s);
	int m;
	for (m = 0; m < 5; m++) {
		double i2 = (mA[m] / 1e3) * (mA[m] / 1e3);
		h->h_A2[m] = i2 + (h->h_A2[m] - i2) * k;
	}
}

double heat_seconds_left(const struct coil_heat *h, const short mA[5])
{
	double c2 = h->cont_A * h->cont_A, left = -1;
	int m;
	for (m = 0; m < 5; m++) {
		double i2 = (mA[m] / 1e3) * (mA[m] / 1e3), t;
		if (h->h_A2[m] >= c2)
			return 0;
		if (i2 <= c2)
			continue;
		/* h(t) = I^2 + (h0 - I^2) exp(-t / tau) reaches cont^2 */
		t = h->tau_s * log((i2 - h->h_A2[m]) / (i2 - c2));
		if (left < 0 || t < left)
			left = t;
	}
	return left;
}
