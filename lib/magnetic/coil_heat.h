/* coil_heat.h: the coils' heating as the controller models it (field_controller.h):
 * the filtered square of each coil's current, h' = (I^2 - h) / tau, against the
 * square of its continuous rating. The host runs the same model on the currents it
 * commands, to know how long it may hold a field before the controller would trip. */
#ifndef APPFAB_COIL_HEAT_H
#define APPFAB_COIL_HEAT_H

struct coil_heat {
	double cont_A, tau_s;
	double h_A2[5];
};

void heat_init(struct coil_heat *h, double cont_A, double tau_s);
/* dt_s at the currents mA. */
void heat_step(struct coil_heat *h, const short mA[5], double dt_s);
/* Seconds these currents can be held before a coil passes its rating; a negative
 * value when they can be held for ever. */
double heat_seconds_left(const struct coil_heat *h, const short mA[5]);

#endif
